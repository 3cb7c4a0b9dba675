//! `flexhex mvs modes|inverse|simulate|track`: the 6-DOF micro-vibration simulator of
//! Yang 2016 (library module `flexhex::mvs`; the experiments are in `flexhex::scenario`:
//! `yang2016_modes`, `yang2016_fig8`, `mvs_runs`, `mvs_tracking`).
//!
//! Coordinates in every input and output of this verb are Yang's order
//! `[x, y, z, gamma, beta, alpha]` (m, rad; from home), as in the paper; axis labels
//! `ax, ay, az, arx, ary, arz`. The library's `to_flexhex` converts to flexhex's
//! `[angular; linear]` order elsewhere.

use crate::error::{CliError, CliResult};
use crate::progress::Bar;
use flexhex::Vector6;
use flexhex::mvs::control::GainScaling;
use flexhex::mvs::spectrum::RefPoint;
use flexhex::mvs::{LengthPolicy, Mechanism, MvsParams};
use flexhex::reference::yang2016;
use flexhex::scenario::mvs_runs::{
    ForceSamples, RefSample, inverse_forces, sample_reference, simulate_forces,
};
use flexhex::scenario::mvs_tracking::{self, ControllerKind, RobustChoice};
use flexhex::scenario::{ScenarioError, yang2016_fig8, yang2016_modes};
use flexhex_io::output::{to_json, write_atomic, write_json};
use flexhex_io::present::mvs::{
    fig8_json, fig8_svg, modes_json, modes_svg, print_fig8, print_modes, print_table4, table4_json,
    track_svgs,
};
use serde_json::json;
use std::path::PathBuf;

/// Arguments of `flexhex mvs`.
#[derive(clap::Args, Debug)]
pub struct Args {
    #[command(subcommand)]
    cmd: Sub,
}

#[derive(clap::Subcommand, Debug)]
enum Sub {
    /// Linearized modes about home vs the FEM body modes of Fig. 6.
    Modes(ModesArgs),
    /// Inverse dynamics: actuator forces F1..F6 (N) along a trajectory (CSV).
    Inverse(InverseArgs),
    /// Forward simulation: Sec. 5 co-simulation (default) or given forces.
    Simulate(SimulateArgs),
    /// Track the Table 3 acceleration spectrum with the robust PI controller (Table 4).
    Track(TrackArgs),
}

/// Parameter overrides shared by the subcommands.
#[derive(clap::Args, Debug, Clone, Default)]
struct ParamArgs {
    /// Override the platform inertia (kg m^2): IXX,IYY,IZZ (Table 2: 0.3314,0.3125,0.6571,
    /// which violates Ixx + Iyy >= Izz).
    #[arg(
        long,
        value_delimiter = ',',
        allow_hyphen_values = true,
        value_name = "IXX,IYY,IZZ"
    )]
    platform_inertia: Option<Vec<f64>>,
    /// Keep d0 of Table 1 and solve the height instead of keeping H (see the module doc).
    #[arg(long)]
    keep_actuator_length: bool,
}

impl ParamArgs {
    /// Yang 2016's parameters with the overrides applied, validated.
    fn params(&self) -> CliResult<MvsParams> {
        let mut p = yang2016::params();
        if let Some(v) = &self.platform_inertia {
            if v.len() != 3 {
                return Err(CliError::input(format!(
                    "--platform-inertia: expected 3 values, got {}",
                    v.len()
                )));
            }
            p.platform_inertia = nalgebra::Vector3::new(v[0], v[1], v[2]);
        }
        if self.keep_actuator_length {
            p.length_policy = LengthPolicy::KeepActuatorLength;
        }
        p.validate()
            .map_err(|e| CliError::input(format!("mvs parameters: {e}")))?;
        Ok(p)
    }

    /// The plant mechanism.
    fn mechanism(&self) -> CliResult<Mechanism> {
        Mechanism::new(&self.params()?).map_err(|e| CliError::input(format!("mvs: {e}")))
    }
}

#[derive(clap::Args, Debug)]
struct ModesArgs {
    #[command(flatten)]
    params: ParamArgs,
    /// Print JSON.
    #[arg(long)]
    json: bool,
    /// Also write DIR/modes.json and DIR/modes.svg.
    #[arg(long)]
    out: Option<PathBuf>,
    /// Write DIR/index.html: the simulator in 3-D with each mode shape animated.
    #[arg(long, value_name = "DIR")]
    report: Option<PathBuf>,
}

