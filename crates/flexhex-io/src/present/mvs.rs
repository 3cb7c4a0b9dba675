//! Presentation of the Yang 2016 micro-vibration simulator experiments
//! ([`flexhex::scenario::mvs_tracking`], `yang2016_modes`, `yang2016_fig8`): the JSON of
//! `flexhex mvs` and of the `reproduce yang2016-*` targets, their SVG figures and tables.

use crate::error::Result;
use crate::output::rows;
use crate::plot::{Panel, Series, Style, write_svg};
use flexhex::mvs::AXIS_LABELS;
use flexhex::mvs::control::GainScaling;
use flexhex::mvs::forward::Cosimulation;
use flexhex::mvs::spectrum::amplitude_spectrum;
use flexhex::reference::yang2016::{
    FEM_FIG6_HZ, FEM_FIG6_LABELS, K_R, LAMBDA, TABLE3_FREQUENCIES_HZ, TABLE4_PAPER_PERCENT,
};
use flexhex::scenario::mvs_tracking::{
    self, AppliedRobust, ControllerKind, LinearPrediction, TrackOutcome, TrackResult,
};
use flexhex::scenario::yang2016_fig8::{self, Fig8Result};
use flexhex::scenario::yang2016_modes::ModesComparison;
use serde_json::{Value, json};
use std::path::Path;

/// The CLI spelling of a gain scaling (`--gain-scaling`).
pub fn scaling_name(s: GainScaling) -> &'static str {
    match s {
        GainScaling::Absolute => "absolute",
        GainScaling::ModelInertia => "model-inertia",
    }
}

/// The CLI spelling of a controller (`--controller`).
pub fn controller_name(c: ControllerKind) -> &'static str {
    match c {
        ControllerKind::RobustPi => "robust-pi",
        ControllerKind::Ctc => "ctc",
    }
}

/// The robust term in force, as text.
pub fn robust_term_text(o: &mvs_tracking::Options, applied: &AppliedRobust) -> String {
    match applied {
        AppliedRobust::Ctc => "CTC + PD, K_P = |gain|, K_D = 2 sqrt(|gain|)".to_string(),
        AppliedRobust::Off => "none (K_r = 0)".to_string(),
        AppliedRobust::Sign => "K_r sgn(r)".to_string(),
        AppliedRobust::BoundaryLayer { width } => {
            let layer = match o.layer_bandwidth_hz {
                None => "omega_bl = Lambda = 20 rad/s (balance condition)".to_string(),
                Some(f) => format!("omega_bl = 2 pi {f} Hz"),
            };
            format!(
                "K_r sat(r/phi), phi = K_r / (omega_bl M^_ii) = {:?}, {layer}",
                width.as_slice()
            )
        }
    }
}

/// The modes as JSON (`natural_frequencies_hz`, `mode_shapes` = columns in Yang's order).
pub fn modes_json(c: &ModesComparison) -> Value {
    let modes = &c.modes;
    let shapes: Vec<Vec<f64>> = (0..6)
        .map(|k| modes.mode_shapes.column(k).iter().copied().collect())
        .collect();
    let warnings: Vec<String> = c.warnings.iter().map(|w| w.to_string()).collect();
    json!({
        "natural_frequencies_hz": modes.natural_frequencies_hz,
        "mode_shapes": shapes,
        "mode_shapes_order": ["x", "y", "z", "gamma", "beta", "alpha"],
        "mode_shape_normalization": "phi^T M0 phi = I",
        "dominant_axis": (0..6).map(|k| modes.dominant_label(k)).collect::<Vec<_>>(),
        "fem_fig6_hz": FEM_FIG6_HZ,
        "fem_fig6_labels": FEM_FIG6_LABELS,
        "deviation_percent": c.deviation_percent,
        "mass_matrix": rows(&modes.mass),
        "stiffness_matrix": rows(&modes.stiffness),
        "height_m": c.height,
        "actuator_rest_length_m": c.actuator_rest_length,
        "warnings": warnings,
    })
}

