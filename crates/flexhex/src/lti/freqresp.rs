//! Frequency response, singular values over frequency, poles, stability and DC gain.
//!
//! `G(s) = C (s I - A)^{-1} B + D`, evaluated at `s = j 2 pi f` (continuous) or
//! `z = exp(j 2 pi f dt)` (discrete). [`FreqRespWorkspace`] first balances the system by an
//! exact diagonal state scaling ([`StateSpace::balanced`], module [`super::balance`]; without
//! it the orthogonal reduction of a badly scaled `A` loses the small entries), then reduces
//! `A` once to upper Hessenberg form `A = Q H Q^T` (orthogonal `Q`) so that
//! `G(s) = (C Q) (s I - H)^{-1} (Q^T B) + D`, and each frequency costs one Hessenberg LU
//! (`O(n^2)`) and triangular solves (`O(n^2 m)`), with no allocation per frequency.

use super::{LtiError, StateSpace, TimeDomain};
use nalgebra::{DMatrix, DVector, Hessenberg};
use num_complex::Complex64;

/// Reusable workspace for evaluating `G` at many points (Hessenberg form of `A` computed once).
/// The matrices are stored row-major so that the per-frequency Hessenberg LU and the
/// triangular solves run over contiguous rows.
#[derive(Debug, Clone)]
pub struct FreqRespWorkspace<T> {
    n: usize,
    m: usize,
    p: usize,
    /// Hessenberg form `H` of `A`, row-major n x n.
    h: Vec<f64>,
    /// `max |H_ij|` (the scale of the pole test).
    hmax: f64,
    /// `Q^T B`, row-major n x m.
    bq: Vec<Complex64>,
    /// `C Q`, row-major p x n.
    cq: Vec<Complex64>,
    /// `D`, row-major p x m.
    d: Vec<f64>,
    /// `s I - H` and its LU factors, row-major n x n.
    work: Vec<Complex64>,
    /// Right-hand sides / solution, row-major n x m.
    x: Vec<Complex64>,
    /// One row of accumulators (length m).
    acc: Vec<Complex64>,
    time: T,
}

/// The crate's one frequency-response type: a MIMO transfer matrix sampled on a frequency
/// grid, computed from a model ([`StateSpace::freqresp`], `coherence: None`) or estimated
/// from measured records (`crate::frf::h1`, with [`Coherence`]). Consumed by
/// `crate::decouple::coupling` and the robust tests of `crate::control::robust`.
#[derive(Debug, Clone, PartialEq)]
pub struct FreqResponse {
    /// Frequencies (Hz).
    pub freq_hz: Vec<f64>,
    /// `h[k]` is the p x m complex matrix `G` at `freq_hz[k]` (outputs x inputs; output
    /// units per input unit). An estimate is NaN at its [`Coherence::singular_bins`].
    pub h: Vec<DMatrix<Complex64>>,
    /// The coherence of an estimated response (`None` for a computed one).
    pub coherence: Option<Coherence>,
}

/// Coherence and averaging data of an estimated [`FreqResponse`] (Welch H1, module
/// `crate::frf`).
#[derive(Debug, Clone, PartialEq)]
pub struct Coherence {
    /// `ordinary[k][(i, j)]`: ordinary coherence of input `j` and output `i` at frequency `k`
    /// (0..=1; NaN where an auto spectrum is zero).
    pub ordinary: Vec<DMatrix<f64>>,
    /// `multiple[k][i]`: multiple coherence of output `i` with all inputs at frequency `k`.
    pub multiple: Vec<DVector<f64>>,
    /// Frequency indices where the input spectral matrix is numerically singular; `h` and
    /// `multiple` are NaN there.
    pub singular_bins: Vec<usize>,
    /// Number of averaged segments.
    pub segments: usize,
}

