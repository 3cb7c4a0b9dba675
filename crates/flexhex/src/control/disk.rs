//! Disk margins of SISO and MIMO loops (Blight, Dailey & Gangsaas 1994; Seiler, Packard &
//! Gahinet 2020, "An introduction to disk margins"), computed as python-control's
//! `disk_margins` (python-control >= 0.10.1) does.
//!
//! For a loop `L(jw)` (square, `n x n`, negative feedback) and skew `sigma`, the disk margin at
//! frequency `w` is
//!
//! ```text
//! alpha(w) = 1 / mu_Delta( S(jw) + (sigma - 1)/2 I ),   S = (I + L)^-1
//! ```
//!
//! with `mu_Delta` the structured singular value for `n` independent complex scalar
//! perturbations (one per loop, "multi-loop" margin). For `n = 1` it is the magnitude. For
//! `n > 1` we compute, as SLICOT's AB13MD does, its standard upper bound
//! `inf_{D > 0 diagonal} sigma_max(D M D^-1)` (exact for `n <= 3`): an Osborne
//! (Frobenius) balancing start, then the smooth Schatten-`q` norms
//! `(sum_i sigma_i^q)^(1/q)` minimized over `log D` by BFGS for `q = 2, 4, ..., 2^24`
//! (continuation; `log sigma_max(e^X M e^-X)` is convex in `X`, Sezginer & Overton 1990),
//! whose minimum is within the factor `n^(1/q)` of the bound; the reported value is
//! `sigma_max` at the final scaling.
//!
//! Gain and phase margins from the disk (python-control's formulas):
//!
//! ```text
//! g_min = (1 - alpha (1 - sigma)/2) / (1 + alpha (1 + sigma)/2)
//! g_max = (1 + alpha (1 - sigma)/2) / (1 - alpha (1 + sigma)/2)
//! DGM = 20 log10 min(1/g_min, g_max) dB (inf when undefined)
//! DPM = acos((1 + g_min g_max)/(g_min + g_max)) deg (90 when g_max = inf, inf when |.| >= 1)
//! ```
//!
//! The worst case over the grid is the smallest `alpha`, the smallest DGM and the smallest DPM.

use super::ControlError;
use nalgebra::DMatrix;
use num_complex::Complex64;

/// Disk margin, disk-based gain and phase margins over a frequency grid.
#[derive(Debug, Clone, PartialEq)]
pub struct DiskMarginCurve {
    /// Angular frequencies (rad/s).
    pub omega: Vec<f64>,
    /// Disk margin `alpha(w)`.
    pub alpha: Vec<f64>,
    /// Disk-based gain margin (dB).
    pub gain_margin_db: Vec<f64>,
    /// Disk-based phase margin (deg).
    pub phase_margin_deg: Vec<f64>,
}

/// Worst-case disk margins over the grid.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct DiskMargins {
    /// Smallest disk margin `alpha`.
    pub alpha: f64,
    /// Frequency of the smallest `alpha` (rad/s).
    pub omega_alpha: f64,
    /// Smallest disk-based gain margin (dB).
    pub gain_margin_db: f64,
    /// Smallest disk-based phase margin (deg).
    pub phase_margin_deg: f64,
}

impl DiskMarginCurve {
    /// The worst case over the grid (infinite margins for an empty grid).
    pub fn worst(&self) -> DiskMargins {
        let mut k_alpha = None;
        for (k, a) in self.alpha.iter().enumerate() {
            if k_alpha.is_none_or(|j: usize| *a < self.alpha[j]) {
                k_alpha = Some(k);
            }
        }
        let min = |v: &[f64]| v.iter().copied().fold(f64::INFINITY, f64::min);
        DiskMargins {
            alpha: k_alpha.map_or(f64::INFINITY, |k| self.alpha[k]),
            omega_alpha: k_alpha.map_or(f64::NAN, |k| self.omega[k]),
            gain_margin_db: min(&self.gain_margin_db),
            phase_margin_deg: min(&self.phase_margin_deg),
        }
    }
}

/// `min` that propagates NaN (numpy's `minimum`).
fn np_min(a: f64, b: f64) -> f64 {
    if a.is_nan() || b.is_nan() {
        f64::NAN
    } else {
        a.min(b)
    }
}

