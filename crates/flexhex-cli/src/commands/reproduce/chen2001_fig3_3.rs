//! `flexhex reproduce chen2001-fig3.3`: Chen 2001 Sec. 3.4, Figure 3.3, LS (symmetric
//! Procrustes) vs SPDE on the dissertation's 2 x 2 example for `STD{v_a}` = 0 .. 1.9
//! ([`flexhex::scenario::chen2001_fig3_3`]). Writes `chen2001_fig3_3.json` (the library's
//! result) and `chen2001_fig3_3.svg` into `--out` and prints the table and the claim.

//! With `--shard K/N` (or `--shard slurm`) it runs only that shard's experiments and writes
//! `partial-K-of-N.json` instead; `flexhex merge` turns the shards into the outputs above.

use super::Args;
use crate::error::CliResult;
use flexhex::scenario::chen2001_fig3_3::{Options, run as compute};

/// Run the reproduction (or one shard of it).
///
/// # Errors
/// `--experiments` below 2 or a bad `--shard` ([`CliError::Input`](crate::error::CliError::Input));
/// a failing step or IO ([`CliError::Runtime`](crate::error::CliError::Runtime)).
pub fn run(args: &Args) -> CliResult<()> {
    let o = Options {
        seed: args.seed,
        experiments: args.experiments.unwrap_or(1000),
        ..Options::default()
    };
    // Memory estimate per experiment: its estimates and statistics (512 B per level).
    crate::budget::check_memory(
        "--experiments",
        o.experiments as u64,
        512 * o.levels as u64,
        "experiment (all levels)",
    )?;
    if let Some(shard) = crate::present::shard::requested(args.shard.as_deref())? {
        return crate::present::shard::run_and_write(&o, shard, &args.out, args.json);
    }
    let r = compute(&o, &crate::progress::Bar::new(args.json))
        .map_err(super::scenario_error("chen2001-fig3.3"))?;
    flexhex_io::present::chen2001_fig3_3::write_outputs(&args.out, args.json, &r)
}
