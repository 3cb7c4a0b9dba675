//! `flexhex control --design FILE.toml [--json] [--export FILE.h]`: per-channel loop margins
//! of a decoupled controller design, and its discrete coefficients as a C header, written
//! with the reference C99 step (`flexhex_controller.h`/`.c`, sources in `crates/flexhex-cli/c/`)
//! that runs them exactly as `DecoupledController::step` does.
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

use crate::design_file::{ChannelTable, DesignFile, PerStrut, channel_compensator, matrix6};
use crate::error::{CliError, CliResult};
use crate::output::{rows, to_json, write_atomic};
use flexhex::control::design::closed_loop_poles;
use flexhex::control::{
    AntiWindup, ControllerOptions, DecoupledController, DiscreteCompensator, Margins, margins,
};
use flexhex::{Matrix6, Vector6};
use num_complex::Complex64;
use serde::Serialize;
use std::f64::consts::PI;
use std::path::PathBuf;

/// Most sections per channel in an exported controller.
pub const MAX_SECTIONS: usize = 8;

const TWO_PI: f64 = 2.0 * PI;

/// Arguments of `flexhex control`.
#[derive(clap::Args, Debug)]
pub struct Args {
    /// The controller design (TOML).
    #[arg(long)]
    pub design: PathBuf,
    /// Print JSON instead of a table.
    #[arg(long)]
    pub json: bool,
    /// Write the discrete controller (SOS coefficients, transforms, limits) as a C header,
    /// with the reference C99 step `flexhex_controller.{h,c}` beside it.
    #[arg(long, value_name = "FILE.h")]
    pub export: Option<PathBuf>,
    /// Skew of the disk margins (0: balanced disk, python-control's default; > 0 favours
    /// gain increase, < 0 gain decrease).
    #[arg(long, default_value_t = 0.0, allow_negative_numbers = true)]
    pub skew: f64,
    /// Write the MIMO robustness plot (singular values of L, S, T and the disk margin over
    /// frequency) as SVG.
    #[arg(long, value_name = "FILE.svg")]
    pub plot: Option<PathBuf>,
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
    /// The continuous loop `P_i K_i` as a transfer function (highest power first).
    loop_tf: LoopTf,
}

#[derive(Serialize, Debug)]
struct LoopTf {
    num: Vec<f64>,
    den: Vec<f64>,
}

/// Worst-case disk margins, in output units.
#[derive(Serialize, Debug)]
struct DiskOut {
    alpha: f64,
    frequency_hz: f64,
    gain_margin_db: Option<f64>,
    phase_margin_deg: Option<f64>,
}

impl From<flexhex::control::DiskMargins> for DiskOut {
    fn from(m: flexhex::control::DiskMargins) -> Self {
        let fin = |v: f64| v.is_finite().then_some(v);
        Self {
            alpha: m.alpha,
            frequency_hz: m.omega_alpha / TWO_PI,
            gain_margin_db: fin(m.gain_margin_db),
            phase_margin_deg: fin(m.phase_margin_deg),
        }
    }
}

/// Disk margins of the continuous channel loop `L = diag(P_i K_i)` (the decoupled MIMO loop
/// of the design; the transforms are the decoupler's and leave it diagonal).
#[derive(Serialize, Debug)]
struct DiskReport {
    skew: f64,
    /// Loop-at-a-time: loop `i` broken, the others closed.
    single_loop: Vec<DiskOut>,
    /// All loops perturbed at once (mu upper bound; equals the smallest single-loop
    /// margin for a diagonal loop).
    multi_loop: DiskOut,
    /// The grid (rad/s) of the analysis.
    omega_rad_s: Vec<f64>,
    /// Peak over the grid of sigma_max of S and T (L's peak is not bounded).
    peak_sigma_s: f64,
    peak_sigma_t: f64,
}

#[derive(Serialize, Debug)]
struct Report {
    sample_rate_hz: f64,
    prewarp_hz: Option<f64>,
    channels: Vec<ChannelOut>,
    input_transform: Vec<Vec<f64>>,
    output_transform: Vec<Vec<f64>>,
    u_max: Option<Vec<f64>>,
    disk_margins: Option<DiskReport>,
}

