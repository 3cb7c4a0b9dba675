//! Chen 2001 Sec. 3.4, Figure 3.3: estimating the 2 x 2 SPD `X = [[3, 1], [1, 1]]` from
//! `(A + V_a) X ~ B + V_b` with the 4 x 2 `A`, `B` of the dissertation
//! ([`chen2001_sec3_4`]), `STD{v_b} = 1` and `STD{v_a}` = 0, 0.1, ..., 1.9; 1000
//! experiments per level by default. For the symmetric Procrustes estimate ("LS" in the
//! dissertation) and SPDE (eq. 3.11) it gives the absolute mean and the standard deviation
//! of the errors of x11, x12, x22 per level, and checks the dissertation's claim ([`CLAIM`]):
//! SPDE clearly better at large `STD{v_a}`, no better at `STD{v_a} = 0`.
//!
//! Experiment `k` (level `k / experiments`) draws every noise sample from
//! [`experiment_rng`](crate::identify::monte_carlo::experiment_rng)`(seed, k)`, `V_a` then
//! `V_b`, row by row: results do not depend on the thread count.

use super::{Progress, ScenarioError};
use crate::identify::monte_carlo::{EntryErrorStats, entry_error_stats, run_range};
use crate::identify::{Gram, spde, symmetric_procrustes};
use crate::reference::chen2001_sec3_4;
use nalgebra::DMatrix;
use rand::RngExt;
use rand_distr::StandardNormal;

/// What is reproduced.
pub const SOURCE: &str = "Chen 2001, Sec. 3.4, Figure 3.3";
/// Names of the independent entries of `X`, in the order of the statistics.
pub const ENTRIES: [&str; 3] = ["x11", "x12", "x22"];

/// The claim of Chen 2001 Sec. 3.4 this experiment tests.
pub const CLAIM: &str = "SPDE outperforms LS (symmetric Procrustes) significantly at large STD{v_a}; no improvement at STD{v_a} = 0 (Chen 2001 Sec. 3.4)";

/// Parameters of the experiment; `Default` is Figure 3.3's setting.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Options {
    /// Seed of every random process. Default 1.
    pub seed: u64,
    /// Monte Carlo experiments per `STD{v_a}` level, at least 2 (a standard deviation).
    /// Default 1000.
    pub experiments: usize,
    /// Number of `STD{v_a}` levels, `STD{v_a} = l / 10` for `l = 0 .. levels - 1`, at least 1.
    /// Default 20 (0, 0.1, ..., 1.9), as Figure 3.3.
    pub levels: usize,
    /// `STD{v_b}`, the standard deviation of each entry of `V_b`. Default 1.
    pub std_vb: f64,
}

impl Default for Options {
    fn default() -> Self {
        Self {
            seed: 1,
            experiments: 1000,
            levels: 20,
            std_vb: 1.0,
        }
    }
}

/// Error statistics of one estimator on one entry of `X`, over a level's experiments.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct EntryStats {
    /// The entry: `x11`, `x12` or `x22` ([`ENTRIES`]).
    pub entry: &'static str,
    /// `|mean(x_hat - x)|`, the "Mean{}" of Figure 3.3.
    pub abs_mean: f64,
    /// Sample standard deviation of `x_hat - x`, the "STD{}" of Figure 3.3.
    pub std: f64,
    /// Root mean square error `sqrt(abs_mean^2 + std^2)`.
    pub rms: f64,
}

fn stats(v: &[EntryErrorStats]) -> Vec<EntryStats> {
    v.iter()
        .zip(ENTRIES)
        .map(|(s, entry)| EntryStats {
            entry,
            abs_mean: s.abs_mean,
            std: s.std,
            rms: (s.abs_mean * s.abs_mean + s.std * s.std).sqrt(),
        })
        .collect()
}

/// The estimators' error statistics at one `STD{v_a}`.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct Level {
    /// `STD{v_a}`.
    pub std_va: f64,
    /// Symmetric Procrustes ("LS" in Chen 2001): x11, x12, x22.
    pub sp: Vec<EntryStats>,
    /// SPDE: x11, x12, x22.
    pub spde: Vec<EntryStats>,
    /// Experiments where symmetric Procrustes failed (rank loss); excluded from `sp`.
    pub sp_failures: usize,
    /// Experiments where SPDE failed; excluded from `spde`.
    pub spde_failures: usize,
}

