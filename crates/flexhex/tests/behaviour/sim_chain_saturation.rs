//! The measurement chain: quantizers, stroke saturation and clipping counts (never silent),
//! noise levels, seeding; the "design model vs true plant" perturbations and counterweights.

use flexhex::model::JointSpaceModel;
use flexhex::reference::{self, UW_STROKE};
use flexhex::sim::{
    ChainConfig, LinearPlant, ManufacturingSpread, NonlinearConfig, NonlinearPlant, Quantizer,
    SimError, perturb, run_experiment, run_experiment_with_truth, with_point_mass,
};
use flexhex::spatial::skew;
use nalgebra::{Matrix3, Point3};

const DT: f64 = 1.0 / 5000.0;

#[test]
fn quantizer_16_bit_steps_and_clipping() {
    let q = Quantizer::bits16(10.0);
    let step = 20.0 / 65536.0;
    assert_eq!(q.step(), step);
    assert_eq!(q.apply(0.4 * step), (0.0, false));
    assert_eq!(q.apply(0.6 * step), (step, false));
    assert_eq!(q.apply(-1.4 * step), (-step, false));
    // Top code is 32767 q, bottom -32768 q.
    assert_eq!(q.apply(10.0 - 0.6 * step), (32767.0 * step, false));
    assert_eq!(q.apply(10.0), (32767.0 * step, true));
    assert_eq!(q.apply(-10.0), (-10.0, false));
    assert_eq!(q.apply(-10.0 - 0.6 * step), (-10.0, true));
    assert_eq!(q.apply(1e9), (32767.0 * step, true));
}

fn sine(n: usize, amp: f64, f: f64, phase: f64) -> Vec<f64> {
    (0..n)
        .map(|k| amp * (2.0 * std::f64::consts::PI * f * k as f64 * DT + phase).sin())
        .collect()
}

#[test]
fn stroke_saturation_is_counted_per_strut() {
    let hex = reference::uw();
    let mut plant = LinearPlant::new(&hex, DT).unwrap();
    let chain = flexhex::reference::uw_chain();
    let n = 5000;
    // Strut 5 alone driven at 10 Hz (quasi-static, compliance about 1/k): 90 N is 1.4 strokes.
    let mut cmd = vec![vec![0.0; n]; 6];
    cmd[4] = sine(n, 90.0, 10.0, 0.0);
    let exp = run_experiment_with_truth(&mut plant, &cmd, &chain, 3).unwrap();
    let tr = &exp.truth;
    let sat = exp.record.clips.unwrap();
    // The truth rides beside the record; the record is the one run_experiment returns.
    assert_eq!(
        exp.record,
        run_experiment(&mut plant, &cmd, &chain, 3).unwrap()
    );
    for i in 0..6 {
        let want = tr.extension[i]
            .iter()
            .filter(|e| e.abs() > UW_STROKE)
            .count();
        assert_eq!(sat.stroke[i], want, "strut {}", i + 1);
        let peak = tr.extension[i].iter().fold(0.0f64, |a, e| a.max(e.abs()));
        assert_eq!(sat.max_abs_extension_m[i], peak);
    }
    assert!(
        sat.stroke[4] > 1000,
        "strut 5 must saturate: {:?}",
        sat.stroke
    );
    assert!(sat.max_abs_extension_m[4] > 1.2 * UW_STROKE);
    assert_eq!(sat.dac, [0; 6]);
    assert_eq!(sat.stroke_total(), sat.stroke.iter().sum::<usize>());
    // Half the drive stays inside the stroke: nothing counted.
    cmd[4] = sine(n, 30.0, 10.0, 0.0);
    let rec = run_experiment(&mut plant, &cmd, &chain, 3).unwrap();
    assert_eq!(rec.clips.unwrap().stroke, [0; 6]);
    assert_eq!(rec.clips.unwrap().total(), 0);
}

#[test]
fn dac_and_adc_clipping_are_counted() {
    let hex = reference::uw();
    let mut plant = LinearPlant::new(&hex, DT).unwrap();
    let n = 1000;
    let mut cmd = vec![vec![0.0; n]; 6];
    // Strut 2: 150 N requested on every 10th sample, beyond the +-100 N DAC.
    for k in (0..n).step_by(10) {
        cmd[1][k] = 150.0;
    }
    let chain = ChainConfig {
        force_adc: Quantizer::bits16(20.0),
        ..flexhex::reference::uw_chain()
    };
    let rec = run_experiment(&mut plant, &cmd, &chain, 0).unwrap();
    let sat = rec.clips.unwrap();
    assert_eq!(sat.dac, [0, 100, 0, 0, 0, 0]);
    let applied_max = rec.fm.as_ref().unwrap()[1]
        .iter()
        .fold(0.0f64, |a, &b| a.max(b));
    assert!(applied_max < 100.0 && applied_max > 99.99);
    // The 100 N kicks pass straight to the base forces (feedthrough): the +-20 N ADC clips.
    assert!(sat.force_adc[1] >= 100, "{sat:?}");
    let clipped = rec.fb[1].iter().filter(|f| f.abs() >= 20.0 - 1e-3).count();
    assert!(clipped >= sat.force_adc[1]);
}

