//! `flexhex simulate`: run a plant on an excitation and write a dataset (`fm1..6`, `fb1..6`,
//! `acc1..6`, `time`) through the measurement chain, in the format `identify`, `frf` and
//! `calibrate --data` read; with `--no-gravity --ideal-sensors` (and `--substeps`,
//! `--initial-pose`, `--initial-twist`, `--columns`) a reference simulator. The options are
//! the fields of [`flexhex::sim::SimulateOptions`]; this file only parses and writes.

use crate::args::{HexapodArgs, PlantArg};
use crate::error::{CliError, CliResult};
use flexhex::Vector6;
use flexhex::sim::{ChainConfig, SimSample, SimulateOptions};
use flexhex_io::dataset::{
    ExcitationInfo, PipedRows, RowWriter, excitation_hint, for_each_excitation,
};
use flexhex_io::output::Staged;
use nalgebra::Vector3;
use std::path::PathBuf;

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

/// The names of a column group (`pose` and `twist` are named by component).
fn names(g: &str) -> Vec<String> {
    match g {
        "pose" => ["x", "y", "z", "qw", "qx", "qy", "qz"]
            .map(String::from)
            .to_vec(),
        "twist" => ["vx", "vy", "vz", "wx", "wy", "wz"]
            .map(String::from)
            .to_vec(),
        other => (1..=6).map(|i| format!("{other}{i}")).collect(),
    }
}

/// The values of one output row: `time`, then the groups as listed.
fn row_values(groups: &[&str], s: &SimSample, row: &mut Vec<f64>) {
    let tr = &s.truth;
    row.clear();
    row.push(s.t);
    for g in groups {
        match *g {
            "fb" => row.extend_from_slice(&s.fb),
            "acc" => row.extend_from_slice(&s.acc),
            "fm" => row.extend_from_slice(&s.fm),
            "dl" => row.extend(tr.extension.iter()),
            "ld" => row.extend(tr.extension_rate.iter()),
            "acc_home" => row.extend(tr.acc_fixed.iter()),
            "pose" => {
                let q = tr.rotation_from_home();
                row.extend([tr.chi[3], tr.chi[4], tr.chi[5], q.w, q.i, q.j, q.k]);
            }
            // twist: [v; omega] from [omega; v]
            _ => row.extend([3, 4, 5, 0, 1, 2].map(|i| tr.chi_rate[i])),
        }
    }
}

/// A finished, not yet committed run: its staged outputs, the simulator, what the pass over
/// the excitation found.
struct Done {
    staged: Staged,
    sim: flexhex::sim::Simulator,
    opts: SimulateOptions,
    info: ExcitationInfo,
}

/// Run `flexhex simulate`: one pass over the excitation streams it through the
/// [`flexhex::sim::Simulator`] and the rows out (formatted and written on a second thread,
/// [`flexhex_io::dataset::PipedRows`]) into staged temporaries (data file, NPY sidecar,
/// `--truth`), renamed into place only when the whole run succeeded. The rate (and the NPY
/// row count) the run needs first come from [`excitation_hint`] (lines counted, first and
/// last time parsed); when the pass finds otherwise, or fails, the run is redone as before:
/// a first pass checks the excitation and gives its rate and length, the second streams (so
/// results and messages are those of the two-pass run). Memory does not grow with the
/// record length.
///
/// # Errors
/// Bad arguments or files, a divergence or a non-finite result: [`CliError::Input`] (and no
/// output is left); IO: [`CliError::Runtime`].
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
    let same = |a: &ExcitationInfo, b: &ExcitationInfo| {
        a.rows == b.rows && a.rate_hz.to_bits() == b.rate_hz.to_bits()
    };
    let fast = excitation_hint(&args.excitation).and_then(|h| {
        attempt(&args, &hex, &groups, ext, h)
            .ok()
            .filter(|d| same(&d.info, &h))
    });
    let Done {
        staged,
        sim,
        opts,
        info,
    } = match fast {
        Some(d) => d,
        None => {
            let info = for_each_excitation(&args.excitation, |_| Ok(()))?;
            attempt(&args, &hex, &groups, ext, info)?
        }
    };
    staged.commit()?;
    let s = sim.clips();
    println!(
        "{} samples at {} Hz on the {} plant of {} -> {}; saturation: DAC {}, force ADC {}, accelerometer ADC {}, stroke {} (max |extension| {:.3e} m)",
        sim.samples(),
        info.rate_hz,
        opts.plant.name(),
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

/// One streaming pass at the rate and row count of `info`: the outputs staged, not committed.
/// A writer's error at a row comes before the excitation's or the simulator's error at a
/// later one (the order of a run that writes each row before it steps the next).
fn attempt(
    args: &Args,
    hex: &flexhex::geometry::Hexapod,
    groups: &[&str],
    ext: &str,
    info: ExcitationInfo,
) -> CliResult<Done> {
    let opts = options(args, info.rate_hz)?;
    let sim_err = |e: flexhex::sim::SimError| CliError::input(format!("simulate: {e}"));
    let mut sim = opts.simulator(hex).map_err(sim_err)?;
    let mut cols = vec!["time".to_string()];
    groups.iter().for_each(|g| cols.extend(names(g)));
    let mut staged = Staged::new();
    let mut out = if ext == "npy" {
        let default = groups == ["fb", "acc", "fm"]; // write_npy's sidecar ends in a newline
        RowWriter::npy(
            &mut staged,
            &args.out,
            info.rows,
            &cols,
            info.rate_hz,
            default,
        )?
    } else {
        RowWriter::csv(&mut staged, &args.out, Some(info.rate_hz), &cols)?
    }
    .piped()?;
    let truth_cols: Vec<String> = ["fm", "fb", "acc", "dl"]
        .iter()
        .flat_map(|g| names(g))
        .collect();
    let mut truth = match &args.truth {
        Some(p) => Some(
            RowWriter::csv(
                &mut staged,
                p,
                None,
                &[vec!["time".into()], truth_cols].concat(),
            )?
            .piped()?,
        ),
        None => None,
    };
    let (mut s, mut row) = (SimSample::default(), Vec::with_capacity(cols.len()));
    let pass = for_each_excitation(&args.excitation, |fm| {
        sim.step(fm, &mut s).map_err(sim_err)?;
        row_values(groups, &s, &mut row);
        out.row(&row)?;
        if let Some(w) = truth.as_mut() {
            row_values(&["fm"], &s, &mut row);
            row.extend(
                s.truth
                    .f_b
                    .iter()
                    .chain(&s.truth.acc)
                    .chain(&s.truth.extension),
            );
            w.row(&row)?;
        }
        Ok(())
    });
    let found = match pass {
        Ok(found) => found,
        Err(e) => {
            let first = [Some(out.first_error()), truth.map(PipedRows::first_error)]
                .into_iter()
                .flatten()
                .flatten()
                .min_by_key(|(row, _)| *row);
            return Err(first.map_or(e, |(_, w)| w));
        }
    };
    out.finish()?;
    truth.map(PipedRows::finish).transpose()?;
    Ok(Done {
        staged,
        sim,
        opts,
        info: found,
    })
}
