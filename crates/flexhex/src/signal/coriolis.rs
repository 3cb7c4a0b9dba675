//! How wide may the excitation band be? The Appendix of Chen & McInroy bounds the energy of
//! the Coriolis term that the identification model `f_b = Mp p_u''` (eq. 15) neglects.
//!
//! Setting (Chen & McInroy, Appendix): two orthogonal struts of relaxed length `L` and stroke
//! `+-S` share a payload attachment point moving as `p(t) = A [x, y, z]^T`, `A = S / 2`, with
//! `x, y, z` band-limited white noises on `(-1, 1)` with standard deviation `sigma` and band
//! `[-W, W]` (rad/s). With `v_1 ~ [L, A y, A z]^T / L` (eq. 19) the measured acceleration is
//! `v_1^T p'' = A x'' + (A^2/L)(y'' y + z'' z)` and the neglected Coriolis term
//! `v_1'^T p' = (A^2/L)(y'^2 + z'^2)`. Bounding the energy `E_1` of the first from below
//! (eq. 24) and the energy `E_2` of the second from above (eq. 27) gives eq. (28):
//!
//! ```text
//! E2/E1 <= (A/L)^2 * L/(L - 4A) * 5 sigma^2 W^2 / (3 pi^2)
//! ```
//!
//! ## The paper's number, checked
//!
//! For the UW hexapod (L = 16 in, S = 0.025 in, W = 160 pi rad/s) the paper reports
//! `E2/E1 <= 0.0087` "with sigma = 1/3". Eq. (28) gives 0.0087 only with
//! `sigma^2 = 1/3`: 1/3 is the *variance* of the uniform distribution on (-1, 1), whose
//! standard deviation is `1/sqrt(3)` ([`SIGMA_UNIFORM`]). Taken literally, `sigma = 1/3`
//! gives 0.0029. Eq. (28) itself follows from eqs. (24) and (27) (checked term by term in
//! the tests); the slip is in the sentence that evaluates it.
//!
//! A second caveat, stated so nobody over-reads the bound: the Appendix models the spectra
//! as `|X(jw)| = sigma` on `|w| <= W`, which makes `sigma` carry a unit of time, and eq.
//! (28) then scales as `W^2` with `W` in rad/s. For a stationary band-limited process of
//! fixed amplitude the ratio of mean powers does not grow with the band at all: velocities
//! scale as `W`, accelerations as `W^2`, so `E[(y'^2 + z'^2)^2] / E[x''^2]` is
//! band-independent ([`energy_ratio_stationary`], about `(40/9) sigma^2 (A/L)^2` for flat
//! Gaussian spectra, 9e-7 for the UW hexapod). Eq. (28) is therefore a very conservative
//! design rule (four orders of magnitude above the expected value at 80 Hz) and is kept
//! here because it is the rule the paper used to choose its 80 Hz band.

use super::SignalError;
use std::f64::consts::PI;

/// Standard deviation of the uniform distribution on (-1, 1), `1/sqrt(3)`: the value of
/// `sigma` with which eq. (28) reproduces the paper's 0.0087 (see the module docs).
pub const SIGMA_UNIFORM: f64 = 0.577_350_269_189_625_8;

fn positive(name: &'static str, value: f64) -> Result<(), SignalError> {
    if value.is_finite() && value > 0.0 {
        Ok(())
    } else {
        Err(SignalError::Parameter {
            name,
            value,
            rule: "must be positive and finite",
        })
    }
}

fn check_geometry(length_m: f64, stroke_m: f64) -> Result<f64, SignalError> {
    positive("strut length", length_m)?;
    positive("stroke", stroke_m)?;
    let a = 0.5 * stroke_m;
    if length_m <= 4.0 * a {
        return Err(SignalError::Parameter {
            name: "stroke",
            value: stroke_m,
            rule: "eq. (28) needs L > 4A = 2 S (stroke much smaller than the strut length)",
        });
    }
    Ok(a)
}

/// The upper bound of Chen & McInroy eq. (28) on the energy ratio `E2/E1` of the neglected
/// Coriolis term to the measured strut-axis acceleration:
/// `(A/L)^2 * L/(L - 4A) * 5 sigma^2 W^2 / (3 pi^2)`, `A = stroke_m / 2`.
///
/// `length_m` is the relaxed strut length `L`, `stroke_m` the stroke `S` of `+-S` (same
/// unit as `L`), `band_rad_s` the excitation band `W` (rad/s), `sigma` the standard
/// deviation of the normalized displacements (see the module docs for the paper's value).
///
/// # Errors
/// [`SignalError::Parameter`] when a value is not positive and finite or `L <= 2 S`.
///
/// # Example
/// ```
/// use flexhex::signal::coriolis::{energy_ratio_bound, SIGMA_UNIFORM};
/// let inch = 0.0254;
/// let r = energy_ratio_bound(16.0 * inch, 0.025 * inch, 160.0 * std::f64::consts::PI,
///                            SIGMA_UNIFORM).unwrap();
/// assert!((r - 0.0087).abs() < 5e-5);
/// ```
pub fn energy_ratio_bound(
    length_m: f64,
    stroke_m: f64,
    band_rad_s: f64,
    sigma: f64,
) -> Result<f64, SignalError> {
    let a = check_geometry(length_m, stroke_m)?;
    positive("band W (rad/s)", band_rad_s)?;
    positive("sigma", sigma)?;
    let l = length_m;
    Ok(
        (a / l).powi(2) * l / (l - 4.0 * a) * 5.0 * sigma * sigma * band_rad_s * band_rad_s
            / (3.0 * PI * PI),
    )
}

/// The widest band `W` (rad/s) for which the eq. (28) bound stays at or below `ratio`:
/// `W = pi (L/A) sqrt(3 ratio (L - 4A) / (5 sigma^2 L))`. Divide by `2 pi` for hertz.
///
/// # Errors
/// [`SignalError::Parameter`] when a value is not positive and finite or `L <= 2 S`.
pub fn band_for_ratio(
    length_m: f64,
    stroke_m: f64,
    ratio: f64,
    sigma: f64,
) -> Result<f64, SignalError> {
    let a = check_geometry(length_m, stroke_m)?;
    positive("energy ratio", ratio)?;
    positive("sigma", sigma)?;
    let l = length_m;
    Ok(PI * (l / a) * (3.0 * ratio * (l - 4.0 * a) / (5.0 * sigma * sigma * l)).sqrt())
}

/// The expected power ratio of the Coriolis term to the strut-axis acceleration for
/// stationary, independent, Gaussian `x, y, z` with flat spectra on `[0, W]` and standard
/// deviation `sigma`, to first order in `A/L` (eq. 19 geometry):
/// `E[(A^2/L)^2 (y'^2 + z'^2)^2] / E[(A x'')^2] = (A/L)^2 * 8 (sigma^2 W^2/3)^2 / (sigma^2 W^4/5)
/// = (40/9) sigma^2 (A/L)^2`, independent of `W`. A dimensionally consistent companion of
/// [`energy_ratio_bound`] (see the module docs), not a bound.
///
/// # Errors
/// [`SignalError::Parameter`] when a value is not positive and finite or `L <= 2 S`.
pub fn energy_ratio_stationary(
    length_m: f64,
    stroke_m: f64,
    sigma: f64,
) -> Result<f64, SignalError> {
    let a = check_geometry(length_m, stroke_m)?;
    positive("sigma", sigma)?;
    Ok(40.0 / 9.0 * sigma * sigma * (a / length_m).powi(2))
}
