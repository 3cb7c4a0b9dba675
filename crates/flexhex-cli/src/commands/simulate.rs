//! `flexhex simulate`: run a plant on an excitation and write a dataset (`fm1..6`, `fb1..6`,
//! `acc1..6`, `time`) through the measurement chain, in the format `identify`, `frf` and
//! `calibrate --data` read.

use crate::args::{HexapodArgs, PlantArg};
use crate::error::{CliError, CliResult};
use flexhex::sim::{ChainConfig, Experiment, run_experiment_with_truth};
use flexhex_io::dataset::{write_csv, write_npy};
use flexhex_io::output::write_atomic;
use std::path::{Path, PathBuf};

/// Arguments of `flexhex simulate`.
#[derive(clap::Args, Debug)]
pub struct Args {
    #[command(flatten)]
    hexapod: HexapodArgs,
    /// Excitation CSV (`time,fm1..fm6`, as written by `flexhex excite`).
    #[arg(long)]
    excitation: PathBuf,
    /// The plant: nonlinear (rigid body, exact geometry) or linear (ZOH joint-space model).
    #[arg(long, value_enum, default_value_t = PlantArg::Nonlinear)]
    plant: PlantArg,
    /// Seed of the sensor noise.
    #[arg(long, default_value_t = 1)]
    seed: u64,
    /// Output dataset (.csv or .npy with a .npy.json sidecar).
    #[arg(long)]
    out: PathBuf,
    /// Also write the plant's true signals (no sensor noise, no ADC quantization) as CSV:
    /// `time, fm1..6` (the DAC's output, i.e. the applied force), `fb1..6`, `acc1..6`,
    /// `dl1..6` (strut extension, m). For cross-checks such as the FMU test.
    #[arg(long, value_name = "FILE.csv", hide = true)]
    truth: Option<PathBuf>,
}

fn truth_csv(exp: &Experiment) -> CliResult<String> {
    use std::fmt::Write as _;
    let (rec, tr) = (&exp.record, &exp.truth);
    let fm = rec
        .fm
        .as_ref()
        .ok_or_else(|| CliError::runtime("simulate: the applied forces were not recorded"))?;
    let mut s = String::from("time");
    for p in ["fm", "fb", "acc", "dl"] {
        for i in 1..=6 {
            let _ = write!(s, ",{p}{i}");
        }
    }
    s.push('\n');
    for k in 0..rec.len() {
        let _ = write!(s, "{}", rec.t[k]);
        for cols in [fm, &tr.fb, &tr.acc, &tr.extension] {
            for c in cols.iter() {
                let _ = write!(s, ",{}", c[k]);
            }
        }
        s.push('\n');
    }
    Ok(s)
}

/// A six-channel excitation read from CSV: the rate and the channels `fm1..fm6`.
pub struct ExcitationFile {
    /// Sample rate (Hz), from the `time` column.
    pub rate_hz: f64,
    /// Motor force commands, six channels (N).
    pub fm: Vec<Vec<f64>>,
}

