//! Discretization: zero-order hold and Tustin (bilinear), and the inverse bilinear map used
//! by the discrete-time H-infinity norm.

use super::{Continuous, Discrete, LtiError, StateSpace};
use nalgebra::DMatrix;

fn check_dt(dt: f64) -> Result<(), LtiError> {
    if dt.is_finite() && dt > 0.0 {
        Ok(())
    } else {
        Err(LtiError::SampleTime(dt))
    }
}

impl StateSpace<Continuous> {
    /// Zero-order-hold discretization with sample period `dt` (s): the input is held
    /// constant over each sample, so the samples of the state are exact.
    ///
    /// `exp([[A, B], [0, 0]] dt) = [[Ad, Bd], [0, I]]`, `Cd = C`, `Dd = D`
    /// (the augmented-matrix exponential, nalgebra `exp`; equal to
    /// `scipy.signal.cont2discrete(method='zoh')`).
    ///
    /// # Errors
    /// [`LtiError::SampleTime`] when `dt` is not positive and finite, [`LtiError::NonFinite`]
    /// when the exponential overflows.
    pub fn c2d_zoh(&self, dt: f64) -> Result<StateSpace<Discrete>, LtiError> {
        check_dt(dt)?;
        let (n, m) = (self.nstates(), self.ninputs());
        let mut aug = DMatrix::zeros(n + m, n + m);
        aug.view_mut((0, 0), (n, n)).copy_from(&(&self.a * dt));
        aug.view_mut((0, n), (n, m)).copy_from(&(&self.b * dt));
        let e = if n + m > 0 { aug.exp() } else { aug };
        let ad = e.view((0, 0), (n, n)).into_owned();
        let bd = e.view((0, n), (n, m)).into_owned();
        StateSpace::<Discrete>::new(ad, bd, self.c.clone(), self.d.clone(), dt)
    }

    /// Tustin (bilinear) discretization with sample period `dt` (s), optionally prewarped
    /// so that the discrete response equals the continuous one exactly at `prewarp_hz`.
    ///
    /// `s = alpha (z - 1)/(z + 1)` with `alpha = 2/dt`, or with prewarp at `w = 2 pi f`,
    /// `alpha = w / tan(w dt / 2)`. With `h = 2/alpha` and `M = (I - (h/2) A)^{-1}`:
    /// `Ad = M (I + (h/2) A)`, `Bd = h M B`, `Cd = C M`, `Dd = D + (h/2) C M B`
    /// (the realization of `scipy.signal.cont2discrete(method='bilinear')` when unwarped).
    ///
    /// # Errors
    /// [`LtiError::SampleTime`]; [`LtiError::InvalidArgument`] when the prewarp frequency is
    /// not in `(0, 1/(2 dt))` (below Nyquist); [`LtiError::Singular`] when
    /// `I - (h/2) A` is singular (a pole at `s = alpha`).
    pub fn c2d_tustin(
        &self,
        dt: f64,
        prewarp_hz: Option<f64>,
    ) -> Result<StateSpace<Discrete>, LtiError> {
        check_dt(dt)?;
        let alpha = match prewarp_hz {
            None => 2.0 / dt,
            Some(f) => {
                if !(f.is_finite() && f > 0.0 && f < 0.5 / dt) {
                    return Err(LtiError::InvalidArgument {
                        name: "prewarp_hz",
                        value: f,
                        why: "must be positive and below the Nyquist frequency 1/(2 dt)",
                    });
                }
                let w = 2.0 * std::f64::consts::PI * f;
                w / (w * dt / 2.0).tan()
            }
        };
        let h = 2.0 / alpha;
        let n = self.nstates();
        let eye = DMatrix::<f64>::identity(n, n);
        let ima = &eye - &self.a * (h / 2.0);
        let lu = ima.clone().lu();
        let ad = lu
            .solve(&(&eye + &self.a * (h / 2.0)))
            .ok_or_else(|| LtiError::Singular {
                what: format!("I - A/alpha with alpha = {alpha} (Tustin)"),
            })?;
        let bd = lu.solve(&(&self.b * h)).ok_or_else(|| LtiError::Singular {
            what: format!("I - A/alpha with alpha = {alpha} (Tustin)"),
        })?;
        let cd = ima
            .transpose()
            .lu()
            .solve(&self.c.transpose())
            .ok_or_else(|| LtiError::Singular {
                what: format!("I - A/alpha with alpha = {alpha} (Tustin)"),
            })?
            .transpose();
        let dd = &self.d + &self.c * &bd * 0.5;
        StateSpace::<Discrete>::new(ad, bd, cd, dd, dt)
    }
}

