//! System norms: H2 (through the controllability Gramian) and H-infinity / L-infinity (the
//! two-step Hamiltonian method of Boyd-Balakrishnan and Bruinsma-Steinbuch).
//!
//! The H-infinity norm bounds the robust stability tests of Chen 2001 eqs. (4.24)-(4.27)
//! (`||W2 T_o W1||_inf <= gamma`, ...).
//!
//! **Scaling.** A system with an entry of magnitude above `2^100` (about 1e30), or whose
//! `A`, `B` or `C` has all entries below `2^-100` (about 1e-30), is first scaled by exact
//! powers of two so that the kernels (Hamiltonian eigenvalues, SVD, Lyapunov) neither
//! overflow nor lose accuracy: time `A' = A 2^-a`, `B' = B 2^-a` with `a` even (so
//! `G(s) = G'(s 2^-a)`: the same peak value at `w = 2^a w'`), then a gain `G = 2^g G'` split
//! between `B`, `C` and `D`. Hence `||G||_inf = 2^g ||G'||_inf` and
//! `||G||_2 = 2^(g + a/2) ||G'||_2`, both exact. Systems with entries within `2^-100..2^100`
//! are computed unscaled (unchanged results). A result that is still not finite is
//! [`LtiError::NonFiniteValue`], never `0`, NaN or infinity.

use super::freqresp::sigma_max;
use super::{Continuous, Discrete, FreqRespWorkspace, LtiError, StateSpace, TimeDomain};
use crate::linalg::{EigenvalueWorkspace, HamiltonianWorkspace};
use nalgebra::DMatrix;
use num_complex::Complex64;

/// Default relative tolerance of [`StateSpace::hinf_norm`]: the true norm lies in
/// `[norm, (1 + 2 tol) norm]`.
pub const HINF_DEFAULT_TOL: f64 = 1e-10;

/// Maximum number of Hamiltonian iterations (convergence is quadratic; a handful suffice).
const MAX_ITER: usize = 100;

/// Result of an H-infinity (or L-infinity) norm computation.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct HinfNorm {
    /// The norm `sup_w sigma_max(G(j w))` (units of the system's gain). It is attained:
    /// `sigma_max(G)` at `peak_frequency_hz` equals it, and the true norm is at most
    /// `(1 + 2 tol) norm`.
    pub norm: f64,
    /// Frequency (Hz) where the peak is attained; `f64::INFINITY` when the supremum is the
    /// high-frequency gain `sigma_max(D)` (continuous time). In `[0, 1/(2 dt)]` for discrete
    /// systems.
    pub peak_frequency_hz: f64,
    /// Number of Hamiltonian eigenvalue tests performed.
    pub iterations: usize,
}

fn check_tol(tol: f64) -> Result<(), LtiError> {
    if tol.is_finite() && tol > 0.0 && tol < 0.5 {
        Ok(())
    } else {
        Err(LtiError::InvalidArgument {
            name: "tol",
            value: tol,
            why: "relative tolerance must be in (0, 0.5)",
        })
    }
}

/// Reject poles on the stability boundary (infinite norm): a distance to the boundary at
/// most `1e-13 (r + |p|)`, with `r` the spectral radius (continuous time, so that the test
/// is invariant under time scaling `A -> t A`) or 1 (discrete time, the unit circle).
fn check_boundary<T: TimeDomain>(time: &T, poles: &[Complex64]) -> Result<(), LtiError> {
    let rho = poles.iter().map(|p| p.norm()).fold(0.0, f64::max);
    let scale = T::stability_bound().max(rho);
    for &p in poles {
        let d = time.stability_margin(p).abs();
        if d <= 1e-13 * (scale + p.norm()) {
            return Err(LtiError::BoundaryPole {
                pole: p,
                distance: d,
            });
        }
    }
    Ok(())
}

/// `Ok(())` when every pole is strictly stable (same test and error as
/// [`StateSpace::require_stable`], on already computed poles).
fn require_stable_poles<T: TimeDomain>(time: &T, poles: &[Complex64]) -> Result<(), LtiError> {
    let margin = poles
        .iter()
        .map(|&p| time.stability_margin(p))
        .fold(f64::INFINITY, f64::min);
    super::freqresp::require_margin::<T>(margin)
}

