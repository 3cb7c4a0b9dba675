//! `flexhex calibrate`: the main job. Excite -> measure -> identify Mp (SPDE) -> decouple ->
//! validate -> a report directory (`summary.json`, SVG figures, `report.html`).
//!
//! With no arguments it runs the `chen2002-decoupling` scenario on the built-in `uw` preset
//! (design `uw`, true plant with the counterweight removed plus manufacturing variances,
//! nonlinear plant, measurement chain). With `--data FILE` it skips the simulation and
//! calibrates from a measured dataset (channels `fm1..6`, `fb1..6`, `acc1..6`).

use crate::config::HexapodArgs;
use crate::error::{CliError, CliResult};
use crate::output::{rows, to_json, write_atomic, write_json};
use crate::plot::{Panel, Series, Style, write_svg};
use crate::report::{Block, render};
use flexhex::calibrate::{
    CHEN2002_COUNTERWEIGHT, Calibration, PlantKind, Scenario, Stage, calibrate_measured,
    simulate_and_calibrate,
};
use flexhex::frf::WelchConfig;
use flexhex::sim::ExperimentRecord;
use serde_json::json;
use std::path::{Path, PathBuf};

/// Arguments of `flexhex calibrate`.
#[derive(clap::Args, Debug)]
pub struct Args {
    /// The design model (default: the `uw` preset).
    #[command(flatten)]
    pub hexapod: HexapodArgs,
    /// Calibrate from a measured dataset (CSV, NPY or MAT with fm1..6, fb1..6, acc1..6) instead of
    /// simulating.
    #[arg(long)]
    pub data: Option<PathBuf>,
    /// Sample rate of `--data` (Hz), if the file does not give it.
    #[arg(long)]
    pub rate: Option<f64>,
    /// Channel map of a MAT-file dataset: TOML lines `column = "path in the file"`, e.g.
    /// `acc1 = "exp.Y(3).Data"` (dSPACE ControlDesk recordings).
    #[arg(long, value_name = "FILE.toml")]
    pub map: Option<PathBuf>,
    /// Report directory: `summary.json`, the same as a MAT-file `summary.mat` (keys as
    /// variables, `decouplers` a struct array), SVG figures and `report.html`.
    #[arg(long, default_value = "flexhex-report")]
    pub out: PathBuf,
    /// Seed of the true plant's variances, the excitations and the sensor noise.
    #[arg(long, default_value_t = 1)]
    pub seed: u64,
    /// Plant standing in for the hardware: nonlinear (default) or linear.
    #[arg(long, default_value = "nonlinear")]
    pub plant: String,
    /// Samples of the identification experiment.
    #[arg(long, default_value_t = 262_144)]
    pub samples: usize,
    /// Welch segment length of the validation FRFs.
    #[arg(long, default_value_t = 8192)]
    pub nperseg: usize,
    /// Print the summary as JSON.
    #[arg(long)]
    pub json: bool,
}

fn progress_bar(quiet: bool) -> indicatif::ProgressBar {
    if quiet {
        return indicatif::ProgressBar::hidden();
    }
    let bar = indicatif::ProgressBar::new(100);
    bar.set_style(
        indicatif::ProgressStyle::with_template("{spinner} [{elapsed_precise}] {bar:30} {msg}")
            .unwrap_or_else(|_| indicatif::ProgressStyle::default_bar()),
    );
    bar
}