struct Analysed {
    out: ChannelOut,
    discrete: DiscreteCompensator,
    /// `P_i(jw) K_i(jw)` on the grid.
    loop_samples: Vec<Complex64>,
}

fn analyse_channel(
    i: usize,
    ch: &ChannelTable,
    dt: f64,
    prewarp: Option<f64>,
    grid: &[f64],
) -> CliResult<Analysed> {
    let key = format!("channel[{i}]");
    let (plant, k, designed) = channel_compensator(i, ch)?;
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
            loop_tf: {
                let (kn, kd) = k.to_tf();
                LoopTf {
                    num: flexhex::control::poly::poly_mul(&n, &kn),
                    den: flexhex::control::poly::poly_mul(&d, &kd),
                }
            },
        },
        discrete,
        loop_samples: grid.iter().map(|&w| plant.freq(w) * k.freq(w)).collect(),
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

/// The reference C99 step of the exported controller (the twin of
/// [`DecoupledController::step`]), written next to the generated header by `--export`.
pub const C_STEP_HEADER: &str = include_str!("../../c/flexhex_controller.h");
/// The implementation of [`C_STEP_HEADER`].
pub const C_STEP_SOURCE: &str = include_str!("../../c/flexhex_controller.c");
/// File names of the reference C step.
const C_STEP_FILES: [&str; 2] = ["flexhex_controller.h", "flexhex_controller.c"];

/// Write the generated header to `path` and the reference C step beside it, each atomically;
/// on an error nothing of the export is left behind.
fn write_export(path: &std::path::Path, header: &str) -> CliResult<()> {
    let name = path.file_name().and_then(|n| n.to_str()).unwrap_or("");
    if C_STEP_FILES.contains(&name) {
        return Err(CliError::input(format!(
            "--export {}: {name} is the name of the reference C step written beside the header; choose another name",
            path.display()
        )));
    }
    let files = [
        (path.with_file_name(C_STEP_FILES[0]), C_STEP_HEADER),
        (path.with_file_name(C_STEP_FILES[1]), C_STEP_SOURCE),
        (path.to_path_buf(), header),
    ];
    for (k, (p, text)) in files.iter().enumerate() {
        if let Err(e) = write_atomic(p, text.as_bytes()) {
            for (q, _) in &files[..k] {
                let _ = std::fs::remove_file(q);
            }
            return Err(e);
        }
    }
    Ok(())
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
    // Memory estimate per grid point: the 6x6 complex loop, sensitivity and margin
    // responses of every channel kept for the report, rounded up to 8 KiB.
    crate::budget::check_memory("[grid] points", points as u64, 8192, "grid point")?;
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
        write_export(path, &c_header(&origin, &ctl, &nsec, &lim))?;
    }

    let disk = robustness(&analysed, &grid, args.skew, args.plot.as_deref())?;
    let report = Report {
        sample_rate_hz: fs,
        prewarp_hz: cfg.prewarp_hz,
        channels: analysed.into_iter().map(|a| a.out).collect(),
        input_transform: rows(&t_u),
        output_transform: rows(&t_y),
        u_max: u_max.map(|u| u.iter().copied().collect()),
        disk_margins: Some(disk),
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
    if let Some(d) = &r.disk_margins {
        let row = |name: &str, m: &DiskOut| {
            println!(
                "  {name:<10} alpha {:.4} at {:.2} Hz, DGM {} dB, DPM {} deg",
                m.alpha,
                m.frequency_hz,
                opt(m.gain_margin_db, 2),
                opt(m.phase_margin_deg, 2)
            )
        };
        println!("disk margins (skew {}):", d.skew);
        row("multi-loop", &d.multi_loop);
        for (c, m) in r.channels.iter().zip(&d.single_loop) {
            row(&format!("loop {}", c.name), m);
        }
    }
}

