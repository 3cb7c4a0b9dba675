//! Tracking the Table 3 acceleration spectrum of Yang 2016 with the 6-MVS (Sec. 6.3,
//! Table 4): the CTC-based robust PI controller (eqs. 69-73) or computed torque with PD
//! (eqs. 63-65) on the full nonlinear plant, with a controller model offset from the plant,
//! analysed over the last whole second (or the last half of a shorter run).
//!
//! Shared by `yang2016-table4` (the default [`Options`]), `yang2016-gains` (the gain cases)
//! and any face's tracking command.

use super::{Progress, ScenarioError};
use crate::Vector6;
use crate::mvs::control::{
    ClosedLoopConfig, ClosedLoopRun, Controller, CtcPdGains, GainScaling, RobustTerm,
    boundary_layer_widths, run_closed_loop,
};
use crate::mvs::kane::mass_matrix;
use crate::mvs::linearized::{LinearizedLoop, linearize_robust_pi};
use crate::mvs::spectrum::{SpectrumComparison, compare_spectra};
use crate::mvs::{Mechanism, MvsError, MvsParams};
use crate::reference::yang2016;

/// The controller of a tracking run.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum ControllerKind {
    /// The CTC-based robust PI controller of eqs. (69)-(73) with the Sec. 6.3 gains.
    #[default]
    RobustPi,
    /// Computed torque with PD feedback, eqs. (63)-(65): `K_P = |gain|`,
    /// `K_D = 2 sqrt(|gain|)` (critically damped, eq. 66).
    Ctc,
}

/// The robust term `tau_r` of the robust PI controller.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum RobustChoice {
    /// `K_r sat(r / phi)` with the boundary-layer widths of [`Options::layer_bandwidth_hz`].
    #[default]
    BoundaryLayer,
    /// `K_r sgn(r)` as printed in eq. (73).
    Sign,
    /// No robust term (`K_r = 0`): the PI part of eq. (72) alone.
    None,
}

/// The robust term in force in a run (what [`RobustChoice`] resolved to).
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum AppliedRobust {
    /// Computed torque: no robust term.
    Ctc,
    /// `K_r = 0`.
    Off,
    /// `K_r sgn(r)`.
    Sign,
    /// `K_r sat(r / phi)` with these widths `phi_i = K_r / (omega_bl M^_ii)`.
    BoundaryLayer {
        /// The widths `phi_i` (m/s, rad/s).
        width: Vector6,
    },
}

/// Settings of a Table 3 tracking run. `Default` is the final design of Sec. 6.3 under the
/// reading documented in [`crate::mvs::control`] ("Gain units").
#[derive(Debug, Clone, PartialEq)]
pub struct Options {
    /// The plant's parameters (default: Yang 2016 Tables 1-2).
    pub params: MvsParams,
    /// The controller (default: robust PI).
    pub controller: ControllerKind,
    /// `K_i = K_P = diag(gain)` of the robust PI (Sec. 6.3 final: 6672); for
    /// [`ControllerKind::Ctc`] the PD stiffness `|gain|` (1/s^2).
    pub gain: f64,
    /// The robust term (default: boundary layer).
    pub robust: RobustChoice,
    /// Units of `K_P`, `K_i` (default: through the model inertia, 1/s and 1/s^2).
    pub gain_scaling: GainScaling,
    /// Closed-loop bandwidth of the boundary layer, `omega_bl / 2 pi` (Hz): the layer width
    /// is `phi_i = K_r / (omega_bl M^_ii)`. `None`: the balance condition of a constant
    /// boundary layer, `omega_bl = Lambda` (Slotine & Li 1991, Ch. 7).
    pub layer_bandwidth_hz: Option<f64>,
    /// Offset of the controller model's mass properties and stiffness (0.25 = +25 %).
    pub offset: f64,
    /// Controller sample rate (Hz); the plant takes one RK4 step per sample.
    pub sample_rate_hz: f64,
    /// Simulated time (s), at least 0.2.
    pub duration_s: f64,
}