/// A bar-like plot of the modes `f` (Hz) against the FEM values.
pub fn modes_svg(path: &Path, f: &[f64; 6]) -> Result<()> {
    let idx: Vec<f64> = (1..=6).map(|k| k as f64).collect();
    write_svg(
        path,
        &[Panel {
            title: "6-MVS body modes: rigid-body model vs FEM (Yang 2016 Fig. 6)".into(),
            x_label: "mode".into(),
            y_label: "natural frequency (Hz)".into(),
            series: vec![
                Series {
                    label: "Kane model, linearized".into(),
                    x: idx.clone(),
                    y: f.to_vec(),
                    style: Style::Markers,
                },
                Series {
                    label: "FEM (Fig. 6)".into(),
                    x: idx,
                    y: FEM_FIG6_HZ.to_vec(),
                    style: Style::Dashed,
                },
            ],
            ..Panel::default()
        }],
        800,
        400,
    )
}

/// The modes table printed by `flexhex mvs modes`.
pub fn print_modes(c: &ModesComparison) {
    println!("mode  f (Hz)   FEM Fig. 6 (Hz)  dev (%)  dominant  FEM mode");
    for k in 0..6 {
        println!(
            "{:>4}  {:>7.3}  {:>15.2}  {:>+7.2}  {:>8}  {}",
            k + 1,
            c.modes.natural_frequencies_hz[k],
            FEM_FIG6_HZ[k],
            c.deviation_percent[k],
            c.modes.dominant_label(k),
            FEM_FIG6_LABELS[k]
        );
    }
}

/// The Sec. 5 co-simulation as JSON (`wall` = wall time of the run, s).
pub fn fig8_json(o: &yang2016_fig8::Options, r: &Fig8Result, wall: f64) -> Value {
    let c = &r.cosimulation;
    json!({
        "trajectory": "Yang 2016 Sec. 5: 2 Hz + 5 Hz on every axis, from rest",
        "force_interval_s": o.force_interval_s,
        "rk4_step_s": o.force_interval_s / o.substeps as f64,
        "duration_s": o.duration_s,
        "force_interpolation": "linear between 1 ms samples",
        "axes": AXIS_LABELS,
        "max_error": c.max_error.as_slice(),
        "peak": c.peak.as_slice(),
        "relative_error_of_peak": r.relative_error.as_slice(),
        "worst_relative_error": r.relative_error.max(),
        "wall_time_s": wall,
        "real_time_factor": 1.0 / wall,
        "real_time_factor_note": "1 s simulated (10 000 RK4 steps of 0.1 ms plus 1001 inverse-dynamics evaluations) / wall time",
    })
}

/// The per-axis co-simulation errors, as printed by `mvs simulate` and `yang2016-fig8`.
pub fn print_fig8(title: &str, r: &Fig8Result) {
    println!("{title}");
    for (k, l) in AXIS_LABELS.iter().enumerate() {
        println!("  {l:>4}: {:.4} %", 100.0 * r.relative_error[k]);
    }
}

/// The six-panel Fig. 8 plot (desired vs simulated accelerations).
pub fn fig8_svg(path: &Path, c: &Cosimulation) -> Result<()> {
    let panels: Vec<Panel> = (0..6)
        .map(|a| Panel {
            title: format!("Fig. 8 ({}) {}", (b'a' + a as u8) as char, AXIS_LABELS[a]),
            x_label: "t (s)".into(),
            y_label: if a < 3 {
                "m/s^2".into()
            } else {
                "rad/s^2".into()
            },
            series: vec![
                Series::line(
                    "desired",
                    c.time.clone(),
                    c.desired.iter().map(|v| v[a]).collect(),
                ),
                Series {
                    label: "simulated".into(),
                    x: c.time.clone(),
                    y: c.achieved.iter().map(|v| v[a]).collect(),
                    style: Style::Dashed,
                },
            ],
            ..Panel::default()
        })
        .collect();
    write_svg(path, &panels, 900, 220)
}

