//! `flexhex control --design FILE.toml [--json] [--export FILE.h]`: per-channel loop margins
//! of a decoupled controller design, and its discrete coefficients as a C header.
//!
//! The design file (see `tests/data/control/design_example.toml`):
//!
//! ```toml
//! sample_rate_hz = 5000.0
//! prewarp_hz = 100.0            # optional Tustin prewarp frequency
//! [grid]                        # optional analysis grid (defaults: 0.01 Hz .. Nyquist, 4000)
//! f_min_hz = 0.1
//! f_max_hz = 2500.0
//! points = 4000
//! [transforms]                  # optional, default identity: f_m = input u; y = output measured
//! input = [[...6 rows of 6...]]
//! output = [[...]]
//! [limits]                      # optional per-strut command limit, one number or six
//! u_max = 50.0
//! [[channel]]
//! name = "z"
//! plant = { mass = 1.2, damping = 3.0, stiffness = 2.4e4, output = "position" }
//! compensator = [ { type = "pid", kp = 1e4, ki = 1e5, kd = 50.0, tf = 1e-4 },
//!                 { type = "lowpass2", f0_hz = 1000.0, zeta = 0.7 } ]
//! design = { method = "loop_shape", crossover_hz = 80.0, phase_margin_deg = 45.0, pi_ratio = 8.0 }
//! ```
//!
//! Compensator types and keys (frequencies in Hz, as `_hz` says): `gain {k}`,
//! `pid {kp, ki, kd, tf}`, `lead_lag {k, fz_hz, fp_hz}`, `lead {fc_hz, phase_deg}`,
//! `notch {f0_hz, zeta_z, zeta_p}`, `iff {g, fi_hz}`, `dvf {g}`,
//! `filtered_derivative {g, ff_hz}`, `lowpass2 {f0_hz, zeta}`, `integrator {k}`.
//! A channel's optional `design` adds to its listed compensators (kept as the fixed part):
//! `loop_shape {crossover_hz, phase_margin_deg, pi_ratio?}` (lead/lag + PI + gain) or
//! `iff {fi_hz}` (the IFF gain of maximum damping). Plant `output`: `position`, `velocity`,
//! `acceleration`, `force`.
//!
//! Margins are given for the continuous loop `P(jw) K(jw)` and for the sampled loop
//! approximated as `P(jw) ZOH(jw) K_d(e^{jwT})` with `ZOH = (1 - e^{-jwT})/(jwT)`.
//! Errors name the TOML key and exit with status 2.

use crate::error::{CliError, CliResult};
use crate::output::{rows, to_json, write_atomic};
use flexhex::control::design::{closed_loop_poles, iff_max_damping};
use flexhex::control::{
    AntiWindup, ChannelPlant, Compensator, ControllerOptions, DecoupledController,
    DiscreteCompensator, LoopShape, Margins, PlantOutput, margins,
};
use flexhex::{Matrix6, Vector6};
use num_complex::Complex64;
use serde::{Deserialize, Serialize};
use std::f64::consts::PI;
use std::path::PathBuf;

/// Most sections per channel in an exported controller.
pub const MAX_SECTIONS: usize = 8;

/// Arguments of `flexhex control`.
#[derive(clap::Args, Debug)]
pub struct Args {
    /// The controller design (TOML).
    #[arg(long)]
    pub design: PathBuf,
    /// Print JSON instead of a table.
    #[arg(long)]
    pub json: bool,
    /// Write the discrete controller (SOS coefficients, transforms, limits) as a C header.
    #[arg(long, value_name = "FILE.h")]
    pub export: Option<PathBuf>,
}

#[derive(Deserialize, Debug)]
#[serde(deny_unknown_fields)]
struct DesignFile {
    sample_rate_hz: f64,
    prewarp_hz: Option<f64>,
    grid: Option<GridTable>,
    transforms: Option<Transforms>,
    limits: Option<Limits>,
    channel: Vec<ChannelTable>,
}

#[derive(Deserialize, Debug)]
#[serde(deny_unknown_fields)]
struct GridTable {
    f_min_hz: Option<f64>,
    f_max_hz: Option<f64>,
    points: Option<usize>,
}

