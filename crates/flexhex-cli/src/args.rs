//! Arguments shared by the verbs: `--preset/--config`, `--plant`, points (`--about X,Y,Z`).

use crate::error::{CliError, CliResult};
use flexhex_io::config::{Loaded, load_file, preset};
use nalgebra::Point3;
use std::path::PathBuf;

/// `--preset NAME | --config FILE` (exactly one; default `uw`).
#[derive(clap::Args, Debug, Clone)]
pub struct HexapodArgs {
    /// Built-in hexapod (default uw).
    #[arg(long, conflicts_with = "config",
          value_parser = clap::builder::PossibleValuesParser::new(flexhex::reference::PRESETS))]
    pub preset: Option<String>,
    /// A TOML file describing the hexapod: every key, unit and frame in
    /// docs/hexapod-toml.md; `flexhex init` writes a commented template.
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

/// Parse `X,Y,Z` (metres).
///
/// # Errors
/// [`CliError::Input`] naming the flag and value.
pub fn parse_point(flag: &str, s: &str) -> CliResult<Point3<f64>> {
    let v: Vec<f64> = s
        .split(',')
        .map(|t| t.trim().parse::<f64>())
        .collect::<Result<_, _>>()
        .map_err(|_| CliError::input(format!("{flag}: {s:?} is not three numbers X,Y,Z")))?;
    if v.len() != 3 || v.iter().any(|x| !x.is_finite()) {
        return Err(CliError::input(format!(
            "{flag}: {s:?} must be three finite numbers X,Y,Z (m)"
        )));
    }
    Ok(Point3::new(v[0], v[1], v[2]))
}
