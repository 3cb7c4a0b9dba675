//! `flexhex calibrate`: the main job. Excite -> measure -> identify Mp (SPDE) -> decouple ->
//! validate -> a report directory (`summary.json`, SVG figures, `report.html`).
//!
//! With no arguments it runs the `chen2002-decoupling` scenario on the built-in `uw` preset
//! (design `uw`, true plant with the counterweight removed plus manufacturing variances,
//! nonlinear plant, measurement chain). With `--data FILE` it skips the simulation and
//! calibrates from a measured dataset (channels `fm1..6`, `fb1..6`, `acc1..6`).

use crate::args::{HexapodArgs, PlantArg};
use crate::error::{CliError, CliResult};
use crate::progress::Bar;
use flexhex::frf::WelchConfig;
use flexhex::scenario::calibrate::{self, CHEN2002_COUNTERWEIGHT, MeasuredOptions};
use flexhex_io::calibrate_report::{
    ReportContext, experiment_rows, title, welch_averages, write_report_with,
};
use flexhex_io::output::to_json;
use std::path::PathBuf;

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
    /// Plant standing in for the hardware.
    #[arg(long, value_enum, default_value_t = PlantArg::Nonlinear)]
    pub plant: PlantArg,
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

/// Memory estimate per simulated sample: the excitation (6 f64), the record (time, motor
/// and base forces, accelerations: 19 f64) and the simulator's per-sample state and
/// validation copies, rounded up to 400 B.
const CALIBRATE_BYTES_PER_SAMPLE: u64 = 400;

/// Whether a file name belongs to a calibration report directory (summary.json/.mat,
/// report.html, the SVGs, and temporaries of an earlier run), so the directory may be
/// replaced whole.
fn report_file(name: &str) -> bool {
    [".svg", ".json", ".mat", ".html"]
        .iter()
        .any(|e| name.ends_with(e))
        || name.contains(".tmp-")
}

/// Run `flexhex calibrate`.
///
/// # Errors
/// Bad arguments, data or geometry: [`CliError::Input`]; IO: [`CliError::Runtime`].
pub fn run(args: Args) -> CliResult<()> {
    let design = args.hexapod.load()?.hexapod;
    let plant = args.plant.kind();
    if args.nperseg < 64 {
        return Err(CliError::input(format!(
            "--nperseg must be at least 64, got {}",
            args.nperseg
        )));
    }
    let t0 = std::time::Instant::now();
    let bar = Bar::new(args.json);
    let (cal, source, experiment) = match &args.data {
        Some(path) => {
            let rec = flexhex_io::dataset::read(
                path,
                &flexhex_io::dataset::ReadOptions {
                    rate_hz: args.rate,
                    map: args.map.clone(),
                    ..Default::default()
                },
            )?;
            if rec.fm.is_none() {
                return Err(CliError::input(format!(
                    "--data {}: calibration needs the motor forces fm1..fm6 (for the validation FRFs)",
                    path.display()
                )));
            }
            let opts = MeasuredOptions {
                welch: WelchConfig::new(args.nperseg),
                ..MeasuredOptions::new(design.clone())
            };
            let cal = calibrate::run_measured(&opts, &rec)
                .map_err(|e| CliError::input(format!("--data {}: {e}", path.display())))?;
            let n = rec.t.len();
            let rows = vec![
                ("scenario".to_string(), "measured record: SPDE on the whole record, the three decouplers applied to the same record (no separate validation experiments)".to_string()),
                ("sample rate".into(), format!("{} Hz", rec.rate_hz)),
                ("excitation".into(), "as recorded (the motor forces fm1..fm6 of the file)".into()),
                ("record length".into(), format!("{n} samples = {:.2} s", n as f64 / rec.rate_hz)),
                ("FRF estimate".into(), format!("H1 (Welch), Hann window, {} samples per segment, half overlap, {} averages", args.nperseg, welch_averages(n, args.nperseg))),
            ];
            (cal, format!("measured dataset {}", path.display()), rows)
        }
        None => {
            let min = args.nperseg.checked_mul(4).ok_or_else(|| {
                CliError::input(format!(
                    "--nperseg {}: 4 x --nperseg overflows",
                    args.nperseg
                ))
            })?;
            if args.samples < min {
                return Err(CliError::input(format!(
                    "--samples must be at least 4 x --nperseg = {}, got {}",
                    min, args.samples
                )));
            }
            crate::budget::check_memory(
                "--samples",
                args.samples as u64,
                CALIBRATE_BYTES_PER_SAMPLE,
                "sample",
            )?;
            let mut sc = calibrate::Options::chen2002(args.seed);
            sc.design = design.clone();
            sc.plant = plant;
            sc.excitation.samples = args.samples;
            sc.welch = WelchConfig::new(args.nperseg);
            let cal = calibrate::run(&sc, &bar)
                .map_err(|e| CliError::input(format!("calibrate: {e}")))?;
            let rows = experiment_rows(&sc);
            (
                cal,
                format!(
                    "simulated {} plant: design {}, true plant with a {} kg counterweight at ({}, {}, {}) m in {{P}} removed and typical manufacturing variances (seed {})",
                    plant.name(),
                    design.name,
                    CHEN2002_COUNTERWEIGHT.mass,
                    CHEN2002_COUNTERWEIGHT.position_p.x,
                    CHEN2002_COUNTERWEIGHT.position_p.y,
                    CHEN2002_COUNTERWEIGHT.position_p.z,
                    args.seed
                ),
                rows,
            )
        }
    };
    let ctx = ReportContext {
        experiment,
        hexapod: Some(design.clone()),
    };
    // The report directory is all or nothing: built whole in `OUT.tmp-PID`, then swapped in
    // (a kill never leaves new SVGs beside an old summary).
    let s = flexhex_io::output::write_dir_atomic(&args.out, &report_file, |tmp| {
        write_report_with(tmp, &cal, &source, &ctx)
    })?;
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
