//! Measurement data: the one record type that every experiment produces and every estimator
//! consumes, whether the experiment was simulated ([`crate::sim::run_experiment`]) or
//! recorded on the hardware (the CLI's CSV/NPY readers).
//!
//! | channel | meaning | unit |
//! | --- | --- | --- |
//! | `t` | sample time | s |
//! | `fm1..fm6` | motor (actuator) forces applied | N |
//! | `fb1..fb6` | base forces along the struts (Chen 2001 eq. 1.6) | N |
//! | `acc1..acc6` | strut-axis payload accelerations (`p_u''` of Chen & McInroy Sec. IV) | m/s^2 |
//!
//! Struts are numbered 1..6 in documents and files, 0..5 in code.
//!
//! * [`Record`]: a whole experiment in memory, column-major (one `Vec<f64>` per channel, as
//!   the FRF estimators take them), with the clip counts of the measurement chain when they
//!   are known.
//! * [`Sample`]: one row, for streaming a recording of any length through an estimator in
//!   constant memory ([`crate::identify::Gram::push_sample`]); [`Record::sample`] gives the
//!   rows of a record.
//!
//! * [`quality`]: clipping, dead channels, an SNR bound and the Welch segment length a
//!   record supports (the gates a measured record passes before identification).
//!
//! Simulation-only truth (noise-free signals, strut extensions) is not part of a record: it
//! is [`crate::sim::ExperimentTruth`], next to the record in [`crate::sim::Experiment`].

use crate::{Matrix6, Vector6};

pub mod quality;

/// Errors of a record: a channel it lacks or channels of unequal length.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum DataError {
    /// A channel a computation needs is absent (e.g. the motor forces for an FRF).
    #[error("the record has no {channel} channels: {needed_for}")]
    Missing {
        /// The channel group, e.g. `motor force (fm1..fm6)`.
        channel: &'static str,
        /// What needs it.
        needed_for: &'static str,
    },
    /// A channel's length differs from the record's.
    #[error("channel {channel} has {len} samples, the record has {expected}")]
    Length {
        /// The channel as files name it (`fb3`, `t`, ...).
        channel: String,
        /// Its length.
        len: usize,
        /// The record's length (`fb1`).
        expected: usize,
    },
    /// The sample rate is not positive and finite.
    #[error("sample rate rate_hz must be positive and finite, got {0}")]
    Rate(f64),
}

/// Saturation and clipping counts of an experiment, per strut/channel (1..6 in index order
/// 0..5): never silent. A simulated experiment always knows them; a measured record knows
/// them only if the recording system reports them (the CLI readers do not: `None`).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct ClipCounts {
    /// Samples whose force command was clipped by the DAC range.
    pub dac: [usize; 6],
    /// Samples whose base force (with noise) was clipped by the force ADC range.
    pub force_adc: [usize; 6],
    /// Samples whose acceleration (with noise) was clipped by the accelerometer ADC range.
    pub acc_adc: [usize; 6],
    /// Samples with the strut beyond its stroke, `|l - l_0| > stroke_m` (the plant has no end
    /// stop: these samples are physically invalid and must be discarded or the excitation
    /// lowered).
    pub stroke: [usize; 6],
    /// Largest `|l - l_0|` seen per strut (m).
    pub max_abs_extension_m: [f64; 6],
}

impl ClipCounts {
    /// All counts added up (DAC, ADCs and stroke).
    pub fn total(&self) -> usize {
        self.dac.iter().sum::<usize>()
            + self.force_adc.iter().sum::<usize>()
            + self.acc_adc.iter().sum::<usize>()
            + self.stroke.iter().sum::<usize>()
    }

    /// Stroke saturations added up over the struts.
    pub fn stroke_total(&self) -> usize {
        self.stroke.iter().sum()
    }
}

/// One sample (row) of a measurement.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Sample {
    /// Time (s), if the source has a time channel.
    pub t: Option<f64>,
    /// Motor forces `fm1..fm6` (N), if present.
    pub fm: Option<[f64; 6]>,
    /// Base forces `fb1..fb6` (N).
    pub fb: [f64; 6],
    /// Strut-axis accelerations `acc1..acc6` (m/s^2).
    pub acc: [f64; 6],
}