#[derive(Deserialize, Debug)]
#[serde(deny_unknown_fields)]
struct Transforms {
    input: Option<Vec<Vec<f64>>>,
    output: Option<Vec<Vec<f64>>>,
}

#[derive(Deserialize, Debug)]
#[serde(untagged)]
enum PerStrut {
    One(f64),
    Six(Vec<f64>),
}

#[derive(Deserialize, Debug)]
#[serde(deny_unknown_fields)]
struct Limits {
    u_max: PerStrut,
}

#[derive(Deserialize, Debug)]
#[serde(deny_unknown_fields)]
struct ChannelTable {
    name: Option<String>,
    plant: PlantTable,
    #[serde(default)]
    compensator: Vec<CompSpec>,
    design: Option<DesignSpec>,
}

#[derive(Deserialize, Debug)]
#[serde(deny_unknown_fields)]
struct PlantTable {
    mass: f64,
    damping: f64,
    stiffness: f64,
    output: String,
}

#[derive(Deserialize, Debug, Clone)]
#[serde(tag = "type", rename_all = "snake_case", deny_unknown_fields)]
enum CompSpec {
    Gain {
        k: f64,
    },
    Pid {
        kp: f64,
        ki: f64,
        kd: f64,
        tf: f64,
    },
    LeadLag {
        k: f64,
        fz_hz: f64,
        fp_hz: f64,
    },
    Lead {
        fc_hz: f64,
        phase_deg: f64,
    },
    Notch {
        f0_hz: f64,
        zeta_z: f64,
        zeta_p: f64,
    },
    Iff {
        g: f64,
        fi_hz: f64,
    },
    Dvf {
        g: f64,
    },
    FilteredDerivative {
        g: f64,
        ff_hz: f64,
    },
    Lowpass2 {
        f0_hz: f64,
        zeta: f64,
    },
    Integrator {
        k: f64,
    },
}

#[derive(Deserialize, Debug)]
#[serde(tag = "method", rename_all = "snake_case", deny_unknown_fields)]
enum DesignSpec {
    LoopShape {
        crossover_hz: f64,
        phase_margin_deg: f64,
        pi_ratio: Option<f64>,
    },
    Iff {
        fi_hz: f64,
    },
}

const TWO_PI: f64 = 2.0 * PI;

fn build_comp(key: &str, c: &CompSpec) -> CliResult<Compensator> {
    let r = match c {
        CompSpec::Gain { k } => Compensator::gain(*k),
        CompSpec::Pid { kp, ki, kd, tf } => Compensator::pid(*kp, *ki, *kd, *tf),
        CompSpec::LeadLag { k, fz_hz, fp_hz } => {
            Compensator::lead_lag(*k, TWO_PI * fz_hz, TWO_PI * fp_hz)
        }
        CompSpec::Lead { fc_hz, phase_deg } => {
            Compensator::lead_at(TWO_PI * fc_hz, phase_deg.to_radians())
        }
        CompSpec::Notch {
            f0_hz,
            zeta_z,
            zeta_p,
        } => Compensator::notch(TWO_PI * f0_hz, *zeta_z, *zeta_p),
        CompSpec::Iff { g, fi_hz } => Compensator::iff(*g, TWO_PI * fi_hz),
        CompSpec::Dvf { g } => Compensator::dvf(*g),
        CompSpec::FilteredDerivative { g, ff_hz } => {
            Compensator::filtered_derivative(*g, TWO_PI * ff_hz)
        }
        CompSpec::Lowpass2 { f0_hz, zeta } => Compensator::lowpass2(TWO_PI * f0_hz, *zeta),
        CompSpec::Integrator { k } => Compensator::integrator(*k),
    };
    r.map_err(|e| {
        CliError::input(format!(
            "{key}: {e} (frequencies in the library error are rad/s)"
        ))
    })
}

fn matrix6(key: &str, v: &Option<Vec<Vec<f64>>>) -> CliResult<Matrix6> {
    let Some(rows) = v else {
        return Ok(Matrix6::identity());
    };
    if rows.len() != 6 {
        return Err(CliError::input(format!(
            "{key} must have 6 rows, got {}",
            rows.len()
        )));
    }
    let mut m = Matrix6::zeros();
    for (i, r) in rows.iter().enumerate() {
        if r.len() != 6 {
            return Err(CliError::input(format!(
                "{key}[{i}] must have 6 entries, got {}",
                r.len()
            )));
        }
        for (j, x) in r.iter().enumerate() {
            if !x.is_finite() {
                return Err(CliError::input(format!(
                    "{key}[{i}][{j}] must be finite, got {x}"
                )));
            }
            m[(i, j)] = *x;
        }
    }
    Ok(m)
}

