//! Yang 2016 Sec. 6.3 (Figs. 10-11): the gain cases `K_i = K_P = diag(k)` for
//! `k = -10, 100, 6672` (`Lambda = diag(20)`, `K_r = diag(15)`), Table 3 trajectory, on the
//! full nonlinear plant ([`super::mvs_tracking`]), under every reading of the controller.
//!
//! **Default reading** (the one that reproduces Figs. 10, 11 and the final tracking, and the
//! controller of `yang2016-table4`): gains at the acceleration level through the model
//! inertia ([`GainScaling::ModelInertia`], `F_q = F_m + M^ (K_P r + K_i int r) + tau_r`), the
//! boundary-layer robust term `K_r sat(r/phi)` with the balance condition `phi = K_r /
//! (Lambda M^_ii)`, controller model offset +25 %. The alternatives: eq. (72) as printed
//! (absolute gains), the robust term off (`K_r = 0`), the printed `K_r sgn(r)`, a 5 kHz
//! boundary layer, and a -25 % model. Every case carries the prediction of the loop
//! linearized about home next to the simulated outcome.

use super::mvs_tracking::{self, RobustChoice, TrackOutcome};
use super::{NoProgress, Progress, ScenarioError};
use crate::mvs::MvsParams;
use crate::mvs::control::GainScaling;
use crate::reference::yang2016;

/// One variant of the robust term.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RobustVariant {
    /// Its name (`boundary-layer`, `none`, `sign`, `boundary-layer-5khz`).
    pub name: &'static str,
    /// The robust term.
    pub robust: RobustChoice,
    /// The boundary layer's bandwidth (Hz); `None` = the balance condition.
    pub layer_bandwidth_hz: Option<f64>,
}

/// The four robust-term variants of the study.
pub const ROBUST_VARIANTS: [RobustVariant; 4] = [
    RobustVariant {
        name: "boundary-layer",
        robust: RobustChoice::BoundaryLayer,
        layer_bandwidth_hz: None,
    },
    RobustVariant {
        name: "none",
        robust: RobustChoice::None,
        layer_bandwidth_hz: None,
    },
    RobustVariant {
        name: "sign",
        robust: RobustChoice::Sign,
        layer_bandwidth_hz: None,
    },
    RobustVariant {
        name: "boundary-layer-5khz",
        robust: RobustChoice::BoundaryLayer,
        layer_bandwidth_hz: Some(5000.0),
    },
];

/// Settings of the gain study: every combination of scaling x offset x gain x robust
/// variant, in that nesting order.
#[derive(Debug, Clone, PartialEq)]
pub struct Options {
    /// The plant's parameters (default: Yang 2016 Tables 1-2).
    pub params: MvsParams,
    /// The gain units (default: model inertia, then absolute).
    pub scalings: Vec<GainScaling>,
    /// The controller model offsets (default: +0.25, -0.25).
    pub offsets: Vec<f64>,
    /// The gains `k` (default: [`yang2016::GAIN_CASES`]).
    pub gains: Vec<f64>,
    /// The robust-term variants (default: [`ROBUST_VARIANTS`]).
    pub robust_variants: Vec<RobustVariant>,
    /// Controller sample rate (Hz); default 100 kHz.
    pub sample_rate_hz: f64,
    /// Simulated time of each case (s); default 0.5.
    pub duration_s: f64,
    /// Decimation of the Figs. 10-11 traces (every n-th sample); default 20.
    pub trace_stride: usize,
}

impl Default for Options {
    fn default() -> Self {
        Options {
            params: yang2016::params(),
            scalings: vec![GainScaling::ModelInertia, GainScaling::Absolute],
            offsets: vec![yang2016::MODEL_OFFSET, -yang2016::MODEL_OFFSET],
            gains: yang2016::GAIN_CASES.to_vec(),
            robust_variants: ROBUST_VARIANTS.to_vec(),
            sample_rate_hz: 100_000.0,
            duration_s: 0.5,
            trace_stride: 20,
        }
    }
}

/// One gain case and its outcome.
#[derive(Debug, Clone, PartialEq)]
pub struct GainCase {
    /// Whether this case is the default reading (model-inertia gains, positive offset,
    /// balance-condition boundary layer).
    pub default_reading: bool,
    /// The robust-term variant.
    pub variant: RobustVariant,
    /// The tracking settings of the case.
    pub options: mvs_tracking::Options,
    /// What the run found.
    pub outcome: TrackOutcome,
}

/// A decimated time trace of one axis: target and achieved acceleration.
#[derive(Debug, Clone, PartialEq)]
pub struct AxisTrace {
    /// Time (s).
    pub t: Vec<f64>,
    /// Target `q_d''` (m/s^2 or rad/s^2).
    pub desired: Vec<f64>,
    /// Achieved `q''`.
    pub achieved: Vec<f64>,
}

/// The result of the gain study.
#[derive(Debug, Clone, PartialEq)]
pub struct GainStudy {
    /// The cases, in the nesting order of [`Options`].
    pub cases: Vec<GainCase>,
    /// Fig. 10: `k = -10` under the default reading, angular acceleration about x.
    pub fig10: Option<AxisTrace>,
    /// Fig. 11: `k = 100` under the default reading, angular acceleration about z.
    pub fig11: Option<AxisTrace>,
}

/// Run the gain study (one progress unit per case).
///
/// # Errors
/// As [`mvs_tracking::run`] for any case; [`ScenarioError::Option`] for a zero trace stride.
pub fn run(o: &Options, progress: &dyn Progress) -> Result<GainStudy, ScenarioError> {
    if o.trace_stride == 0 {
        return Err(ScenarioError::option("trace_stride", "0 must be positive"));
    }
    let total = o.scalings.len() * o.offsets.len() * o.gains.len() * o.robust_variants.len();
    progress.start("gain cases", total as u64);
    let mut study = GainStudy {
        cases: Vec::with_capacity(total),
        fig10: None,
        fig11: None,
    };
    for &scaling in &o.scalings {
        for &offset in &o.offsets {
            for &gain in &o.gains {
                for &variant in &o.robust_variants {
                    let options = mvs_tracking::Options {
                        params: o.params.clone(),
                        gain,
                        robust: variant.robust,
                        layer_bandwidth_hz: variant.layer_bandwidth_hz,
                        gain_scaling: scaling,
                        offset,
                        sample_rate_hz: o.sample_rate_hz,
                        duration_s: o.duration_s,
                        ..mvs_tracking::Options::default()
                    };
                    let default_reading = scaling == GainScaling::ModelInertia
                        && offset > 0.0
                        && variant.name == "boundary-layer";
                    let r = mvs_tracking::run(&options, &NoProgress)?;
                    let trace = |a: usize| {
                        let (d, ac) = r.run.axis(a, 0);
                        AxisTrace {
                            t: r.run.time.iter().step_by(o.trace_stride).copied().collect(),
                            desired: d.into_iter().step_by(o.trace_stride).collect(),
                            achieved: ac.into_iter().step_by(o.trace_stride).collect(),
                        }
                    };
                    if default_reading && gain == yang2016::GAIN_CASES[0] {
                        study.fig10 = Some(trace(3));
                    }
                    if default_reading && gain == yang2016::GAIN_CASES[1] {
                        study.fig11 = Some(trace(5));
                    }
                    study.cases.push(GainCase {
                        default_reading,
                        variant,
                        options,
                        outcome: r.outcome,
                    });
                    progress.advance(1);
                }
            }
        }
    }
    progress.finish();
    Ok(study)
}
