//! `flexhex frf`: the MIMO frequency response (Welch H1) and coherence of a dataset, from
//! the motor forces to the base forces, optionally through a decoupler
//! (`u = T_u^-1 f_m`, `y = T_y f_b`, the JSON written by `flexhex decouple --export`).

use crate::error::{CliError, CliResult};
use flexhex::Matrix6;
use flexhex::data::quality;
use flexhex::frf::{H1RecordAccumulator, WelchConfig};
use flexhex_io::output::write_doc;
use flexhex_io::plot::{Panel, Series, Style, write_svg};
use serde_json::json;
use std::path::{Path, PathBuf};

/// Arguments of `flexhex frf`.
#[derive(clap::Args, Debug)]
pub struct Args {
    /// Dataset (CSV, NPY or MAT; see `flexhex identify --help`) with fm1..fm6 and fb1..fb6.
    #[arg(long)]
    data: PathBuf,
    /// Sample rate (Hz) if the file does not give it.
    #[arg(long)]
    rate: Option<f64>,
    /// Channel map of a MAT-file dataset: TOML lines `column = "path in the file"`, e.g.
    /// `acc1 = "exp.Y(3).Data"` (dSPACE ControlDesk recordings).
    #[arg(long, value_name = "FILE.toml")]
    map: Option<PathBuf>,
    /// Decoupler JSON (`input_transform`, `output_transform`, 6x6 rows).
    #[arg(long)]
    decoupler: Option<PathBuf>,
    /// Welch segment length (default: the largest power of two up to 4096 giving 15
    /// averages of the record, stated in the output).
    #[arg(long)]
    nperseg: Option<usize>,
    /// Accept a record with more clipped samples than the limit (0.1 % of a channel's
    /// samples at its extreme values); reported as a warning.
    #[arg(long)]
    allow_clipping: bool,
    /// Output: JSON, or a MAT-file if it ends in `.mat` (`freq_hz` 1 x F, `magnitude_db`,
    /// `phase_deg` and `coherence` 6 x 6 x F doubles indexed (output, input, frequency)).
    #[arg(long)]
    out: PathBuf,
    /// Also write the response as CSV: `freq_hz`, then `mag_db_r{o}_c{i}` (36 columns),
    /// `phase_deg_r{o}_c{i}` and `coherence_r{o}_c{i}`, row o = output y_o, column i = input
    /// u_i (1..6), in the order (output, input).
    #[arg(long, value_name = "FILE.csv")]
    csv: Option<PathBuf>,
    /// Also plot the Bode magnitude and coherence from input `--input` to all outputs, as SVG
    /// (the name must end in `.svg`).
    #[arg(long, value_name = "FILE.svg")]
    plot: Option<PathBuf>,
    /// Input channel (1..6) of the plot.
    #[arg(long, default_value_t = 1)]
    input: usize,
}

fn matrix(v: &serde_json::Value, key: &str, path: &Path) -> CliResult<Matrix6> {
    let rows = v.get(key).and_then(|r| r.as_array()).ok_or_else(|| {
        CliError::input(format!(
            "--decoupler {}: missing key {key:?} (6x6 array of rows)",
            path.display()
        ))
    })?;
    let mut m = Matrix6::zeros();
    if rows.len() != 6 {
        return Err(CliError::input(format!(
            "--decoupler {}: {key} has {} rows, need 6",
            path.display(),
            rows.len()
        )));
    }
    for (i, r) in rows.iter().enumerate() {
        let r = r.as_array().filter(|r| r.len() == 6).ok_or_else(|| {
            CliError::input(format!(
                "--decoupler {}: {key}[{i}] must be 6 numbers",
                path.display()
            ))
        })?;
        for (j, x) in r.iter().enumerate() {
            m[(i, j)] = x.as_f64().filter(|x| x.is_finite()).ok_or_else(|| {
                CliError::input(format!(
                    "--decoupler {}: {key}[{i}][{j}] is not a finite number",
                    path.display()
                ))
            })?;
        }
    }
    Ok(m)
}

