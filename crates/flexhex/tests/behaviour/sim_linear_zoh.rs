//! The linear plant: zero-order-hold exactness against the continuous solution at the sample
//! instants, and its outputs against `JointSpaceModel::state_space` (`y = C x + D u`).

use flexhex::model::JointSpaceModel;
use flexhex::sim::{BaseMotion, LinearPlant, Plant, PlantInput, PlantOutput, zoh};
use flexhex::spatial::Pose;
use flexhex::{Vector6, reference};
use nalgebra::{DMatrix, DVector, SVector};

const DT: f64 = 1.0 / 5000.0;

fn to_d(x: &SVector<f64, 12>) -> DVector<f64> {
    DVector::from_fn(12, |r, _| x[r])
}

/// Max error of the extension block and of the rate block, each relative to its own scale.
fn block_err(got: &DVector<f64>, want: &DVector<f64>) -> f64 {
    let mut worst: f64 = 0.0;
    for b in [0usize, 6] {
        let scale = want.rows(b, 6).amax().max(1e-300);
        worst = worst.max((got.rows(b, 6) - want.rows(b, 6)).amax() / scale);
    }
    worst
}

#[test]
fn free_response_is_the_matrix_exponential_at_sample_instants() {
    let hex = reference::uw();
    let ss = JointSpaceModel::new(&hex).unwrap().state_space().unwrap();
    let mut plant = LinearPlant::new(&hex, DT).unwrap();
    let x0 = SVector::<f64, 12>::from_fn(|r, _| {
        let s = if r < 6 { 1e-4 } else { 1e-2 };
        s * ((r as f64 * 1.7).sin() + 0.3)
    });
    plant.set_state(&x0);
    let mut out = PlantOutput::default();
    let input = PlantInput::default();
    let mut worst: f64 = 0.0;
    for k in 1..=2500usize {
        plant.step(&input, &mut out).unwrap();
        if [1, 7, 100, 733, 2500].contains(&k) {
            let want = (&ss.a * (k as f64 * DT)).exp() * to_d(&x0);
            worst = worst.max(block_err(&to_d(&plant.state()), &want));
        }
    }
    println!("free response vs exp(A t) x0: {worst:.2e}");
    assert!(worst < 1e-9, "{worst:e}");
}

#[test]
fn step_response_is_exact_for_held_inputs() {
    // x(t) = e^{At} x0 + A^-1 (e^{At} - I) B u for a constant input u: the ZOH plant must hit it
    // at every sample instant.
    let hex = reference::uw();
    let ss = JointSpaceModel::new(&hex).unwrap().state_space().unwrap();
    let mut plant = LinearPlant::new(&hex, DT).unwrap();
    let f_m = Vector6::new(1.0, -2.0, 0.5, 3.0, -1.0, 0.25);
    let wrench = Vector6::new(0.1, -0.2, 0.05, 1.0, 2.0, -3.0);
    let input = PlantInput {
        f_m,
        wrench_e: wrench,
        ..PlantInput::default()
    };
    let mut u = DVector::zeros(18);
    for i in 0..6 {
        u[i] = f_m[i];
        u[12 + i] = wrench[i];
    }
    let ainv = ss.a.clone().try_inverse().unwrap();
    let bu = &ss.b * &u;
    let mut out = PlantOutput::default();
    let mut worst: f64 = 0.0;
    for k in 1..=1500usize {
        plant.step(&input, &mut out).unwrap();
        if [1, 3, 50, 999, 1500].contains(&k) {
            let e = (&ss.a * (k as f64 * DT)).exp();
            let want = &ainv * (e - DMatrix::identity(12, 12)) * &bu;
            worst = worst.max(block_err(&to_d(&plant.state()), &want));
        }
    }
    println!("step response vs continuous solution: {worst:.2e}");
    assert!(worst < 1e-9, "{worst:e}");
}

