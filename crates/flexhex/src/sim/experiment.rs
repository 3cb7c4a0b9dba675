//! A simulated experiment with every option of the plant and the sensors: the library side
//! of `flexhex simulate`, usable as a reference simulator (gravity off, ideal sensors, a
//! chosen substep count and initial state).

use super::chain::{RunMode, run};
use super::{
    ChainConfig, LinearPlant, NonlinearConfig, NonlinearPlant, Plant, PlantInput, PlantKind,
    PlantOutput, SimError, Simulator,
};
use crate::Vector6;
use crate::data::Record;
use crate::geometry::Hexapod;
use nalgebra::Vector3;

/// Options of [`simulate`]. [`SimulateOptions::new`] gives the defaults of `flexhex simulate`
/// (nonlinear plant, its default gravity and substeps, at rest at home, the given chain with
/// noise and converters).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SimulateOptions {
    /// The plant.
    pub plant: PlantKind,
    /// The measurement chain; its `sample_rate_hz` sets the plant's sample period
    /// `dt = 1 / sample_rate_hz`, its `stroke_m` the stroke counted in the clip counts.
    pub chain: ChainConfig,
    /// Seed of the sensor noise (unused with `ideal_sensors`).
    pub seed: u64,
    /// Ideal sensors: bypass the DAC, the sensor noise and the ADCs (no quantization, no
    /// clipping): the applied motor force is the command, the recorded `fb` and `acc` are the
    /// plant's true [`PlantOutput::f_b`] and [`PlantOutput::acc`]. Only the stroke is still
    /// counted.
    pub ideal_sensors: bool,
    /// Gravity in {U} (m/s^2) for the nonlinear plant ([`NonlinearConfig::gravity_u`]); `None`
    /// keeps its default `[0, 0, -9.80665]`, zero switches gravity off. The linear plant has
    /// no gravity: only `None` or zero are accepted with it.
    pub gravity_u: Option<Vector3<f64>>,
    /// RK4 steps per sample period of the nonlinear plant ([`NonlinearConfig::substeps`]);
    /// `None` keeps its default (4). Not accepted with the linear plant (exact ZOH).
    pub substeps: Option<usize>,
    /// Initial payload displacement from home, `chi = [theta; T]` in {B} (rotation vector
    /// about the payload reference point, rad; translation of that point, m); see
    /// [`NonlinearPlant::set_initial_state`]. Zero (at home) by default; non-zero values need
    /// the nonlinear plant.
    pub initial_chi: Vector6,
    /// Initial payload twist relative to the base, `[omega; v]` in {B} (rad/s, m/s); zero by
    /// default; non-zero values need the nonlinear plant.
    pub initial_chi_rate: Vector6,
}

impl SimulateOptions {
    /// The defaults with measurement chain `chain`: nonlinear plant, seed 1, real sensors,
    /// default gravity and substeps, at rest at home.
    pub fn new(chain: ChainConfig) -> Self {
        Self {
            plant: PlantKind::Nonlinear,
            chain,
            seed: 1,
            ideal_sensors: false,
            gravity_u: None,
            substeps: None,
            initial_chi: Vector6::zeros(),
            initial_chi_rate: Vector6::zeros(),
        }
    }

    /// Build the plant these options describe for `hex` (at its initial state).
    ///
    /// # Errors
    /// [`SimError::BadConfig`] for a nonlinear-only option given with the linear plant
    /// (non-zero gravity, substeps, non-zero initial state), or for a bad value; the plants'
    /// construction errors.
    pub fn build_plant(&self, hex: &Hexapod) -> Result<Box<dyn Plant>, SimError> {
        let dt = 1.0 / self.chain.sample_rate_hz;
        match self.plant {
            PlantKind::Linear => {
                let linear_only = |field: &str, value: f64| SimError::BadConfig {
                    field: field.into(),
                    requirement: "unset or zero with the linear plant (a nonlinear-plant option)",
                    value,
                };
                if let Some(g) = self.gravity_u
                    && let Some(k) = (0..3).find(|&k| g[k] != 0.0)
                {
                    return Err(linear_only(&format!("gravity_u[{k}]"), g[k]));
                }
                if let Some(n) = self.substeps {
                    return Err(linear_only("substeps", n as f64));
                }
                for (name, v) in [
                    ("initial_chi", &self.initial_chi),
                    ("initial_chi_rate", &self.initial_chi_rate),
                ] {
                    if let Some(k) = (0..6).find(|&k| v[k] != 0.0) {
                        return Err(linear_only(&format!("{name}[{k}]"), v[k]));
                    }
                }
                Ok(Box::new(LinearPlant::new(hex, dt)?))
            }
            PlantKind::Nonlinear => {
                let d = NonlinearConfig::default();
                let cfg = NonlinearConfig {
                    dt,
                    substeps: self.substeps.unwrap_or(d.substeps),
                    gravity_u: self.gravity_u.unwrap_or(d.gravity_u),
                    ..d
                };
                let mut p = NonlinearPlant::new(hex, cfg)?;
                if self.initial_chi != Vector6::zeros() || self.initial_chi_rate != Vector6::zeros()
                {
                    p.set_initial_state(&self.initial_chi, &self.initial_chi_rate)?;
                }
                Ok(Box::new(p))
            }
        }
    }
}

impl SimulateOptions {
    /// The streaming form of [`simulate`]: a [`Simulator`] of the plant these options
    /// describe, through their chain (or ideal sensors) with their seed. Stepping it through
    /// the commands of `fm_cmd` in order gives the record [`simulate`] returns, bit for bit,
    /// and [`Simulator::step_block`]'s [`super::SimSample::truth`] is what `observe` sees.
    ///
    /// # Errors
    /// As [`SimulateOptions::build_plant`] and [`Simulator::new`].
    pub fn simulator(&self, hex: &Hexapod) -> Result<Simulator, SimError> {
        self.chain.check()?;
        let plant = self.build_plant(hex)?;
        Simulator::new(plant, &self.chain, self.seed, self.ideal_sensors)
    }
}

/// Run the plant of `opts` on the motor force commands `fm_cmd` (6 channels of `n` samples,
/// N, sampled at `opts.chain.sample_rate_hz`) with the base at rest and no exogenous wrench,
/// through the measurement chain (or ideal sensors), and return the measurement record.
/// `observe(k, &input, &output)` sees the plant's true signals of every sample `k` (the
/// applied input and [`PlantOutput`], all of it: strut extensions and rates, payload
/// displacement and twist, accelerations on the current and the home strut axes), e.g. to
/// write more columns than the record holds. With the default options (real sensors) the
/// record and the noise drawn are those of [`super::run_experiment`] with the same plant,
/// chain and seed.
///
/// # Errors
/// As [`SimulateOptions::build_plant`] and [`super::run_experiment_with`].
pub fn simulate<O>(
    hex: &Hexapod,
    fm_cmd: &[Vec<f64>],
    opts: &SimulateOptions,
    observe: O,
) -> Result<Record, SimError>
where
    O: FnMut(usize, &PlantInput, &PlantOutput),
{
    opts.chain.check()?;
    let mut plant = opts.build_plant(hex)?;
    run(
        plant.as_mut(),
        fm_cmd,
        &opts.chain,
        RunMode {
            seed: opts.seed,
            ideal: opts.ideal_sensors,
        },
        |_, _| {},
        observe,
    )
}