impl StateSpace<Discrete> {
    /// The continuous system `Gc(s) = Gd((1 + s)/(1 - s))` (inverse bilinear map with unit
    /// scaling): the unit circle `z = exp(j theta)` maps onto the imaginary axis
    /// `s = j tan(theta/2)`, stable onto stable, so H-infinity and L-infinity norms are
    /// preserved. With `M = (I + A)^{-1}`: `Ac = M (A - I)`, `Bc = sqrt(2) M B`,
    /// `Cc = sqrt(2) C M`, `Dc = D - C M B`.
    ///
    /// # Errors
    /// [`LtiError::Singular`] when `A` has an eigenvalue at `z = -1`.
    pub fn bilinear_to_continuous(&self) -> Result<StateSpace<Continuous>, LtiError> {
        let n = self.nstates();
        let eye = DMatrix::<f64>::identity(n, n);
        let sing = || LtiError::Singular {
            what: "I + A (a pole at z = -1)".into(),
        };
        let m = (&eye + &self.a).try_inverse().ok_or_else(sing)?;
        let ac = &m * (&self.a - &eye);
        let r2 = std::f64::consts::SQRT_2;
        let bc = &m * &self.b * r2;
        let cc = &self.c * &m * r2;
        let dc = &self.d - &self.c * &m * &self.b;
        StateSpace::<Continuous>::new(ac, bc, cc, dc)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use num_complex::Complex64;

    fn osc() -> StateSpace<Continuous> {
        StateSpace::<Continuous>::new(
            DMatrix::from_row_slice(2, 2, &[0.0, 1.0, -100.0, -2.0]),
            DMatrix::from_row_slice(2, 1, &[0.0, 1.0]),
            DMatrix::from_row_slice(1, 2, &[1.0, 0.0]),
            DMatrix::zeros(1, 1),
        )
        .unwrap()
    }

    #[test]
    fn tustin_prewarp_matches_at_the_prewarp_frequency() {
        let sys = osc();
        let dt = 0.02;
        let f = 1.3;
        let d = sys.c2d_tustin(dt, Some(f)).unwrap();
        let gc = sys.freqresp(&[f]).unwrap().h[0][(0, 0)];
        let gd = d.freqresp(&[f]).unwrap().h[0][(0, 0)];
        assert!((gc - gd).norm() < 1e-12 * gc.norm(), "{gc} {gd}");
        // Without prewarp it differs there.
        let g0 = sys.c2d_tustin(dt, None).unwrap().freqresp(&[f]).unwrap().h[0][(0, 0)];
        assert!((gc - g0).norm() > 1e-6 * gc.norm());
    }

    #[test]
    fn bilinear_map_preserves_the_circle() {
        let d = osc().c2d_zoh(0.01).unwrap();
        let c = d.bilinear_to_continuous().unwrap();
        let theta: f64 = 0.4;
        let f_d = theta / (2.0 * std::f64::consts::PI * 0.01);
        let f_c = (theta / 2.0).tan() / (2.0 * std::f64::consts::PI);
        let gd: Complex64 = d.freqresp(&[f_d]).unwrap().h[0][(0, 0)];
        let gc: Complex64 = c.freqresp(&[f_c]).unwrap().h[0][(0, 0)];
        assert!((gd - gc).norm() < 1e-12 * gd.norm());
    }
}