impl FreqResponse {
    /// A computed response (no coherence): `h[k]` at `freq_hz[k]`.
    pub fn new(freq_hz: Vec<f64>, h: Vec<DMatrix<Complex64>>) -> Self {
        Self {
            freq_hz,
            h,
            coherence: None,
        }
    }
    /// Number of outputs p (0 for an empty grid).
    pub fn noutputs(&self) -> usize {
        self.h.first().map_or(0, |g| g.nrows())
    }
    /// Number of inputs m (0 for an empty grid).
    pub fn ninputs(&self) -> usize {
        self.h.first().map_or(0, |g| g.ncols())
    }
    /// `G[output][input]` over frequency; empty for out-of-range indices.
    pub fn pair(&self, output: usize, input: usize) -> Vec<Complex64> {
        if output >= self.noutputs() || input >= self.ninputs() {
            return Vec::new();
        }
        self.h.iter().map(|g| g[(output, input)]).collect()
    }
    /// `20 log10 |G[output][input]|` over frequency (dB); empty for out-of-range indices.
    pub fn magnitude_db(&self, output: usize, input: usize) -> Vec<f64> {
        self.pair(output, input)
            .iter()
            .map(|c| 20.0 * c.norm().log10())
            .collect()
    }
    /// Phase of `G[output][input]` over frequency (degrees, in (-180, 180]).
    pub fn phase_deg(&self, output: usize, input: usize) -> Vec<f64> {
        self.pair(output, input)
            .iter()
            .map(|c| c.arg().to_degrees())
            .collect()
    }
    /// Ordinary coherence of (`output`, `input`) over frequency; NaN at every frequency for
    /// a computed response (no coherence), empty for out-of-range indices.
    pub fn ordinary_coherence(&self, output: usize, input: usize) -> Vec<f64> {
        if output >= self.noutputs() || input >= self.ninputs() {
            return Vec::new();
        }
        match &self.coherence {
            Some(c) => c.ordinary.iter().map(|g| g[(output, input)]).collect(),
            None => vec![f64::NAN; self.h.len()],
        }
    }
    /// Number of averaged segments of an estimate (0 for a computed response).
    pub fn segments(&self) -> usize {
        self.coherence.as_ref().map_or(0, |c| c.segments)
    }
    /// The response at the frequency indices `bins` only (coherence, if any, kept at those
    /// bins; `singular_bins` renumbered). Out-of-range indices are skipped.
    pub fn select(&self, bins: &[usize]) -> Self {
        let bins: Vec<usize> = bins.iter().copied().filter(|&k| k < self.h.len()).collect();
        Self {
            freq_hz: bins.iter().map(|&k| self.freq_hz[k]).collect(),
            h: bins.iter().map(|&k| self.h[k].clone()).collect(),
            coherence: self.coherence.as_ref().map(|c| Coherence {
                ordinary: bins
                    .iter()
                    .filter_map(|&k| c.ordinary.get(k).cloned())
                    .collect(),
                multiple: bins
                    .iter()
                    .filter_map(|&k| c.multiple.get(k).cloned())
                    .collect(),
                singular_bins: bins
                    .iter()
                    .enumerate()
                    .filter(|(_, k)| c.singular_bins.contains(k))
                    .map(|(n, _)| n)
                    .collect(),
                segments: c.segments,
            }),
        }
    }
}

/// Singular values of `G(j w)` over a frequency grid (sigma plot data): a different concept
/// from [`FreqResponse`] (real singular values per frequency, not the transfer matrix), the
/// output of [`StateSpace::sigma`].
#[derive(Debug, Clone, PartialEq)]
pub struct SigmaResponse {
    /// Frequencies (Hz).
    pub freq_hz: Vec<f64>,
    /// `sv[k]` holds the `min(p, m)` singular values at `freq_hz[k]`, largest first.
    pub sv: Vec<Vec<f64>>,
}

/// Largest singular value of a complex matrix (0 for an empty one): the crate's one
/// `sigma_max` (loop, sensitivity and weighted norms of Chen 2001 Ch. 4, H-infinity norms).
///
/// # Errors
/// [`LtiError::NonFiniteValue`] on a NaN/inf entry, [`LtiError::NoConvergence`] when the SVD
/// does not converge.
pub fn sigma_max(g: &DMatrix<Complex64>) -> Result<f64, LtiError> {
    Ok(singular_values(g)?.first().copied().unwrap_or(0.0))
}

fn log_spaced(lo: f64, hi: f64, n: usize, names: (&str, &str)) -> Result<Vec<f64>, LtiError> {
    if n < 2 || !(lo.is_finite() && hi.is_finite() && lo > 0.0 && hi > lo) {
        let (a, b) = names;
        return Err(LtiError::Grid {
            why: format!("log grid needs 0 < {a} < {b} and n >= 2, got {lo}, {hi}, {n}"),
        });
    }
    let (a, b) = (lo.ln(), hi.ln());
    Ok((0..n)
        .map(|k| (a + (b - a) * k as f64 / (n - 1) as f64).exp())
        .collect())
}

