//! Invariants of the nonlinear rigid-body plant: energy conservation with zero damping (issue 4
//! acceptance 1), home as the equilibrium under gravity (Chen 2001 Sec. 1.2: static deflection
//! absorbed by the springs), the Coriolis / geometry terms the linear model drops (they grow
//! as the square of the amplitude), gyroscopic coupling, and a moving base.

use crate::common::nonlinear_config;
use flexhex::sim::{
    BaseMotion, ChainConfig, LinearPlant, NonlinearConfig, NonlinearPlant, Plant, PlantInput,
    PlantOutput, coriolis_energy_ratio, run_experiment_with_truth,
};
use flexhex::spatial::{Pose, join, pose_from_chi};
use flexhex::{Vector6, reference};
use nalgebra::{Translation3, UnitQuaternion, Vector3};
use std::f64::consts::PI;

fn displaced(home: &Pose, chi: &Vector6) -> Pose {
    let s = pose_from_chi(chi);
    Pose::from_parts(
        (home.translation.vector + s.translation.vector).into(),
        s.rotation * home.rotation,
    )
}

#[test]
fn energy_conserved_1e6_over_10s_zero_damping() {
    let mut hex = reference::uw();
    for s in hex.struts.iter_mut() {
        s.damping = 0.0;
    }
    for gravity in [true, false] {
        let cfg = nonlinear_config(gravity);
        let mut plant = NonlinearPlant::new(&hex, cfg).unwrap();
        // About half the stroke in translation, a comparable rotation, and a spin.
        let chi = Vector6::new(1.5e-3, -1.0e-3, 2.0e-3, 3e-4, -2e-4, 2.5e-4);
        let twist = Vector6::new(0.05, 0.03, -0.08, 0.02, 0.01, -0.03);
        plant.set_state(&displaced(&hex.home_bp, &chi), &twist);
        let e0 = plant.energy();
        assert!(e0 > 0.0);
        let mut out = PlantOutput::default();
        let input = PlantInput::default();
        let mut worst: f64 = 0.0;
        let steps = (10.0 / plant.dt()).round() as usize;
        let mut max_ext: f64 = 0.0;
        for _ in 0..steps {
            plant.step(&input, &mut out).unwrap();
            max_ext = max_ext.max(out.extension.amax());
            worst = worst.max(((plant.energy() - e0) / e0).abs());
        }
        println!(
            "gravity {gravity}: E0 = {e0:.6e} J, max |E - E0| / E0 over 10 s = {worst:.2e}, peak |l - l0| = {max_ext:.2e} m"
        );
        assert!(
            max_ext > 1e-4,
            "the test must move the struts ({max_ext:e} m)"
        );
        assert!(worst < 1e-6, "energy drift {worst:e}");
    }
}

#[test]
fn home_is_equilibrium_under_gravity_sec_1_2() {
    for hex in [reference::uw(), reference::cubic()] {
        let mut plant = NonlinearPlant::new(&hex, NonlinearConfig::default()).unwrap();
        let pre = plant.static_base_forces();
        // The springs carry the payload and the strut masses: total vertical force = weight.
        let total: f64 = hex.payload.mass + hex.struts.iter().map(|s| s.moving_mass).sum::<f64>();
        let st = flexhex::kinematics::inverse(&hex, &hex.home_bp).unwrap();
        let vertical: f64 = (0..6).map(|i| pre[i] * st.units_b[i].z).sum();
        assert!(
            ((vertical - total * 9.80665) / (total * 9.80665)).abs() < 1e-12,
            "{vertical} N vs weight"
        );
        assert!(
            pre.iter().all(|&f| f > 0.0),
            "struts in compression: {pre:?}"
        );
        let mut out = PlantOutput::default();
        let input = PlantInput::default();
        let mut worst: f64 = 0.0;
        for _ in 0..5000 {
            plant.step(&input, &mut out).unwrap();
            worst = worst
                .max(out.extension.amax())
                .max(out.chi.amax())
                .max(out.f_b.amax() * 1e-5);
        }
        assert!(worst < 1e-13, "{}: drift from home {worst:e}", hex.name);
    }
}