#[test]
fn noise_levels_and_seeding() {
    let hex = reference::uw();
    let mut plant = LinearPlant::new(&hex, DT).unwrap();
    let n = 20000;
    let cmd = vec![vec![0.0; n]; 6];
    let chain = ChainConfig {
        force_noise_rms: 0.05,
        acc_noise_rms: 0.02,
        ..flexhex::reference::uw_chain()
    };
    let a = run_experiment(&mut plant, &cmd, &chain, 11).unwrap();
    let b = run_experiment(&mut plant, &cmd, &chain, 11).unwrap();
    let c = run_experiment(&mut plant, &cmd, &chain, 12).unwrap();
    assert_eq!(a, b);
    assert_ne!(a.fb, c.fb);
    let rms = |v: &[f64]| (v.iter().map(|x| x * x).sum::<f64>() / v.len() as f64).sqrt();
    for i in 0..6 {
        let qf = chain.force_adc.step();
        let qa = chain.acc_adc.step();
        let want_f = (0.05f64.powi(2) + qf * qf / 12.0).sqrt();
        let want_a = (0.02f64.powi(2) + qa * qa / 12.0).sqrt();
        assert!((rms(&a.fb[i]) / want_f - 1.0).abs() < 0.03, "force {i}");
        assert!((rms(&a.acc[i]) / want_a - 1.0).abs() < 0.03, "acc {i}");
    }
    assert_eq!(a.t.len(), n);
    assert_eq!(a.t[1], DT);
}

#[test]
fn experiment_errors_are_named() {
    let hex = reference::uw();
    let mut plant = LinearPlant::new(&hex, DT).unwrap();
    let chain = flexhex::reference::uw_chain();
    let e = run_experiment(&mut plant, &vec![vec![0.0; 10]; 5], &chain, 0).unwrap_err();
    assert_eq!(
        e.to_string(),
        "excitation: expected 6 motor force channels, got 5"
    );
    let mut cmd = vec![vec![0.0; 10]; 6];
    cmd[3] = vec![0.0; 9];
    let e = run_experiment(&mut plant, &cmd, &chain, 0).unwrap_err();
    assert_eq!(
        e.to_string(),
        "excitation: channel 4 has 9 samples, channel 1 has 10"
    );
    let mut cmd = vec![vec![0.0; 10]; 6];
    cmd[2][7] = f64::NAN;
    let e = run_experiment(&mut plant, &cmd, &chain, 0).unwrap_err();
    assert_eq!(
        e.to_string(),
        "excitation: channel 3 sample 7 is not finite (NaN)"
    );
    let mut slow = LinearPlant::new(&hex, 1e-3).unwrap();
    let e = run_experiment(&mut slow, &vec![vec![0.0; 10]; 6], &chain, 0).unwrap_err();
    assert!(matches!(e, SimError::SampleRate { .. }), "{e}");
    let bad = ChainConfig {
        acc_noise_rms: -1.0,
        ..flexhex::reference::uw_chain()
    };
    let e = run_experiment(&mut plant, &vec![vec![0.0; 10]; 6], &bad, 0).unwrap_err();
    assert_eq!(
        e.to_string(),
        "acc_noise_rms must be non-negative and finite, got -1"
    );
}

#[test]
fn nonlinear_plant_runs_in_the_chain() {
    let hex = reference::uw();
    let mut plant = NonlinearPlant::new(&hex, NonlinearConfig::default()).unwrap();
    let n = 500;
    let cmd: Vec<Vec<f64>> = (0..6).map(|i| sine(n, 5.0, 40.0, i as f64)).collect();
    let rec = run_experiment(&mut plant, &cmd, &flexhex::reference::uw_chain(), 5).unwrap();
    assert_eq!(rec.len(), n);
    assert!(rec.acc[0].iter().any(|a| a.abs() > 0.1));
    assert_eq!(rec.clips.unwrap().total(), 0);
}