/// `n` logarithmically spaced frequencies from `lo_hz` to `hi_hz` (Hz), both included:
/// `f_k = exp(ln lo + (ln hi - ln lo) k / (n - 1))`.
///
/// # Errors
/// [`LtiError::Grid`] when `n < 2` or the bounds are not `0 < lo_hz < hi_hz` (finite).
pub fn log_grid_hz(lo_hz: f64, hi_hz: f64, n: usize) -> Result<Vec<f64>, LtiError> {
    log_spaced(lo_hz, hi_hz, n, ("lo_hz", "hi_hz"))
}

/// `n` logarithmically spaced angular frequencies from `w_min` to `w_max` (rad/s), both
/// included (the same spacing as [`log_grid_hz`]).
///
/// # Errors
/// [`LtiError::Grid`] when `n < 2` or the bounds are not `0 < w_min < w_max` (finite).
pub fn log_grid_rad(w_min: f64, w_max: f64, n: usize) -> Result<Vec<f64>, LtiError> {
    log_spaced(w_min, w_max, n, ("w_min", "w_max"))
}

/// Singular values of a complex matrix, largest first: the crate's one public `singular_values`
/// (a real matrix is a complex one with zero imaginary parts). Entries are checked finite
/// first: nalgebra's SVD panics ("Singular value was NaN") on non-finite input.
///
/// # Errors
/// [`LtiError::NonFiniteValue`] on a NaN/inf entry, [`LtiError::NoConvergence`] when the SVD
/// does not converge.
pub fn singular_values(g: &DMatrix<Complex64>) -> Result<Vec<f64>, LtiError> {
    if let Some(v) = g.iter().find(|v| !(v.re.is_finite() && v.im.is_finite())) {
        return Err(LtiError::NonFiniteValue {
            what: "matrix entry for singular_values",
            value: if v.re.is_finite() { v.im } else { v.re },
        });
    }
    if g.is_empty() {
        return Ok(Vec::new());
    }
    // Checked before nalgebra's SVD, which panics on a non-finite singular value.
    if let Some(v) = g.iter().find(|v| !(v.re.is_finite() && v.im.is_finite())) {
        return Err(LtiError::NonFiniteValue {
            what: "matrix entry for the SVD",
            value: if v.re.is_finite() { v.im } else { v.re },
        });
    }
    // Entries far from 1 are scaled by an exact power of two first (their squares would
    // overflow or underflow inside the SVD); the singular values scale back exactly.
    let amax = g.iter().fold(0.0f64, |m, v| m.max(v.norm()));
    if amax > 0.0 && amax.is_finite() && !(1e-100..=1e100).contains(&amax) {
        let k = amax.log2().round() as i32;
        let h = k / 2;
        let p = |e: i32| f64::from_bits(((e.clamp(-1022, 1023) + 1023) as u64) << 52);
        let (p1, p2) = (p(-h), p(-(k - h)));
        let gs = g.map(|v| v * p1 * p2);
        let mut s = singular_values(&gs)?;
        let (q1, q2) = (p(h), p(k - h));
        s.iter_mut().for_each(|x| *x = *x * q1 * q2);
        return Ok(s);
    }
    let svd = g
        .clone()
        .try_svd(false, false, f64::EPSILON, 10_000)
        .ok_or(LtiError::NoConvergence {
            what: "complex SVD",
            iterations: 10_000,
        })?;
    let mut s: Vec<f64> = svd.singular_values.iter().copied().collect();
    s.sort_by(|a, b| b.total_cmp(a));
    Ok(s)
}

impl<T: TimeDomain> FreqRespWorkspace<T> {
    /// Build the workspace for `sys`: balancing ([`StateSpace::balanced`], exact, `O(n^2)`
    /// per sweep) and one Hessenberg reduction (`O(n^3)`).
    pub fn new(sys: &StateSpace<T>) -> Self {
        Self::new_balanced(&sys.balanced().0)
    }

    /// Build the workspace for a system that is already balanced (no scaling applied).
    pub(crate) fn new_balanced(sys: &StateSpace<T>) -> Self {
        let n = sys.nstates();
        let m = sys.ninputs();
        let p = sys.noutputs();
        let (q, h) = if n > 0 {
            Hessenberg::new(sys.a.clone()).unpack()
        } else {
            (DMatrix::zeros(0, 0), DMatrix::zeros(0, 0))
        };
        let bq = q.transpose() * &sys.b;
        let cq = &sys.c * &q;
        let zero = Complex64::new(0.0, 0.0);
        let cplx = |v: f64| Complex64::new(v, 0.0);
        Self {
            n,
            m,
            p,
            hmax: h.amax(),
            h: (0..n * n).map(|k| h[(k / n, k % n)]).collect(),
            bq: (0..n * m).map(|k| cplx(bq[(k / m, k % m)])).collect(),
            cq: (0..p * n).map(|k| cplx(cq[(k / n, k % n)])).collect(),
            d: (0..p * m).map(|k| sys.d[(k / m, k % m)]).collect(),
            work: vec![zero; n * n],
            x: vec![zero; n * m],
            acc: vec![zero; m],
            time: sys.time,
        }
    }

