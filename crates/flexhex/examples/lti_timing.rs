//! Timing of `lsim` and the H-infinity norm on the benchmark systems, for
//! `bench/lti_vs_python.py` (which times scipy/python-control on the same systems).
//!
//! Usage: `cargo run --release --example lti_timing -- [bench_systems.json] [steps] [reps]`.
//! Prints one JSON object: best-of-`reps` wall times in seconds and the computed values.
//! It asserts its claims: the simulated output is finite and the norm positive.

use flexhex::lti::{Continuous, Discrete, StateSpace};
use nalgebra::DMatrix;
use serde_json::Value;
use std::time::Instant;

fn mat(v: &Value) -> DMatrix<f64> {
    let rows = v.as_array().expect("rows");
    let nc = rows.first().and_then(|r| r.as_array()).map_or(0, Vec::len);
    DMatrix::from_fn(rows.len(), nc, |i, j| rows[i][j].as_f64().expect("number"))
}

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let path = args.get(1).cloned().unwrap_or_else(|| {
        concat!(
            env!("CARGO_MANIFEST_DIR"),
            "/../../tests/data/lti/bench_systems.json"
        )
        .to_string()
    });
    let steps: usize = args.get(2).and_then(|s| s.parse().ok()).unwrap_or(262_144);
    let reps: usize = args.get(3).and_then(|s| s.parse().ok()).unwrap_or(5);
    let v: Value =
        serde_json::from_str(&std::fs::read_to_string(&path).expect("read")).expect("json");

    let s = &v["dlsim_12"];
    let sys = StateSpace::<Discrete>::new(
        mat(&s["a"]),
        mat(&s["b"]),
        mat(&s["c"]),
        mat(&s["d"]),
        s["dt"].as_f64().expect("dt"),
    )
    .expect("system");
    let m = sys.ninputs();
    // deterministic input (the same on the Python side is not needed for timing)
    let u: Vec<f64> = (0..steps * m)
        .map(|k| ((k as f64) * 0.618_033_988_7).sin())
        .collect();
    let mut y = vec![0.0; steps * sys.noutputs()];
    let mut sim = flexhex::lti::DiscreteSimulator::new(&sys);
    let mut best_lsim = f64::INFINITY;
    for _ in 0..reps {
        sim.reset();
        let t = Instant::now();
        sim.run(&u, &mut y).expect("run");
        best_lsim = best_lsim.min(t.elapsed().as_secs_f64());
    }
    assert!(y.iter().all(|x| x.is_finite()));

    let s = &v["hinf_24"];
    let sys = StateSpace::<Continuous>::new(mat(&s["a"]), mat(&s["b"]), mat(&s["c"]), mat(&s["d"]))
        .expect("system");
    let mut best_hinf = f64::INFINITY;
    let mut best_hinf_loose = f64::INFINITY;
    let mut h = sys.hinf_norm().expect("hinf");
    let mut h_loose = h;
    for _ in 0..reps.max(20) {
        let t = Instant::now();
        h = sys.hinf_norm().expect("hinf");
        best_hinf = best_hinf.min(t.elapsed().as_secs_f64());
        let t = Instant::now();
        h_loose = sys.hinf_norm_tol(1e-6).expect("hinf");
        best_hinf_loose = best_hinf_loose.min(t.elapsed().as_secs_f64());
    }
    assert!(h.norm > 0.0);
    println!(
        "{{\"lsim_steps\": {steps}, \"lsim_s\": {best_lsim:e}, \"hinf_s\": {best_hinf:e}, \"hinf_tol1e6_s\": {best_hinf_loose:e}, \"hinf\": {}, \"hinf_tol1e6\": {}, \"peak_frequency_hz\": {}, \"hinf_iterations\": {}}}",
        h.norm, h_loose.norm, h.peak_frequency_hz, h.iterations
    );
}
