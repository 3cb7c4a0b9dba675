//! Benchmarks of the foundation's hot paths: the joint-space model, the frequency response
//! on a grid, and a decoupler.

use criterion::{Criterion, criterion_group, criterion_main};
use flexhex::decouple::{DecoupleOptions, Method, decouple};
use flexhex::kinematics::{ForwardOptions, forward, inverse, jacobian};
use flexhex::model::{JointSpaceModel, Problem};
use flexhex::reference;
use std::hint::black_box;

fn bench(c: &mut Criterion) {
    let hex = reference::uw();
    c.bench_function("jacobian (uw, home)", |b| {
        b.iter(|| jacobian(black_box(&hex), &hex.home_bp))
    });
    c.bench_function("joint-space model (Mp, Mq)", |b| {
        b.iter(|| JointSpaceModel::at_pose(black_box(&hex), &hex.home_bp))
    });
    let mut l = inverse(&hex, &hex.home_bp).unwrap().lengths;
    l[0] += 1e-4;
    c.bench_function("forward kinematics (Newton)", |b| {
        b.iter(|| forward(black_box(&hex), &l, &hex.home_bp, ForwardOptions::default()))
    });
    let m = JointSpaceModel::new(&hex).unwrap();
    let grid = flexhex::lti::log_grid_hz(0.1, 1000.0, 1000).unwrap();
    c.bench_function("dirty-box G(jw), 1000 frequencies", |b| {
        b.iter(|| m.frequency_response(Problem::Dirty, black_box(&grid)))
    });
    c.bench_function("congruence decoupler", |b| {
        b.iter(|| {
            decouple(
                black_box(&m),
                Method::Congruence,
                Problem::Dirty,
                DecoupleOptions::default(),
            )
        })
    });
}

criterion_group!(benches, bench);
criterion_main!(benches);