    /// `G` at the complex point `s` (the Laplace variable, or `z` for a discrete system),
    /// written into `out` (p x m; resized only if its shape is wrong).
    ///
    /// # Errors
    /// [`LtiError::Singular`] when `s` is (numerically) an eigenvalue of `A`.
    pub fn eval_at(&mut self, s: Complex64, out: &mut DMatrix<Complex64>) -> Result<(), LtiError> {
        let (n, m, p) = (self.n, self.m, self.p);
        if out.shape() != (p, m) {
            *out = DMatrix::zeros(p, m);
        }
        // work = s I - H on and above the subdiagonal (the LU reads nothing below it),
        // x = Q^T B
        for i in 0..n {
            let wr = &mut self.work[i * n..(i + 1) * n];
            let hr = &self.h[i * n..(i + 1) * n];
            for j in i.saturating_sub(1)..n {
                wr[j] = Complex64::new(-hr[j], 0.0);
            }
            wr[i] += s;
        }
        self.x.copy_from_slice(&self.bq);
        let scale = self.hmax.max(s.norm()).max(f64::MIN_POSITIVE);
        // Hessenberg LU with partial pivoting between rows k and k+1.
        for k in 0..n {
            if k + 1 < n && self.work[(k + 1) * n + k].norm() > self.work[k * n + k].norm() {
                let (r0, r1) = self.work.split_at_mut((k + 1) * n);
                r0[k * n + k..].swap_with_slice(&mut r1[k..n]);
                let (x0, x1) = self.x.split_at_mut((k + 1) * m);
                x0[k * m..].swap_with_slice(&mut x1[..m]);
            }
            let piv = self.work[k * n + k];
            if piv.norm() <= 1e-14 * scale {
                return Err(LtiError::Singular {
                    what: format!("(s I - A) at s = {s}: s is a pole"),
                });
            }
            if k + 1 < n {
                let l = self.work[(k + 1) * n + k] / piv;
                if l != Complex64::new(0.0, 0.0) {
                    let (r0, r1) = self.work.split_at_mut((k + 1) * n);
                    for (a, &w) in r1[k + 1..n].iter_mut().zip(&r0[k * n + k + 1..]) {
                        *a -= l * w;
                    }
                    let (x0, x1) = self.x.split_at_mut((k + 1) * m);
                    for (a, &w) in x1[..m].iter_mut().zip(&x0[k * m..]) {
                        *a -= l * w;
                    }
                }
            }
        }
        // Back substitution U x = rhs, a row at a time (every entry sees the same
        // operations in the same order as a column-by-column solve).
        for i in (0..n).rev() {
            let (head, tail) = self.x.split_at_mut((i + 1) * m);
            let xi = &mut head[i * m..];
            self.acc.copy_from_slice(xi);
            let wr = &self.work[i * n..(i + 1) * n];
            for (xk, &wik) in tail.chunks_exact(m.max(1)).zip(&wr[i + 1..]) {
                for (a, &v) in self.acc.iter_mut().zip(xk) {
                    *a -= wik * v;
                }
            }
            let piv = wr[i];
            for (xv, &a) in xi.iter_mut().zip(&self.acc) {
                *xv = a / piv;
            }
        }
        // out = C Q x + D
        for i in 0..p {
            for (a, &dv) in self.acc.iter_mut().zip(&self.d[i * m..(i + 1) * m]) {
                *a = Complex64::new(dv, 0.0);
            }
            for (xk, &c) in self
                .x
                .chunks_exact(m.max(1))
                .zip(&self.cq[i * n..(i + 1) * n])
            {
                for (a, &v) in self.acc.iter_mut().zip(xk) {
                    *a += c * v;
                }
            }
            for (j, &a) in self.acc.iter().enumerate() {
                out[(i, j)] = a;
            }
        }
        Ok(())
    }

