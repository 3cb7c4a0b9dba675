//! SISO loop analysis on a frequency grid: gain and phase margins with their crossover
//! frequencies, peak sensitivity, closed-loop bandwidth.
//!
//! Conventions (as python-control's `stability_margins`): negative feedback, loop
//! `L(jw) = P(jw) K(jw)`; the gain margin is `1/|L|` where `L` crosses the negative real axis
//! (phase crossover); the phase margin is `arg L + 180 deg` (mod 360, in [-180, 180)) where
//! `|L| = 1` (gain crossover). With several crossings the reported gain margin is the one
//! closest to 1 in log scale and the phase margin the smallest in magnitude; all are kept in
//! [`Margins::gain_margins`] and [`Margins::phase_margins`].
//!
//! Under this convention a loop that crosses `|L| = 1` with a phase between 0 and +180 deg
//! (integral force feedback on a force sensor: `L ~ +90 deg`) shows a *negative* phase
//! margin while its closed loop is stable (python-control reports the same): judge
//! stability by the closed-loop poles ([`super::design::closed_loop_poles`]).
//!
//! The grid only brackets crossings; each bracket is refined by bisection on the loop
//! itself ([`margins`]) or on its log-frequency linear interpolant ([`margins_from_samples`],
//! for measured frequency responses). Crossings between two grid points that cancel (two
//! crossings inside one grid interval) are missed: use a grid fine enough for the loop.

use super::ControlError;
use num_complex::Complex64;

/// One crossing: frequency (rad/s) and the margin measured there.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Crossing {
    /// Crossover frequency (rad/s).
    pub omega: f64,
    /// Gain margin (ratio, not dB) or phase margin (deg).
    pub margin: f64,
}

/// Stability margins and closed-loop figures of a SISO loop.
#[derive(Debug, Clone, PartialEq)]
pub struct Margins {
    /// Gain margin (ratio); `f64::INFINITY` when the loop never crosses the negative real axis.
    pub gain_margin: f64,
    /// Phase crossover frequency of [`Margins::gain_margin`] (rad/s); `None` without one.
    pub phase_crossover: Option<f64>,
    /// Phase margin (deg); `f64::INFINITY` when `|L|` never crosses 1 on the grid.
    pub phase_margin_deg: f64,
    /// Gain crossover frequency of [`Margins::phase_margin_deg`] (rad/s); `None` without one.
    pub gain_crossover: Option<f64>,
    /// Peak sensitivity `Ms = max |1/(1+L)|`.
    pub peak_sensitivity: f64,
    /// Frequency of the peak sensitivity (rad/s).
    pub peak_sensitivity_omega: f64,
    /// Peak complementary sensitivity `Mt = max |L/(1+L)|`.
    pub peak_complementary: f64,
    /// Closed-loop bandwidth (rad/s): the first frequency where `|T| = |L/(1+L)|` falls 3 dB
    /// (a factor `10^(-3/20)`, as python-control's `bandwidth`) below its value at the lowest
    /// grid frequency; `None` if it never does.
    pub bandwidth: Option<f64>,
    /// Every phase crossover with its gain margin.
    pub gain_margins: Vec<Crossing>,
    /// Every gain crossover with its phase margin (deg).
    pub phase_margins: Vec<Crossing>,
}

impl Margins {
    /// Gain margin in dB (`20 log10`).
    pub fn gain_margin_db(&self) -> f64 {
        20.0 * self.gain_margin.log10()
    }
}

fn check_grid(omega: &[f64]) -> Result<(), ControlError> {
    if omega.len() < 2 {
        return Err(ControlError::Grid {
            why: format!("needs at least 2 frequencies, got {}", omega.len()),
        });
    }
    for (k, w) in omega.iter().enumerate() {
        if !(w.is_finite() && *w > 0.0) {
            return Err(ControlError::Grid {
                why: format!("omega[{k}] = {w} must be positive and finite"),
            });
        }
        if k > 0 && *w <= omega[k - 1] {
            return Err(ControlError::Grid {
                why: format!("omega[{k}] = {w} is not above omega[{}]", k - 1),
            });
        }
    }
    Ok(())
}

/// Bisection in log frequency for a sign change of `f` in `[lo, hi]`.
fn bisect(f: &dyn Fn(f64) -> f64, mut lo: f64, mut hi: f64) -> f64 {
    let mut flo = f(lo);
    for _ in 0..200 {
        let mid = (lo * hi).sqrt();
        if mid <= lo || mid >= hi {
            break;
        }
        let fm = f(mid);
        if fm == 0.0 {
            return mid;
        }
        if (fm < 0.0) == (flo < 0.0) {
            lo = mid;
            flo = fm;
        } else {
            hi = mid;
        }
        if hi / lo - 1.0 < 1e-15 {
            break;
        }
    }
    (lo * hi).sqrt()
}

