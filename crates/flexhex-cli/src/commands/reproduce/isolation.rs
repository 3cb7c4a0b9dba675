//! `flexhex reproduce isolation`: closed-loop vibration isolation on the nonlinear `uw`
//! plant at 5 kHz with the measurement chain's sensor noise and quantization
//! (`sim::ChainConfig` defaults), using the discrete decoupled controller
//! `control::realtime::DecoupledController` built from the similarity decoupler
//! (Chen 2001 eq. 4.15).
//!
//! (a) Dirty box: integral force feedback `K_i(s) = g_i / (s + w_i)` on the decoupled base-force
//! channels; transmissibility from a broadband payload disturbance wrench (`wrench_e`) to the
//! base forces, open vs closed loop, estimated with `frf::h1` (Welch). Design target: 20 dB
//! reduction of the peak `sigma_max` of the transmissibility over the suspension band.
//!
//! (b) Quiet box: not done in this version (`attenuation_db.quiet` is null).

use super::Args;
use crate::error::{CliError, CliResult};
use crate::output::{to_json, write_json};
use crate::plot::{Panel, Series, Style, write_svg};
use flexhex::Vector6;
use flexhex::control::realtime::{ControllerOptions, DecoupledController};
use flexhex::control::{Compensator, log_grid, margins};
use flexhex::decouple::{DecoupleOptions, Method, decouple};
use flexhex::frf::{WelchConfig, h1};
use flexhex::model::{JointSpaceModel, Problem};
use flexhex::reference::UW_STROKE;
use flexhex::sim::{ChainConfig, NonlinearConfig, NonlinearPlant, Plant, PlantInput, PlantOutput};
use num_complex::Complex64;
use rand::SeedableRng;
use rand_distr::{Distribution, StandardNormal};

/// Design target: reduction of the transmissibility peak over the suspension band (dB).
const TARGET_DB: f64 = 20.0;
/// Simulated duration of each run (s).
const DURATION_S: f64 = 16.0;
/// Welch segment length (samples).
const NPERSEG: usize = 4096;
/// Disturbance force std (N) and torque std (N m) of the payload wrench.
const DIST_FORCE: f64 = 0.5;
const DIST_TORQUE: f64 = 0.05;

fn err(e: impl std::fmt::Display) -> CliError {
    CliError::Runtime(format!("reproduce isolation: {e}"))
}

#[derive(serde::Serialize)]
struct ChannelMargin {
    channel: usize,
    suspension_hz: f64,
    gain: f64,
    leak_rad_s: f64,
    gain_margin: f64,
    phase_margin_deg: f64,
    peak_sensitivity: f64,
    /// Every gain crossover [Hz, phase margin deg]: IFF crosses |L| = 1 twice; the lower
    /// crossing has phase near +90 deg (reported as about -90 after wrapping, harmless).
    phase_crossings_hz_deg: Vec<[f64; 2]>,
    /// Smallest angular distance of L to -1 at the gain crossovers (deg): min |PM| over the
    /// crossings (a wrapped -86 deg is a phase of +94 deg, 86 deg away from -180).
    phase_margin_min_deg: f64,
    closed_loop_damping_estimate: f64,
}

#[derive(serde::Serialize)]
struct Attenuation {
    dirty: f64,
    quiet: Option<f64>,
}

#[derive(serde::Serialize)]
struct Table {
    target: &'static str,
    plant: &'static str,
    seed: u64,
    sample_rate_hz: f64,
    duration_s: f64,
    design_target_db: f64,
    band_hz: [f64; 2],
    /// 20 log10(open peak / closed peak) of sigma_max of the transmissibility over the band.
    attenuation_db: Attenuation,
    target_met: bool,
    stable: bool,
    max_stroke_fraction: f64,
    controller_faults: u64,
    max_stroke_fraction_open: f64,
    margins: Vec<ChannelMargin>,
    notes: Vec<String>,
}

struct Run {
    inputs: Vec<Vec<f64>>,
    outputs: Vec<Vec<f64>>,
    max_ext: f64,
    finite: bool,
    faults: u64,
}