/// Core of the two-step method for a continuous system without imaginary-axis poles.
/// Returns `(norm, peak omega in rad/s, iterations)`.
///
/// Bruinsma & Steinbuch (1990) / Boyd & Balakrishnan (1990): for `gamma > sigma_max(D)`,
/// `gamma` is a singular value of `G(j w)` iff `j w` is an eigenvalue of the Hamiltonian
/// ```text
/// M(gamma) = [ A + B R^-1 D^T C          B R^-1 B^T          ]
///            [ -C^T (I + D R^-1 D^T) C   -(A + B R^-1 D^T C)^T ],   R = gamma^2 I - D^T D.
/// ```
/// The eigenvalues of `M` come from Van Loan's square-reduced method
/// ([`crate::linalg::hamiltonian`]: `n x n` QR work instead of `2n x 2n`), or from the
/// unstructured solver ([`crate::linalg::eig`]) when that method's a-priori accuracy test
/// fails (eigenvalues small compared with `||M||`).
/// The system is balanced first ([`StateSpace::balanced`], an exact diagonal similarity),
/// and both the frequency-response evaluations and the Hamiltonian use the balanced
/// matrices. Start from a lower bound `gamma_lb` (frequencies 0, infinity and the resonances of the
/// four most lightly damped poles);
/// test `gamma = (1 + 2 tol) gamma_lb`; if `M` has imaginary eigenvalues `j w_1 < ... < j w_k`,
/// `sigma_max` exceeds `gamma` between some consecutive pair, so evaluate it at the midpoints
/// `sqrt(w_i w_{i+1})`, raise `gamma_lb` to the largest, and repeat. With no imaginary
/// eigenvalue (or no midpoint above `gamma`, meaning the candidates were spurious), `gamma`
/// is an upper bound and `gamma_lb` is returned. Candidate eigenvalues are accepted
/// generously (`|Re| <= 1e-6 |lambda|`): a false candidate only costs an evaluation. Because
/// two crossings close to a sharp peak nearly coalesce and rounding can push them off the
/// axis, every eigenvalue with `|Re| <= 1e-2 |lambda|` also joins the candidates (its
/// `Im(lambda)` and the midpoints around it are evaluated); the iteration stops only when no evaluated point exceeds `gamma`
/// (every reported norm is an attained value of `sigma_max`, so a lower bound).
fn hinf_core(
    sys: &StateSpace<Continuous>,
    poles: &[Complex64],
    tol: f64,
) -> Result<(f64, f64, usize), LtiError> {
    // Exact diagonal state scaling first (`balance` module): the Hessenberg evaluation of
    // sigma_max and the Hamiltonian eigenvalues are only normwise accurate, which on a
    // badly scaled model loses the small entries of A (e.g. a loop with |A| ~ 1e12 next to
    // ones: sigma_max wrong by 100 % unbalanced).
    let (bal, _) = sys.balanced();
    let sys = &bal;
    let (n, m, p) = (sys.nstates(), sys.ninputs(), sys.noutputs());
    let dmat = sys.d.map(|v| Complex64::new(v, 0.0));
    let sigma_d = sigma_max(&dmat)?;
    let mut best = sigma_d;
    let mut peak = f64::INFINITY;
    if n == 0 || m == 0 || p == 0 {
        return Ok((best, peak, 0));
    }
    let mut ws = FreqRespWorkspace::new_balanced(sys);
    let mut g = DMatrix::zeros(p, m);
    let eval = |ws: &mut FreqRespWorkspace<Continuous>,
                w: f64,
                g: &mut DMatrix<Complex64>|
     -> Result<f64, LtiError> {
        ws.eval_at(Complex64::new(0.0, w), g)?;
        sigma_max(g)
    };
    // sigma_max(G(j w)) only when it can exceed `floor`: the Frobenius norm bounds it from
    // above, so a point with ||G||_F (1 + 1e-12) <= floor is skipped (None) without its SVD.
    // Every caller only uses values above its floor, so results are unchanged.
    let eval_above = |ws: &mut FreqRespWorkspace<Continuous>,
                      w: f64,
                      floor: f64,
                      g: &mut DMatrix<Complex64>|
     -> Result<Option<f64>, LtiError> {
        ws.eval_at(Complex64::new(0.0, w), g)?;
        let frob = g.iter().map(|z| z.norm_sqr()).sum::<f64>().sqrt();
        if frob * (1.0 + 1e-12) <= floor {
            return Ok(None);
        }
        sigma_max(g).map(Some)
    };
    let mut try_freq = |w: f64,
                        best: &mut f64,
                        peak: &mut f64,
                        g: &mut DMatrix<Complex64>|
     -> Result<(), LtiError> {
        if let Some(s) = eval_above(&mut ws, w, *best, g)?
            && s > *best
        {
            *best = s;
            *peak = w;
        }
        Ok(())
    };
    try_freq(0.0, &mut best, &mut peak, &mut g)?;
    // Bruinsma-Steinbuch start: the resonances of the most lightly damped poles (largest
    // |Im p| / (|Re p| |p|)); a few of them, and the modulus of the fastest real pole.
    let mut ranked: Vec<(f64, f64, f64)> = poles
        .iter()
        .filter(|p| p.im > 0.0)
        .map(|p| {
            (
                p.im / (p.re.abs().max(f64::MIN_POSITIVE) * p.norm()),
                p.im,
                p.re.abs(),
            )
        })
        .collect();
    ranked.sort_by(|a, b| b.0.total_cmp(&a.0));
    // Half-width of the resonance hump of the pole whose frequency gave the best value.
    let mut width = 0.0;
    for &(_, w, re) in ranked.iter().take(4) {
        let before = best;
        try_freq(w, &mut best, &mut peak, &mut g)?;
        if best > before {
            width = re;
        }
    }
    if ranked.is_empty()
        && let Some(w) = poles
            .iter()
            .map(|p| p.norm())
            .filter(|w| *w > 0.0)
            .reduce(f64::min)
    {
        try_freq(w, &mut best, &mut peak, &mut g)?;
    }
    // Refine the best resonance to its local maximum (successive parabolic interpolation,
    // `parabolic_max`, falling back to Brent's parabolic / golden-section search, on
    // sigma_max over [w - 3 |Re p|, w + 3 |Re p|]) so that, when it is the global
    // peak, the first Hamiltonian test at (1 + 2 tol) best already certifies it and one
    // eigenvalue computation suffices. Only attained values of sigma_max enter `best`.
    if width > 0.0 && peak.is_finite() && peak > 0.0 {
        let lo = (peak - 3.0 * width).max(0.0);
        let hi = peak + 3.0 * width;
        let mut f = |w: f64, g: &mut DMatrix<Complex64>| eval(&mut ws, w, g);
        let (w, s) = match parabolic_max(&mut f, &mut g, (lo, hi), (peak, best), width, tol)? {
            Some(found) => found,
            None => {
                let xtol = 0.1 * tol.sqrt() * width;
                brent_max(&mut f, &mut g, lo, peak, best, hi, xtol)?
            }
        };
        if s > best {
            best = s;
            peak = w;
        }
    }
    if best == 0.0 {
        return Ok((0.0, 0.0, 0));
    }
    let dtd = sys.d.transpose() * &sys.d;
    let mut ham = DMatrix::<f64>::zeros(2 * n, 2 * n);
    let mut ham_ws = HamiltonianWorkspace::new(n);
    let mut eig_ws = EigenvalueWorkspace::new(2 * n);
    let mut eigs = Vec::with_capacity(2 * n);
    let mut omegas: Vec<f64> = Vec::with_capacity(2 * n + 1);
    let mut near: Vec<f64> = Vec::with_capacity(2 * n);
    let mut near_re: Vec<f64> = Vec::with_capacity(2 * n);
    let mut iterations = 0;
    for _ in 0..MAX_ITER {
        iterations += 1;
        let gamma = (1.0 + 2.0 * tol) * best;
        let r = DMatrix::<f64>::identity(m, m) * (gamma * gamma) - &dtd;
        let rinv = match r.clone().cholesky() {
            Some(ch) => ch.inverse(),
            None => {
                return Err(LtiError::Singular {
                    what: format!("gamma^2 I - D^T D at gamma = {gamma:.6e} (Hamiltonian test)"),
                });
            }
        };
        let brinv = &sys.b * &rinv;
        let ae = &sys.a + &brinv * sys.d.transpose() * &sys.c;
        let g12 = &brinv * sys.b.transpose();
        let q = DMatrix::<f64>::identity(p, p) + &sys.d * &rinv * sys.d.transpose();
        let g21 = -(sys.c.transpose() * q * &sys.c);
        // Van Loan's square-reduced method (n x n QR); the unstructured 2n x 2n solver when
        // its a-priori accuracy test fails or it does not converge.
        if !matches!(ham_ws.compute(&ae, &g12, &g21, &mut eigs), Ok(true)) {
            ham.view_mut((0, 0), (n, n)).copy_from(&ae);
            ham.view_mut((0, n), (n, n)).copy_from(&g12);
            ham.view_mut((n, 0), (n, n)).copy_from(&g21);
            ham.view_mut((n, n), (n, n)).copy_from(&(-ae.transpose()));
            eig_ws.compute(&ham, &mut eigs)?;
        }
        // max |M_ij| (the (2, 2) block -ae^T has the entries of ae)
        let hscale = ae.amax().max(g12.amax()).max(g21.amax());
        omegas.clear();
        near.clear();
        near_re.clear();
        for e in &eigs {
            if e.im < 0.0 {
                continue;
            }
            if e.re.abs() <= 1e-6 * e.norm() + 1e-14 * hscale {
                omegas.push(e.im);
            } else if e.re.abs() <= 1e-2 * e.norm() {
                // The spectrum is symmetric about the imaginary axis: skip the mirror
                // (-conj) of a near-axis eigenvalue already taken (same Im to well within
                // its distance from the axis).
                let mirror = near_re.iter().zip(&near).any(|(&r, &w)| {
                    r * e.re < 0.0 && (w - e.im).abs() <= 1e-3 * r.abs().min(e.re.abs())
                });
                if !mirror {
                    near.push(e.im);
                    near_re.push(e.re);
                }
            }
        }
        if omegas.is_empty() && near.is_empty() {
            break;
        }
        let mut round_best = 0.0;
        let mut round_peak = peak;
        // Near-axis eigenvalues: a pair of crossings close to a sharp peak can be pushed
        // off the axis by rounding; they join the candidates (midpoints) and are evaluated.
        near.sort_by(f64::total_cmp);
        near.dedup_by(|b, a| (*b - *a).abs() <= 1e-12 * b.abs());
        for &w in &near {
            let Some(s) = eval_above(&mut ws, w, best, &mut g)? else {
                continue;
            };
            if s > round_best {
                round_best = s;
                round_peak = w;
            }
        }
        omegas.extend_from_slice(&near);
        omegas.push(0.0);
        omegas.sort_by(f64::total_cmp);
        // The Hamiltonian spectrum is symmetric about the imaginary axis, so a near-axis
        // eigenvalue comes with its mirror of the same Im to rounding; frequencies that agree
        // to 1e-12 relative have both been evaluated and their midpoint adds nothing.
        omegas.dedup_by(|b, a| (*b - *a).abs() <= 1e-12 * b.abs());
        for k in 0..omegas.len() - 1 {
            let (lo, hi) = (omegas[k], omegas[k + 1]);
            let mid = if lo > 0.0 { (lo * hi).sqrt() } else { 0.5 * hi };
            let Some(s) = eval_above(&mut ws, mid, best, &mut g)? else {
                continue;
            };
            if s > round_best {
                round_best = s;
                round_peak = mid;
            }
        }
        if round_best > best {
            best = round_best;
            peak = round_peak;
        }
        if round_best <= gamma {
            break;
        }
        if iterations == MAX_ITER {
            return Err(LtiError::NoConvergence {
                what: "H-infinity Hamiltonian iteration",
                iterations,
            });
        }
    }
    Ok((best, peak, iterations))
}