/// Golden-section maximization of `f` over `[lo, hi]` in log frequency.
fn golden_max(f: &dyn Fn(f64) -> f64, lo: f64, hi: f64) -> (f64, f64) {
    let g = (5f64.sqrt() - 1.0) / 2.0;
    let (mut a, mut b) = (lo.ln(), hi.ln());
    let mut c = b - g * (b - a);
    let mut d = a + g * (b - a);
    let (mut fc, mut fd) = (f(c.exp()), f(d.exp()));
    for _ in 0..100 {
        if (b - a).abs() < 1e-13 {
            break;
        }
        if fc > fd {
            b = d;
            d = c;
            fd = fc;
            c = b - g * (b - a);
            fc = f(c.exp());
        } else {
            a = c;
            c = d;
            fc = fd;
            d = a + g * (b - a);
            fd = f(d.exp());
        }
    }
    let x = ((a + b) / 2.0).exp();
    (x, f(x))
}

/// Margins of the loop `l` (a function of angular frequency, rad/s, returning `L(jw)`),
/// bracketed on the grid `omega` (rad/s, increasing) and refined by bisection on `l`.
///
/// # Errors
/// [`ControlError::Grid`] for a grid that is too short, not increasing or not positive;
/// [`ControlError::NonFinite`] when `L` is not finite at a grid frequency.
pub fn margins(l: impl Fn(f64) -> Complex64, omega: &[f64]) -> Result<Margins, ControlError> {
    check_grid(omega)?;
    let vals: Vec<Complex64> = omega.iter().map(|w| l(*w)).collect();
    if let Some((k, v)) = vals
        .iter()
        .enumerate()
        .find(|(_, v)| !(v.re.is_finite() && v.im.is_finite()))
    {
        return Err(ControlError::NonFinite {
            what: format!("loop L(jw) at omega[{k}] = {} rad/s", omega[k]),
            value: if v.re.is_finite() { v.im } else { v.re },
        });
    }
    Ok(analyse(&l, omega, &vals))
}

/// Margins from frequency-response samples `values[k] = L(j omega[k])` (e.g. a measured
/// FRF times a compensator): crossings are located on the linear interpolant of `L` in
/// log frequency.
///
/// # Errors
/// As [`margins`], plus [`ControlError::Grid`] when the lengths differ.
pub fn margins_from_samples(omega: &[f64], values: &[Complex64]) -> Result<Margins, ControlError> {
    if omega.len() != values.len() {
        return Err(ControlError::Grid {
            why: format!(
                "omega has {} points but values has {}",
                omega.len(),
                values.len()
            ),
        });
    }
    check_grid(omega)?;
    let interp = |w: f64| -> Complex64 {
        let k = omega.partition_point(|x| *x <= w);
        let k = k.clamp(1, omega.len() - 1);
        let (w0, w1) = (omega[k - 1], omega[k]);
        let t = ((w / w0).ln() / (w1 / w0).ln()).clamp(0.0, 1.0);
        values[k - 1] * (1.0 - t) + values[k] * t
    };
    if let Some((k, v)) = values
        .iter()
        .enumerate()
        .find(|(_, v)| !(v.re.is_finite() && v.im.is_finite()))
    {
        return Err(ControlError::NonFinite {
            what: format!("loop sample values[{k}]"),
            value: if v.re.is_finite() { v.im } else { v.re },
        });
    }
    Ok(analyse(&interp, omega, values))
}