impl Default for Options {
    fn default() -> Self {
        Options {
            params: yang2016::params(),
            controller: ControllerKind::RobustPi,
            gain: yang2016::FINAL_GAIN,
            robust: RobustChoice::BoundaryLayer,
            gain_scaling: GainScaling::ModelInertia,
            layer_bandwidth_hz: None,
            offset: yang2016::MODEL_OFFSET,
            sample_rate_hz: 100_000.0,
            duration_s: 2.0,
        }
    }
}

/// The loop linearized about home and its predicted Table 4.
#[derive(Debug, Clone, PartialEq)]
pub struct LinearPrediction {
    /// The sampled and continuous linearized loop ([`crate::mvs::linearized`]).
    pub linear: LinearizedLoop,
    /// The predicted `difference_percent[frequency][axis]` of the sampled linear loop at the
    /// Table 3 frequencies, or why it could not be computed.
    pub predicted_difference_percent: Result<Vec<[f64; 6]>, MvsError>,
}

impl LinearPrediction {
    /// The largest predicted difference (%), if the prediction exists.
    pub fn predicted_worst_percent(&self) -> Option<f64> {
        self.predicted_difference_percent
            .as_ref()
            .ok()
            .map(|rows| rows.iter().flatten().fold(0.0f64, |w, &v| w.max(v)))
    }
}

/// What a tracking run found (everything but the time records).
#[derive(Debug, Clone, PartialEq)]
pub struct TrackOutcome {
    /// The robust term in force.
    pub robust: AppliedRobust,
    /// The spectrum comparison over the analysis window (`None` if the run diverged).
    pub comparison: Option<SpectrumComparison>,
    /// The analysis window (s): the last whole second for runs of 2 s or more, else the
    /// largest multiple of 0.1 s up to half the run.
    pub analysis_window_s: f64,
    /// The first analysed sample.
    pub start: usize,
    /// The loop linearized about home (robust PI only).
    pub linear: Option<LinearPrediction>,
    /// When the run diverged (s), if it did.
    pub diverged_at_s: Option<f64>,
    /// The largest `|E_EOR,i|` per axis over the run (eq. 79).
    pub max_uncertainty: Option<Vector6>,
    /// Per axis, `max |q'' - q_d''| / max |q_d''|` over the analysis window.
    pub time_domain_relative_error: Vector6,
    /// Per axis, the first time `|q'' - q_d''|` exceeds the axis's peak target (s).
    pub error_exceeds_peak_at_s: [Option<f64>; 6],
}

/// A tracking run: its outcome and its records.
#[derive(Debug, Clone, PartialEq)]
pub struct TrackResult {
    /// What the run found.
    pub outcome: TrackOutcome,
    /// The closed-loop records (sampled at [`Options::sample_rate_hz`]).
    pub run: ClosedLoopRun,
}

fn robust_term(o: &Options, model: &Mechanism) -> Result<(RobustTerm, bool), ScenarioError> {
    match o.robust {
        RobustChoice::Sign => Ok((RobustTerm::Sign, true)),
        RobustChoice::None => Ok((RobustTerm::Sign, false)),
        RobustChoice::BoundaryLayer => {
            let omega = match o.layer_bandwidth_hz {
                None => yang2016::LAMBDA,
                Some(f) if f.is_finite() && f > 0.0 => 2.0 * std::f64::consts::PI * f,
                Some(f) => {
                    return Err(ScenarioError::option(
                        "--layer-bandwidth-hz",
                        format!("{f} must be positive"),
                    ));
                }
            };
            let m0 = mass_matrix(model, &Vector6::zeros()).map_err(ScenarioError::step("model"))?;
            let width = boundary_layer_widths(&Vector6::repeat(yang2016::K_R), &m0, omega);
            Ok((RobustTerm::BoundaryLayer { width }, true))
        }
    }
}