/// Successive parabolic interpolation (Brent 1973, *Algorithms for Minimization without
/// Derivatives*, ch. 5, without the golden-section safeguard) for the local maximum of
/// `f > 0` near `x0` (value `f0`) on `bounds = [lo, hi]`: it minimises `h = 1 / f^2`, which
/// near a single resonance `|G| ~ 1/|j w - p|` is exactly the parabola
/// `(w - Im p)^2 + (Re p)^2` (`width = |Re p|`), so the vertex of the parabola through
/// `x0` and `x0 -+ width / 2` is the peak after one step. Each step fits the parabola
/// `h(b) + B (x - b) + K (x - b)^2` through the three lowest points (`b` the lowest) and
/// evaluates its vertex `b - B / (2 K)`; it stops when the predicted decrease `B^2 / (4 K)`
/// is below `0.05 tol h(b)` (a relative gain in `f` below `0.025 tol`), after 40 steps, or
/// when the vertex coincides with an evaluated point. Returns the best evaluated
/// `(x, f(x))`, or `None` when the three points admit no convex parabola (then the caller
/// falls back to [`brent_max`]). Only attained values are returned, so a poor model costs
/// at most an extra Hamiltonian test, never a wrong norm.
fn parabolic_max<F>(
    f: &mut F,
    g: &mut DMatrix<Complex64>,
    (lo, hi): (f64, f64),
    (x0, f0): (f64, f64),
    width: f64,
    tol: f64,
) -> Result<Option<(f64, f64)>, LtiError>
where
    F: FnMut(f64, &mut DMatrix<Complex64>) -> Result<f64, LtiError>,
{
    let inv2 = |s: f64| {
        if s > 0.0 {
            1.0 / (s * s)
        } else {
            f64::INFINITY
        }
    };
    let mut best = (x0, f0);
    let mut pts = [(x0, inv2(f0)); 3];
    let d = 0.5 * width;
    let xl = if x0 - d > lo { x0 - d } else { 0.5 * (lo + x0) };
    for (slot, x) in [(1, xl), (2, (x0 + d).min(hi))] {
        let s = f(x, g)?;
        if s > best.1 {
            best = (x, s);
        }
        pts[slot] = (x, inv2(s));
    }
    for _ in 0..40 {
        pts.sort_by(|p, q| p.1.total_cmp(&q.1));
        let [(b, hb), (a, ha), (c, hc)] = pts;
        let sa = (ha - hb) / (a - b);
        let sc = (hc - hb) / (c - b);
        let curv = (sa - sc) / (a - c);
        let slope = sa - curv * (a - b);
        if !(curv > 0.0 && curv.is_finite() && slope.is_finite() && hb.is_finite()) {
            return Ok(None);
        }
        let u = (b - slope / (2.0 * curv)).clamp(lo, hi);
        let gain = slope * slope / (4.0 * curv);
        let coincides = pts
            .iter()
            .any(|&(x, _)| (u - x).abs() <= 1e-14 * u.abs().max(x.abs()));
        if gain <= 0.05 * tol * hb || coincides {
            break;
        }
        let s = f(u, g)?;
        if s > best.1 {
            best = (u, s);
        }
        pts[2] = (u, inv2(s));
    }
    Ok(Some(best))
}

