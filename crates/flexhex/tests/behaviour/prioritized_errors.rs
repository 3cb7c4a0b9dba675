//! Typed errors of the `prioritized` module: singular configurations, rank-deficient
//! weights, infeasible failures, malformed input.

use flexhex::prioritized::fsm::FastSteeringMirror;
use flexhex::prioritized::velocity::{self, Objective, VelocityWeights};
use flexhex::prioritized::{
    ConstrainedModel, Failure, Feasibility, JointKind, PrioritizedError, force, isotropic,
    optimal_mapping,
};
use nalgebra::DMatrix;

#[test]
fn unmanipulable_singularity_of_a_serial_arm() {
    // planar 3R arm stretched out: rows theta_z (major), x, y; the two position rows
    // of the task are dependent with the first... make J_m itself rank deficient
    let jt = DMatrix::from_row_slice(3, 3, &[1.0, 1.0, 1.0, 2.0, 2.0, 2.0, 0.0, 1.0, 0.5]);
    let dk = ConstrainedModel::serial(jt, 2)
        .unwrap()
        .differential_kinematics()
        .unwrap();
    assert!(dk.singularity.unmanipulable);
    match dk.feasibility() {
        Feasibility::Infeasible(PrioritizedError::Unmanipulable { rank, required, .. }) => {
            assert_eq!((rank, required), (1, 2));
        }
        other => panic!("expected unmanipulable, got {other:?}"),
    }
    let e = optimal_mapping(&dk, Objective::Joint, None).unwrap_err();
    assert!(
        matches!(
            e,
            PrioritizedError::Unmanipulable {
                rank: 1,
                required: 2,
                ..
            }
        ),
        "{e}"
    );
    // the theorems check it too
    let jm = dk.major_jacobian();
    let js = dk.secondary_jacobian();
    let e = velocity::min_joint(&jm, &js, &DMatrix::identity(3, 3)).unwrap_err();
    assert!(matches!(e, PrioritizedError::Unmanipulable { .. }));
    let e = force::min_torque(&jm, &js, &DMatrix::identity(3, 3)).unwrap_err();
    assert!(matches!(e, PrioritizedError::Unmanipulable { .. }));
    assert!(e.to_string().contains("rank 1 < 2"), "{e}");
}

#[test]
fn rank_deficient_weights_are_named() {
    let jm = DMatrix::from_row_slice(1, 3, &[1.0, 0.0, 0.0]);
    let js = DMatrix::from_row_slice(2, 3, &[0.0, 1.0, 0.0, 0.0, 0.0, 1.0]);
    let singular = DMatrix::from_diagonal(&nalgebra::DVector::from_vec(vec![1.0, 1.0, 0.0]));
    let e = velocity::min_joint(&jm, &js, &singular).unwrap_err();
    assert_eq!(
        e,
        PrioritizedError::RankDeficientWeight {
            name: "W1",
            size: 3,
            rank: 2,
            or_zero: ""
        }
    );
    let w2 = DMatrix::from_row_slice(2, 2, &[1.0, 2.0, 2.0, 4.0]);
    let e = velocity::min_secondary(&jm, &js, &w2).unwrap_err();
    assert!(matches!(
        e,
        PrioritizedError::RankDeficientWeight {
            name: "W2",
            rank: 1,
            ..
        }
    ));
    let e = velocity::optimal_velocity_mapping(
        &jm,
        &js,
        &VelocityWeights {
            w1: singular.clone(),
            w2: DMatrix::identity(2, 2),
        },
    )
    .unwrap_err();
    assert!(
        e.to_string().contains("W1 (3x3) is rank deficient: rank 2"),
        "{e}"
    );
    let e = force::torque_and_secondary(&jm, &js, &DMatrix::identity(3, 3), &w2).unwrap_err();
    assert!(matches!(
        e,
        PrioritizedError::RankDeficientWeight { name: "W4", .. }
    ));
    let e = force::optimal_force_mapping(
        &jm,
        &js,
        &force::ForceWeights {
            w3: DMatrix::zeros(3, 3),
            w4: DMatrix::zeros(2, 2),
        },
    )
    .unwrap_err();
    assert!(matches!(
        e,
        PrioritizedError::RankDeficientWeight {
            name: "W3",
            rank: 0,
            ..
        }
    ));
    // Theorem 5.9 needs J_s of full row rank
    let js_def = DMatrix::from_row_slice(2, 3, &[0.0, 1.0, 0.0, 0.0, 2.0, 0.0]);
    let e = force::secondary_force(&jm, &js_def, &DMatrix::identity(2, 2)).unwrap_err();
    assert!(matches!(
        e,
        PrioritizedError::RankDeficient {
            rank: 1,
            required: 2,
            ..
        }
    ));
    // wrong weight shape
    let e = velocity::min_joint(&jm, &js, &DMatrix::identity(2, 2)).unwrap_err();
    assert!(matches!(
        e,
        PrioritizedError::Shape {
            what: "weight W1",
            ..
        }
    ));
}

