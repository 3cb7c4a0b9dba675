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
//! (b) Quiet box: a broadband translational base acceleration (white, with a weak
//! second-order drift restoring term so that the base stays near its rest pose; the twist and
//! pose are its exact constant-acceleration integrals, consistent with the plant's
//! extrapolation) drives the base. The payload strut-axis accelerometers (`PlantOutput::acc`,
//! with `ChainConfig` accelerometer noise and ADC) feed, through the quiet similarity
//! decoupler, a per-channel leaky integrator to absolute velocity with direct velocity
//! feedback (skyhook), `K_i(s) = c_i / (s + w_i)`, `c_i` set for a closed-loop channel damping
//! ratio of [`QUIET_ZETA`]. Transmissibility from the 3 base accelerations to the 6 payload
//! strut-axis accelerations (true signals), `sigma_max` per frequency, open vs closed loop.
//! Design target: 20 dB reduction of the band peak (the suspension resonances).

use super::Args;
use crate::error::{CliError, CliResult};
use crate::output::{to_json, write_json};
use crate::plot::{Panel, Series, Style, write_svg};
use flexhex::Vector6;
use flexhex::control::realtime::{ControllerOptions, DecoupledController};
use flexhex::control::{Compensator, margins};
use flexhex::decouple::{DecoupleOptions, Method, decouple};
use flexhex::frf::{WelchConfig, h1};
use flexhex::lti::log_grid_rad as log_grid;
use flexhex::model::{JointSpaceModel, Problem};
use flexhex::reference::UW_STROKE;
use flexhex::sim::{NonlinearConfig, NonlinearPlant, Plant, PlantInput, PlantOutput};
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
/// Base acceleration std per translational axis (m/s^2), white at 5 kHz.
const BASE_ACC: f64 = 0.5;
/// Drift restoring natural frequency of the base motion (Hz), far below the suspension.
const BASE_DRIFT_HZ: f64 = 0.2;
/// Closed-loop channel damping ratio of the skyhook design.
const QUIET_ZETA: f64 = 0.7;

fn err(e: impl std::fmt::Display) -> CliError {
    CliError::Runtime(format!("reproduce isolation: {e}"))
}

/// Stability margins of one channel's loop `L = P_i K_i`.
#[derive(serde::Serialize)]
struct LoopFigures {
    gain_margin: f64,
    phase_margin_deg: f64,
    peak_sensitivity: f64,
    /// Every gain crossover [Hz, phase margin deg]: IFF crosses |L| = 1 twice; the lower
    /// crossing has phase near +90 deg (reported as about -90 after wrapping, harmless).
    phase_crossings_hz_deg: Vec<[f64; 2]>,
    /// Smallest angular distance of L to -1 at the gain crossovers (deg): min |PM| over the
    /// crossings (a wrapped -86 deg is a phase of +94 deg, 86 deg away from -180).
    phase_margin_min_deg: f64,
}

/// The margins of `plant * comp` on a log grid of 4000 points over `wn * 1e-3 .. wn * 1e3`.
fn loop_figures(
    plant: impl Fn(f64) -> Complex64,
    comp: &Compensator,
    wn: f64,
) -> CliResult<LoopFigures> {
    let grid = log_grid(wn * 1e-3, wn * 1e3, 4000).map_err(err)?;
    let m = margins(|w| plant(w) * comp.freq(w), &grid).map_err(err)?;
    let two_pi = 2.0 * std::f64::consts::PI;
    Ok(LoopFigures {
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
            .map(|c| [c.omega / two_pi, c.margin])
            .collect(),
    })
}

/// The discrete decoupled controller of `dec` with the six channel compensators (Tustin at
/// `dt`).
fn decoupled_controller(
    dec: &flexhex::decouple::Decoupler,
    comps: &[Compensator],
    dt: f64,
) -> CliResult<DecoupledController<2>> {
    let channels = comps
        .iter()
        .map(|c| c.tustin(dt, None).map_err(err))
        .collect::<CliResult<Vec<_>>>()?;
    let channels: [flexhex::control::discrete::DiscreteCompensator; 6] = channels
        .try_into()
        .map_err(|_| err("six channels expected"))?;
    DecoupledController::<2>::new(
        &dec.output_transform,
        &dec.input_transform,
        &channels,
        ControllerOptions::default(),
    )
    .map_err(err)
}

#[derive(serde::Serialize)]
struct ChannelMargin {
    channel: usize,
    suspension_hz: f64,
    gain: f64,
    leak_rad_s: f64,
    #[serde(flatten)]
    figures: LoopFigures,
    closed_loop_damping_estimate: f64,
}

