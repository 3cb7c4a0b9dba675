//! `flexhex simulate`: run a plant on an excitation and write a dataset (`fm1..6`, `fb1..6`,
//! `acc1..6`, `time`) through the measurement chain, in the format `identify`, `frf` and
//! `calibrate --data` read; with `--no-gravity --ideal-sensors` (and `--substeps`,
//! `--initial-pose`, `--initial-twist`, `--columns`) a reference simulator. The options are
//! the fields of [`flexhex::sim::SimulateOptions`]; this file only parses and writes.

use crate::args::{HexapodArgs, PlantArg};
use crate::error::{CliError, CliResult};
use flexhex::Vector6;
use flexhex::sim::{
    ChainConfig, Experiment, ExperimentTruth, PlantInput, PlantOutput, SimulateOptions, simulate,
};
use flexhex_io::dataset::{write_csv, write_npy};
use flexhex_io::output::write_atomic;
use nalgebra::Vector3;
use std::path::{Path, PathBuf};

/// The column groups of `--columns`, in the order of the help text.
const GROUPS: [&str; 8] = ["fb", "acc", "fm", "dl", "ld", "pose", "twist", "acc_home"];
/// Today's dataset columns (`time` is always first).
const DEFAULT_COLUMNS: &str = "fb,acc,fm";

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
    /// Gravity in {U} (m/s^2), nonlinear plant; default 0,0,-9.80665 (its static part is
    /// absorbed by the springs, so home stays the equilibrium); 0,0,0 switches it off.
    #[arg(
        long,
        value_name = "X,Y,Z",
        value_delimiter = ',',
        allow_negative_numbers = true,
        conflicts_with = "no_gravity"
    )]
    gravity: Option<Vec<f64>>,
    /// Switch gravity off (the same as --gravity 0,0,0).
    #[arg(long)]
    no_gravity: bool,
    /// Ideal sensors: bypass the DAC, the sensor noise and the ADCs (no quantization, no
    /// clipping): fm is the excitation as given, fb and acc the plant's true signals. Only
    /// the stroke is still counted.
    #[arg(long)]
    ideal_sensors: bool,
    /// RK4 steps per sample period of the nonlinear plant (default 4: 50 us at 5 kHz).
    #[arg(long, value_name = "N")]
    substeps: Option<usize>,
    /// Initial payload displacement from home, in {B} axes (nonlinear plant): translation
    /// x,y,z (m) of the payload reference point (the origin of {P}, its centre of mass) and
    /// rotation vector rx,ry,rz (rad) about that point, R_bp = exp(r) R_bp,home. Default: home.
    #[arg(
        long,
        value_name = "x,y,z,rx,ry,rz",
        value_delimiter = ',',
        allow_negative_numbers = true
    )]
    initial_pose: Option<Vec<f64>>,
    /// Initial payload twist relative to the base, in {B} axes (nonlinear plant):
    /// centre-of-mass velocity vx,vy,vz (m/s) and angular velocity wx,wy,wz (rad/s).
    /// Default: at rest.
    #[arg(
        long,
        value_name = "vx,vy,vz,wx,wy,wz",
        value_delimiter = ',',
        allow_negative_numbers = true
    )]
    initial_twist: Option<Vec<f64>>,
    /// Output column groups, in this order after `time`: fb (fb1..6, base force N), acc
    /// (acc1..6, strut-axis acceleration m/s^2), fm (fm1..6, applied motor force N), dl
    /// (dl1..6, strut extension l - l0, m), ld (ld1..6, extension rate, m/s), pose (x,y,z
    /// payload displacement from home in {B}, m; qw,qx,qy,qz its rotation from home), twist
    /// (vx,vy,vz, wx,wy,wz relative to the base in {B}, m/s, rad/s), acc_home (acc_home1..6,
    /// joint acceleration along the fixed home strut axes, m/s^2). fb, acc, fm are the
    /// measured (or, with --ideal-sensors, true) signals; the others are the plant's truth.
    #[arg(long, value_name = "LIST", default_value = DEFAULT_COLUMNS)]
    columns: String,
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

/// Read an excitation CSV through the one CSV front end
/// ([`flexhex_io::dataset::read_excitation`]: header with `time` (or a `# rate_hz` comment)
/// and `fm1..fm6`; BOM, quotes and comments as for datasets).
///
/// # Errors
/// [`CliError::Input`] naming the file, row, line and column for missing columns, non-numeric
/// or non-finite cells, ragged rows, too few rows or a non-increasing time.
pub fn read_excitation(path: &Path) -> CliResult<ExcitationFile> {
    let e = flexhex_io::dataset::read_excitation(path)?;
    Ok(ExcitationFile {
        rate_hz: e.rate_hz,
        fm: e.fm,
    })
}

