//! Scale-out of the Monte Carlo experiments: run one shard of a study's experiments on one
//! machine (a Slurm array task, a Dask worker) and merge the shards' per-experiment results
//! into exactly the single run's [`MonteCarlo::Outcome`].
//!
//! Experiment `i` of a study draws only from
//! [`experiment_rng`](crate::identify::monte_carlo::experiment_rng)`(seed, i)`, and the
//! statistics are computed from the per-experiment results concatenated in experiment order,
//! so `merge(run_shard(1/N), ..., run_shard(N/N))` equals `run()` bit for bit, for any `N`.
//!
//! A Monte Carlo experiment takes part by implementing [`MonteCarlo`] on its `Options`:
//! `total` (the number of experiments, validating the options), `run_experiments(range)`
//! (the raw results of experiments `range`, in order) and `summarize(results)` (the
//! statistics; `run() = summarize(run_experiments(0..total))`). [`run_shard`] and [`merge`]
//! then work unchanged. Implemented by
//! [`chen2001_fig3_2::Options`](super::chen2001_fig3_2::Options) and
//! [`chen2001_fig3_3::Options`](super::chen2001_fig3_3::Options); **hook for the tolerance
//! study**: implement [`MonteCarlo`] for its `Options` the same way (and register its target
//! name in the faces' merge dispatch) to get `--shard K/N` and `merge` for free.

use super::{Progress, ScenarioError};
use serde::de::DeserializeOwned;
use serde::{Deserialize, Serialize};
use std::fmt;
use std::ops::Range;
use std::str::FromStr;
use thiserror::Error;

/// Shard `index` of `count` of a study's experiments, written `K/N` with a **1-based** `K`
/// (`1/4` .. `4/4`), as a user and a Slurm array (`--array=1-4`) count.
///
/// Shard `K/N` of `T` experiments runs the contiguous block of 0-based experiment indices
/// `floor((K-1) T / N) .. floor(K T / N)` ([`Shard::range`]); the blocks of `1/N .. N/N`
/// cover `0..T` exactly once, in order. Serialized as the string `"K/N"`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord, Serialize, Deserialize)]
#[serde(try_from = "String", into = "String")]
pub struct Shard {
    index: usize,
    count: usize,
}

/// Errors of shard specifications and of merging shards.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum ShardError {
    /// A shard specification is not `K/N` with `1 <= K <= N`.
    #[error("--shard: {value:?}: {message}")]
    Spec {
        /// The specification given.
        value: String,
        /// What is wrong.
        message: String,
    },
    /// Nothing to merge.
    #[error("merge: no shards given")]
    Empty,
    /// Shards of different splits (`K/N` with different `N`).
    #[error("merge: shard {shard} does not belong to a split into {count} shards")]
    CountMismatch {
        /// The odd shard.
        shard: Shard,
        /// The shard count of the first shard.
        count: usize,
    },
    /// The same shard twice.
    #[error("merge: duplicate shard {shard}")]
    Duplicate {
        /// The shard given twice.
        shard: Shard,
    },
    /// Shards missing from the split.
    #[error("merge: missing shard(s) {}", missing.iter().map(Shard::to_string).collect::<Vec<_>>().join(", "))]
    Missing {
        /// The shards not given.
        missing: Vec<Shard>,
    },
    /// A shard was run with other options (or another target) than the first.
    #[error("merge: shard {shard}: {field} differs from shard {first}'s: {value} vs {expected}")]
    Mismatch {
        /// The odd shard.
        shard: Shard,
        /// The first shard (the reference).
        first: Shard,
        /// The field that differs (`target`, `seed`, `options`).
        field: String,
        /// The odd shard's value.
        value: String,
        /// The first shard's value.
        expected: String,
    },
    /// A shard holds another number of experiment results than its range.
    #[error("merge: shard {shard} holds {found} experiment results, its range has {expected}")]
    Length {
        /// The shard.
        shard: Shard,
        /// Results found.
        found: usize,
        /// Results expected (`shard.range(total).len()`).
        expected: usize,
    },
    /// The merged results' statistics failed (as the single run would).
    #[error("merge: {0}")]
    Scenario(#[from] ScenarioError),
}

impl Shard {
    /// Shard `index` (1-based `K`) of `count` (`N`).
    ///
    /// # Errors
    /// [`ShardError::Spec`] unless `1 <= index <= count`.
    pub fn new(index: usize, count: usize) -> Result<Self, ShardError> {
        if count == 0 || index == 0 || index > count {
            return Err(ShardError::Spec {
                value: format!("{index}/{count}"),
                message: "K/N needs 1 <= K <= N (K is 1-based)".into(),
            });
        }
        Ok(Self { index, count })
    }

