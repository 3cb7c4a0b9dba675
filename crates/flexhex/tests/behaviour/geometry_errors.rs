//! The geometry check names the joint that is wrong (issue 13: a payload joint at 1e300 was
//! reported as "the base joints are collinear").

use flexhex::geometry::{GeometryError, MAX_COORDINATE};
use flexhex::kinematics;
use flexhex::reference;

#[test]
fn payload_joint_at_1e300_names_the_payload_joint_not_the_base() {
    let mut h = reference::uw();
    h.payload_p[0].x = 1e300;
    let e = h.validate_geometry().unwrap_err();
    assert_eq!(
        e,
        GeometryError::TooLarge {
            field: "payload joint 1 (x)".into(),
            value: 1e300,
            limit: MAX_COORDINATE,
        }
    );
    let msg = e.to_string();
    assert!(msg.starts_with("payload joint 1 (x) = 1e300 m"), "{msg}");
    assert!(!msg.contains("base"), "{msg}");
    // the full validation (geometry, then kinematics) reports the same
    let e = kinematics::validate(&h).unwrap_err().to_string();
    assert!(e.contains("payload joint 1 (x)"), "{e}");
}

#[test]
fn base_joint_too_large_names_the_base_joint() {
    let mut h = reference::uw();
    h.base_b[4].z = -1e31;
    let e = h.validate_geometry().unwrap_err().to_string();
    assert!(e.starts_with("base joint 5 (z) = -1e31 m exceeds"), "{e}");
}

#[test]
fn far_but_representable_payload_joint_does_not_blame_the_base() {
    // 1e20 m is below the coordinate limit: the strut lengths are 1e20 m, and the base (0.2 m
    // across, not collinear) must not be judged against them.
    let mut h = reference::uw();
    h.payload_p[2].y = 1e20;
    match h.validate_geometry() {
        Err(GeometryError::Collinear { which, .. }) => assert_eq!(which, "payload"),
        Err(e) => assert!(!e.to_string().contains("base"), "{e}"),
        Ok(_) => {}
    }
}

#[test]
fn collinear_payload_is_still_refused() {
    let mut h = reference::uw();
    for (i, p) in h.payload_p.iter_mut().enumerate() {
        *p = nalgebra::Point3::new(0.05 * i as f64, 0.0, 0.0);
    }
    let e = h.validate_geometry().unwrap_err();
    assert!(
        matches!(
            e,
            GeometryError::Collinear {
                which: "payload",
                ..
            }
        ),
        "{e}"
    );
}