/// Parse `--columns`: the known group names, each at most once.
fn parse_columns(list: &str) -> CliResult<Vec<&'static str>> {
    let mut out: Vec<&'static str> = Vec::new();
    for name in list.split(',').map(str::trim) {
        let g = GROUPS.iter().find(|g| **g == name).ok_or_else(|| {
            CliError::input(format!(
                "--columns: unknown group {name:?} (known: {})",
                GROUPS.join(",")
            ))
        })?;
        if out.contains(g) {
            return Err(CliError::input(format!("--columns: {name:?} given twice")));
        }
        out.push(g);
    }
    Ok(out)
}

/// `N` finite numbers of a comma-separated flag.
fn fixed<const N: usize>(flag: &str, v: &[f64]) -> CliResult<[f64; N]> {
    let a: [f64; N] = v.try_into().map_err(|_| {
        CliError::input(format!(
            "{flag}: expected {N} comma-separated numbers, got {}",
            v.len()
        ))
    })?;
    if let Some((k, x)) = a.iter().enumerate().find(|(_, x)| !x.is_finite()) {
        return Err(CliError::input(format!(
            "{flag}: value {} is {x}, not finite",
            k + 1
        )));
    }
    Ok(a)
}

/// The library options from the flags (the chain of the `uw` preset at the excitation's rate).
fn options(args: &Args, rate_hz: f64) -> CliResult<SimulateOptions> {
    let mut o = SimulateOptions::new(ChainConfig {
        sample_rate_hz: rate_hz,
        ..flexhex::reference::uw_chain()
    });
    o.plant = args.plant.kind();
    o.seed = args.seed;
    o.ideal_sensors = args.ideal_sensors;
    if args.no_gravity {
        o.gravity_u = Some(Vector3::zeros());
    }
    if let Some(g) = &args.gravity {
        o.gravity_u = Some(Vector3::from(fixed::<3>("--gravity", g)?));
    }
    o.substeps = args.substeps;
    if let Some(p) = &args.initial_pose {
        let [x, y, z, rx, ry, rz] = fixed::<6>("--initial-pose", p)?;
        o.initial_chi = Vector6::new(rx, ry, rz, x, y, z);
    }
    if let Some(t) = &args.initial_twist {
        let [vx, vy, vz, wx, wy, wz] = fixed::<6>("--initial-twist", t)?;
        o.initial_chi_rate = Vector6::new(wx, wy, wz, vx, vy, vz);
    }
    Ok(o)
}

/// The truth columns of the groups beyond the record, filled sample by sample.
struct Extra {
    groups: Vec<&'static str>,
    cols: Vec<Vec<f64>>,
}

impl Extra {
    fn names(g: &str) -> Vec<String> {
        let six = |p: &str| (1..=6).map(|i| format!("{p}{i}")).collect();
        match g {
            "pose" => ["x", "y", "z", "qw", "qx", "qy", "qz"]
                .map(String::from)
                .to_vec(),
            "twist" => ["vx", "vy", "vz", "wx", "wy", "wz"]
                .map(String::from)
                .to_vec(),
            other => six(other),
        }
    }

