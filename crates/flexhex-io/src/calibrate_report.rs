//! The calibration report shared by `flexhex calibrate` and `flexhex reproduce
//! chen2002-decoupling`: `summary.json` (and the same as `summary.mat`), one Bode/coherence
//! SVG per decoupler and `report.html`, from a [`Calibration`] of the library.

use crate::error::{Error, Result};
use crate::output::{rows, write_atomic, write_json};
use crate::plot::{Panel, Series, Style, write_svg};
use crate::report::{Block, render};
use flexhex::scenario::calibrate::{Calibration, Validation};
use serde_json::json;
use std::path::Path;

/// The summary written to `summary.json`.
pub fn summary(cal: &Calibration, source: &str) -> serde_json::Value {
    let by = |f: &dyn Fn(&Validation) -> f64| {
        let mut m = serde_json::Map::new();
        for v in &cal.validations {
            m.insert(v.name.to_string(), json!(f(v)));
        }
        serde_json::Value::Object(m)
    };
    // Unknown clip counts (a measured record, whose validations are no experiments) are
    // reported as "unknown", never 0.
    let known = cal.saturation.is_some();
    let saturation = cal.saturation.unwrap_or_default();
    let saturation_count: serde_json::Value = if known {
        json!(
            saturation.total()
                + cal
                    .validations
                    .iter()
                    .map(|v| v.saturation.map_or(0, |s| s.total()))
                    .sum::<usize>()
        )
    } else {
        json!("unknown")
    };
    let reliable = |v: &Validation| {
        v.coherence_band_mean
            .iter()
            .map(|&c| c >= flexhex::data::quality::COHERENCE_LIMIT)
            .collect::<Vec<_>>()
    };
    json!({
        "source": source,
        "channel": cal.channel + 1,
        "band_hz": [cal.band_hz.0, cal.band_hz.1],
        "separation_db": by(&|v| v.separation_db),
        "separation_all_channels_db": cal.validations.iter().map(|v| (v.name, v.separation_all_db.clone())).collect::<std::collections::BTreeMap<_, _>>(),
        "separation_db_by_channel": cal.validations.iter().map(|v| (v.name, v.separation_all_db.clone())).collect::<std::collections::BTreeMap<_, _>>(),
        "band": [cal.band_hz.0, cal.band_hz.1],
        "channels": cal.channels.iter().map(|c| c + 1).collect::<Vec<_>>(),
        "worst_reported_separation_db": by(&|v| cal.worst_reported_db(v)),
        "design_modes_hz": cal.design_modes_hz.to_vec(),
        "rga_number": by(&|v| v.rga_number),
        "mp_relative_error": cal.mp_relative_error,
        "design_mp_relative_error": cal.design_relative_error,
        "saturation_count": saturation_count,
        "stroke_saturation_identification": if known { json!(saturation.stroke) } else { json!("unknown") },
        "max_abs_extension_m": if known { json!(saturation.max_abs_extension_m) } else { json!("unknown") },
        "coherence_band_mean_by_channel": cal.validations.iter().map(|v| (v.name, v.coherence_band_mean.clone())).collect::<std::collections::BTreeMap<_, _>>(),
        "separation_reliable_by_channel": cal.validations.iter().map(|v| (v.name, reliable(v))).collect::<std::collections::BTreeMap<_, _>>(),
        "warnings": cal.warnings.iter().map(ToString::to_string).collect::<Vec<_>>(),
        "welch_nperseg": cal.welch_nperseg,
        "welch_averages": cal.welch_averages,
        "data_quality": cal.quality.as_ref().map(|q| q.channels.iter().map(|c| json!({
            "channel": c.channel,
            "min": c.min,
            "max": c.max,
            "clipped": c.clipped,
            "clip_fraction": c.clip_fraction,
            "dead": c.dead,
            "snr_db_lower_bound": c.snr_db,
        })).collect::<Vec<_>>()),
        "samples": cal.samples,
        "mp_identified": rows(&nalgebra::DMatrix::from_fn(6, 6, |i, j| cal.spde.x[(i, j)])),
        "mp_standard_error": cal.mp_standard_error.as_ref().map(|e| rows(&e.se)),
        "mp_standard_error_segments": cal.mp_standard_error.as_ref().map(|e| e.segments),
        "mp_design": rows(&cal.mp_design),
        "mp_true": cal.mp_true.as_ref().map(rows),
        "spde_condition_a": cal.spde.diagnostics.condition_a,
        "spde_condition_b": cal.spde.diagnostics.condition_b,
        "coriolis_energy_ratio": cal.coriolis.map(|c| c.coriolis_total),
        "decouplers": cal.validations.iter().map(|v| json!({
            "name": v.name,
            "input_transform": rows(&v.input_transform),
            "output_transform": rows(&v.output_transform),
        })).collect::<Vec<_>>(),
    })
}

/// The figure title of a decoupler.
pub fn title(name: &str) -> &'static str {
    match name {
        "jacobian_transpose" => "(a) J^T decoupling (design J)",
        "design_similarity" => "(b) V^T from the design Mp",
        _ => "(c) V^T from the identified Mp (SPDE)",
    }
}

/// The frequency axis of the figures: up to the Nyquist frequency or 4 x the highest design
/// mode (and 1.5 x the band's top), whichever is lower; from 1 Hz.
fn axis_hz(cal: &Calibration, f: &[f64]) -> (f64, f64) {
    let nyquist = f.last().copied().unwrap_or(0.0);
    let top = (4.0 * cal.design_modes_hz[5]).max(1.5 * cal.band_hz.1);
    (1.0, top.min(nyquist))
}

