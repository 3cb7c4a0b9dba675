//! `flexhex reproduce chen2002-decoupling`: the UW experiment of Chen & McInroy Figs. 2-4 /
//! Chen 2001 Figs. 2.1-2.3 (J^T decoupling, V^T from the design Mp, V^T from the SPDE
//! estimate), on the nonlinear plant with the counterweight removed. The same run as
//! `flexhex calibrate` with no arguments; writes `chen2002.json`, the three Bode/coherence
//! SVGs and `report.html` into `--out`.

use super::Args;
use crate::error::{CliError, CliResult};
use crate::output::{to_json, write_json};
use flexhex::calibrate::{Scenario, simulate_and_calibrate};

/// Run the reproduction.
///
/// # Errors
/// A failing pipeline step ([`CliError::Input`]) or IO ([`CliError::Runtime`]).
pub fn run(args: &Args) -> CliResult<()> {
    let sc = Scenario::chen2002(args.seed);
    let cal = simulate_and_calibrate(&sc, &mut |_, _| {})
        .map_err(|e| CliError::input(format!("chen2002-decoupling: {e}")))?;
    let mut s =
        crate::commands::calibrate::write_report(&args.out, &cal, "reproduce chen2002-decoupling")?;
    s["paper"] = serde_json::json!({
        "jacobian_transpose": "channels indistinguishable (Fig. 2 / 2.1)",
        "design_similarity": "channel 5 about 10 dB stronger over 30-100 Hz (Fig. 3 / 2.2)",
        "identified_similarity": "channel 5 about 20 dB stronger (Fig. 4 / 2.3)",
    });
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
