//! Criterion bench of the MIMO H1 FRF with coherence: 6 inputs x 6 outputs, 262,144
//! samples per channel (the UW experiment's record), nperseg 4096, 50 % overlap
//! (issue 4, performance). Also the six-channel 80 Hz excitation (issue 3).

use criterion::{Criterion, criterion_group, criterion_main};
use flexhex::frf::{WelchConfig, h1};
use flexhex::signal::excitation::{NoiseConfig, band_limited_noise};
use std::hint::black_box;

/// Six inputs (80 Hz noise) and six outputs mixing them through one-pole filters.
fn data() -> (Vec<Vec<f64>>, Vec<Vec<f64>>) {
    let u = band_limited_noise(&NoiseConfig {
        cutoff_hz: 400.0,
        ..NoiseConfig::default()
    })
    .unwrap()
    .channels
    .to_vec();
    let n = u[0].len();
    let y = (0..6)
        .map(|i| {
            let mut y = vec![0.0; n];
            let mut s = 0.0;
            for k in 0..n {
                let x: f64 = (0..6).map(|j| u[j][k] / (1.0 + (i + 2 * j) as f64)).sum();
                s = 0.9 * s + 0.1 * x;
                y[k] = s;
            }
            y
        })
        .collect();
    (u, y)
}

fn bench(c: &mut Criterion) {
    let (u, y) = data();
    let ur: Vec<&[f64]> = u.iter().map(|v| v.as_slice()).collect();
    let yr: Vec<&[f64]> = y.iter().map(|v| v.as_slice()).collect();
    let cfg = WelchConfig::new(4096);
    let mut g = c.benchmark_group("frf");
    g.sample_size(20);
    g.bench_function("h1_6x6_262144x12_nperseg4096", |b| {
        b.iter(|| h1(black_box(&ur), black_box(&yr), 5000.0, &cfg).unwrap())
    });
    g.bench_function("excitation_noise_6x262144_80hz", |b| {
        b.iter(|| band_limited_noise(black_box(&NoiseConfig::default())).unwrap())
    });
    g.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
