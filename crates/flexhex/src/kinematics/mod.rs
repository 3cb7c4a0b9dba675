//! Kinematics: inverse kinematics, the strut Jacobian, forward kinematics by Newton
//! iteration, and the base-motion quantities of Chen 2001 eqs. (1.3)-(1.5).
//!
//! The strut Jacobian maps payload motion to strut-length change, `dl = J dchi`, with
//! `chi = [theta; T]` (Chen 2001 eq. 1.12): `theta` a small rotation of {P} expressed in {B}
//! axes and `T` the translation of the reference point (the payload centre of mass, the
//! origin of {P}, unless a function says otherwise), in {B}. Row `i` is
//! `[ (p_i x u_i)^T, u_i^T ]` with `p_i` the payload joint relative to the reference point and
//! `u_i` the unit strut direction from base joint to payload joint, both in {B}. Strut forces
//! `f` then give the payload wrench `J^T f` (`[torque; force]` about the reference point).

use crate::geometry::{GeometryError, Hexapod, Validation};
use crate::spatial::{Pose, join, motion_transform, pose_from_chi};
use crate::{Matrix6, Vector6};
use nalgebra::{Point3, Unit, Vector3};

/// Errors of the kinematics.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum KinematicsError {
    /// A strut has zero length at the requested pose.
    #[error("strut {strut} has zero length at this pose")]
    ZeroLength {
        /// Strut number (1..6).
        strut: usize,
    },
    /// The Jacobian is singular (or nearly) at the pose.
    #[error("singular pose: strut Jacobian condition number {condition:e}")]
    Singular {
        /// 2-norm condition number.
        condition: f64,
    },
    /// Newton's method did not converge.
    #[error(
        "forward kinematics did not converge in {iterations} iterations (length residual {residual:e} m, tolerance {tolerance:e} m)"
    )]
    NoConvergence {
        /// Iterations made.
        iterations: usize,
        /// Final max |l(x) - l*| (m).
        residual: f64,
        /// Requested tolerance (m).
        tolerance: f64,
    },
    /// Requested strut lengths are not finite or not positive.
    #[error("strut {strut} length must be positive and finite, got {value}")]
    BadLength {
        /// Strut number (1..6).
        strut: usize,
        /// Given value (m).
        value: f64,
    },
}

/// Strut state at a pose: lengths, unit directions and payload joint positions, all in {B}.
#[derive(Debug, Clone, PartialEq)]
pub struct StrutState {
    /// Strut lengths `|p_i - q_i|` (m).
    pub lengths: Vector6,
    /// Unit strut directions `u_i` from base joint to payload joint, in {B}.
    pub units_b: [Unit<Vector3<f64>>; 6],
    /// Payload joints in {B}.
    pub payload_b: [Point3<f64>; 6],
}

/// Inverse kinematics: strut lengths and directions at pose `x_bp` of {P} in {B}.
///
/// # Errors
/// [`KinematicsError::ZeroLength`] when a payload joint meets its base joint.
pub fn inverse(hex: &Hexapod, x_bp: &Pose) -> Result<StrutState, KinematicsError> {
    let payload_b = hex.payload_p.map(|p| x_bp * p);
    let mut lengths = Vector6::zeros();
    let mut units_b = [Unit::new_unchecked(Vector3::z()); 6];
    for i in 0..6 {
        let d = payload_b[i] - hex.base_b[i];
        let l = d.norm();
        if !(l > 0.0) {
            return Err(KinematicsError::ZeroLength { strut: i + 1 });
        }
        lengths[i] = l;
        units_b[i] = Unit::new_unchecked(d / l);
    }
    Ok(StrutState {
        lengths,
        units_b,
        payload_b,
    })
}

/// Jacobian rows `[ (r_i x u_i)^T, u_i^T ]` for joint offsets `r_i` from the reference point.
fn rows(offsets: &[Vector3<f64>; 6], units: &[Unit<Vector3<f64>>; 6]) -> Matrix6 {
    let mut j = Matrix6::zeros();
    for i in 0..6 {
        let row = join(&offsets[i].cross(&units[i]), &units[i]);
        for k in 0..6 {
            j[(i, k)] = row[k];
        }
    }
    j
}

