//! Interconnections of state-space systems and the MIMO loop transfer matrices of
//! Chen 2001 Sec. 4.1.
//!
//! All interconnections are exact state-space constructions (no cancellation, no
//! minimal-realization step): the state of the result is the stacked state of the parts.

use super::{LtiError, StateSpace, TimeDomain};
use nalgebra::DMatrix;
use num_complex::Complex64;

fn shape(what: String) -> LtiError {
    LtiError::Shape { what }
}

/// Block-diagonal stacking of two matrices.
fn blkdiag(a: &DMatrix<f64>, b: &DMatrix<f64>) -> DMatrix<f64> {
    let mut m = DMatrix::zeros(a.nrows() + b.nrows(), a.ncols() + b.ncols());
    m.view_mut((0, 0), a.shape()).copy_from(a);
    m.view_mut((a.nrows(), a.ncols()), b.shape()).copy_from(b);
    m
}

impl<T: TimeDomain> StateSpace<T> {
    /// Series connection `self` then `next`: `y = next(self(u))`, transfer matrix
    /// `G_next G_self`. State `[x_self; x_next]`.
    ///
    /// # Errors
    /// [`LtiError::Shape`] when `next.ninputs() != self.noutputs()`,
    /// [`LtiError::SampleTimeMismatch`].
    pub fn series(&self, next: &Self) -> Result<Self, LtiError> {
        self.time.check_compatible(&next.time)?;
        if next.ninputs() != self.noutputs() {
            return Err(shape(format!(
                "series: second system has {} inputs, first has {} outputs",
                next.ninputs(),
                self.noutputs()
            )));
        }
        let (n1, n2) = (self.nstates(), next.nstates());
        let mut a = blkdiag(&self.a, &next.a);
        a.view_mut((n1, 0), (n2, n1))
            .copy_from(&(&next.b * &self.c));
        let mut b = DMatrix::zeros(n1 + n2, self.ninputs());
        b.view_mut((0, 0), self.b.shape()).copy_from(&self.b);
        b.view_mut((n1, 0), (n2, self.ninputs()))
            .copy_from(&(&next.b * &self.d));
        let mut c = DMatrix::zeros(next.noutputs(), n1 + n2);
        c.view_mut((0, 0), (next.noutputs(), n1))
            .copy_from(&(&next.d * &self.c));
        c.view_mut((0, n1), next.c.shape()).copy_from(&next.c);
        let d = &next.d * &self.d;
        Self::from_parts(a, b, c, d, self.time)
    }

    /// Parallel connection: `y = self(u) + other(u)`. State `[x_self; x_other]`.
    ///
    /// # Errors
    /// [`LtiError::Shape`] when the input or output counts differ,
    /// [`LtiError::SampleTimeMismatch`].
    pub fn parallel(&self, other: &Self) -> Result<Self, LtiError> {
        self.time.check_compatible(&other.time)?;
        if self.ninputs() != other.ninputs() || self.noutputs() != other.noutputs() {
            return Err(shape(format!(
                "parallel: systems are {}x{} and {}x{} (outputs x inputs)",
                self.noutputs(),
                self.ninputs(),
                other.noutputs(),
                other.ninputs()
            )));
        }
        let a = blkdiag(&self.a, &other.a);
        let mut b = DMatrix::zeros(self.nstates() + other.nstates(), self.ninputs());
        b.view_mut((0, 0), self.b.shape()).copy_from(&self.b);
        b.view_mut((self.nstates(), 0), other.b.shape())
            .copy_from(&other.b);
        let mut c = DMatrix::zeros(self.noutputs(), self.nstates() + other.nstates());
        c.view_mut((0, 0), self.c.shape()).copy_from(&self.c);
        c.view_mut((0, self.nstates()), other.c.shape())
            .copy_from(&other.c);
        Self::from_parts(a, b, c, &self.d + &other.d, self.time)
    }

    /// Append (diagonal stacking): inputs `[u_self; u_other]`, outputs `[y_self; y_other]`,
    /// transfer matrix `diag(G_self, G_other)`.
    ///
    /// # Errors
    /// [`LtiError::SampleTimeMismatch`].
    pub fn append(&self, other: &Self) -> Result<Self, LtiError> {
        self.time.check_compatible(&other.time)?;
        Self::from_parts(
            blkdiag(&self.a, &other.a),
            blkdiag(&self.b, &other.b),
            blkdiag(&self.c, &other.c),
            blkdiag(&self.d, &other.d),
            self.time,
        )
    }