/// Brent's method (golden section with parabolic steps, Numerical Recipes `brent`) for a
/// local maximum of `f > 0` on `[a, b]`, starting from the interior point `x0` with value
/// `f0`. It minimises `1 / f^2`, which near a single resonance `|G| ~ 1/|j w - p|` is exactly
/// the parabola `(w - Im p)^2 + (Re p)^2`, so the parabolic steps converge in a few
/// evaluations. Stops when the bracket is below about `4 xtol` or after 60 evaluations.
/// Returns the best `(x, f(x))` evaluated.
fn brent_max<F>(
    f: &mut F,
    g: &mut DMatrix<Complex64>,
    a: f64,
    x0: f64,
    f0: f64,
    b: f64,
    xtol: f64,
) -> Result<(f64, f64), LtiError>
where
    F: FnMut(f64, &mut DMatrix<Complex64>) -> Result<f64, LtiError>,
{
    const CGOLD: f64 = 0.381_966_011_250_105;
    let (mut a, mut b) = (a, b);
    let (mut x, mut w, mut v) = (x0, x0, x0);
    let inv2 = |s: f64| {
        if s > 0.0 {
            1.0 / (s * s)
        } else {
            f64::INFINITY
        }
    };
    let h0 = inv2(f0);
    let (mut fx, mut fw, mut fv) = (h0, h0, h0);
    let mut d: f64 = 0.0;
    let mut e: f64 = 0.0;
    for _ in 0..60 {
        let xm = 0.5 * (a + b);
        let tol1 = xtol + 1e-12 * x.abs();
        let tol2 = 2.0 * tol1;
        if (x - xm).abs() <= tol2 - 0.5 * (b - a) {
            break;
        }
        let mut golden = true;
        if e.abs() > tol1 {
            let r = (x - w) * (fx - fv);
            let mut q = (x - v) * (fx - fw);
            let mut p = (x - v) * q - (x - w) * r;
            q = 2.0 * (q - r);
            if q > 0.0 {
                p = -p;
            }
            q = q.abs();
            let etemp = e;
            e = d;
            if p.abs() < (0.5 * q * etemp).abs() && p > q * (a - x) && p < q * (b - x) {
                d = p / q;
                let u = x + d;
                if u - a < tol2 || b - u < tol2 {
                    d = if xm >= x { tol1 } else { -tol1 };
                }
                golden = false;
            }
        }
        if golden {
            e = if x >= xm { a - x } else { b - x };
            d = CGOLD * e;
        }
        let u = if d.abs() >= tol1 {
            x + d
        } else {
            x + if d >= 0.0 { tol1 } else { -tol1 }
        };
        let fu = inv2(f(u, g)?);
        if fu <= fx {
            if u >= x {
                a = x;
            } else {
                b = x;
            }
            (v, fv) = (w, fw);
            (w, fw) = (x, fx);
            (x, fx) = (u, fu);
        } else {
            if u < x {
                a = u;
            } else {
                b = u;
            }
            if fu <= fw || w == x {
                (v, fv) = (w, fw);
                (w, fw) = (u, fu);
            } else if fu <= fv || v == x || v == w {
                (v, fv) = (u, fu);
            }
        }
    }
    Ok((x, if fx.is_finite() { 1.0 / fx.sqrt() } else { 0.0 }))
}

