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
                write_index(t, &args.out)?;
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

/// Files under `dir` (relative paths, sorted), without the index itself.
fn outputs(dir: &std::path::Path, rel: &str, out: &mut Vec<String>) {
    let Ok(rd) = std::fs::read_dir(dir) else {
        return;
    };
    for e in rd.flatten() {
        let name = e.file_name().to_string_lossy().into_owned();
        let r = if rel.is_empty() {
            name.clone()
        } else {
            format!("{rel}/{name}")
        };
        if e.path().is_dir() {
            outputs(&e.path(), &r, out);
        } else if r != "index.html" && !name.starts_with('.') {
            out.push(r);
        }
    }
    out.sort();
}

/// The claim and verdict a JSON table states about itself: a `claim` object with
/// `statement` and `holds`, or (chen2002-decoupling) `paper` claims per decoupler beside
/// the measured `separation_db`.
fn claims_of(v: &serde_json::Value) -> Option<(String, String)> {
    if let Some(c) = v.get("claim") {
        let st = c
            .get("statement")
            .and_then(|s| s.as_str())
            .unwrap_or("")
            .to_string();
        let verdict = match c.get("holds").and_then(|h| h.as_bool()) {
            Some(true) => "holds",
            Some(false) => "does not hold (see the JSON for by how much)",
            None => "not assessed",
        };
        return Some((st, verdict.to_string()));
    }
    let paper = v.get("paper")?.as_object()?;
    let sep = v.get("separation_db")?;
    let mut claim = Vec::new();
    let mut got = Vec::new();
    for (k, c) in paper {
        claim.push(format!("{k}: {}", c.as_str().unwrap_or("")));
        if let Some(x) = sep.get(k).and_then(|x| x.as_f64()) {
            got.push(format!("{k}: {x:.1} dB"));
        }
    }
    Some((
        claim.join("; "),
        format!("measured channel separation {}", got.join(", ")),
    ))
}

/// Write `OUT/index.html`: every figure and table the target wrote, with the paper's claim
/// and our verdict beside each.
fn write_index(t: &Target, out: &std::path::Path) -> CliResult<()> {
    let mut files = Vec::new();
    outputs(out, "", &mut files);
    let mut claim = (
        t.about.to_string(),
        "not assessed automatically: compare the numbers of the JSON table with the paper"
            .to_string(),
    );
    for f in files
        .iter()
        .filter(|f| f.ends_with(".json") && !f.contains('/'))
    {
        if let Some(v) = std::fs::read_to_string(out.join(f))
            .ok()
            .and_then(|s| serde_json::from_str::<serde_json::Value>(&s).ok())
            && let Some(c) = claims_of(&v)
        {
            claim = c;
        }
    }
    let entries: Vec<flexhex_io::report::IndexEntry> = files
        .iter()
        .filter(|f| !f.starts_with("partial-"))
        .map(|f| {
            let kind = if f.ends_with(".svg") {
                "figure"
            } else if f.ends_with(".html") {
                "page"
            } else {
                "table"
            };
            flexhex_io::report::IndexEntry {
                file: f.clone(),
                kind: kind.into(),
                claim: claim.0.clone(),
                verdict: claim.1.clone(),
            }
        })
        .collect();
    let page =
        flexhex_io::report::index_page(&format!("flexhex reproduce {}", t.name), t.about, &entries);
    flexhex_io::output::write_atomic(&out.join("index.html"), page.as_bytes())?;
    Ok(())
}