fn simulate(
    hex: &flexhex::geometry::Hexapod,
    ctl: Option<&mut DecoupledController<2>>,
    seed: u64,
) -> CliResult<Run> {
    let chain = ChainConfig::default();
    let mut plant = NonlinearPlant::new(hex, NonlinearConfig::default()).map_err(err)?;
    let dt = plant.dt();
    let n = (DURATION_S / dt).round() as usize;
    // f_b is AC-coupled (its static value at home removed, see sim::PlantOutput)
    let f0 = Vector6::zeros();
    let mut rng = rand::rngs::ChaCha8Rng::seed_from_u64(seed);
    // the same disturbance for open and closed loop; sensor noise from a second stream
    let mut noise_rng = rand::rngs::ChaCha8Rng::seed_from_u64(seed ^ 0x5eed);
    let mut input = PlantInput {
        base: plant.rest_base(),
        ..PlantInput::default()
    };
    let mut out = PlantOutput::default();
    let mut inputs: Vec<Vec<f64>> = (0..6).map(|_| Vec::with_capacity(n)).collect();
    let mut outputs: Vec<Vec<f64>> = (0..6).map(|_| Vec::with_capacity(n)).collect();
    let mut max_ext = 0.0f64;
    let mut finite = true;
    let mut ctl = ctl;
    let mut u = Vector6::zeros();
    for _ in 0..n {
        for i in 0..6 {
            let s: f64 = StandardNormal.sample(&mut rng);
            input.wrench_e[i] = s * if i < 3 { DIST_TORQUE } else { DIST_FORCE };
        }
        // DAC
        for i in 0..6 {
            input.f_m[i] = chain.dac.apply(u[i]).0;
        }
        if plant.step(&input, &mut out).is_err() {
            finite = false;
            break;
        }
        // force ADC with noise, static part removed
        let mut y = Vector6::zeros();
        for i in 0..6 {
            let nz: f64 = StandardNormal.sample(&mut noise_rng);
            y[i] = chain
                .force_adc
                .apply(out.f_b[i] + chain.force_noise_rms * nz)
                .0
                - f0[i];
        }
        if let Some(c) = ctl.as_deref_mut() {
            u = c.step(&y);
        }
        for i in 0..6 {
            inputs[i].push(input.wrench_e[i]);
            outputs[i].push(out.f_b[i] - f0[i]);
            max_ext = max_ext.max(out.extension[i].abs());
        }
        if !out.f_b.iter().all(|v| v.is_finite()) {
            finite = false;
            break;
        }
    }
    Ok(Run {
        inputs,
        outputs,
        max_ext,
        finite,
        faults: ctl.map(|c| c.faults()).unwrap_or(0),
    })
}

/// sigma_max of the estimated 6x6 transmissibility per frequency.
fn sigma_curve(run: &Run, rate: f64) -> CliResult<(Vec<f64>, Vec<f64>)> {
    let ins: Vec<&[f64]> = run.inputs.iter().map(|v| v.as_slice()).collect();
    let outs: Vec<&[f64]> = run.outputs.iter().map(|v| v.as_slice()).collect();
    let frf = h1(&ins, &outs, rate, &WelchConfig::new(NPERSEG)).map_err(err)?;
    let mut sig = Vec::with_capacity(frf.freq_hz.len());
    for k in 0..frf.freq_hz.len() {
        let m = nalgebra::DMatrix::<Complex64>::from_fn(6, 6, |i, j| frf.h[i][j][k]);
        let s = if m.iter().all(|z| z.re.is_finite() && z.im.is_finite()) {
            m.singular_values().max()
        } else {
            f64::NAN
        };
        sig.push(s);
    }
    Ok((frf.freq_hz, sig))
}