/// Track the Table 3 spectrum (plant: `o.params`; controller model: offset by `o.offset`).
///
/// # Errors
/// [`ScenarioError::Option`] for an offset not above -1, a duration under 0.2 s, a
/// non-positive layer bandwidth or sample rate; [`ScenarioError::Step`] if a model cannot be
/// built, the loop cannot be linearized, or the closed loop or spectrum fails.
pub fn run(o: &Options, progress: &dyn Progress) -> Result<TrackResult, ScenarioError> {
    if !(o.offset.is_finite() && o.offset > -1.0) {
        return Err(ScenarioError::option(
            "--offset",
            format!("{} must exceed -1", o.offset),
        ));
    }
    if !(o.duration_s.is_finite() && o.duration_s >= 0.2) {
        return Err(ScenarioError::option(
            "--duration",
            format!("{} must be at least 0.2 s", o.duration_s),
        ));
    }
    let plant = Mechanism::new(&o.params).map_err(ScenarioError::step("plant"))?;
    let f = 1.0 + o.offset;
    let model = Mechanism::new(&o.params.offset(f, f)).map_err(ScenarioError::step("model"))?;
    let traj = yang2016::table3_trajectory();
    let (ctl, applied) = match o.controller {
        ControllerKind::RobustPi => {
            let (term, on) = robust_term(o, &model)?;
            let mut g = yang2016::robust_pi_gains(o.gain, term, o.gain_scaling);
            if !on {
                g.kr = Vector6::zeros();
            }
            let applied = match (term, on) {
                (_, false) => AppliedRobust::Off,
                (RobustTerm::Sign, true) => AppliedRobust::Sign,
                (RobustTerm::BoundaryLayer { width }, true) => {
                    AppliedRobust::BoundaryLayer { width }
                }
            };
            (Controller::RobustPi(g), applied)
        }
        ControllerKind::Ctc => (
            Controller::CtcPd(CtcPdGains::critically_damped(o.gain.abs().sqrt())),
            AppliedRobust::Ctc,
        ),
    };
    if !(o.sample_rate_hz.is_finite() && o.sample_rate_hz > 0.0) {
        return Err(ScenarioError::option(
            "--sample-rate",
            format!("{} must be positive", o.sample_rate_hz),
        ));
    }
    let linear = match &ctl {
        Controller::RobustPi(g) => {
            let linear = linearize_robust_pi(&plant, &model, g, o.sample_rate_hz)
                .map_err(ScenarioError::step("linearized loop"))?;
            let predicted_difference_percent =
                linear.predicted_differences(&traj, &yang2016::TABLE3_FREQUENCIES_HZ, true);
            Some(LinearPrediction {
                linear,
                predicted_difference_percent,
            })
        }
        Controller::CtcPd(_) => None,
    };
    let mut cfg = ClosedLoopConfig::new(o.duration_s);
    cfg.sample_rate_hz = o.sample_rate_hz;
    cfg.track_uncertainty = true;
    progress.start("closed loop", 1);
    let run = run_closed_loop(&plant, &model, &ctl, &traj, &cfg)
        .map_err(ScenarioError::step("closed loop"))?;
    progress.advance(1);
    progress.finish();
    // Analyse the last whole second (or the last 0.1 s multiple if shorter).
    let window = if o.duration_s >= 2.0 {
        1.0
    } else {
        (o.duration_s / 2.0 * 10.0).floor() / 10.0
    };
    let n = run.time.len();
    let nwin = (window * o.sample_rate_hz).round() as usize;
    let start = n.saturating_sub(nwin);
    let comparison = if run.diverged_at.is_none() {
        let rec: [Vec<f64>; 6] = std::array::from_fn(|a| run.axis(a, start).1);
        Some(
            compare_spectra(
                &traj,
                &rec,
                1.0 / o.sample_rate_hz,
                &yang2016::TABLE3_FREQUENCIES_HZ,
            )
            .map_err(ScenarioError::step("spectrum"))?,
        )
    } else {
        None
    };
    let outcome = TrackOutcome {
        robust: applied,
        comparison,
        analysis_window_s: window,
        start,
        linear,
        diverged_at_s: run.diverged_at,
        max_uncertainty: run.max_uncertainty,
        time_domain_relative_error: run.relative_error(start),
        error_exceeds_peak_at_s: run.error_exceeds_peak_at(),
    };
    Ok(TrackResult { outcome, run })
}
