//! The 6-DOF micro-vibration simulator (6-MVS) of Yang 2016: kinematics, flexure joint
//! angles, Kane dynamics `M(q) q'' + C(q, q') q' + K(q) q = J_dq^T F_d` (eq. 61), forward
//! simulation, linearized modes, computed-torque and CTC-based robust PI control, and the
//! tracking of target acceleration spectra.
//!
//! # Model
//!
//! Thirteen rigid bodies: the upper platform, six actuator voice coils (each sliding along a
//! fixed direction `d3_i` of the base, held by membranes of axial stiffness `k_e` with rest
//! length `d_0`) and six rods of length `s` (no spin about their axis, eq. 17), joined by a
//! lower Hooke-like flexure (two bending axes) and an upper flexure (three axes), every axis
//! with torsional stiffness `k_theta`. Gravity is ignored, as in the paper (it only shifts the
//! equilibrium, Sec. 3.4). Parameters: [`params::MvsParams`] (Yang 2016 Tables 1 and 2 are [`crate::reference::yang2016::params`]); the
//! joint layout we read from Table 1 and Fig. 3 is documented in [`params`].
//!
//! # Coordinates (and the conversion at the boundary)
//!
//! Inside this module the generalized coordinates are Yang's,
//! `q = [x, y, z, gamma, beta, alpha]`: the displacement of the origin of {P} from its home
//! position `[0, 0, H]` in {B} (m), and X-Y-Z fixed angles (roll, pitch, yaw, rad) of eq. (2),
//! `R = Rz(alpha) Ry(beta) Rx(gamma)`. Generalized forces are ordered alike
//! `[F_x, F_y, F_z, tau_gamma, tau_beta, tau_alpha]`. The rest of flexhex orders spatial
//! vectors `[angular; linear]`: use [`to_flexhex`] and [`from_flexhex`] at the boundary
//! (they swap the two halves; for the micro-motions of this simulator the fixed angles equal
//! the rotation vector of `chi` to first order).
//!
//! # Departures from the printed equations (with reasons)
//!
//! * **Angular velocity** (eq. 3, Sec. 3.1): the paper writes `omega = [gamma', beta',
//!   alpha']`, which holds only at `gamma = beta = 0`. We use the exact
//!   `omega = E(q) [gamma', beta', alpha']` for the X-Y-Z fixed angles
//!   ([`kinematics::euler_rate_matrix`]) so that `q` are true Lagrangian coordinates: then
//!   `M' - 2 C` is skew-symmetric, which the robust PI proof (eqs. 76-77) needs, and energy is
//!   conserved exactly. At home `E = I`: the paper's partial angular velocities (eq. 32).
//! * **Elastic moments** (eqs. 47-48): eq. (48) mixes superscripts (`Q_2^si`, `Q_3^si` in the
//!   upper-joint moment); we use the upper-joint angles `Q_k^pi` throughout. The moments are
//!   taken conjugate to the joint angles (`M = G^-T k_theta Q`, with `G` the matrix of the
//!   axes `c_1, m_2, n_3` of eqs. 49-51), so the generalized elastic force is exactly the
//!   gradient of the stored energy `sum k_theta Q^2 / 2`; the printed `M = G k_theta Q`
//!   agrees to first order in the angles (the two are equal for the orthogonal Hooke joint).
//! * **Actuator inertia** (eq. 56): printed with the rod mass `m_si`; we use the actuator
//!   mass `m_di`, as in eq. (53) and Table 2.
//! * **Eq. (14)**: the parenthesis of the printed eq. (14) closes early; the sliding
//!   acceleration is `d'' = (|u'|^2 + u . a_p) / (u . d3)` with `u = s s3`, which is what
//!   differentiating eq. (13) gives (tested in [`kinematics`]).
//! * **Eq. (26)** has index typos in rows 3-4 (`s_3^2`, `p_3`); every row is eq. (24) for its
//!   own leg.
//! * **`K(q) q`** (eq. 61): the elastic generalized force `f_el(q)` is not linear in `q`;
//!   [`kane::Eq61::k`] is the secant stiffness with `K(q) q = f_el(q)` exactly, equal to the
//!   tangent stiffness at home (see [`kane`]).
//! * **Eq. (73)** writes the nominal term with `M, C, K`; the controller can only use its
//!   model, so `F_m = M^ q_r'' + C^ q_r' + K^ q` (hats: the offset model of Sec. 6.3).
//!
//! # Facets
//!
//! [`params`] (Tables 1-2), [`kinematics`] (eqs. 1-28), [`joints`] (eqs. 37-45), [`kane`]
//! (eqs. 29-61, inverse dynamics), [`energy`] (stored and kinetic energy, an independent mass
//! matrix), [`forward`] (RK4 forward dynamics), [`modes`] (linearized modes, Fig. 6),
//! [`control`] (eqs. 62-79), [`linearized`] (the robust PI loop linearized about home:
//! eigenvalues, predicted tracking error), [`spectrum`] (Table 3 targets, Table 4 differences).

