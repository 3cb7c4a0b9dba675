//! Yang 2016 Sec. 6.3 (eqs. 62-79): gain cases and Table 3/4 spectrum tracking.
#![allow(clippy::needless_range_loop)]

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

#[test]
#[ignore]
fn explore() {
    let (plant, model) = plant_model();
    let traj = CosineTrajectory::table3();
    let m0 = mass_matrix(&model, &Vector6::zeros()).unwrap();
    let t0 = std::time::Instant::now();
    for (name, robust, rate) in [
        (
            "bl5k",
            RobustTerm::BoundaryLayer {
                width: boundary_layer_widths(
                    &Vector6::repeat(15.0),
                    &m0,
                    2.0 * std::f64::consts::PI * 5000.0,
                ),
            },
            100_000.0,
        ),
        ("sign", RobustTerm::Sign, 100_000.0),
    ] {
        for k in [-10.0, 100.0, 6672.0] {
            let mut cfg = ClosedLoopConfig::new(2.0);
            cfg.sample_rate_hz = rate;
            cfg.track_uncertainty = true;
            let run = run_closed_loop(
                &plant,
                &model,
                &Controller::RobustPi(RobustPiGains::yang2016(k, robust)),
                &traj,
                &cfg,
            )
            .unwrap();
            let n = run.time.len();
            let ts = 1.0 / rate;
            print!(
                "{name} k={k}: diverged {:?}, eeor {:?} ",
                run.diverged_at,
                run.max_uncertainty.map(|v| v.as_slice().to_vec())
            );
            if run.diverged_at.is_none() {
                let start = n / 2;
                let rec: [Vec<f64>; 6] = std::array::from_fn(|a| run.axis(a, start).1);
                let c = compare_spectra(&traj, &rec, ts, &TABLE3_FREQUENCIES_HZ).unwrap();
                println!("worst {:?}", c.worst());
                for r in &c.difference_percent {
                    println!("   {:?}", r);
                }
                println!("   rel time err {:?}", run.relative_error(start).as_slice());
            } else {
                println!();
            }
            // PI only
            let mut g = RobustPiGains::yang2016(k, robust);
            g.kr = Vector6::zeros();
            let run =
                run_closed_loop(&plant, &model, &Controller::RobustPi(g), &traj, &cfg).unwrap();
            print!("   PI-only k={k}: diverged {:?} ", run.diverged_at);
            if run.diverged_at.is_none() {
                let start = run.time.len() / 2;
                let rec: [Vec<f64>; 6] = std::array::from_fn(|a| run.axis(a, start).1);
                let c = compare_spectra(&traj, &rec, ts, &TABLE3_FREQUENCIES_HZ).unwrap();
                println!("worst {:?}", c.worst());
            } else {
                println!();
            }
        }
    }
    println!("elapsed {:?}", t0.elapsed());
}
