//! `flexhex tolerance --experiments N --spread FILE|typical [--preset|--config] [--seed S]
//! [--out DIR] [--shard K/N]`: Monte Carlo over manufacturing variances
//! ([`flexhex::scenario::tolerance`]). Writes `tolerance.json`, `tolerance.csv`,
//! `tolerance_sensitivity.csv` and `tolerance.svg` into `--out`; with `--shard K/N` only that
//! shard's experiments, as `partial-K-of-N.json`, which `flexhex merge` combines into the
//! outputs of one run, byte for byte.

use crate::args::HexapodArgs;
use crate::error::{CliError, CliResult};
use flexhex::scenario::ScenarioError;
use flexhex::scenario::tolerance::{Options, ProblemKind, run as compute};
use std::path::PathBuf;

/// Arguments of `flexhex tolerance`.
#[derive(clap::Args, Debug)]
pub struct Args {
    #[command(flatten)]
    hexapod: HexapodArgs,
    /// Monte Carlo experiments (at least 2).
    #[arg(long, default_value_t = 1000)]
    experiments: usize,
    /// The manufacturing spread: `typical` or a TOML file of standard deviations, every key
    /// optional (default 0, not varied), unknown keys refused:
    ///
    ///   joint_position_m      = 10e-6  # each coordinate of each joint centre (m)
    ///   strut_stiffness_rel   = 0.05   # each strut's axial stiffness (relative, log-normal)
    ///   strut_damping_rel     = 0.10   # each strut's axial damping (relative)
    ///   strut_moving_mass_rel = 0.02   # each strut's moving mass (relative)
    ///   payload_mass_rel      = 0.01   # payload mass (relative)
    ///   payload_com_m         = 0.5e-3 # each coordinate of the payload centre of mass (m)
    ///   payload_inertia_rel   = 0.05   # payload I_xx, I_yy, I_zz (relative)
    ///
    /// `typical` is exactly the values above (an engineering assumption for a machined
    /// precision hexapod with catalogue actuators, not a figure of the papers).
    #[arg(long, value_name = "FILE|typical", verbatim_doc_comment)]
    spread: String,
    /// Seed of every random draw (experiment i draws from experiment_rng(seed, i)).
    #[arg(long, default_value_t = 1)]
    seed: u64,
    /// quiet (payload motion p_s) or dirty (base forces f_b): the problem the nominal
    /// decouplers are measured on.
    #[arg(long, value_enum, default_value_t = ProblemArg::Dirty)]
    problem: ProblemArg,
    /// Band of the coupling metrics (Hz); default: half the lowest to twice the highest
    /// nominal natural frequency.
    #[arg(long, num_args = 2, value_names = ["LO", "HI"])]
    band: Option<Vec<f64>>,
    /// Output directory.
    #[arg(long, default_value = "flexhex-tolerance")]
    out: PathBuf,
    /// Run only shard K/N (1-based K, e.g. 2/4) of the experiments and write
    /// `partial-K-of-N.json` into `--out`; `slurm` takes K/N from a Slurm job array. Combine
    /// the shards with `flexhex merge`.
    #[arg(long, value_name = "K/N|slurm")]
    shard: Option<String>,
    /// Print the JSON document instead of the table.
    #[arg(long)]
    json: bool,
}

/// `--problem`.
#[derive(clap::ValueEnum, Debug, Clone, Copy, PartialEq, Eq)]
pub enum ProblemArg {
    /// Payload motion `p_s` (quiet box).
    Quiet,
    /// Base forces `f_b` (dirty box).
    Dirty,
}

/// Run `flexhex tolerance`.
///
/// # Errors
/// Bad arguments, spread or hexapod ([`CliError::Input`]); a failing step or IO
/// ([`CliError::Runtime`]).
pub fn run(args: Args) -> CliResult<()> {
    let loaded = args.hexapod.load()?;
    let spread = flexhex_io::tables::load_spread(&args.spread)?;
    let band_hz = match &args.band {
        Some(b) if b.len() == 2 => Some([b[0], b[1]]),
        Some(b) => {
            return Err(CliError::input(format!(
                "--band: need two values LO HI, got {b:?}"
            )));
        }
        None => None,
    };
    let o = Options {
        experiments: args.experiments,
        seed: args.seed,
        problem: match args.problem {
            ProblemArg::Quiet => ProblemKind::Quiet,
            ProblemArg::Dirty => ProblemKind::Dirty,
        },
        band_hz,
        ..Options::new(&loaded.hexapod, spread)
    };
    // Memory per experiment: its outputs (~30 f64) and their sorted copies.
    crate::budget::check_memory("--experiments", o.experiments as u64, 1024, "experiment")?;
    for w in &loaded.warnings {
        eprintln!("flexhex: warning: {w}");
    }
    if let Some(shard) = crate::present::shard::requested(args.shard.as_deref())? {
        return crate::present::shard::run_and_write(&o, shard, &args.out, args.json);
    }
    let r = compute(&o, &crate::progress::Bar::new(args.json)).map_err(|e| match e {
        ScenarioError::Option { option, message } => {
            CliError::input(format!("tolerance: {option}: {message}"))
        }
        ScenarioError::Step { .. } => CliError::runtime(format!("tolerance: {e}")),
    })?;
    flexhex_io::present::tolerance::write_outputs(&args.out, args.json, &r)
}
