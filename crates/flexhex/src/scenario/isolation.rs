//! Closed-loop vibration isolation on the nonlinear `uw` plant at 5 kHz with the measurement
//! chain's sensor noise and quantization ([`crate::sim::ChainConfig`] defaults), using the
//! discrete decoupled controller [`crate::control::realtime::DecoupledController`] built from
//! the similarity decoupler (Chen 2001 eq. 4.15). Both loops run through
//! [`crate::sim::closed_loop`].
//!
//! (a) Dirty box: integral force feedback `K_i(s) = g_i / (s + w_i)` on the decoupled
//! base-force channels; transmissibility from a broadband payload disturbance wrench
//! (`wrench_e`) to the base forces, open vs closed loop, estimated with [`crate::frf::h1`]
//! (Welch). Design target: 20 dB reduction of the peak `sigma_max` of the transmissibility
//! over the suspension band.
//!
//! (b) Quiet box: a broadband translational base acceleration (white, with a weak
//! second-order drift restoring term so that the base stays near its rest pose; the twist and
//! pose are its exact constant-acceleration integrals, consistent with the plant's
//! extrapolation: [`crate::sim::DriftingBaseAcceleration`]) drives the base. The payload
//! strut-axis accelerometers (`PlantOutput::acc`, with `ChainConfig` accelerometer noise and
//! ADC) feed, through the quiet similarity decoupler, a per-channel leaky integrator to
//! absolute velocity with direct velocity feedback (skyhook), `K_i(s) = c_i / (s + w_i)`,
//! `c_i` set for a closed-loop channel damping ratio of [`Options::quiet_zeta`].
//! Transmissibility from the 3 base accelerations to the 6 payload strut-axis accelerations
//! (true signals), `sigma_max` per frequency, open vs closed loop. Design target: 20 dB
//! reduction of the band peak (the suspension resonances).
//!
//! Channel plants (the linear design): the similarity decoupler makes the joint-space model
//! (Chen 2001 eq. 1.9, `B = alpha K` with identical struts) diagonal, channel `i` being
//! `d_i s^2 + b s + k` with `d_i` the `i`-th diagonal entry of the decoupled mass matrix.

use super::{Progress, ScenarioError};
use crate::control::discrete::DiscreteCompensator;
use crate::control::realtime::{ControllerOptions, DecoupledController};
use crate::control::{Biquad, Compensator, margins};
use crate::decouple::{DecoupleOptions, Decoupler, Method, decouple};
use crate::frf::{WelchConfig, h1};
use crate::geometry::Hexapod;
use crate::lti::log_grid_rad as log_grid;
use crate::model::{JointSpaceModel, Problem};
use crate::sim::{
    ChainConfig, ClosedLoopConfig, ClosedLoopRun, DriftingBaseAcceleration, Feedback,
    NonlinearConfig, NonlinearPlant, Plant, WhiteWrench, closed_loop,
};
use num_complex::Complex64;

const TWO_PI: f64 = 2.0 * std::f64::consts::PI;

/// `map_err(e("step"))`: a lower-layer error as [`ScenarioError::Step`].
fn e<E: std::fmt::Display>(step: &str) -> impl FnOnce(E) -> ScenarioError + '_ {
    ScenarioError::step(step)
}