    /// `G` at frequency `f_hz` (Hz): `s = j 2 pi f` or `z = exp(j 2 pi f dt)`.
    ///
    /// # Errors
    /// As [`Self::eval_at`].
    pub fn eval_hz(&mut self, f_hz: f64, out: &mut DMatrix<Complex64>) -> Result<(), LtiError> {
        let s = self.time.eval_point(f_hz);
        self.eval_at(s, out)
    }
}

fn check_freqs(freqs_hz: &[f64]) -> Result<(), LtiError> {
    for &f in freqs_hz {
        if !f.is_finite() {
            return Err(LtiError::InvalidArgument {
                name: "frequency (Hz)",
                value: f,
                why: "must be finite",
            });
        }
    }
    Ok(())
}

impl<T: TimeDomain> StateSpace<T> {
    /// Frequency response `G(j 2 pi f)` (continuous) or `G(exp(j 2 pi f dt))` (discrete) on
    /// the grid `freqs_hz` (Hz).
    ///
    /// # Errors
    /// [`LtiError::InvalidArgument`] for a non-finite frequency, [`LtiError::Singular`] when
    /// a grid point is a pole.
    pub fn freqresp(&self, freqs_hz: &[f64]) -> Result<FreqResponse, LtiError> {
        check_freqs(freqs_hz)?;
        let mut ws = FreqRespWorkspace::new(self);
        let mut h = Vec::with_capacity(freqs_hz.len());
        for &f in freqs_hz {
            let mut g = DMatrix::zeros(self.noutputs(), self.ninputs());
            ws.eval_hz(f, &mut g)?;
            h.push(g);
        }
        Ok(FreqResponse::new(freqs_hz.to_vec(), h))
    }

    /// Singular values of the frequency response on the grid `freqs_hz` (Hz), largest first
    /// (sigma plot; Chen 2001 eqs. (4.9)-(4.14) use the largest and smallest).
    ///
    /// # Errors
    /// As [`Self::freqresp`], plus [`LtiError::NoConvergence`] from the SVD.
    pub fn sigma(&self, freqs_hz: &[f64]) -> Result<SigmaResponse, LtiError> {
        check_freqs(freqs_hz)?;
        let mut ws = FreqRespWorkspace::new(self);
        let mut g = DMatrix::zeros(self.noutputs(), self.ninputs());
        let mut sv = Vec::with_capacity(freqs_hz.len());
        for &f in freqs_hz {
            ws.eval_hz(f, &mut g)?;
            sv.push(singular_values(&g)?);
        }
        Ok(SigmaResponse {
            freq_hz: freqs_hz.to_vec(),
            sv,
        })
    }

    /// Poles: the eigenvalues of `A` (rad/s for continuous systems, `z` for discrete).
    ///
    /// # Errors
    /// [`LtiError::Eigen`] when the eigenvalue iteration fails.
    pub fn poles(&self) -> Result<Vec<Complex64>, LtiError> {
        Ok(crate::linalg::eigenvalues(&self.a)?)
    }

    /// Smallest stability margin over the poles: `min(-Re p)` (continuous) or
    /// `min(1 - |p|)` (discrete); `+inf` for a system without states.
    ///
    /// # Errors
    /// As [`Self::poles`].
    pub fn stability_margin(&self) -> Result<f64, LtiError> {
        Ok(self
            .poles()?
            .iter()
            .map(|&p| self.time.stability_margin(p))
            .fold(f64::INFINITY, f64::min))
    }

    /// Asymptotic stability: every pole has `Re < 0` (continuous) or `|z| < 1` (discrete).
    ///
    /// # Errors
    /// As [`Self::poles`].
    pub fn is_stable(&self) -> Result<bool, LtiError> {
        Ok(self.stability_margin()? > 0.0)
    }

    /// `Ok(())` if stable, else [`LtiError::Unstable`] with the offending measure.
    ///
    /// # Errors
    /// [`LtiError::Unstable`], [`LtiError::Eigen`].
    pub fn require_stable(&self) -> Result<(), LtiError> {
        require_margin::<T>(self.stability_margin()?)
    }
}

/// `Ok(())` for a positive stability margin, else [`LtiError::Unstable`] with the measure of
/// the time domain `T` (the one test behind every stability requirement in `lti`).
pub(crate) fn require_margin<T: TimeDomain>(margin: f64) -> Result<(), LtiError> {
    if margin > 0.0 {
        Ok(())
    } else {
        Err(LtiError::Unstable {
            measure: T::stability_measure(),
            value: T::measure_of_margin(margin),
            bound: T::stability_bound(),
        })
    }
}

