//! `--shard K/N` of the Monte Carlo `reproduce` targets, `flexhex tolerance` and `flexhex
//! calibrate --experiments N`, and the
//! partial files `flexhex merge` reads: `partial-K-of-N.json` in `--out`, the library's
//! [`Partial`](flexhex::scenario::shard::Partial) (target name, shard, seed, options, the
//! shard's per-experiment results).
//!
//! `--shard slurm` takes the shard from a Slurm job array's environment:
//! `K = SLURM_ARRAY_TASK_ID - SLURM_ARRAY_TASK_MIN + 1` (`SLURM_ARRAY_TASK_MIN` defaults to
//! 1 when unset), `N = SLURM_ARRAY_TASK_COUNT`. Without `--shard`, a set
//! `SLURM_ARRAY_TASK_ID` is not taken as a shard: the whole study runs, with a note on
//! standard error.

use crate::error::{CliError, CliResult};
use flexhex::scenario::shard::{MonteCarlo, Partial, Shard, run_shard};
use flexhex_io::output::{to_json, write_json};
use std::path::Path;

/// The partial file of `shard` in an output directory: `partial-K-of-N.json`.
pub fn file_name(shard: Shard) -> String {
    format!("partial-{}-of-{}.json", shard.index(), shard.count())
}

/// The shard `--shard` asks for: `None` without it (noting a Slurm array environment on
/// standard error), `K/N`, or `slurm` (from the environment, see the module doc).
///
/// # Errors
/// [`CliError::Input`] naming the malformed value or the missing/invalid variable.
pub fn requested(spec: Option<&str>) -> CliResult<Option<Shard>> {
    let var = |name: &str| std::env::var(name).ok();
    let Some(spec) = spec else {
        if var("SLURM_ARRAY_TASK_ID").is_some() {
            crate::error::eprint_line(
                "flexhex: note: SLURM_ARRAY_TASK_ID is set but --shard is not: running the whole study (use --shard slurm to run this array task's shard)",
            );
        }
        return Ok(None);
    };
    if spec != "slurm" {
        return spec
            .parse::<Shard>()
            .map(Some)
            .map_err(|e| CliError::input(e.to_string()));
    }
    let num = |name: &str, default: Option<usize>| -> CliResult<usize> {
        match var(name) {
            Some(v) => v.trim().parse::<usize>().map_err(|_| {
                CliError::input(format!(
                    "--shard slurm: {name}={v:?} is not a non-negative integer"
                ))
            }),
            None => default.ok_or_else(|| {
                CliError::input(format!(
                    "--shard slurm: {name} is not set (not inside a Slurm job array?)"
                ))
            }),
        }
    };
    let id = num("SLURM_ARRAY_TASK_ID", None)?;
    let count = num("SLURM_ARRAY_TASK_COUNT", None)?;
    let min = num("SLURM_ARRAY_TASK_MIN", Some(1))?;
    let k = id.checked_sub(min).map(|d| d + 1).ok_or_else(|| {
        CliError::input(format!(
            "--shard slurm: SLURM_ARRAY_TASK_ID={id} is below SLURM_ARRAY_TASK_MIN={min}"
        ))
    })?;
    Shard::new(k, count).map(Some).map_err(|_| {
        CliError::input(format!(
            "--shard slurm: K = SLURM_ARRAY_TASK_ID - SLURM_ARRAY_TASK_MIN + 1 = {k} is not in 1..=SLURM_ARRAY_TASK_COUNT = {count} (the array must be contiguous, step 1)"
        ))
    })
}

/// Run shard `shard` of the study `o` and write `out/partial-K-of-N.json` (printed too with
/// `json`).
///
/// # Errors
/// A bad option ([`CliError::Input`]); a failing step or IO ([`CliError::Runtime`]).
pub fn run_and_write<O: MonteCarlo>(o: &O, shard: Shard, out: &Path, json: bool) -> CliResult<()> {
    // The verb that runs the target: `tolerance` is a verb of its own, the others are
    // `reproduce` targets.
    let verb = if ["tolerance", "calibrate"].contains(&O::TARGET) {
        O::TARGET.to_string()
    } else {
        format!("reproduce {}", O::TARGET)
    };
    let p = run_shard(o, shard, &crate::progress::Bar::new(json)).map_err(|e| {
        use flexhex::scenario::ScenarioError;
        match e {
            ScenarioError::Option { .. } => CliError::input(format!("{verb}: {e}")),
            ScenarioError::Step { .. } => CliError::runtime(format!("{verb}: {e}")),
        }
    })?;
    let path = out.join(file_name(shard));
    write_json(&path, &p)?;
    if json {
        println!("{}", to_json(&p)?);
    } else {
        println!(
            "{} shard {shard}: experiments {}..{} of {}; wrote {} (combine the shards with `flexhex merge`)",
            O::TARGET,
            shard.range(p.total).start + 1,
            shard.range(p.total).end,
            p.total,
            path.display()
        );
    }
    Ok(())
}

/// Parse partial files' text as `O`'s partials.
///
/// # Errors
/// [`CliError::Input`] naming the file that is not a partial of `O::TARGET`.
pub fn parse<O: MonteCarlo>(files: &[(std::path::PathBuf, String)]) -> CliResult<Vec<Partial<O>>> {
    files
        .iter()
        .map(|(path, text)| {
            serde_json::from_str::<Partial<O>>(text).map_err(|e| {
                CliError::input(format!(
                    "merge: {}: not a {} partial: {e}",
                    path.display(),
                    O::TARGET
                ))
            })
        })
        .collect()
}
