//! `flexhex transmissibility` and `flexhex compliance`: the 6x6 Cartesian frequency responses
//! from base motion to payload motion and from a payload wrench to payload motion, open loop
//! or closed through a strut loop, with sigma_max and the Frobenius norm per frequency
//! (library: `flexhex::analysis::isolation`).
//!
//! Writes into `--out DIR`: `<verb>.json` (everything), `<verb>.csv` (magnitudes, one column
//! per entry), `<verb>_phase.csv` (phases, degrees) and `<verb>.svg`. Column `T_r{i}_c{j}`
//! (`C_r{i}_c{j}` for compliance) is the entry of output `i` (row) and input `j` (column),
//! both numbered 1..6 in the order `[theta_x, theta_y, theta_z, T_x, T_y, T_z]` (motions) and
//! `[M_x, M_y, M_z, F_x, F_y, F_z]` (wrenches).

use crate::args::HexapodArgs;
use crate::error::{CliError, CliResult};
use flexhex::analysis::isolation::{LoopChoice, LoopSpec, StrutLoop};
use flexhex::analysis::{
    CartesianResponse, compliance, default_band_hz, dvf_default, iff_default, transmissibility,
};
use flexhex::model::JointSpaceModel;
use flexhex_io::design_file::{self, channel_compensator, matrix6};
use flexhex_io::output::{rows, to_json, write_atomic, write_json};
use flexhex_io::plot::{Panel, Series, Style, write_svg};
use nalgebra::Point3;
use serde_json::json;
use std::path::PathBuf;

/// Arguments of `flexhex transmissibility` and `flexhex compliance`.
#[derive(clap::Args, Debug)]
pub struct Args {
    #[command(flatten)]
    hexapod: HexapodArgs,
    /// The loop: `open`; `iff` (decentralized integral force feedback g/(s + w1/10) on the
    /// strut force sensors, default g: the gain of maximum damping of the lowest mode);
    /// `dvf` (decentralized direct velocity feedback f_m = -g l' from relative-velocity
    /// sensors, default g = 2 sqrt(k mu_1) - b: critical damping of the lowest mode); or a
    /// `flexhex control` design TOML with six channels (its compensators, `[transforms]`,
    /// and each channel's plant `output` as the sensor: position = strut extension,
    /// velocity = its rate, acceleration = strut-axis payload acceleration, force = strut
    /// force sensor). Closed loops are also compared with the open loop.
    #[arg(
        long = "loop",
        default_value = "open",
        value_name = "open|iff|dvf|FILE"
    )]
    loop_: String,
    /// Override the IFF gain (rad/s) or DVF gain (N s/m).
    #[arg(long)]
    gain: Option<f64>,
    /// Reference point of the Cartesian motions and wrenches, `X,Y,Z` in {P} (m; default:
    /// the payload centre of mass).
    #[arg(long, value_name = "X,Y,Z")]
    about: Option<String>,
    /// Lowest frequency (Hz; default: a decade below the lowest natural frequency).
    #[arg(long)]
    f_min: Option<f64>,
    /// Highest frequency (Hz; default: a decade above the highest natural frequency).
    #[arg(long)]
    f_max: Option<f64>,
    /// Log-spaced frequencies.
    #[arg(long, default_value_t = 400)]
    points: usize,
    /// Output directory.
    #[arg(long)]
    out: PathBuf,
    /// Print the summary as JSON.
    #[arg(long)]
    json: bool,
}

#[derive(Clone, Copy)]
enum Verb {
    Transmissibility,
    Compliance,
}

impl Verb {
    fn name(self) -> &'static str {
        match self {
            Verb::Transmissibility => "transmissibility",
            Verb::Compliance => "compliance",
        }
    }
    fn letter(self) -> &'static str {
        match self {
            Verb::Transmissibility => "T",
            Verb::Compliance => "C",
        }
    }
}