/// Entries above `2^SCALE_TRIGGER` in magnitude, or an `A`, `B` or `C` whose largest entry
/// is below `2^-SCALE_TRIGGER`, switch on the power-of-two scaling (see the module doc).
const SCALE_TRIGGER: i32 = 100;

/// `round(log2 max |m_ij|)` over the nonzero entries, `None` for a zero matrix.
fn exp2_of(m: &DMatrix<f64>) -> Option<i32> {
    let amax = m.iter().fold(0.0f64, |acc, v| acc.max(v.abs()));
    (amax > 0.0 && amax.is_finite()).then(|| amax.log2().round() as i32)
}

/// `2^k` for `|k| <= 1022` (exact).
fn pow2(k: i32) -> f64 {
    f64::from_bits(((k.clamp(-1022, 1023) + 1023) as u64) << 52)
}

/// `x 2^k` in two exact steps (so `|k|` up to about 2000 stays in range).
fn ldexp(x: f64, k: i32) -> f64 {
    let h = k / 2;
    x * pow2(h) * pow2(k - h)
}

fn scale_mat(m: &mut DMatrix<f64>, k: i32) {
    if k != 0 {
        let h = k / 2;
        let (p, q) = (pow2(h), pow2(k - h));
        m.iter_mut().for_each(|v| *v = *v * p * q);
    }
}