/// The dissertation's claim, checked: ratios per entry (x11, x12, x22) of SP's error
/// statistic over SPDE's (> 1: SPDE better).
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct Claim {
    /// The claim, [`CLAIM`].
    pub statement: &'static str,
    /// At the largest `STD{v_a}`: SPDE's absolute mean error below SP's for all three
    /// entries.
    pub spde_mean_better_at_largest_std_va: bool,
    /// At `STD{v_a} = 0`: SPDE's RMS error not below SP's for any entry.
    pub spde_no_better_at_zero_std_va: bool,
    /// At the largest `STD{v_a}`: SP |mean| / SPDE |mean|.
    pub mean_ratio_sp_over_spde_at_largest: Vec<f64>,
    /// At the largest `STD{v_a}`: SP std / SPDE std.
    pub std_ratio_sp_over_spde_at_largest: Vec<f64>,
    /// At the largest `STD{v_a}`: SP RMS / SPDE RMS ([`EntryStats::rms`]).
    pub rms_ratio_sp_over_spde_at_largest: Vec<f64>,
    /// At `STD{v_a} = 0`: SP RMS / SPDE RMS.
    pub rms_ratio_sp_over_spde_at_zero: Vec<f64>,
    /// Both checks above.
    pub holds: bool,
}

/// The result of the reproduction (serialized as the `chen2001_fig3_3.json` of `flexhex
/// reproduce chen2001-fig3.3`).
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct Outcome {
    /// What is reproduced: [`SOURCE`].
    pub source: &'static str,
    /// The options' seed.
    pub seed: u64,
    /// Experiments per level.
    pub experiments_per_level: usize,
    /// `STD{v_b}`.
    pub std_vb: f64,
    /// The true `X` (2 x 2; serialized as rows).
    #[serde(serialize_with = "super::serialize_rows")]
    pub x_true: DMatrix<f64>,
    /// One per `STD{v_a}` level, increasing.
    pub levels: Vec<Level>,
    /// The claim, checked.
    pub claim: Claim,
}

/// The raw result of one experiment: the estimates of `X` (2 x 2, rows), `None` where the
/// estimator failed.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct ExperimentResult {
    /// Symmetric Procrustes ("LS").
    pub sp: Option<[[f64; 2]; 2]>,
    /// SPDE (eq. 3.11).
    pub spde: Option<[[f64; 2]; 2]>,
}

fn rows2(m: &DMatrix<f64>) -> Option<[[f64; 2]; 2]> {
    (m.shape() == (2, 2)).then(|| [[m[(0, 0)], m[(0, 1)]], [m[(1, 0)], m[(1, 1)]]])
}

fn matrix2(r: &[[f64; 2]; 2]) -> DMatrix<f64> {
    DMatrix::from_fn(2, 2, |i, j| r[i][j])
}

fn check(o: &Options) -> Result<usize, ScenarioError> {
    if o.experiments < 2 {
        return Err(ScenarioError::option(
            "--experiments",
            format!(
                "{}: at least 2 are needed for a standard deviation",
                o.experiments
            ),
        ));
    }
    if o.levels == 0 {
        return Err(ScenarioError::option("levels", "0: at least 1 is needed"));
    }
    o.levels
        .checked_mul(o.experiments)
        .ok_or_else(|| ScenarioError::option("--experiments", "levels x experiments overflows"))
}

/// Run the experiments `range` (0-based, of `o.levels * o.experiments`; experiment `k` is
/// at level `k / o.experiments`) in parallel, reported to `progress` as one stage of
/// `range.len()` units. Indices past the study are not run.
///
/// # Errors
/// [`ScenarioError::Option`] for `--experiments` below 2 or `levels` 0.
pub fn run_experiments(
    o: &Options,
    range: std::ops::Range<usize>,
    progress: &dyn Progress,
) -> Result<Vec<ExperimentResult>, ScenarioError> {
    let total = check(o)?;
    let range = range.start.min(total)..range.end.min(total);
    let problem = chen2001_sec3_4();
    let experiments = o.experiments;
    progress.start("chen2001-fig3.3 experiments", range.len() as u64);
    let results = run_range(
        o.seed,
        range,
        |k, rng| {
            let std_va = (k / experiments) as f64 / 10.0;
            let a = DMatrix::from_fn(4, 2, |i, j| {
                problem.a[(i, j)] + std_va * rng.sample::<f64, _>(StandardNormal)
            });
            let b = DMatrix::from_fn(4, 2, |i, j| {
                problem.b[(i, j)] + o.std_vb * rng.sample::<f64, _>(StandardNormal)
            });
            match Gram::from_matrices(&a, &b) {
                Ok(g) => ExperimentResult {
                    sp: symmetric_procrustes(&g).ok().and_then(|e| rows2(&e.x)),
                    spde: spde(&g).ok().and_then(|e| rows2(&e.x)),
                },
                Err(_) => ExperimentResult {
                    sp: None,
                    spde: None,
                },
            }
        },
        || progress.advance(1),
    );
    progress.finish();
    Ok(results)
}

