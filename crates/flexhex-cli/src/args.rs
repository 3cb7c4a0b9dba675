//! Arguments shared by the verbs: `--preset/--config` and `--plant`.

use crate::error::CliResult;
use flexhex_io::config::{Loaded, load_file, preset};
use std::path::PathBuf;

/// `--preset NAME | --config FILE` (exactly one; default `uw`).
#[derive(clap::Args, Debug, Clone)]
pub struct HexapodArgs {
    /// Built-in hexapod: uw (default), cubic.
    #[arg(long, conflicts_with = "config")]
    pub preset: Option<String>,
    /// A TOML file describing the hexapod (see examples/uw.toml).
    #[arg(long)]
    pub config: Option<PathBuf>,
}

/// `--plant`: the plant standing in for the hardware.
#[derive(clap::ValueEnum, Clone, Copy, Debug, PartialEq, Eq)]
pub enum PlantArg {
    /// The nonlinear rigid-body plant (exact geometry, gravity, RK4).
    Nonlinear,
    /// The joint-space LTI model, ZOH-discretized.
    Linear,
}

impl PlantArg {
    /// The library's plant kind.
    pub fn kind(self) -> flexhex::sim::PlantKind {
        match self {
            PlantArg::Nonlinear => flexhex::sim::PlantKind::Nonlinear,
            PlantArg::Linear => flexhex::sim::PlantKind::Linear,
        }
    }
}

impl HexapodArgs {
    /// Load the preset or the config file.
    ///
    /// # Errors
    /// Unknown preset, unreadable or malformed file, invalid geometry: [`crate::error::CliError::Input`].
    pub fn load(&self) -> CliResult<Loaded> {
        match (&self.preset, &self.config) {
            (_, Some(path)) => load_file(path),
            (Some(name), None) => preset(name),
            (None, None) => preset("uw"),
        }
    }
}