/// Disk margins and the sigma plots of the diagonal channel loop.
fn robustness(
    analysed: &[Analysed],
    grid: &[f64],
    skew: f64,
    plot: Option<&std::path::Path>,
) -> CliResult<DiskReport> {
    use flexhex::control::{disk_margins, loop_at_a_time};
    use nalgebra::DMatrix;
    if !skew.is_finite() {
        return Err(CliError::input(format!(
            "--skew must be finite, got {skew}"
        )));
    }
    let n = analysed.len();
    let l: Vec<DMatrix<Complex64>> = (0..grid.len())
        .map(|k| {
            DMatrix::from_diagonal(&nalgebra::DVector::from_iterator(
                n,
                analysed.iter().map(|a| a.loop_samples[k]),
            ))
        })
        .collect();
    let e = |e: flexhex::control::ControlError| CliError::input(format!("disk margins: {e}"));
    let multi = disk_margins(&l, grid, skew).map_err(e)?;
    let single = loop_at_a_time(&l, grid, skew).map_err(e)?;
    let eye = DMatrix::<Complex64>::identity(n, n);
    let sv = |m: &DMatrix<Complex64>| -> CliResult<Vec<f64>> {
        flexhex::lti::freqresp::singular_values(m)
            .map_err(|e| CliError::input(format!("singular values: {e}")))
    };
    let (mut sl, mut ss, mut st) = (Vec::new(), Vec::new(), Vec::new());
    for lk in &l {
        let s = (&eye + lk)
            .try_inverse()
            .ok_or_else(|| CliError::input("I + L is singular on the grid"))?;
        let t = &eye - &s;
        sl.push(sv(lk)?);
        ss.push(sv(&s)?);
        st.push(sv(&t)?);
    }
    let peak = |v: &[Vec<f64>]| v.iter().map(|s| s[0]).fold(0.0, f64::max);
    if let Some(p) = plot {
        use crate::plot::{Panel, Series, write_svg};
        let f: Vec<f64> = grid.iter().map(|w| w / TWO_PI).collect();
        let panel = |title: &str, v: &[Vec<f64>]| Panel {
            title: title.into(),
            x_label: "frequency (Hz)".into(),
            y_label: "singular value".into(),
            log_x: true,
            log_y: true,
            series: vec![
                Series::line("sigma_max", f.clone(), v.iter().map(|s| s[0]).collect()),
                Series {
                    label: "sigma_min".into(),
                    x: f.clone(),
                    y: v.iter().map(|s| s[s.len() - 1]).collect(),
                    style: crate::plot::Style::Dashed,
                },
            ],
        };
        let mut alpha = vec![Series::line("multi-loop", f.clone(), multi.alpha.clone())];
        for (i, c) in single.iter().enumerate() {
            alpha.push(Series {
                label: format!("loop {}", i + 1),
                x: f.clone(),
                y: c.alpha.clone(),
                style: crate::plot::Style::Dashed,
            });
        }
        write_svg(
            p,
            &[
                panel("loop transfer L", &sl),
                panel("sensitivity S = (I + L)^-1", &ss),
                panel("complementary sensitivity T = L (I + L)^-1", &st),
                Panel {
                    title: format!("disk margin alpha (skew {skew})"),
                    x_label: "frequency (Hz)".into(),
                    y_label: "alpha".into(),
                    log_x: true,
                    log_y: true,
                    series: alpha,
                },
            ],
            900,
            320,
        )?;
    }
    Ok(DiskReport {
        skew,
        single_loop: single.iter().map(|c| c.worst().into()).collect(),
        multi_loop: multi.worst().into(),
        omega_rad_s: grid.to_vec(),
        peak_sigma_s: peak(&ss),
        peak_sigma_t: peak(&st),
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn c_step_capacity_matches_the_exported_header() {
        let define = format!("#define FLEXHEX_CTRL_MAX_SECTIONS {MAX_SECTIONS}\n");
        assert!(C_STEP_HEADER.contains(&define), "C header lacks {define}");
        assert!(C_STEP_SOURCE.contains("#include \"flexhex_controller.h\""));
    }
}
