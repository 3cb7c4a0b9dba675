//! Yang 2016 Sec. 6.3 (eqs. 62-79) on the full nonlinear plant, controller model offset by
//! +25 % in mass properties and stiffness: the gain cases and Table 3/4 spectrum tracking.
//! Short horizons here; the full runs are `flexhex reproduce yang2016-gains|yang2016-table4`.

use flexhex::Vector6;
use flexhex::mvs::Mechanism;
use flexhex::mvs::control::*;
use flexhex::mvs::kane::mass_matrix;
use flexhex::mvs::linearized::linearize_robust_pi;
use flexhex::mvs::spectrum::*;
use flexhex::reference::yang2016;

fn plant_model() -> (Mechanism, Mechanism) {
    let p = yang2016::params();
    (
        Mechanism::new(&p).unwrap(),
        Mechanism::new(&p.offset(1.25, 1.25)).unwrap(),
    )
}

fn boundary_layer(model: &Mechanism) -> RobustTerm {
    let m0 = mass_matrix(model, &Vector6::zeros()).unwrap();
    RobustTerm::BoundaryLayer {
        width: boundary_layer_widths(
            &Vector6::repeat(15.0),
            &m0,
            2.0 * std::f64::consts::PI * 5000.0,
        ),
    }
}

/// The balance-condition boundary layer `phi = K_r / (Lambda M^_ii)` (the default reading).
fn balance_layer(model: &Mechanism) -> RobustTerm {
    let m0 = mass_matrix(model, &Vector6::zeros()).unwrap();
    RobustTerm::BoundaryLayer {
        width: boundary_layer_widths(&Vector6::repeat(15.0), &m0, 20.0),
    }
}

fn worst_spectrum_difference(run: &ClosedLoopRun, cfg: &ClosedLoopConfig, from: f64) -> f64 {
    let start = (from * cfg.sample_rate_hz).round() as usize;
    let rec: [Vec<f64>; 6] = std::array::from_fn(|a| run.axis(a, start).1);
    compare_spectra(
        &yang2016::table3_trajectory(),
        &rec,
        1.0 / cfg.sample_rate_hz,
        &yang2016::TABLE3_FREQUENCIES_HZ,
    )
    .unwrap()
    .worst()
    .0
}

/// Sec. 6.3, Figs. 10-11 and the final gains, under the default reading (gains through the
/// model inertia, balance-condition boundary layer, +25 % model, 100 kHz): k = -10 diverges,
/// k = 100 is stable but its Table 3 spectrum is off by more than the 1 % allowed (Table 4
/// target), k = 6672 tracks within 1 %. The linearized loop predicts each outcome.
#[test]
fn sec6_3_figs10_11_gain_cases_model_inertia_reading() {
    let (plant, model) = plant_model();
    let traj = yang2016::table3_trajectory();
    let cfg = ClosedLoopConfig::new(0.3);
    let gains =
        |k: f64| yang2016::robust_pi_gains(k, balance_layer(&model), GainScaling::ModelInertia);
    // k = -10: unstable (Fig. 10; the paper: after 0.08 s).
    let g = gains(-10.0);
    let lin = linearize_robust_pi(&plant, &model, &g, cfg.sample_rate_hz).unwrap();
    assert!(!lin.sampled_stable() && !lin.continuous_stable());
    let run = run_closed_loop(&plant, &model, &Controller::RobustPi(g), &traj, &cfg).unwrap();
    let departs = run.error_exceeds_peak_at()[3];
    println!(
        "k = -10: growth {:.2}/s, |arx error| > peak at {departs:?}, diverged at {:?}",
        lin.sampled_growth_rate(),
        run.diverged_at
    );
    assert!(run.diverged_at.is_some_and(|t| t < 0.3));
    assert!(departs.is_some_and(|t| t < 0.2));
    // k = 100: stable, error too large (Fig. 11).
    let g = gains(100.0);
    let lin = linearize_robust_pi(&plant, &model, &g, cfg.sample_rate_hz).unwrap();
    assert!(lin.sampled_stable());
    let run = run_closed_loop(&plant, &model, &Controller::RobustPi(g), &traj, &cfg).unwrap();
    assert!(run.diverged_at.is_none());
    let w100 = worst_spectrum_difference(&run, &cfg, 0.2);
    println!("k = 100: worst spectrum difference {w100:.3} %");
    assert!(
        w100 > 1.0,
        "k = 100 should miss the 1 % target, got {w100} %"
    );
    // k = 6672: tracks (Table 4 target 1 %).
    let g = gains(6672.0);
    let lin = linearize_robust_pi(&plant, &model, &g, cfg.sample_rate_hz).unwrap();
    assert!(lin.sampled_stable());
    let run = run_closed_loop(&plant, &model, &Controller::RobustPi(g), &traj, &cfg).unwrap();
    assert!(run.diverged_at.is_none());
    let w = worst_spectrum_difference(&run, &cfg, 0.2);
    let predicted = lin
        .predicted_differences(&traj, &yang2016::TABLE3_FREQUENCIES_HZ, true)
        .unwrap()
        .iter()
        .flat_map(|r| r.iter().copied())
        .fold(0.0, f64::max);
    println!("k = 6672: worst {w:.4} %, linearized prediction {predicted:.4} %");
    assert!(w < 1.0);
    // The linear prediction is an independent path to the same number.
    assert!((w - predicted).abs() < 0.1 * predicted);
}