#[test]
fn tilted_base_at_rest_is_also_equilibrium() {
    let hex = reference::uw();
    let tilt = Pose::from_parts(
        Translation3::new(0.1, -0.2, 0.3),
        UnitQuaternion::from_euler_angles(0.2, -0.1, 0.5),
    );
    let cfg = NonlinearConfig {
        base_rest_u: tilt,
        ..NonlinearConfig::default()
    };
    let mut plant = NonlinearPlant::new(&hex, cfg).unwrap();
    let input = PlantInput {
        base: BaseMotion::stationary(tilt),
        ..PlantInput::default()
    };
    let mut out = PlantOutput::default();
    for _ in 0..2000 {
        plant.step(&input, &mut out).unwrap();
    }
    assert!(out.chi.amax() < 1e-13, "{:?}", out.chi);
}

/// Multisine 5..80 Hz on all six motors (about the passband of the identification
/// experiment, Chen & McInroy Sec. V), peak command `amp` N.
fn multisine(n: usize, amp: f64) -> Vec<Vec<f64>> {
    let freqs: Vec<f64> = (1..=16).map(|m| 5.0 * m as f64).collect();
    (0..6)
        .map(|i| {
            (0..n)
                .map(|k| {
                    let t = k as f64 / 5000.0;
                    freqs
                        .iter()
                        .enumerate()
                        .map(|(m, f)| {
                            (2.0 * PI * f * t + 0.7 * (m * m + 3 * i * m + i) as f64).sin()
                        })
                        .sum::<f64>()
                        * amp
                        / freqs.len() as f64
                })
                .collect()
        })
        .collect()
}

#[test]
fn coriolis_terms_grow_with_amplitude_squared_and_vanish_in_linear_plant() {
    let hex = reference::uw();
    let chain = ChainConfig {
        force_noise_rms: 0.0,
        acc_noise_rms: 0.0,
        acc_adc: flexhex::sim::Quantizer {
            bits: 40,
            full_scale: 100.0,
        },
        force_adc: flexhex::sim::Quantizer {
            bits: 40,
            full_scale: 500.0,
        },
        dac: flexhex::sim::Quantizer {
            bits: 40,
            full_scale: 500.0,
        },
        ..flexhex::reference::uw_chain()
    };
    let n = 5000;
    let mut ratios = Vec::new();
    // 45 N brings the struts to about 90 % of the +-0.025 in stroke.
    for amp in [10.0, 20.0, 45.0] {
        let mut plant = NonlinearPlant::new(&hex, NonlinearConfig::default()).unwrap();
        let exp = run_experiment_with_truth(&mut plant, &multisine(n, amp), &chain, 1).unwrap();
        let r = coriolis_energy_ratio(&exp).unwrap();
        let sat = exp.record.clips.unwrap();
        println!(
            "amp {amp} N: peak |l - l0| {:?} m; fixed-axis ratio {:.3e}, Coriolis E2/E1 {:.3e}",
            sat.max_abs_extension_m, r.fixed_axis_total, r.coriolis_total
        );
        assert_eq!(sat.stroke_total(), 0);
        ratios.push(r);
    }
    // Energy ratios of second-order terms to first-order signals scale with amplitude^2.
    let g_fixed = ratios[1].fixed_axis_total / ratios[0].fixed_axis_total;
    let g_cor = ratios[1].coriolis_total / ratios[0].coriolis_total;
    assert!((g_fixed - 4.0).abs() < 0.4, "fixed-axis growth {g_fixed}");
    assert!((g_cor - 4.0).abs() < 0.4, "Coriolis growth {g_cor}");
    assert!(ratios[0].coriolis_total > 1e-12);
    // The linear plant has neither.
    let mut lin = LinearPlant::new(&hex, 1.0 / 5000.0).unwrap();
    let exp = run_experiment_with_truth(&mut lin, &multisine(n, 20.0), &chain, 1).unwrap();
    let r = coriolis_energy_ratio(&exp).unwrap();
    assert_eq!(r.fixed_axis_total, 0.0);
    assert_eq!(r.coriolis_total, 0.0);
}