    /// The whole study as one shard, `1/1`.
    pub fn whole() -> Self {
        Self { index: 1, count: 1 }
    }

    /// `K`, 1-based.
    pub fn index(self) -> usize {
        self.index
    }

    /// `N`.
    pub fn count(self) -> usize {
        self.count
    }

    /// The 0-based experiment indices of this shard of `total` experiments:
    /// `floor((K-1) total / N) .. floor(K total / N)` (computed in `u128`, no overflow).
    pub fn range(self, total: usize) -> Range<usize> {
        let at = |k: usize| (k as u128 * total as u128 / self.count as u128) as usize;
        at(self.index - 1)..at(self.index)
    }

    /// Every shard of a split into `count`, `1/count .. count/count` (empty if `count` is 0).
    pub fn all(count: usize) -> impl Iterator<Item = Shard> {
        (1..=count).map(move |index| Shard { index, count })
    }
}

impl fmt::Display for Shard {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}/{}", self.index, self.count)
    }
}

impl FromStr for Shard {
    type Err = ShardError;

    /// Parse `K/N` (1-based `K`, e.g. `2/4`).
    fn from_str(s: &str) -> Result<Self, Self::Err> {
        let bad = |m: &str| ShardError::Spec {
            value: s.to_string(),
            message: m.to_string(),
        };
        let (k, n) = s
            .split_once('/')
            .ok_or_else(|| bad("expected K/N, e.g. 2/4 (K is 1-based)"))?;
        let k: usize = k
            .trim()
            .parse()
            .map_err(|_| bad("K is not a positive integer"))?;
        let n: usize = n
            .trim()
            .parse()
            .map_err(|_| bad("N is not a positive integer"))?;
        Shard::new(k, n).map_err(|_| bad("K/N needs 1 <= K <= N (K is 1-based)"))
    }
}

impl TryFrom<String> for Shard {
    type Error = ShardError;
    fn try_from(s: String) -> Result<Self, Self::Error> {
        s.parse()
    }
}

impl From<Shard> for String {
    fn from(s: Shard) -> String {
        s.to_string()
    }
}

/// A Monte Carlo experiment that can be split into shards: implemented on its `Options`.
pub trait MonteCarlo: Clone + PartialEq + fmt::Debug + Serialize + DeserializeOwned {
    /// The raw result of one experiment (serializable: it travels in a [`Partial`]).
    type Result: Clone + Serialize + DeserializeOwned + Send;
    /// The statistics of the whole study.
    type Outcome;
    /// The target's name as the faces spell it (e.g. `chen2001-fig3.2`).
    const TARGET: &'static str;
    /// The seed the experiments are drawn from.
    fn seed(&self) -> u64;
    /// The number of experiments of the study.
    ///
    /// # Errors
    /// [`ScenarioError::Option`] if the options are out of range.
    fn total(&self) -> Result<usize, ScenarioError>;
    /// The raw results of experiments `range` (0-based, within `0..total`), in order.
    ///
    /// # Errors
    /// As the experiment's `run`.
    fn run_experiments(
        &self,
        range: Range<usize>,
        progress: &dyn Progress,
    ) -> Result<Vec<Self::Result>, ScenarioError>;
    /// The statistics from the results of all experiments, in experiment order.
    ///
    /// # Errors
    /// As the experiment's `run`.
    fn summarize(&self, results: Vec<Self::Result>) -> Result<Self::Outcome, ScenarioError>;
}

/// `impl MonteCarlo for Options` of a scenario module that defines `Options` (with a `seed`
/// field), `ExperimentResult`, `Outcome` and the functions `check(&Options) -> Result<usize, _>`
/// (the number of experiments), `run_experiments(&Options, Range<usize>, &dyn Progress)` and
/// `summarize(&Options, Vec<ExperimentResult>)`: the one shape every Monte Carlo target has.
macro_rules! impl_monte_carlo {
    ($target:expr) => {
        impl $crate::scenario::shard::MonteCarlo for Options {
            type Result = ExperimentResult;
            type Outcome = Outcome;
            const TARGET: &'static str = $target;
            fn seed(&self) -> u64 {
                self.seed
            }
            fn total(&self) -> Result<usize, $crate::scenario::ScenarioError> {
                check(self)
            }
            fn run_experiments(
                &self,
                range: std::ops::Range<usize>,
                progress: &dyn $crate::scenario::Progress,
            ) -> Result<Vec<ExperimentResult>, $crate::scenario::ScenarioError> {
                run_experiments(self, range, progress)
            }
            fn summarize(
                &self,
                results: Vec<ExperimentResult>,
            ) -> Result<Outcome, $crate::scenario::ScenarioError> {
                summarize(self, results)
            }
        }
    };
}
pub(crate) use impl_monte_carlo;