/// Eq. (72) as printed (absolute gains), K_r = 0, +25 % model: k = 100 is unstable, which
/// contradicts Fig. 11 -- the reason for the model-inertia reading (control module doc).
#[test]
fn eq72_absolute_gains_k100_unstable_with_stiffer_model() {
    let (plant, model) = plant_model();
    let mut g = yang2016::robust_pi_gains(100.0, RobustTerm::Sign, GainScaling::Absolute);
    g.kr = Vector6::zeros();
    let lin = linearize_robust_pi(&plant, &model, &g, 100_000.0).unwrap();
    assert!(!lin.continuous_stable() && !lin.sampled_stable());
    g.scaling = GainScaling::ModelInertia;
    let lin = linearize_robust_pi(&plant, &model, &g, 100_000.0).unwrap();
    assert!(lin.continuous_stable() && lin.sampled_stable());
}

/// Fig. 10: K_i = K_P = diag(-10) is unstable (the PI part; here with K_r = 0, see the
/// reproduce target for the robust-term variants). Fig. 11 / final: diag(6672) is stable.
#[test]
fn sec6_3_negative_gains_unstable_final_gains_stable() {
    let (plant, model) = plant_model();
    let traj = yang2016::table3_trajectory();
    let mut cfg = ClosedLoopConfig::new(0.3);
    cfg.sample_rate_hz = 50_000.0;
    let mut g = yang2016::robust_pi_gains(-10.0, RobustTerm::Sign, GainScaling::Absolute);
    g.kr = Vector6::zeros();
    let run = run_closed_loop(&plant, &model, &Controller::RobustPi(g), &traj, &cfg).unwrap();
    println!("K = -10, K_r = 0: diverged at {:?}", run.diverged_at);
    assert!(run.diverged_at.is_some_and(|t| t < 0.3));
    let mut g = yang2016::robust_pi_gains(6672.0, RobustTerm::Sign, GainScaling::Absolute);
    g.kr = Vector6::zeros();
    let run = run_closed_loop(&plant, &model, &Controller::RobustPi(g), &traj, &cfg).unwrap();
    assert!(run.diverged_at.is_none());
}

/// Table 4 target, alternative reading: eq. (72) as printed (absolute gains) with a 5 kHz
/// boundary layer, whose slope dominates `K_P`, also reproduces every amplitude of the
/// Table 3 spectrum within 1 % (window [0.2, 0.3) s: whole periods of 10, 50 and 100 Hz).
#[test]
fn table4_absolute_gains_5khz_layer_track_table3_within_1_percent() {
    let (plant, model) = plant_model();
    let traj = yang2016::table3_trajectory();
    let g = yang2016::robust_pi_gains(6672.0, boundary_layer(&model), GainScaling::Absolute);
    let cfg = ClosedLoopConfig::new(0.3);
    let run = run_closed_loop(&plant, &model, &Controller::RobustPi(g), &traj, &cfg).unwrap();
    assert!(run.diverged_at.is_none());
    let start = (0.2 * cfg.sample_rate_hz).round() as usize;
    let rec: [Vec<f64>; 6] = std::array::from_fn(|a| run.axis(a, start).1);
    let c = compare_spectra(
        &traj,
        &rec,
        1.0 / cfg.sample_rate_hz,
        &yang2016::TABLE3_FREQUENCIES_HZ,
    )
    .unwrap();
    for (f, row) in c.frequencies_hz.iter().zip(&c.difference_percent) {
        println!("{f} Hz: {row:?}");
    }
    let (worst, r, a) = c.worst();
    assert!(
        worst < 1.0,
        "{worst} % at {} Hz, {}",
        c.frequencies_hz[r],
        SpectrumComparison::axis_label(a)
    );
}

/// CTC with PD feedback (eqs. 63-66) with an exact model: the error obeys eq. (66), so
/// the accelerations follow the targets closely.
#[test]
fn eq66_ctc_exact_model_tracks() {
    let (plant, _) = plant_model();
    let traj = yang2016::sec5_trajectory();
    let mut cfg = ClosedLoopConfig::new(0.2);
    cfg.sample_rate_hz = 20_000.0;
    let ctl = Controller::CtcPd(CtcPdGains::critically_damped(200.0));
    let run = run_closed_loop(&plant, &plant, &ctl, &traj, &cfg).unwrap();
    let rel = run.relative_error(0);
    println!("CTC exact model: {:?}", rel.as_slice());
    assert!(rel.max() < 0.01);
}