/// Margins in output units (Hz, dB).
#[derive(Serialize, Debug)]
struct MarginsOut {
    gain_margin_db: Option<f64>,
    phase_crossover_hz: Option<f64>,
    phase_margin_deg: Option<f64>,
    gain_crossover_hz: Option<f64>,
    peak_sensitivity: f64,
    peak_sensitivity_hz: f64,
    bandwidth_hz: Option<f64>,
}

impl From<&Margins> for MarginsOut {
    fn from(m: &Margins) -> Self {
        let fin = |v: f64| v.is_finite().then_some(v);
        Self {
            gain_margin_db: fin(m.gain_margin_db()),
            phase_crossover_hz: m.phase_crossover.map(|w| w / TWO_PI),
            phase_margin_deg: fin(m.phase_margin_deg),
            gain_crossover_hz: m.gain_crossover.map(|w| w / TWO_PI),
            peak_sensitivity: m.peak_sensitivity,
            peak_sensitivity_hz: m.peak_sensitivity_omega / TWO_PI,
            bandwidth_hz: m.bandwidth.map(|w| w / TWO_PI),
        }
    }
}

#[derive(Serialize, Debug)]
struct ChannelOut {
    name: String,
    continuous: MarginsOut,
    sampled: MarginsOut,
    closed_loop_stable: bool,
    slowest_closed_loop_pole: Option<[f64; 2]>,
    designed: Option<String>,
    sos: Vec<[f64; 6]>,
}

#[derive(Serialize, Debug)]
struct Report {
    sample_rate_hz: f64,
    prewarp_hz: Option<f64>,
    channels: Vec<ChannelOut>,
    input_transform: Vec<Vec<f64>>,
    output_transform: Vec<Vec<f64>>,
    u_max: Option<Vec<f64>>,
}

fn plant_of(key: &str, p: &PlantTable) -> CliResult<ChannelPlant> {
    let output = match p.output.as_str() {
        "position" => PlantOutput::Position,
        "velocity" => PlantOutput::Velocity,
        "acceleration" => PlantOutput::Acceleration,
        "force" => PlantOutput::Force,
        o => {
            return Err(CliError::input(format!(
                "{key}.output: unknown {o:?}; one of position, velocity, acceleration, force"
            )));
        }
    };
    ChannelPlant::new(p.mass, p.damping, p.stiffness, output)
        .map_err(|e| CliError::input(format!("{key}: {e}")))
}

struct Analysed {
    out: ChannelOut,
    discrete: DiscreteCompensator,
}