/// The raw results of one shard of a study, with everything [`merge`] needs to check that
/// the shards belong together.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(bound(serialize = "O: Serialize", deserialize = "O: DeserializeOwned"))]
pub struct Partial<O: MonteCarlo> {
    /// [`MonteCarlo::TARGET`].
    pub target: String,
    /// Which shard.
    pub shard: Shard,
    /// The study's seed (also in `options`; repeated to name a mismatch plainly).
    pub seed: u64,
    /// Experiments of the whole study.
    pub total: usize,
    /// The study's options.
    pub options: O,
    /// The results of experiments `shard.range(total)`, in order.
    pub experiments: Vec<O::Result>,
}

/// Run shard `shard` of the study `o`: the experiments `shard.range(o.total())`.
///
/// # Errors
/// [`ScenarioError`] as the study's `run`.
pub fn run_shard<O: MonteCarlo>(
    o: &O,
    shard: Shard,
    progress: &dyn Progress,
) -> Result<Partial<O>, ScenarioError> {
    let total = o.total()?;
    let experiments = o.run_experiments(shard.range(total), progress)?;
    Ok(Partial {
        target: O::TARGET.to_string(),
        shard,
        seed: o.seed(),
        total,
        options: o.clone(),
        experiments,
    })
}

/// Merge the shards of one split (any order) into the single run's outcome: checks they
/// are all `1/N .. N/N` exactly once, of the same target, seed and options, each with its
/// range's number of results, then summarizes the concatenated results.
///
/// # Errors
/// [`ShardError`] naming the missing, duplicate or mismatched shard; [`ShardError::Scenario`]
/// if the statistics fail.
pub fn merge<O: MonteCarlo>(partials: Vec<Partial<O>>) -> Result<O::Outcome, ShardError> {
    let first = partials.first().ok_or(ShardError::Empty)?;
    let (count, reference) = (first.shard.count, first.clone());
    let mut slots: std::collections::BTreeMap<usize, Partial<O>> = Default::default();
    for p in partials {
        if p.shard.count != count {
            return Err(ShardError::CountMismatch {
                shard: p.shard,
                count,
            });
        }
        let mismatch = |field: &str, value: String, expected: String| ShardError::Mismatch {
            shard: p.shard,
            first: reference.shard,
            field: field.into(),
            value,
            expected,
        };
        if p.target != reference.target {
            return Err(mismatch(
                "target",
                p.target.clone(),
                reference.target.clone(),
            ));
        }
        if p.seed != reference.seed || p.options.seed() != reference.seed {
            return Err(mismatch(
                "seed",
                p.seed.to_string(),
                reference.seed.to_string(),
            ));
        }
        if p.options != reference.options || p.total != reference.total {
            return Err(mismatch(
                "options",
                format!("{:?} ({} experiments)", p.options, p.total),
                format!("{:?} ({} experiments)", reference.options, reference.total),
            ));
        }
        let expected = p.shard.range(p.total).len();
        if p.experiments.len() != expected {
            return Err(ShardError::Length {
                shard: p.shard,
                found: p.experiments.len(),
                expected,
            });
        }
        if slots.contains_key(&p.shard.index) {
            return Err(ShardError::Duplicate { shard: p.shard });
        }
        slots.insert(p.shard.index, p);
    }
    // At most the first 20 missing shards are named.
    let missing: Vec<Shard> = Shard::all(count)
        .filter(|s| !slots.contains_key(&s.index))
        .take(20)
        .collect();
    if !missing.is_empty() {
        return Err(ShardError::Missing { missing });
    }
    let results: Vec<O::Result> = slots.into_values().flat_map(|p| p.experiments).collect();
    Ok(reference.options.summarize(results)?)
}

/// Run the whole study `o` in one go: `summarize(run_experiments(0..total))`.
///
/// # Errors
/// As the study's `run`.
pub fn run_all<O: MonteCarlo>(o: &O, progress: &dyn Progress) -> Result<O::Outcome, ScenarioError> {
    let total = o.total()?;
    let results = o.run_experiments(0..total, progress)?;
    o.summarize(results)
}
