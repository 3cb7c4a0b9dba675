//! `reproduce yang2016-gains`: the gain cases of Yang 2016 Sec. 6.3 (Figs. 10-11):
//! K_i = K_P = diag(k) for k = -10, 100, 6672 (Lambda = diag(20), K_r = diag(15)), each with
//! the robust term off (K_r = 0), as the boundary-layer saturation, and as the printed
//! K_r sgn(r); controller model offset by +25 % and by -25 % (the paper does not say which
//! way). Table 3 trajectory, 100 kHz controller, 0.5 s.

use super::Args;
use crate::commands::mvs::{TrackOptions, table4_json, track_table3};
use crate::error::CliResult;
use crate::output::{to_json, write_json};
use crate::plot::{Panel, Series, write_svg};
use flexhex::mvs::MvsParams;
use serde_json::json;

/// Run the target.
pub fn run(args: &Args) -> CliResult<()> {
    let p = MvsParams::yang2016();
    let mut cases = Vec::new();
    let mut fig10 = None;
    let mut fig11 = None;
    let bar = indicatif::ProgressBar::new(18);
    for offset in [0.25, -0.25] {
        for gain in [-10.0, 100.0, 6672.0] {
            for robust in ["none", "boundary-layer", "sign"] {
                let o = TrackOptions {
                    gain,
                    robust: robust.into(),
                    offset,
                    duration: 0.5,
                    ..TrackOptions::default()
                };
                let r = track_table3(&p, &o)?;
                let t4 = table4_json(&r);
                cases.push(json!({
                    "offset": offset, "k": gain, "robust": robust,
                    "stable": r.run.diverged_at.is_none(),
                    "diverged_at_s": r.run.diverged_at,
                    "worst_table4_percent": t4.get("worst_percent"),
                    "difference_percent": t4.get("difference_percent"),
                    "time_domain_relative_error": t4.get("time_domain_relative_error"),
                    "max_uncertainty_e_eor": t4.get("max_uncertainty_e_eor"),
                }));
                let series = |a: usize| {
                    let stride = 20;
                    let t: Vec<f64> = r.run.time.iter().step_by(stride).copied().collect();
                    let (d, ac) = r.run.axis(a, 0);
                    (
                        t,
                        d.into_iter().step_by(stride).collect::<Vec<_>>(),
                        ac.into_iter().step_by(stride).collect::<Vec<_>>(),
                    )
                };
                if robust == "none" && gain == -10.0 && offset > 0.0 {
                    fig10 = Some(series(3));
                }
                if robust == "none" && gain == 100.0 && offset < 0.0 {
                    fig11 = Some(series(5));
                }
                bar.inc(1);
            }
        }
    }
    bar.finish_and_clear();
    let j = json!({
        "trajectory": "Table 3, all six axes",
        "sample_rate_hz": 100_000.0,
        "duration_s": 0.5,
        "note": "robust = none means K_r = 0 (the PI part of eq. 72 alone)",
        "cases": cases,
    });
    write_json(&args.out.join("yang2016_gains.json"), &j)?;
    let mut panels = Vec::new();
    for (title, s) in [
        (
            "Fig. 10: k = -10, K_r = 0, +25 % model: angular acceleration about x",
            fig10,
        ),
        (
            "Fig. 11: k = 100, K_r = 0, -25 % model: angular acceleration about z",
            fig11,
        ),
    ] {
        if let Some((t, d, a)) = s {
            panels.push(Panel {
                title: title.into(),
                x_label: "t (s)".into(),
                y_label: "rad/s^2".into(),
                series: vec![
                    Series::line("target", t.clone(), d),
                    Series::line("6-MVS", t, a),
                ],
                ..Panel::default()
            });
        }
    }
    write_svg(&args.out.join("yang2016_gains.svg"), &panels, 900, 300)?;
    if args.json {
        println!("{}", to_json(&j)?);
    } else {
        println!("offset      k  robust          stable  diverged (s)  worst Table-4 (%)");
        for c in j["cases"].as_array().cloned().unwrap_or_default() {
            println!(
                "{:>+6.2} {:>6}  {:<14}  {:>6}  {:>12}  {:>17}",
                c["offset"].as_f64().unwrap_or(0.0),
                c["k"].as_f64().unwrap_or(0.0),
                c["robust"].as_str().unwrap_or(""),
                c["stable"].as_bool().unwrap_or(false),
                c["diverged_at_s"]
                    .as_f64()
                    .map(|t| format!("{t:.4}"))
                    .unwrap_or("-".into()),
                c["worst_table4_percent"]
                    .as_f64()
                    .map(|t| format!("{t:.4}"))
                    .unwrap_or("-".into()),
            );
        }
        println!("wrote {}", args.out.display());
    }
    Ok(())
}