/// Disk-based gain margin (dB) and phase margin (deg) of disk margin `alpha` with `skew`
/// (formulas in the module doc).
pub fn gain_phase_of_disk(alpha: f64, skew: f64) -> (f64, f64) {
    let g_min = (1.0 - 0.5 * alpha * (1.0 - skew)) / (1.0 + 0.5 * alpha * (1.0 + skew));
    let g_max = (1.0 + 0.5 * alpha * (1.0 - skew)) / (1.0 - 0.5 * alpha * (1.0 + skew));
    let mut dgm = 20.0 * np_min(1.0 / g_min, g_max).log10();
    if dgm.is_nan() {
        dgm = f64::INFINITY;
    }
    let dpm = if g_max.is_infinite() {
        90.0
    } else {
        let c = (1.0 + g_min * g_max) / (g_min + g_max);
        if c.abs() >= 1.0 {
            f64::INFINITY
        } else {
            c.acos().to_degrees()
        }
    };
    (dgm, dpm)
}

/// Singular values and vectors of `e^X M e^-X`, `X = diag(x)`.
fn scaled_svd(
    m: &DMatrix<Complex64>,
    x: &[f64],
) -> Option<(Vec<f64>, DMatrix<Complex64>, DMatrix<Complex64>)> {
    let n = m.nrows();
    let a = DMatrix::from_fn(n, n, |i, j| m[(i, j)] * (x[i] - x[j]).exp());
    let svd = a.try_svd(true, true, f64::EPSILON, 10_000)?;
    let u = svd.u?;
    let v = svd.v_t?.adjoint();
    Some((svd.singular_values.iter().copied().collect(), u, v))
}

/// `F_q(x) = log (sum_i sigma_i^q)^(1/q)` and its gradient
/// `dF/dx_k = sum_i w_i (|u_ik|^2 - |v_ik|^2)`, `w_i = sigma_i^q / sum_j sigma_j^q`.
fn schatten(m: &DMatrix<Complex64>, x: &[f64], q: f64) -> Option<(f64, Vec<f64>, f64)> {
    let (s, u, v) = scaled_svd(m, x)?;
    let s1 = s.iter().copied().fold(0.0, f64::max);
    if !(s1 > 0.0) {
        return Some((f64::NEG_INFINITY, vec![0.0; x.len()], 0.0));
    }
    let r: Vec<f64> = s.iter().map(|si| (si / s1).powf(q)).collect();
    let sum: f64 = r.iter().sum();
    let f = s1.ln() + sum.ln() / q;
    let n = x.len();
    let mut g = vec![0.0; n];
    for (i, ri) in r.iter().enumerate() {
        let w = ri / sum;
        if w < 1e-300 {
            continue;
        }
        for (k, gk) in g.iter_mut().enumerate() {
            *gk += w * (u[(k, i)].norm_sqr() - v[(k, i)].norm_sqr());
        }
    }
    Some((f, g, s1))
}

/// Osborne balancing of `|M|` (minimizes the Frobenius norm of `e^X M e^-X`, coordinate-wise).
fn osborne(m: &DMatrix<Complex64>) -> Vec<f64> {
    let n = m.nrows();
    let mut x = vec![0.0f64; n];
    for _ in 0..50 {
        let mut moved = 0.0f64;
        for i in 0..n {
            let (mut r, mut c) = (0.0, 0.0);
            for j in 0..n {
                if j != i {
                    r += m[(i, j)].norm_sqr() * (2.0 * (x[i] - x[j])).exp();
                    c += m[(j, i)].norm_sqr() * (2.0 * (x[j] - x[i])).exp();
                }
            }
            if r > 0.0 && c > 0.0 {
                let d = 0.25 * (c / r).ln();
                x[i] += d;
                moved = moved.max(d.abs());
            }
        }
        if moved < 1e-12 {
            break;
        }
    }
    x
}

