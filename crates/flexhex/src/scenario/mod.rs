//! Experiments: the calibration pipeline and every reproduction of the papers, as pure
//! library functions.
//!
//! Each experiment is a module with an `Options` struct (named, documented parameters with
//! `Default` = the paper's setting), a `run(&Options, &dyn Progress) -> Result<Outcome,
//! ScenarioError>` entry point and a named result struct. Nothing here does IO: the faces
//! (the `flexhex` CLI, the Python package) read inputs, call `run`, and write JSON, SVG and
//! reports from the result. Random processes take an explicit seed; Monte Carlo experiments
//! seed each experiment from `(seed, index)` so that any split of the experiments reproduces
//! the single run exactly.
//!
//! Every result struct implements `serde::Serialize` in the layout of the JSON a face writes
//! (matrices as arrays of rows), so that faces serialize results instead of re-declaring
//! them.
//!
//! Layering: this module sits above every model, simulator and estimator and may use
//! [`crate::reference`]; nothing below it imports it.

pub mod calibrate;
pub mod calibrate_sweep;
pub mod chen2001_ch4;
pub mod chen2001_fig3_2;
pub mod chen2001_fig3_3;
pub mod chen2001_pointing;
pub mod chen2001_sec5_3;
pub mod chen2002_decoupling;
pub mod isolation;
pub mod mvs_runs;
pub mod mvs_tracking;
pub mod prioritize;
pub mod shard;
pub mod tolerance;
pub mod yang2016_fig8;
pub mod yang2016_gains;
pub mod yang2016_modes;
pub mod yang2016_table4;

use thiserror::Error;

/// Serialize a matrix as an array of rows (`[[m11, m12, ...], [m21, ...], ...]`).
pub(crate) fn serialize_rows<S: serde::Serializer>(
    m: &nalgebra::DMatrix<f64>,
    s: S,
) -> Result<S::Ok, S::Error> {
    use serde::ser::SerializeSeq;
    let mut seq = s.serialize_seq(Some(m.nrows()))?;
    for i in 0..m.nrows() {
        let row: Vec<f64> = m.row(i).iter().copied().collect();
        seq.serialize_element(&row)?;
    }
    seq.end()
}

/// Progress of a long experiment, reported by the library and drawn by a face (a progress
/// bar in the CLI, nothing in tests). Implementations must be cheap and thread-safe: Monte
/// Carlo experiments call [`Progress::advance`] from worker threads.
pub trait Progress: Sync {
    /// A stage of `total` units (experiments, samples, ...) starts; `label` names it.
    fn start(&self, label: &str, total: u64);
    /// `n` more units of the current stage are done.
    fn advance(&self, n: u64);
    /// The current stage is done.
    fn finish(&self);
}

/// A [`Progress`] that ignores every report.
#[derive(Debug, Clone, Copy, Default)]
pub struct NoProgress;

impl Progress for NoProgress {
    fn start(&self, _label: &str, _total: u64) {}
    fn advance(&self, _n: u64) {}
    fn finish(&self) {}
}

/// Errors of an experiment: a bad option (the user's input) or a failing step (which names
/// the step and carries the lower layer's message).
#[derive(Debug, Clone, PartialEq, Error)]
pub enum ScenarioError {
    /// An option is out of range: names the option, the rule and the value given.
    #[error("{option}: {message}")]
    Option {
        /// The option as the user spells it (e.g. `--experiments`).
        option: String,
        /// What is wrong, with the value.
        message: String,
    },
    /// A step of the experiment failed; `step` names it, `message` is the lower error.
    #[error("{step}: {message}")]
    Step {
        /// The step (e.g. `identification`, `decoupling`).
        step: String,
        /// The underlying error's message.
        message: String,
    },
}

impl ScenarioError {
    /// An option error.
    pub fn option(option: impl Into<String>, message: impl Into<String>) -> Self {
        Self::Option {
            option: option.into(),
            message: message.into(),
        }
    }

    /// Wrap a lower-layer error as a failing step: `map_err(ScenarioError::step("identification"))`.
    pub fn step<E: std::fmt::Display>(step: &str) -> impl FnOnce(E) -> Self + '_ {
        move |e| Self::Step {
            step: step.to_string(),
            message: e.to_string(),
        }
    }
}