/// Exponents of the power-of-two scaling: time `a` (even) and gain `g`.
#[derive(Debug, Clone, Copy)]
struct Scaling {
    a: i32,
    g: i32,
}

/// The scaled system and its exponents, or `None` when no entry exceeds
/// `2^SCALE_TRIGGER` and none of `A`, `B`, `C` is below `2^-SCALE_TRIGGER` (module doc). `time_scale` allows scaling `A` (continuous only).
fn scaled<T: TimeDomain>(sys: &StateSpace<T>, time_scale: bool) -> Option<(StateSpace<T>, Scaling)>
where
    StateSpace<T>: Clone,
{
    let ex = [&sys.a, &sys.b, &sys.c, &sys.d].map(exp2_of);
    // Large entries anywhere, or an `A`, `B` or `C` whose largest entry is tiny (a system on
    // a time scale of 1e-100 s, or a gain of 1e-100): an absolute test inside the kernels
    // (boundary poles, Hamiltonian imaginary axis) would misjudge it unscaled.
    let tiny = ex[..3].iter().flatten().any(|e| *e < -SCALE_TRIGGER);
    if !tiny && !ex.iter().flatten().any(|e| *e > SCALE_TRIGGER) {
        return None;
    }
    let mut s = sys.clone();
    let a = if time_scale {
        ex[0].map_or(0, |e| 2 * e.div_euclid(2))
    } else {
        0
    };
    scale_mat(&mut s.a, -a);
    scale_mat(&mut s.b, -a);
    let (eb, ec, ed) = (exp2_of(&s.b), exp2_of(&s.c), exp2_of(&s.d));
    let g = match (eb.zip(ec).map(|(b, c)| b + c), ed) {
        (Some(x), Some(y)) => x.max(y),
        (Some(x), None) | (None, Some(x)) => x,
        (None, None) => 0,
    };
    let mb = eb.unwrap_or(0);
    scale_mat(&mut s.b, -mb);
    scale_mat(&mut s.c, -(g - mb));
    scale_mat(&mut s.d, -g);
    Some((s, Scaling { a, g }))
}

fn finite(what: &'static str, value: f64) -> Result<f64, LtiError> {
    if value.is_finite() {
        Ok(value)
    } else {
        Err(LtiError::NonFiniteValue { what, value })
    }
}

fn hz(omega: f64) -> f64 {
    omega / (2.0 * std::f64::consts::PI)
}

impl StateSpace<Continuous> {
    /// H-infinity norm `sup_w sigma_max(G(j w))` of a stable system, relative tolerance
    /// [`HINF_DEFAULT_TOL`]. See [`Self::hinf_norm_tol`].
    ///
    /// # Errors
    /// As [`Self::hinf_norm_tol`].
    pub fn hinf_norm(&self) -> Result<HinfNorm, LtiError> {
        self.hinf_norm_tol(HINF_DEFAULT_TOL)
    }

    /// H-infinity norm with relative tolerance `tol`: the returned norm is attained at
    /// `peak_frequency_hz` and the true norm is at most `(1 + 2 tol)` times it
    /// (two-step Hamiltonian method, see the module doc).
    ///
    /// # Errors
    /// [`LtiError::Unstable`] for an unstable system (use [`Self::linf_norm`]),
    /// [`LtiError::InvalidArgument`] for a `tol` outside `(0, 0.5)`, [`LtiError::Eigen`],
    /// [`LtiError::NoConvergence`].
    pub fn hinf_norm_tol(&self, tol: f64) -> Result<HinfNorm, LtiError> {
        check_tol(tol)?;
        // One eigenvalue computation of A serves the stability check and the algorithm.
        let poles = self.poles()?;
        require_stable_poles(&self.time, &poles)?;
        self.linf_norm_with_poles(tol, &poles)
    }

