//! Outputs of `flexhex tolerance` (and of `flexhex merge` of its shards): the library's
//! [`flexhex::scenario::tolerance::Outcome`] as `tolerance.json`, the per-output
//! statistics as `tolerance.csv`, the sensitivity matrix as `tolerance_sensitivity.csv` and
//! percentile bars as `tolerance.svg`, all in `--out`; a readable table on standard output.

use crate::error::Result;
use crate::output::{to_json, write_atomic, write_json};
use crate::plot::{Panel, Series, Style, write_svg};
use flexhex::scenario::tolerance::Outcome;
use std::path::Path;

/// The JSON document: the target's name, then the library's result.
#[derive(serde::Serialize)]
struct Table<'a> {
    target: &'static str,
    #[serde(flatten)]
    outcome: &'a Outcome,
}

fn num(v: f64) -> String {
    format!("{v:e}")
}

fn opt(v: Option<f64>) -> String {
    v.map(num).unwrap_or_default()
}

/// `tolerance.csv`: one row per output, `output,unit,nominal,p5,p50,p95,mean,std,
/// first_order_std` (an empty cell where undefined).
pub fn stats_csv(r: &Outcome) -> String {
    let mut s = String::from("output,unit,nominal,p5,p50,p95,mean,std,first_order_std\n");
    for o in &r.outputs {
        s.push_str(&format!(
            "{},{},{},{},{},{},{},{},{}\n",
            o.name,
            o.unit,
            num(o.nominal),
            num(o.percentiles[0]),
            num(o.percentiles[1]),
            num(o.percentiles[2]),
            num(o.mean),
            num(o.std),
            opt(o.first_order_std)
        ));
    }
    s
}

/// `tolerance_sensitivity.csv`: one row per output, one column per parameter (header: the
/// parameter names), entries `d(output)/d(parameter)` in output unit per parameter unit (m
/// or relative).
pub fn sensitivity_csv(r: &Outcome) -> String {
    let mut s = String::from("output");
    for p in &r.parameters {
        s.push(',');
        s.push_str(&p.name);
    }
    s.push('\n');
    for (o, row) in r.outputs.iter().zip(&r.sensitivities) {
        s.push_str(&o.name);
        for v in row {
            s.push(',');
            s.push_str(&opt(*v));
        }
        s.push('\n');
    }
    s
}

/// Percentile bars: 5 % and 95 % dashed, median solid, nominal as markers, against the
/// output's index within its group (modes; separations; Cartesian stiffness over nominal).
fn panels(r: &Outcome) -> Vec<Panel> {
    let group = |prefix: &str| -> Vec<usize> {
        r.outputs
            .iter()
            .enumerate()
            .filter(|(_, o)| o.name.starts_with(prefix))
            .map(|(k, _)| k)
            .collect()
    };
    let bars = |title: &str, x_label: &str, y_label: &str, idx: &[usize], relative: bool| {
        let x: Vec<f64> = (1..=idx.len()).map(|i| i as f64).collect();
        let scale = |k: usize| {
            if relative && r.outputs[k].nominal != 0.0 {
                r.outputs[k].nominal
            } else {
                1.0
            }
        };
        let pick = |f: &dyn Fn(usize) -> f64| idx.iter().map(|&k| f(k) / scale(k)).collect();
        Panel {
            title: title.into(),
            x_label: x_label.into(),
            y_label: y_label.into(),
            log_x: false,
            log_y: false,
            bands: Vec::new(),
            series: vec![
                Series {
                    label: "5 %".into(),
                    x: x.clone(),
                    y: pick(&|k| r.outputs[k].percentiles[0]),
                    style: Style::Dashed,
                },
                Series::line("median", x.clone(), pick(&|k| r.outputs[k].percentiles[1])),
                Series {
                    label: "95 %".into(),
                    x: x.clone(),
                    y: pick(&|k| r.outputs[k].percentiles[2]),
                    style: Style::Dashed,
                },
                Series {
                    label: "nominal".into(),
                    x,
                    y: pick(&|k| r.outputs[k].nominal),
                    style: Style::Markers,
                },
            ],
        }
    };
    let mut p = vec![bars(
        "natural frequencies",
        "mode",
        "Hz",
        &group("mode"),
        false,
    )];
    let sep = group("separation_db.");
    if !sep.is_empty() {
        p.push(bars(
            &format!("worst-channel separation: {}", r.decouplers.join(", ")),
            "decoupler",
            "dB",
            &sep,
            false,
        ));
    }
    p.push(bars(
        "Cartesian stiffness diagonal / nominal (rx, ry, rz, x, y, z)",
        "axis",
        "relative",
        &group("stiffness_"),
        true,
    ));
    p
}

/// Write `tolerance.json`, `tolerance.csv`, `tolerance_sensitivity.csv` and `tolerance.svg`
/// into `out` and print the JSON (`json`) or the readable table.
///
/// # Errors
/// A non-finite result ([`Error::Input`](crate::error::Error::Input)); IO
/// ([`Error::Runtime`](crate::error::Error::Runtime)).
pub fn write_outputs(out: &Path, json: bool, r: &Outcome) -> Result<()> {
    let table = Table {
        target: "tolerance",
        outcome: r,
    };
    let text = to_json(&table)?;
    std::fs::create_dir_all(out)
        .map_err(|e| crate::error::Error::runtime(format!("--out {}: {e}", out.display())))?;
    write_json(&out.join("tolerance.json"), &table)?;
    write_atomic(&out.join("tolerance.csv"), stats_csv(r).as_bytes())?;
    write_atomic(
        &out.join("tolerance_sensitivity.csv"),
        sensitivity_csv(r).as_bytes(),
    )?;
    write_svg(&out.join("tolerance.svg"), &panels(r), 800, 260)?;
    if json {
        println!("{text}");
        return Ok(());
    }
    println!(
        "tolerance study of {}: {} experiments (seed {}, {} failed), {} problem, band {:.4}-{:.4} Hz",
        r.hexapod,
        r.experiments,
        r.seed,
        r.failures,
        match r.problem {
            flexhex::scenario::tolerance::ProblemKind::Quiet => "quiet",
            flexhex::scenario::tolerance::ProblemKind::Dirty => "dirty",
        },
        r.band_hz[0],
        r.band_hz[1]
    );
    for s in &r.skipped_decouplers {
        println!("skipped decoupler {}: {}", s.decoupler, s.reason);
    }
    println!(
        "{:<36} {:>8} {:>12} {:>12} {:>12} {:>12} {:>11} {:>11}",
        "output", "unit", "nominal", "p5", "p50", "p95", "std", "1st-order"
    );
    for o in &r.outputs {
        println!(
            "{:<36} {:>8} {:>12.5e} {:>12.5e} {:>12.5e} {:>12.5e} {:>11.3e} {:>11}",
            o.name,
            o.unit,
            o.nominal,
            o.percentiles[0],
            o.percentiles[1],
            o.percentiles[2],
            o.std,
            o.first_order_std
                .map(|v| format!("{v:.3e}"))
                .unwrap_or_else(|| "-".into())
        );
    }
    println!(
        "wrote tolerance.json, tolerance.csv, tolerance_sensitivity.csv, tolerance.svg in {}",
        out.display()
    );
    Ok(())
}