/// The upper bound `inf_D sigma_max(D M D^-1)` of the structured singular value of `M` for
/// `n` complex scalar blocks (see the module doc).
///
/// # Errors
/// [`ControlError::Shape`] for a non-square matrix; [`ControlError::NonFinite`];
/// [`ControlError::Eigen`] when an SVD fails.
pub fn mu_upper_scalar_blocks(m: &DMatrix<Complex64>) -> Result<f64, ControlError> {
    let n = m.nrows();
    if m.ncols() != n {
        return Err(ControlError::Shape {
            what: format!("mu: matrix is {}x{}, must be square", n, m.ncols()),
        });
    }
    if let Some(v) = m.iter().find(|v| !(v.re.is_finite() && v.im.is_finite())) {
        return Err(ControlError::NonFinite {
            what: "matrix entry for mu".into(),
            value: if v.re.is_finite() { v.im } else { v.re },
        });
    }
    if n == 0 {
        return Ok(0.0);
    }
    if n == 1 {
        return Ok(m[(0, 0)].norm());
    }
    let fail = || ControlError::Eigen { n };
    let mut x = osborne(m);
    let mut best_x = x.clone();
    let mut best = scaled_svd(m, &x).ok_or_else(fail)?.0[0];
    let mut q = 2.0;
    while q <= 16_777_216.0 {
        // BFGS on F_q from x, inverse Hessian estimate h (n x n)
        let mut h = DMatrix::<f64>::identity(n, n);
        let (mut f, mut g, s1) = schatten(m, &x, q).ok_or_else(fail)?;
        if s1 < best {
            best = s1;
            best_x.clone_from(&x);
        }
        for _ in 0..200 {
            let gn = g.iter().fold(0.0f64, |a, v| a.max(v.abs()));
            if gn < 1e-14 {
                break;
            }
            let gv = nalgebra::DVector::from_column_slice(&g);
            let mut d = -(&h * &gv);
            let mut slope = d.dot(&gv);
            if !(slope < 0.0) {
                h = DMatrix::identity(n, n);
                d = -gv.clone();
                slope = d.dot(&gv);
            }
            let mut t = 1.0;
            let mut accepted = None;
            for _ in 0..60 {
                let xt: Vec<f64> = x.iter().zip(d.iter()).map(|(a, b)| a + t * b).collect();
                let (ft, gt, st) = schatten(m, &xt, q).ok_or_else(fail)?;
                if st < best {
                    best = st;
                    best_x.clone_from(&xt);
                }
                if ft <= f + 1e-4 * t * slope {
                    accepted = Some((xt, ft, gt));
                    break;
                }
                t *= 0.5;
            }
            let Some((xt, ft, gt)) = accepted else { break };
            let sv = nalgebra::DVector::from_iterator(n, xt.iter().zip(&x).map(|(a, b)| a - b));
            let yv = nalgebra::DVector::from_iterator(n, gt.iter().zip(&g).map(|(a, b)| a - b));
            let sy = sv.dot(&yv);
            let done = (f - ft).abs() <= 1e-16 * f.abs().max(1.0);
            x = xt;
            f = ft;
            g = gt;
            if sy > 1e-300 {
                let rho = 1.0 / sy;
                let eye = DMatrix::<f64>::identity(n, n);
                let a = &eye - &sv * yv.transpose() * rho;
                let b = &eye - &yv * sv.transpose() * rho;
                h = &a * &h * &b + &sv * sv.transpose() * rho;
            }
            if done {
                break;
            }
        }
        q *= 2.0;
    }
    let _ = best_x;
    Ok(best)
}

/// Disk margins of a (MIMO) loop `L` sampled on `omega` (rad/s), `l[k]` the `n x n` loop at
/// `omega[k]`, with `skew` (0: balanced, python-control's default). For `n = 1` this is the
/// single-loop disk margin.
///
/// # Errors
/// [`ControlError::Grid`] when the lengths differ; [`ControlError::Shape`] for non-square or
/// differently sized loops; [`ControlError::Singular`] when `I + L` is singular;
/// [`ControlError::NonFinite`] for a non-finite skew or entry.
pub fn disk_margins(
    l: &[DMatrix<Complex64>],
    omega: &[f64],
    skew: f64,
) -> Result<DiskMarginCurve, ControlError> {
    if !skew.is_finite() {
        return Err(ControlError::NonFinite {
            what: "skew".into(),
            value: skew,
        });
    }
    if l.len() != omega.len() {
        return Err(ControlError::Grid {
            why: format!("{} loop samples for {} frequencies", l.len(), omega.len()),
        });
    }
    let n = l.first().map_or(0, |m| m.nrows());
    let mut curve = DiskMarginCurve {
        omega: omega.to_vec(),
        alpha: Vec::with_capacity(l.len()),
        gain_margin_db: Vec::with_capacity(l.len()),
        phase_margin_deg: Vec::with_capacity(l.len()),
    };
    let eye = DMatrix::<Complex64>::identity(n, n);
    for lk in l {
        if lk.nrows() != n || lk.ncols() != n {
            return Err(ControlError::Shape {
                what: format!(
                    "loop sample is {}x{}, expected {n}x{n}",
                    lk.nrows(),
                    lk.ncols()
                ),
            });
        }
        let s = (&eye + lk)
            .try_inverse()
            .ok_or_else(|| ControlError::Singular {
                what: "I + L".into(),
            })?;
        let m = s + &eye * Complex64::new(0.5 * (skew - 1.0), 0.0);
        let alpha = 1.0 / mu_upper_scalar_blocks(&m)?;
        let (dgm, dpm) = gain_phase_of_disk(alpha, skew);
        curve.alpha.push(alpha);
        curve.gain_margin_db.push(dgm);
        curve.phase_margin_deg.push(dpm);
    }
    Ok(curve)
}

