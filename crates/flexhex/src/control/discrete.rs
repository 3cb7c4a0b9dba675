//! Tustin (bilinear) discretization into second-order sections, and SOS filtering.

use super::ControlError;
use super::compensator::{Biquad, Compensator};
pub use crate::signal::Sos;
use num_complex::Complex64;

/// Tustin substitution of one continuous section:
/// `s = c (1 - z^-1)/(1 + z^-1)` with `c = 2/dt`, or `c = wp / tan(wp dt / 2)` when
/// prewarping at `wp` (rad/s) so that `H_d(e^{j wp dt}) = H(j wp)` exactly.
///
/// For a second-order section `n2 s^2 + n1 s + n0` the z^-1-coefficients are
/// `[n2 c^2 + n1 c + n0, 2 (n0 - n2 c^2), n2 c^2 - n1 c + n0]`, for a first-order one
/// `[n1 c + n0, n0 - n1 c, 0]` (same for the denominator), normalized by the denominator's
/// first coefficient. This is what
/// `scipy.signal.cont2discrete((num, den), dt, method='bilinear')` computes (with
/// `c = 2/dt`).
///
/// # Errors
/// [`ControlError::Discretize`] when the normalizing coefficient vanishes (a continuous pole
/// at `s = c`) or the result is not finite.
pub fn tustin_biquad(b: &Biquad, c: f64) -> Result<Sos, ControlError> {
    // order of the section: substituting into a first-order (or constant) section with the
    // second-order formula would add a cancelling pole/zero pair at z = -1 (undamped at
    // Nyquist), so each order gets its own expansion.
    let order = if b.num[0] != 0.0 || b.den[0] != 0.0 {
        2
    } else if b.num[1] != 0.0 || b.den[1] != 0.0 {
        1
    } else {
        0
    };
    let map = |p: &[f64; 3]| match order {
        2 => {
            let c2 = c * c;
            [
                p[0] * c2 + p[1] * c + p[2],
                2.0 * (p[2] - p[0] * c2),
                p[0] * c2 - p[1] * c + p[2],
            ]
        }
        1 => [p[1] * c + p[2], p[2] - p[1] * c, 0.0],
        _ => [p[2], 0.0, 0.0],
    };
    let n = map(&b.num);
    let d = map(&b.den);
    let d0 = d[0];
    if d0 == 0.0 || !d0.is_finite() {
        return Err(ControlError::Discretize {
            why: format!(
                "denominator {:?} maps to a zero leading z-coefficient",
                b.den
            ),
        });
    }
    let sos = Sos {
        b: [n[0] / d0, n[1] / d0, n[2] / d0],
        a: [1.0, d[1] / d0, d[2] / d0],
    };
    if sos.b.iter().chain(sos.a.iter()).any(|v| !v.is_finite()) {
        return Err(ControlError::Discretize {
            why: format!("section {b:?} gives non-finite coefficients"),
        });
    }
    Ok(sos)
}

/// The Tustin constant `c` for sample period `dt` and optional prewarp frequency (rad/s).
///
/// # Errors
/// [`ControlError::Parameter`] when `dt <= 0` or the prewarp frequency is not in
/// `(0, pi/dt)` (the Nyquist frequency).
pub fn tustin_constant(dt: f64, prewarp: Option<f64>) -> Result<f64, ControlError> {
    if !(dt.is_finite() && dt > 0.0) {
        return Err(ControlError::Parameter {
            name: "dt".into(),
            value: dt,
            why: "must be positive and finite",
        });
    }
    match prewarp {
        None => Ok(2.0 / dt),
        Some(wp) => {
            if !(wp.is_finite() && wp > 0.0 && wp * dt < std::f64::consts::PI) {
                return Err(ControlError::Parameter {
                    name: "prewarp".into(),
                    value: wp,
                    why: "must lie in (0, pi/dt) rad/s (below Nyquist)",
                });
            }
            Ok(wp / (wp * dt / 2.0).tan())
        }
    }
}

/// A discrete compensator: a cascade of [`Sos`] with its sample period.
#[derive(Debug, Clone, PartialEq)]
pub struct DiscreteCompensator {
    /// Sections in signal order.
    pub sections: Vec<Sos>,
    /// Sample period (s).
    pub dt: f64,
}

impl Compensator {
    /// Tustin (bilinear) discretization, section by section (see [`tustin_biquad`]); with
    /// `prewarp = Some(w)` (rad/s) the response at `w` is matched exactly.
    ///
    /// # Errors
    /// As [`tustin_constant`] and [`tustin_biquad`].
    pub fn tustin(
        &self,
        dt: f64,
        prewarp: Option<f64>,
    ) -> Result<DiscreteCompensator, ControlError> {
        let c = tustin_constant(dt, prewarp)?;
        let sections = self
            .sections
            .iter()
            .map(|b| tustin_biquad(b, c))
            .collect::<Result<Vec<_>, _>>()?;
        Ok(DiscreteCompensator { sections, dt })
    }
}

impl DiscreteCompensator {
    /// `H(z)` at complex `z`.
    pub fn eval(&self, z: Complex64) -> Complex64 {
        self.sections
            .iter()
            .fold(Complex64::new(1.0, 0.0), |acc, s| acc * s.eval(z))
    }

    /// `H(e^{j w dt})` at angular frequency `w` (rad/s).
    pub fn freq(&self, w: f64) -> Complex64 {
        self.eval(Complex64::from_polar(1.0, w * self.dt))
    }

    /// Filter a whole signal from rest (zero initial state), direct form I, like
    /// `scipy.signal.sosfilt(sos, x)`. Written independently of the direct-form-II-transposed
    /// real-time code in [`super::realtime`] so each checks the other.
    pub fn filter(&self, x: &[f64]) -> Vec<f64> {
        sosfilt(&self.sections, x)
    }
}

/// Direct form I SOS filter of a whole signal from rest, like `scipy.signal.sosfilt`.
pub fn sosfilt(sections: &[Sos], x: &[f64]) -> Vec<f64> {
    let mut sig = x.to_vec();
    for s in sections {
        let (mut x1, mut x2, mut y1, mut y2) = (0.0, 0.0, 0.0, 0.0);
        for v in sig.iter_mut() {
            let x0 = *v;
            let y0 = s.b[0] * x0 + s.b[1] * x1 + s.b[2] * x2 - s.a[1] * y1 - s.a[2] * y2;
            x2 = x1;
            x1 = x0;
            y2 = y1;
            y1 = y0;
            *v = y0;
        }
    }
    sig
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn prewarp_matches_at_frequency() {
        let k = Compensator::notch(2.0 * std::f64::consts::PI * 800.0, 0.02, 0.4).unwrap();
        let w = 2.0 * std::f64::consts::PI * 800.0;
        let d = k.tustin(1.0 / 5000.0, Some(w)).unwrap();
        assert!((d.freq(w) - k.freq(w)).norm() < 1e-12);
        // without prewarp the notch is shifted: the response at w differs
        let d0 = k.tustin(1.0 / 5000.0, None).unwrap();
        assert!((d0.freq(w) - k.freq(w)).norm() > 1e-2);
    }

    #[test]
    fn dc_gain_preserved() {
        let k = Compensator::lead_lag(3.0, 10.0, 100.0)
            .unwrap()
            .then(&Compensator::lowpass2(2000.0, 0.7).unwrap());
        let d = k.tustin(1e-4, None).unwrap();
        assert!((d.eval(Complex64::new(1.0, 0.0)).re - 3.0).abs() < 1e-12);
    }
}