#[derive(clap::Args, Debug)]
struct InverseArgs {
    #[command(flatten)]
    params: ParamArgs,
    /// Trajectory CSV with a header and 19 columns: time, q1..q6, qd1..qd6, qdd1..qdd6
    /// (Yang's order, SI). Default: the Sec. 5 trajectory from rest over 1 s at 1 ms.
    #[arg(long)]
    trajectory: Option<PathBuf>,
    /// Output CSV `time,F1,...,F6` (N, along d3_i).
    #[arg(long)]
    out: PathBuf,
    /// Print a JSON summary.
    #[arg(long)]
    json: bool,
}

#[derive(clap::Args, Debug)]
struct SimulateArgs {
    #[command(flatten)]
    params: ParamArgs,
    /// Forces CSV with a header and 7 columns `time,F1..F6` (N), linearly interpolated; the
    /// simulation starts at home from rest. Default: the Sec. 5 co-simulation (inverse
    /// dynamics of the Sec. 5 trajectory every 1 ms fed to the forward dynamics).
    #[arg(long)]
    forces: Option<PathBuf>,
    /// RK4 step (s).
    #[arg(long, default_value_t = 1e-4)]
    dt: f64,
    /// Do not record the trajectory (timing runs). Accepted; the trajectory is recorded.
    #[arg(long)]
    no_record: bool,
    /// Print JSON.
    #[arg(long)]
    json: bool,
    /// Write DIR/simulate.csv (time, q1..q6, qdd1..qdd6) and DIR/simulate.json.
    #[arg(long)]
    out: Option<PathBuf>,
}

#[derive(clap::Args, Debug)]
struct TrackArgs {
    #[command(flatten)]
    params: ParamArgs,
    #[command(flatten)]
    track: TrackFlags,
    /// Print JSON.
    #[arg(long)]
    json: bool,
    /// Write DIR/table4.json and the SVG figures.
    #[arg(long)]
    out: Option<PathBuf>,
}

/// `--controller`.
#[derive(clap::ValueEnum, Debug, Clone, Copy)]
enum ControllerArg {
    /// The CTC-based robust PI controller (eqs. 69-73).
    RobustPi,
    /// Computed torque with PD feedback (eqs. 63-65).
    Ctc,
}

/// `--robust`.
#[derive(clap::ValueEnum, Debug, Clone, Copy)]
enum RobustArg {
    /// K_r sat(r/phi) with the boundary layer of --layer-bandwidth-hz.
    BoundaryLayer,
    /// K_r sgn(r) as printed in eq. (73).
    Sign,
    /// No robust term (K_r = 0).
    None,
}

/// `--gain-scaling`.
#[derive(clap::ValueEnum, Debug, Clone, Copy)]
enum ScalingArg {
    /// F_q = F_m + M^ (K_P r + K_i int r) + tau_r (K_P in 1/s, K_i in 1/s^2).
    ModelInertia,
    /// Eq. (72) as printed (K_P in N s/m, K_i in N/m).
    Absolute,
}

/// Settings of a Table 3 tracking run (`flexhex::scenario::mvs_tracking::Options`).
#[derive(clap::Args, Debug, Clone)]
struct TrackFlags {
    /// Controller.
    #[arg(long, value_enum, default_value = "robust-pi")]
    controller: ControllerArg,
    /// K_i = K_P = diag(K) of the robust PI (Sec. 6.3 final: 6672).
    #[arg(long, default_value_t = yang2016::FINAL_GAIN, allow_hyphen_values = true)]
    gain: f64,
    /// Robust term.
    #[arg(long, value_enum, default_value = "boundary-layer")]
    robust: RobustArg,
    /// Units of K_P, K_i. See the library doc of `flexhex::mvs::control` ("Gain units").
    #[arg(long, value_enum, default_value = "model-inertia")]
    gain_scaling: ScalingArg,
    /// Closed-loop bandwidth of the boundary layer, omega_bl / 2 pi (Hz): the layer width is
    /// phi_i = K_r / (omega_bl M^_ii). Default: the balance condition of a constant boundary
    /// layer, omega_bl = Lambda (Slotine & Li 1991, Ch. 7, sliding control with a boundary layer), so the layer adds the slope
    /// Lambda M^ to K_P and does not change the PI design.
    #[arg(long)]
    layer_bandwidth_hz: Option<f64>,
    /// Offset of the controller model's mass properties and stiffness (0.25 = +25 %).
    #[arg(long, default_value_t = yang2016::MODEL_OFFSET, allow_hyphen_values = true)]
    offset: f64,
    /// Controller sample rate (Hz).
    #[arg(long, default_value_t = 100_000.0)]
    sample_rate: f64,
    /// Simulated time (s); the spectrum uses the last whole second (or the last half).
    #[arg(long, default_value_t = 2.0)]
    duration: f64,
}