#[derive(serde::Serialize)]
struct QuietChannel {
    channel: usize,
    suspension_hz: f64,
    open_loop_damping: f64,
    skyhook_gain_n_s_per_m: f64,
    leak_rad_s: f64,
    #[serde(flatten)]
    figures: LoopFigures,
}

#[derive(serde::Serialize)]
struct Quiet {
    design_target_db: f64,
    target_met: bool,
    /// 20 log10 of the band peaks of sigma_max (base accel -> payload strut-axis accel).
    attenuation_db: f64,
    /// sigma_max at the open-loop peak frequency, open over closed (dB).
    attenuation_at_open_peak_db: f64,
    open_peak: [f64; 2],
    closed_peak: [f64; 2],
    base_acc_std_m_s2: f64,
    stable: bool,
    max_stroke_fraction: f64,
    max_stroke_fraction_open: f64,
    max_command_n: f64,
    controller_faults: u64,
    margins: Vec<QuietChannel>,
}

#[derive(serde::Serialize)]
struct Attenuation {
    dirty: f64,
    quiet: Option<f64>,
}

/// Attenuation at each distinct suspension mode of the linear decoupled design:
/// `[mode Hz, Hz of the open-loop peak in the window, dB]`, the dB being 20 log10 of the
/// open over the closed peak of sigma_max within +-[`MODE_WINDOW`] of the mode (the
/// nonlinear plant's resonances sit within a few % of the linear ones).
#[derive(serde::Serialize)]
struct ModeAttenuation {
    dirty: Vec<[f64; 3]>,
    quiet: Vec<[f64; 3]>,
    /// Smallest of all the above (dB).
    min_db: f64,
    /// Relative half-width of the window around each mode.
    window: f64,
}

/// Relative half-width of the window of [`ModeAttenuation`].
const MODE_WINDOW: f64 = 0.1;

/// See [`ModeAttenuation`]: modes closer than 2 % count once.
fn mode_attenuation(f: &[f64], open: &[f64], closed: &[f64], modes_hz: &[f64]) -> Vec<[f64; 3]> {
    let mut modes = modes_hz.to_vec();
    modes.sort_by(f64::total_cmp);
    modes.dedup_by(|b, a| (*b - *a).abs() < 0.02 * *a);
    modes
        .iter()
        .filter_map(|&fm| {
            let win = |s: &[f64]| {
                f.iter()
                    .zip(s)
                    .filter(|(fk, v)| (**fk - fm).abs() <= MODE_WINDOW * fm && v.is_finite())
                    .map(|(fk, v)| (*fk, *v))
                    .fold(None, |acc: Option<(f64, f64)>, x| match acc {
                        Some(a) if a.1 >= x.1 => Some(a),
                        _ => Some(x),
                    })
            };
            let (fo, o) = win(open)?;
            let (_, c) = win(closed)?;
            Some([fm, fo, 20.0 * (o / c).log10()])
        })
        .collect()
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
    /// Open over closed sigma_max at each suspension mode, both boxes.
    attenuation_at_modes_db: ModeAttenuation,
    target_met: bool,
    stable: bool,
    max_stroke_fraction: f64,
    controller_faults: u64,
    max_stroke_fraction_open: f64,
    margins: Vec<ChannelMargin>,
    quiet: Quiet,
    notes: Vec<String>,
}

struct Run {
    inputs: Vec<Vec<f64>>,
    outputs: Vec<Vec<f64>>,
    max_ext: f64,
    finite: bool,
    faults: u64,
    max_u: f64,
}