    /// L-infinity norm `sup_w sigma_max(G(j w))` of a system with no pole on the imaginary
    /// axis (stable or not), relative tolerance `tol` (same algorithm as
    /// [`Self::hinf_norm_tol`]).
    ///
    /// # Errors
    /// [`LtiError::BoundaryPole`] for a pole on the imaginary axis (`|Re p| <= 1e-13 (r + |p|)`, `r` the spectral radius),
    /// plus the errors of [`Self::hinf_norm_tol`] other than `Unstable`.
    pub fn linf_norm(&self, tol: f64) -> Result<HinfNorm, LtiError> {
        check_tol(tol)?;
        let poles = self.poles()?;
        self.linf_norm_with_poles(tol, &poles)
    }

    fn linf_norm_with_poles(&self, tol: f64, poles: &[Complex64]) -> Result<HinfNorm, LtiError> {
        if let Some((s, sc)) = scaled(self, true) {
            let poles = s.poles()?;
            check_boundary(&s.time, &poles)?;
            let (norm, w, iterations) = hinf_core(&s, &poles, tol)?;
            return Ok(HinfNorm {
                norm: finite("H-infinity norm", ldexp(norm, sc.g))?,
                peak_frequency_hz: hz(ldexp(w, sc.a)),
                iterations,
            });
        }
        check_boundary(&self.time, poles)?;
        let (norm, w, iterations) = hinf_core(self, poles, tol)?;
        Ok(HinfNorm {
            norm,
            peak_frequency_hz: hz(w),
            iterations,
        })
    }

    /// H2 norm `sqrt(trace(C Wc C^T))` with the controllability Gramian
    /// `A Wc + Wc A^T + B B^T = 0` (stable, strictly proper: `D = 0`). Equals
    /// `sqrt(1/(2 pi) int trace(G(jw)^H G(jw)) dw)`.
    ///
    /// # Errors
    /// [`LtiError::NonzeroFeedthrough`] when `D != 0` (the norm is infinite),
    /// [`LtiError::Unstable`], and the errors of [`super::lyap()`].
    pub fn h2_norm(&self) -> Result<f64, LtiError> {
        let dn = self.d.norm();
        if dn > 0.0 {
            return Err(LtiError::NonzeroFeedthrough { d_norm: dn });
        }
        self.require_stable()?;
        if let Some((s, sc)) = scaled(self, true) {
            let h = s.h2_norm_unscaled()?;
            return finite("H2 norm", ldexp(h, sc.g + sc.a / 2));
        }
        self.h2_norm_unscaled()
    }

    fn h2_norm_unscaled(&self) -> Result<f64, LtiError> {
        // trace(C Wc C^T) is invariant under a state similarity; the balanced realization
        // keeps the Schur-based Lyapunov solve accurate on badly scaled systems.
        let (bal, _) = self.balanced();
        let wc = bal.controllability_gramian()?;
        finite(
            "H2 norm",
            (&bal.c * wc * bal.c.transpose()).trace().max(0.0).sqrt(),
        )
    }
}

impl StateSpace<Discrete> {
    /// H-infinity norm `max_theta sigma_max(G(exp(j theta)))` of a stable discrete system,
    /// relative tolerance [`HINF_DEFAULT_TOL`].
    ///
    /// # Errors
    /// As [`Self::hinf_norm_tol`].
    pub fn hinf_norm(&self) -> Result<HinfNorm, LtiError> {
        self.hinf_norm_tol(HINF_DEFAULT_TOL)
    }

    /// H-infinity norm of a stable discrete system with relative tolerance `tol`.
    ///
    /// Computed through the bilinear map `z = (1 + s)/(1 - s)`
    /// ([`StateSpace::bilinear_to_continuous`]), which maps the unit circle onto the
    /// imaginary axis (`w_c = tan(theta/2)`) and preserves the norm; the continuous two-step
    /// Hamiltonian method then runs, and the peak `theta = 2 atan(w_c)` is evaluated on the
    /// discrete system itself. `peak_frequency_hz = theta / (2 pi dt)`.
    ///
    /// # Errors
    /// [`LtiError::Unstable`] (any pole with `|z| >= 1`; use [`Self::linf_norm`]), and the
    /// errors of the continuous [`StateSpace::<Continuous>::hinf_norm_tol`].
    pub fn hinf_norm_tol(&self, tol: f64) -> Result<HinfNorm, LtiError> {
        check_tol(tol)?;
        self.require_stable()?;
        self.linf_norm(tol)
    }

