//! `flexhex merge PATH... --out DIR`: combine the `partial-K-of-N.json` files written by
//! `flexhex reproduce TARGET --shard K/N`, `flexhex tolerance --shard K/N` or `flexhex
//! calibrate --experiments N --shard K/N` into the
//! target's outputs (JSON, SVG, CSV), byte for byte those of a single run. A PATH is a partial file or a directory, whose
//! `partial-*.json` files are taken. Missing, duplicate or mismatched shards (another
//! target, seed or options) are input errors (exit 2) naming the shard.

use crate::error::{CliError, CliResult};
use crate::present::shard::parse;
use flexhex::scenario::shard::{MonteCarlo, ShardError, merge};
use flexhex::scenario::{calibrate_sweep, chen2001_fig3_2, chen2001_fig3_3, tolerance};
use std::path::PathBuf;

/// Arguments of `flexhex merge`.
#[derive(clap::Args, Debug, Clone)]
pub struct Args {
    /// Partial files, or directories holding `partial-*.json` files.
    #[arg(required = true)]
    pub paths: Vec<PathBuf>,
    /// Output directory for the target's JSON table and SVG figures.
    #[arg(long, default_value = "flexhex-reproduce")]
    pub out: PathBuf,
    /// Print the JSON table on standard output instead of a readable summary.
    #[arg(long)]
    pub json: bool,
}

fn files(paths: &[PathBuf]) -> CliResult<Vec<(PathBuf, String)>> {
    let mut list = Vec::new();
    for p in paths {
        if p.is_dir() {
            let rd = std::fs::read_dir(p)
                .map_err(|e| CliError::input(format!("merge: {}: {e}", p.display())))?;
            let mut found: Vec<PathBuf> = rd
                .filter_map(|e| e.ok().map(|e| e.path()))
                .filter(|f| {
                    f.file_name()
                        .and_then(|n| n.to_str())
                        .is_some_and(|n| n.starts_with("partial-") && n.ends_with(".json"))
                })
                .collect();
            if found.is_empty() {
                return Err(CliError::input(format!(
                    "merge: {}: no partial-*.json files",
                    p.display()
                )));
            }
            found.sort();
            list.extend(found);
        } else {
            list.push(p.clone());
        }
    }
    list.into_iter()
        .map(|f| {
            std::fs::read_to_string(&f)
                .map(|t| (f.clone(), t))
                .map_err(|e| CliError::input(format!("merge: {}: {e}", f.display())))
        })
        .collect()
}

fn merged<O: MonteCarlo>(files: &[(PathBuf, String)]) -> CliResult<(O, O::Outcome)> {
    let partials = parse::<O>(files)?;
    let options = partials
        .first()
        .map(|p| p.options.clone())
        .ok_or_else(|| CliError::input("merge: no shards given"))?;
    let outcome = merge(partials).map_err(|e| match e {
        ShardError::Scenario(flexhex::scenario::ScenarioError::Step { .. }) => {
            CliError::runtime(e.to_string())
        }
        _ => CliError::input(e.to_string()),
    })?;
    Ok((options, outcome))
}

/// Run `flexhex merge`.
///
/// # Errors
/// Unreadable, malformed, missing, duplicate or mismatched partials
/// ([`CliError::Input`]); a failing statistic or IO ([`CliError::Runtime`]).
pub fn run(args: Args) -> CliResult<()> {
    let files = files(&args.paths)?;
    let mut target: Option<(String, &PathBuf)> = None;
    for (path, text) in &files {
        #[derive(serde::Deserialize)]
        struct Head {
            target: String,
        }
        let head: Head = serde_json::from_str(text).map_err(|e| {
            CliError::input(format!(
                "merge: {}: not a partial file (reproduce --shard K/N): {e}",
                path.display()
            ))
        })?;
        match &target {
            None => target = Some((head.target, path)),
            Some((t, first)) if *t != head.target => {
                return Err(CliError::input(format!(
                    "merge: {}: target {:?} differs from {}'s {:?}",
                    path.display(),
                    head.target,
                    first.display(),
                    t
                )));
            }
            Some(_) => {}
        }
    }
    let Some((target, _)) = target else {
        return Err(CliError::input("merge: no shards given"));
    };
    match target.as_str() {
        <chen2001_fig3_3::Options as MonteCarlo>::TARGET => {
            let (_, r) = merged::<chen2001_fig3_3::Options>(&files)?;
            flexhex_io::present::chen2001_fig3_3::write_outputs(&args.out, args.json, &r)
        }
        <chen2001_fig3_2::Options as MonteCarlo>::TARGET => {
            let (o, r) = merged::<chen2001_fig3_2::Options>(&files)?;
            flexhex_io::present::chen2001_fig3_2::write_outputs(
                &args.out,
                args.json,
                &r,
                o.main_snr_db,
            )
        }
        <tolerance::Options as MonteCarlo>::TARGET => {
            let (_, r) = merged::<tolerance::Options>(&files)?;
            flexhex_io::present::tolerance::write_outputs(&args.out, args.json, &r)
        }
        <calibrate_sweep::Options as MonteCarlo>::TARGET => {
            let (_, r) = merged::<calibrate_sweep::Options>(&files)?;
            flexhex_io::present::calibrate_sweep::write_outputs(&args.out, args.json, &r)
        }
        other => Err(CliError::input(format!(
            "merge: target {other:?} has no shards; known: chen2001-fig3.2, chen2001-fig3.3, tolerance, calibrate"
        ))),
    }
}