/// Quiet box run: base acceleration in, payload strut-axis accelerations out.
fn simulate_quiet(
    hex: &flexhex::geometry::Hexapod,
    ctl: Option<&mut DecoupledController<2>>,
    seed: u64,
) -> CliResult<Run> {
    let chain = flexhex::reference::uw_chain();
    let mut plant = NonlinearPlant::new(hex, NonlinearConfig::default()).map_err(err)?;
    let dt = plant.dt();
    let n = (DURATION_S / dt).round() as usize;
    let mut rng = rand::rngs::ChaCha8Rng::seed_from_u64(seed ^ 0xba5e);
    let mut noise_rng = rand::rngs::ChaCha8Rng::seed_from_u64(seed ^ 0xacc);
    let rest = plant.rest_base();
    let mut input = PlantInput {
        base: rest,
        ..PlantInput::default()
    };
    let mut out = PlantOutput::default();
    let mut inputs: Vec<Vec<f64>> = (0..3).map(|_| Vec::with_capacity(n)).collect();
    let mut outputs: Vec<Vec<f64>> = (0..6).map(|_| Vec::with_capacity(n)).collect();
    let (mut max_ext, mut max_u) = (0.0f64, 0.0f64);
    let mut finite = true;
    let mut ctl = ctl;
    let mut u = Vector6::zeros();
    let wd = 2.0 * std::f64::consts::PI * BASE_DRIFT_HZ;
    // base translation p, velocity v (rest-relative, {U} axes)
    let mut p = nalgebra::Vector3::<f64>::zeros();
    let mut v = nalgebra::Vector3::<f64>::zeros();
    for _ in 0..n {
        let mut a = nalgebra::Vector3::<f64>::zeros();
        for j in 0..3 {
            let w: f64 = StandardNormal.sample(&mut rng);
            a[j] = BASE_ACC * w - 2.0 * 0.7 * wd * v[j] - wd * wd * p[j];
        }
        input.base.pose = rest.pose;
        input.base.pose.translation.vector += p;
        input.base.twist = Vector6::zeros();
        input.base.accel = Vector6::zeros();
        for j in 0..3 {
            input.base.twist[3 + j] = v[j];
            input.base.accel[3 + j] = a[j];
        }
        for i in 0..6 {
            input.f_m[i] = chain.dac.apply(u[i]).0;
            max_u = max_u.max(input.f_m[i].abs());
        }
        if plant.step(&input, &mut out).is_err() {
            finite = false;
            break;
        }
        // constant-acceleration integration over the period, as the plant extrapolates
        p += v * dt + a * (0.5 * dt * dt);
        v += a * dt;
        let mut y = Vector6::zeros();
        for i in 0..6 {
            let nz: f64 = StandardNormal.sample(&mut noise_rng);
            y[i] = chain.acc_adc.apply(out.acc[i] + chain.acc_noise_rms * nz).0;
        }
        if let Some(c) = ctl.as_deref_mut() {
            u = c.step(&y);
        }
        for j in 0..3 {
            inputs[j].push(a[j]);
        }
        for (o, v) in outputs.iter_mut().zip(out.acc.iter()) {
            o.push(*v);
        }
        max_ext = max_ext.max(out.extension.amax());
        if !out.acc.iter().all(|x| x.is_finite()) {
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
        max_u,
    })
}

fn simulate(
    hex: &flexhex::geometry::Hexapod,
    ctl: Option<&mut DecoupledController<2>>,
    seed: u64,
) -> CliResult<Run> {
    let chain = flexhex::reference::uw_chain();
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
        max_u: 0.0,
    })
}

/// sigma_max of the estimated 6x6 transmissibility per frequency.
fn sigma_curve(run: &Run, rate: f64) -> CliResult<(Vec<f64>, Vec<f64>)> {
    let ins: Vec<&[f64]> = run.inputs.iter().map(|v| v.as_slice()).collect();
    let outs: Vec<&[f64]> = run.outputs.iter().map(|v| v.as_slice()).collect();
    let frf = h1(&ins, &outs, rate, &WelchConfig::new(NPERSEG)).map_err(err)?;
    let mut sig = Vec::with_capacity(frf.freq_hz.len());
    for k in 0..frf.freq_hz.len() {
        let m =
            nalgebra::DMatrix::<Complex64>::from_fn(outs.len(), ins.len(), |i, j| frf.h[i][j][k]);
        let s = if m.iter().all(|z| z.re.is_finite() && z.im.is_finite()) {
            m.singular_values().max()
        } else {
            f64::NAN
        };
        sig.push(s);
    }
    Ok((frf.freq_hz, sig))
}

