//! Time-domain simulation: plants that stand in for the hardware, the "design model vs true
//! plant" perturbations, and the measurement chain of the UW experiment (Chen & McInroy
//! Sec. V; Chen 2001 Sec. 2.4).
//!
//! An experiment ([`run_experiment`]) returns the one measurement record of the crate,
//! [`crate::data::Record`], the same type a real recording is read into; the simulation-only
//! truth (noise-free signals, strut extensions) comes separately, in [`Experiment`]
//! ([`run_experiment_with_truth`]).
//!
//! ## Plants
//!
//! Every plant implements [`Plant`]: one call of [`Plant::step`] per sample period `dt`, with
//! the motor forces, the base motion and an exogenous payload wrench in ([`PlantInput`]) and
//! the true, noise-free physical signals out ([`PlantOutput`]).
//!
//! * [`LinearPlant`]: the joint-space LTI model of [`crate::model::JointSpaceModel`]
//!   (Chen 2001 eqs. 1.6, 1.9) discretized exactly by zero-order hold.
//! * [`NonlinearPlant`]: the payload as a 6-DOF rigid body, the struts recomputed from the
//!   exact geometry at every evaluation, gravity, moving base, RK4 with substeps. It keeps the
//!   Coriolis, centripetal, gyroscopic and geometric terms the linear model drops.
//!
//! ## Experiments
//!
//! [`simulate`] runs a plant built from [`SimulateOptions`] (plant kind, gravity, substeps,
//! initial state, real or ideal sensors) on a force excitation: the library side of
//! `flexhex simulate`, a reference simulator with gravity off and ideal sensors. Its
//! streaming form, [`Simulator`] ([`SimulateOptions::simulator`]), holds the state between
//! blocks of samples ([`Simulator::step_block`]), so a record of any length is simulated in
//! constant memory, with the same samples bit for bit.
//!
//! ## Closed loop
//!
//! [`closed_loop`] runs a controller against a plant through the measurement chain (DAC,
//! sensor noise, ADC) under a [`Disturbance`] ([`WhiteWrench`] on the payload,
//! [`DriftingBaseAcceleration`] of the base), recording the disturbance and the true
//! fed-back signal.
//!
//! ## Timing convention (both plants)
//!
//! `step` at sample `k` (time `t_k = k dt`) first forms the outputs at `t_k` from the state
//! at `t_k` and the input of sample `k` (the motor force is a feedthrough to the base force),
//! then advances the state to `t_{k+1}` with the input held over `[t_k, t_{k+1})`:
//! `y[k] = C x[k] + D u[k]`, `x[k+1] = Ad x[k] + Bd u[k]`, as `scipy.signal.dlsim`. A DAC that
//! updates at `t_k` and ADCs that sample at `t_k` see exactly this.
//!
//! ## Frames and signs
//!
//! {U} inertial, {B} base, {P} payload at its centre of mass (Chen 2001 Fig. 1.3). Base forces
//! follow Chen 2001 eq. (1.6), `f_b = f_m - K (l - l_r) - B l'`: positive when the strut pushes
//! on the base. Spatial vectors are `[angular; linear]`.

mod chain;
mod closed_loop;
mod experiment;
mod linear;
mod nonlinear;
mod perturb;

pub use chain::{
    ChainConfig, CoriolisRatio, Experiment, ExperimentTruth, Quantizer, SimSample, Simulator,
    coriolis_energy_ratio, run_experiment, run_experiment_with, run_experiment_with_truth,
};
pub use closed_loop::{
    ClosedLoopConfig, ClosedLoopRun, Disturbance, DriftingBaseAcceleration, Feedback, WhiteWrench,
    closed_loop,
};
pub use experiment::{SimulateOptions, simulate};
pub use linear::{LinearPlant, zoh};
pub use nonlinear::{NonlinearConfig, NonlinearPlant};
pub use perturb::{ManufacturingSpread, perturb, with_point_mass};

use crate::Vector6;
use crate::geometry::GeometryError;
use crate::kinematics::KinematicsError;
use crate::model::ModelError;
use crate::spatial::{Pose, split};
use nalgebra::{Point3, Vector3};

/// The UW experiment's sample rate, 5 kHz (Chen & McInroy Sec. V).
pub const UW_SAMPLE_RATE_HZ: f64 = 5000.0;