/// Write the Bode magnitude + coherence figure of column `channel` of a validation.
fn figure(
    path: &Path,
    v: &Validation,
    channel: usize,
    band: (f64, f64),
    axis: (f64, f64),
) -> Result<()> {
    let f = &v.frf.freq_hz;
    let keep: Vec<usize> = (0..f.len())
        .filter(|&k| f[k] > 0.0 && f[k] >= axis.0 && f[k] <= axis.1)
        .collect();
    let x: Vec<f64> = keep.iter().map(|&k| f[k]).collect();
    let mut mags = Vec::new();
    let mut cohs = Vec::new();
    for out in 0..6 {
        let db = v.frf.magnitude_db(out, channel);
        let coh = v.frf.ordinary_coherence(out, channel);
        let style = if out == channel {
            Style::Markers
        } else {
            Style::Line
        };
        let label = if out == channel {
            format!("y{} (channel)", out + 1)
        } else {
            format!("y{}", out + 1)
        };
        mags.push(Series {
            label: label.clone(),
            x: x.clone(),
            y: keep.iter().map(|&k| db[k]).collect(),
            style,
        });
        cohs.push(Series {
            label,
            x: x.clone(),
            y: keep.iter().map(|&k| coh[k]).collect(),
            style,
        });
    }
    let panels = [
        Panel {
            title: format!(
                "{}: u{} to y, separation {:.1} dB over {}-{} Hz",
                title(v.name),
                channel + 1,
                v.separation_db,
                band.0,
                band.1
            ),
            x_label: "frequency (Hz)".into(),
            y_label: "magnitude (dB)".into(),
            log_x: true,
            log_y: false,
            series: mags,
        },
        Panel {
            title: "coherence".into(),
            x_label: "frequency (Hz)".into(),
            y_label: "coherence".into(),
            log_x: true,
            log_y: false,
            series: cohs,
        },
    ];
    write_svg(path, &panels, 900, 380)
}

/// Write the report directory: summary.json, one SVG per decoupler, report.html.
///
/// # Errors
/// IO failures ([`Error::Runtime`]).
pub fn write_report(dir: &Path, cal: &Calibration, source: &str) -> Result<serde_json::Value> {
    let s = summary(cal, source);
    let mut blocks = vec![
        Block::Text(format!(
            "Source: {source}. Channel {} separation (|G_55| over the largest other output of column 5, dB, mean over {}-{} Hz) and RGA number (unit-free, 0 = perfectly decoupled) of three static decouplers of the dirty box (u -> y = T_y f_b).",
            cal.channel + 1,
            cal.band_hz.0,
            cal.band_hz.1
        )),
        Block::Table {
            header: vec![
                "decoupler".into(),
                "separation (dB)".into(),
                "RGA number".into(),
            ],
            rows: cal
                .validations
                .iter()
                .map(|v| {
                    vec![
                        title(v.name).into(),
                        format!("{:.1}", v.separation_db),
                        format!("{:.3e}", v.rga_number),
                    ]
                })
                .collect(),
        },
        Block::Table {
            header: vec!["quantity".into(), "value".into()],
            rows: vec![
                vec!["samples (identification)".into(), cal.samples.to_string()],
                vec![
                    "Mp relative error, identified".into(),
                    cal.mp_relative_error
                        .map_or("n/a (measured data)".into(), |e| format!("{e:.3e}")),
                ],
                vec![
                    "Mp relative error, design model".into(),
                    cal.design_relative_error
                        .map_or("n/a".into(), |e| format!("{e:.3e}")),
                ],
                vec![
                    "saturation count (all experiments)".into(),
                    s["saturation_count"].to_string(),
                ],
                vec![
                    "Welch segments (validation FRFs)".into(),
                    format!(
                        "nperseg {} ({} averages)",
                        cal.welch_nperseg, cal.welch_averages
                    ),
                ],
                vec![
                    "Coriolis energy ratio (measured)".into(),
                    cal.coriolis
                        .map_or("n/a".into(), |c| format!("{:.3e}", c.coriolis_total)),
                ],
            ],
        },
    ];
    if !cal.warnings.is_empty() {
        blocks.push(Block::Heading("Warnings".into()));
        blocks.push(Block::Text(
            cal.warnings
                .iter()
                .map(ToString::to_string)
                .collect::<Vec<_>>()
                .join("; "),
        ));
    }
    for v in &cal.validations {
        let path = dir.join(format!("{}.svg", v.name));
        figure(
            &path,
            v,
            cal.channel,
            cal.band_hz,
            axis_hz(cal, &v.frf.freq_hz),
        )?;
        let svg = std::fs::read_to_string(&path)
            .map_err(|e| Error::runtime(format!("cannot read back {}: {e}", path.display())))?;
        blocks.push(Block::Heading(title(v.name).into()));
        blocks.push(Block::Figure {
            svg,
            caption: format!("Bode magnitude and coherence from u{} to all six outputs; the channel's own output is drawn with crosses.", cal.channel + 1),
        });
    }
    write_json(&dir.join("summary.json"), &s)?;
    crate::output::write_doc(&dir.join("summary.mat"), &s)?;
    write_atomic(
        &dir.join("report.html"),
        render("flexhex calibration report", &blocks).as_bytes(),
    )?;
    Ok(s)
}
