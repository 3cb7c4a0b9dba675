//! `flexhex calibrate`: the main job. Excite -> measure -> identify Mp (SPDE) -> decouple ->
//! validate -> a report directory (`summary.json`, SVG figures, `report.html`).
//!
//! With no arguments it runs the `chen2002-decoupling` scenario on the built-in `uw` preset
//! (design `uw`, true plant with the counterweight removed plus manufacturing variances,
//! nonlinear plant, measurement chain). With `--data FILE` it skips the simulation and
//! calibrates from a measured dataset (channels `fm1..6`, `fb1..6`, `acc1..6`).
//!
//! Any other hexapod gets an experiment derived from its modes (rules in
//! `flexhex::scenario::calibrate::spec`, docs/hexapod-toml.md); each part is set by the
//! `[calibrate]` table of the hexapod TOML or by a flag here (a flag wins).

use crate::args::{HexapodArgs, PlantArg};
use crate::error::{CliError, CliResult};
use crate::progress::Bar;
use flexhex::scenario::calibrate::{self, MeasuredError, MeasuredOptions, Spec};
use flexhex_io::calibrate_report::{
    ReportContext, experiment_rows, measured_rows, simulated_source, title, write_report_with,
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
    /// Sample rate (Hz): of `--data` if the file does not give it; of the simulated
    /// experiment otherwise (default: 5000 for uw, else 40 x the highest mode rounded up to
    /// 1, 2 or 5 x 10^k).
    #[arg(long)]
    pub rate: Option<f64>,
    /// RMS of each voice-coil excitation (N) (default: 4 for uw, else sized so the pilot
    /// run's peaks are 1/4 of the DAC, ADC and stroke ranges).
    #[arg(long, value_name = "N")]
    pub excitation_rms: Option<f64>,
    /// Excitation low-pass cutoff (Hz) (default: 80 for uw, else 2 x the highest mode).
    #[arg(long, value_name = "HZ")]
    pub cutoff: Option<f64>,
    /// Samples of each validation experiment (default: 131072 for uw, else 16 x nperseg).
    #[arg(long)]
    pub validation_samples: Option<usize>,
    /// Counterweight taken off the true plant (kg, 0 for none) (default: 1.5 for uw, else
    /// 12.5 % of the payload mass).
    #[arg(long, value_name = "KG")]
    pub counterweight_mass: Option<f64>,
    /// Counterweight position in {P} relative to the design centre of mass, `x,y,z` (m).
    #[arg(long, value_name = "X,Y,Z", allow_hyphen_values = true)]
    pub counterweight_position: Option<String>,
    /// Scale of the typical manufacturing spread (0 = a perfect plant, 1 = typical, default 1).
    #[arg(long, value_name = "SCALE")]
    pub spread: Option<f64>,
    /// Strut stroke (m) (default: 0.025 in for uw, else 0.5 % of the strut length).
    #[arg(long, value_name = "M")]
    pub stroke: Option<f64>,
    /// DAC half range (N), default 100.
    #[arg(long, value_name = "N")]
    pub dac_range: Option<f64>,
    /// Base-force ADC half range (N), default 200.
    #[arg(long, value_name = "N")]
    pub force_range: Option<f64>,
    /// Accelerometer ADC half range (m/s^2), default 50.
    #[arg(long, value_name = "M/S2")]
    pub acc_range: Option<f64>,
    /// Base-force noise RMS (N), default 0.005.
    #[arg(long, value_name = "N")]
    pub force_noise: Option<f64>,
    /// Accelerometer noise RMS (m/s^2), default 0.002.
    #[arg(long, value_name = "M/S2")]
    pub acc_noise: Option<f64>,
    /// Validation band `LO,HI` (Hz) (default: 30,100 for uw, else 1.5 x the lowest mode to
    /// 2.25 x the highest, the UW band's ratios).
    #[arg(long, value_name = "LO,HI", value_delimiter = ',')]
    pub band: Option<Vec<f64>>,
    /// The studied channel 1..6 of `separation_db` (default: 5 for uw, else the reported
    /// channel the design-V decoupler separates worst).
    #[arg(long)]
    pub channel: Option<usize>,
    /// The reported channels, e.g. `1,2,3` (default all six).
    #[arg(long, value_delimiter = ',')]
    pub channels: Option<Vec<usize>>,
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
    /// Samples of the identification experiment (default: 262144 for uw, else 32 x nperseg).
    #[arg(long)]
    pub samples: Option<usize>,
    /// Welch segment length of the validation FRFs (default: 8192 for uw, else the power of
    /// two giving a resolution of 1/32 of the lowest mode, the UW ratio).
    #[arg(long)]
    pub nperseg: Option<usize>,
    /// Accept a `--data` record with more clipped samples than the limit (0.1 % of a
    /// channel's samples at its extreme values); reported as a warning.
    #[arg(long)]
    pub allow_clipping: bool,
    /// Run a Monte Carlo of N simulated calibrations, experiment i with the seed drawn from
    /// `experiment_rng(--seed, i)`, and write the distribution of the separation per
    /// decoupler and of the Mp error (`sweep.json`, `sweep.csv`) into --out.
    #[arg(long, value_name = "N")]
    pub experiments: Option<usize>,
    /// With --experiments: run only shard K/N (or `slurm`) and write `partial-K-of-N.json`
    /// into --out, for `flexhex merge`.
    #[arg(long, value_name = "K/N|slurm", requires = "experiments")]
    pub shard: Option<String>,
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

/// The parts set by flags.
fn flag_spec(args: &Args) -> CliResult<Spec> {
    use flexhex_io::config::{band, channel_index};
    Ok(Spec {
        rate_hz: if args.data.is_some() { None } else { args.rate },
        excitation_rms_n: args.excitation_rms,
        cutoff_hz: args.cutoff,
        samples: args.samples,
        validation_samples: args.validation_samples,
        nperseg: args.nperseg,
        counterweight_mass: args.counterweight_mass,
        counterweight_position_p: match &args.counterweight_position {
            Some(s) => {
                let p = crate::args::parse_point("--counterweight-position", s)?;
                Some([p.x, p.y, p.z])
            }
            None => None,
        },
        spread_scale: args.spread,
        stroke_m: args.stroke,
        dac_range_n: args.dac_range,
        force_range_n: args.force_range,
        acc_range: args.acc_range,
        force_noise_rms_n: args.force_noise,
        acc_noise_rms: args.acc_noise,
        band_hz: args.band.as_ref().map(|v| band("--band", v)).transpose()?,
        channel: args
            .channel
            .map(|c| channel_index("--channel", c))
            .transpose()?,
        channels: args
            .channels
            .as_ref()
            .map(|cs| {
                cs.iter()
                    .map(|&c| channel_index("--channels", c))
                    .collect::<Result<Vec<_>, _>>()
            })
            .transpose()?,
    })
}

/// Run `flexhex calibrate`.
///
/// # Errors
/// Bad arguments, data or geometry: [`CliError::Input`]; IO: [`CliError::Runtime`].
pub fn run(args: Args) -> CliResult<()> {
    let loaded = args.hexapod.load()?;
    let design = loaded.hexapod;
    let spec = loaded.calibrate.overlay(&flag_spec(&args)?);
    let plant = args.plant.kind();
    if let Some(n) = spec.nperseg.filter(|&n| n < 64) {
        return Err(CliError::input(format!(
            "--nperseg must be at least 64, got {n}"
        )));
    }
    if let Some(n) = args.experiments {
        if args.data.is_some() {
            return Err(CliError::input(
                "--experiments: simulated sweeps only, not with --data",
            ));
        }
        let o =
            flexhex::scenario::calibrate_sweep::Options::new(&design, plant, spec, n, args.seed);
        if let Some(shard) = crate::present::shard::requested(args.shard.as_deref())? {
            return crate::present::shard::run_and_write(&o, shard, &args.out, args.json);
        }
        let r =
            flexhex::scenario::calibrate_sweep::run(&o, &Bar::new(args.json)).map_err(
                |e| match e {
                    flexhex::scenario::ScenarioError::Step { .. } => {
                        CliError::runtime(format!("calibrate: {e}"))
                    }
                    _ => CliError::input(format!("calibrate: {e}")),
                },
            )?;
        return flexhex_io::present::calibrate_sweep::write_outputs(&args.out, args.json, &r);
    }
    let t0 = std::time::Instant::now();
    let bar = Bar::new(args.json);
    let (cal, source, experiment) = match &args.data {
        Some(path) => {
            let ro = flexhex_io::dataset::ReadOptions {
                rate_hz: args.rate,
                map: args.map.clone(),
                ..Default::default()
            };
            let mut opts = MeasuredOptions::for_hexapod(design.clone())
                .map_err(|e| CliError::input(format!("calibrate: {e}")))?;
            opts.nperseg = spec.nperseg;
            opts.allow_clipping = args.allow_clipping;
            if let Some(b) = spec.band_hz {
                opts.band_hz = b;
            }
            if let Some(c) = spec.channel {
                opts.channel = c;
                opts.worst_channel = false;
            }
            if let Some(cs) = &spec.channels {
                opts.channels = cs.clone();
            }
            // Two streaming passes in constant memory (flexhex::scenario::calibrate); a CSV
            // is parsed once (dataset::TwoPass).
            let mut rate = f64::NAN;
            let mut data = flexhex_io::dataset::TwoPass::new(path, &ro);
            let cal = calibrate::run_measured_streaming(&opts, |f| {
                let (summary, r) = data.pass(f)?;
                if !summary.has_fm {
                    return Err(CliError::input(format!(
                        "--data {}: calibration needs the motor forces fm1..fm6 (for the validation FRFs)",
                        path.display()
                    )));
                }
                rate = r;
                Ok(r)
            })
            .map_err(|e| match e {
                MeasuredError::Source(e) => e,
                e => CliError::input(format!("--data {}: {e}", path.display())),
            })?;
            let rows = measured_rows(&cal, cal.samples, rate);
            (cal, format!("measured dataset {}", path.display()), rows)
        }
        None => {
            if let (Some(n), Some(s)) = (spec.nperseg, spec.samples) {
                let min = n.checked_mul(4).ok_or_else(|| {
                    CliError::input(format!("--nperseg {n}: 4 x --nperseg overflows"))
                })?;
                if s < min {
                    return Err(CliError::input(format!(
                        "--samples must be at least 4 x --nperseg = {min}, got {s}"
                    )));
                }
            }
            let sc = spec
                .resolve(&design, plant, args.seed)
                .map_err(|e| CliError::input(format!("calibrate: {e}")))?;
            for (flag, n) in [
                ("--samples", sc.excitation.samples),
                ("--validation-samples", sc.validation_samples),
            ] {
                crate::budget::check_memory(flag, n as u64, CALIBRATE_BYTES_PER_SAMPLE, "sample")?;
            }
            let cal = calibrate::run(&sc, &bar)
                .map_err(|e| CliError::input(format!("calibrate: {e}")))?;
            (cal, simulated_source(&sc, args.seed), experiment_rows(&sc))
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
        hz(cal.band_hz.0),
        hz(cal.band_hz.1),
    );
    for v in &cal.validations {
        println!(
            "  {:<40} {:>6.1} dB   RGA {:.3e}",
            title(v.name),
            v.separation_db,
            v.rga_number
        );
    }
    let list = |c: &[usize]| {
        c.iter()
            .map(|c| (c + 1).to_string())
            .collect::<Vec<_>>()
            .join(",")
    };
    println!(
        "worst of the reported channels {} (dB): {}",
        list(&cal.channels),
        cal.validations
            .iter()
            .map(|v| format!("{} {:.1}", v.name, cal.worst_reported_db(v)))
            .collect::<Vec<_>>()
            .join(", ")
    );
    if let Some(se) = &cal.mp_standard_error {
        println!(
            "Mp standard error (batch means, {} segments): largest entry {:.2e} kg",
            se.segments,
            se.se.amax()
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
        "Welch: nperseg {} ({} averages)",
        cal.welch_nperseg, cal.welch_averages
    );
    for w in &cal.warnings {
        eprintln!("warning: {w}");
    }
    println!(
        "report: {} (finished in {:.1} s)",
        args.out.join("report.html").display(),
        t0.elapsed().as_secs_f64()
    );
    Ok(())
}

/// A frequency for a message: up to four decimals, trailing zeros dropped (`30`, `342.76`).
fn hz(x: f64) -> String {
    let s = format!("{x:.4}");
    let s = s.trim_end_matches('0').trim_end_matches('.');
    s.to_string()
}