/// The summary written to `summary.json`.
pub fn summary(cal: &Calibration, source: &str) -> serde_json::Value {
    let by = |f: &dyn Fn(&flexhex::calibrate::Validation) -> f64| {
        let mut m = serde_json::Map::new();
        for v in &cal.validations {
            m.insert(v.name.to_string(), json!(f(v)));
        }
        serde_json::Value::Object(m)
    };
    let saturation_count = cal.saturation.total()
        + cal
            .validations
            .iter()
            .map(|v| v.saturation.total())
            .sum::<usize>();
    json!({
        "source": source,
        "channel": cal.channel + 1,
        "band_hz": [cal.band_hz.0, cal.band_hz.1],
        "separation_db": by(&|v| v.separation_db),
        "separation_all_channels_db": cal.validations.iter().map(|v| (v.name, v.separation_all_db.clone())).collect::<std::collections::BTreeMap<_, _>>(),
        "rga_number": by(&|v| v.rga_number),
        "mp_relative_error": cal.mp_relative_error,
        "design_mp_relative_error": cal.design_relative_error,
        "saturation_count": saturation_count,
        "stroke_saturation_identification": cal.saturation.stroke,
        "max_abs_extension_m": cal.saturation.max_abs_extension_m,
        "samples": cal.samples,
        "mp_identified": rows(&nalgebra::DMatrix::from_fn(6, 6, |i, j| cal.spde.x[(i, j)])),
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

fn title(name: &str) -> &'static str {
    match name {
        "jacobian_transpose" => "(a) J^T decoupling (design J)",
        "design_similarity" => "(b) V^T from the design Mp",
        _ => "(c) V^T from the identified Mp (SPDE)",
    }
}

/// Write the Bode magnitude + coherence figure of column `channel` of a validation.
fn figure(
    path: &Path,
    v: &flexhex::calibrate::Validation,
    channel: usize,
    band: (f64, f64),
) -> CliResult<()> {
    let f = &v.frf.freq_hz;
    let keep: Vec<usize> = (0..f.len())
        .filter(|&k| f[k] >= 1.0 && f[k] <= 400.0)
        .collect();
    let x: Vec<f64> = keep.iter().map(|&k| f[k]).collect();
    let mut mags = Vec::new();
    let mut cohs = Vec::new();
    for out in 0..6 {
        let db = v.frf.magnitude_db(out, channel);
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
            y: keep
                .iter()
                .map(|&k| v.frf.coherence[out][channel][k])
                .collect(),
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
/// IO failures ([`CliError::Runtime`]).
pub fn write_report(dir: &Path, cal: &Calibration, source: &str) -> CliResult<serde_json::Value> {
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
                    "Coriolis energy ratio (measured)".into(),
                    cal.coriolis
                        .map_or("n/a".into(), |c| format!("{:.3e}", c.coriolis_total)),
                ],
            ],
        },
    ];
    for v in &cal.validations {
        let path = dir.join(format!("{}.svg", v.name));
        figure(&path, v, cal.channel, cal.band_hz)?;
        let svg = std::fs::read_to_string(&path)
            .map_err(|e| CliError::runtime(format!("cannot read back {}: {e}", path.display())))?;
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

fn record_from_dataset(d: crate::dataset::Dataset, path: &Path) -> CliResult<ExperimentRecord> {
    let fm = d.fm.ok_or_else(|| {
        CliError::input(format!(
            "--data {}: calibration needs the motor forces fm1..fm6 (for the validation FRFs)",
            path.display()
        ))
    })?;
    let n = d.fb[0].len();
    Ok(ExperimentRecord {
        sample_rate_hz: d.rate_hz,
        t: d.time
            .unwrap_or_else(|| (0..n).map(|k| k as f64 / d.rate_hz).collect()),
        fm,
        fb: d.fb,
        acc: d.acc,
        saturation: Default::default(),
        truth: None,
    })
}

/// Run `flexhex calibrate`.
///
/// # Errors
/// Bad arguments, data or geometry: [`CliError::Input`]; IO: [`CliError::Runtime`].
pub fn run(args: Args) -> CliResult<()> {
    let design = args.hexapod.load()?.hexapod;
    let plant = match args.plant.as_str() {
        "nonlinear" => PlantKind::Nonlinear,
        "linear" => PlantKind::Linear,
        other => {
            return Err(CliError::input(format!(
                "--plant: {other:?} is not linear or nonlinear"
            )));
        }
    };
    if args.nperseg < 64 {
        return Err(CliError::input(format!(
            "--nperseg must be at least 64, got {}",
            args.nperseg
        )));
    }
    let t0 = std::time::Instant::now();
    let bar = progress_bar(args.json);
    let (cal, source) = match &args.data {
        Some(path) => {
            bar.set_message("reading the dataset");
            let d = crate::dataset::read(
                path,
                &crate::dataset::ReadOptions {
                    rate_hz: args.rate,
                    map: args.map.clone(),
                    ..Default::default()
                },
            )?;
            let rec = record_from_dataset(d, path)?;
            bar.set_message("identifying Mp and validating the decouplers");
            let cal = calibrate_measured(
                &design,
                &rec,
                &WelchConfig::new(args.nperseg),
                (30.0, 100.0),
                4,
            )
            .map_err(|e| CliError::input(format!("--data {}: {e}", path.display())))?;
            (cal, format!("measured dataset {}", path.display()))
        }
        None => {
            if args.samples < 4 * args.nperseg {
                return Err(CliError::input(format!(
                    "--samples must be at least 4 x --nperseg = {}, got {}",
                    4 * args.nperseg,
                    args.samples
                )));
            }
            let mut sc = Scenario::chen2002(args.seed);
            sc.design = design.clone();
            sc.plant = plant;
            sc.excitation.samples = args.samples;
            sc.welch = WelchConfig::new(args.nperseg);
            let cal = simulate_and_calibrate(&sc, &mut |stage, frac| {
                bar.set_position((frac * 100.0) as u64);
                bar.set_message(match stage {
                    Stage::Identification => "identification experiment".to_string(),
                    Stage::Estimation => "SPDE estimate of Mp".to_string(),
                    Stage::Validation(i, n) => format!("validation experiment {i}/{n}"),
                    Stage::Frf => "frequency responses".to_string(),
                });
            })
            .map_err(|e| CliError::input(format!("calibrate: {e}")))?;
            (
                cal,
                format!(
                    "simulated {} plant: design {}, true plant with a {} kg counterweight at ({}, {}, {}) m in {{P}} removed and typical manufacturing variances (seed {})",
                    args.plant,
                    design.name,
                    CHEN2002_COUNTERWEIGHT.mass,
                    CHEN2002_COUNTERWEIGHT.position_p.x,
                    CHEN2002_COUNTERWEIGHT.position_p.y,
                    CHEN2002_COUNTERWEIGHT.position_p.z,
                    args.seed
                ),
            )
        }
    };
    bar.set_message("writing the report");
    let s = write_report(&args.out, &cal, &source)?;
    bar.finish_and_clear();
    if args.json {
        println!("{}", to_json(&s)?);
        return Ok(());
    }
    println!("{source}");
    println!(
        "channel {} separation over {}-{} Hz, and RGA number:",
        cal.channel + 1,
        cal.band_hz.0,
        cal.band_hz.1
    );
    for v in &cal.validations {
        println!(
            "  {:<40} {:>6.1} dB   RGA {:.3e}",
            title(v.name),
            v.separation_db,
            v.rga_number
        );
    }
    if let Some(e) = cal.mp_relative_error {
        println!(
            "Mp relative error: identified {e:.2e}, design model {:.2e}",
            cal.design_relative_error.unwrap_or(f64::NAN)
        );
    }
    println!("saturation count: {}", s["saturation_count"]);
    println!(
        "report: {} (finished in {:.1} s)",
        args.out.join("report.html").display(),
        t0.elapsed().as_secs_f64()
    );
    Ok(())
}
