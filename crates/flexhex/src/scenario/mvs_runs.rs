//! Open-loop runs of the 6-MVS on given inputs: inverse dynamics along a sampled reference
//! ([`inverse_forces`], eqs. 29-61) and forward simulation under piecewise-linear actuator
//! forces from home at rest ([`simulate_forces`], RK4).
//!
//! Coordinates are Yang's order `[x, y, z, gamma, beta, alpha]` (m, rad, from home); forces
//! `F_1..F_6` act along the actuator directions `d3_i` (N).

use super::ScenarioError;
use crate::Vector6;
use crate::mvs::Mechanism;
use crate::mvs::forward::{MvsState, acceleration, simulate};
use crate::mvs::kane::inverse_dynamics;
use crate::mvs::spectrum::{RefPoint, Trajectory};

/// One sample of a reference: time (s) and `(q, q', q'')`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RefSample {
    /// Time (s).
    pub t: f64,
    /// `(q_d, q_d', q_d'')`.
    pub point: RefPoint,
}

/// `traj` sampled at `t_k = k dt` for `k = 0..=n`.
pub fn sample_reference<T: Trajectory>(traj: &T, n: usize, dt: f64) -> Vec<RefSample> {
    (0..=n)
        .map(|k| {
            let t = k as f64 * dt;
            RefSample {
                t,
                point: traj.at(t),
            }
        })
        .collect()
}

/// The actuator forces `F_1..F_6` (N) of the inverse dynamics at each sample.
///
/// # Errors
/// [`ScenarioError::Step`] naming the row (1-based) where the inverse dynamics fails.
pub fn inverse_forces(m: &Mechanism, samples: &[RefSample]) -> Result<Vec<Vector6>, ScenarioError> {
    samples
        .iter()
        .enumerate()
        .map(|(k, s)| {
            inverse_dynamics(m, &s.point.q, &s.point.qd, &s.point.qdd)
                .map(|r| r.force)
                .map_err(|e| ScenarioError::Step {
                    step: format!("trajectory row {}", k + 1),
                    message: e.to_string(),
                })
        })
        .collect()
}

/// Actuator forces sampled at increasing times, linearly interpolated between samples and
/// held after the last.
#[derive(Debug, Clone, PartialEq)]
pub struct ForceSamples {
    time: Vec<f64>,
    force: Vec<Vector6>,
}

impl ForceSamples {
    /// Build from times (s, strictly increasing) and forces (N), one per time.
    ///
    /// # Errors
    /// [`ScenarioError::Option`] if the lengths differ, there are no samples, or the times do
    /// not increase.
    pub fn new(time: Vec<f64>, force: Vec<Vector6>) -> Result<Self, ScenarioError> {
        if time.len() != force.len() || time.is_empty() {
            return Err(ScenarioError::option(
                "forces",
                format!("{} times and {} force rows", time.len(), force.len()),
            ));
        }
        if let Some(k) = (1..time.len()).find(|&k| !(time[k] > time[k - 1])) {
            return Err(ScenarioError::option(
                "forces",
                format!("time {} at row {} does not increase", time[k], k + 1),
            ));
        }
        Ok(Self { time, force })
    }

    /// The first and last sample times (s).
    pub fn span(&self) -> (f64, f64) {
        (self.time[0], self.time[self.time.len() - 1])
    }

    /// The force at `t` (s): linear between samples, the last sample after the end.
    pub fn at(&self, t: f64) -> Vector6 {
        let (times, forces) = (&self.time, &self.force);
        let k = times.partition_point(|&x| x <= t).saturating_sub(1);
        if k + 1 >= times.len() {
            return forces[times.len() - 1];
        }
        let s = ((t - times[k]) / (times[k + 1] - times[k])).clamp(0.0, 1.0);
        forces[k] + (forces[k + 1] - forces[k]) * s
    }
}

/// A forward simulation under given forces.
#[derive(Debug, Clone, PartialEq)]
pub struct ForcedRun {
    /// Number of RK4 steps.
    pub steps: usize,
    /// Sample times (s): the start and after every step.
    pub time: Vec<f64>,
    /// `q` at each sample (m, rad).
    pub q: Vec<Vector6>,
    /// `q''` at each sample (m/s^2, rad/s^2).
    pub qdd: Vec<Vector6>,
    /// The final state.
    pub final_state: MvsState,
}

/// Simulate from home at rest over the span of `forces` with RK4 steps of `dt` (s):
/// `floor((t_end - t_start) / dt)` steps.
///
/// # Errors
/// [`ScenarioError::Option`] for a non-positive `dt`; [`ScenarioError::Step`] (`simulate`)
/// if the forward dynamics fails or diverges.
pub fn simulate_forces(
    m: &Mechanism,
    forces: &ForceSamples,
    dt: f64,
) -> Result<ForcedRun, ScenarioError> {
    if !(dt.is_finite() && dt > 0.0) {
        return Err(ScenarioError::option(
            "--dt",
            format!("{dt} must be positive"),
        ));
    }
    let (t_start, t_end) = forces.span();
    let steps = ((t_end - t_start) / dt).floor() as usize;
    let (mut time, mut q, mut qdd) = (Vec::new(), Vec::new(), Vec::new());
    let mut err = None;
    let final_state = simulate(
        m,
        &MvsState::default(),
        t_start,
        dt,
        steps,
        |t| forces.at(t),
        |t, x| {
            if err.is_some() {
                return;
            }
            match acceleration(m, &x.q, &x.qd, &forces.at(t)) {
                Ok(a) => {
                    time.push(t);
                    q.push(x.q);
                    qdd.push(a);
                }
                Err(e) => err = Some(e),
            }
        },
    )
    .map_err(ScenarioError::step("simulate"))?;
    if let Some(e) = err {
        return Err(ScenarioError::step("simulate")(e));
    }
    Ok(ForcedRun {
        steps,
        time,
        q,
        qdd,
        final_state,
    })
}