impl TrackFlags {
    fn options(&self, params: MvsParams) -> mvs_tracking::Options {
        mvs_tracking::Options {
            params,
            controller: match self.controller {
                ControllerArg::RobustPi => ControllerKind::RobustPi,
                ControllerArg::Ctc => ControllerKind::Ctc,
            },
            gain: self.gain,
            robust: match self.robust {
                RobustArg::BoundaryLayer => RobustChoice::BoundaryLayer,
                RobustArg::Sign => RobustChoice::Sign,
                RobustArg::None => RobustChoice::None,
            },
            gain_scaling: match self.gain_scaling {
                ScalingArg::ModelInertia => GainScaling::ModelInertia,
                ScalingArg::Absolute => GainScaling::Absolute,
            },
            layer_bandwidth_hz: self.layer_bandwidth_hz,
            offset: self.offset,
            sample_rate_hz: self.sample_rate,
            duration_s: self.duration,
        }
    }
}

/// Run `flexhex mvs`.
pub fn run(args: Args) -> CliResult<()> {
    match args.cmd {
        Sub::Modes(a) => run_modes(a),
        Sub::Inverse(a) => run_inverse(a),
        Sub::Simulate(a) => run_simulate(a),
        Sub::Track(a) => run_track(a),
    }
}

/// A library error as an input error, keeping its message.
fn lib(e: ScenarioError) -> CliError {
    CliError::input(e.to_string())
}

fn run_modes(a: ModesArgs) -> CliResult<()> {
    let c = yang2016_modes::compare(&a.params.params()?).map_err(lib)?;
    let j = modes_json(&c);
    if let Some(dir) = &a.report {
        let s = flexhex_io::view3d::mvs_scene("Yang 2016 6-MVS", &a.params.mechanism()?, &c.modes)
            .map_err(|e| CliError::input(format!("--report: {e}")))?;
        let page = flexhex_io::view3d::mvs_page(&c, &s);
        write_atomic(&dir.join("index.html"), page.as_bytes())?;
    }
    if let Some(dir) = &a.out {
        write_json(&dir.join("modes.json"), &j)?;
        modes_svg(&dir.join("modes.svg"), &c.modes.natural_frequencies_hz)?;
    }
    if a.json {
        println!("{}", to_json(&j)?);
    } else {
        for s in &c.warnings {
            crate::error::eprint_line(&format!("warning: {s}"));
        }
        print_modes(&c);
    }
    Ok(())
}

fn v6(r: &[f64]) -> Vector6 {
    Vector6::from_fn(|i, _| r[i])
}

fn run_inverse(a: InverseArgs) -> CliResult<()> {
    let m = a.params.mechanism()?;
    let samples: Vec<RefSample> = match &a.trajectory {
        Some(p) => flexhex_io::tables::read_numeric_csv(p, 19)?
            .into_iter()
            .map(|r| RefSample {
                t: r[0],
                point: RefPoint {
                    q: v6(&r[1..7]),
                    qd: v6(&r[7..13]),
                    qdd: v6(&r[13..19]),
                },
            })
            .collect(),
        None => sample_reference(&yang2016::sec5_trajectory(), 1000, 1e-3),
    };
    let forces = inverse_forces(&m, &samples).map_err(lib)?;
    let mut csv_out = String::from("time,F1,F2,F3,F4,F5,F6\n");
    let mut peak = Vector6::zeros();
    for (s, f) in samples.iter().zip(&forces) {
        peak = peak.zip_map(f, |p, x| p.max(x.abs()));
        csv_out.push_str(&format!("{}", s.t));
        for x in f.iter() {
            csv_out.push_str(&format!(",{x:.12e}"));
        }
        csv_out.push('\n');
    }
    write_atomic(&a.out, csv_out.as_bytes())?;
    let j = json!({"rows": samples.len(), "out": a.out.display().to_string(),
                   "peak_force_n": peak.as_slice()});
    if a.json {
        println!("{}", to_json(&j)?);
    } else {
        println!(
            "wrote {} rows to {}; peak |F_i| (N): {:.4?}",
            samples.len(),
            a.out.display(),
            peak.as_slice()
        );
    }
    Ok(())
}

