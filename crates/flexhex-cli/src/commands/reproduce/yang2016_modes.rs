//! `reproduce yang2016-modes`: linearized modes of the 6-MVS about home vs the FEM body
//! modes of Yang 2016 Fig. 6, and which parameters set them (log-sensitivities
//! `d ln f / d ln p` and two limiting variants), computed by
//! [`flexhex::scenario::yang2016_modes`].

use super::Args;
use crate::error::{CliResult, input_err};
use crate::progress::Bar;
use flexhex::reference::yang2016::FEM_FIG6_HZ;
use flexhex::scenario::yang2016_modes::{Options, run as modes};
use flexhex_io::output::{to_json, write_json};
use flexhex_io::present::mvs::modes_svg;

/// Run the target.
pub fn run(args: &Args) -> CliResult<()> {
    let s = modes(&Options::default(), &Bar::new(true)).map_err(input_err("yang2016-modes"))?;
    let j = flexhex_io::present::targets::yang2016_modes_json(&s);
    let f0 = s.comparison.modes.natural_frequencies_hz;
    write_json(&args.out.join("yang2016_modes.json"), &j)?;
    modes_svg(&args.out.join("yang2016_modes.svg"), &f0)?;
    if args.json {
        println!("{}", to_json(&j)?);
    } else {
        println!("mode  model (Hz)  FEM (Hz)  dev (%)  membranes only  massless legs");
        for k in 0..6 {
            println!(
                "{:>4}  {:>10.3}  {:>8.2}  {:>+7.2}  {:>14.3}  {:>13.3}",
                k + 1,
                f0[k],
                FEM_FIG6_HZ[k],
                s.comparison.deviation_percent[k],
                s.membranes_only_hz[k],
                s.massless_legs_hz[k],
            );
        }
        println!("log-sensitivities d ln f / d ln p (modes 1..6):");
        // In the JSON object's key order, as the JSON shows them.
        if let Some(obj) = j["log_sensitivity_d_ln_f_d_ln_p"].as_object() {
            for (name, v) in obj {
                let cells: Vec<String> = (0..6)
                    .map(|k| format!("{:>7.3}", v[k].as_f64().unwrap_or(0.0)))
                    .collect();
                println!("  {name:<28}{}", cells.join(""));
            }
        }
        println!("wrote {}", args.out.display());
    }
    Ok(())
}