/// The options of the isolation experiment; `Default` is the setting of
/// `flexhex reproduce isolation` (the `uw` hexapod, seed 1).
#[derive(Debug, Clone, PartialEq)]
pub struct Options {
    /// The hexapod (default [`crate::reference::uw`]).
    pub hexapod: Hexapod,
    /// The nonlinear plant's settings (default [`NonlinearConfig::default`], 5 kHz).
    pub plant: NonlinearConfig,
    /// The measurement chain (default [`crate::reference::uw_chain`]); its sample rate is
    /// the controller's and the estimator's, its stroke the limit of the stability and
    /// stroke figures.
    pub chain: ChainConfig,
    /// Seed of the disturbances and the sensor noise (default 1).
    pub seed: u64,
    /// Simulated duration of each run (s), default 16.
    pub duration_s: f64,
    /// Welch segment length (samples), default 4096.
    pub nperseg: usize,
    /// Design target: reduction of the transmissibility band peak (dB), default 20.
    pub target_db: f64,
    /// Dirty box: std of the payload disturbance forces (N), default 0.5.
    pub dist_force_n: f64,
    /// Dirty box: std of the payload disturbance torques (N m), default 0.05.
    pub dist_torque_n_m: f64,
    /// Quiet box: std of the base acceleration per translational axis (m/s^2), white at the
    /// sample rate, default 0.5.
    pub base_acc_m_s2: f64,
    /// Quiet box: drift restoring natural frequency of the base motion (Hz), far below the
    /// suspension, default 0.2.
    pub base_drift_hz: f64,
    /// Quiet box: damping ratio of the drift restoring term, default 0.7.
    pub base_drift_zeta: f64,
    /// Quiet box: closed-loop channel damping ratio of the skyhook design, default 0.7.
    pub quiet_zeta: f64,
    /// Relative half-width of the window around each mode of [`ModeAttenuation`], default 0.1.
    pub mode_window: f64,
}

impl Default for Options {
    fn default() -> Self {
        Self {
            hexapod: crate::reference::uw(),
            plant: NonlinearConfig::default(),
            chain: crate::reference::uw_chain(),
            seed: 1,
            duration_s: 16.0,
            nperseg: 4096,
            target_db: 20.0,
            dist_force_n: 0.5,
            dist_torque_n_m: 0.05,
            base_acc_m_s2: 0.5,
            base_drift_hz: 0.2,
            base_drift_zeta: 0.7,
            quiet_zeta: 0.7,
            mode_window: 0.1,
        }
    }
}

/// The notes of a report of the experiment run with `o`: what each box measures and how to
/// read the figures.
pub fn notes(o: &Options) -> Vec<String> {
    vec![
        "dirty box: IFF g/(s + wn/10), g = wn per similarity channel, Tustin at 5 kHz; transmissibility wrench_e -> f_b (6x6 H1, Welch 4096), sigma_max per frequency; attenuation = ratio of band peaks".to_string(),
        "stable = the closed-loop nonlinear simulation stayed finite, without controller faults and inside the stroke for the whole duration (a finite-duration check, not a proof)".into(),
        format!("quiet box: base translational acceleration, white {} m/s^2 per axis with a {} Hz drift restoring term (pose and twist are its exact integrals); transmissibility base accel (3) -> payload strut-axis accel PlantOutput::acc (6), H1 Welch {}, sigma_max; controller: quiet similarity decoupler, per channel c/(s + wn/10) on the noisy quantized accelerometers (leaky integrator to velocity, skyhook DVF), c for closed-loop damping {}; attenuation = ratio of band peaks", o.base_acc_m_s2, o.base_drift_hz, o.nperseg, o.quiet_zeta),
        "top-level stable / max_stroke_fraction / target_met cover both boxes (target_met: dirty; quiet.target_met for the quiet box)".into(),
        "attenuation_at_modes_db: per distinct linear suspension mode, open over closed peak of sigma_max within +-10 % of it. The design target is met on the band peak (the metric of attenuation_db), not at every mode: the stiffest channel (44.6 Hz) gets just under 20 dB in the dirty box (as the linear IFF design predicts, tests/isolation_iff_linear_attenuation.rs), and in the quiet box the translational base input barely excites the 26 and 45 Hz modes, so the sigma_max there is off-resonance response that skyhook damping does not reduce".into(),
    ]
}

/// Stability margins of one channel's loop `L = P_i K_i` on a log grid of 4000 points over
/// `wn * 1e-3 .. wn * 1e3` ([`crate::control::margins()`]).
#[derive(Debug, Clone, PartialEq)]
pub struct LoopFigures {
    /// Gain margin (ratio).
    pub gain_margin: f64,
    /// Phase margin (deg) of the first gain crossover.
    pub phase_margin_deg: f64,
    /// Peak sensitivity `max |1 / (1 + L)|`.
    pub peak_sensitivity: f64,
    /// Every gain crossover `[Hz, phase margin deg]`: IFF crosses `|L| = 1` twice; the lower
    /// crossing has phase near +90 deg (reported as about -90 after wrapping, harmless).
    pub phase_crossings_hz_deg: Vec<[f64; 2]>,
    /// Smallest angular distance of `L` to -1 at the gain crossovers (deg): min `|PM|` over
    /// the crossings (a wrapped -86 deg is a phase of +94 deg, 86 deg away from -180).
    pub phase_margin_min_deg: f64,
}

