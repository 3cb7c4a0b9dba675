//! `reproduce yang2016-gains`: the gain cases of Yang 2016 Sec. 6.3 (Figs. 10-11),
//! computed by [`flexhex::scenario::yang2016_gains`] (whose doc gives the default reading
//! and the alternatives): K_i = K_P = diag(k) for k = -10, 100, 6672 (Lambda = diag(20),
//! K_r = diag(15)), Table 3 trajectory, 100 kHz controller, 0.5 s, on the full nonlinear
//! plant; every case with the prediction of the loop linearized about home.

use super::Args;
use crate::error::{CliResult, input_err};
use crate::progress::Bar;
use flexhex::scenario::yang2016_gains::{Options, run as gains};
use flexhex_io::output::{to_json, write_json};
use flexhex_io::plot::{Panel, Series, write_svg};
use serde_json::Value;

fn fmt_opt(v: &Value, digits: usize) -> String {
    v.as_f64()
        .map(|t| format!("{t:.digits$}"))
        .unwrap_or("-".into())
}

/// Run the target.
pub fn run(args: &Args) -> CliResult<()> {
    let o = Options::default();
    let s = gains(&o, &Bar::new(false)).map_err(input_err("yang2016-gains"))?;
    let j = flexhex_io::present::targets::yang2016_gains_json(&o, &s);
    write_json(&args.out.join("yang2016_gains.json"), &j)?;
    let mut panels = Vec::new();
    for (title, tr) in [
        (
            "Fig. 10: k = -10 (default reading): angular acceleration about x",
            &s.fig10,
        ),
        (
            "Fig. 11: k = 100 (default reading): angular acceleration about z",
            &s.fig11,
        ),
    ] {
        if let Some(tr) = tr {
            panels.push(Panel {
                title: title.into(),
                x_label: "t (s)".into(),
                y_label: "rad/s^2".into(),
                series: vec![
                    Series::line("target", tr.t.clone(), tr.desired.clone()),
                    Series::line("6-MVS", tr.t.clone(), tr.achieved.clone()),
                ],
                ..Panel::default()
            });
        }
    }
    write_svg(&args.out.join("yang2016_gains.svg"), &panels, 900, 300)?;
    if args.json {
        println!("{}", to_json(&j)?);
    } else {
        println!(
            "default scaling        offset      k  robust               pred.stable  pred.worst (%)  stable  diverged (s)  |err|>peak (s)  worst Table-4 (%)"
        );
        for c in j["cases"].as_array().cloned().unwrap_or_default() {
            println!(
                "{:>7} {:<13}  {:>+6.2} {:>6}  {:<19}  {:>11}  {:>14}  {:>6}  {:>12}  {:>14}  {:>17}",
                if c["default_reading"] == true {
                    "*"
                } else {
                    ""
                },
                c["scaling"].as_str().unwrap_or(""),
                c["offset"].as_f64().unwrap_or(0.0),
                c["k"].as_f64().unwrap_or(0.0),
                c["robust"].as_str().unwrap_or(""),
                c["predicted_stable"].as_bool().unwrap_or(false),
                fmt_opt(&c["predicted_worst_percent"], 4),
                c["stable"].as_bool().unwrap_or(false),
                fmt_opt(&c["diverged_at_s"], 4),
                fmt_opt(&c["first_error_exceeds_peak_at_s"], 4),
                fmt_opt(&c["worst_table4_percent"], 4),
            );
        }
        println!("wrote {}", args.out.display());
    }
    Ok(())
}
