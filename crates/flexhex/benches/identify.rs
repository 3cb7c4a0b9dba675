//! Identification benchmarks on the UW experiment size (262,144 samples x 12 channels,
//! Chen & McInroy Sec. V): Gram accumulation (streaming push and whole matrices), SPDE from
//! Grams, and data -> SPDE end to end. `bench/identify_vs_numpy.py` compares these with numpy.

use criterion::{Criterion, criterion_group, criterion_main};
use flexhex::identify::monte_carlo::experiment_rng;
use flexhex::identify::{Gram, spde, symmetric_procrustes};
use nalgebra::DMatrix;
use rand::RngExt;
use rand_distr::StandardNormal;
use std::hint::black_box;

const SAMPLES: usize = 262_144;

fn data() -> (DMatrix<f64>, DMatrix<f64>) {
    let mut rng = experiment_rng(1, 0);
    let a = DMatrix::from_fn(SAMPLES, 6, |_, _| rng.sample::<f64, _>(StandardNormal));
    let mp = DMatrix::from_fn(6, 6, |i, j| {
        if i == j {
            4.688
        } else {
            0.3 / (1.0 + (i + j) as f64)
        }
    });
    let noise = DMatrix::from_fn(SAMPLES, 6, |_, _| {
        0.01 * rng.sample::<f64, _>(StandardNormal)
    });
    let b = &a * mp + noise;
    (a, b)
}

fn benches(c: &mut Criterion) {
    let (a, b) = data();
    let rows: Vec<[f64; 12]> = (0..SAMPLES)
        .map(|k| std::array::from_fn(|j| if j < 6 { a[(k, j)] } else { b[(k, j - 6)] }))
        .collect();
    let gram = Gram::from_matrices(&a, &b).unwrap();
    c.bench_function("identify/gram_push_262144x12", |bench| {
        bench.iter(|| {
            let mut g = Gram::new(6).unwrap();
            for r in &rows {
                g.push(&r[..6], &r[6..]).unwrap();
            }
            black_box(g.samples())
        })
    });
    c.bench_function("identify/gram_from_matrices_262144x12", |bench| {
        bench.iter(|| black_box(Gram::from_matrices(black_box(&a), black_box(&b)).unwrap()))
    });
    c.bench_function("identify/spde_from_grams_6x6", |bench| {
        bench.iter(|| black_box(spde(black_box(&gram)).unwrap()))
    });
    c.bench_function("identify/sp_from_grams_6x6", |bench| {
        bench.iter(|| black_box(symmetric_procrustes(black_box(&gram)).unwrap()))
    });
    c.bench_function("identify/spde_from_data_262144x12", |bench| {
        bench.iter(|| {
            let g = Gram::from_matrices(black_box(&a), black_box(&b)).unwrap();
            black_box(spde(&g).unwrap())
        })
    });
}

criterion_group!(identify, benches);
criterion_main!(identify);
