//! `flexhex control --design FILE.toml [--json] [--export FILE.h]`: per-channel loop margins
//! of a decoupled controller design, and its discrete coefficients as a C header, written
//! with the reference C99 step (`flexhex_controller.h`/`.c`, sources in `crates/flexhex-io/c/`)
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

use crate::error::{CliError, CliResult};
use flexhex::Vector6;
use flexhex::control::design::closed_loop_poles;
use flexhex::control::{
    AntiWindup, ControllerOptions, DecoupledController, DiscreteCompensator, Margins, margins,
};
use flexhex_io::csource::MAX_SECTIONS;
use flexhex_io::design_file::{ChannelTable, DesignFile, channel_compensator};
use flexhex_io::output::{rows, to_json};
use num_complex::Complex64;
use serde::Serialize;
use std::f64::consts::PI;
use std::path::PathBuf;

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

/// Run `flexhex control`.
///
/// # Errors
/// An unreadable or malformed design, a bad parameter (message names the TOML key):
/// [`CliError::Input`]; IO writing the header: [`CliError::Runtime`].
pub fn run(args: Args) -> CliResult<()> {
    let origin = args.design.display().to_string();
    let cfg: DesignFile = flexhex_io::design_file::read("--design", &args.design)?;
    let d = flexhex_io::design_file::Design::check(&cfg)?;
    // Memory estimate per grid point: the 6x6 complex loop, sensitivity and margin
    // responses of every channel kept for the report, rounded up to 8 KiB.
    crate::budget::check_memory("[grid] points", d.points as u64, 8192, "grid point")?;
    let grid = d.grid_rad_s()?;
    let (fs, dt, prewarp, t_u, t_y, u_max) = (
        d.sample_rate_hz,
        d.dt,
        d.prewarp_rad_s,
        d.t_u,
        d.t_y,
        d.u_max,
    );
    let analysed = cfg
        .channel
        .iter()
        .enumerate()
        .map(|(i, ch)| analyse_channel(i, ch, dt, prewarp, &grid))
        .collect::<CliResult<Vec<_>>>()?;

    // The export's three files and the plot appear only when the whole run succeeded.
    let mut staged = flexhex_io::output::Staged::new();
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
        flexhex_io::csource::stage_controller(
            &mut staged,
            path,
            &flexhex_io::csource::controller_header(&origin, &ctl, &nsec, &lim),
        )?;
    }
    let plot = args.plot.as_deref().map(|p| staged.path(p)).transpose()?;
    let disk = robustness(&analysed, &grid, args.skew, plot.as_deref())?;
    let report = Report {
        sample_rate_hz: fs,
        prewarp_hz: cfg.prewarp_hz,
        channels: analysed.into_iter().map(|a| a.out).collect(),
        input_transform: rows(&t_u),
        output_transform: rows(&t_y),
        u_max: u_max.map(|u| u.iter().copied().collect()),
        disk_margins: Some(disk),
    };
    let json = args.json.then(|| to_json(&report)).transpose()?;
    staged.commit()?;
    if let Some(json) = json {
        println!("{json}");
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
        use flexhex_io::plot::{Panel, Series, write_svg};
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
                    style: flexhex_io::plot::Style::Dashed,
                },
            ],
            bands: Vec::new(),
        };
        let mut alpha = vec![Series::line("multi-loop", f.clone(), multi.alpha.clone())];
        for (i, c) in single.iter().enumerate() {
            alpha.push(Series {
                label: format!("loop {}", i + 1),
                x: f.clone(),
                y: c.alpha.clone(),
                style: flexhex_io::plot::Style::Dashed,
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
                    bands: Vec::new(),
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
