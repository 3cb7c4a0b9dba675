//! Stroke study on Dehaeze's general Stewart platform (stewart-simscape kinematic study, which
//! prints a required actuator stroke of 76.1 um for +-50 um in x, y, z and +-30 urad about x
//! and y, Jacobian 45 mm above the top plate), and the first-order invariant of the exact IK.

use flexhex::Vector6;
use flexhex::analysis::stroke::{MapOptions, conditioning_map, extension, reachable, stroke_study};
use flexhex::geometry::{Hexapod, RigidBody, Strut};
use nalgebra::{Matrix3, Point3};

/// The joints of `examples/dehaeze_general.toml` ({B} at the base bottom), with {P} (the centre
/// of mass here) 45 mm above the top plate (z = 135 mm), where Dehaeze computes his Jacobian (the
/// example puts the mass at the top plate; its stroke test passes `--about 0,0,0.045`).
fn dehaeze_general() -> Hexapod {
    let ring = |r: f64, deg: [f64; 6], z: f64| {
        deg.map(|a: f64| Point3::new(r * a.to_radians().cos(), r * a.to_radians().sin(), z))
    };
    let base = ring(0.115, [-10.0, 10.0, 110.0, 130.0, 230.0, 250.0], 0.015);
    let top = ring(0.090, [-50.0, 50.0, 70.0, 170.0, 190.0, -70.0], 0.075);
    let strut = Strut {
        moving_mass: 0.0,
        stiffness: 20e6,
        damping: 20.0,
        joints: Default::default(),
    };
    Hexapod::from_home_points(
        "dehaeze_general",
        base,
        top,
        Point3::new(0.0, 0.0, 0.135),
        RigidBody {
            mass: 1.0,
            inertia_c: Matrix3::from_diagonal(&nalgebra::Vector3::new(2.533e-3, 2.533e-3, 5e-3)),
        },
        [strut; 6],
    )
    .unwrap()
    .0
}

/// +-50 um in x, y, z and +-30 urad about x, y, in chi order [rx, ry, rz, x, y, z].
fn dehaeze_mobility() -> Vector6 {
    Vector6::new(30e-6, 30e-6, 0.0, 50e-6, 50e-6, 50e-6)
}

#[test]
fn dehaeze_kinematic_study_stroke_76_1_um() {
    let hex = dehaeze_general();
    let s = stroke_study(&hex, &dehaeze_mobility(), &Point3::origin()).unwrap();
    let jb = &s.jacobian_box;
    eprintln!(
        "jacobian box {:.3} .. {:.3} um, total {:.3} um; ik corners {:.4} .. {:.4} um, total {:.4} um",
        jb.overall_min() * 1e6,
        jb.overall_max() * 1e6,
        jb.total() * 1e6,
        s.ik_corners.overall_min() * 1e6,
        s.ik_corners.overall_max() * 1e6,
        s.ik_corners.total() * 1e6
    );
    eprintln!(
        "per axis (um): {:?}",
        s.per_axis.map(|r| r.map(|x| (x * 1e9).round() / 1e3))
    );
    eprintln!(
        "joint angles (urad): base {:?} payload {:?}",
        s.joint_angles.base.map(|x| x * 1e6),
        s.joint_angles.payload.map(|x| x * 1e6)
    );
    assert_eq!(s.corners, 32);
    // Pure motion along one axis at a time: the largest extension is +-38.05 um (y on
    // struts 4, 5), 76.1 um in total, as Dehaeze's kinematic study prints.
    let pure = s.per_axis.iter().flatten().copied().fold(0.0, f64::max);
    assert!(
        (2.0 * pure - 76.1e-6).abs() <= 0.1e-6,
        "pure-motion total {} um",
        2.0 * pure * 1e6
    );
    // The box needs more than any axis alone.
    assert!(jb.total() > 2.0 * pure);
    // The exact range over the corners needs at least what each axis alone needs.
    for k in 0..6 {
        for i in 0..6 {
            assert!(
                s.ik_corners.max[i] >= s.per_axis[k][i] - 1e-12,
                "strut {} axis {k}",
                i + 1
            );
            assert!(
                s.ik_corners.min[i] <= -s.per_axis[k][i] + 1e-12,
                "strut {} axis {k}",
                i + 1
            );
        }
    }
}

#[test]
fn tiny_mobility_exact_range_equals_jacobian_row_sums() {
    let hex = dehaeze_general();
    let m = dehaeze_mobility() * 1e-4;
    let s = stroke_study(&hex, &m, &Point3::new(0.01, -0.02, 0.03)).unwrap();
    for i in 0..6 {
        let first = s.jacobian_box.max[i];
        for (exact, sign) in [(s.ik_corners.max[i], 1.0), (s.ik_corners.min[i], -1.0)] {
            let rel = (sign * exact - first).abs() / first;
            assert!(rel <= 1e-6, "strut {}: {exact} vs {first} ({rel:e})", i + 1);
        }
    }
}

#[test]
fn reachable_box_corners_sit_on_the_stroke() {
    let hex = dehaeze_general();
    let o = Point3::origin();
    let stroke = 38e-6;
    let r = reachable(&hex, &dehaeze_mobility(), &o, stroke).unwrap();
    eprintln!("{r:?}");
    // Near first order for a micrometre stroke.
    assert!((r.box_scale_exact / r.box_scale_jacobian - 1.0).abs() < 1e-3);
    let s = stroke_study(&hex, &(dehaeze_mobility() * r.box_scale_exact), &o).unwrap();
    let worst = s
        .ik_corners
        .max
        .iter()
        .chain(s.ik_corners.min.iter())
        .map(|x| x.abs())
        .fold(0.0, f64::max);
    assert!(
        (worst - stroke).abs() <= 1e-9 * stroke,
        "{worst} vs {stroke}"
    );
    for k in 0..6 {
        let mut chi = Vector6::zeros();
        chi[k] = r.per_axis_exact[k];
        let a = extension(&hex, &o, &chi).unwrap().amax();
        chi[k] = -r.per_axis_exact[k];
        let b = extension(&hex, &o, &chi).unwrap().amax();
        assert!(
            (a.max(b) - stroke).abs() <= 1e-9 * stroke,
            "axis {k}: {a} {b}"
        );
    }
}

#[test]
fn conditioning_map_is_one_at_home() {
    let hex = dehaeze_general();
    let map = conditioning_map(
        &hex,
        &Point3::origin(),
        &MapOptions {
            axes: [3, 4],
            span: [0.02, 0.02],
            n: 5,
            offset: Vector6::zeros(),
        },
    )
    .unwrap();
    assert_eq!(map.u[2], 0.0);
    let d = map.distance[2][2].unwrap();
    assert!((d - 1.0).abs() < 1e-12, "{d}");
    assert!(
        map.condition
            .iter()
            .flatten()
            .all(|c| c.is_some_and(|c| c >= 1.0))
    );
}

#[test]
fn bad_mobility_named() {
    let hex = dehaeze_general();
    let mut m = dehaeze_mobility();
    m[3] = -1.0;
    let e = stroke_study(&hex, &m, &Point3::origin()).unwrap_err();
    assert!(e.to_string().contains("mobility = -1"), "{e}");
}