/// One dirty-box channel: IFF `g / (s + w_i)` on `P_i = d s^2 / (d s^2 + b s + k)`.
#[derive(Debug, Clone, PartialEq)]
pub struct IffChannel {
    /// Channel number, 1..6.
    pub channel: usize,
    /// Suspension frequency `sqrt(k / d) / 2 pi` (Hz).
    pub suspension_hz: f64,
    /// Gain `g = w_n` (rad/s).
    pub gain: f64,
    /// Integrator leak `w_i = w_n / 10` (rad/s).
    pub leak_rad_s: f64,
    /// Loop margins.
    pub figures: LoopFigures,
    /// Closed-loop damping estimate `(b / d + g) / (2 w_n)`.
    pub closed_loop_damping_estimate: f64,
}

/// One quiet-box channel: skyhook `c / (s + w_i)` on `P_i = s^2 / (d s^2 + b s + k)`.
#[derive(Debug, Clone, PartialEq)]
pub struct SkyhookChannel {
    /// Channel number, 1..6.
    pub channel: usize,
    /// Suspension frequency (Hz).
    pub suspension_hz: f64,
    /// Open-loop damping ratio `b / (2 sqrt(k d))`.
    pub open_loop_damping: f64,
    /// Skyhook gain `c = max(2 zeta sqrt(k d) - b, 0)` (N s/m).
    pub skyhook_gain_n_s_per_m: f64,
    /// Integrator leak `w_n / 10` (rad/s).
    pub leak_rad_s: f64,
    /// Loop margins.
    pub figures: LoopFigures,
}

/// A peak of a `sigma_max` curve.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Peak {
    /// Frequency (Hz); NaN when the band holds no finite value.
    pub freq_hz: f64,
    /// `sigma_max` there.
    pub value: f64,
}

/// `sigma_max` per frequency of the estimated transmissibility, open and closed loop.
#[derive(Debug, Clone, PartialEq)]
pub struct SigmaCurves {
    /// Frequencies (Hz) of the Welch estimate.
    pub freq_hz: Vec<f64>,
    /// Open loop (NaN where the estimate is not finite).
    pub open: Vec<f64>,
    /// Closed loop.
    pub closed: Vec<f64>,
}

/// The figures of one closed-loop run.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RunFigures {
    /// The run completed with finite outputs.
    pub finite: bool,
    /// `max |l - l_0| / stroke`.
    pub max_stroke_fraction: f64,
    /// Controller faults (0 for the open loop).
    pub controller_faults: u64,
    /// `max |f_m|` (N).
    pub max_command_n: f64,
}

/// One box: the channel designs, the curves and the figures of the open and closed runs.
#[derive(Debug, Clone, PartialEq)]
pub struct BoxResult<C> {
    /// Per-channel designs and margins.
    pub channels: Vec<C>,
    /// `sigma_max` of the transmissibility.
    pub curves: SigmaCurves,
    /// Band peak of the open loop.
    pub open_peak: Peak,
    /// Band peak of the closed loop.
    pub closed_peak: Peak,
    /// `20 log10(open peak / closed peak)` (dB).
    pub attenuation_db: f64,
    /// `attenuation_db >= target_db`.
    pub target_met: bool,
    /// Open-loop run.
    pub open: RunFigures,
    /// Closed-loop run.
    pub closed: RunFigures,
    /// The closed loop stayed finite, fault-free and inside the stroke (a finite-duration
    /// check, not a proof).
    pub stable: bool,
}