    /// Negative feedback: `y = G(r - H y)` with `G = self` in the forward path and
    /// `H = back` in the return path; transfer matrix `(I + G H)^{-1} G`. State
    /// `[x_G; x_H]`.
    ///
    /// With `E = (I + D_G D_H)^{-1}` the closed loop is
    /// `y = E (C_G x_G - D_G C_H x_H + D_G r)`, `u_G = r - C_H x_H - D_H y`, `u_H = y`.
    ///
    /// # Errors
    /// [`LtiError::Shape`] unless `back` is `m x p` for a `p x m` `self`;
    /// [`LtiError::NotWellPosed`] when `I + D_G D_H` is singular (smallest singular value
    /// below `1e-12`); [`LtiError::SampleTimeMismatch`].
    pub fn feedback(&self, back: &Self) -> Result<Self, LtiError> {
        self.time.check_compatible(&back.time)?;
        let (p, m) = (self.noutputs(), self.ninputs());
        if back.ninputs() != p || back.noutputs() != m {
            return Err(shape(format!(
                "feedback: forward system is {p}x{m}, return path is {}x{} (must be {m}x{p})",
                back.noutputs(),
                back.ninputs()
            )));
        }
        let (n1, n2) = (self.nstates(), back.nstates());
        let ipd = DMatrix::identity(p, p) + &self.d * &back.d;
        let sv = ipd.singular_values();
        let smin = sv.iter().copied().fold(f64::INFINITY, f64::min);
        let smax = sv.iter().copied().fold(0.0, f64::max);
        if smin.is_nan() || smin <= 1e-12 * smax.max(1.0) {
            return Err(LtiError::NotWellPosed { sigma_min: smin });
        }
        let e = ipd
            .try_inverse()
            .ok_or(LtiError::NotWellPosed { sigma_min: smin })?;
        // y = Cy x + Dy r
        let mut cy = DMatrix::zeros(p, n1 + n2);
        cy.view_mut((0, 0), (p, n1)).copy_from(&(&e * &self.c));
        cy.view_mut((0, n1), (p, n2))
            .copy_from(&(-(&e * &self.d * &back.c)));
        let dy = &e * &self.d;
        // u_G = Cu x + Du r
        let mut cu = -(&back.d * &cy);
        {
            let mut v = cu.view_mut((0, n1), (m, n2));
            v -= &back.c;
        }
        let du = DMatrix::identity(m, m) - &back.d * &dy;
        let mut a = blkdiag(&self.a, &back.a);
        {
            let mut top = a.view_mut((0, 0), (n1, n1 + n2));
            top += &self.b * &cu;
        }
        {
            let mut bot = a.view_mut((n1, 0), (n2, n1 + n2));
            bot += &back.b * &cy;
        }
        let mut b = DMatrix::zeros(n1 + n2, m);
        b.view_mut((0, 0), (n1, m)).copy_from(&(&self.b * &du));
        b.view_mut((n1, 0), (n2, m)).copy_from(&(&back.b * &dy));
        Self::from_parts(a, b, cy, dy, self.time)
    }

    /// Negative feedback with an identity return path: `(I + G)^{-1} G` (`G` square).
    ///
    /// # Errors
    /// As [`Self::feedback`]; [`LtiError::Shape`] when `self` is not square.
    pub fn feedback_unity(&self) -> Result<Self, LtiError> {
        let p = self.noutputs();
        if self.ninputs() != p {
            return Err(shape(format!(
                "unity feedback needs a square system, got {p}x{}",
                self.ninputs()
            )));
        }
        self.feedback(&Self::gain(DMatrix::identity(p, p), self.time)?)
    }
}

/// The loop transfer matrices of the closed loop of plant `P` and controller `K`
/// (Chen 2001 Fig. 4.1, negative feedback `u = -K y`):
///
/// | field | definition | Chen 2001 |
/// | --- | --- | --- |
/// | `li` | `L_i = K P` | eq. (4.1) |
/// | `lo` | `L_o = P K` | eq. (4.2) |
/// | `si` | `S_i = (I + L_i)^{-1}` | eq. (4.3) |
/// | `so` | `S_o = (I + L_o)^{-1}` | eq. (4.4) |
/// | `ti` | `T_i = L_i (I + L_i)^{-1} = I - S_i` | eq. (4.5) |
/// | `to` | `T_o = L_o (I + L_o)^{-1} = I - S_o` | eq. (4.6) |
///
/// Each is an exact (non-minimal) state-space realization with the state `[x_P; x_K]` or
/// `[x_K; x_P]`; all share the closed-loop poles.
#[derive(Debug, Clone, PartialEq)]
pub struct LoopTransfers<T> {
    /// Input loop transfer matrix `K P` (m x m, m = plant inputs).
    pub li: StateSpace<T>,
    /// Output loop transfer matrix `P K` (p x p, p = plant outputs).
    pub lo: StateSpace<T>,
    /// Input sensitivity `(I + K P)^{-1}`.
    pub si: StateSpace<T>,
    /// Output sensitivity `(I + P K)^{-1}`.
    pub so: StateSpace<T>,
    /// Input complementary sensitivity `K P (I + K P)^{-1}`.
    pub ti: StateSpace<T>,
    /// Output complementary sensitivity `P K (I + P K)^{-1}`.
    pub to: StateSpace<T>,
}