#[test]
fn torque_free_spin_conserves_angular_momentum_euler_equations() {
    // Struts made (almost) inert: k = 1e-12 N/m, no damping, no moving mass, no gravity. An
    // anisotropic payload spinning about a non-principal axis nutates (w changes) while its
    // angular momentum I_U w stays fixed in {U}: only true with the gyroscopic term
    // w x (I_U w) and the inertia rotated to the current attitude.
    let mut hex = reference::uw();
    for s in hex.struts.iter_mut() {
        s.damping = 0.0;
        s.stiffness = 1e-12;
        s.moving_mass = 0.0;
    }
    hex.payload.inertia_c = nalgebra::Matrix3::from_diagonal(&Vector3::new(0.2, 0.26, 0.33));
    let cfg = NonlinearConfig {
        gravity_u: Vector3::zeros(),
        ..NonlinearConfig::default()
    };
    let mut plant = NonlinearPlant::new(&hex, cfg).unwrap();
    let w0 = Vector3::new(2.0, 0.5, 3.0);
    plant.set_state(&hex.home_bp, &join(&w0, &Vector3::zeros()));
    let momentum = |p: &NonlinearPlant| {
        let r = p.pose_u().rotation.to_rotation_matrix().into_inner();
        let w = Vector3::new(p.twist_u()[0], p.twist_u()[1], p.twist_u()[2]);
        r * hex.payload.inertia_c * r.transpose() * w
    };
    let l0 = momentum(&plant);
    let mut out = PlantOutput::default();
    let mut worst: f64 = 0.0;
    for _ in 0..1000 {
        plant.step(&PlantInput::default(), &mut out).unwrap();
        worst = worst.max((momentum(&plant) - l0).norm() / l0.norm());
    }
    let w1 = Vector3::new(plant.twist_u()[0], plant.twist_u()[1], plant.twist_u()[2]);
    let change = (w1 - w0).norm() / w0.norm();
    println!("torque-free spin: |dL|/|L| {worst:.2e}, |dw|/|w| {change:.3}");
    assert!(change > 0.05, "the spin must nutate ({change})");
    assert!(worst < 1e-9, "angular momentum drift {worst:e}");
}

#[test]
fn moving_base_translation_carries_the_payload() {
    // The base oscillates vertically at 2 Hz (far below the suspension modes) with 1 mm
    // amplitude: the payload follows, the struts barely deflect, and the strut deflection
    // matches the quasi-static transmissibility m a / k to first order.
    let hex = reference::uw();
    let cfg = NonlinearConfig {
        gravity_u: Vector3::zeros(),
        ..NonlinearConfig::default()
    };
    let mut nl = NonlinearPlant::new(&hex, cfg).unwrap();
    let mut lin = LinearPlant::new(&hex, cfg.dt).unwrap();
    let w = 2.0 * PI * 2.0;
    let a0 = 1e-3;
    let mut out_nl = PlantOutput::default();
    let mut out_lin = PlantOutput::default();
    let mut worst: f64 = 0.0;
    let mut peak: f64 = 0.0;
    // Start in the motion's own initial conditions: z = a0 (1 - cos w t).
    for k in 0..5000 {
        let t = k as f64 * cfg.dt;
        let z = a0 * (1.0 - (w * t).cos());
        let vz = a0 * w * (w * t).sin();
        let az = a0 * w * w * (w * t).cos();
        let input = PlantInput {
            base: BaseMotion {
                pose: Pose::translation(0.0, 0.0, z),
                twist: Vector6::new(0.0, 0.0, 0.0, 0.0, 0.0, vz),
                accel: Vector6::new(0.0, 0.0, 0.0, 0.0, 0.0, az),
            },
            ..PlantInput::default()
        };
        nl.step(&input, &mut out_nl).unwrap();
        lin.step(&input, &mut out_lin).unwrap();
        peak = peak.max(out_lin.extension.amax());
        worst = worst.max((out_nl.extension - out_lin.extension).amax());
    }
    println!("moving base: peak strut deflection {peak:.3e} m, nonlinear - linear {worst:.2e} m");
    assert!(peak > 1e-7);
    assert!(
        worst < 0.01 * peak,
        "nonlinear vs linear under base motion: {worst:e} m"
    );
}
