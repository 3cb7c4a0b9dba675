//! Flexure joint stiffness (issue 17 item 3): the qualitative result of Dehaeze's
//! flexible-joint study (thesis, "flexible joints": the joints' bending stiffness is a
//! stiffness in parallel with the struts and lowers the damping IFF can reach), the analytic
//! translational block of `K_j`, linear vs nonlinear plant with stiff joints, and ideal joints
//! leaving the model unchanged.

use flexhex::analysis::isolation::{LoopSpec, StrutLoop, transmissibility};
use flexhex::control::{Compensator, PlantOutput};
use flexhex::geometry::{FlexureJoints, Hexapod};
use flexhex::model::{JointSpaceModel, joint_cartesian_stiffness};
use flexhex::sim::{
    LinearPlant, NonlinearConfig, NonlinearPlant, Plant, PlantInput, PlantOutput as Out,
};
use flexhex::spatial::pose_from_chi;
use flexhex::{Matrix6, Vector6, reference};
use nalgebra::{Matrix3, Point3, Vector3};

fn with_joints(kb: f64, kt: f64) -> Hexapod {
    let mut hex = reference::uw();
    for s in &mut hex.struts {
        s.joints = FlexureJoints::symmetric(kb, kt);
    }
    hex
}

/// Max over gains of the smallest damping ratio of the complex closed-loop poles under
/// decentralized IFF `g / (s + wi)` on the strut force sensors (a log scan of `g`).
fn iff_max_damping(hex: &Hexapod, wi: f64, w1: f64) -> f64 {
    let mut best = f64::NEG_INFINITY;
    let n = 121;
    for k in 0..n {
        let g = w1 * 10f64.powf(-2.0 + 4.0 * k as f64 / (n - 1) as f64);
        let lp = LoopSpec::Closed(Box::new(StrutLoop::decentralized(
            Compensator::iff(g, wi).unwrap(),
            PlantOutput::Force,
        )));
        let r = transmissibility(hex, &Point3::origin(), &lp, &[1.0]).unwrap();
        assert!(r.stable, "IFF closed loop unstable at g = {g}");
        let z = r
            .poles
            .iter()
            .filter(|p| p.im.abs() > 1e-9 * p.norm())
            .map(|p| -p.re / p.norm())
            .fold(f64::INFINITY, f64::min);
        best = best.max(z);
    }
    best
}

#[test]
fn dehaeze_flexible_joints_iff_max_damping_falls_with_bending_stiffness() {
    let m0 = JointSpaceModel::new(&reference::uw()).unwrap();
    let w1 = m0.modes().unwrap().natural_frequencies_hz[0] * 2.0 * std::f64::consts::PI;
    let wi = w1 / 10.0;
    let zetas: Vec<f64> = [0.0, 10.0, 100.0, 1000.0]
        .iter()
        .map(|&kb| iff_max_damping(&with_joints(kb, 0.0), wi, w1))
        .collect();
    eprintln!("IFF max damping vs k_b = 0, 10, 100, 1000 N m/rad: {zetas:?}");
    for w in zetas.windows(2) {
        assert!(w[1] < w[0], "not monotone: {zetas:?}");
    }
    // the stiffest joints cost a clear share of the damping
    assert!(zetas[3] < 0.8 * zetas[0], "{zetas:?}");
}

#[test]
fn joint_stiffness_translation_block_is_sum_kb_over_l2_perpendicular_projection() {
    let hex = with_joints(37.0, 5.0);
    let st = flexhex::kinematics::inverse(&hex, &hex.home_bp).unwrap();
    let kj = joint_cartesian_stiffness(&hex, &hex.home_bp).unwrap();
    let mut expect = Matrix3::zeros();
    for i in 0..6 {
        let u = st.units_b[i].into_inner();
        let l = st.lengths[i];
        expect += (Matrix3::identity() - u * u.transpose()) * (2.0 * 37.0 / (l * l));
    }
    let got = kj.fixed_view::<3, 3>(3, 3).into_owned();
    assert!(
        (got - expect).amax() <= 1e-12 * expect.amax(),
        "{got} vs {expect}"
    );
    // torsion only: K_j = sum k_t/2 S^T u u^T S, angular block only
    let hex = with_joints(0.0, 8.0);
    let kj = joint_cartesian_stiffness(&hex, &hex.home_bp).unwrap();
    let mut ang = Matrix3::zeros();
    for u in st.units_b {
        ang += u.into_inner() * u.into_inner().transpose() * 4.0;
    }
    assert!((kj.fixed_view::<3, 3>(0, 0) - ang).amax() < 1e-12 * ang.amax());
    assert_eq!(kj.fixed_view::<3, 3>(3, 3).amax(), 0.0);
}