#[test]
fn infeasible_failures_of_the_mirror_say_why() {
    let model = FastSteeringMirror::unit_cube().constrained_model().unwrap();
    // torque failures of two legs: two actuators for three mirror DOF, the mirror wobbles
    let dk = model
        .with_failures(&[Failure::torque(0), Failure::torque(1)])
        .unwrap()
        .differential_kinematics()
        .unwrap();
    assert!(dk.singularity.unstable);
    let e = optimal_mapping(&dk, Objective::Both, None).unwrap_err();
    assert!(
        matches!(e, PrioritizedError::Unstable { dim: 1, .. }),
        "{e}"
    );
    // position failures of three legs: one leg cannot point about two axes
    let dk = model
        .with_failures(&[
            Failure::position(0),
            Failure::position(1),
            Failure::position(2),
        ])
        .unwrap()
        .differential_kinematics()
        .unwrap();
    let e = optimal_mapping(&dk, Objective::Joint, None).unwrap_err();
    assert!(
        matches!(e, PrioritizedError::Unmanipulable { required: 2, .. }),
        "{e}"
    );
    // a torque failure of a passive joint (a hinge) has no meaning
    let e = model.with_failures(&[Failure::torque(5)]).unwrap_err();
    assert_eq!(
        e,
        PrioritizedError::TorqueFailureOfPassiveJoint { joint: 5 }
    );
    let e = model.with_failures(&[Failure::position(14)]).unwrap_err();
    assert_eq!(e, PrioritizedError::JointOutOfRange { joint: 14, n: 14 });
}

#[test]
fn malformed_models_are_rejected() {
    let e = ConstrainedModel::new(
        DMatrix::zeros(3, 4),
        DMatrix::zeros(2, 5),
        vec![JointKind::Active; 4],
        2,
    )
    .unwrap_err();
    assert!(matches!(e, PrioritizedError::Shape { .. }));
    let e = ConstrainedModel::serial(DMatrix::zeros(3, 4), 4).unwrap_err();
    assert_eq!(e, PrioritizedError::MajorDof { major: 4, m: 3 });
    let mut jt = DMatrix::identity(2, 3);
    jt[(1, 2)] = f64::NAN;
    let e = ConstrainedModel::serial(jt, 1).unwrap_err();
    assert!(matches!(
        e,
        PrioritizedError::NonFinite { row: 1, col: 2, .. }
    ));
    // isotropic planning needs m < n and full rank
    let e = isotropic::isotropic_mapping(&DMatrix::identity(3, 3)).unwrap_err();
    assert_eq!(e, PrioritizedError::NotRedundant { m: 3, n: 3 });
    let e = isotropic::isotropic_mapping(&DMatrix::from_row_slice(
        2,
        3,
        &[1.0, 0.0, 0.0, 2.0, 0.0, 0.0],
    ))
    .unwrap_err();
    assert!(matches!(
        e,
        PrioritizedError::RankDeficient {
            rank: 1,
            required: 2,
            ..
        }
    ));
}
