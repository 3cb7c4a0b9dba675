//! A Monte Carlo of the calibration experiment over seeds: `experiments` simulated
//! calibrations ([`super::calibrate::run`]: excite -> measure -> identify Mp by SPDE, Chen
//! 2001 eq. 3.11 -> decouple -> validate, Chen & McInroy Figs. 2-4), experiment `i` drawing
//! its seed (the true plant's variances, the excitations and the sensor noise) from
//! [`experiment_rng`]`(seed, i)`, and the distribution over the experiments of the studied
//! channel's separation (dB, per decoupler) and of the relative error of the identified Mp
//! (`||Mp_hat - Mp||_F / ||Mp||_F`): mean, sample standard deviation, min, max and the 5th,
//! 25th, 50th, 75th and 95th percentiles (linear interpolation, numpy's default).
//!
//! Implements [`MonteCarlo`](super::shard::MonteCarlo), so `--shard K/N` and `merge` split and join it exactly like the
//! other studies ([`super::shard`]); `flexhex calibrate --experiments N`.

use super::calibrate::{self, Spec};
use super::tolerance::HexapodData;
use super::{NoProgress, Progress, ScenarioError};
use crate::geometry::Hexapod;
use crate::identify::monte_carlo::{experiment_rng, run_range};
use crate::sim::PlantKind;
use rand::RngExt;
use serde::{Deserialize, Serialize};
use std::ops::Range;

/// The face's name of the study (`flexhex calibrate --experiments N`).
pub const TARGET: &str = "calibrate";

/// The plant of every experiment (serializable twin of [`PlantKind`]).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Plant {
    /// [`PlantKind::Nonlinear`].
    Nonlinear,
    /// [`PlantKind::Linear`].
    Linear,
}

impl From<PlantKind> for Plant {
    fn from(k: PlantKind) -> Self {
        match k {
            PlantKind::Nonlinear => Plant::Nonlinear,
            PlantKind::Linear => Plant::Linear,
        }
    }
}

impl From<Plant> for PlantKind {
    fn from(p: Plant) -> Self {
        match p {
            Plant::Nonlinear => PlantKind::Nonlinear,
            Plant::Linear => PlantKind::Linear,
        }
    }
}

/// Options of the sweep: the calibration experiment (design, plant, the set parts of its
/// [`Spec`]) and how many seeded runs of it.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Options {
    /// The design hexapod (what the engineer believes; the true plant of each experiment
    /// is it with the scenario's counterweight off and drawn variances).
    pub design: HexapodData,
    /// The plant standing in for the hardware.
    pub plant: Plant,
    /// The set parts of the experiment (the rest from [`Spec::resolve`]'s rules).
    pub spec: Spec,
    /// Calibrations, at least 2.
    pub experiments: usize,
    /// Seed of the study: experiment `i` runs with the seed `experiment_rng(seed, i)` draws.
    pub seed: u64,
}

impl Options {
    /// `experiments` calibrations of `design` on `plant` with the set parts `spec`.
    pub fn new(
        design: &Hexapod,
        plant: PlantKind,
        spec: Spec,
        experiments: usize,
        seed: u64,
    ) -> Self {
        Self {
            design: HexapodData::from_hexapod(design),
            plant: plant.into(),
            spec,
            experiments,
            seed,
        }
    }
}

/// What one calibration of the sweep gives.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ExperimentResult {
    /// 0-based experiment index.
    pub index: usize,
    /// The calibration's seed (the first `u64` of `experiment_rng(seed, index)`); `flexhex
    /// calibrate --seed` with it reruns this experiment alone.
    pub seed: u64,
    /// The decouplers validated, in the calibration's order.
    pub decouplers: Vec<String>,
    /// The studied channel's mean separation over the band per decoupler (dB), same order.
    pub separation_db: Vec<f64>,
    /// `||Mp_hat - Mp||_F / ||Mp||_F` of the identified Mp against the true plant's.
    pub mp_relative_error: Option<f64>,
    /// The same for the design model's Mp.
    pub design_relative_error: Option<f64>,
}

/// The distribution of one figure over the experiments.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Distribution {
    /// Experiments it is over.
    pub n: usize,
    /// Mean.
    pub mean: f64,
    /// Sample standard deviation (`n - 1` in the denominator; 0 for `n = 1`).
    pub std: f64,
    /// Smallest value.
    pub min: f64,
    /// Largest value.
    pub max: f64,
    /// 5th percentile (linear interpolation between order statistics).
    pub p5: f64,
    /// 25th percentile.
    pub p25: f64,
    /// Median.
    pub p50: f64,
    /// 75th percentile.
    pub p75: f64,
    /// 95th percentile.
    pub p95: f64,
}

impl Distribution {
    /// The distribution of `values` (non-empty, finite).
    pub fn of(values: &[f64]) -> Self {
        let n = values.len();
        let mean = values.iter().sum::<f64>() / n as f64;
        let var = if n > 1 {
            values.iter().map(|v| (v - mean).powi(2)).sum::<f64>() / (n - 1) as f64
        } else {
            0.0
        };
        let mut s = values.to_vec();
        s.sort_by(f64::total_cmp);
        let p = |q: f64| super::tolerance::percentile(&s, q);
        Self {
            n,
            mean,
            std: var.sqrt(),
            min: s[0],
            max: s[n - 1],
            p5: p(5.0),
            p25: p(25.0),
            p50: p(50.0),
            p75: p(75.0),
            p95: p(95.0),
        }
    }
}