/// The strut Jacobian at pose `x_bp` about the payload centre of mass, without the
/// singularity check (used by [`check_home`] itself).
pub(crate) fn jacobian_unchecked(hex: &Hexapod, x_bp: &Pose) -> Matrix6 {
    let payload_b = hex.payload_p.map(|p| x_bp * p);
    let com = x_bp.translation.vector;
    let offsets = std::array::from_fn(|i| payload_b[i].coords - com);
    let units = std::array::from_fn(|i| {
        let d = payload_b[i] - hex.base_b[i];
        Unit::new_normalize(d)
    });
    rows(&offsets, &units)
}

fn condition(j: &Matrix6) -> f64 {
    let sv = j.singular_values();
    let mn = sv.min();
    if mn > 0.0 {
        sv.max() / mn
    } else {
        f64::INFINITY
    }
}

/// Largest Jacobian condition number accepted before a pose is called singular.
pub const MAX_CONDITION: f64 = 1e10;

/// The strut Jacobian `J` (`dl = J dchi`) at pose `x_bp`, about the payload centre of mass
/// (Chen 2001 Sec. 1.2; rows `[ (p_i x u_i)^T, u_i^T ]`).
///
/// # Errors
/// [`KinematicsError::ZeroLength`], or [`KinematicsError::Singular`] when the condition
/// number exceeds [`MAX_CONDITION`].
pub fn jacobian(hex: &Hexapod, x_bp: &Pose) -> Result<Matrix6, KinematicsError> {
    inverse(hex, x_bp)?;
    let j = jacobian_unchecked(hex, x_bp);
    let c = condition(&j);
    if c > MAX_CONDITION {
        return Err(KinematicsError::Singular { condition: c });
    }
    Ok(j)
}

/// The strut Jacobian about a reference point `o_p` given in {P} (m), instead of the centre
/// of mass: `dl = J_o dchi_o` where `chi_o = [theta; T_o]` is the motion of the point `o`.
/// Since the centre of mass moves by `T_c = T_o + theta x (c - o)`,
/// `J_o = J X(c - o)` with `X` the motion transform of [`crate::spatial::motion_transform`].
///
/// # Errors
/// As [`jacobian`].
pub fn jacobian_about(
    hex: &Hexapod,
    x_bp: &Pose,
    o_p: &Point3<f64>,
) -> Result<Matrix6, KinematicsError> {
    let j = jacobian(hex, x_bp)?;
    let c_minus_o_b = x_bp.rotation * (-o_p.coords);
    Ok(j * motion_transform(&c_minus_o_b))
}

/// The base Jacobian `J_B`: `dq_s = J_B dchi_b` for a small motion `chi_b` of the base about
/// the {B} origin; row `i` is `[ (q_i x u_i)^T, u_i^T ]` (Chen 2001 eqs. 1.3-1.5, 1.11).
///
/// # Errors
/// As [`jacobian`].
pub fn base_jacobian(hex: &Hexapod, x_bp: &Pose) -> Result<Matrix6, KinematicsError> {
    let st = inverse(hex, x_bp)?;
    let offsets = hex.base_b.map(|q| q.coords);
    let j = rows(&offsets, &st.units_b);
    let c = condition(&j);
    if c > MAX_CONDITION {
        return Err(KinematicsError::Singular { condition: c });
    }
    Ok(j)
}

/// The base-to-payload-point Jacobian `J_c` of Chen 2001 eq. (1.11): the motion of the point
/// rigidly attached to the base that coincides with the payload centre of mass, for a base
/// motion `chi_b` about the {B} origin: `J_c = X(c)`, `c` the centre of mass in {B}.
pub fn base_to_com_jacobian(x_bp: &Pose) -> Matrix6 {
    motion_transform(&x_bp.translation.vector)
}

/// Projections of the attachment points on the struts (Chen 2001 eqs. 1.3-1.5):
/// `p_s = [u_i^T p_i]`, `q_s = [u_i^T q_i]`, so that `l = p_s - q_s`. Points in {B}.
///
/// # Errors
/// As [`inverse`].
pub fn strut_projections(
    hex: &Hexapod,
    x_bp: &Pose,
) -> Result<(Vector6, Vector6), KinematicsError> {
    let st = inverse(hex, x_bp)?;
    let ps = Vector6::from_fn(|i, _| st.units_b[i].dot(&st.payload_b[i].coords));
    let qs = Vector6::from_fn(|i, _| st.units_b[i].dot(&hex.base_b[i].coords));
    Ok((ps, qs))
}