fn analyse_channel(
    i: usize,
    ch: &ChannelTable,
    dt: f64,
    prewarp: Option<f64>,
    grid: &[f64],
) -> CliResult<Analysed> {
    let key = format!("channel[{i}]");
    let plant = plant_of(&format!("{key}.plant"), &ch.plant)?;
    let parts = ch
        .compensator
        .iter()
        .enumerate()
        .map(|(j, c)| build_comp(&format!("{key}.compensator[{j}]"), c))
        .collect::<CliResult<Vec<_>>>()?;
    let fixed = Compensator::product(parts.iter());
    let (k, designed) = match &ch.design {
        None => (fixed, None),
        Some(DesignSpec::LoopShape {
            crossover_hz,
            phase_margin_deg,
            pi_ratio,
        }) => {
            let d = LoopShape::design(
                |w| plant.freq(w),
                TWO_PI * crossover_hz,
                *phase_margin_deg,
                *pi_ratio,
                &fixed,
            )
            .map_err(|e| CliError::input(format!("{key}.design (loop_shape): {e}")))?;
            (
                d.compensator,
                Some(format!(
                    "loop_shape: crossover {crossover_hz} Hz, phase margin {phase_margin_deg} deg, lead {:.2} deg",
                    d.lead_phase_deg
                )),
            )
        }
        Some(DesignSpec::Iff { fi_hz }) => {
            let d = iff_max_damping(&plant, TWO_PI * fi_hz)
                .map_err(|e| CliError::input(format!("{key}.design (iff): {e}")))?;
            (
                d.compensator.then(&fixed),
                Some(format!(
                    "iff: gain {:.6e}, max damping ratio {:.4}",
                    d.gain, d.damping
                )),
            )
        }
    };
    if k.sections.len() > MAX_SECTIONS {
        return Err(CliError::input(format!(
            "{key}.compensator: {} second-order sections, at most {MAX_SECTIONS}",
            k.sections.len()
        )));
    }
    let discrete = k
        .tustin(dt, prewarp)
        .map_err(|e| CliError::input(format!("{key}: discretization: {e}")))?;
    let cont = margins(|w| plant.freq(w) * k.freq(w), grid)
        .map_err(|e| CliError::input(format!("{key}: margins: {e}")))?;
    let zoh = |w: f64| {
        let x = Complex64::new(0.0, w * dt);
        (1.0 - (-x).exp()) / x
    };
    let sampled = margins(|w| plant.freq(w) * zoh(w) * discrete.freq(w), grid)
        .map_err(|e| CliError::input(format!("{key}: sampled margins: {e}")))?;
    let (n, d) = plant.to_tf();
    let poles = closed_loop_poles((&n, &d), &k)
        .map_err(|e| CliError::input(format!("{key}: closed-loop poles: {e}")))?;
    let stable = poles.iter().all(|p| p.re < 0.0);
    let slowest = poles
        .iter()
        .max_by(|a, b| a.re.total_cmp(&b.re))
        .map(|p| [p.re, p.im]);
    let sos = discrete
        .sections
        .iter()
        .map(|s| [s.b[0], s.b[1], s.b[2], s.a[0], s.a[1], s.a[2]])
        .collect();
    Ok(Analysed {
        out: ChannelOut {
            name: ch.name.clone().unwrap_or_else(|| format!("{}", i + 1)),
            continuous: (&cont).into(),
            sampled: (&sampled).into(),
            closed_loop_stable: stable,
            slowest_closed_loop_pole: slowest,
            designed,
            sos,
        },
        discrete,
    })
}

fn c_array(name: &str, m: &Matrix6) -> String {
    let mut s = format!("static const double {name}[6][6] = {{\n");
    for i in 0..6 {
        let row: Vec<String> = (0..6).map(|j| format!("{:.17e}", m[(i, j)])).collect();
        s.push_str(&format!("    {{{}}},\n", row.join(", ")));
    }
    s.push_str("};\n");
    s
}

