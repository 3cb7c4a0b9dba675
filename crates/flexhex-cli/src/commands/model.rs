//! `flexhex model`: geometry, Jacobian, Mp, modes, precondition checks.

use crate::error::{CliError, CliResult};

/// Arguments of `flexhex model`.
#[derive(clap::Args, Debug)]
pub struct Args {
    /// Built-in hexapod: uw, cubic or mvs.
    #[arg(long)]
    pub preset: Option<String>,
}

/// Run `flexhex model`.
pub fn run(args: Args) -> CliResult<()> {
    Err(CliError::input(format!(
        "model: preset {:?}: the model layer is being built",
        args.preset
    )))
}
