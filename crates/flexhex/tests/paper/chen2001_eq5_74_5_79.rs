//! Chen 2001 Sec. 5.3: the four-legged fast steering mirror. The Jacobians (5.74), (5.76)
//! are derived from the geometry through (5.15) (not typed in), and the mappings (5.75),
//! (5.77), (5.78), (5.79) from Theorems 5.3-5.5 with identity weights, each compared with
//! the printed matrix to 1e-12.

use flexhex::prioritized::fsm::FastSteeringMirror;
use flexhex::prioritized::velocity::{self, VelocityWeights};
use flexhex::prioritized::{Failure, Theorem};
use nalgebra::DMatrix;

const TOL: f64 = 1e-12;

fn assert_close(what: &str, got: &DMatrix<f64>, printed: &DMatrix<f64>) {
    assert_eq!(got.shape(), printed.shape(), "{what}: shape");
    let err = (got - printed).abs().max();
    assert!(
        err < TOL,
        "{what}: max error {err:e}\n got {got}\n printed {printed}"
    );
}

fn nominal() -> flexhex::prioritized::DifferentialKinematics {
    FastSteeringMirror::unit_cube()
        .constrained_model()
        .unwrap()
        .differential_kinematics()
        .unwrap()
}

fn torque_failure_1() -> flexhex::prioritized::DifferentialKinematics {
    FastSteeringMirror::unit_cube()
        .constrained_model()
        .unwrap()
        .with_failures(&[Failure::torque(0)])
        .unwrap()
        .differential_kinematics()
        .unwrap()
}

#[test]
fn eq5_74_manipulability_jacobian_from_geometry() {
    let dk = nominal();
    let printed = DMatrix::from_row_slice(
        3,
        4,
        &[
            -0.5, -0.5, 0.5, 0.5, //
            0.5, -0.5, -0.5, 0.5, //
            0.25, 0.25, 0.25, 0.25,
        ],
    );
    assert_close("(5.74)", &dk.manipulability_jacobian, &printed);
    assert_eq!(dk.active_joints, vec![0, 1, 2, 3]);
    // the mirror is held: no free motion, no unstable singularity
    assert!(!dk.singularity.unstable && !dk.singularity.unmanipulable);
    assert_eq!(dk.singularity.free_motion_dim, 0);
    // 12 constraint rows, 10 passive coordinates of full column rank: 2 internal forces
    // (one in the mirror plane held by the hinges, one loading the four redundant legs)
    assert_eq!(dk.singularity.internal_force_dim, 2);
    assert!(dk.feasibility().is_feasible());
}

#[test]
fn eq5_75_same_mapping_from_theorems_5_3_5_4_5_5() {
    let dk = nominal();
    let (jm, js) = (dk.major_jacobian(), dk.secondary_jacobian());
    let w = VelocityWeights::identity(4, 1);
    let printed = DMatrix::from_row_slice(
        4,
        2,
        &[
            -0.5, 0.5, //
            -0.5, -0.5, //
            0.5, -0.5, //
            0.5, 0.5,
        ],
    );
    let t54 = velocity::min_joint(&jm, &js, &w.w1).unwrap();
    let t55 = velocity::min_secondary(&jm, &js, &w.w2).unwrap();
    let t53 = velocity::joint_and_secondary(&jm, &js, &w.w1, &w.w2).unwrap();
    assert_eq!(t53.theorem, Theorem::T5_3);
    assert_close("(5.75) by Theorem 5.4 (5.35)", &t54.major, &printed);
    assert_close("(5.75) by Theorem 5.5 (5.38)", &t55.major, &printed);
    assert_close("(5.75) by Theorem 5.3 (5.30)", &t53.major, &printed);
}

#[test]
fn eq5_76_jacobian_after_torque_failure_of_actuator_1() {
    let dk = torque_failure_1();
    let printed = DMatrix::from_row_slice(
        3,
        3,
        &[
            -1.0, 1.0, 0.0, //
            0.0, -1.0, 1.0, //
            0.5, 0.0, 0.5,
        ],
    );
    assert_close("(5.76)", &dk.manipulability_jacobian, &printed);
    assert_eq!(dk.active_joints, vec![1, 2, 3]);
    assert!(dk.passive_joints.contains(&0));
    // leg 1 moves passively but the mirror stays held: constrained systems tolerate the
    // torque failure (J_Tp null(J_Cp) = 0, Sec. 5.1.2)
    assert!(!dk.singularity.unstable);
    assert!(dk.feasibility().is_feasible());
}

#[test]
fn eq5_77_min_joint_motion_after_failure() {
    let dk = torque_failure_1();
    let w = VelocityWeights::identity(3, 1);
    let got = velocity::min_joint(&dk.major_jacobian(), &dk.secondary_jacobian(), &w.w1).unwrap();
    let printed = DMatrix::from_row_slice(3, 2, &[-2.0, -1.0, 1.0, -1.0, 1.0, 2.0]) / 3.0;
    assert_close("(5.77)", &got.major, &printed);
}

#[test]
fn eq5_78_min_secondary_motion_after_failure() {
    let dk = torque_failure_1();
    let w = VelocityWeights::identity(3, 1);
    let got =
        velocity::min_secondary(&dk.major_jacobian(), &dk.secondary_jacobian(), &w.w2).unwrap();
    let printed = DMatrix::from_row_slice(3, 2, &[-0.5, -0.5, 0.5, -0.5, 0.5, 0.5]);
    assert_close("(5.78)", &got.major, &printed);
    // it does not move z at all
    let dz = dk.secondary_jacobian() * &got.major;
    assert!(dz.abs().max() < TOL);
}

