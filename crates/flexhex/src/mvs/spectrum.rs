//! Target acceleration trajectories (sums of cosines from rest) and spectra: amplitude
//! spectra and the spectrum differences of Table 4. The paper's trajectories (the Sec. 5
//! test trajectory of Fig. 8, the Table 3 target spectrum and its units) are in
//! [`crate::reference::yang2016`].
//!
//! # Trajectories from rest
//!
//! A target acceleration `A cos(w t)` started at home from rest has
//! `q = A / w^2 (1 - cos w t)`, `q' = A / w sin w t`, `q'' = A cos w t` ([`CosineTrajectory`]).

use super::{AXIS_LABELS, MvsError};
use crate::Vector6;

/// One cosine component of a target acceleration: `amplitude cos(2 pi frequency_hz t)` on
/// coordinate `axis` (Yang's order; m/s^2 or rad/s^2).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CosineComponent {
    /// Coordinate index 0..5 in `[x, y, z, gamma, beta, alpha]`.
    pub axis: usize,
    /// Acceleration amplitude (m/s^2 or rad/s^2).
    pub amplitude: f64,
    /// Frequency (Hz).
    pub frequency_hz: f64,
}

/// A sum of cosine accelerations started at home from rest.
#[derive(Debug, Clone, PartialEq)]
pub struct CosineTrajectory {
    /// The components.
    pub components: Vec<CosineComponent>,
}

/// A reference point `(q_d, q_d', q_d'')` (Yang's order).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct RefPoint {
    /// `q_d` (m, rad).
    pub q: Vector6,
    /// `q_d'` (m/s, rad/s).
    pub qd: Vector6,
    /// `q_d''` (m/s^2, rad/s^2).
    pub qdd: Vector6,
}

/// A desired trajectory `t -> (q_d, q_d', q_d'')`.
pub trait Trajectory {
    /// The reference at time `t` (s).
    fn at(&self, t: f64) -> RefPoint;
}

impl Trajectory for CosineTrajectory {
    fn at(&self, t: f64) -> RefPoint {
        let mut r = RefPoint::default();
        for c in &self.components {
            let w = 2.0 * std::f64::consts::PI * c.frequency_hz;
            let (s, co) = (w * t).sin_cos();
            r.q[c.axis] += c.amplitude / (w * w) * (1.0 - co);
            r.qd[c.axis] += c.amplitude / w * s;
            r.qdd[c.axis] += c.amplitude * co;
        }
        r
    }
}

impl CosineTrajectory {
    /// Build from components, checking axes, finiteness and positive frequencies.
    ///
    /// # Errors
    /// [`MvsError::Parameter`] naming the offending field.
    pub fn new(components: Vec<CosineComponent>) -> Result<Self, MvsError> {
        for c in &components {
            if c.axis > 5 {
                return Err(MvsError::Parameter {
                    name: "axis",
                    value: c.axis as f64,
                    reason: "must be 0..5",
                });
            }
            if !(c.frequency_hz.is_finite() && c.frequency_hz > 0.0) {
                return Err(MvsError::Parameter {
                    name: "frequency_hz",
                    value: c.frequency_hz,
                    reason: "must be positive and finite",
                });
            }
            if !c.amplitude.is_finite() {
                return Err(MvsError::Parameter {
                    name: "amplitude",
                    value: c.amplitude,
                    reason: "must be finite",
                });
            }
        }
        Ok(CosineTrajectory { components })
    }

    /// The peak of `|q_d''|` per axis bounded by the sum of amplitudes.
    pub fn peak_acceleration(&self) -> Vector6 {
        let mut p = Vector6::zeros();
        for c in &self.components {
            p[c.axis] += c.amplitude.abs();
        }
        p
    }
}

/// The single-sided amplitude of `signal` (sampled every `dt` s) at `frequency_hz`:
/// `|2/N sum x_k exp(-i w k dt)|`. Exact (no leakage) for a sinusoid when the record holds
/// an integer number of its periods (rectangular window).
pub fn amplitude_at(signal: &[f64], dt: f64, frequency_hz: f64) -> f64 {
    let n = signal.len();
    if n == 0 {
        return 0.0;
    }
    let w = 2.0 * std::f64::consts::PI * frequency_hz * dt;
    // Rotating phasor, re-anchored every 1024 samples to bound rounding drift.
    let (mut re, mut im) = (0.0, 0.0);
    let (sd, cd) = w.sin_cos();
    let (mut c, mut s) = (1.0f64, 0.0f64);
    for (k, &x) in signal.iter().enumerate() {
        if k % 1024 == 0 {
            let (s0, c0) = (w * k as f64).sin_cos();
            c = c0;
            s = s0;
        }
        re += x * c;
        im -= x * s;
        let c_next = c * cd - s * sd;
        s = s * cd + c * sd;
        c = c_next;
    }
    2.0 * (re * re + im * im).sqrt() / n as f64
}