/// The C header of a six-channel design (sections in the real-time execution order of
/// [`DecoupledController`]: identity padding first, the slowest section last).
fn c_header(
    origin: &str,
    ctl: &DecoupledController<MAX_SECTIONS>,
    nsec: &[usize; 6],
    u_max: &Vector6,
) -> String {
    let mut s = format!(
        "/* flexhex decoupled controller from {origin}, generated by flexhex {}.\n \
         * u = sat(FLEXHEX_CTRL_INPUT_TRANSFORM * K(z) * FLEXHEX_CTRL_OUTPUT_TRANSFORM * (r - y)).\n \
         * FLEXHEX_CTRL_SOS[channel][section] = {{b0, b1, b2, 1, a1, a2}} (scipy sos layout),\n \
         * H(z) = (b0 + b1 z^-1 + b2 z^-2) / (1 + a1 z^-1 + a2 z^-2), direct form II transposed;\n \
         * unused sections are identity {{1,0,0,1,0,0}} and come first. Anti-windup: the last\n \
         * section of each channel is updated with T_u^-1 sat(T_u v) (see flexhex::control::realtime).\n \
         * FLEXHEX_CTRL_U_MAX: per-strut limit (HUGE_VAL: none). */\n\
         #ifndef FLEXHEX_CONTROLLER_H\n#define FLEXHEX_CONTROLLER_H\n\n\
         #define FLEXHEX_CTRL_CHANNELS 6\n#define FLEXHEX_CTRL_MAX_SECTIONS {MAX_SECTIONS}\n\n\
         static const double FLEXHEX_CTRL_DT = {:.17e};\n",
        env!("CARGO_PKG_VERSION"),
        ctl.dt()
    );
    s.push_str(&format!(
        "static const int FLEXHEX_CTRL_NSECTIONS[6] = {{{}}};\n",
        nsec.iter()
            .map(|n| n.to_string())
            .collect::<Vec<_>>()
            .join(", ")
    ));
    let lim: Vec<String> = u_max
        .iter()
        .map(|v| {
            if v.is_finite() {
                format!("{v:.17e}")
            } else {
                "HUGE_VAL".into()
            }
        })
        .collect();
    s.push_str(&format!(
        "static const double FLEXHEX_CTRL_U_MAX[6] = {{{}}};\n",
        lim.join(", ")
    ));
    s.push_str(&format!(
        "static const double FLEXHEX_CTRL_SOS[6][{MAX_SECTIONS}][6] = {{\n"
    ));
    for ch in 0..6 {
        s.push_str("    {\n");
        if let Some(secs) = ctl.channel_sections(ch) {
            for sec in secs {
                let v = [sec.b[0], sec.b[1], sec.b[2], sec.a[0], sec.a[1], sec.a[2]];
                let t: Vec<String> = v.iter().map(|x| format!("{x:.17e}")).collect();
                s.push_str(&format!("        {{{}}},\n", t.join(", ")));
            }
        }
        s.push_str("    },\n");
    }
    s.push_str("};\n\n");
    s.push_str(&c_array(
        "FLEXHEX_CTRL_INPUT_TRANSFORM",
        ctl.input_transform(),
    ));
    s.push('\n');
    s.push_str(&c_array(
        "FLEXHEX_CTRL_OUTPUT_TRANSFORM",
        ctl.output_transform(),
    ));
    s.push_str("\n#endif\n");
    if s.contains("HUGE_VAL") {
        s = s.replacen(
            "#define FLEXHEX_CONTROLLER_H\n",
            "#define FLEXHEX_CONTROLLER_H\n\n#include <math.h>\n",
            1,
        );
    }
    s
}