/// Loop-at-a-time (single-loop) disk margins of a MIMO loop: for each loop `i`, the disk
/// margin of loop `i` broken with the other loops closed, whose sensitivity is the diagonal
/// entry `S_ii` of `S = (I + L)^-1`: `alpha_i(w) = 1 / |S_ii + (sigma - 1)/2|`. Never
/// above the multi-loop margin's reciprocal bound: `mu >= |M_ii|`, so the multi-loop `alpha`
/// is at most every `alpha_i`.
///
/// # Errors
/// As [`disk_margins`].
pub fn loop_at_a_time(
    l: &[DMatrix<Complex64>],
    omega: &[f64],
    skew: f64,
) -> Result<Vec<DiskMarginCurve>, ControlError> {
    if l.len() != omega.len() {
        return Err(ControlError::Grid {
            why: format!("{} loop samples for {} frequencies", l.len(), omega.len()),
        });
    }
    let n = l.first().map_or(0, |m| m.nrows());
    let eye = DMatrix::<Complex64>::identity(n, n);
    let mut curves: Vec<DiskMarginCurve> = (0..n)
        .map(|_| DiskMarginCurve {
            omega: omega.to_vec(),
            alpha: Vec::new(),
            gain_margin_db: Vec::new(),
            phase_margin_deg: Vec::new(),
        })
        .collect();
    for lk in l {
        if lk.nrows() != n || lk.ncols() != n {
            return Err(ControlError::Shape {
                what: format!(
                    "loop sample is {}x{}, expected {n}x{n}",
                    lk.nrows(),
                    lk.ncols()
                ),
            });
        }
        let s = (&eye + lk)
            .try_inverse()
            .ok_or_else(|| ControlError::Singular {
                what: "I + L".into(),
            })?;
        for (i, c) in curves.iter_mut().enumerate() {
            let alpha = 1.0 / (s[(i, i)] + 0.5 * (skew - 1.0)).norm();
            let (dgm, dpm) = gain_phase_of_disk(alpha, skew);
            c.alpha.push(alpha);
            c.gain_margin_db.push(dgm);
            c.phase_margin_deg.push(dpm);
        }
    }
    Ok(curves)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn mu_of_diagonal_is_largest_entry() {
        let m = DMatrix::from_diagonal(&nalgebra::DVector::from_vec(vec![
            Complex64::new(0.3, 0.1),
            Complex64::new(-2.0, 1.0),
            Complex64::new(0.0, 0.5),
        ]));
        let mu = mu_upper_scalar_blocks(&m).unwrap();
        assert!((mu - 5f64.sqrt()).abs() < 1e-12, "{mu}");
    }

    #[test]
    fn mu_of_rank_one_is_spectral_radius() {
        // For M = a b^H the D-scaled bound equals sum_i |a_i b_i| (= mu).
        let a = [
            Complex64::new(1.0, 2.0),
            Complex64::new(-0.5, 0.1),
            Complex64::new(3.0, 0.0),
        ];
        let b = [
            Complex64::new(0.2, -0.3),
            Complex64::new(2.0, 1.0),
            Complex64::new(0.1, 0.1),
        ];
        let m = DMatrix::from_fn(3, 3, |i, j| a[i] * b[j].conj());
        let want: f64 = (0..3).map(|i| (a[i] * b[i].conj()).norm()).sum();
        let mu = mu_upper_scalar_blocks(&m).unwrap();
        assert!((mu - want).abs() <= 1e-6 * want, "{mu} vs {want}");
    }

    #[test]
    fn siso_disk_margin_of_unit_loop() {
        // L = 1: S = 1/2, alpha = 1/|S - 1/2| is infinite (skew 0)... use L = 2: S = 1/3
        let l = vec![DMatrix::from_element(1, 1, Complex64::new(2.0, 0.0))];
        let c = disk_margins(&l, &[1.0], 0.0).unwrap();
        // |1/3 - 1/2| = 1/6 -> alpha = 6
        assert!((c.alpha[0] - 6.0).abs() < 1e-12);
    }
}