    /// L-infinity norm on the unit circle of a discrete system with no pole on it (stable or
    /// not), relative tolerance `tol`, by the bilinear map described at
    /// [`Self::hinf_norm_tol`].
    ///
    /// # Errors
    /// [`LtiError::BoundaryPole`] for a pole on the unit circle, and the errors of
    /// [`Self::hinf_norm_tol`] other than `Unstable`.
    pub fn linf_norm(&self, tol: f64) -> Result<HinfNorm, LtiError> {
        check_tol(tol)?;
        if let Some((s, sc)) = scaled(self, false) {
            let h = s.linf_norm_unscaled(tol)?;
            return Ok(HinfNorm {
                norm: finite("H-infinity norm", ldexp(h.norm, sc.g))?,
                ..h
            });
        }
        self.linf_norm_unscaled(tol)
    }

    fn linf_norm_unscaled(&self, tol: f64) -> Result<HinfNorm, LtiError> {
        let poles = self.poles()?;
        check_boundary(&self.time, &poles)?;
        // balanced first so that the (I + A)^-1 of the bilinear map is computed accurately
        let sc = self.balanced().0.bilinear_to_continuous()?;
        let cpoles = sc.poles()?;
        let (norm_c, wc, iterations) = hinf_core(&sc, &cpoles, tol)?;
        let theta = 2.0 * wc.atan(); // wc = inf -> theta = pi
        let f = theta / (2.0 * std::f64::consts::PI * self.time.dt);
        let mut ws = FreqRespWorkspace::new(self);
        let mut g = DMatrix::zeros(self.noutputs(), self.ninputs());
        let norm = match ws.eval_hz(f, &mut g) {
            Ok(()) => sigma_max(&g)?.max(norm_c * (1.0 - 1e-14)),
            Err(_) => norm_c,
        };
        Ok(HinfNorm {
            norm,
            peak_frequency_hz: f,
            iterations,
        })
    }

    /// H2 norm `sqrt(trace(C Wc C^T + D D^T))` with `A Wc A^T - Wc + B B^T = 0` (stable).
    /// Equals `sqrt(sum_k ||h[k]||_F^2)` over the impulse response.
    ///
    /// # Errors
    /// [`LtiError::Unstable`], and the errors of [`super::dlyap()`].
    pub fn h2_norm(&self) -> Result<f64, LtiError> {
        self.require_stable()?;
        let (sys, g) = match scaled(self, false) {
            Some((s, sc)) => (s, sc.g),
            None => (self.clone(), 0),
        };
        let (bal, _) = sys.balanced();
        let wc = bal.controllability_gramian()?;
        let v = (&bal.c * wc * bal.c.transpose()).trace() + (&bal.d * bal.d.transpose()).trace();
        finite("H2 norm", ldexp(v.max(0.0).sqrt(), g))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn lightly_damped_oscillator_peak() {
        // G = w0^2 / (s^2 + 2 zeta w0 s + w0^2), peak 1/(2 zeta sqrt(1 - zeta^2)) at
        // w0 sqrt(1 - 2 zeta^2).
        let (w0, zeta) = (50.0f64, 0.01f64);
        let sys = StateSpace::<Continuous>::new(
            DMatrix::from_row_slice(2, 2, &[0.0, 1.0, -w0 * w0, -2.0 * zeta * w0]),
            DMatrix::from_row_slice(2, 1, &[0.0, w0 * w0]),
            DMatrix::from_row_slice(1, 2, &[1.0, 0.0]),
            DMatrix::zeros(1, 1),
        )
        .unwrap();
        let h = sys.hinf_norm().unwrap();
        let want = 1.0 / (2.0 * zeta * (1.0 - zeta * zeta).sqrt());
        assert!((h.norm - want).abs() < 1e-9 * want, "{} vs {want}", h.norm);
        let wpk = w0 * (1.0 - 2.0 * zeta * zeta).sqrt();
        assert!((h.peak_frequency_hz - hz(wpk)).abs() < 1e-4 * hz(wpk));
        // H2 of this system: w0 / (2 sqrt(zeta))... closed form w0^4 / (4 zeta w0^3) = w0/(4 zeta)
        let h2 = sys.h2_norm().unwrap();
        let want2 = (w0 / (4.0 * zeta)).sqrt();
        assert!((h2 - want2).abs() < 1e-10 * want2, "{h2} vs {want2}");
    }

    #[test]
    fn unstable_needs_linf() {
        // G = 1/(s - 1): |G(jw)| = 1/sqrt(1 + w^2), L-inf = 1 at w = 0.
        let sys = StateSpace::<Continuous>::new(
            DMatrix::from_element(1, 1, 1.0),
            DMatrix::from_element(1, 1, 1.0),
            DMatrix::from_element(1, 1, 1.0),
            DMatrix::zeros(1, 1),
        )
        .unwrap();
        assert!(matches!(sys.hinf_norm(), Err(LtiError::Unstable { .. })));
        let l = sys.linf_norm(1e-10).unwrap();
        assert!((l.norm - 1.0).abs() < 1e-12);
    }
}