fn run_simulate(a: SimulateArgs) -> CliResult<()> {
    let p = a.params.params()?;
    let m = Mechanism::new(&p).map_err(|e| CliError::input(format!("mvs: {e}")))?;
    if !(a.dt.is_finite() && a.dt > 0.0) {
        return Err(CliError::input(format!("--dt {} must be positive", a.dt)));
    }
    let Some(path) = &a.forces else {
        let o = yang2016_fig8::Options {
            params: p.clone(),
            ..yang2016_fig8::Options::default()
        };
        let t0 = std::time::Instant::now();
        let r = yang2016_fig8::run(&o, &Bar::new(true)).map_err(lib)?;
        let j = fig8_json(&o, &r, t0.elapsed().as_secs_f64());
        if let Some(dir) = &a.out {
            write_json(&dir.join("simulate.json"), &j)?;
            fig8_svg(&dir.join("fig8.svg"), &r.cosimulation)?;
        }
        if a.json {
            println!("{}", to_json(&j)?);
        } else {
            print_fig8("Sec. 5 co-simulation, max |error| / peak per axis:", &r);
        }
        return Ok(());
    };
    let data = flexhex_io::tables::read_numeric_csv(path, 7)?;
    let forces = ForceSamples::new(
        data.iter().map(|r| r[0]).collect(),
        data.iter().map(|r| v6(&r[1..7])).collect(),
    )
    .map_err(lib)?;
    let (t_start, t_end) = forces.span();
    let t0 = std::time::Instant::now();
    let run = simulate_forces(&m, &forces, a.dt).map_err(lib)?;
    let wall = t0.elapsed().as_secs_f64();
    let mut out = String::from("time,q1,q2,q3,q4,q5,q6,qdd1,qdd2,qdd3,qdd4,qdd5,qdd6\n");
    for ((t, q), qdd) in run.time.iter().zip(&run.q).zip(&run.qdd) {
        out.push_str(&format!("{t}"));
        for v in q.iter().chain(qdd.iter()) {
            out.push_str(&format!(",{v:.12e}"));
        }
        out.push('\n');
    }
    let steps = run.steps;
    let j = json!({"steps": steps, "dt": a.dt, "final_q": run.final_state.q.as_slice(),
                   "wall_time_s": wall, "real_time_factor": (t_end - t_start) / wall});
    if let Some(dir) = &a.out {
        write_atomic(&dir.join("simulate.csv"), out.as_bytes())?;
        write_json(&dir.join("simulate.json"), &j)?;
    }
    if a.json {
        println!("{}", to_json(&j)?);
    } else {
        println!(
            "{steps} RK4 steps of {} s: {:.3} s wall ({:.1}x real time)",
            a.dt,
            wall,
            (t_end - t_start) / wall
        );
    }
    Ok(())
}

fn run_track(a: TrackArgs) -> CliResult<()> {
    let p = a.params.params()?;
    let w: Vec<String> = p.warnings().iter().map(|w| w.to_string()).collect();
    let o = a.track.options(p);
    let r = mvs_tracking::run(&o, &Bar::new(true)).map_err(lib)?;
    let mut j = table4_json(&o, &r.outcome);
    j["warnings"] = json!(w);
    if let Some(dir) = &a.out {
        write_json(&dir.join("table4.json"), &j)?;
        track_svgs(dir, &r, o.sample_rate_hz)?;
    }
    if a.json {
        println!("{}", to_json(&j)?);
    } else {
        print_table4(&r.outcome);
    }
    Ok(())
}