/// The separation of one decoupler over the experiments.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct DecouplerDistribution {
    /// The decoupler (`jacobian_transpose`, `design_similarity`, `identified_similarity`).
    pub decoupler: String,
    /// Its studied-channel separation (dB).
    pub separation_db: Distribution,
}

/// The sweep's statistics.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Outcome {
    /// The study's seed.
    pub seed: u64,
    /// Calibrations run.
    pub experiments: usize,
    /// The plant.
    pub plant: Plant,
    /// The design hexapod's name.
    pub hexapod: String,
    /// Separation (dB) per decoupler.
    pub separation_db: Vec<DecouplerDistribution>,
    /// Relative error of the identified Mp (over the experiments that have it).
    pub mp_relative_error: Option<Distribution>,
    /// Relative error of the design model's Mp.
    pub design_relative_error: Option<Distribution>,
    /// Every experiment's figures, in experiment order.
    pub per_experiment: Vec<ExperimentResult>,
}

fn check(o: &Options) -> Result<usize, ScenarioError> {
    if o.experiments < 2 {
        return Err(ScenarioError::option(
            "experiments",
            format!("must be at least 2, got {}", o.experiments),
        ));
    }
    if let (Some(n), Some(s)) = (o.spec.nperseg, o.spec.samples)
        && s < n.saturating_mul(4)
    {
        return Err(ScenarioError::option(
            "samples",
            format!(
                "must be at least 4 x nperseg = {}, got {s}",
                n.saturating_mul(4)
            ),
        ));
    }
    Ok(o.experiments)
}

/// The seed of experiment `i`: the first `u64` of `experiment_rng(seed, i)`.
pub fn experiment_seed(seed: u64, i: usize) -> u64 {
    experiment_rng(seed, i as u64).random::<u64>()
}

/// Run the calibrations `range` (in parallel, results in index order).
///
/// # Errors
/// The first failing calibration's error (an option out of range is
/// [`ScenarioError::Option`], as the single calibration reports it).
pub fn run_experiments(
    o: &Options,
    range: Range<usize>,
    progress: &dyn Progress,
) -> Result<Vec<ExperimentResult>, ScenarioError> {
    check(o)?;
    let design = o.design.hexapod();
    progress.start("calibrations", range.len() as u64);
    let results = run_range(
        o.seed,
        range,
        |i, rng| -> Result<ExperimentResult, ScenarioError> {
            let seed = rng.random::<u64>();
            let sc = o.spec.resolve(&design, o.plant.into(), seed)?;
            let c = calibrate::run(&sc, &NoProgress)?;
            Ok(ExperimentResult {
                index: i,
                seed,
                decouplers: c.validations.iter().map(|v| v.name.to_string()).collect(),
                separation_db: c.validations.iter().map(|v| v.separation_db).collect(),
                mp_relative_error: c.mp_relative_error,
                design_relative_error: c.design_relative_error,
            })
        },
        || progress.advance(1),
    );
    progress.finish();
    results.into_iter().collect()
}

/// The statistics of the results of all experiments, in experiment order.
///
/// # Errors
/// [`ScenarioError::Step`] if the experiments validated different decouplers or a figure
/// is not finite.
pub fn summarize(o: &Options, results: Vec<ExperimentResult>) -> Result<Outcome, ScenarioError> {
    let fail = |m: String| ScenarioError::step("calibrate sweep statistics")(m);
    let first = results
        .first()
        .ok_or_else(|| fail("no experiments".into()))?;
    let names = first.decouplers.clone();
    if let Some(r) = results.iter().find(|r| r.decouplers != names) {
        return Err(fail(format!(
            "experiment {} validated {:?}, experiment {} {:?}",
            r.index, r.decouplers, first.index, names
        )));
    }
    let finite = |what: &str, v: Vec<f64>| -> Result<Vec<f64>, ScenarioError> {
        match v.iter().position(|x| !x.is_finite()) {
            Some(k) => Err(fail(format!(
                "{what} of experiment {} is {}",
                results[k].index, v[k]
            ))),
            None => Ok(v),
        }
    };
    let mut separation_db = Vec::new();
    for (j, name) in names.iter().enumerate() {
        let v = finite(name, results.iter().map(|r| r.separation_db[j]).collect())?;
        separation_db.push(DecouplerDistribution {
            decoupler: name.clone(),
            separation_db: Distribution::of(&v),
        });
    }
    let dist = |f: &dyn Fn(&ExperimentResult) -> Option<f64>| {
        let v: Vec<f64> = results
            .iter()
            .filter_map(f)
            .filter(|x| x.is_finite())
            .collect();
        (!v.is_empty()).then(|| Distribution::of(&v))
    };
    Ok(Outcome {
        seed: o.seed,
        experiments: results.len(),
        plant: o.plant,
        hexapod: o.design.name.clone(),
        separation_db,
        mp_relative_error: dist(&|r| r.mp_relative_error),
        design_relative_error: dist(&|r| r.design_relative_error),
        per_experiment: results,
    })
}

/// The whole sweep: `summarize(run_experiments(0..experiments))`.
///
/// # Errors
/// As [`run_experiments`] and [`summarize`].
pub fn run(o: &Options, progress: &dyn Progress) -> Result<Outcome, ScenarioError> {
    let total = check(o)?;
    summarize(o, run_experiments(o, 0..total, progress)?)
}

crate::scenario::shard::impl_monte_carlo!(TARGET);
