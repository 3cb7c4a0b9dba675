//! The rotation convention of `analysis::stroke` (a rotation vector `theta` in {B} axes about
//! the reference point, `R = exp([theta]x)`) against PI's U-V-W (U about X, then V about the
//! moved Y, then W about the twice-moved Z: `R = Rx(U) Ry(V) Rz(W)`), as the table of
//! `flexhex stroke --help` and the README state: `theta = log(Rx(U) Ry(V) Rz(W)) = (U + VW/2,
//! V - UW/2, W + UV/2) + O(3)`, and back `V = asin(R13)`, `U = atan2(-R23, R33)`, `W =
//! atan2(-R12, R11)`. Checked for a small (tens of urad) and a large (tenths of rad) rotation,
//! on the rotation and on the exact strut lengths of the Dehaeze platform.

use flexhex::Vector6;
use flexhex::analysis::stroke::pose_after;
use flexhex::kinematics::inverse;
use nalgebra::{Point3, Rotation3, Vector3};

fn pi_uvw(u: f64, v: f64, w: f64) -> Rotation3<f64> {
    // Moving axes: each rotation about the axis of the frame already rotated, i.e. the
    // product in application order.
    Rotation3::from_axis_angle(&Vector3::x_axis(), u)
        * Rotation3::from_axis_angle(&Vector3::y_axis(), v)
        * Rotation3::from_axis_angle(&Vector3::z_axis(), w)
}

/// The rotation vector of `r`, accurate at small angles: `sin(t) k = vee(R - R^T) / 2`,
/// `cos(t) = (tr R - 1) / 2`, `t = atan2(|sin(t) k|, cos(t))` (angles below pi).
fn log_so3(r: &Rotation3<f64>) -> Vector3<f64> {
    let m = r.matrix();
    let s = Vector3::new(
        m[(2, 1)] - m[(1, 2)],
        m[(0, 2)] - m[(2, 0)],
        m[(1, 0)] - m[(0, 1)],
    ) / 2.0;
    let c = (m.trace() - 1.0) / 2.0;
    let t = s.norm().atan2(c);
    if s.norm() == 0.0 {
        s
    } else {
        s * (t / s.norm())
    }
}

/// PI's U, V, W of a rotation matrix (the table's inverse formulas).
fn uvw_of(r: &Rotation3<f64>) -> [f64; 3] {
    let m = r.matrix();
    [
        (-m[(1, 2)]).atan2(m[(2, 2)]),
        m[(0, 2)].asin(),
        (-m[(0, 1)]).atan2(m[(0, 0)]),
    ]
}

/// Dehaeze's general platform (as `examples/dehaeze_general.toml`): joints on rings.
fn hexapod() -> flexhex::geometry::Hexapod {
    let ring = |r: f64, deg: [f64; 6], z: f64| {
        deg.map(|a: f64| Point3::new(r * a.to_radians().cos(), r * a.to_radians().sin(), z))
    };
    let strut = flexhex::geometry::Strut {
        moving_mass: 0.0,
        stiffness: 20e6,
        damping: 20.0,
        joints: Default::default(),
    };
    flexhex::geometry::Hexapod::from_home_points(
        "dehaeze_general",
        ring(0.115, [-10.0, 10.0, 110.0, 130.0, 230.0, 250.0], 0.015),
        ring(0.090, [-50.0, 50.0, 70.0, 170.0, 190.0, -70.0], 0.075),
        Point3::new(0.0, 0.0, 0.135),
        flexhex::geometry::RigidBody {
            mass: 1.0,
            inertia_c: nalgebra::Matrix3::from_diagonal(&Vector3::new(2.5e-3, 2.5e-3, 5e-3)),
        },
        [strut; 6],
    )
    .unwrap()
    .0
}

/// Strut lengths after rotating the payload by `r` about its centre of mass, directly from
/// the joint points (no library kinematics).
fn lengths_direct(hex: &flexhex::geometry::Hexapod, r: &Rotation3<f64>) -> [f64; 6] {
    let c = hex.com_home_b();
    let p = hex.payload_home_b();
    std::array::from_fn(|i| (c + r * (p[i] - c) - hex.base_b[i]).norm())
}

fn check(u: f64, v: f64, w: f64, second_order_tol: f64) {
    let r_pi = pi_uvw(u, v, w);
    // Fixed-axes reading: W about Z first, then V about Y, then U about X: the same matrix.
    let fixed = Rotation3::from_axis_angle(&Vector3::x_axis(), u)
        * (Rotation3::from_axis_angle(&Vector3::y_axis(), v)
            * Rotation3::from_axis_angle(&Vector3::z_axis(), w));
    assert!((r_pi.matrix() - fixed.matrix()).amax() < 1e-15);
    let theta = log_so3(&r_pi);
    // Our rotation vector reproduces PI's rotation (through the stroke module's pose).
    let hex = hexapod();
    let chi = Vector6::new(theta.x, theta.y, theta.z, 0.0, 0.0, 0.0);
    let pose = pose_after(&hex, &Point3::origin(), &chi);
    let r_ours =
        pose.rotation.to_rotation_matrix() * hex.home_bp.rotation.to_rotation_matrix().inverse();
    assert!(
        (r_ours.matrix() - r_pi.matrix()).amax() < 1e-14,
        "{u} {v} {w}"
    );
    // ... and PI's angles back from it.
    let back = uvw_of(&r_ours);
    for (a, b) in back.iter().zip([u, v, w]) {
        assert!((a - b).abs() < 1e-13, "{back:?} vs {u} {v} {w}");
    }
    // The exact strut lengths agree.
    let l = inverse(&hex, &pose).unwrap().lengths;
    let ld = lengths_direct(&hex, &r_pi);
    for i in 0..6 {
        assert!(
            (l[i] - ld[i]).abs() < 1e-15,
            "strut {}: {} vs {}",
            i + 1,
            l[i],
            ld[i]
        );
    }
    // The second-order relation theta = (U + VW/2, V - UW/2, W + UV/2).
    let bch = Vector3::new(u + v * w / 2.0, v - u * w / 2.0, w + u * v / 2.0);
    assert!(
        (theta - bch).amax() <= second_order_tol,
        "{u} {v} {w}: theta {theta:?} vs second order {bch:?}"
    );
    // ... which is not the naive (U, V, W).
    assert!((theta - Vector3::new(u, v, w)).amax() > 0.4 * (v * w).abs().max((u * w).abs()));
}

#[test]
fn rotation_vector_vs_pi_uvw_small_rotation() {
    // Tens of urad: the difference from (U, V, W) is ~1e-10 rad, the third order ~1e-14.
    check(30e-6, -20e-6, 10e-6, 1e-13);
}

#[test]
fn rotation_vector_vs_pi_uvw_large_rotation() {
    // Tenths of a radian: exact conversion; the second-order formula is off at third order.
    check(0.3, -0.2, 0.5, 0.02);
    // And the naive reading (U, V, W) as a rotation vector moves the struts by millimetres.
    let hex = hexapod();
    let naive = pose_after(
        &hex,
        &Point3::origin(),
        &Vector6::new(0.3, -0.2, 0.5, 0.0, 0.0, 0.0),
    );
    let l = inverse(&hex, &naive).unwrap().lengths;
    let ld = lengths_direct(&hex, &pi_uvw(0.3, -0.2, 0.5));
    let worst = (0..6).map(|i| (l[i] - ld[i]).abs()).fold(0.0, f64::max);
    assert!(worst > 1e-3, "{worst}");
}
