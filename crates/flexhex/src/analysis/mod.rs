//! The analyses a hexapod engineer runs every day, as pure functions over the joint-space
//! model and the measurement record:
//!
//! | piece | module | reference |
//! | --- | --- | --- |
//! | transmissibility (base motion -> payload motion) and compliance (payload wrench -> payload motion), 6x6, open loop or closed through a decentralized strut loop (IFF, DVF, any decoupled design) | [`isolation`] | Chen 2001 eq. (1.9); Dehaeze's stewart-simscape `computeTransmissibility`, `computeCompliance` |
//! | stroke for a mobility box (Jacobian and exact IK over the corners), reachable mobility for a stroke, flexure joint angles, conditioning map | [`stroke`] | Chen 2001 Sec. 1.2 (J); Dehaeze's stewart-simscape kinematic study |
//! | noise budgets: amplitude spectral density, cumulative power and amplitude spectra | [`noise`] | Welch (scipy `welch`, density scaling); Parseval |
//!
//! The library does no IO; the `flexhex transmissibility`, `compliance` and `psd` verbs write
//! the results.

pub mod isolation;
pub mod noise;
pub mod stroke;

pub use isolation::{
    CartesianResponse, LoopSpec, StrutLoop, compliance, default_band_hz, dvf_default, iff_default,
    transmissibility,
};
pub use noise::{NoiseBudget, noise_budget};

/// Errors of the analyses.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum AnalysisError {
    /// The joint-space model could not be built.
    #[error(transparent)]
    Model(#[from] crate::model::ModelError),
    /// A state-space construction or evaluation failed.
    #[error(transparent)]
    Lti(#[from] crate::lti::LtiError),
    /// A compensator or a controller design failed.
    #[error(transparent)]
    Control(#[from] crate::control::ControlError),
    /// Inverse kinematics or the Jacobian failed.
    #[error(transparent)]
    Kinematics(#[from] crate::kinematics::KinematicsError),
    /// A spectral estimate failed.
    #[error(transparent)]
    Frf(#[from] crate::frf::FrfError),
    /// An argument is out of its domain.
    #[error("{name} = {value}: {why}")]
    Parameter {
        /// Which argument.
        name: &'static str,
        /// Its value.
        value: f64,
        /// The rule it breaks.
        why: &'static str,
    },
}