/// Run `flexhex control`.
///
/// # Errors
/// An unreadable or malformed design, a bad parameter (message names the TOML key):
/// [`CliError::Input`]; IO writing the header: [`CliError::Runtime`].
pub fn run(args: Args) -> CliResult<()> {
    let origin = args.design.display().to_string();
    let text = std::fs::read_to_string(&args.design)
        .map_err(|e| CliError::input(format!("--design {origin}: cannot read: {e}")))?;
    let cfg: DesignFile =
        toml::from_str(&text).map_err(|e| CliError::input(format!("--design {origin}: {e}")))?;
    let fs = cfg.sample_rate_hz;
    if !(fs.is_finite() && fs > 0.0) {
        return Err(CliError::input(format!(
            "sample_rate_hz must be positive and finite, got {fs}"
        )));
    }
    let dt = 1.0 / fs;
    let prewarp = cfg.prewarp_hz.map(|f| TWO_PI * f);
    if let Some(f) = cfg.prewarp_hz
        && !(f.is_finite() && f > 0.0 && f < fs / 2.0)
    {
        return Err(CliError::input(format!(
            "prewarp_hz must lie in (0, sample_rate_hz/2 = {}), got {f}",
            fs / 2.0
        )));
    }
    if cfg.channel.is_empty() || cfg.channel.len() > 6 {
        return Err(CliError::input(format!(
            "channel: give 1 to 6 [[channel]] tables, got {}",
            cfg.channel.len()
        )));
    }
    let g = cfg.grid.as_ref();
    let f_min = g.and_then(|g| g.f_min_hz).unwrap_or(0.01);
    let f_max = g.and_then(|g| g.f_max_hz).unwrap_or(0.999 * fs / 2.0);
    let points = g.and_then(|g| g.points).unwrap_or(4000);
    let grid = flexhex::lti::log_grid_rad(TWO_PI * f_min, TWO_PI * f_max, points).map_err(|e| {
        CliError::input(format!(
            "grid (f_min_hz = {f_min}, f_max_hz = {f_max}, points = {points}): {e}"
        ))
    })?;
    let t_u = matrix6(
        "transforms.input",
        &cfg.transforms.as_ref().and_then(|t| t.input.clone()),
    )?;
    let t_y = matrix6(
        "transforms.output",
        &cfg.transforms.as_ref().and_then(|t| t.output.clone()),
    )?;
    let u_max = match cfg.limits.as_ref().map(|l| &l.u_max) {
        None => None,
        Some(PerStrut::One(v)) => Some(Vector6::repeat(*v)),
        Some(PerStrut::Six(v)) => {
            if v.len() != 6 {
                return Err(CliError::input(format!(
                    "limits.u_max must be one number or a list of 6, got a list of {}",
                    v.len()
                )));
            }
            Some(Vector6::from_column_slice(v))
        }
    };
    if let Some(u) = &u_max
        && let Some((i, v)) = u
            .iter()
            .enumerate()
            .find(|(_, v)| !(v.is_finite() && **v > 0.0))
    {
        return Err(CliError::input(format!(
            "limits.u_max[{i}] (strut {}) must be positive and finite, got {v}",
            i + 1
        )));
    }
    let analysed = cfg
        .channel
        .iter()
        .enumerate()
        .map(|(i, ch)| analyse_channel(i, ch, dt, prewarp, &grid))
        .collect::<CliResult<Vec<_>>>()?;

    if let Some(path) = &args.export {
        let discrete: Vec<DiscreteCompensator> =
            analysed.iter().map(|a| a.discrete.clone()).collect();
        let chans: [DiscreteCompensator; 6] = discrete.try_into().map_err(|v: Vec<_>| {
            CliError::input(format!(
                "--export needs exactly 6 [[channel]] tables, got {}",
                v.len()
            ))
        })?;
        let nsec: [usize; 6] = std::array::from_fn(|i| chans[i].sections.len());
        let lim = u_max.unwrap_or_else(|| Vector6::repeat(f64::INFINITY));
        let ctl = DecoupledController::<MAX_SECTIONS>::new(
            &t_y,
            &t_u,
            &chans,
            ControllerOptions {
                u_max: lim,
                anti_windup: AntiWindup::SaturatedFeedback,
            },
        )
        .map_err(|e| CliError::input(format!("controller (transforms, limits): {e}")))?;
        write_atomic(path, c_header(&origin, &ctl, &nsec, &lim).as_bytes())?;
    }

    let report = Report {
        sample_rate_hz: fs,
        prewarp_hz: cfg.prewarp_hz,
        channels: analysed.into_iter().map(|a| a.out).collect(),
        input_transform: rows(&t_u),
        output_transform: rows(&t_y),
        u_max: u_max.map(|u| u.iter().copied().collect()),
    };
    if args.json {
        println!("{}", to_json(&report)?);
    } else {
        print_table(&report);
    }
    Ok(())
}

fn opt(v: Option<f64>, prec: usize) -> String {
    v.map_or("-".into(), |x| format!("{x:.prec$}"))
}

fn print_table(r: &Report) {
    println!(
        "decoupled controller at {} Hz{}",
        r.sample_rate_hz,
        r.prewarp_hz
            .map_or(String::new(), |f| format!(", Tustin prewarp {f} Hz"))
    );
    println!(
        "{:<8} {:>6} {:>9} {:>10} {:>9} {:>10} {:>6} {:>9} {:>9} {:>9}  stable",
        "channel",
        "loop",
        "GM [dB]",
        "f_180 [Hz]",
        "PM [deg]",
        "f_c [Hz]",
        "Ms",
        "BW [Hz]",
        "sampled",
        "PM_s"
    );
    for c in &r.channels {
        let m = &c.continuous;
        println!(
            "{:<8} {:>6} {:>9} {:>10} {:>9} {:>10} {:>6.2} {:>9} {:>9} {:>9}  {}",
            c.name,
            "",
            opt(m.gain_margin_db, 2),
            opt(m.phase_crossover_hz, 2),
            opt(m.phase_margin_deg, 2),
            opt(m.gain_crossover_hz, 2),
            m.peak_sensitivity,
            opt(m.bandwidth_hz, 2),
            opt(c.sampled.gain_margin_db, 2),
            opt(c.sampled.phase_margin_deg, 2),
            if c.closed_loop_stable { "yes" } else { "NO" }
        );
        if let Some(d) = &c.designed {
            println!("         designed: {d}");
        }
    }
}