/// The loop named by `--loop`, with a JSON description.
fn loop_of(args: &Args, model: &JointSpaceModel) -> CliResult<(LoopSpec, serde_json::Value)> {
    let desc = |c: &LoopChoice, kind: &str, unit: &str| {
        json!({ "kind": kind, "gain": c.gain, "gain_unit": unit, "leak_rad_s": c.leak_rad_s,
                "lowest_mode_damping": c.damping, "gain_given": args.gain.is_some() })
    };
    let lib = |e: flexhex::analysis::AnalysisError| {
        CliError::input(format!("--loop {}: {e}", args.loop_))
    };
    match args.loop_.as_str() {
        "open" => {
            if args.gain.is_some() {
                return Err(CliError::input("--gain needs --loop iff or dvf"));
            }
            Ok((LoopSpec::Open, json!({ "kind": "open" })))
        }
        "iff" => {
            let c = iff_default(model, args.gain).map_err(lib)?;
            let d = desc(&c, "iff", "rad/s");
            Ok((LoopSpec::Closed(Box::new(c.strut_loop)), d))
        }
        "dvf" => {
            let c = dvf_default(model, args.gain).map_err(lib)?;
            let d = desc(&c, "dvf", "N s/m");
            Ok((LoopSpec::Closed(Box::new(c.strut_loop)), d))
        }
        path => {
            if args.gain.is_some() {
                return Err(CliError::input("--gain applies to --loop iff or dvf only"));
            }
            let p = PathBuf::from(path);
            let cfg = design_file::read("--loop", &p)?;
            if cfg.channel.len() != 6 {
                return Err(CliError::input(format!(
                    "--loop {path}: a strut loop needs exactly 6 [[channel]] tables, got {}",
                    cfg.channel.len()
                )));
            }
            let mut comps = Vec::with_capacity(6);
            let mut sensors = [flexhex::control::PlantOutput::Force; 6];
            for (i, ch) in cfg.channel.iter().enumerate() {
                let (plant, k, _) = channel_compensator(i, ch)
                    .map_err(|e| CliError::input(format!("--loop {path}: {e}")))?;
                sensors[i] = plant.output;
                comps.push(k);
            }
            let t = cfg.transforms.as_ref();
            let tu = matrix6("transforms.input", &t.and_then(|t| t.input.clone()))?;
            let ty = matrix6("transforms.output", &t.and_then(|t| t.output.clone()))?;
            Ok((
                LoopSpec::Closed(Box::new(StrutLoop {
                    compensators: comps,
                    sensors,
                    input_transform: tu,
                    output_transform: ty,
                })),
                json!({ "kind": "design", "file": path }),
            ))
        }
    }
}

fn csv(letter: &str, r: &CartesianResponse, f: impl Fn(num_complex::Complex64) -> f64) -> String {
    let mut s = String::from("freq_hz");
    for i in 1..=6 {
        for j in 1..=6 {
            s.push_str(&format!(",{letter}_r{i}_c{j}"));
        }
    }
    s.push_str(",sigma_max,frobenius\n");
    for (k, fk) in r.response.freq_hz.iter().enumerate() {
        s.push_str(&format!("{fk:e}"));
        let h = &r.response.h[k];
        for i in 0..6 {
            for j in 0..6 {
                s.push_str(&format!(",{:e}", f(h[(i, j)])));
            }
        }
        s.push_str(&format!(",{:e},{:e}\n", r.sigma_max[k], r.frobenius[k]));
    }
    s
}

fn peak(r: &CartesianResponse) -> [f64; 2] {
    r.sigma_max
        .iter()
        .zip(&r.response.freq_hz)
        .fold(
            [f64::NAN, 0.0],
            |a, (s, f)| if *s > a[1] { [*f, *s] } else { a },
        )
}

fn to_json_response(r: &CartesianResponse) -> serde_json::Value {
    let part = |g: &dyn Fn(num_complex::Complex64) -> f64| -> Vec<Vec<Vec<f64>>> {
        r.response
            .h
            .iter()
            .map(|h| {
                (0..6)
                    .map(|i| (0..6).map(|j| g(h[(i, j)])).collect())
                    .collect()
            })
            .collect()
    };
    json!({
        "re": part(&|z| z.re),
        "im": part(&|z| z.im),
        "sigma_max": r.sigma_max,
        "frobenius": r.frobenius,
        "peak_sigma_max": peak(r),
        "static_gain": r.static_gain.as_ref().map(rows),
        "stable": r.stable,
        "max_pole_real_part": r.poles.iter().map(|p| p.re).fold(f64::NEG_INFINITY, f64::max),
    })
}

