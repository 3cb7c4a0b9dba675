//! `flexhex reproduce chen2002-decoupling`: the UW experiment of Chen & McInroy Figs. 2-4 /
//! Chen 2001 Figs. 2.1-2.3 ([`flexhex::scenario::chen2002_decoupling`]). The same run as
//! `flexhex calibrate` with no arguments; writes `chen2002.json`, the three Bode/coherence
//! SVGs and `report.html` into `--out`.

use super::Args;
use crate::error::{CliError, CliResult};
use flexhex::scenario::NoProgress;
use flexhex::scenario::chen2002_decoupling::{Options, PAPER_CLAIMS, run as reproduce};
use flexhex_io::calibrate_report::write_report;
use flexhex_io::output::{to_json, write_json};

/// Run the reproduction.
///
/// # Errors
/// A failing pipeline step ([`CliError::Input`]) or IO ([`CliError::Runtime`]).
pub fn run(args: &Args) -> CliResult<()> {
    let cal = reproduce(&Options { seed: args.seed }, &NoProgress)
        .map_err(|e| CliError::input(format!("chen2002-decoupling: {e}")))?
        .calibration;
    let mut s = write_report(&args.out, &cal, "reproduce chen2002-decoupling")?;
    s["paper"] = PAPER_CLAIMS
        .iter()
        .map(|c| (c.decoupler.to_string(), serde_json::Value::from(c.claim)))
        .collect::<serde_json::Map<_, _>>()
        .into();
    write_json(&args.out.join("chen2002.json"), &s)?;
    if args.json {
        println!("{}", to_json(&s)?);
    } else {
        for v in &cal.validations {
            println!(
                "{:<24} channel-5 separation {:>6.1} dB   RGA number {:.3e}",
                v.name, v.separation_db, v.rga_number
            );
        }
        println!("written to {}", args.out.display());
    }
    Ok(())
}
