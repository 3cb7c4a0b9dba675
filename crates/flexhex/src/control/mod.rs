//! Decoupled control (Chen 2001, Chapter 4): SISO compensators, Tustin discretization, the
//! real-time decoupled controller `K' = D2 K(s) D1` (eq. 4.15), loop analysis, loop shaping,
//! and the robust-stability tests (4.24)-(4.27) with the numerics of Theorems 4.1-4.3.
//!
//! | piece | module | paper |
//! | --- | --- | --- |
//! | PID, lead-lag, notch, IFF, DVF, low-pass as cascades of continuous sections | [`compensator`] | diagonal `K(s)` of eq. 4.15 |
//! | Tustin (prewarp) into second-order sections, SOS filtering | [`discrete`] | |
//! | `DecoupledController::step`: `T_y` -> 6 SOS cascades -> `T_u`, saturation, anti-windup | [`realtime`] | eq. 4.15 |
//! | gain/phase margins, peak sensitivity, bandwidth | [`margins`](mod@margins) | |
//! | crossover / phase-margin placement, IFF gain for maximum damping, channel plants | [`design`] | |
//! | `L_i, L_o, S_i, S_o, T_i, T_o`; tests for S1-S4; Theorems 4.1-4.3 | [`robust`] | eqs. 4.1-4.6, 4.20-4.34 |
//!
//! Frequencies are angular (rad/s) unless a name ends in `_hz`; the loop is closed with
//! negative feedback, `u = K (r - y)`.
//!
//! State-space numerics (closed-loop poles of a MIMO loop, the H-infinity norm by Hamiltonian
//! bisection) belong to [`crate::lti`]; the tests here are evaluated on a frequency grid and
//! report the grid maximum with its frequency (a lower bound of the H-infinity norm).

pub mod compensator;
pub mod design;
pub mod discrete;
pub mod margins;
pub mod poly;
pub mod realtime;
pub mod robust;

pub use compensator::{Biquad, Compensator};
pub use design::{ChannelPlant, IffDesign, LoopShape, PlantOutput};
pub use discrete::{DiscreteCompensator, Sos};
pub use margins::{Margins, margins, margins_from_samples};
pub use realtime::{AntiWindup, ControllerOptions, DecoupledController};

/// Errors of the `control` module.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum ControlError {
    /// A design parameter is out of its domain.
    #[error("parameter {name} = {value}: {why}")]
    Parameter {
        /// Which parameter.
        name: String,
        /// Its value.
        value: f64,
        /// The condition it violates.
        why: &'static str,
    },
    /// A NaN or infinite value.
    #[error("{what} is not finite ({value})")]
    NonFinite {
        /// Which quantity.
        what: String,
        /// The offending value.
        value: f64,
    },
    /// A transfer function with more zeros than poles.
    #[error("improper section: numerator degree {num_degree} > denominator degree {den_degree}")]
    Improper {
        /// Numerator degree.
        num_degree: usize,
        /// Denominator degree.
        den_degree: usize,
    },
    /// Tustin discretization failed.
    #[error("Tustin discretization: {why}")]
    Discretize {
        /// What went wrong.
        why: String,
    },
    /// The zero polynomial has no finite set of roots.
    #[error("polynomial is identically zero")]
    ZeroPolynomial,
    /// Eigenvalue (Schur) iteration did not converge.
    #[error("eigenvalue iteration did not converge for a {n}x{n} companion matrix")]
    Eigen {
        /// Matrix size.
        n: usize,
    },
    /// A matrix that must be invertible is not.
    #[error("{what} is singular")]
    Singular {
        /// Which matrix.
        what: String,
    },
    /// A frequency grid or sample set is unusable.
    #[error("frequency grid: {why}")]
    Grid {
        /// What is wrong with it.
        why: String,
    },
    /// Matrices of inconsistent sizes.
    #[error("shape mismatch: {what}")]
    Shape {
        /// Which shapes disagree.
        what: String,
    },
    /// A design goal cannot be met.
    #[error("design: {why}")]
    Design {
        /// Why not.
        why: String,
    },
    /// A state-space construction or analysis failed.
    #[error(transparent)]
    Lti(#[from] crate::lti::LtiError),
}