fn run_verb(args: Args, verb: Verb) -> CliResult<()> {
    let loaded = args.hexapod.load()?;
    let hex = &loaded.hexapod;
    let model = JointSpaceModel::new(hex).map_err(|e| CliError::input(format!("model: {e}")))?;
    let about = match &args.about {
        Some(s) => crate::args::parse_point("--about", s)?,
        None => Point3::origin(),
    };
    let band = default_band_hz(&model).map_err(|e| CliError::input(format!("modes: {e}")))?;
    let f_min = args.f_min.unwrap_or(band[0]);
    let f_max = args.f_max.unwrap_or(band[1]);
    let freq = flexhex::lti::log_grid_hz(f_min, f_max, args.points).map_err(|e| {
        CliError::input(format!(
            "--f-min {f_min} / --f-max {f_max} / --points {}: {e}",
            args.points
        ))
    })?;
    let (lp, loop_desc) = loop_of(&args, &model)?;
    let compute = |l: &LoopSpec| {
        match verb {
            Verb::Transmissibility => transmissibility(hex, &about, l, &freq),
            Verb::Compliance => compliance(hex, &about, l, &freq),
        }
        .map_err(|e| CliError::input(format!("{}: {e}", verb.name())))
    };
    let r = compute(&lp)?;
    let open = match lp {
        LoopSpec::Open => None,
        LoopSpec::Closed(_) => Some(compute(&LoopSpec::Open)?),
    };
    let modes = model
        .modes()
        .map_err(|e| CliError::input(format!("modes: {e}")))?;
    let name = verb.name();
    let letter = verb.letter();
    let (units_in, units_out) = match verb {
        Verb::Transmissibility => (
            "base motion [rad x3; m x3]",
            "payload motion [rad x3; m x3]",
        ),
        Verb::Compliance => (
            "payload wrench [N m x3; N x3]",
            "payload motion [rad x3; m x3]",
        ),
    };
    let summary = json!({
        "verb": name,
        "hexapod": hex.name,
        "about_p": [about.x, about.y, about.z],
        "loop": loop_desc,
        "index_order": format!("{letter}[k][i][j]: frequency k, output i (row), input j (column); axes [theta_x, theta_y, theta_z, T_x, T_y, T_z], wrench [M_x, M_y, M_z, F_x, F_y, F_z]"),
        "input": units_in,
        "output": units_out,
        "natural_frequencies_hz": modes.natural_frequencies_hz,
        "default_band_hz": band,
        "peak_sigma_max": peak(&r),
        "open_loop_peak_sigma_max": open.as_ref().map(peak),
        "peak_reduction": open.as_ref().map(|o| peak(o)[1] / peak(&r)[1]),
        "stable": r.stable,
        "static_gain": r.static_gain.as_ref().map(rows),
    });
    let doc = json!({
        "summary": summary,
        "freq_hz": freq,
        "response": to_json_response(&r),
        "open_loop": open.as_ref().map(to_json_response),
    });
    std::fs::create_dir_all(&args.out)
        .map_err(|e| CliError::runtime(format!("--out {}: {e}", args.out.display())))?;
    write_json(&args.out.join(format!("{name}.json")), &doc)?;
    write_atomic(
        &args.out.join(format!("{name}.csv")),
        csv(letter, &r, |z| z.norm()).as_bytes(),
    )?;
    write_atomic(
        &args.out.join(format!("{name}_phase.csv")),
        csv(letter, &r, |z| z.arg().to_degrees()).as_bytes(),
    )?;
    let closed_label = |s: &str| match &open {
        Some(_) => format!("{s} ({})", args.loop_),
        None => s.to_string(),
    };
    let mut norms = vec![
        Series::line(closed_label("sigma_max"), freq.clone(), r.sigma_max.clone()),
        Series {
            label: closed_label("Frobenius"),
            x: freq.clone(),
            y: r.frobenius.clone(),
            style: Style::Dashed,
        },
    ];
    if let Some(o) = &open {
        norms.push(Series {
            label: "sigma_max (open loop)".into(),
            x: freq.clone(),
            y: o.sigma_max.clone(),
            style: Style::Markers,
        });
    }
    let diag: Vec<Series> = (0..6)
        .map(|i| {
            let axis = ["Rx", "Ry", "Rz", "x", "y", "z"][i];
            Series::line(
                format!("{letter}_r{0}_c{0} ({axis})", i + 1),
                freq.clone(),
                r.response.h.iter().map(|h| h[(i, i)].norm()).collect(),
            )
        })
        .collect();
    write_svg(
        &args.out.join(format!("{name}.svg")),
        &[
            Panel {
                title: format!("{name} of {}: sigma_max and Frobenius norm", hex.name),
                x_label: "frequency (Hz)".into(),
                y_label: format!("|{letter}|"),
                log_x: true,
                log_y: true,
                series: norms,
            },
            Panel {
                title: format!("{name}: diagonal entries"),
                x_label: "frequency (Hz)".into(),
                y_label: format!("|{letter}_ii|"),
                log_x: true,
                log_y: true,
                series: diag,
            },
        ],
        900,
        420,
    )?;
    if args.json {
        println!("{}", to_json(&summary)?);
    } else {
        let p = peak(&r);
        println!(
            "{name} ({}): peak sigma_max {:.4e} at {:.3} Hz, stable {}",
            args.loop_, p[1], p[0], r.stable
        );
        if let Some(o) = &open {
            let po = peak(o);
            println!(
                "  open loop peak {:.4e} at {:.3} Hz: reduction x{:.2}",
                po[1],
                po[0],
                po[1] / p[1]
            );
        }
        println!("  wrote {}", args.out.display());
    }
    Ok(())
}

/// Run `flexhex transmissibility`.
///
/// # Errors
/// Bad hexapod, loop, point or grid: [`CliError::Input`]; IO: [`CliError::Runtime`].
pub fn run_transmissibility(args: Args) -> CliResult<()> {
    run_verb(args, Verb::Transmissibility)
}

/// Run `flexhex compliance`.
///
/// # Errors
/// As [`run_transmissibility`].
pub fn run_compliance(args: Args) -> CliResult<()> {
    run_verb(args, Verb::Compliance)
}