fn analyse(l: &dyn Fn(f64) -> Complex64, omega: &[f64], vals: &[Complex64]) -> Margins {
    let n = omega.len();
    // gain crossovers: ln|L| changes sign
    let lnmag = |w: f64| l(w).norm().ln();
    let mut phase_margins = Vec::new();
    let mut gain_margins = Vec::new();
    for k in 0..n - 1 {
        let (a, b) = (vals[k].norm().ln(), vals[k + 1].norm().ln());
        if a == 0.0 || (a < 0.0) != (b < 0.0) && b != 0.0 {
            let wc = if a == 0.0 {
                omega[k]
            } else {
                bisect(&lnmag, omega[k], omega[k + 1])
            };
            let deg = l(wc).arg().to_degrees();
            let pm = deg.rem_euclid(360.0) - 180.0;
            phase_margins.push(Crossing {
                omega: wc,
                margin: pm,
            });
        }
        let (ia, ib) = (vals[k].im, vals[k + 1].im);
        if ia == 0.0 || (ia < 0.0) != (ib < 0.0) && ib != 0.0 {
            let im = |w: f64| l(w).im;
            let w180 = if ia == 0.0 {
                omega[k]
            } else {
                bisect(&im, omega[k], omega[k + 1])
            };
            let v = l(w180);
            if v.re < 0.0 {
                gain_margins.push(Crossing {
                    omega: w180,
                    margin: 1.0 / v.norm(),
                });
            }
        }
    }
    // last grid point exactly on a crossing
    if let Some(v) = vals.last() {
        let w = omega[n - 1];
        if v.norm() == 1.0 {
            phase_margins.push(Crossing {
                omega: w,
                margin: v.arg().to_degrees().rem_euclid(360.0) - 180.0,
            });
        }
        if v.im == 0.0 && v.re < 0.0 {
            gain_margins.push(Crossing {
                omega: w,
                margin: 1.0 / v.norm(),
            });
        }
    }
    let gm = gain_margins
        .iter()
        .filter(|c| c.margin.is_finite())
        .min_by(|a, b| a.margin.ln().abs().total_cmp(&b.margin.ln().abs()));
    let pm = phase_margins
        .iter()
        .min_by(|a, b| a.margin.abs().total_cmp(&b.margin.abs()));
    // peak sensitivity, refined around the best grid point
    let sens = |w: f64| 1.0 / (1.0 + l(w)).norm();
    let comp = |w: f64| {
        let v = l(w);
        (v / (1.0 + v)).norm()
    };
    let refine_peak = |f: &dyn Fn(f64) -> f64, grid_vals: &[f64]| -> (f64, f64) {
        let (kmax, vmax) =
            grid_vals
                .iter()
                .enumerate()
                .fold((0, f64::NEG_INFINITY), |(ki, vi), (k, v)| {
                    if *v > vi { (k, *v) } else { (ki, vi) }
                });
        let lo = omega[kmax.saturating_sub(1)];
        let hi = omega[(kmax + 1).min(n - 1)];
        let (w, v) = golden_max(f, lo, hi);
        if v >= vmax {
            (w, v)
        } else {
            (omega[kmax], vmax)
        }
    };
    let s_grid: Vec<f64> = vals.iter().map(|v| 1.0 / (1.0 + v).norm()).collect();
    let t_grid: Vec<f64> = vals.iter().map(|v| (v / (1.0 + v)).norm()).collect();
    let (ms_w, ms) = refine_peak(&sens, &s_grid);
    let (_, mt) = refine_peak(&comp, &t_grid);
    // bandwidth: |T| drops 3 dB below |T(w0)|
    let t0 = t_grid[0];
    let thr = t0 * 10f64.powf(-3.0 / 20.0);
    let bandwidth = t_grid.iter().position(|t| *t < thr).map(|k| {
        if k == 0 {
            omega[0]
        } else {
            let f = |w: f64| comp(w) - thr;
            bisect(&f, omega[k - 1], omega[k])
        }
    });
    Margins {
        gain_margin: gm.map_or(f64::INFINITY, |c| c.margin),
        phase_crossover: gm.map(|c| c.omega),
        phase_margin_deg: pm.map_or(f64::INFINITY, |c| c.margin),
        gain_crossover: pm.map(|c| c.omega),
        peak_sensitivity: ms,
        peak_sensitivity_omega: ms_w,
        peak_complementary: mt,
        bandwidth,
        gain_margins,
        phase_margins,
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::lti::log_grid_rad as log_grid;

    #[test]
    fn integrator_loop_has_90_deg() {
        // L = 10/s: |L| = 1 at 10 rad/s, phase -90 -> PM 90, no phase crossover
        let m = margins(
            |w| Complex64::new(0.0, -10.0 / w),
            &log_grid(0.1, 1e3, 200).unwrap(),
        )
        .unwrap();
        assert!((m.gain_crossover.unwrap() - 10.0).abs() < 1e-9);
        assert!((m.phase_margin_deg - 90.0).abs() < 1e-9);
        assert!(m.gain_margin.is_infinite());
        // T = 10/(s+10): bandwidth 10 rad/s
        // |T| = 10/|jw + 10| = 10^(-3/20) at w = 10 sqrt(10^0.3 - 1)
        let bw = 10.0 * (10f64.powf(0.3) - 1.0).sqrt();
        assert!((m.bandwidth.unwrap() - bw).abs() < 1e-3);
    }

    #[test]
    fn third_order_gain_margin() {
        // L = k/(s+1)^3: phase -180 at w = sqrt 3, |L| = k/8 there, GM = 8/k
        let k = 2.0;
        let l = |w: f64| k / (Complex64::new(1.0, w)).powi(3);
        let m = margins(l, &log_grid(0.01, 100.0, 300).unwrap()).unwrap();
        assert!((m.phase_crossover.unwrap() - 3f64.sqrt()).abs() < 1e-9);
        assert!((m.gain_margin - 4.0).abs() < 1e-9);
        let ms = margins_from_samples(
            &log_grid(0.01, 100.0, 3000).unwrap(),
            &log_grid(0.01, 100.0, 3000)
                .unwrap()
                .iter()
                .map(|w| l(*w))
                .collect::<Vec<_>>(),
        )
        .unwrap();
        assert!((ms.gain_margin - 4.0).abs() < 1e-3);
    }

    #[test]
    fn bad_grid() {
        assert!(margins(|_| Complex64::new(1.0, 0.0), &[1.0, 1.0]).is_err());
    }
}
