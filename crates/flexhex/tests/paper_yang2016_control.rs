//! Yang 2016 Sec. 6.3 (eqs. 62-79) on the full nonlinear plant, controller model offset by
//! +25 % in mass properties and stiffness: the gain cases and Table 3/4 spectrum tracking.
//! Short horizons here; the full runs are `flexhex reproduce yang2016-gains|yang2016-table4`.

use flexhex::Vector6;
use flexhex::mvs::control::*;
use flexhex::mvs::kane::mass_matrix;
use flexhex::mvs::spectrum::*;
use flexhex::mvs::{Mechanism, MvsParams};

fn plant_model() -> (Mechanism, Mechanism) {
    let p = MvsParams::yang2016();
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

/// Fig. 10: K_i = K_P = diag(-10) is unstable (the PI part; here with K_r = 0, see the
/// reproduce target for the robust-term variants). Fig. 11 / final: diag(6672) is stable.
#[test]
fn sec6_3_negative_gains_unstable_final_gains_stable() {
    let (plant, model) = plant_model();
    let traj = CosineTrajectory::table3();
    let mut cfg = ClosedLoopConfig::new(0.3);
    cfg.sample_rate_hz = 50_000.0;
    let mut g = RobustPiGains::yang2016(-10.0, RobustTerm::Sign);
    g.kr = Vector6::zeros();
    let run = run_closed_loop(&plant, &model, &Controller::RobustPi(g), &traj, &cfg).unwrap();
    println!("K = -10, K_r = 0: diverged at {:?}", run.diverged_at);
    assert!(run.diverged_at.is_some_and(|t| t < 0.3));
    let mut g = RobustPiGains::yang2016(6672.0, RobustTerm::Sign);
    g.kr = Vector6::zeros();
    let run = run_closed_loop(&plant, &model, &Controller::RobustPi(g), &traj, &cfg).unwrap();
    assert!(run.diverged_at.is_none());
}

/// Table 4 target: with the final gains and the boundary-layer robust term, every
/// amplitude of the Table 3 spectrum is reproduced within 1 % (window [0.2, 0.3) s: whole
/// periods of 10, 50 and 100 Hz).
#[test]
fn table4_final_gains_track_table3_within_1_percent() {
    let (plant, model) = plant_model();
    let traj = CosineTrajectory::table3();
    let g = RobustPiGains::yang2016(6672.0, boundary_layer(&model));
    let cfg = ClosedLoopConfig::new(0.3);
    let run = run_closed_loop(&plant, &model, &Controller::RobustPi(g), &traj, &cfg).unwrap();
    assert!(run.diverged_at.is_none());
    let start = (0.2 * cfg.sample_rate_hz).round() as usize;
    let rec: [Vec<f64>; 6] = std::array::from_fn(|a| run.axis(a, start).1);
    let c = compare_spectra(
        &traj,
        &rec,
        1.0 / cfg.sample_rate_hz,
        &TABLE3_FREQUENCIES_HZ,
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
    let traj = CosineTrajectory::sec5_fig8();
    let mut cfg = ClosedLoopConfig::new(0.2);
    cfg.sample_rate_hz = 20_000.0;
    let ctl = Controller::CtcPd(CtcPdGains::critically_damped(200.0));
    let run = run_closed_loop(&plant, &plant, &ctl, &traj, &cfg).unwrap();
    let rel = run.relative_error(0);
    println!("CTC exact model: {:?}", rel.as_slice());
    assert!(rel.max() < 0.01);
}