#[test]
fn ideal_joints_leave_model_unchanged_and_stiff_joints_raise_modes() {
    let m0 = JointSpaceModel::new(&reference::uw()).unwrap();
    assert_eq!(m0.k_joint, Matrix6::zeros());
    assert_eq!(m0.total_stiffness(), m0.k);
    let f0 = m0.modes().unwrap().natural_frequencies_hz;
    let m1 = JointSpaceModel::new(&with_joints(100.0, 10.0)).unwrap();
    let f1 = m1.modes().unwrap().natural_frequencies_hz;
    for i in 0..6 {
        assert!(f1[i] > f0[i], "mode {i}: {} !> {}", f1[i], f0[i]);
    }
    // Cartesian stiffness = J^T K J + K_j
    let kj =
        joint_cartesian_stiffness(&with_joints(100.0, 10.0), &reference::uw().home_bp).unwrap();
    let diff = m1.cartesian_stiffness() - m0.cartesian_stiffness() - kj;
    assert!(diff.amax() < 1e-9 * kj.amax(), "{diff}");
}

/// Free response from a small initial displacement, no gravity: the nonlinear plant with the
/// joint torques from the actual strut directions against the linear plant with `K_jl`.
#[test]
fn linear_and_nonlinear_plants_agree_with_stiff_joints_small_motion() {
    let run = |hex: &Hexapod, lin_hex: &Hexapod| -> (f64, f64) {
        let cfg = NonlinearConfig {
            gravity_u: Vector3::zeros(),
            ..NonlinearConfig::default()
        };
        let mut nl = NonlinearPlant::new(hex, cfg).unwrap();
        let chi0 = Vector6::new(2e-6, -1e-6, 3e-6, 1e-7, 2e-7, -1.5e-7);
        nl.set_state(&(hex.home_bp * pose_from_chi(&chi0)), &Vector6::zeros());
        let mut lin = LinearPlant::new(lin_hex, cfg.dt).unwrap();
        let input = PlantInput {
            base: nl.rest_base(),
            ..PlantInput::default()
        };
        let mut o_nl = Out::default();
        let mut o_lin = Out::default();
        nl.step(&input, &mut o_nl).unwrap();
        let mut x = nalgebra::SVector::<f64, 12>::zeros();
        x.fixed_rows_mut::<6>(0).copy_from(&o_nl.extension);
        lin.set_state(&x);
        lin.step(&input, &mut o_lin).unwrap();
        let (mut err, mut peak) = (0.0f64, 0.0f64);
        for _ in 0..1500 {
            nl.step(&input, &mut o_nl).unwrap();
            lin.step(&input, &mut o_lin).unwrap();
            err = err.max((o_nl.extension - o_lin.extension).amax());
            peak = peak.max(o_lin.extension.amax());
        }
        (err, peak)
    };
    let stiff = with_joints(300.0, 30.0);
    let (err, peak) = run(&stiff, &stiff);
    eprintln!("stiff joints: max |l_nl - l_lin| = {err:e} m, peak {peak:e} m");
    assert!(err < 2e-3 * peak, "{err:e} vs {peak:e}");
    // the joints matter at this level: the linear plant without them is far off
    let (err0, _) = run(&stiff, &reference::uw());
    assert!(err0 > 20.0 * err, "{err0:e} vs {err:e}");
}