/// Errors of the simulation module.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum SimError {
    /// A configuration value is out of range.
    #[error("{field} must be {requirement}, got {value}")]
    BadConfig {
        /// The parameter, e.g. `dt` or `substeps`.
        field: String,
        /// What it must be.
        requirement: &'static str,
        /// Its value.
        value: f64,
    },
    /// The excitation does not have the expected shape.
    #[error("excitation: {0}")]
    Excitation(String),
    /// The plant's sample period differs from the measurement chain's.
    #[error(
        "plant sample period {plant_dt} s differs from the measurement chain's 1/{rate_hz} Hz = {chain_dt} s"
    )]
    SampleRate {
        /// Plant `dt` (s).
        plant_dt: f64,
        /// Chain sample rate (Hz).
        rate_hz: f64,
        /// `1 / rate_hz` (s).
        chain_dt: f64,
    },
    /// The nonlinear integration left the valid region (a strut of zero length, a singular
    /// mass matrix, or a non-finite state).
    #[error("simulation diverged at t = {time} s: {detail}")]
    Diverged {
        /// Simulation time (s).
        time: f64,
        /// What went wrong.
        detail: String,
    },
    /// A record is too short or lacks the truth columns a function needs.
    #[error("record: {0}")]
    Record(String),
    /// The hexapod or its model is invalid.
    #[error(transparent)]
    Model(#[from] ModelError),
    /// The hexapod is invalid.
    #[error(transparent)]
    Geometry(#[from] GeometryError),
    /// Kinematics failed.
    #[error(transparent)]
    Kinematics(#[from] KinematicsError),
}

/// Prescribed base motion at one instant, all in {U}: the pose of {B}, its twist and its
/// spatial acceleration (the acceleration of the {B} origin, not the spatial-algebra one).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct BaseMotion {
    /// Pose of {B} in {U} (`x_ub`).
    pub pose: Pose,
    /// `[omega; v]`: angular velocity of {B} (rad/s) and velocity of the {B} origin (m/s), in
    /// {U} axes.
    pub twist: Vector6,
    /// `[alpha; a]`: angular acceleration of {B} (rad/s^2) and acceleration of the {B} origin
    /// (m/s^2), in {U} axes.
    pub accel: Vector6,
}

impl Default for BaseMotion {
    fn default() -> Self {
        Self::stationary(Pose::identity())
    }
}

impl BaseMotion {
    /// A base at rest at pose `x_ub`.
    pub fn stationary(x_ub: Pose) -> Self {
        Self {
            pose: x_ub,
            twist: Vector6::zeros(),
            accel: Vector6::zeros(),
        }
    }

    /// `true` when the twist and acceleration are exactly zero.
    pub fn is_at_rest(&self) -> bool {
        self.twist.iter().all(|&x| x == 0.0) && self.accel.iter().all(|&x| x == 0.0)
    }

    /// Position, velocity and acceleration in {U} of the base point `q_b` (given in {B}):
    /// `q = x_ub q_b`, `q' = v + omega x r`, `q'' = a + alpha x r + omega x (omega x r)` with
    /// `r = R_ub q_b`.
    pub fn point_kinematics(&self, q_b: &Point3<f64>) -> (Point3<f64>, Vector3<f64>, Vector3<f64>) {
        let r = self.pose.rotation * q_b.coords;
        let (w, v) = split(&self.twist);
        let (al, a) = split(&self.accel);
        let q = Point3::from(self.pose.translation.vector + r);
        let qd = v + w.cross(&r);
        let qdd = a + al.cross(&r) + w.cross(&w.cross(&r));
        (q, qd, qdd)
    }
}

/// The input of one sample period.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct PlantInput {
    /// Strut motor forces `f_m` (N), positive extending the strut; held over the period.
    pub f_m: Vector6,
    /// Base motion at the start of the period; the nonlinear plant extrapolates it with
    /// constant acceleration over the period, the linear plant holds its strut-axis
    /// acceleration `q_s''`.
    pub base: BaseMotion,
    /// Exogenous payload wrench `[torque; force]` at the payload centre of mass, in {U} axes
    /// (N m, N); held over the period (`F_e` of Chen 2001 eq. 1.9).
    pub wrench_e: Vector6,
}

