//! `flexhex reproduce NAME`: re-run a figure or table of the papers, writing a JSON table
//! and SVG figures into `--out DIR`.
//!
//! Each target lives in its own file of this folder and registers itself in [`TARGETS`].

mod chen2001_fig3_2;
mod chen2001_fig3_3;
mod chen2001_pointing;
mod chen2002_decoupling;

use crate::error::{CliError, CliResult};

mod yang2016_fig8;
mod yang2016_gains;
mod yang2016_modes;
mod yang2016_table4;
use std::path::PathBuf;

mod chen2001_ch4;
mod chen2001_sec5_3;
mod isolation;

/// Arguments of `flexhex reproduce`.
#[derive(clap::Args, Debug, Clone)]
pub struct Args {
    /// Which figure or table (`list` prints them with what each reproduces).
    #[arg(value_parser = target_names())]
    pub name: String,
    /// Output directory for the JSON table and SVG figures.
    #[arg(long, default_value = "flexhex-reproduce")]
    pub out: PathBuf,
    /// Seed of every random process of the run.
    #[arg(long, default_value_t = 1)]
    pub seed: u64,
    /// Number of Monte Carlo experiments (targets that run them; each has its default).
    #[arg(long)]
    pub experiments: Option<usize>,
    /// Print the JSON table on standard output instead of a readable summary.
    #[arg(long)]
    pub json: bool,
    /// Run only shard K/N (1-based K, e.g. 2/4) of a Monte Carlo target's experiments and
    /// write `partial-K-of-N.json` into --out; `slurm` takes K = SLURM_ARRAY_TASK_ID -
    /// SLURM_ARRAY_TASK_MIN + 1 and N = SLURM_ARRAY_TASK_COUNT. Combine with `flexhex merge`.
    #[arg(long, value_name = "K/N|slurm")]
    pub shard: Option<String>,
}

/// The NAMEs clap accepts: `list` and every target (validated before any work).
fn target_names() -> clap::builder::PossibleValuesParser {
    clap::builder::PossibleValuesParser::new(
        std::iter::once("list").chain(TARGETS.iter().map(|t| t.name)),
    )
}

/// A reproduction target: its name, a one-line description, and its entry point.
pub struct Target {
    /// The NAME given on the command line.
    pub name: &'static str,
    /// What it reproduces (figure/table of which paper).
    pub about: &'static str,
    /// Run it.
    pub run: fn(&Args) -> CliResult<()>,
}

/// The Monte Carlo targets, which take `--shard K/N` (and `flexhex merge` combines).
pub const MONTE_CARLO: &[&str] = &["chen2001-fig3.2", "chen2001-fig3.3"];

/// Every reproduction target.
pub const TARGETS: &[Target] = &[
    Target {
        name: "chen2002-decoupling",
        about: "Chen & McInroy Figs. 2-4 / Chen 2001 Figs. 2.1-2.3: J^T vs design V vs SPDE-identified V on the nonlinear UW plant",
        run: chen2002_decoupling::run,
    },
    Target {
        name: "chen2001-pointing",
        about: "Chen 2001 Figs. 2.4-2.5: J-column vs new pointing decoupling (eqs. 2.31-2.32) on theta_x, theta_y",
        run: chen2001_pointing::run,
    },
    Target {
        name: "yang2016-modes",
        about: "Yang 2016 Fig. 6: linearized body modes vs FEM, parameter sensitivities",
        run: yang2016_modes::run,
    },
    Target {
        name: "yang2016-fig8",
        about: "Yang 2016 Sec. 5 / Fig. 8: inverse dynamics fed to forward dynamics",
        run: yang2016_fig8::run,
    },
    Target {
        name: "yang2016-gains",
        about: "Yang 2016 Sec. 6.3 / Figs. 10-11: robust PI gain cases",
        run: yang2016_gains::run,
    },
    Target {
        name: "yang2016-table4",
        about: "Yang 2016 Table 4 / Figs. 12-13: Table 3 spectrum tracking",
        run: yang2016_table4::run,
    },
    Target {
        name: "chen2001-sec5-3",
        about: "Chen 2001 Sec. 5.3: fast steering mirror Jacobians and mappings (5.74)-(5.79)",
        run: chen2001_sec5_3::run,
    },
    Target {
        name: "chen2001-fig3.3",
        about: "Chen 2001 Fig. 3.3: LS (symmetric Procrustes) vs SPDE on the 2x2 example, STD{v_a} 0..1.9",
        run: chen2001_fig3_3::run,
    },
    Target {
        name: "chen2001-fig3.2",
        about: "Chen 2001 Fig. 3.2: LS (symmetric Procrustes) vs SPDE identifying the uw Mp, 100 simulated experiments, 21 entries",
        run: chen2001_fig3_2::run,
    },
    Target {
        name: "chen2001-ch4",
        about: "Chen 2001 Ch. 4: Theorems 4.1-4.3 on uw (L_i vs L_o per decoupler, ||W1 T_o|| for equal loci)",
        run: chen2001_ch4::run,
    },
    Target {
        name: "isolation",
        about: "Closed-loop isolation on the nonlinear uw plant at 5 kHz with noise and quantization: dirty box (IFF), quiet box (skyhook)",
        run: isolation::run,
    },
];

/// A library experiment's error as the command line's: a bad option is an input error (exit
/// 2), `reproduce TARGET: --option VALUE: rule`; a failing step is a runtime error.
pub(crate) fn scenario_error(
    target: &str,
) -> impl FnOnce(flexhex::scenario::ScenarioError) -> CliError + '_ {
    use flexhex::scenario::ScenarioError;
    move |e| match e {
        ScenarioError::Option { option, message } => {
            CliError::input(format!("reproduce {target}: {option} {message}"))
        }
        ScenarioError::Step { .. } => CliError::runtime(format!("reproduce {target}: {e}")),
    }
}

/// Run `flexhex reproduce`.
pub fn run(args: Args) -> CliResult<()> {
    if args.name == "list" {
        for t in TARGETS {
            println!("{:<24} {}", t.name, t.about);
        }
        return Ok(());
    }
    if args.shard.is_some() && !MONTE_CARLO.contains(&args.name.as_str()) {
        return Err(CliError::input(format!(
            "reproduce {}: --shard: not a Monte Carlo target; --shard works with {}",
            args.name,
            MONTE_CARLO.join(", ")
        )));
    }
    match TARGETS.iter().find(|t| t.name == args.name) {
        Some(t) => {
            (t.run)(&args)?;
            if args.shard.is_none() {
                flexhex_io::present::index::write_index(t.name, t.about, &args.out)?;
            }
            Ok(())
        }
        None => Err(CliError::input(format!(
            "reproduce: unknown NAME {:?}; known: {}",
            args.name,
            TARGETS
                .iter()
                .map(|t| t.name)
                .collect::<Vec<_>>()
                .join(", ")
        ))),
    }
}
