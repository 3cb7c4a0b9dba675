//! Benchmarks of the Yang 2016 micro-vibration simulator: one evaluation of the eq. (61)
//! terms M, C, K; the fast M + bias path; one RK4 step at 10 kHz; a whole 1 s forward
//! simulation at 10 kHz (real-time factor = 1 s / its time).

use criterion::{Criterion, criterion_group, criterion_main};
use flexhex::Vector6;
use flexhex::mvs::Mechanism;
use flexhex::mvs::forward::{MvsState, rk4_step, simulate};
use flexhex::mvs::kane::{eq61, mass_and_bias};
use flexhex::reference::yang2016;
use std::hint::black_box;

fn bench(c: &mut Criterion) {
    let m = Mechanism::new(&yang2016::params()).unwrap();
    let q = Vector6::new(1e-5, -2e-5, 1.5e-5, 1e-4, -2e-4, 1.5e-4);
    let qd = Vector6::new(1e-4, 2e-4, -3e-4, 2e-3, -1e-3, 3e-3);
    c.bench_function("mvs_eq61_m_c_k", |b| {
        b.iter(|| eq61(black_box(&m), black_box(&q), black_box(&qd)).unwrap())
    });
    c.bench_function("mvs_mass_and_bias", |b| {
        b.iter(|| mass_and_bias(black_box(&m), black_box(&q), black_box(&qd)).unwrap())
    });
    let x = MvsState { q, qd };
    let f = Vector6::repeat(0.1);
    c.bench_function("mvs_rk4_step_10khz", |b| {
        b.iter(|| rk4_step(black_box(&m), black_box(&x), 0.0, 1e-4, &mut |_| f).unwrap())
    });
    let mut g = c.benchmark_group("mvs_forward");
    g.sample_size(20);
    g.bench_function("mvs_forward_1s_10khz", |b| {
        b.iter(|| {
            simulate(
                black_box(&m),
                &MvsState::default(),
                0.0,
                1e-4,
                10_000,
                |t| Vector6::repeat(0.1 * (62.8 * t).sin()),
                |_, _| {},
            )
            .unwrap()
        })
    });
    g.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