impl StateSpace<super::Continuous> {
    /// DC gain `G(0) = D - C A^{-1} B` (p x m).
    ///
    /// # Errors
    /// [`LtiError::Singular`] when `A` is singular (a pole at `s = 0`).
    pub fn dcgain(&self) -> Result<DMatrix<f64>, LtiError> {
        if self.nstates() == 0 {
            return Ok(self.d.clone());
        }
        let x = self
            .a
            .clone()
            .lu()
            .solve(&self.b)
            .ok_or_else(|| LtiError::Singular {
                what: "A (pole at s = 0): DC gain is infinite".into(),
            })?;
        Ok(&self.d - &self.c * x)
    }
}

impl StateSpace<super::Discrete> {
    /// DC gain `G(1) = D + C (I - A)^{-1} B` (p x m).
    ///
    /// # Errors
    /// [`LtiError::Singular`] when `I - A` is singular (a pole at `z = 1`).
    pub fn dcgain(&self) -> Result<DMatrix<f64>, LtiError> {
        if self.nstates() == 0 {
            return Ok(self.d.clone());
        }
        let n = self.nstates();
        let x = (DMatrix::identity(n, n) - &self.a)
            .lu()
            .solve(&self.b)
            .ok_or_else(|| LtiError::Singular {
                what: "I - A (pole at z = 1): DC gain is infinite".into(),
            })?;
        Ok(&self.d + &self.c * x)
    }
}

#[cfg(test)]
mod tests {
    use super::super::{Continuous, Discrete};
    use super::*;

    #[test]
    fn first_order_lowpass() {
        // G = 1/(s+1)
        let sys = StateSpace::<Continuous>::new(
            DMatrix::from_element(1, 1, -1.0),
            DMatrix::from_element(1, 1, 1.0),
            DMatrix::from_element(1, 1, 1.0),
            DMatrix::zeros(1, 1),
        )
        .unwrap();
        let f = 1.0 / (2.0 * std::f64::consts::PI);
        let r = sys.freqresp(&[0.0, f]).unwrap();
        assert!((r.h[0][(0, 0)] - Complex64::new(1.0, 0.0)).norm() < 1e-15);
        let want = Complex64::new(1.0, 0.0) / Complex64::new(1.0, 1.0);
        assert!((r.h[1][(0, 0)] - want).norm() < 1e-15);
        assert_eq!(sys.dcgain().unwrap()[(0, 0)], 1.0);
        assert!(sys.is_stable().unwrap());
    }

    #[test]
    fn discrete_pole_outside_unit_circle_is_unstable() {
        let sys = StateSpace::<Discrete>::new(
            DMatrix::from_element(1, 1, 1.01),
            DMatrix::from_element(1, 1, 1.0),
            DMatrix::from_element(1, 1, 1.0),
            DMatrix::zeros(1, 1),
            0.1,
        )
        .unwrap();
        let e = sys.require_stable().unwrap_err();
        assert!(e.to_string().contains("max |pole| = 1.01"), "{e}");
    }

    #[test]
    fn hessenberg_eval_matches_direct_inverse() {
        let n = 7;
        let a = DMatrix::from_fn(n, n, |i, j| {
            ((i * 3 + j * 5) % 7) as f64 - 3.0 - (i == j) as u8 as f64 * 6.0
        });
        let b = DMatrix::from_fn(n, 2, |i, j| (i + 2 * j) as f64 * 0.1);
        let c = DMatrix::from_fn(3, n, |i, j| ((i + j) % 3) as f64);
        let d = DMatrix::from_fn(3, 2, |i, j| (i * j) as f64);
        let sys =
            StateSpace::<Continuous>::new(a.clone(), b.clone(), c.clone(), d.clone()).unwrap();
        let s = Complex64::new(0.3, 2.1);
        let mut g = DMatrix::zeros(0, 0);
        FreqRespWorkspace::new(&sys).eval_at(s, &mut g).unwrap();
        let ac = a.map(|v| Complex64::new(v, 0.0));
        let m = DMatrix::<Complex64>::identity(n, n) * s - ac;
        let want = c.map(|v| Complex64::new(v, 0.0))
            * m.try_inverse().unwrap()
            * b.map(|v| Complex64::new(v, 0.0))
            + d.map(|v| Complex64::new(v, 0.0));
        assert!((g - want).norm() < 1e-12);
    }
}