pub mod control;
pub mod energy;
pub mod forward;
pub mod joints;
pub mod kane;
pub mod kinematics;
pub mod linearized;
pub mod modes;
pub mod params;
pub mod spectrum;

pub use kane::Eq61;
pub use kinematics::Mechanism;
pub use params::{HomeGeometry, LengthPolicy, MvsParams, ParamWarning};

use crate::Vector6;

/// Errors of the `mvs` module.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum MvsError {
    /// A parameter is out of its domain.
    #[error("mvs parameter {name} = {value}: {reason}")]
    Parameter {
        /// The field of [`MvsParams`] (or of a controller/simulation setting).
        name: &'static str,
        /// Its value.
        value: f64,
        /// What is wrong.
        reason: &'static str,
    },
    /// A generalized coordinate or velocity is NaN or infinite.
    #[error("mvs {what}[{index}] is not finite ({value})")]
    NonFinite {
        /// Which vector (`q`, `q_dot`, `q_ddot`, `force`).
        what: &'static str,
        /// Component (0-based, Yang's order).
        index: usize,
        /// Its value.
        value: f64,
    },
    /// The rod of a leg cannot reach its platform joint (eq. 12 has no real root).
    #[error(
        "leg {leg}: platform joint out of reach, eq. (12) discriminant {discriminant:.3e} m^2 < 0"
    )]
    Unreachable {
        /// Leg number (1..6).
        leg: usize,
        /// `(d3 . l)^2 - |l|^2 + s^2`.
        discriminant: f64,
    },
    /// The actuator direction is (nearly) perpendicular to the rod: J_dq is singular (eq. 24).
    #[error("leg {leg}: rod perpendicular to the actuator, s3 . d3 = {cosine:.3e}")]
    SingularLeg {
        /// Leg number (1..6).
        leg: usize,
        /// `s3 . d3`.
        cosine: f64,
    },
    /// A flexure angle reached the singularity of its angle parametrization (eqs. 41, 45).
    #[error("leg {leg}: {joint} flexure angle Q2 = {angle:.4} rad at the +-pi/2 singularity")]
    JointSingular {
        /// Leg number (1..6).
        leg: usize,
        /// `"lower"` or `"upper"`.
        joint: &'static str,
        /// The angle (rad).
        angle: f64,
    },
    /// A matrix that must be invertible (or SPD) is not.
    #[error("mvs {what} is singular or not positive definite")]
    Singular {
        /// Which matrix (`M(q)`, `J_dq`, ...).
        what: &'static str,
    },
    /// The eigen-decomposition did not converge.
    #[error("mvs eigen-decomposition of {what} did not converge")]
    Eigen {
        /// Which matrix.
        what: &'static str,
    },
    /// A simulation diverged (state above a bound or not finite).
    #[error("mvs simulation diverged at t = {time:.4} s ({what})")]
    Diverged {
        /// Time of divergence (s).
        time: f64,
        /// What exceeded its bound.
        what: &'static str,
    },
    /// Inputs of inconsistent lengths.
    #[error("mvs {what}: expected {expected} values, got {got}")]
    Length {
        /// Which input.
        what: &'static str,
        /// Expected length.
        expected: usize,
        /// Actual length.
        got: usize,
    },
}

/// Yang's `[x, y, z, gamma, beta, alpha]` (or a generalized force `[F; tau]`) to flexhex's
/// `[angular; linear]` order `[gamma, beta, alpha, x, y, z]`.
pub fn to_flexhex(q_yang: &Vector6) -> Vector6 {
    Vector6::new(
        q_yang[3], q_yang[4], q_yang[5], q_yang[0], q_yang[1], q_yang[2],
    )
}

/// flexhex's `[angular; linear]` to Yang's `[x, y, z, gamma, beta, alpha]` order.
pub fn from_flexhex(chi: &Vector6) -> Vector6 {
    Vector6::new(chi[3], chi[4], chi[5], chi[0], chi[1], chi[2])
}

/// Axis labels in Yang's order, as used in output (`ax, ay, az, arx, ary, arz`).
pub const AXIS_LABELS: [&str; 6] = ["ax", "ay", "az", "arx", "ary", "arz"];

pub(crate) fn check_finite(what: &'static str, v: &Vector6) -> Result<(), MvsError> {
    for (index, &value) in v.iter().enumerate() {
        if !value.is_finite() {
            return Err(MvsError::NonFinite { what, index, value });
        }
    }
    Ok(())
}
