//! Yang 2016 Sec. 5 (Figs. 7-8): the co-simulation that checks the inverse dynamics against
//! the forward dynamics. The inverse-dynamics forces of the 2 Hz + 5 Hz test trajectory
//! ([`yang2016::sec5_trajectory`]) every `force_interval_s` are fed, linearly interpolated,
//! to the RK4 forward dynamics ([`crate::mvs::forward::cosimulate`]); the simulated
//! accelerations are compared with the desired ones.

use super::{Progress, ScenarioError};
use crate::Vector6;
use crate::mvs::forward::{Cosimulation, cosimulate};
use crate::mvs::{Mechanism, MvsParams};
use crate::reference::yang2016;

/// Settings of the co-simulation.
#[derive(Debug, Clone, PartialEq)]
pub struct Options {
    /// The parameters (default: Yang 2016 Tables 1-2).
    pub params: MvsParams,
    /// Simulated time (s); default 1.
    pub duration_s: f64,
    /// Interval of the inverse-dynamics force samples (s); default 1 ms.
    pub force_interval_s: f64,
    /// RK4 steps per force interval; default 10 (0.1 ms steps).
    pub substeps: usize,
}

impl Default for Options {
    fn default() -> Self {
        Options {
            params: yang2016::params(),
            duration_s: 1.0,
            force_interval_s: 1e-3,
            substeps: 10,
        }
    }
}

/// The result of the co-simulation.
#[derive(Debug, Clone, PartialEq)]
pub struct Fig8Result {
    /// The records and error statistics.
    pub cosimulation: Cosimulation,
    /// Per axis, `max |simulated - desired| / peak |desired|`.
    pub relative_error: Vector6,
}

/// Run the co-simulation.
///
/// # Errors
/// [`ScenarioError::Step`] if the mechanism cannot be built or the co-simulation fails (it
/// rejects non-positive durations and intervals and zero substeps).
pub fn run(o: &Options, progress: &dyn Progress) -> Result<Fig8Result, ScenarioError> {
    let m = Mechanism::new(&o.params).map_err(ScenarioError::step("mvs"))?;
    progress.start("co-simulation", 1);
    let cosimulation = cosimulate(
        &m,
        &yang2016::sec5_trajectory(),
        o.duration_s,
        o.force_interval_s,
        o.substeps,
    )
    .map_err(ScenarioError::step("co-simulation"))?;
    progress.advance(1);
    progress.finish();
    let relative_error = cosimulation.relative_error();
    Ok(Fig8Result {
        cosimulation,
        relative_error,
    })
}