/// Attenuation at one distinct suspension mode of the linear decoupled design.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ModePeak {
    /// The mode (Hz).
    pub mode_hz: f64,
    /// Frequency of the open-loop peak within the window (Hz).
    pub open_peak_hz: f64,
    /// `20 log10` of the open over the closed peak of `sigma_max` in the window (dB).
    pub attenuation_db: f64,
}

/// Attenuation at each distinct suspension mode (modes closer than 2 % count once), within
/// `+-window` (relative) of the mode (the nonlinear plant's resonances sit within a few % of
/// the linear ones).
#[derive(Debug, Clone, PartialEq)]
pub struct ModeAttenuation {
    /// Dirty box.
    pub dirty: Vec<ModePeak>,
    /// Quiet box.
    pub quiet: Vec<ModePeak>,
    /// Smallest of all the above (dB).
    pub min_db: f64,
    /// Relative half-width of the window.
    pub window: f64,
}

/// The result of the isolation experiment.
#[derive(Debug, Clone, PartialEq)]
pub struct Isolation {
    /// Sample rate (Hz).
    pub sample_rate_hz: f64,
    /// The suspension band `[0.5 w_min, 2 w_max] / 2 pi` (Hz) of the dirty-box channels.
    pub band_hz: [f64; 2],
    /// (a) the dirty box.
    pub dirty: BoxResult<IffChannel>,
    /// (b) the quiet box. Its `open_peak` is the band peak of the open loop and
    /// `attenuation_at_open_peak_db` the ratio at that frequency.
    pub quiet: BoxResult<SkyhookChannel>,
    /// Quiet box: `sigma_max` at the open-loop peak frequency, open over closed (dB).
    pub quiet_attenuation_at_open_peak_db: f64,
    /// Per-mode attenuation, both boxes.
    pub modes: ModeAttenuation,
    /// Both closed loops stable.
    pub stable: bool,
    /// Largest closed-loop stroke fraction of both boxes.
    pub max_stroke_fraction: f64,
}

fn check(o: &Options) -> Result<(), ScenarioError> {
    let pos = |name: &str, v: f64| {
        if v.is_finite() && v > 0.0 {
            Ok(())
        } else {
            Err(ScenarioError::option(
                name,
                format!("must be positive and finite, got {v}"),
            ))
        }
    };
    pos("duration_s", o.duration_s)?;
    pos("mode_window", o.mode_window)?;
    pos("quiet_zeta", o.quiet_zeta)?;
    if o.nperseg < 8 {
        return Err(ScenarioError::option(
            "nperseg",
            format!("must be at least 8, got {}", o.nperseg),
        ));
    }
    Ok(())
}

/// The margins of `plant * comp` (see [`LoopFigures`]).
fn loop_figures(
    plant: impl Fn(f64) -> Complex64,
    comp: &Compensator,
    wn: f64,
) -> Result<LoopFigures, ScenarioError> {
    let grid = log_grid(wn * 1e-3, wn * 1e3, 4000).map_err(e("margins"))?;
    let m = margins(|w| plant(w) * comp.freq(w), &grid).map_err(e("margins"))?;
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
            .map(|c| [c.omega / TWO_PI, c.margin])
            .collect(),
    })
}

/// The discrete decoupled controller of `dec` with the six channel compensators (Tustin at
/// `dt`).
fn decoupled_controller(
    dec: &Decoupler,
    comps: &[Compensator],
    dt: f64,
) -> Result<DecoupledController<2>, ScenarioError> {
    let channels = comps
        .iter()
        .map(|c| c.tustin(dt, None).map_err(e("controller")))
        .collect::<Result<Vec<_>, _>>()?;
    let channels: [DiscreteCompensator; 6] = channels
        .try_into()
        .map_err(|_| e("controller")("six channels expected"))?;
    DecoupledController::<2>::new(
        &dec.output_transform,
        &dec.input_transform,
        &channels,
        ControllerOptions::default(),
    )
    .map_err(e("controller"))
}