/// Options of [`forward`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ForwardOptions {
    /// Stop when every strut length matches within this (m).
    pub tolerance: f64,
    /// Give up after this many Newton steps.
    pub max_iterations: usize,
}

impl Default for ForwardOptions {
    fn default() -> Self {
        Self {
            tolerance: 1e-13,
            max_iterations: 50,
        }
    }
}

/// Result of [`forward`].
#[derive(Debug, Clone, PartialEq)]
pub struct ForwardSolution {
    /// Pose of {P} in {B}.
    pub x_bp: Pose,
    /// Newton steps taken.
    pub iterations: usize,
    /// Final max |l(x) - l*| (m).
    pub residual: f64,
}

/// Forward kinematics: the pose with strut lengths `lengths`, by Newton's method from
/// `start` (usually the home pose). Each step solves `J dchi = l* - l(x)` and applies the
/// small motion `dchi` about the centre of mass: `R <- exp(dtheta) R`, `c <- c + dT`.
///
/// # Errors
/// [`KinematicsError::BadLength`] for a non-positive or non-finite length,
/// [`KinematicsError::Singular`] when an iterate is singular,
/// [`KinematicsError::NoConvergence`] when the tolerance is not met.
pub fn forward(
    hex: &Hexapod,
    lengths: &Vector6,
    start: &Pose,
    opts: ForwardOptions,
) -> Result<ForwardSolution, KinematicsError> {
    for i in 0..6 {
        if !(lengths[i].is_finite() && lengths[i] > 0.0) {
            return Err(KinematicsError::BadLength {
                strut: i + 1,
                value: lengths[i],
            });
        }
    }
    let mut x = *start;
    let mut residual = f64::INFINITY;
    for it in 0..=opts.max_iterations {
        let st = inverse(hex, &x)?;
        let err = lengths - st.lengths;
        residual = err.amax();
        if residual <= opts.tolerance {
            return Ok(ForwardSolution {
                x_bp: x,
                iterations: it,
                residual,
            });
        }
        if it == opts.max_iterations {
            break;
        }
        let j = jacobian(hex, &x)?;
        let dchi = j.lu().solve(&err).ok_or(KinematicsError::Singular {
            condition: f64::INFINITY,
        })?;
        let step = pose_from_chi(&dchi);
        x = Pose::from_parts(
            (x.translation.vector + step.translation.vector).into(),
            step.rotation * x.rotation,
        );
    }
    Err(KinematicsError::NoConvergence {
        iterations: opts.max_iterations,
        residual,
        tolerance: opts.tolerance,
    })
}

/// The second stage of hexapod validation: the strut Jacobian at home must be non-singular
/// (2-norm condition number below `1e10`, the same bound as [`MAX_CONDITION`]).
///
/// Geometry alone cannot tell (it sits below kinematics), so [`Hexapod::validate_geometry`]
/// checks everything else and this function the Jacobian; [`validate`] runs both.
///
/// # Errors
/// [`GeometryError::SingularJacobian`] with the condition number.
pub fn check_home(hex: &Hexapod) -> Result<(), GeometryError> {
    let j = jacobian_unchecked(hex, &hex.home_bp);
    let sv = j.singular_values();
    let (mx, mn) = (sv.max(), sv.min());
    let condition = if mn > 0.0 { mx / mn } else { f64::INFINITY };
    if !(condition < 1e10) {
        return Err(GeometryError::SingularJacobian { condition });
    }
    Ok(())
}

