//! The sampled closed loop of the UW experiment: controller command -> DAC -> plant (with an
//! exogenous disturbance) -> sensor noise -> ADC -> controller, one sample period per step
//! (Chen & McInroy Sec. V: 16-bit converters at 5 kHz).
//!
//! At sample `k` ([`closed_loop`]): the disturbance sets its part of the plant input; the
//! controller's last command `u[k-1]` (zero at `k = 0`) goes through the DAC as the motor
//! forces; the plant forms its outputs at `t_k` and advances (see the timing convention of
//! [`crate::sim`]); the fed-back sensor's true signal plus white noise goes through its ADC;
//! the controller maps the measurement to `u[k]`, applied at sample `k + 1` (one sample of
//! computational delay, as a real-time loop). The disturbance and the true fed-back signal are
//! recorded per sample, for transmissibility estimates.

use super::{BaseMotion, ChainConfig, Plant, PlantInput, PlantOutput, SimError};
use crate::Vector6;
use rand::SeedableRng;
use rand::rngs::ChaCha8Rng;
use rand_distr::{Distribution, StandardNormal};

/// An exogenous disturbance of the closed loop: sets its part of each sample's plant input
/// and reports the values it applied (the inputs of a transmissibility estimate).
pub trait Disturbance {
    /// Number of recorded disturbance channels.
    fn channels(&self) -> usize;

    /// Set the disturbance of the next sample in `input` and write its recorded values into
    /// `record` (length [`Disturbance::channels`]). `dt` is the sample period (s).
    fn apply(&mut self, input: &mut PlantInput, dt: f64, record: &mut [f64]);
}

/// A white, Gaussian exogenous payload wrench `wrench_e = [torque; force]`, independent per
/// component and sample, held over each period: `torque_std` (N m) on the 3 torques,
/// `force_std` (N) on the 3 forces, drawn from `ChaCha8Rng::seed_from_u64(seed)` in component
/// order. Records the 6 components.
#[derive(Debug)]
pub struct WhiteWrench {
    torque_std: f64,
    force_std: f64,
    rng: ChaCha8Rng,
}

impl WhiteWrench {
    /// The wrench of standard deviations `torque_std` (N m) and `force_std` (N), seeded.
    pub fn new(torque_std: f64, force_std: f64, seed: u64) -> Self {
        Self {
            torque_std,
            force_std,
            rng: ChaCha8Rng::seed_from_u64(seed),
        }
    }
}

impl Disturbance for WhiteWrench {
    fn channels(&self) -> usize {
        6
    }

    fn apply(&mut self, input: &mut PlantInput, _dt: f64, record: &mut [f64]) {
        for i in 0..6 {
            let s: f64 = StandardNormal.sample(&mut self.rng);
            input.wrench_e[i] = s * if i < 3 {
                self.torque_std
            } else {
                self.force_std
            };
        }
        record[..6].copy_from_slice(input.wrench_e.as_slice());
    }
}

/// A broadband translational base acceleration: white Gaussian `std` (m/s^2) per {U} axis,
/// with a weak second-order restoring term so that the base stays near its rest pose,
/// `a = std w - 2 zeta_d w_d v - w_d^2 p` (`w_d = 2 pi drift_hz`, `p`, `v` the base
/// translation and velocity relative to `rest`). The base pose and twist are the exact
/// constant-acceleration integrals over each period (`p += v dt + a dt^2 / 2`, `v += a dt`),
/// consistent with the nonlinear plant's extrapolation of [`PlantInput::base`]; no rotation.
/// Draws 3 normals per sample from `ChaCha8Rng::seed_from_u64(seed)`. Records `a` (3
/// channels).
#[derive(Debug)]
pub struct DriftingBaseAcceleration {
    rest: BaseMotion,
    std: f64,
    w_d: f64,
    zeta_d: f64,
    p: nalgebra::Vector3<f64>,
    v: nalgebra::Vector3<f64>,
    rng: ChaCha8Rng,
}

impl DriftingBaseAcceleration {
    /// The base motion about `rest` (usually [`Plant::rest_base`]), white level `std`
    /// (m/s^2), restoring natural frequency `drift_hz` (Hz) and damping `drift_zeta`, seeded.
    pub fn new(rest: BaseMotion, std: f64, drift_hz: f64, drift_zeta: f64, seed: u64) -> Self {
        Self {
            rest,
            std,
            w_d: 2.0 * std::f64::consts::PI * drift_hz,
            zeta_d: drift_zeta,
            p: nalgebra::Vector3::zeros(),
            v: nalgebra::Vector3::zeros(),
            rng: ChaCha8Rng::seed_from_u64(seed),
        }
    }
}

impl Disturbance for DriftingBaseAcceleration {
    fn channels(&self) -> usize {
        3
    }

    fn apply(&mut self, input: &mut PlantInput, dt: f64, record: &mut [f64]) {
        let wd = self.w_d;
        let mut a = nalgebra::Vector3::<f64>::zeros();
        for j in 0..3 {
            let w: f64 = StandardNormal.sample(&mut self.rng);
            a[j] = self.std * w - 2.0 * self.zeta_d * wd * self.v[j] - wd * wd * self.p[j];
        }
        input.base.pose = self.rest.pose;
        input.base.pose.translation.vector += self.p;
        input.base.twist = Vector6::zeros();
        input.base.accel = Vector6::zeros();
        for j in 0..3 {
            input.base.twist[3 + j] = self.v[j];
            input.base.accel[3 + j] = a[j];
        }
        // the state at the start of the next period
        self.p += self.v * dt + a * (0.5 * dt * dt);
        self.v += a * dt;
        record[..3].copy_from_slice(a.as_slice());
    }
}