/// Run the reproduction.
pub fn run(args: &Args) -> CliResult<()> {
    let hex = flexhex::reference::uw();
    let model = JointSpaceModel::new(&hex).map_err(err)?;
    let dec = decouple(
        &model,
        Method::Similarity,
        Problem::Dirty,
        DecoupleOptions::default(),
    )
    .map_err(err)?;
    let v = dec.input_transform;
    let lam_m = v.transpose() * model.mp * v;
    let (k0, b0) = (model.k[(0, 0)], model.b[(0, 0)]);
    let dt = 1.0 / flexhex::sim::UW_SAMPLE_RATE_HZ;
    let mut channels = Vec::with_capacity(6);
    let mut margin_rows = Vec::with_capacity(6);
    let mut wn_all = Vec::new();
    for i in 0..6 {
        let d = lam_m[(i, i)];
        let wn = (k0 / d).sqrt();
        wn_all.push(wn);
        // IFF: closed loop d s^2 + (b + g d) s + k with L = g s /(s^2 + wn^2) (pure
        // integrator); g = wn gives damping about 0.5 (leak wi = wn / 10)
        let g = wn;
        let wi = wn / 10.0;
        let comp = Compensator::iff(g, wi).map_err(err)?;
        let plant_i = |w: f64| {
            let s = Complex64::new(0.0, w);
            d * s * s / (d * s * s + b0 * s + k0)
        };
        let grid = log_grid(wn * 1e-3, wn * 1e3, 4000).map_err(err)?;
        let m = margins(|w| plant_i(w) * comp.freq(w), &grid).map_err(err)?;
        margin_rows.push(ChannelMargin {
            channel: i + 1,
            suspension_hz: wn / (2.0 * std::f64::consts::PI),
            gain: g,
            leak_rad_s: wi,
            gain_margin: m.gain_margin,
            phase_margin_deg: m.phase_margin_deg,
            peak_sensitivity: m.peak_sensitivity,
            phase_margin_min_deg: m
                .phase_margins
                .iter()
                .map(|c| c.margin.abs())
                .fold(f64::INFINITY, f64::min),
            phase_crossings_hz_deg: m
                .phase_margins
                .iter()
                .map(|c| [c.omega / (2.0 * std::f64::consts::PI), c.margin])
                .collect(),
            closed_loop_damping_estimate: (b0 / d + g) / (2.0 * wn),
        });
        channels.push(comp.tustin(dt, None).map_err(err)?);
    }
    let channels: [flexhex::control::discrete::DiscreteCompensator; 6] = channels
        .try_into()
        .map_err(|_| err("six channels expected"))?;
    let mut ctl = DecoupledController::<2>::new(
        &dec.output_transform,
        &dec.input_transform,
        &channels,
        ControllerOptions::default(),
    )
    .map_err(err)?;

    let open = simulate(&hex, None, args.seed)?;
    let closed = simulate(&hex, Some(&mut ctl), args.seed)?;
    let rate = flexhex::sim::UW_SAMPLE_RATE_HZ;
    let (f, s_open) = sigma_curve(&open, rate)?;
    let (_, s_closed) = sigma_curve(&closed, rate)?;
    let two_pi = 2.0 * std::f64::consts::PI;
    let wmin = wn_all.iter().copied().fold(f64::INFINITY, f64::min);
    let wmax = wn_all.iter().copied().fold(0.0, f64::max);
    let band = [0.5 * wmin / two_pi, 2.0 * wmax / two_pi];
    let peak = |s: &[f64]| {
        f.iter()
            .zip(s)
            .filter(|(fk, v)| **fk >= band[0] && **fk <= band[1] && v.is_finite())
            .map(|(_, v)| *v)
            .fold(0.0, f64::max)
    };
    let att = 20.0 * (peak(&s_open) / peak(&s_closed)).log10();
    let stable = closed.finite && closed.faults == 0 && closed.max_ext < UW_STROKE;
    let table = Table {
        target: "isolation",
        plant: "uw nonlinear (RK4, gravity), 5 kHz, ChainConfig default DAC/ADC quantization and force noise",
        seed: args.seed,
        sample_rate_hz: rate,
        duration_s: DURATION_S,
        design_target_db: TARGET_DB,
        band_hz: band,
        attenuation_db: Attenuation {
            dirty: att,
            quiet: None,
        },
        target_met: att >= TARGET_DB,
        stable,
        max_stroke_fraction: closed.max_ext / UW_STROKE,
        controller_faults: closed.faults,
        max_stroke_fraction_open: open.max_ext / UW_STROKE,
        margins: margin_rows,
        notes: vec![
            "dirty box: IFF g/(s + wn/10), g = wn per similarity channel, Tustin at 5 kHz; transmissibility wrench_e -> f_b (6x6 H1, Welch 4096), sigma_max per frequency; attenuation = ratio of band peaks".into(),
            "stable = the closed-loop nonlinear simulation stayed finite, without controller faults and inside the stroke for the whole duration (a finite-duration check, not a proof)".into(),
            "quiet box (b) not done (time box)".into(),
        ],
    };
    std::fs::create_dir_all(&args.out)
        .map_err(|e| CliError::Runtime(format!("--out {}: {e}", args.out.display())))?;
    let keep = |s: &[f64]| -> (Vec<f64>, Vec<f64>) {
        f.iter()
            .zip(s)
            .filter(|(fk, v)| **fk > 0.0 && v.is_finite())
            .map(|(a, b)| (*a, *b))
            .unzip()
    };
    let (xo, yo) = keep(&s_open);
    let (xc, yc) = keep(&s_closed);
    write_svg(
        &args.out.join("isolation_dirty.svg"),
        &[Panel {
            title: "uw dirty box: sigma_max of wrench_e -> f_b transmissibility".into(),
            x_label: "frequency (Hz)".into(),
            y_label: "sigma_max (N per N or N m)".into(),
            log_x: true,
            log_y: true,
            series: vec![
                Series {
                    label: "open loop".into(),
                    x: xo,
                    y: yo,
                    style: Style::Line,
                },
                Series {
                    label: "closed loop (IFF)".into(),
                    x: xc,
                    y: yc,
                    style: Style::Dashed,
                },
            ],
        }],
        900,
        450,
    )?;
    write_json(&args.out.join("isolation.json"), &table)?;
    if args.json {
        println!("{}", to_json(&table)?);
    } else {
        println!(
            "isolation: dirty attenuation {:.1} dB (target {TARGET_DB} dB, met: {}), stable {}, max stroke fraction {:.3}",
            att, table.target_met, stable, table.max_stroke_fraction
        );
        for m in &table.margins {
            println!(
                "  ch {}: {:.2} Hz, GM {:.3e}, min |PM| {:.1} deg, Ms {:.2}",
                m.channel,
                m.suspension_hz,
                m.gain_margin,
                m.phase_margin_min_deg,
                m.peak_sensitivity
            );
        }
        println!("  wrote {}", args.out.display());
    }
    Ok(())
}