/// Run the reproduction: `o.levels * o.experiments` experiments in parallel (reported to
/// `progress` as one stage of that many units), then the statistics per level:
/// [`summarize`]`(`[`run_experiments`]`(all))`.
///
/// # Errors
/// [`ScenarioError::Option`] for `--experiments` below 2 or `levels` 0.
pub fn run(o: &Options, progress: &dyn Progress) -> Result<Outcome, ScenarioError> {
    let total = check(o)?;
    summarize(o, run_experiments(o, 0..total, progress)?)
}

/// The statistics per level and the claim from the results of all `o.levels *
/// o.experiments` experiments, in experiment order.
///
/// # Errors
/// [`ScenarioError::Option`] for bad options; [`ScenarioError::Step`] (`merge`) if
/// `results` does not hold one result per experiment.
pub fn summarize(o: &Options, results: Vec<ExperimentResult>) -> Result<Outcome, ScenarioError> {
    let total = check(o)?;
    if results.len() != total {
        return Err(ScenarioError::Step {
            step: "merge".into(),
            message: format!(
                "{} experiment results, the study has {total}",
                results.len()
            ),
        });
    }
    let problem = chen2001_sec3_4();
    let experiments = o.experiments;
    let mut levels = Vec::with_capacity(o.levels);
    for (l, chunk) in results.chunks(experiments).enumerate() {
        let sp: Vec<DMatrix<f64>> = chunk
            .iter()
            .filter_map(|r| r.sp.as_ref().map(matrix2))
            .collect();
        let sd: Vec<DMatrix<f64>> = chunk
            .iter()
            .filter_map(|r| r.spde.as_ref().map(matrix2))
            .collect();
        levels.push(Level {
            std_va: l as f64 / 10.0,
            sp_failures: experiments - sp.len(),
            spde_failures: experiments - sd.len(),
            sp: stats(&entry_error_stats(&sp, &problem.x)),
            spde: stats(&entry_error_stats(&sd, &problem.x)),
        });
    }
    let ratio = |lv: &Level, f: fn(&EntryStats) -> f64| -> Vec<f64> {
        lv.sp
            .iter()
            .zip(&lv.spde)
            .map(|(a, b)| f(a) / f(b))
            .collect()
    };
    let (first, last) = match (levels.first(), levels.last()) {
        (Some(f), Some(l)) => (f, l),
        _ => return Err(ScenarioError::option("levels", "0: at least 1 is needed")),
    };
    let mean_last = ratio(last, |s| s.abs_mean);
    let rms_zero = ratio(first, |s| s.rms);
    let better = mean_last.iter().all(|&r| r > 1.0);
    let no_better = rms_zero.iter().all(|&r| r <= 1.0);
    let claim = Claim {
        statement: CLAIM,
        spde_mean_better_at_largest_std_va: better,
        spde_no_better_at_zero_std_va: no_better,
        mean_ratio_sp_over_spde_at_largest: mean_last,
        std_ratio_sp_over_spde_at_largest: ratio(last, |s| s.std),
        rms_ratio_sp_over_spde_at_largest: ratio(last, |s| s.rms),
        rms_ratio_sp_over_spde_at_zero: rms_zero,
        holds: better && no_better,
    };
    Ok(Outcome {
        source: SOURCE,
        seed: o.seed,
        experiments_per_level: experiments,
        std_vb: o.std_vb,
        x_true: problem.x,
        levels,
        claim,
    })
}

crate::scenario::shard::impl_monte_carlo!("chen2001-fig3.3");