impl<T: TimeDomain> LoopTransfers<T> {
    /// Build `L_i, L_o, S_i, S_o, T_i, T_o` (Chen 2001 eqs. (4.1)-(4.6)) for plant `p`
    /// (p outputs x m inputs) and controller `k` (m outputs x p inputs).
    ///
    /// # Errors
    /// [`LtiError::Shape`] when the shapes do not chain, [`LtiError::NotWellPosed`] when
    /// `I + D_P D_K` is singular, [`LtiError::SampleTimeMismatch`].
    pub fn new(p: &StateSpace<T>, k: &StateSpace<T>) -> Result<Self, LtiError> {
        if k.ninputs() != p.noutputs() || k.noutputs() != p.ninputs() {
            return Err(shape(format!(
                "loop: plant is {}x{}, controller is {}x{} (must be {}x{})",
                p.noutputs(),
                p.ninputs(),
                k.noutputs(),
                k.ninputs(),
                p.ninputs(),
                p.noutputs()
            )));
        }
        let li = p.series(k)?;
        let lo = k.series(p)?;
        let eye_m = StateSpace::gain(DMatrix::identity(p.ninputs(), p.ninputs()), p.time)?;
        let eye_p = StateSpace::gain(DMatrix::identity(p.noutputs(), p.noutputs()), p.time)?;
        let si = eye_m.feedback(&li)?;
        let so = eye_p.feedback(&lo)?;
        let ti = li.feedback(&eye_m)?;
        let to = lo.feedback(&eye_p)?;
        Ok(Self {
            li,
            lo,
            si,
            so,
            ti,
            to,
        })
    }
}

/// Closed-loop poles of the negative-feedback loop of plant `p` and controller `k`
/// (`u = -K y`): the eigenvalues of the `A` matrix of `p.feedback(k)`, state `[x_P; x_K]`.
/// All transfer matrices of the loop (Chen 2001 eqs. (4.7)-(4.8)) share this `A`, so the
/// loop is internally stable iff these poles are stable (for stabilizable and detectable
/// realizations of `P` and `K`).
///
/// # Errors
/// As [`StateSpace::feedback`] and [`StateSpace::poles`].
pub fn closed_loop_poles<T: TimeDomain>(
    p: &StateSpace<T>,
    k: &StateSpace<T>,
) -> Result<Vec<Complex64>, LtiError> {
    p.feedback(k)?.poles()
}

/// Internal stability of the loop of `p` and `k`: every closed-loop pole
/// ([`closed_loop_poles`]) strictly inside the stable region. Returns the smallest
/// stability margin (`min -Re` or `min 1 - |z|`); positive means internally stable.
///
/// # Errors
/// As [`closed_loop_poles`].
pub fn internal_stability_margin<T: TimeDomain>(
    p: &StateSpace<T>,
    k: &StateSpace<T>,
) -> Result<f64, LtiError> {
    p.feedback(k)?.stability_margin()
}

#[cfg(test)]
mod tests {
    use super::super::Continuous;
    use super::*;

    fn first_order(pole: f64, gain: f64, d: f64) -> StateSpace<Continuous> {
        StateSpace::<Continuous>::new(
            DMatrix::from_element(1, 1, -pole),
            DMatrix::from_element(1, 1, 1.0),
            DMatrix::from_element(1, 1, gain),
            DMatrix::from_element(1, 1, d),
        )
        .unwrap()
    }

    fn g_at(sys: &StateSpace<Continuous>, s: Complex64) -> DMatrix<Complex64> {
        let mut g = DMatrix::zeros(0, 0);
        super::super::FreqRespWorkspace::new(sys)
            .eval_at(s, &mut g)
            .unwrap();
        g
    }

    #[test]
    fn siso_feedback_formula() {
        let g = first_order(1.0, 2.0, 0.5);
        let h = first_order(3.0, 1.0, 0.2);
        let cl = g.feedback(&h).unwrap();
        let s = Complex64::new(0.1, 0.7);
        let gs = g_at(&g, s)[(0, 0)];
        let hs = g_at(&h, s)[(0, 0)];
        let want = gs / (1.0 + gs * hs);
        assert!((g_at(&cl, s)[(0, 0)] - want).norm() < 1e-14);
    }

    #[test]
    fn not_well_posed_is_an_error() {
        let g =
            StateSpace::<Continuous>::gain(DMatrix::from_element(1, 1, 1.0), Continuous).unwrap();
        let h =
            StateSpace::<Continuous>::gain(DMatrix::from_element(1, 1, -1.0), Continuous).unwrap();
        assert!(matches!(g.feedback(&h), Err(LtiError::NotWellPosed { .. })));
    }
}