/// The settings of a tracking run as JSON.
pub fn track_settings_json(o: &mvs_tracking::Options, out: &TrackOutcome) -> Value {
    let robust_pi = o.controller == ControllerKind::RobustPi;
    json!({
        "controller": controller_name(o.controller),
        "gain_kp_ki": o.gain,
        "gain_scaling": if robust_pi { json!(scaling_name(o.gain_scaling)) } else { Value::Null },
        "lambda": LAMBDA,
        "k_r": K_R,
        "robust_term": robust_term_text(o, &out.robust),
        "model_offset": o.offset,
        "sample_rate_hz": o.sample_rate_hz,
        "plant": "full nonlinear forward dynamics (RK4, one step per sample, ZOH forces)",
        "duration_s": o.duration_s,
        "analysis_window_s": out.analysis_window_s,
        "table3_angular_units": "rad/s^2 (Table 3 prints mm s^-2 for every column)",
    })
}

fn by_axis(row: &[f64; 6]) -> Value {
    let mut m = serde_json::Map::new();
    for (a, l) in AXIS_LABELS.iter().enumerate() {
        m.insert((*l).to_string(), json!(row[a]));
    }
    Value::Object(m)
}

/// Table 4 as JSON: `difference_percent[freq][axis]`, with the settings and the linearized
/// loop's prediction.
pub fn table4_json(o: &mvs_tracking::Options, out: &TrackOutcome) -> Value {
    let mut obj = json!({"settings": track_settings_json(o, out), "diverged_at_s": out.diverged_at_s,
        "max_uncertainty_e_eor": out.max_uncertainty.map(|v| v.as_slice().to_vec())});
    if let Some(l) = &out.linear {
        obj["linearized"] = linear_json(l);
    }
    if let Some(c) = &out.comparison {
        let mut diff = serde_json::Map::new();
        let mut tgt = serde_json::Map::new();
        let mut ach = serde_json::Map::new();
        let mut paper = serde_json::Map::new();
        for (k, f) in c.frequencies_hz.iter().enumerate() {
            let key = format!("{f}");
            diff.insert(key.clone(), by_axis(&c.difference_percent[k]));
            tgt.insert(key.clone(), by_axis(&c.target[k]));
            ach.insert(key.clone(), by_axis(&c.achieved[k]));
            paper.insert(key, by_axis(&TABLE4_PAPER_PERCENT[k.min(2)]));
        }
        let (w, row, ax) = c.worst();
        obj["difference_percent"] = Value::Object(diff);
        obj["target_amplitude"] = Value::Object(tgt);
        obj["achieved_amplitude"] = Value::Object(ach);
        obj["paper_table4_percent"] = Value::Object(paper);
        obj["worst_percent"] = json!(w);
        obj["worst_at"] = json!({"frequency_hz": c.frequencies_hz[row], "axis": AXIS_LABELS[ax]});
        obj["time_domain_relative_error"] = json!(out.time_domain_relative_error.as_slice());
    }
    obj
}