/// The true (noise-free) physical signals of one sample, at time `t`.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct PlantOutput {
    /// Sample time `t_k = k dt` (s).
    pub t: f64,
    /// Base forces, the force at the bottom of each strut (N), as an AC-coupled force ring
    /// measures it: eq. (1.6) minus its static value at home,
    /// `f_b = f_m - K (l - l_0) - B l'` with `l_0` the home lengths (for the nonlinear plant
    /// the static gravity preload `K (l_r - l_0)` is in [`NonlinearPlant::static_base_forces`]).
    pub f_b: Vector6,
    /// Strut-axis accelerometer signal (m/s^2): `u_i . p_i''`, the inertial acceleration of
    /// the payload joint along the *current* strut direction (`p_u''` of Chen & McInroy
    /// Sec. IV). Kinematic acceleration: the projection of gravity is not included.
    pub acc: Vector6,
    /// `u_i0 . p_i''`: the payload-joint acceleration along the *fixed home* strut direction
    /// (carried with the base), i.e. what the linear model calls `p_s''` (m/s^2).
    pub acc_fixed: Vector6,
    /// The Coriolis term `C_i = u_i' . p_i'` of Chen & McInroy Sec. IV (m/s^2); zero in the
    /// linear plant.
    pub coriolis: Vector6,
    /// Strut lengths `|p_i - q_i|` (m).
    pub length: Vector6,
    /// Strut extensions from home `l - l_0` (m); the stroke variable.
    pub extension: Vector6,
    /// Strut extension rates `l'` (m/s).
    pub extension_rate: Vector6,
    /// Payload motion relative to its home in the base, `chi = [theta; T]` in {B} axes
    /// (Chen 2001 eq. 1.12): `theta` the rotation vector of `R_bp R_bp,home^T` (rad), `T` the
    /// centre-of-mass displacement (m).
    pub chi: Vector6,
    /// `[omega_rel; v_rel]`: payload angular velocity relative to the base and centre-of-mass
    /// velocity relative to the base, in {B} axes (rad/s, m/s).
    pub chi_rate: Vector6,
}

impl PlantOutput {
    /// The payload's rotation from its home attitude, `R_bp R_bp,home^T`, as a unit
    /// quaternion (scalar part `w >= 0`): the exponential of the rotation vector in
    /// [`PlantOutput::chi`].
    pub fn rotation_from_home(&self) -> nalgebra::UnitQuaternion<f64> {
        nalgebra::UnitQuaternion::from_scaled_axis(split(&self.chi).0)
    }
}

/// A time-domain plant: motor forces and base motion in, physical signals out, one sample
/// period per [`Plant::step`] (see the module doc for the timing convention).
pub trait Plant {
    /// Sample period (s).
    fn dt(&self) -> f64;

    /// Return to the initial state (at rest at home, `t = 0`).
    fn reset(&mut self);

    /// The base at rest where the plant starts (default: at rest at the identity pose). A
    /// prescribed base motion should start here; [`run_experiment`] uses it.
    fn rest_base(&self) -> BaseMotion {
        BaseMotion::default()
    }

    /// Form the outputs at the current sample from the state and `input`, then advance the
    /// state by one sample period with `input` held. Does not allocate.
    ///
    /// # Errors
    /// [`SimError::Diverged`] when a nonlinear plant leaves the valid region; the linear plant
    /// never fails.
    fn step(&mut self, input: &PlantInput, out: &mut PlantOutput) -> Result<(), SimError>;
}

pub(crate) fn check_dt(dt: f64) -> Result<(), SimError> {
    if dt.is_finite() && dt > 0.0 {
        Ok(())
    } else {
        Err(SimError::BadConfig {
            field: "dt".into(),
            requirement: "positive and finite",
            value: dt,
        })
    }
}

/// Which plant stands in for the hardware.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum PlantKind {
    /// The joint-space LTI model, ZOH-discretized ([`LinearPlant`]).
    Linear,
    /// The nonlinear rigid-body plant ([`NonlinearPlant`], default [`NonlinearConfig`] but
    /// for `dt`).
    Nonlinear,
}

impl PlantKind {
    /// `linear` or `nonlinear`.
    pub fn name(self) -> &'static str {
        match self {
            PlantKind::Linear => "linear",
            PlantKind::Nonlinear => "nonlinear",
        }
    }

    /// Build this plant of `hex` with sample period `dt` (s).
    ///
    /// # Errors
    /// The plant's construction errors ([`LinearPlant::new`], [`NonlinearPlant::new`]).
    pub fn build(
        self,
        hex: &crate::geometry::Hexapod,
        dt: f64,
    ) -> Result<Box<dyn Plant>, SimError> {
        Ok(match self {
            PlantKind::Linear => Box::new(LinearPlant::new(hex, dt)?),
            PlantKind::Nonlinear => Box::new(NonlinearPlant::new(
                hex,
                NonlinearConfig {
                    dt,
                    ..NonlinearConfig::default()
                },
            )?),
        })
    }
}