/// The sensor fed back to the controller (through its noise and ADC of [`ChainConfig`]); its
/// true signal is the recorded output.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Feedback {
    /// Base forces [`PlantOutput::f_b`] (N), `force_noise_rms` and `force_adc`.
    BaseForce,
    /// Strut-axis payload accelerations [`PlantOutput::acc`] (m/s^2), `acc_noise_rms` and
    /// `acc_adc`.
    StrutAcceleration,
}

/// What to run: the number of samples, the fed-back sensor and the seed of its noise.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ClosedLoopConfig {
    /// Samples to run (the loop stops earlier if the plant diverges).
    pub samples: usize,
    /// The sensor fed back and recorded.
    pub feedback: Feedback,
    /// Seed of the sensor noise, `ChaCha8Rng::seed_from_u64(noise_seed)`, 6 normals per
    /// sample (struts 1..6).
    pub noise_seed: u64,
}

/// The record of a closed-loop run.
#[derive(Debug, Clone, PartialEq)]
pub struct ClosedLoopRun {
    /// Disturbance channels ([`Disturbance::channels`]) x samples run, as applied.
    pub inputs: Vec<Vec<f64>>,
    /// The 6 true (noise-free) fed-back signals x samples run.
    pub outputs: Vec<Vec<f64>>,
    /// `max |l - l_0|` over struts and samples (m).
    pub max_abs_extension_m: f64,
    /// `max |f_m|` of the DAC outputs over struts and samples (N).
    pub max_abs_command_n: f64,
    /// `true` when all `samples` ran with finite outputs; `false` when the plant diverged or
    /// a recorded output was not finite (the run then stops at that sample, which is
    /// recorded).
    pub completed: bool,
}

/// Run the sampled closed loop of the module doc for `config.samples` samples from the
/// plant's current state, with the base at [`Plant::rest_base`] unless the disturbance moves
/// it. `controller` maps a measurement `y` (6, sensor units) to the motor force command
/// (6, N); `None` runs the open loop (zero command).
///
/// # Errors
/// [`SimError::BadConfig`] for a bad chain; [`SimError::SampleRate`] when the plant's `dt`
/// is not `1 / chain.sample_rate_hz` (to 1e-9 relative). A diverging plant is not an error:
/// see [`ClosedLoopRun::completed`].
pub fn closed_loop<P: Plant + ?Sized>(
    plant: &mut P,
    chain: &ChainConfig,
    disturbance: &mut dyn Disturbance,
    mut controller: Option<&mut dyn FnMut(&Vector6) -> Vector6>,
    config: &ClosedLoopConfig,
) -> Result<ClosedLoopRun, SimError> {
    chain.check()?;
    let dt = plant.dt();
    let chain_dt = 1.0 / chain.sample_rate_hz;
    if ((dt - chain_dt) / chain_dt).abs() > 1e-9 {
        return Err(SimError::SampleRate {
            plant_dt: dt,
            rate_hz: chain.sample_rate_hz,
            chain_dt,
        });
    }
    let n = config.samples;
    let (adc, noise_rms) = match config.feedback {
        Feedback::BaseForce => (chain.force_adc, chain.force_noise_rms),
        Feedback::StrutAcceleration => (chain.acc_adc, chain.acc_noise_rms),
    };
    let signal = |out: &PlantOutput| match config.feedback {
        Feedback::BaseForce => out.f_b,
        Feedback::StrutAcceleration => out.acc,
    };
    let mut noise_rng = ChaCha8Rng::seed_from_u64(config.noise_seed);
    let mut input = PlantInput {
        base: plant.rest_base(),
        ..PlantInput::default()
    };
    let mut out = PlantOutput::default();
    let nd = disturbance.channels();
    let mut applied = vec![0.0; nd];
    let mut inputs: Vec<Vec<f64>> = (0..nd).map(|_| Vec::with_capacity(n)).collect();
    let mut outputs: Vec<Vec<f64>> = (0..6).map(|_| Vec::with_capacity(n)).collect();
    let (mut max_ext, mut max_u) = (0.0f64, 0.0f64);
    let mut completed = true;
    let mut u = Vector6::zeros();
    for _ in 0..n {
        disturbance.apply(&mut input, dt, &mut applied);
        for i in 0..6 {
            input.f_m[i] = chain.dac.apply(u[i]).0;
            max_u = max_u.max(input.f_m[i].abs());
        }
        if plant.step(&input, &mut out).is_err() {
            completed = false;
            break;
        }
        let s = signal(&out);
        let mut y = Vector6::zeros();
        for i in 0..6 {
            let nz: f64 = StandardNormal.sample(&mut noise_rng);
            y[i] = adc.apply(s[i] + noise_rms * nz).0;
        }
        if let Some(c) = controller.as_deref_mut() {
            u = c(&y);
        }
        for (r, a) in inputs.iter_mut().zip(&applied) {
            r.push(*a);
        }
        for (r, v) in outputs.iter_mut().zip(s.iter()) {
            r.push(*v);
        }
        max_ext = max_ext.max(out.extension.amax());
        if !s.iter().all(|x| x.is_finite()) {
            completed = false;
            break;
        }
    }
    Ok(ClosedLoopRun {
        inputs,
        outputs,
        max_abs_extension_m: max_ext,
        max_abs_command_n: max_u,
        completed,
    })
}