/// The linearized loop as JSON: predicted stability (continuous and sampled), the growth
/// rate of the least stable sampled mode, the eigenvalues, and the predicted Table 4 of the
/// sampled linear loop.
pub fn linear_json(p: &LinearPrediction) -> Value {
    let l = &p.linear;
    let eig = |v: &[num_complex::Complex64]| -> Vec<[f64; 2]> {
        v.iter().map(|z| [z.re, z.im]).collect()
    };
    let table = match &p.predicted_difference_percent {
        Ok(rows) => {
            let mut m = serde_json::Map::new();
            for (f, row) in TABLE3_FREQUENCIES_HZ.iter().zip(rows) {
                m.insert(format!("{f}"), by_axis(row));
            }
            Value::Object(m)
        }
        Err(e) => json!(e.to_string()),
    };
    json!({
        "about": "linearized about home at rest (plant M0, K0; model M^0, K^0), flexhex::mvs::linearized",
        "continuous_stable": l.continuous_stable(),
        "max_real_part_per_s": l.max_real_part,
        "sampled_stable": l.sampled_stable(),
        "sampled_spectral_radius": l.spectral_radius,
        "sampled_growth_rate_per_s": l.sampled_growth_rate(),
        "robust_term_slope": l.robust_slope,
        "predicted_difference_percent": table,
        "predicted_worst_percent": p.predicted_worst_percent(),
        "continuous_eigenvalues": eig(&l.continuous_eigenvalues),
        "sampled_eigenvalues": eig(&l.sampled_eigenvalues),
    })
}

/// Figs. 12 (time domain, last 0.1 s) and 13 (amplitude spectra to 150 Hz).
pub fn track_svgs(dir: &Path, r: &TrackResult, sample_rate: f64) -> Result<()> {
    let n = r.run.time.len();
    let show = ((0.1 * sample_rate) as usize).min(n);
    let s0 = n - show;
    let stride = (show / 2000).max(1);
    let unit = |a: usize| if a < 3 { "m/s^2" } else { "rad/s^2" };
    let t: Vec<f64> = r.run.time[s0..].iter().step_by(stride).copied().collect();
    let panel = |fig: &str, a: usize, x_label: &str, y_label: String, x, d, ac| Panel {
        title: format!(
            "Fig. {fig} ({}) {}",
            (b'a' + a as u8) as char,
            AXIS_LABELS[a]
        ),
        x_label: x_label.into(),
        y_label,
        series: vec![
            Series::line("target", Vec::clone(&x), d),
            Series {
                label: "6-MVS".into(),
                x,
                y: ac,
                style: Style::Dashed,
            },
        ],
        ..Panel::default()
    };
    let fig12: Vec<Panel> = (0..6)
        .map(|a| {
            let (d, ac) = r.run.axis(a, s0);
            let d = d.iter().step_by(stride).copied().collect();
            let ac = ac.iter().step_by(stride).copied().collect();
            panel("12", a, "t (s)", unit(a).into(), t.clone(), d, ac)
        })
        .collect();
    write_svg(&dir.join("fig12_time_domain.svg"), &fig12, 900, 220)?;
    let fig13: Vec<Panel> = (0..6)
        .map(|a| {
            let (d, ac) = r.run.axis(a, r.outcome.start);
            let (f, ad) = amplitude_spectrum(&d, 1.0 / sample_rate, 150.0);
            let (_, aa) = amplitude_spectrum(&ac, 1.0 / sample_rate, 150.0);
            let y = format!("amplitude ({})", unit(a));
            panel("13", a, "f (Hz)", y, f, ad, aa)
        })
        .collect();
    write_svg(&dir.join("fig13_spectra.svg"), &fig13, 900, 220)
}

/// Print Table 4 readably.
pub fn print_table4(out: &TrackOutcome) {
    match (&out.comparison, out.diverged_at_s) {
        (_, Some(t)) => println!("diverged at t = {t:.4} s"),
        (Some(c), None) => {
            println!("Table 4: |achieved - target| / target (%)");
            println!(
                "f (Hz)   {}",
                AXIS_LABELS.map(|l| format!("{l:>9}")).join("")
            );
            for (k, f) in c.frequencies_hz.iter().enumerate() {
                let cells: Vec<String> = c.difference_percent[k]
                    .iter()
                    .map(|v| format!("{v:>9.4}"))
                    .collect();
                println!("{f:>6}   {}", cells.join(""));
            }
            let (w, row, ax) = c.worst();
            println!(
                "worst {w:.4} % at {} Hz {}",
                c.frequencies_hz[row], AXIS_LABELS[ax]
            );
        }
        (None, None) => println!("no spectrum"),
    }
}