/// Read an excitation CSV (header `time,fm1,..,fm6`; `#` comment lines skipped).
///
/// # Errors
/// [`CliError::Input`] naming the file, line and column for missing columns, non-numeric or
/// non-finite cells, ragged rows, too few rows or a non-increasing time.
pub fn read_excitation(path: &Path) -> CliResult<ExcitationFile> {
    let name = path.display();
    let text = std::fs::read_to_string(path)
        .map_err(|e| CliError::input(format!("--excitation {name}: {e}")))?;
    let mut lines = text
        .lines()
        .enumerate()
        .filter(|(_, l)| !l.trim_start().starts_with('#') && !l.trim().is_empty());
    let (_, header) = lines
        .next()
        .ok_or_else(|| CliError::input(format!("--excitation {name}: empty file")))?;
    let cols: Vec<&str> = header.split(',').map(|c| c.trim()).collect();
    let find = |c: &str| {
        cols.iter().position(|h| *h == c).ok_or_else(|| {
            CliError::input(format!(
                "--excitation {name}: missing column {c:?} (header: {header})"
            ))
        })
    };
    let ti = find("time")?;
    let fi: Vec<usize> = (1..=6)
        .map(|i| find(&format!("fm{i}")))
        .collect::<CliResult<_>>()?;
    let mut t = Vec::new();
    let mut fm = vec![Vec::new(); 6];
    for (ln, line) in lines {
        let cells: Vec<&str> = line.split(',').collect();
        if cells.len() != cols.len() {
            return Err(CliError::input(format!(
                "--excitation {name} line {}: {} cells, the header has {}",
                ln + 1,
                cells.len(),
                cols.len()
            )));
        }
        let num = |c: usize| -> CliResult<f64> {
            let v: f64 = cells[c].trim().parse().map_err(|_| {
                CliError::input(format!(
                    "--excitation {name} line {} column {}: {:?} is not a number",
                    ln + 1,
                    cols[c],
                    cells[c]
                ))
            })?;
            if !v.is_finite() {
                return Err(CliError::input(format!(
                    "--excitation {name} line {} column {}: {v} is not finite",
                    ln + 1,
                    cols[c]
                )));
            }
            Ok(v)
        };
        t.push(num(ti)?);
        for (k, &c) in fi.iter().enumerate() {
            fm[k].push(num(c)?);
        }
    }
    if t.len() < 2 {
        return Err(CliError::input(format!(
            "--excitation {name}: needs at least 2 rows, got {}",
            t.len()
        )));
    }
    if let Some(k) = (1..t.len()).find(|&k| t[k] <= t[k - 1]) {
        return Err(CliError::input(format!(
            "--excitation {name}: time does not increase at row {}",
            k + 1
        )));
    }
    let rate_hz = (t.len() - 1) as f64 / (t[t.len() - 1] - t[0]);
    Ok(ExcitationFile { rate_hz, fm })
}

/// Run `flexhex simulate`.
///
/// # Errors
/// Bad arguments or files: [`CliError::Input`]; IO: [`CliError::Runtime`].
pub fn run(args: Args) -> CliResult<()> {
    flexhex_io::output::refuse_same_path(
        &[("--excitation", args.excitation.as_path())],
        &[("--out", args.out.as_path())],
    )?;
    let hex = args.hexapod.load()?.hexapod;
    let ext = args.out.extension().and_then(|e| e.to_str()).unwrap_or("");
    if ext != "csv" && ext != "npy" {
        return Err(CliError::input(format!(
            "--out {}: extension must be .csv or .npy",
            args.out.display()
        )));
    }
    let exc = read_excitation(&args.excitation)?;
    let dt = 1.0 / exc.rate_hz;
    let sim_err = |e: flexhex::sim::SimError| CliError::input(format!("simulate: {e}"));
    let kind = args.plant.kind();
    let mut plant = kind.build(&hex, dt).map_err(sim_err)?;
    let chain = ChainConfig {
        sample_rate_hz: exc.rate_hz,
        ..flexhex::reference::uw_chain()
    };
    let exp =
        run_experiment_with_truth(plant.as_mut(), &exc.fm, &chain, args.seed).map_err(sim_err)?;
    let truth = args.truth.as_ref().map(|_| truth_csv(&exp)).transpose()?;
    let rec = exp.record;
    if ext == "npy" {
        write_npy(&args.out, &rec)?
    } else {
        write_csv(&args.out, &rec)?
    }
    if let (Some(p), Some(text)) = (&args.truth, truth) {
        write_atomic(p, text.as_bytes())?;
    }
    let s = rec.clips.unwrap_or_default();
    println!(
        "{} samples at {} Hz on the {} plant of {} -> {}; saturation: DAC {}, force ADC {}, accelerometer ADC {}, stroke {} (max |extension| {:.3e} m)",
        rec.t.len(),
        exc.rate_hz,
        kind.name(),
        hex.name,
        args.out.display(),
        s.dac.iter().sum::<usize>(),
        s.force_adc.iter().sum::<usize>(),
        s.acc_adc.iter().sum::<usize>(),
        s.stroke_total(),
        s.max_abs_extension_m.iter().copied().fold(0.0, f64::max)
    );
    Ok(())
}