/// A log-log panel of an open-loop (line) and a closed-loop (dashed) `sigma_max` curve over
/// `f` (Hz), dropping non-positive frequencies and non-finite values.
fn open_closed_panel(
    title: &str,
    y_label: &str,
    closed_label: &str,
    f: &[f64],
    open: &[f64],
    closed: &[f64],
) -> Panel {
    let keep = |s: &[f64]| -> (Vec<f64>, Vec<f64>) {
        f.iter()
            .zip(s)
            .filter(|(fk, v)| **fk > 0.0 && v.is_finite())
            .map(|(a, b)| (*a, *b))
            .unzip()
    };
    let (xo, yo) = keep(open);
    let (xc, yc) = keep(closed);
    Panel {
        title: title.into(),
        x_label: "frequency (Hz)".into(),
        y_label: y_label.into(),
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
                label: closed_label.into(),
                x: xc,
                y: yc,
                style: Style::Dashed,
            },
        ],
    }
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
        margin_rows.push(ChannelMargin {
            channel: i + 1,
            suspension_hz: wn / (2.0 * std::f64::consts::PI),
            gain: g,
            leak_rad_s: wi,
            figures: loop_figures(plant_i, &comp, wn)?,
            closed_loop_damping_estimate: (b0 / d + g) / (2.0 * wn),
        });
        channels.push(comp);
    }
    let mut ctl = decoupled_controller(&dec, &channels, dt)?;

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
    // ---- (b) quiet box: skyhook DVF on the quiet similarity channels ----
    let qdec = decouple(
        &model,
        Method::Similarity,
        Problem::Quiet,
        DecoupleOptions::default(),
    )
    .map_err(err)?;
    let qv = qdec.input_transform;
    let qlam = qdec.output_transform * model.mp * qv;
    let mut qchannels = Vec::with_capacity(6);
    let mut qrows = Vec::with_capacity(6);
    for i in 0..6 {
        let d = qlam[(i, i)];
        let wn = (k0 / d).sqrt();
        let zeta0 = b0 / (2.0 * (k0 * d).sqrt());
        // closed-loop channel d s^2 + (b + c) s + k: c = 2 zeta sqrt(k d) - b
        let c = (2.0 * QUIET_ZETA * (k0 * d).sqrt() - b0).max(0.0);
        let wi = wn / 10.0;
        // leaky integrator acc -> velocity, times the skyhook gain: c / (s + wi)
        let comp = Compensator::from_biquad(
            flexhex::control::Biquad::new([0.0, 0.0, c], [0.0, 1.0, wi]).map_err(err)?,
        );
        let plant_i = |w: f64| {
            let s = Complex64::new(0.0, w);
            s * s / (d * s * s + b0 * s + k0)
        };
        qrows.push(QuietChannel {
            channel: i + 1,
            suspension_hz: wn / (2.0 * std::f64::consts::PI),
            open_loop_damping: zeta0,
            skyhook_gain_n_s_per_m: c,
            leak_rad_s: wi,
            figures: loop_figures(plant_i, &comp, wn)?,
        });
        qchannels.push(comp);
    }
    let mut qctl = decoupled_controller(&qdec, &qchannels, dt)?;
    let qopen = simulate_quiet(&hex, None, args.seed)?;
    let qclosed = simulate_quiet(&hex, Some(&mut qctl), args.seed)?;
    let (qf, q_open) = sigma_curve(&qopen, rate)?;
    let (_, q_closed) = sigma_curve(&qclosed, rate)?;
    let peak_at = |s: &[f64]| {
        qf.iter()
            .zip(s)
            .filter(|(fk, v)| **fk >= band[0] && **fk <= band[1] && v.is_finite())
            .map(|(fk, v)| (*fk, *v))
            .fold((f64::NAN, 0.0), |acc, x| if x.1 > acc.1 { x } else { acc })
    };
    let qpo = peak_at(&q_open);
    let qpc = peak_at(&q_closed);
    let q_att = 20.0 * (qpo.1 / qpc.1).log10();
    let k_open = qf.iter().position(|fk| *fk == qpo.0).unwrap_or(0);
    let q_att_at_peak = 20.0 * (q_open[k_open] / q_closed[k_open]).log10();
    let modes_hz: Vec<f64> = wn_all.iter().map(|w| w / two_pi).collect();
    let qmodes_hz: Vec<f64> = qrows.iter().map(|r| r.suspension_hz).collect();
    let dirty_modes = mode_attenuation(&f, &s_open, &s_closed, &modes_hz);
    let quiet_modes = mode_attenuation(&qf, &q_open, &q_closed, &qmodes_hz);
    let min_mode_db = dirty_modes
        .iter()
        .chain(&quiet_modes)
        .map(|m| m[2])
        .fold(f64::INFINITY, f64::min);
    let q_stable = qclosed.finite && qclosed.faults == 0 && qclosed.max_ext < UW_STROKE;
    let quiet = Quiet {
        design_target_db: TARGET_DB,
        target_met: q_att >= TARGET_DB,
        attenuation_db: q_att,
        attenuation_at_open_peak_db: q_att_at_peak,
        open_peak: [qpo.0, qpo.1],
        closed_peak: [qpc.0, qpc.1],
        base_acc_std_m_s2: BASE_ACC,
        stable: q_stable,
        max_stroke_fraction: qclosed.max_ext / UW_STROKE,
        max_stroke_fraction_open: qopen.max_ext / UW_STROKE,
        max_command_n: qclosed.max_u,
        controller_faults: qclosed.faults,
        margins: qrows,
    };
    let stable = q_stable && closed.finite && closed.faults == 0 && closed.max_ext < UW_STROKE;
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
            quiet: Some(q_att),
        },
        attenuation_at_modes_db: ModeAttenuation {
            dirty: dirty_modes,
            quiet: quiet_modes,
            min_db: min_mode_db,
            window: MODE_WINDOW,
        },
        target_met: att >= TARGET_DB,
        stable,
        max_stroke_fraction: (closed.max_ext.max(qclosed.max_ext)) / UW_STROKE,
        controller_faults: closed.faults,
        max_stroke_fraction_open: open.max_ext / UW_STROKE,
        margins: margin_rows,
        quiet,
        notes: vec![
            "dirty box: IFF g/(s + wn/10), g = wn per similarity channel, Tustin at 5 kHz; transmissibility wrench_e -> f_b (6x6 H1, Welch 4096), sigma_max per frequency; attenuation = ratio of band peaks".into(),
            "stable = the closed-loop nonlinear simulation stayed finite, without controller faults and inside the stroke for the whole duration (a finite-duration check, not a proof)".into(),
            format!("quiet box: base translational acceleration, white {BASE_ACC} m/s^2 per axis with a {BASE_DRIFT_HZ} Hz drift restoring term (pose and twist are its exact integrals); transmissibility base accel (3) -> payload strut-axis accel PlantOutput::acc (6), H1 Welch {NPERSEG}, sigma_max; controller: quiet similarity decoupler, per channel c/(s + wn/10) on the noisy quantized accelerometers (leaky integrator to velocity, skyhook DVF), c for closed-loop damping {QUIET_ZETA}; attenuation = ratio of band peaks"),
            "top-level stable / max_stroke_fraction / target_met cover both boxes (target_met: dirty; quiet.target_met for the quiet box)".into(),
            "attenuation_at_modes_db: per distinct linear suspension mode, open over closed peak of sigma_max within +-10 % of it. The design target is met on the band peak (the metric of attenuation_db), not at every mode: the stiffest channel (44.6 Hz) gets just under 20 dB in the dirty box (as the linear IFF design predicts, tests/isolation_iff_linear_attenuation.rs), and in the quiet box the translational base input barely excites the 26 and 45 Hz modes, so the sigma_max there is off-resonance response that skyhook damping does not reduce".into(),
        ],
    };
    std::fs::create_dir_all(&args.out)
        .map_err(|e| CliError::Runtime(format!("--out {}: {e}", args.out.display())))?;
    write_svg(
        &args.out.join("isolation_dirty.svg"),
        &[open_closed_panel(
            "uw dirty box: sigma_max of wrench_e -> f_b transmissibility",
            "sigma_max (N per N or N m)",
            "closed loop (IFF)",
            &f,
            &s_open,
            &s_closed,
        )],
        900,
        450,
    )?;
    write_svg(
        &args.out.join("isolation_quiet.svg"),
        &[open_closed_panel(
            "uw quiet box: sigma_max of base accel -> payload strut-axis accel",
            "sigma_max (m/s^2 per m/s^2)",
            "closed loop (skyhook DVF)",
            &qf,
            &q_open,
            &q_closed,
        )],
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
                m.figures.gain_margin,
                m.figures.phase_margin_min_deg,
                m.figures.peak_sensitivity
            );
        }
        let q = &table.quiet;
        println!(
            "  quiet attenuation {:.1} dB (at open peak {:.1} Hz: {:.1} dB; target met: {}), stable {}, stroke fraction {:.3}, max |f_m| {:.2} N",
            q.attenuation_db,
            q.open_peak[0],
            q.attenuation_at_open_peak_db,
            q.target_met,
            q.stable,
            q.max_stroke_fraction,
            q.max_command_n
        );
        for m in &q.margins {
            println!(
                "  quiet ch {}: {:.2} Hz, zeta0 {:.3}, c {:.1} N s/m, GM {:.3e}, min |PM| {:.1} deg, Ms {:.2}",
                m.channel,
                m.suspension_hz,
                m.open_loop_damping,
                m.skyhook_gain_n_s_per_m,
                m.figures.gain_margin,
                m.figures.phase_margin_min_deg,
                m.figures.peak_sensitivity
            );
        }
        println!("  wrote {}", args.out.display());
    }
    Ok(())
}
