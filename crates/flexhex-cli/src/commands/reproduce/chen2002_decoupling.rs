//! `flexhex reproduce chen2002-decoupling`: the UW experiment of Chen & McInroy Figs. 2-4 /
//! Chen 2001 Figs. 2.1-2.3 ([`flexhex::scenario::chen2002_decoupling`]). The same run as
//! `flexhex calibrate` with no arguments; writes `chen2002.json`, the three Bode/coherence
//! SVGs and `report.html` into `--out`.

use super::Args;
use crate::error::{CliError, CliResult};
use flexhex::scenario::NoProgress;
use flexhex::scenario::chen2002_decoupling::{Options, run as reproduce};
use flexhex_io::calibrate_report::{ReportContext, experiment_rows, write_report_with};
use flexhex_io::output::{to_json, write_json};
use flexhex_io::present::targets::{CHEN2002_SOURCE, chen2002_json};

/// Run the reproduction.
///
/// # Errors
/// A failing pipeline step ([`CliError::Input`]) or IO ([`CliError::Runtime`]).
pub fn run(args: &Args) -> CliResult<()> {
    let cal = reproduce(&Options { seed: args.seed }, &NoProgress)
        .map_err(|e| CliError::input(format!("chen2002-decoupling: {e}")))?
        .calibration;
    let sc = flexhex::scenario::calibrate::Options::chen2002(args.seed);
    let ctx = ReportContext {
        experiment: experiment_rows(&sc),
        hexapod: Some(sc.design.clone()),
    };
    let s = chen2002_json(write_report_with(&args.out, &cal, CHEN2002_SOURCE, &ctx)?);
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
