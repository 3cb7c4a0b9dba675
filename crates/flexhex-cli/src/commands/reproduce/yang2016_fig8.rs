//! `reproduce yang2016-fig8`: the co-simulation of Yang 2016 Sec. 5 (Figs. 7-8): inverse
//! dynamics forces every 1 ms along the 2 Hz + 5 Hz test trajectory, fed (linearly
//! interpolated) to the RK4 forward dynamics at 10 kHz; simulated vs desired accelerations.

use super::Args;
use crate::commands::mvs::{fig8, fig8_svg};
use crate::error::{CliError, CliResult};
use crate::output::{to_json, write_json};
use flexhex::mvs::{AXIS_LABELS, Mechanism, MvsParams};

/// Run the target.
pub fn run(args: &Args) -> CliResult<()> {
    let m =
        Mechanism::new(&MvsParams::yang2016()).map_err(|e| CliError::input(format!("mvs: {e}")))?;
    let (mut j, c, wall) = fig8(&m)?;
    j["real_time_factor_rk4_10khz_with_inverse_dynamics"] = serde_json::json!(1.0 / wall);
    write_json(&args.out.join("yang2016_fig8.json"), &j)?;
    fig8_svg(&args.out.join("yang2016_fig8.svg"), &c)?;
    if args.json {
        println!("{}", to_json(&j)?);
    } else {
        println!("Fig. 8 co-simulation: max |simulated - desired| / peak over 1 s");
        let rel = c.relative_error();
        for (k, l) in AXIS_LABELS.iter().enumerate() {
            println!("  {l:>4}: {:.4} %", 100.0 * rel[k]);
        }
        println!("wrote {}", args.out.display());
    }
    Ok(())
}
