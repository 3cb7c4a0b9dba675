//! Seeded, parallel Monte Carlo experiments whose results do not depend on the thread count.
//!
//! Experiment `i` of a run with seed `s` draws from its own generator
//! [`experiment_rng`]`(s, i)` (ChaCha8 keyed by `s`, stream `i`), and results are returned in
//! index order, so a run is reproducible on any number of threads.

use nalgebra::DMatrix;
use rand::SeedableRng;
use rand::rngs::ChaCha8Rng;
use rayon::prelude::*;

/// The generator of experiment `index` of a run with `seed`: ChaCha8 seeded from `seed`,
/// on stream `index`.
pub fn experiment_rng(seed: u64, index: u64) -> ChaCha8Rng {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    rng.set_stream(index);
    rng
}

/// Run `experiments` experiments in parallel (rayon): `experiment(i, rng)` with
/// `rng = experiment_rng(seed, i)`; `progress()` is called after each one finishes (from any
/// thread). Results are in index order.
pub fn run<T, F, G>(seed: u64, experiments: usize, experiment: F, progress: G) -> Vec<T>
where
    T: Send,
    F: Fn(usize, &mut ChaCha8Rng) -> T + Sync,
    G: Fn() + Sync,
{
    run_range(seed, 0..experiments, experiment, progress)
}

/// Run the experiments `range` (0-based indices of a larger run) in parallel, exactly as
/// [`run`] runs them: `experiment(i, rng)` with `rng = experiment_rng(seed, i)` for `i` in
/// `range`. Results are in index order, so the concatenation of the results of consecutive
/// ranges equals [`run`]'s.
pub fn run_range<T, F, G>(
    seed: u64,
    range: std::ops::Range<usize>,
    experiment: F,
    progress: G,
) -> Vec<T>
where
    T: Send,
    F: Fn(usize, &mut ChaCha8Rng) -> T + Sync,
    G: Fn() + Sync,
{
    range
        .into_par_iter()
        .map(|i| {
            let mut rng = experiment_rng(seed, i as u64);
            let t = experiment(i, &mut rng);
            progress();
            t
        })
        .collect()
}

/// Error statistics of one matrix entry over a set of experiments.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct EntryErrorStats {
    /// Row (0-based).
    pub row: usize,
    /// Column (0-based).
    pub col: usize,
    /// `|mean(x_hat_ij - x_ij)|`, the absolute mean error (the "Mean{}" of Chen 2001
    /// Figs. 3.2-3.3).
    pub abs_mean: f64,
    /// Sample standard deviation (denominator N - 1) of `x_hat_ij - x_ij` ("STD{}").
    pub std: f64,
}

/// Absolute mean and standard deviation of the errors of the independent entries
/// (upper triangle `i <= j`, row by row: x11, x12, ..., x22, ...) of symmetric estimates
/// against `truth`. Estimates with a shape other than `truth`'s are skipped; with fewer than
/// two estimates the standard deviation is NaN.
pub fn entry_error_stats(estimates: &[DMatrix<f64>], truth: &DMatrix<f64>) -> Vec<EntryErrorStats> {
    let n = truth.nrows();
    let ok: Vec<&DMatrix<f64>> = estimates
        .iter()
        .filter(|e| e.shape() == truth.shape())
        .collect();
    let count = ok.len() as f64;
    let mut out = Vec::with_capacity(n * (n + 1) / 2);
    for row in 0..n {
        for col in row..truth.ncols() {
            let errs = ok.iter().map(|e| e[(row, col)] - truth[(row, col)]);
            let mean = errs.clone().sum::<f64>() / count;
            let var = errs.map(|d| (d - mean) * (d - mean)).sum::<f64>() / (count - 1.0);
            out.push(EntryErrorStats {
                row,
                col,
                abs_mean: mean.abs(),
                std: var.sqrt(),
            });
        }
    }
    out
}