/// `sigma_max` of the estimated transmissibility per frequency (`frf::h1`, Welch).
fn sigma_curve(
    run: &ClosedLoopRun,
    rate: f64,
    nperseg: usize,
) -> Result<(Vec<f64>, Vec<f64>), ScenarioError> {
    let ins: Vec<&[f64]> = run.inputs.iter().map(|v| v.as_slice()).collect();
    let outs: Vec<&[f64]> = run.outputs.iter().map(|v| v.as_slice()).collect();
    let frf = h1(&ins, &outs, rate, &WelchConfig::new(nperseg)).map_err(e("transmissibility"))?;
    let mut sig = Vec::with_capacity(frf.freq_hz.len());
    for m in &frf.h {
        let s = if m.iter().all(|z| z.re.is_finite() && z.im.is_finite()) {
            m.singular_values().max()
        } else {
            f64::NAN
        };
        sig.push(s);
    }
    Ok((frf.freq_hz, sig))
}

/// See [`ModeAttenuation`].
fn mode_attenuation(c: &SigmaCurves, modes_hz: &[f64], window: f64) -> Vec<ModePeak> {
    let mut modes = modes_hz.to_vec();
    modes.sort_by(f64::total_cmp);
    modes.dedup_by(|b, a| (*b - *a).abs() < 0.02 * *a);
    let f = &c.freq_hz;
    modes
        .iter()
        .filter_map(|&fm| {
            let win = |s: &[f64]| {
                f.iter()
                    .zip(s)
                    .filter(|(fk, v)| (**fk - fm).abs() <= window * fm && v.is_finite())
                    .map(|(fk, v)| (*fk, *v))
                    .fold(None, |acc: Option<(f64, f64)>, x| match acc {
                        Some(a) if a.1 >= x.1 => Some(a),
                        _ => Some(x),
                    })
            };
            let (fo, o) = win(&c.open)?;
            let (_, cl) = win(&c.closed)?;
            Some(ModePeak {
                mode_hz: fm,
                open_peak_hz: fo,
                attenuation_db: 20.0 * (o / cl).log10(),
            })
        })
        .collect()
}

/// The band peak of `s` over `f` within `band` (the first of equal maxima); `(NaN, 0)` when
/// the band holds no finite value.
fn band_peak(f: &[f64], s: &[f64], band: [f64; 2]) -> Peak {
    let (freq_hz, value) = f
        .iter()
        .zip(s)
        .filter(|(fk, v)| **fk >= band[0] && **fk <= band[1] && v.is_finite())
        .map(|(fk, v)| (*fk, *v))
        .fold((f64::NAN, 0.0), |acc, x| if x.1 > acc.1 { x } else { acc });
    Peak { freq_hz, value }
}

/// A box's open and closed runs under the same disturbance and noise streams.
struct Boxed {
    open: ClosedLoopRun,
    closed: ClosedLoopRun,
    faults: u64,
}

fn run_box(
    o: &Options,
    ctl: &mut DecoupledController<2>,
    feedback: Feedback,
    disturbance: &dyn Fn(&NonlinearPlant) -> Box<dyn crate::sim::Disturbance>,
    noise_seed: u64,
    progress: &dyn Progress,
) -> Result<Boxed, ScenarioError> {
    let one = |c: Option<&mut dyn FnMut(&crate::Vector6) -> crate::Vector6>| {
        let mut plant = NonlinearPlant::new(&o.hexapod, o.plant).map_err(e("plant"))?;
        let samples = (o.duration_s / plant.dt()).round() as usize;
        let mut d = disturbance(&plant);
        let cfg = ClosedLoopConfig {
            samples,
            feedback,
            noise_seed,
        };
        let r = closed_loop(&mut plant, &o.chain, d.as_mut(), c, &cfg).map_err(e("closed loop"));
        progress.advance(1);
        r
    };
    let open = one(None)?;
    let closed = one(Some(&mut |y: &crate::Vector6| ctl.step(y)))?;
    Ok(Boxed {
        open,
        closed,
        faults: ctl.faults(),
    })
}

fn figures(r: &ClosedLoopRun, faults: u64, stroke: f64) -> RunFigures {
    RunFigures {
        finite: r.completed,
        max_stroke_fraction: r.max_abs_extension_m / stroke,
        controller_faults: faults,
        max_command_n: r.max_abs_command_n,
    }
}

