//! Spatial vectors `[angular; linear]`, skew matrices, rotations and poses.
//!
//! The order follows Chen 2001 eq. (1.12): `chi = [theta_x, theta_y, theta_z, T_x, T_y, T_z]`,
//! as in Featherstone and Drake. Wrenches are `[torque; force]`.

use crate::{Matrix6, Vector6};
use nalgebra::{Isometry3, Matrix3, Rotation3, Translation3, UnitQuaternion, Vector3};

/// The pose of one frame in another (`x_bp`: the pose of {P} in {B}).
pub type Pose = Isometry3<f64>;

/// The skew-symmetric matrix `[v]x` with `[v]x w = v x w`.
pub fn skew(v: &Vector3<f64>) -> Matrix3<f64> {
    Matrix3::new(0.0, -v.z, v.y, v.z, 0.0, -v.x, -v.y, v.x, 0.0)
}

/// Split a spatial vector into its angular and linear parts.
pub fn split(v: &Vector6) -> (Vector3<f64>, Vector3<f64>) {
    (
        Vector3::new(v[0], v[1], v[2]),
        Vector3::new(v[3], v[4], v[5]),
    )
}

/// Join angular and linear parts into a spatial vector `[angular; linear]`.
pub fn join(angular: &Vector3<f64>, linear: &Vector3<f64>) -> Vector6 {
    Vector6::new(
        angular.x, angular.y, angular.z, linear.x, linear.y, linear.z,
    )
}

/// The 6x6 block-diagonal rotation `diag(R, R)` acting on `[angular; linear]` vectors
/// (the "6x6 rotation matrix" of Chen 2001 Sec. 1.2).
pub fn block_rotation(r: &Rotation3<f64>) -> Matrix6 {
    let mut m = Matrix6::zeros();
    let rm = r.matrix();
    m.fixed_view_mut::<3, 3>(0, 0).copy_from(rm);
    m.fixed_view_mut::<3, 3>(3, 3).copy_from(rm);
    m
}

/// A pose from a small motion `chi = [theta; T]`: rotation by the rotation vector `theta`
/// (axis-angle, rad) and translation `T` (m).
pub fn pose_from_chi(chi: &Vector6) -> Pose {
    let (theta, t) = split(chi);
    Isometry3::from_parts(
        Translation3::from(t),
        UnitQuaternion::from_scaled_axis(theta),
    )
}

/// The inverse of [`pose_from_chi`]: `[rotation vector; translation]` of a pose.
pub fn chi_from_pose(pose: &Pose) -> Vector6 {
    join(&pose.rotation.scaled_axis(), &pose.translation.vector)
}

/// The 6x6 spatial rigid-body inertia about the centre of mass, in `[angular; linear]` order:
/// `diag(I_c, m I_3)`. This is Chen 2001's `^P M_x` with the blocks ordered as `chi`.
pub fn rigid_body_inertia(mass: f64, inertia_c: &Matrix3<f64>) -> Matrix6 {
    let mut m = Matrix6::zeros();
    m.fixed_view_mut::<3, 3>(0, 0).copy_from(inertia_c);
    m.fixed_view_mut::<3, 3>(3, 3)
        .copy_from(&(Matrix3::identity() * mass));
    m
}

/// The 6x6 transform `X` that maps a small motion `[theta; T]` of a reference point `o`
/// to the motion of the point at offset `r` from `o`: `[theta; T + theta x r]`.
/// Its transpose maps a wrench at the point `o + r` to the equivalent wrench at `o`.
pub fn motion_transform(r: &Vector3<f64>) -> Matrix6 {
    let mut x = Matrix6::identity();
    // T_r = T + theta x r = T - [r]x theta
    x.fixed_view_mut::<3, 3>(3, 0).copy_from(&(-skew(r)));
    x
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn skew_is_cross_product() {
        let a = Vector3::new(1.0, -2.0, 0.5);
        let b = Vector3::new(0.3, 4.0, -1.0);
        assert!((skew(&a) * b - a.cross(&b)).norm() < 1e-15);
    }

    #[test]
    fn chi_round_trip() {
        let chi = Vector6::new(0.01, -0.02, 0.03, 1e-3, -2e-3, 5e-4);
        let back = chi_from_pose(&pose_from_chi(&chi));
        assert!((back - chi).norm() < 1e-14);
    }

    #[test]
    fn motion_transform_moves_point() {
        let r = Vector3::new(0.1, 0.2, -0.3);
        let theta = Vector3::new(1e-3, 2e-3, -1e-3);
        let t = Vector3::new(0.0, 0.0, 1e-4);
        let out = motion_transform(&r) * join(&theta, &t);
        let (_, lin) = split(&out);
        assert!((lin - (t + theta.cross(&r))).norm() < 1e-16);
    }
}
