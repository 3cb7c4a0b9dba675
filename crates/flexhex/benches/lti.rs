//! Criterion benches of the `lti` module: `lsim` of the 12-state, 6-input, 6-output discrete
//! system over 262,144 steps, and the H-infinity norm of the 24-state 6x6 system (both from
//! tests/data/lti/bench_systems.json).

use criterion::{Criterion, criterion_group, criterion_main};
use flexhex::lti::{Continuous, Discrete, DiscreteSimulator, StateSpace};
use nalgebra::DMatrix;
use serde_json::Value;
use std::hint::black_box;

fn mat(v: &Value) -> DMatrix<f64> {
    let rows = v.as_array().unwrap();
    let nc = rows[0].as_array().unwrap().len();
    DMatrix::from_fn(rows.len(), nc, |i, j| rows[i][j].as_f64().unwrap())
}

fn systems() -> Value {
    serde_json::from_str(include_str!("../../../tests/data/lti/bench_systems.json")).unwrap()
}

fn bench_lsim(c: &mut Criterion) {
    let v = systems();
    let s = &v["dlsim_12"];
    let sys = StateSpace::<Discrete>::new(
        mat(&s["a"]),
        mat(&s["b"]),
        mat(&s["c"]),
        mat(&s["d"]),
        s["dt"].as_f64().unwrap(),
    )
    .unwrap();
    let steps = 262_144;
    let u: Vec<f64> = (0..steps * 6)
        .map(|k| ((k as f64) * 0.618_033_988_7).sin())
        .collect();
    let mut y = vec![0.0; steps * 6];
    let mut sim = DiscreteSimulator::new(&sys);
    let mut g = c.benchmark_group("lti");
    g.sample_size(20);
    g.bench_function("lsim_12x6x6_262144", |b| {
        b.iter(|| {
            sim.reset();
            sim.run(black_box(&u), &mut y).unwrap();
            black_box(y[y.len() - 1])
        })
    });
    let s = &v["hinf_24"];
    let sys24 =
        StateSpace::<Continuous>::new(mat(&s["a"]), mat(&s["b"]), mat(&s["c"]), mat(&s["d"]))
            .unwrap();
    g.bench_function("hinf_24x6x6", |b| {
        b.iter(|| black_box(sys24.hinf_norm().unwrap().norm))
    });
    g.finish();
}

criterion_group!(benches, bench_lsim);
criterion_main!(benches);