/// The amplitude spectrum of `signal` at bins `0, df, 2 df, ...` up to `f_max` with
/// `df = 1 / (N dt)`: `(frequencies_hz, amplitudes)`.
pub fn amplitude_spectrum(signal: &[f64], dt: f64, f_max: f64) -> (Vec<f64>, Vec<f64>) {
    let n = signal.len();
    if n == 0 || dt.is_nan() || dt <= 0.0 {
        return (Vec::new(), Vec::new());
    }
    let df = 1.0 / (n as f64 * dt);
    let bins = ((f_max / df).floor() as usize).min(n / 2);
    let freqs: Vec<f64> = (0..=bins).map(|k| k as f64 * df).collect();
    let amps = freqs
        .iter()
        .map(|&f| {
            let a = amplitude_at(signal, dt, f);
            if f == 0.0 { a / 2.0 } else { a }
        })
        .collect();
    (freqs, amps)
}

/// Spectrum comparison of achieved against target accelerations (Table 4).
#[derive(Debug, Clone, PartialEq)]
pub struct SpectrumComparison {
    /// Frequencies (Hz), rows.
    pub frequencies_hz: Vec<f64>,
    /// Target amplitudes `[row][axis]` (m/s^2, rad/s^2).
    pub target: Vec<[f64; 6]>,
    /// Achieved amplitudes `[row][axis]`.
    pub achieved: Vec<[f64; 6]>,
    /// `100 |achieved - target| / target` `[row][axis]` (%).
    pub difference_percent: Vec<[f64; 6]>,
}

impl SpectrumComparison {
    /// The largest difference (%) and where: `(value, row, axis)`.
    pub fn worst(&self) -> (f64, usize, usize) {
        let mut w = (0.0, 0, 0);
        for (r, row) in self.difference_percent.iter().enumerate() {
            for (a, &v) in row.iter().enumerate() {
                if v > w.0 {
                    w = (v, r, a);
                }
            }
        }
        w
    }

    /// Axis label of column `a`.
    pub fn axis_label(a: usize) -> &'static str {
        AXIS_LABELS[a.min(5)]
    }
}

/// Compare the amplitudes of `achieved[axis]` (records sampled every `dt`) with the
/// components of `target` at each of `frequencies_hz`.
///
/// # Errors
/// [`MvsError::Length`] if the six records differ in length or are empty;
/// [`MvsError::Parameter`] if a target amplitude is zero (no relative difference).
pub fn compare_spectra(
    target: &CosineTrajectory,
    achieved: &[Vec<f64>; 6],
    dt: f64,
    frequencies_hz: &[f64],
) -> Result<SpectrumComparison, MvsError> {
    let n = achieved[0].len();
    if n == 0 {
        return Err(MvsError::Length {
            what: "achieved record",
            expected: 1,
            got: 0,
        });
    }
    for r in achieved.iter() {
        if r.len() != n {
            return Err(MvsError::Length {
                what: "achieved record",
                expected: n,
                got: r.len(),
            });
        }
    }
    let mut out = SpectrumComparison {
        frequencies_hz: frequencies_hz.to_vec(),
        target: Vec::new(),
        achieved: Vec::new(),
        difference_percent: Vec::new(),
    };
    for &f in frequencies_hz {
        let mut t = [0.0; 6];
        for c in &target.components {
            if (c.frequency_hz - f).abs() < 1e-9 {
                t[c.axis] += c.amplitude;
            }
        }
        let mut a = [0.0; 6];
        let mut d = [0.0; 6];
        for axis in 0..6 {
            if t[axis] == 0.0 {
                return Err(MvsError::Parameter {
                    name: "target amplitude",
                    value: 0.0,
                    reason: "zero at a compared frequency",
                });
            }
            a[axis] = amplitude_at(&achieved[axis], dt, f);
            d[axis] = 100.0 * (a[axis] - t[axis].abs()).abs() / t[axis].abs();
        }
        out.target.push(t);
        out.achieved.push(a);
        out.difference_percent.push(d);
    }
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn amplitude_of_exact_periods() {
        let dt = 1e-4;
        let x: Vec<f64> = (0..10_000)
            .map(|k| {
                let t = k as f64 * dt;
                0.3 * (2.0 * std::f64::consts::PI * 10.0 * t).cos()
                    + 0.1 * (2.0 * std::f64::consts::PI * 50.0 * t + 0.4).sin()
            })
            .collect();
        assert!((amplitude_at(&x, dt, 10.0) - 0.3).abs() < 1e-12);
        assert!((amplitude_at(&x, dt, 50.0) - 0.1).abs() < 1e-12);
        assert!(amplitude_at(&x, dt, 100.0) < 1e-12);
    }

    #[test]
    fn trajectory_derivatives_consistent() {
        let tr = crate::reference::yang2016::sec5_trajectory();
        let h = 1e-5;
        let t = 0.3;
        let (a, b, c) = (tr.at(t - h), tr.at(t), tr.at(t + h));
        assert!(((c.q - a.q) / (2.0 * h) - b.qd).norm() < 1e-9);
        assert!(((c.qd - a.qd) / (2.0 * h) - b.qdd).norm() < 1e-7);
        let r0 = tr.at(0.0);
        assert!(r0.q.norm() == 0.0 && r0.qd.norm() == 0.0);
        assert!((r0.qdd[0] - 0.008).abs() < 1e-15);
    }
}