    fn new(groups: &[&'static str], n: usize) -> Self {
        let groups: Vec<&'static str> = groups
            .iter()
            .copied()
            .filter(|g| !matches!(*g, "fb" | "acc" | "fm"))
            .collect();
        let width: usize = groups.iter().map(|g| Self::names(g).len()).sum();
        Self {
            groups,
            cols: (0..width).map(|_| Vec::with_capacity(n)).collect(),
        }
    }

    fn push(&mut self, out: &PlantOutput) {
        let mut c = 0;
        let mut put = |cols: &mut Vec<Vec<f64>>, v: f64| {
            cols[c].push(v);
            c += 1;
        };
        for g in &self.groups {
            match *g {
                "dl" => out.extension.iter().for_each(|&v| put(&mut self.cols, v)),
                "ld" => out
                    .extension_rate
                    .iter()
                    .for_each(|&v| put(&mut self.cols, v)),
                "acc_home" => out.acc_fixed.iter().for_each(|&v| put(&mut self.cols, v)),
                "pose" => {
                    let q = out.rotation_from_home();
                    for v in [out.chi[3], out.chi[4], out.chi[5], q.w, q.i, q.j, q.k] {
                        put(&mut self.cols, v);
                    }
                }
                _ => {
                    // twist: [v; omega] from [omega; v]
                    let r = &out.chi_rate;
                    for v in [r[3], r[4], r[5], r[0], r[1], r[2]] {
                        put(&mut self.cols, v);
                    }
                }
            }
        }
    }
}

/// All output columns in file order: `time`, then the groups as listed.
fn table<'a>(
    rec: &'a flexhex::data::Record,
    groups: &[&'static str],
    extra: &'a Extra,
) -> CliResult<Vec<(String, &'a [f64])>> {
    let mut cols: Vec<(String, &[f64])> = vec![("time".into(), &rec.t)];
    let mut e = extra.cols.iter();
    for g in groups {
        let rec_cols: Option<&[Vec<f64>; 6]> = match *g {
            "fb" => Some(&rec.fb),
            "acc" => Some(&rec.acc),
            "fm" => Some(rec.fm.as_ref().ok_or_else(|| {
                CliError::runtime("simulate: the applied forces were not recorded")
            })?),
            _ => None,
        };
        for (i, name) in Extra::names(g).into_iter().enumerate() {
            let col: &[f64] = match rec_cols {
                Some(c) => &c[i],
                None => e
                    .next()
                    .ok_or_else(|| CliError::runtime("simulate: a truth column is missing"))?,
            };
            cols.push((name, col));
        }
    }
    Ok(cols)
}

/// Write the columns as CSV (the dataset format: `# rate_hz=` comment, header, shortest
/// round-trip values) or NPY with its `.npy.json` sidecar, atomically.
fn write_table(path: &Path, npy: bool, rate_hz: f64, cols: &[(String, &[f64])]) -> CliResult<()> {
    use std::fmt::Write as _;
    let n = cols.first().map_or(0, |c| c.1.len());
    if npy {
        let mut header = format!(
            "{{'descr': '<f8', 'fortran_order': False, 'shape': ({n}, {}), }}",
            cols.len()
        );
        while (10 + header.len() + 1) % 64 != 0 {
            header.push(' ');
        }
        header.push('\n');
        let mut bytes = Vec::with_capacity(10 + header.len() + n * cols.len() * 8);
        bytes.extend_from_slice(b"\x93NUMPY\x01\x00");
        bytes.extend_from_slice(&(header.len() as u16).to_le_bytes());
        bytes.extend_from_slice(header.as_bytes());
        for k in 0..n {
            for (_, c) in cols {
                bytes.extend_from_slice(&c.get(k).copied().unwrap_or(f64::NAN).to_le_bytes());
            }
        }
        let sidecar = serde_json::json!({
            "columns": cols.iter().map(|c| c.0.as_str()).collect::<Vec<_>>(),
            "rate_hz": rate_hz,
        });
        let side = flexhex_io::dataset::sidecar_path(path);
        let text = serde_json::to_string_pretty(&sidecar)
            .map_err(|e| CliError::runtime(format!("{}: {e}", side.display())))?;
        write_atomic(path, &bytes)?;
        return write_atomic(&side, text.as_bytes());
    }
    let mut s = String::with_capacity(n * cols.len() * 20 + 200);
    let _ = writeln!(s, "# rate_hz={rate_hz}");
    let names: Vec<&str> = cols.iter().map(|c| c.0.as_str()).collect();
    s.push_str(&names.join(","));
    s.push('\n');
    for k in 0..n {
        for (j, (_, c)) in cols.iter().enumerate() {
            if j > 0 {
                s.push(',');
            }
            let _ = write!(s, "{}", c.get(k).copied().unwrap_or(f64::NAN));
        }
        s.push('\n');
    }
    write_atomic(path, s.as_bytes())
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
    let groups = parse_columns(&args.columns)?;
    let exc = read_excitation(&args.excitation)?;
    let opts = options(&args, exc.rate_hz)?;
    let sim_err = |e: flexhex::sim::SimError| CliError::input(format!("simulate: {e}"));
    let kind = opts.plant;
    let n = exc.fm.first().map_or(0, Vec::len);
    let mut extra = Extra::new(&groups, n);
    let mut truth = args.truth.as_ref().map(|_| ExperimentTruth::default());
    let record = simulate(
        &hex,
        &exc.fm,
        &opts,
        |_, _: &PlantInput, out: &PlantOutput| {
            extra.push(out);
            if let Some(tr) = truth.as_mut() {
                for i in 0..6 {
                    tr.fb[i].push(out.f_b[i]);
                    tr.acc[i].push(out.acc[i]);
                    tr.acc_fixed[i].push(out.acc_fixed[i]);
                    tr.coriolis[i].push(out.coriolis[i]);
                    tr.extension[i].push(out.extension[i]);
                }
            }
        },
    )
    .map_err(sim_err)?;
    let exp = Experiment {
        record,
        truth: truth.unwrap_or_default(),
    };
    let truth_text = args.truth.as_ref().map(|_| truth_csv(&exp)).transpose()?;
    let rec = exp.record;
    if groups == ["fb", "acc", "fm"] {
        // the dataset writers of identify/frf/calibrate (today's output, byte for byte)
        if ext == "npy" {
            write_npy(&args.out, &rec)?
        } else {
            write_csv(&args.out, &rec)?
        }
    } else {
        let cols = table(&rec, &groups, &extra)?;
        write_table(&args.out, ext == "npy", rec.rate_hz, &cols)?;
    }
    if let (Some(p), Some(text)) = (&args.truth, truth_text) {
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