/// Full validation of a hexapod: [`Hexapod::validate_geometry`] (finite values, positive
/// masses and stiffnesses, non-degenerate joints, SPD inertia), then [`check_home`] (a
/// non-singular strut Jacobian at home).
///
/// # Errors
/// The first [`GeometryError`] found, in that order.
pub fn validate(hex: &Hexapod) -> Result<Validation, GeometryError> {
    let v = hex.validate_geometry()?;
    check_home(hex)?;
    Ok(v)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::reference;
    #[test]
    fn singular_jacobian_rejected() {
        // All six struts through one payload point: the payload can rotate freely about it.
        let mut h = reference::uw();
        let p0 = h.payload_p[0];
        h.payload_p = [p0; 6];
        let e = validate(&h).unwrap_err();
        // Payload joints all coincide, which the collinearity test catches first.
        assert!(
            e.to_string().contains("payload joints are collinear"),
            "{e}"
        );
        // A planar but degenerate case: rotate every strut to be vertical.
        let mut h = reference::uw();
        for i in 0..6 {
            let p = h.home_bp * h.payload_p[i];
            h.base_b[i] = Point3::new(p.x, p.y, p.z - 0.4);
        }
        let e = validate(&h).unwrap_err();
        assert!(
            e.to_string()
                .starts_with("singular geometry: the strut Jacobian"),
            "{e}"
        );
    }

    #[test]
    fn jacobian_matches_finite_difference() {
        let hex = reference::uw();
        let x0 = hex.home_bp;
        let j = jacobian(&hex, &x0).unwrap();
        let l0 = inverse(&hex, &x0).unwrap().lengths;
        let h = 1e-7;
        for k in 0..6 {
            let mut d = Vector6::zeros();
            d[k] = h;
            let step = pose_from_chi(&d);
            let x = Pose::from_parts(
                (x0.translation.vector + step.translation.vector).into(),
                step.rotation * x0.rotation,
            );
            let l = inverse(&hex, &x).unwrap().lengths;
            let col = (l - l0) / h;
            assert!((col - j.column(k)).amax() < 1e-6, "column {k}");
        }
    }

    #[test]
    fn uw_home_lengths_are_16_inches() {
        let hex = reference::uw();
        for l in hex.home_lengths() {
            assert!((l - reference::UW_STRUT_LENGTH).abs() < 1e-12);
        }
    }

    #[test]
    fn forward_bad_length_named() {
        let hex = reference::uw();
        let mut l = inverse(&hex, &hex.home_bp).unwrap().lengths;
        l[3] = f64::NAN;
        let e = forward(&hex, &l, &hex.home_bp, ForwardOptions::default()).unwrap_err();
        assert_eq!(
            e.to_string(),
            "strut 4 length must be positive and finite, got NaN"
        );
    }

    #[test]
    fn forward_reports_non_convergence() {
        let hex = reference::uw();
        let mut l = inverse(&hex, &hex.home_bp).unwrap().lengths;
        l[0] += 0.05;
        let e = forward(
            &hex,
            &l,
            &hex.home_bp,
            ForwardOptions {
                tolerance: 1e-13,
                max_iterations: 1,
            },
        )
        .unwrap_err();
        assert!(
            e.to_string()
                .starts_with("forward kinematics did not converge in 1 iterations"),
            "{e}"
        );
    }

    #[test]
    fn singular_pose_rejected() {
        // Make every strut vertical: no horizontal stiffness, J singular.
        let mut hex = reference::uw();
        for i in 0..6 {
            let p = hex.home_bp * hex.payload_p[i];
            hex.base_b[i] = Point3::new(p.x, p.y, p.z - 0.4);
        }
        let e = jacobian(&hex, &hex.home_bp).unwrap_err();
        assert!(matches!(e, KinematicsError::Singular { .. }), "{e}");
        assert!(
            e.to_string()
                .starts_with("singular pose: strut Jacobian condition number")
        );
    }

    #[test]
    fn base_jacobian_consistent_with_payload_jacobian() {
        // A payload locked to the base moves with it: J J_c = J_B (so Mq of eq. 1.11 vanishes).
        let hex = reference::uw();
        let j = jacobian(&hex, &hex.home_bp).unwrap();
        let jb = base_jacobian(&hex, &hex.home_bp).unwrap();
        let jc = base_to_com_jacobian(&hex.home_bp);
        assert!((j * jc - jb).amax() < 1e-14);
    }

    #[test]
    fn jacobian_about_com_is_jacobian() {
        let hex = reference::uw();
        let j = jacobian(&hex, &hex.home_bp).unwrap();
        let jo = jacobian_about(&hex, &hex.home_bp, &Point3::origin()).unwrap();
        assert!((j - jo).amax() < 1e-15);
    }
}