#[test]
fn outputs_match_state_space_c_and_d() {
    let hex = reference::uw();
    let model = JointSpaceModel::new(&hex).unwrap();
    let ss = model.state_space().unwrap();
    let (ad, bd) = {
        let (a, b) = zoh(&ss.a, &ss.b, DT).unwrap();
        (a, b)
    };
    let mut plant = LinearPlant::new(&hex, DT).unwrap();
    let (ad_p, bd_p) = plant.discrete_matrices();
    for r in 0..12 {
        for c in 0..12 {
            assert_eq!(ad[(r, c)], ad_p[(r, c)]);
        }
        for c in 0..18 {
            assert_eq!(bd[(r, c)], bd_p[(r, c)]);
        }
    }
    let st = flexhex::kinematics::inverse(&hex, &hex.home_bp).unwrap();
    let mut x = DVector::<f64>::zeros(12);
    let mut out = PlantOutput::default();
    let mut worst: f64 = 0.0;
    for k in 0..400usize {
        let s = |i: usize| ((k * 7 + i * 13) as f64 * 0.37).sin();
        let f_m = Vector6::from_fn(|i, _| 5.0 * s(i));
        let accel = Vector6::from_fn(|i, _| 0.3 * s(i + 6));
        let wrench = Vector6::from_fn(|i, _| 0.5 * s(i + 12));
        let base = BaseMotion {
            pose: Pose::identity(),
            twist: Vector6::zeros(),
            accel,
        };
        let input = PlantInput {
            f_m,
            base,
            wrench_e: wrench,
        };
        // q_s'' along the home strut directions.
        let mut u = DVector::zeros(18);
        for i in 0..6 {
            let (_, _, qdd) = base.point_kinematics(&hex.base_b[i]);
            u[i] = f_m[i];
            u[6 + i] = st.units_b[i].dot(&qdd);
            u[12 + i] = wrench[i];
        }
        let y = &ss.c * &x + &ss.d * &u;
        plant.step(&input, &mut out).unwrap();
        for i in 0..6 {
            let rel = |got: f64, want: f64, scale: f64| (got - want).abs() / scale;
            let sl = y.rows(0, 6).amax().max(1e-12);
            let sa = y.rows(6, 6).amax().max(1e-12);
            let sf = y.rows(12, 6).amax().max(1e-12);
            let sc = y.rows(18, 6).amax().max(1e-12);
            worst = worst
                .max(rel(out.extension[i], y[i], sl))
                .max(rel(out.acc[i], y[6 + i], sa))
                .max(rel(out.f_b[i], y[12 + i], sf))
                .max(rel(out.chi[i], y[18 + i], sc));
        }
        x = &ad * &x + &bd * &u;
    }
    println!("outputs vs C x + D u: {worst:.2e}");
    assert!(worst < 1e-10, "{worst:e}");
}

#[test]
fn bad_dt_is_named() {
    let e = LinearPlant::new(&reference::uw(), 0.0).unwrap_err();
    assert_eq!(e.to_string(), "dt must be positive and finite, got 0");
}

/// `LinearPlant::fm_state_space` (the system the FMU export bakes in) simulated with the lti
/// module's `lsim` equals the plant's own step (`f_b`, `p_s''`, `l`) on a random force input:
/// the same model written two ways, so the difference is rounding only.
#[test]
fn fm_state_space_lsim_equals_plant_step() {
    let hex = reference::uw();
    let mut plant = LinearPlant::new(&hex, DT).unwrap();
    let ss = plant.fm_state_space().unwrap();
    assert_eq!(
        (ss.a.shape(), ss.b.shape(), ss.c.shape(), ss.d.shape()),
        ((12, 12), (12, 6), (18, 12), (18, 6))
    );
    let n = 3000;
    let u: Vec<f64> = (0..n * 6)
        .map(|i| 20.0 * ((i as f64 * 0.7311).sin() + 0.5 * (i as f64 * 0.1234).cos()))
        .collect();
    let y = ss.lsim(&u, None).unwrap().y;
    let mut out = PlantOutput::default();
    let mut worst = [0.0f64; 3];
    let mut scale = [0.0f64; 3];
    for k in 0..n {
        let input = PlantInput {
            f_m: Vector6::from_column_slice(&u[6 * k..6 * k + 6]),
            ..PlantInput::default()
        };
        plant.step(&input, &mut out).unwrap();
        for (blk, want) in [out.f_b, out.acc, out.extension].iter().enumerate() {
            for i in 0..6 {
                let got = y[18 * k + 6 * blk + i];
                worst[blk] = worst[blk].max((got - want[i]).abs());
                scale[blk] = scale[blk].max(want[i].abs());
            }
        }
    }
    for blk in 0..3 {
        assert!(scale[blk] > 0.0);
        assert!(
            worst[blk] <= 1e-12 * scale[blk],
            "block {blk}: {:e} of {:e}",
            worst[blk],
            scale[blk]
        );
    }
}
