//! `flexhex init`: write a commented hexapod TOML template (every key documented in
//! docs/hexapod-toml.md), ready to edit and to pass as `--config`.

use crate::error::{CliError, CliResult};
use std::path::PathBuf;

/// The template (examples/template.toml): Dehaeze's general platform, every key commented.
pub const TEMPLATE: &str = include_str!("../../../../examples/template.toml");

/// Arguments of `flexhex init`.
#[derive(clap::Args, Debug)]
pub struct Args {
    /// The file to write (refused if it exists, unless --force).
    #[arg(default_value = "hexapod.toml")]
    pub path: PathBuf,
    /// Overwrite an existing file.
    #[arg(long)]
    pub force: bool,
}

/// Run `flexhex init`.
///
/// # Errors
/// An existing file without `--force`: [`CliError::Input`]; IO: [`CliError::Runtime`].
pub fn run(args: Args) -> CliResult<()> {
    if args.path.exists() && !args.force {
        return Err(CliError::input(format!(
            "{} exists (use --force to overwrite)",
            args.path.display()
        )));
    }
    flexhex_io::output::write_atomic(&args.path, TEMPLATE.as_bytes())?;
    println!(
        "wrote {} (a commented hexapod template; keys: docs/hexapod-toml.md); try `flexhex model --config {}`",
        args.path.display(),
        args.path.display()
    );
    Ok(())
}
