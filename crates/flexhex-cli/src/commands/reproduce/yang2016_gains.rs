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
use flexhex_io::present::mvs::{robust_term_text, scaling_name, table4_json};
use serde_json::{Value, json};

fn fmt_opt(v: &Value, digits: usize) -> String {
    v.as_f64()
        .map(|t| format!("{t:.digits$}"))
        .unwrap_or("-".into())
}

/// Run the target.
pub fn run(args: &Args) -> CliResult<()> {
    let o = Options::default();
    let s = gains(&o, &Bar::new(false)).map_err(input_err("yang2016-gains"))?;
    let mut cases = Vec::new();
    for c in &s.cases {
        let t4 = table4_json(&c.options, &c.outcome);
        let lin = t4.get("linearized");
        let departs = c.outcome.error_exceeds_peak_at_s.to_vec();
        let first_departure = departs.iter().flatten().copied().reduce(f64::min);
        cases.push(json!({
            "default_reading": c.default_reading,
            "scaling": scaling_name(c.options.gain_scaling), "offset": c.options.offset,
            "k": c.options.gain, "robust": c.variant.name,
            "robust_term": robust_term_text(&c.options, &c.outcome.robust),
            "predicted_stable": lin.and_then(|l| l.get("sampled_stable")),
            "predicted_growth_rate_per_s": lin.and_then(|l| l.get("sampled_growth_rate_per_s")),
            "predicted_worst_percent": lin.and_then(|l| l.get("predicted_worst_percent")),
            "predicted_difference_percent": lin.and_then(|l| l.get("predicted_difference_percent")),
            "stable": c.outcome.diverged_at_s.is_none(),
            "diverged_at_s": c.outcome.diverged_at_s,
            "error_exceeds_peak_at_s": departs,
            "first_error_exceeds_peak_at_s": first_departure,
            "worst_table4_percent": t4.get("worst_percent"),
            "difference_percent": t4.get("difference_percent"),
            "time_domain_relative_error": t4.get("time_domain_relative_error"),
            "max_uncertainty_e_eor": t4.get("max_uncertainty_e_eor"),
        }));
    }
    let j = json!({
        "trajectory": "Table 3, all six axes",
        "sample_rate_hz": o.sample_rate_hz,
        "duration_s": o.duration_s,
        "default_reading": {
            "gain_scaling": "model-inertia: F_q = F_m + M^ (K_P r + K_i int r) + tau_r (K_P 1/s, K_i 1/s^2)",
            "robust_term": "K_r sat(r/phi), K_r = 15, phi_i = K_r / (Lambda M^_ii) (balance condition)",
            "model_offset": 0.25,
            "why": "the only reading under which k = -10 diverges, k = 100 is stable with a large error and k = 6672 tracks within 1 %; eq. (72) as printed (absolute gains) makes k = 100 unstable with the +25 % model (K_P Lambda + K_i = 2100 N/m < 0.25 K of the membranes) and leaves 19 % errors at k = 6672; K_r sgn(r) with K_r = 15 chatters at the sample rate (time-domain errors ~1e4 %, invisible in the Table 4 bins); a 5 kHz boundary layer dominates K_P and makes every k track",
            "documented_in": "flexhex::mvs::control (module doc, Gain units); flexhex::mvs::linearized",
        },
        "note": "robust = none means K_r = 0 (the PI part of eq. 72 alone); predicted_* come from the sampled loop linearized about home (flexhex::mvs::linearized), which leaves out K_r sgn(r)",
        "cases": cases,
    });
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
