//! `flexhex reproduce chen2001-fig3.2`: Chen 2001 Sec. 3.4, Figure 3.2, LS (symmetric
//! Procrustes) vs SPDE identifying the uw `Mp` from simulated experiments; the experiment,
//! its noise levels and why: [`flexhex::scenario::chen2001_fig3_2`]. Writes `fig3_2.json`
//! (the library's result) and `fig3_2.svg` into `--out` and prints the table.

//! With `--shard K/N` (or `--shard slurm`) it runs only that shard's experiments and writes
//! `partial-K-of-N.json` instead; `flexhex merge` turns the shards into the outputs above.

use super::Args;
use crate::error::CliResult;
use flexhex::scenario::chen2001_fig3_2::{Options, run as compute};

/// Run the reproduction (or one shard of it).
///
/// # Errors
/// `--experiments` below 2 or a bad `--shard` ([`CliError::Input`](crate::error::CliError::Input));
/// a failing step or IO ([`CliError::Runtime`](crate::error::CliError::Runtime)).
pub fn run(args: &Args) -> CliResult<()> {
    let o = Options {
        seed: args.seed,
        experiments: args.experiments.unwrap_or(100),
        ..Options::default()
    };
    // Memory estimate per experiment: its estimates and statistics (8192 B).
    crate::budget::check_memory("--experiments", o.experiments as u64, 8192, "experiment")?;
    if let Some(shard) = crate::present::shard::requested(args.shard.as_deref())? {
        return crate::present::shard::run_and_write(&o, shard, &args.out, args.json);
    }
    let r = compute(&o, &crate::progress::Bar::new(args.json))
        .map_err(super::scenario_error("chen2001-fig3.2"))?;
    flexhex_io::present::chen2001_fig3_2::write_outputs(&args.out, args.json, &r, o.main_snr_db)
}