#[test]
fn eq5_79_joint_plus_secondary_after_failure() {
    let dk = torque_failure_1();
    let w = VelocityWeights::identity(3, 1);
    let got =
        velocity::joint_and_secondary(&dk.major_jacobian(), &dk.secondary_jacobian(), &w.w1, &w.w2)
            .unwrap();
    let printed = DMatrix::from_row_slice(3, 2, &[-5.0, -3.0, 3.0, -3.0, 3.0, 5.0]) / 8.0;
    assert_close("(5.79)", &got.major, &printed);
}

#[test]
fn fsm_general_weights_dispatch_picks_the_theorem() {
    let dk = torque_failure_1();
    let (jm, js) = (dk.major_jacobian(), dk.secondary_jacobian());
    let both = velocity::optimal_velocity_mapping(&jm, &js, &VelocityWeights::identity(3, 1));
    assert_eq!(both.unwrap().theorem, Theorem::T5_3);
    let w = VelocityWeights {
        w1: DMatrix::identity(3, 3),
        w2: DMatrix::zeros(1, 1),
    };
    let joint = velocity::optimal_velocity_mapping(&jm, &js, &w).unwrap();
    assert_eq!(joint.theorem, Theorem::T5_4);
    let w = VelocityWeights {
        w1: DMatrix::zeros(3, 3),
        w2: DMatrix::identity(1, 1),
    };
    let sec = velocity::optimal_velocity_mapping(&jm, &js, &w).unwrap();
    assert_eq!(sec.theorem, Theorem::T5_5);
}

#[test]
fn fsm_redundant_legs_compatibility_and_constrained_mappings_agree_with_printed() {
    // four legs for three DOF: only leg motions with l1 - l2 + l3 - l4 = 0 are possible
    let dk = nominal();
    assert_eq!(dk.compatibility.nrows(), 1);
    let e = dk.compatibility.row(0).into_owned();
    let expect = nalgebra::RowDVector::from_row_slice(&[0.5, -0.5, 0.5, -0.5]);
    assert!(
        (&e - &expect).abs().max() < TOL || (&e + &expect).abs().max() < TOL,
        "{e}"
    );
    // the mappings with the compatibility rows imposed are still (5.75)
    let printed = DMatrix::from_row_slice(4, 2, &[-0.5, 0.5, -0.5, -0.5, 0.5, -0.5, 0.5, 0.5]);
    for obj in [
        flexhex::prioritized::Objective::Joint,
        flexhex::prioritized::Objective::Secondary,
        flexhex::prioritized::Objective::Both,
    ] {
        let m = flexhex::prioritized::optimal_mapping(&dk, obj, None).unwrap();
        assert_close("(5.75) with compatibility", &m.major, &printed);
    }
}

#[test]
fn fsm_survives_a_position_failure_of_any_leg_giving_up_z() {
    let model = FastSteeringMirror::unit_cube().constrained_model().unwrap();
    for k in 0..4 {
        let dk = model
            .with_failures(&[Failure::position(k)])
            .unwrap()
            .differential_kinematics()
            .unwrap();
        // (5.21): the columns of (5.74) without leg k
        let nominal = nominal().manipulability_jacobian;
        let cols: Vec<usize> = (0..4).filter(|&i| i != k).collect();
        let expect = DMatrix::from_fn(3, 3, |r, c| nominal[(r, cols[c])]);
        assert_close("(5.21)", &dk.manipulability_jacobian, &expect);
        assert!(dk.feasibility().is_feasible());
        let m = flexhex::prioritized::optimal_mapping(
            &dk,
            flexhex::prioritized::Objective::Joint,
            None,
        )
        .unwrap();
        // pointing achieved exactly, and the leg motions are compatible
        let jm = dk.major_jacobian();
        assert_close("J_m S", &(&jm * &m.major), &DMatrix::identity(2, 2));
        assert!((&dk.compatibility * &m.major).abs().max() < TOL);
        // three legs, two pointing rows and one compatibility row: a unique mapping
        let m2 = flexhex::prioritized::optimal_mapping(
            &dk,
            flexhex::prioritized::Objective::Secondary,
            None,
        )
        .unwrap();
        assert_close("unique", &m2.major, &m.major);
    }
}

#[test]
fn eq5_77_5_78_5_79_through_optimal_mapping_of_the_reconfigured_model() {
    // the same matrices through the model-level entry point (feasibility check and
    // compatibility rows: none here, leg 1 is passive and the rest is not redundant)
    use flexhex::prioritized::{Objective, optimal_mapping};
    let dk = torque_failure_1();
    assert_eq!(dk.compatibility.nrows(), 0);
    let cases = [
        (
            Objective::Joint,
            DMatrix::from_row_slice(3, 2, &[-2.0, -1.0, 1.0, -1.0, 1.0, 2.0]) / 3.0,
            "(5.77)",
        ),
        (
            Objective::Secondary,
            DMatrix::from_row_slice(3, 2, &[-0.5, -0.5, 0.5, -0.5, 0.5, 0.5]),
            "(5.78)",
        ),
        (
            Objective::Both,
            DMatrix::from_row_slice(3, 2, &[-5.0, -3.0, 3.0, -3.0, 3.0, 5.0]) / 8.0,
            "(5.79)",
        ),
    ];
    for (obj, printed, eq) in cases {
        let m = optimal_mapping(&dk, obj, None).unwrap();
        assert_close(eq, &m.major, &printed);
    }
}
