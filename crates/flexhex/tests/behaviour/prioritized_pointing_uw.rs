//! Fault-tolerant pointing of the UW hexapod (beyond Chen 2001 Chapter 5): the twelve
//! single strut failures, theta_x and theta_y as major DOF. Each feasible mapping is checked
//! in the nonlinear kinematics (forward kinematics of the commanded strut lengths).

use flexhex::kinematics::{self, ForwardOptions};
use flexhex::prioritized::pointing::{self, single_failure_table};
use flexhex::prioritized::{Failure, FailureKind, Feasibility, Objective, PrioritizedError};
use flexhex::reference;
use flexhex::{Matrix6, Vector6};
use nalgebra::DMatrix;

fn uw_jacobian() -> (flexhex::geometry::Hexapod, Matrix6) {
    let hex = reference::uw();
    let j = kinematics::jacobian(&hex, &hex.home_bp).unwrap();
    (hex, j)
}

#[test]
fn nominal_pointing_mapping_is_the_pointing_rows_pseudo_inverse() {
    let (_, j) = uw_jacobian();
    let plan = pointing::fault_tolerant_pointing(&j, &[], Objective::Joint, None).unwrap();
    let jinv = j.try_inverse().unwrap();
    let jinv = DMatrix::from_fn(6, 6, |r, c| jinv[(r, c)]);
    // (5.15) of the hexapod model is J^-1
    assert!((&plan.task_jacobian - &jinv).abs().max() < 1e-9 * jinv.abs().max());
    let jm = jinv.rows(0, 2).into_owned();
    let s = plan.strut_mapping.unwrap();
    assert!((&jm * &s - DMatrix::identity(2, 2)).abs().max() < 1e-10);
    // min strut motion: S = J_m^+ (Theorem 5.4 with W1 = I)
    let pinv = jm.clone().pseudo_inverse(1e-12).unwrap();
    assert!((&s - pinv).abs().max() < 1e-10);
}

#[test]
fn uw_single_failure_table() {
    let (hex, j) = uw_jacobian();
    let table = single_failure_table(&j, Objective::Joint).unwrap();
    assert_eq!(table.len(), 12);
    let nominal = pointing::fault_tolerant_pointing(&j, &[], Objective::Joint, None).unwrap();
    let g0 = nominal.strut_gain.unwrap();
    println!(
        "nominal: strut gain {:.6e} m/rad, rms {:.6e}",
        g0,
        nominal.strut_gain_rms.unwrap()
    );
    let jinv = j.try_inverse().unwrap();
    for plan in &table {
        let f = plan.failures[0];
        let k = f.joint;
        match f.kind {
            FailureKind::Torque => {
                // the payload keeps the free motion J^-1 e_k, which tilts the pointing axis
                let free = jinv.column(k);
                let tilt = (free[0].powi(2) + free[1].powi(2)).sqrt() / free.norm();
                println!(
                    "torque:{}   infeasible, free motion J^-1 e_{} tilt fraction {tilt:.4}",
                    k + 1,
                    k + 1
                );
                assert!(tilt > 0.1, "strut {}: free motion barely tilts", k + 1);
                match &plan.feasibility {
                    Feasibility::Infeasible(PrioritizedError::Unstable { dim, .. }) => {
                        assert_eq!(*dim, 1)
                    }
                    other => panic!("torque:{}: {other:?}", k + 1),
                }
                assert!(plan.mapping.is_none());
            }
            FailureKind::Position => {
                assert!(plan.feasibility.is_feasible(), "position:{}", k + 1);
                let s = plan.strut_mapping.as_ref().unwrap();
                assert_eq!(s.row(k).abs().max(), 0.0, "locked strut must not move");
                let g = plan.strut_gain.unwrap();
                println!(
                    "position:{} feasible, strut gain {:.6e} m/rad ({:.3} x nominal), rms {:.6e}, cond {:.4} (isotropic {:.4})",
                    k + 1,
                    g,
                    g / g0,
                    plan.strut_gain_rms.unwrap(),
                    plan.condition_number.unwrap(),
                    plan.isotropic_condition_number.unwrap()
                );
                assert!(
                    g >= g0 * (1.0 - 1e-12),
                    "losing a strut cannot make pointing cheaper"
                );
                check_nonlinear(&hex, s, k);
            }
        }
    }
}

/// Command a small tilt through the mapping, solve the forward kinematics, and check the
/// attained rotation (to second order) and that the locked strut kept its length.
fn check_nonlinear(hex: &flexhex::geometry::Hexapod, s: &DMatrix<f64>, locked: usize) {
    let l0 = kinematics::inverse(hex, &hex.home_bp).unwrap().lengths;
    let d = 2e-5; // rad
    for (ax, ay) in [(d, 0.0), (0.0, d), (0.6 * d, -0.8 * d)] {
        let dl = s * nalgebra::DVector::from_vec(vec![ax, ay]);
        let l = l0 + Vector6::from_iterator(dl.iter().copied());
        assert_eq!(l[locked], l0[locked]);
        let sol = kinematics::forward(hex, &l, &hex.home_bp, ForwardOptions::default()).unwrap();
        let rel = sol.x_bp.rotation * hex.home_bp.rotation.inverse();
        let th = rel.scaled_axis();
        let err = ((th.x - ax).powi(2) + (th.y - ay).powi(2)).sqrt();
        assert!(
            err < 1e-3 * d,
            "strut {} locked: pointing error {err:e} rad for {d:e}",
            locked + 1
        );
    }
}

#[test]
fn secondary_objective_moves_the_payload_less() {
    let (_, j) = uw_jacobian();
    let jinv = j.try_inverse().unwrap();
    for k in 0..6 {
        let f = [Failure::position(k)];
        let pj = pointing::fault_tolerant_pointing(&j, &f, Objective::Joint, None).unwrap();
        let ps = pointing::fault_tolerant_pointing(&j, &f, Objective::Secondary, None).unwrap();
        let sec = |s: &DMatrix<f64>| {
            let chi = DMatrix::from_fn(6, 6, |r, c| jinv[(r, c)]) * s;
            chi.rows(2, 4).norm()
        };
        let (a, b) = (
            sec(pj.strut_mapping.as_ref().unwrap()),
            sec(ps.strut_mapping.as_ref().unwrap()),
        );
        assert!(
            b <= a + 1e-12,
            "strut {}: secondary motion {b} > {a}",
            k + 1
        );
        // Joint objective moves the struts less
        assert!(pj.strut_gain_rms.unwrap() <= ps.strut_gain_rms.unwrap() + 1e-15);
    }
    // a strut index beyond 6 is an error
    let e = pointing::fault_tolerant_pointing(&j, &[Failure::torque(6)], Objective::Joint, None)
        .unwrap_err();
    assert_eq!(e, PrioritizedError::JointOutOfRange { joint: 6, n: 6 });
    // a singular strut Jacobian too
    let mut js = j;
    let r0 = js.row(0).into_owned();
    js.set_row(1, &r0);
    assert!(matches!(
        pointing::hexapod_model(&js).unwrap_err(),
        PrioritizedError::RankDeficient {
            rank: 5,
            required: 6,
            ..
        }
    ));
}