fn finish_box<C>(
    o: &Options,
    channels: Vec<C>,
    b: &Boxed,
    band: [f64; 2],
) -> Result<BoxResult<C>, ScenarioError> {
    let rate = o.chain.sample_rate_hz;
    let (freq_hz, open) = sigma_curve(&b.open, rate, o.nperseg)?;
    let (_, closed) = sigma_curve(&b.closed, rate, o.nperseg)?;
    let open_peak = band_peak(&freq_hz, &open, band);
    let closed_peak = band_peak(&freq_hz, &closed, band);
    let attenuation_db = 20.0 * (open_peak.value / closed_peak.value).log10();
    let closed_fig = figures(&b.closed, b.faults, o.chain.stroke_m);
    Ok(BoxResult {
        channels,
        curves: SigmaCurves {
            freq_hz,
            open,
            closed,
        },
        open_peak,
        closed_peak,
        attenuation_db,
        target_met: attenuation_db >= o.target_db,
        open: figures(&b.open, 0, o.chain.stroke_m),
        closed: closed_fig,
        stable: b.closed.completed
            && b.faults == 0
            && b.closed.max_abs_extension_m < o.chain.stroke_m,
    })
}

/// Run the isolation experiment: design both boxes on the linear decoupled channels, run
/// each open and closed loop on the nonlinear plant (4 runs, reported to `progress`), and
/// estimate the transmissibilities.
///
/// # Errors
/// [`ScenarioError::Option`] for a non-positive duration, window or damping, or
/// `nperseg < 8`; [`ScenarioError::Step`] when the model, decoupling, a compensator, the
/// plant, the loop or the estimate fails (e.g. a duration shorter than a Welch segment).
pub fn run(o: &Options, progress: &dyn Progress) -> Result<Isolation, ScenarioError> {
    check(o)?;
    let model = JointSpaceModel::new(&o.hexapod).map_err(e("model"))?;
    let (k0, b0) = (model.k[(0, 0)], model.b[(0, 0)]);
    let dt = 1.0 / o.chain.sample_rate_hz;
    // ---- (a) dirty box: IFF on the dirty similarity channels ----
    let dec = decouple(
        &model,
        Method::Similarity,
        Problem::Dirty,
        DecoupleOptions::default(),
    )
    .map_err(e("decoupling"))?;
    let v = dec.input_transform;
    let lam_m = v.transpose() * model.mp * v;
    let mut comps = Vec::with_capacity(6);
    let mut iff = Vec::with_capacity(6);
    let mut wn_all = Vec::with_capacity(6);
    for i in 0..6 {
        let d = lam_m[(i, i)];
        let wn = (k0 / d).sqrt();
        wn_all.push(wn);
        // IFF: closed loop d s^2 + (b + g d) s + k with L = g s /(s^2 + wn^2) (pure
        // integrator); g = wn gives damping about 0.5 (leak wi = wn / 10)
        let (g, wi) = (wn, wn / 10.0);
        let comp = Compensator::iff(g, wi).map_err(e("controller"))?;
        let plant_i = |w: f64| {
            let s = Complex64::new(0.0, w);
            d * s * s / (d * s * s + b0 * s + k0)
        };
        iff.push(IffChannel {
            channel: i + 1,
            suspension_hz: wn / TWO_PI,
            gain: g,
            leak_rad_s: wi,
            figures: loop_figures(plant_i, &comp, wn)?,
            closed_loop_damping_estimate: (b0 / d + g) / (2.0 * wn),
        });
        comps.push(comp);
    }
    // ---- (b) quiet box: skyhook DVF on the quiet similarity channels ----
    let qdec = decouple(
        &model,
        Method::Similarity,
        Problem::Quiet,
        DecoupleOptions::default(),
    )
    .map_err(e("decoupling"))?;
    let qlam = qdec.output_transform * model.mp * qdec.input_transform;
    let mut qcomps = Vec::with_capacity(6);
    let mut sky = Vec::with_capacity(6);
    for i in 0..6 {
        let d = qlam[(i, i)];
        let wn = (k0 / d).sqrt();
        // closed-loop channel d s^2 + (b + c) s + k: c = 2 zeta sqrt(k d) - b
        let c = (2.0 * o.quiet_zeta * (k0 * d).sqrt() - b0).max(0.0);
        let wi = wn / 10.0;
        // leaky integrator acc -> velocity, times the skyhook gain: c / (s + wi)
        let comp = Compensator::from_biquad(
            Biquad::new([0.0, 0.0, c], [0.0, 1.0, wi]).map_err(e("controller"))?,
        );
        let plant_i = |w: f64| {
            let s = Complex64::new(0.0, w);
            s * s / (d * s * s + b0 * s + k0)
        };
        sky.push(SkyhookChannel {
            channel: i + 1,
            suspension_hz: wn / TWO_PI,
            open_loop_damping: b0 / (2.0 * (k0 * d).sqrt()),
            skyhook_gain_n_s_per_m: c,
            leak_rad_s: wi,
            figures: loop_figures(plant_i, &comp, wn)?,
        });
        qcomps.push(comp);
    }
    let wmin = wn_all.iter().copied().fold(f64::INFINITY, f64::min);
    let wmax = wn_all.iter().copied().fold(0.0, f64::max);
    let band = [0.5 * wmin / TWO_PI, 2.0 * wmax / TWO_PI];

    progress.start("isolation: closed-loop runs", 4);
    let mut ctl = decoupled_controller(&dec, &comps, dt)?;
    let wrench = |_: &NonlinearPlant| -> Box<dyn crate::sim::Disturbance> {
        Box::new(WhiteWrench::new(o.dist_torque_n_m, o.dist_force_n, o.seed))
    };
    let dirty_runs = run_box(
        o,
        &mut ctl,
        Feedback::BaseForce,
        &wrench,
        o.seed ^ 0x5eed,
        progress,
    )?;
    let mut qctl = decoupled_controller(&qdec, &qcomps, dt)?;
    let base = |p: &NonlinearPlant| -> Box<dyn crate::sim::Disturbance> {
        Box::new(DriftingBaseAcceleration::new(
            p.rest_base(),
            o.base_acc_m_s2,
            o.base_drift_hz,
            o.base_drift_zeta,
            o.seed ^ 0xba5e,
        ))
    };
    let quiet_runs = run_box(
        o,
        &mut qctl,
        Feedback::StrutAcceleration,
        &base,
        o.seed ^ 0xacc,
        progress,
    )?;
    progress.finish();

    let dirty = finish_box(o, iff, &dirty_runs, band)?;
    let quiet = finish_box(o, sky, &quiet_runs, band)?;
    let qc = &quiet.curves;
    let k_open = qc
        .freq_hz
        .iter()
        .position(|fk| *fk == quiet.open_peak.freq_hz)
        .unwrap_or(0);
    let quiet_at_open_peak = 20.0 * (qc.open[k_open] / qc.closed[k_open]).log10();
    let modes_hz: Vec<f64> = dirty.channels.iter().map(|c| c.suspension_hz).collect();
    let qmodes_hz: Vec<f64> = quiet.channels.iter().map(|c| c.suspension_hz).collect();
    let dirty_modes = mode_attenuation(&dirty.curves, &modes_hz, o.mode_window);
    let quiet_modes = mode_attenuation(&quiet.curves, &qmodes_hz, o.mode_window);
    let min_db = dirty_modes
        .iter()
        .chain(&quiet_modes)
        .map(|m| m.attenuation_db)
        .fold(f64::INFINITY, f64::min);
    Ok(Isolation {
        sample_rate_hz: o.chain.sample_rate_hz,
        band_hz: band,
        stable: quiet.stable && dirty.stable,
        max_stroke_fraction: (dirty_runs.closed.max_abs_extension_m)
            .max(quiet_runs.closed.max_abs_extension_m)
            / o.chain.stroke_m,
        dirty,
        quiet,
        quiet_attenuation_at_open_peak_db: quiet_at_open_peak,
        modes: ModeAttenuation {
            dirty: dirty_modes,
            quiet: quiet_modes,
            min_db,
            window: o.mode_window,
        },
    })
}
