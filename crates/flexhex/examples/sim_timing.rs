//! Timing of the library loop of `flexhex simulate --no-gravity --ideal-sensors` (the
//! nonlinear plant through [`flexhex::sim::simulate`]) on the `uw` hexapod, for
//! `bench/plant_vs_mujoco.py` (which times MuJoCo on the same hexapod and excitation).
//!
//! Usage: `cargo run --release --example sim_timing -- EXCITATION.csv SUBSTEPS REPS`.
//! Prints one JSON object: best-of-`REPS` wall time (s) of the run (CSV already parsed), the
//! sample count and rate, and the strut extensions `dl` of the last run at every sample.
//! It asserts its claims: the run succeeds and the extensions are finite.

use flexhex::sim::{ChainConfig, PlantInput, PlantOutput, SimulateOptions, simulate};
use nalgebra::Vector3;
use std::time::Instant;

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let path = args
        .get(1)
        .expect("usage: sim_timing EXCITATION.csv SUBSTEPS REPS");
    let substeps: usize = args.get(2).and_then(|s| s.parse().ok()).unwrap_or(4);
    let reps: usize = args.get(3).and_then(|s| s.parse().ok()).unwrap_or(5);
    let text = std::fs::read_to_string(path).expect("excitation file");
    let mut t = Vec::new();
    let mut fm = vec![Vec::new(); 6];
    for line in text.lines().filter(|l| !l.starts_with('#')).skip(1) {
        let v: Vec<f64> = line
            .split(',')
            .map(|c| c.trim().parse().expect("number"))
            .collect();
        t.push(v[0]);
        for (i, col) in fm.iter_mut().enumerate() {
            col.push(v[1 + i]);
        }
    }
    let n = t.len();
    let rate = (n - 1) as f64 / (t[n - 1] - t[0]);
    let hex = flexhex::reference::uw();
    let mut opts = SimulateOptions::new(ChainConfig {
        sample_rate_hz: rate,
        ..flexhex::reference::uw_chain()
    });
    opts.ideal_sensors = true;
    opts.gravity_u = Some(Vector3::zeros());
    opts.substeps = Some(substeps);
    let mut best = f64::INFINITY;
    let mut dl: Vec<[f64; 6]> = Vec::with_capacity(n);
    for _ in 0..reps.max(1) {
        dl.clear();
        let start = Instant::now();
        let rec = simulate(&hex, &fm, &opts, |_, _: &PlantInput, o: &PlantOutput| {
            let mut row = [0.0; 6];
            row.copy_from_slice(o.extension.as_slice());
            dl.push(row);
        })
        .expect("simulation");
        best = best.min(start.elapsed().as_secs_f64());
        assert_eq!(rec.len(), n);
    }
    assert!(dl.iter().flatten().all(|x| x.is_finite()));
    let out = serde_json::json!({
        "seconds": best,
        "samples": n,
        "rate_hz": rate,
        "substeps": substeps,
        "dl": dl,
    });
    println!("{out}");
}
