//! `flexhex reproduce chen2001-sec5-3`: the fast steering mirror of Chen 2001 Sec. 5.3, the
//! Jacobians (5.74), (5.76) and mappings (5.75), (5.77)-(5.79), each beside the printed
//! matrix ([`flexhex::scenario::chen2001_sec5_3`]). Writes `chen2001-sec5-3.json` (the
//! library's comparisons) into `--out` and prints the largest differences.

use super::Args;
use crate::error::CliResult;
use flexhex::scenario::NoProgress;
use flexhex::scenario::chen2001_sec5_3::{Options, run as compute};
use flexhex_io::output;

/// Run the target.
///
/// # Errors
/// A failing kinematics or mapping, or IO ([`CliError::Runtime`](crate::error::CliError::Runtime)).
pub fn run(args: &Args) -> CliResult<()> {
    let r = compute(&Options::default(), &NoProgress)
        .map_err(super::scenario_error("chen2001-sec5-3"))?;
    let path = args.out.join("chen2001-sec5-3.json");
    let doc = flexhex_io::present::targets::chen2001_sec5_3_doc(&r);
    output::write_json(&path, &doc)?;
    if args.json {
        println!("{}", output::to_json(&doc)?);
    } else {
        println!("{:<8} {:<52} {:>14}", "eq", "what", "max |error|");
        for c in &r.rows {
            println!(
                "{:<8} {:<52} {:>14.3e}",
                c.equation, c.what, c.max_abs_error
            );
        }
        println!("written {}", path.display());
    }
    Ok(())
}