#[test]
fn perturbation_is_seeded_and_zero_spread_is_identity() {
    let design = reference::uw();
    let zero = perturb(&design, &ManufacturingSpread::default(), 9).unwrap();
    assert_eq!(zero.payload, design.payload);
    assert_eq!(zero.struts, design.struts);
    assert_eq!(zero.payload_p, design.payload_p);
    assert_eq!(zero.base_b, design.base_b);
    let s = ManufacturingSpread::typical();
    let a = perturb(&design, &s, 1).unwrap();
    let b = perturb(&design, &s, 1).unwrap();
    let c = perturb(&design, &s, 2).unwrap();
    assert_eq!(a, b);
    assert_ne!(a, c);
    assert_eq!(a.name, "uw+err1");
    // The built plant differs from the design in Mp by a few percent.
    let mp0 = JointSpaceModel::new(&design).unwrap().mp;
    let mp1 = JointSpaceModel::new(&a).unwrap().mp;
    let rel = (mp1 - mp0).norm() / mp0.norm();
    assert!(rel > 1e-3 && rel < 0.1, "{rel}");
    // B = alpha K survives when damping_rel = 0.
    for i in 0..6 {
        let r = a.struts[i].damping / a.struts[i].stiffness;
        assert!((r - reference::UW_ALPHA).abs() < 1e-15);
    }
    let e = perturb(
        &design,
        &ManufacturingSpread {
            com_m: -1.0,
            ..ManufacturingSpread::default()
        },
        0,
    )
    .unwrap_err();
    assert_eq!(
        e.to_string(),
        "manufacturing spread com_m must be non-negative and finite, got -1"
    );
}

#[test]
fn counterweight_parallel_axis_and_round_trip() {
    let hex = reference::uw();
    let dm = 1.5;
    let r = Point3::new(0.02, -0.05, -0.08);
    let with = with_point_mass(&hex, dm, &r).unwrap();
    // Mass and centre of mass.
    assert!((with.payload.mass - (hex.payload.mass + dm)).abs() < 1e-12);
    let c = r.coords * dm / (hex.payload.mass + dm);
    let moved = with.home_bp.translation.vector - hex.home_bp.translation.vector;
    assert!((moved - c).norm() < 1e-15);
    // Joints stay where they are in {B}.
    for (a, b) in with
        .payload_home_b()
        .iter()
        .zip(hex.payload_home_b().iter())
    {
        assert!((a - b).norm() < 1e-15);
    }
    // Parallel axis, checked about the old origin: I' + M' (|c|^2 I - c c^T) must equal the
    // old inertia plus the point mass's dm (|r|^2 I - r r^T).
    let about_old = |i: Matrix3<f64>, m: f64, d: &nalgebra::Vector3<f64>| i - skew(d) * skew(d) * m;
    let lhs = about_old(with.payload.inertia_c, with.payload.mass, &c);
    let rhs = hex.payload.inertia_c - skew(&r.coords) * skew(&r.coords) * dm;
    assert!((lhs - rhs).amax() < 1e-14, "{}", (lhs - rhs).amax());
    // Removing it again gives the original payload back.
    let r_new = Point3::from(r.coords - c);
    let back = with_point_mass(&with, -dm, &r_new).unwrap();
    assert!((back.payload.mass - hex.payload.mass).abs() < 1e-12);
    assert!((back.payload.inertia_c - hex.payload.inertia_c).amax() < 1e-14);
    assert!((back.home_bp.translation.vector - hex.home_bp.translation.vector).norm() < 1e-15);
    for (a, b) in back.payload_p.iter().zip(hex.payload_p.iter()) {
        assert!((a - b).norm() < 1e-15);
    }
    assert_eq!(back.name, "uw+cw-cw");
    // Removing more than the payload is an error naming the quantity.
    let e = with_point_mass(&hex, -20.0, &r).unwrap_err();
    assert!(
        e.to_string()
            .starts_with("payload mass after the point mass must be positive"),
        "{e}"
    );
}

#[test]
fn experiment_starts_from_the_plants_rest_base() {
    // A nonlinear plant resting on a tilted, shifted base: run_experiment must hold the base
    // there (Plant::rest_base), so with no command nothing moves.
    let hex = reference::uw();
    let tilt = flexhex::spatial::Pose::from_parts(
        nalgebra::Translation3::new(0.0, 0.1, 0.5),
        nalgebra::UnitQuaternion::from_euler_angles(0.3, 0.0, 0.1),
    );
    let cfg = NonlinearConfig {
        base_rest_u: tilt,
        ..NonlinearConfig::default()
    };
    let mut plant = NonlinearPlant::new(&hex, cfg).unwrap();
    let chain = flexhex::reference::uw_chain();
    let tr = run_experiment_with_truth(&mut plant, &vec![vec![0.0; 200]; 6], &chain, 0)
        .unwrap()
        .truth;
    let peak = tr
        .extension
        .iter()
        .flat_map(|c| c.iter())
        .fold(0.0f64, |a, e| a.max(e.abs()));
    assert!(peak < 1e-13, "{peak:e}");
}