/// Run `flexhex frf`.
///
/// # Errors
/// Bad data or arguments: [`CliError::Input`]; IO: [`CliError::Runtime`].
pub fn run(args: Args) -> CliResult<()> {
    if !(1..=6).contains(&args.input) {
        return Err(CliError::input(format!(
            "--input must be 1..6, got {}",
            args.input
        )));
    }
    {
        let mut inputs = vec![("--data", args.data.as_path())];
        for (f, p) in [("--map", &args.map), ("--decoupler", &args.decoupler)] {
            if let Some(p) = p {
                inputs.push((f, p.as_path()));
            }
        }
        let mut outputs = vec![("--out", args.out.as_path())];
        for (f, p) in [("--csv", &args.csv), ("--plot", &args.plot)] {
            if let Some(p) = p {
                outputs.push((f, p.as_path()));
            }
        }
        flexhex_io::output::refuse_same_path(&inputs, &outputs)?;
    }
    // The plot is SVG: refuse a name that promises another format rather than write SVG
    // bytes into it (a `.png` that no viewer opens).
    if let Some(p) = &args.plot {
        let ext = p.extension().and_then(|e| e.to_str()).unwrap_or("");
        if !ext.eq_ignore_ascii_case("svg") {
            return Err(CliError::input(format!(
                "--plot {}: the plot is written as SVG; give a file name ending in .svg",
                p.display()
            )));
        }
    }
    // Two streaming passes (constant memory): quality and length, then the H1 (a CSV is
    // parsed once, the second pass replays its parsed samples: dataset::TwoPass).
    let ro = flexhex_io::dataset::ReadOptions {
        rate_hz: args.rate,
        map: args.map.clone(),
        ..Default::default()
    };
    let mut data = flexhex_io::dataset::TwoPass::new(&args.data, &ro);
    let mut monitor = quality::QualityMonitor::new();
    let (summary, rate_hz) = data.pass(&mut |s| monitor.push(s))?;
    if !summary.has_fm {
        return Err(CliError::input(format!(
            "--data {}: needs the motor forces fm1..fm6",
            args.data.display()
        )));
    }
    let (tu, ty) = match &args.decoupler {
        Some(p) => {
            let text = std::fs::read_to_string(p)
                .map_err(|e| CliError::input(format!("--decoupler {}: {e}", p.display())))?;
            let v: serde_json::Value = serde_json::from_str(&text)
                .map_err(|e| CliError::input(format!("--decoupler {}: {e}", p.display())))?;
            (
                matrix(&v, "input_transform", p)?,
                matrix(&v, "output_transform", p)?,
            )
        }
        None => (Matrix6::identity(), Matrix6::identity()),
    };
    let tu_inv = tu
        .try_inverse()
        .ok_or_else(|| CliError::input("--decoupler: input_transform is singular"))?;
    let bad =
        |e: &dyn std::fmt::Display| CliError::input(format!("--data {}: {e}", args.data.display()));
    let n = usize::try_from(summary.rows).unwrap_or(usize::MAX);
    let report = monitor.report();
    let warnings = report.gate(args.allow_clipping).map_err(|e| bad(&e))?;
    let nperseg = match args.nperseg {
        Some(n) => n,
        None => quality::adaptive_nperseg(n, 4096).map_err(|e| bad(&e))?,
    };
    if nperseg >= 2 {
        quality::check_averages(n, nperseg).map_err(|e| bad(&e))?;
    }
    let mut acc =
        H1RecordAccumulator::new(&tu_inv, &ty, &WelchConfig::new(nperseg)).map_err(|e| bad(&e))?;
    let mut pushed = Ok(());
    data.pass(&mut |s| {
        if pushed.is_ok() {
            pushed = acc.push_sample(s);
        }
    })?;
    // The record is finite (checked on reading): a non-finite channel is the decoupler's.
    pushed.map_err(|e| match (&e, &args.decoupler) {
        (flexhex::frf::FrfError::NonFinite { .. }, Some(p)) => CliError::input(format!(
            "--decoupler {}: the decoupled {e}: the transforms overflow the (finite) data",
            p.display()
        )),
        _ => bad(&e),
    })?;
    let frf = acc.finish(rate_hz).map_err(|e| bad(&e))?;
    for w in &warnings {
        eprintln!("warning: {w}");
    }
    let mag: Vec<Vec<Vec<f64>>> = (0..6)
        .map(|o| (0..6).map(|i| frf.magnitude_db(o, i)).collect())
        .collect();
    let phase: Vec<Vec<Vec<f64>>> = (0..6)
        .map(|o| (0..6).map(|i| frf.phase_deg(o, i)).collect())
        .collect();
    let coherence: Vec<Vec<Vec<f64>>> = (0..6)
        .map(|o| (0..6).map(|i| frf.ordinary_coherence(o, i)).collect())
        .collect();
    // JSON, CSV and plot are one set: staged, renamed together only when all are written.
    let mut set = flexhex_io::output::Staged::new();
    write_doc(
        &set.path(&args.out)?,
        &json!({
            "freq_hz": frf.freq_hz,
            "magnitude_db": mag,
            "phase_deg": phase,
            "coherence": coherence,
            "segments": frf.segments(),
            "nperseg": nperseg,
            "saturation_count": "unknown",
            "warnings": warnings.iter().map(ToString::to_string).collect::<Vec<_>>(),
            "decoupler": args.decoupler.as_ref().map(|p| p.display().to_string()),
        }),
    )?;
    if let Some(p) = &args.csv {
        let t = flexhex_io::present::frf_csv::frf_csv(
            &frf.freq_hz,
            &[
                ("mag_db", &mag),
                ("phase_deg", &phase),
                ("coherence", &coherence),
            ],
        );
        flexhex_io::output::write_atomic(&set.path(p)?, t.as_bytes())?;
    }
    if let Some(p) = &args.plot {
        let j = args.input - 1;
        let keep: Vec<usize> = (1..frf.freq_hz.len())
            .filter(|&k| frf.freq_hz[k] <= rate_hz / 2.0)
            .collect();
        let x: Vec<f64> = keep.iter().map(|&k| frf.freq_hz[k]).collect();
        let series = |f: &dyn Fn(usize, usize) -> f64| -> Vec<Series> {
            (0..6)
                .map(|o| Series {
                    label: format!("y{}", o + 1),
                    x: x.clone(),
                    y: keep.iter().map(|&k| f(o, k)).collect(),
                    style: if o == j { Style::Markers } else { Style::Line },
                })
                .collect()
        };
        write_svg(
            &set.path(p)?,
            &[
                Panel {
                    title: format!("H1 from u{} to y", args.input),
                    x_label: "frequency (Hz)".into(),
                    y_label: "magnitude (dB)".into(),
                    log_x: true,
                    log_y: false,
                    series: series(&|o, k| mag[o][j][k]),
                    bands: Vec::new(),
                },
                Panel {
                    title: "coherence".into(),
                    x_label: "frequency (Hz)".into(),
                    y_label: "coherence".into(),
                    log_x: true,
                    log_y: false,
                    series: series(&|o, k| coherence[o][j][k]),
                    bands: Vec::new(),
                },
            ],
            900,
            380,
        )?;
    }
    set.commit()?;
    println!(
        "nperseg {nperseg}: {} segments, {} frequencies -> {}",
        frf.segments(),
        frf.freq_hz.len(),
        args.out.display()
    );
    Ok(())
}