/// The record of one experiment, simulated or measured: per-sample columns of equal length
/// `n` (check with [`Record::validate`]).
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Record {
    /// Sample rate (Hz).
    pub rate_hz: f64,
    /// Sample times (s); `k / rate_hz` for a simulation or a file without a time channel.
    pub t: Vec<f64>,
    /// Motor forces applied (N), six channels of `n`; `None` when the recording has none
    /// (identification does not need them; FRFs and calibration do, see [`Record::fm`]).
    /// A simulator records the DAC's output for the command.
    pub fm: Option<[Vec<f64>; 6]>,
    /// Base forces (N), six channels of `n`.
    pub fb: [Vec<f64>; 6],
    /// Strut-axis accelerations (m/s^2), six channels of `n`.
    pub acc: [Vec<f64>; 6],
    /// Clipping and stroke saturation counts of the measurement chain: `Some` for a
    /// simulation, `None` when unknown (a measured file).
    pub clips: Option<ClipCounts>,
}

impl Record {
    /// Number of samples (the length of `fb1`).
    pub fn len(&self) -> usize {
        self.fb[0].len()
    }

    /// `true` when there are no samples.
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// The motor forces, or an error naming what needs them.
    ///
    /// # Errors
    /// [`DataError::Missing`] when the record has no motor forces.
    pub fn fm(&self, needed_for: &'static str) -> Result<&[Vec<f64>; 6], DataError> {
        self.fm.as_ref().ok_or(DataError::Missing {
            channel: "motor force (fm1..fm6)",
            needed_for,
        })
    }

    /// Sample `k` (`None` past the end); `t` and `fm` are `Some` when the record has them.
    pub fn sample(&self, k: usize) -> Option<Sample> {
        if k >= self.len() {
            return None;
        }
        let col = |c: &[Vec<f64>; 6]| -> [f64; 6] {
            std::array::from_fn(|i| c[i].get(k).copied().unwrap_or(f64::NAN))
        };
        Some(Sample {
            t: self.t.get(k).copied(),
            fm: self.fm.as_ref().map(col),
            fb: col(&self.fb),
            acc: col(&self.acc),
        })
    }

    /// Check the rate and that every channel has the record's length.
    ///
    /// # Errors
    /// [`DataError::Rate`], or [`DataError::Length`] naming the first channel that differs.
    pub fn validate(&self) -> Result<(), DataError> {
        if !(self.rate_hz.is_finite() && self.rate_hz > 0.0) {
            return Err(DataError::Rate(self.rate_hz));
        }
        let n = self.len();
        let check = |name: String, len: usize| {
            if len == n {
                Ok(())
            } else {
                Err(DataError::Length {
                    channel: name,
                    len,
                    expected: n,
                })
            }
        };
        check("t".into(), self.t.len())?;
        for i in 0..6 {
            check(format!("fb{}", i + 1), self.fb[i].len())?;
            check(format!("acc{}", i + 1), self.acc[i].len())?;
            if let Some(fm) = &self.fm {
                check(format!("fm{}", i + 1), fm[i].len())?;
            }
        }
        Ok(())
    }
}

/// Apply a constant 6x6 transform to six signal columns: `y[k] = T x[k]` for every sample
/// (e.g. `y = T_y f_b`, `u = T_u^-1 f_m` of a static decoupler, Chen & McInroy eq. 12).
/// Columns must have equal lengths (the first column's length is used; a shorter column
/// reads as zero).
// `k` walks the samples of six equally long columns.
#[allow(clippy::needless_range_loop)]
pub fn transform(t: &Matrix6, x: &[Vec<f64>; 6]) -> [Vec<f64>; 6] {
    let n = x[0].len();
    let mut out: [Vec<f64>; 6] = std::array::from_fn(|_| Vec::with_capacity(n));
    for k in 0..n {
        let y = t * Vector6::from_fn(|i, _| x[i].get(k).copied().unwrap_or(0.0));
        for (o, yi) in out.iter_mut().zip(y.iter()) {
            o.push(*yi);
        }
    }
    out
}
