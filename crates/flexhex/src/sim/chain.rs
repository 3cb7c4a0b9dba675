//! The measurement chain of the UW experiment (Chen & McInroy Sec. V): voice-coil force
//! command through a 16-bit DAC, base force rings and strut-axis accelerometers with white
//! noise and 16-bit ADCs, 5 kHz, strut stroke +-0.025 in; and the experiment runner.

use super::{Plant, PlantInput, PlantOutput, SimError, UW_SAMPLE_RATE_HZ};
use crate::data::{ClipCounts, Record};
use rand::RngExt;
use rand::SeedableRng;
use rand::rngs::ChaCha8Rng;
use rand_distr::StandardNormal;

/// A uniform mid-tread quantizer of `bits` bits over `[-full_scale, +full_scale)`: step
/// `q = 2 full_scale / 2^bits`, codes `round(x / q)` clamped to `[-2^(bits-1), 2^(bits-1) - 1]`,
/// output `code q`. A value beyond the outermost half steps is clipped (and counted by the
/// chain).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Quantizer {
    /// Resolution (bits), 1..=52.
    pub bits: u32,
    /// Half range (input units): the converter spans `+-full_scale`.
    pub full_scale: f64,
}

impl Quantizer {
    /// A 16-bit converter over `+-full_scale`.
    pub fn bits16(full_scale: f64) -> Self {
        Self {
            bits: 16,
            full_scale,
        }
    }

    /// The quantization step `2 full_scale / 2^bits`.
    pub fn step(&self) -> f64 {
        2.0 * self.full_scale / (2f64).powi(self.bits as i32)
    }

    /// Quantize `x`: `(output, clipped)`.
    pub fn apply(&self, x: f64) -> (f64, bool) {
        let q = self.step();
        let half = (2f64).powi(self.bits as i32 - 1);
        let (lo, hi) = (-half, half - 1.0);
        let c = (x / q).round();
        if c < lo {
            (lo * q, x / q < lo - 0.5)
        } else if c > hi {
            (hi * q, x / q > hi + 0.5)
        } else {
            (c * q, false)
        }
    }

    fn check(&self, name: &str) -> Result<(), SimError> {
        if !(1..=52).contains(&self.bits) {
            return Err(SimError::BadConfig {
                field: format!("{name} bits"),
                requirement: "in 1..=52",
                value: self.bits as f64,
            });
        }
        if !(self.full_scale.is_finite() && self.full_scale > 0.0) {
            return Err(SimError::BadConfig {
                field: format!("{name} full_scale"),
                requirement: "positive and finite",
                value: self.full_scale,
            });
        }
        Ok(())
    }
}

/// The measurement chain. The papers state 16-bit converters, 5 kHz and the stroke; the
/// ranges and noise levels of [`ChainConfig::new`] are our choice for the `uw` preset (whose
/// chain, with the UW stroke, is `reference::uw_chain`).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ChainConfig {
    /// Sample rate (Hz); the plant's `dt` must be its inverse. 5000 in [`ChainConfig::new`].
    pub sample_rate_hz: f64,
    /// Voice-coil force command DAC (N): the command is quantized and clipped, and the
    /// (ideal) amplifier and coil produce exactly the DAC's output as motor force. Default
    /// 16 bits over +-100 N.
    pub dac: Quantizer,
    /// Base force ADC (N). Default 16 bits over +-200 N (step 6.1 mN).
    pub force_adc: Quantizer,
    /// White noise added to each base force before the ADC, RMS (N). Default 5 mN.
    pub force_noise_rms: f64,
    /// Accelerometer ADC (m/s^2). Default 16 bits over +-50 m/s^2 (step 1.5 mm/s^2).
    pub acc_adc: Quantizer,
    /// White noise added to each acceleration before the ADC, RMS (m/s^2). Default 2 mm/s^2.
    pub acc_noise_rms: f64,
    /// Strut stroke limit (m), `|l - l_0|` beyond it is counted per strut (a parameter of
    /// [`ChainConfig::new`]; the UW hexapod's +-0.025 in is `reference::UW_STROKE`).
    pub stroke_m: f64,
}

impl ChainConfig {
    /// The chain with strut stroke `stroke_m` (m) and the converters and noise levels chosen
    /// for the `uw` preset: 5000 Hz, DAC 16 bits over +-100 N, force ADC 16 bits over +-200 N
    /// with 5 mN RMS noise, accelerometer ADC 16 bits over +-50 m/s^2 with 2 mm/s^2 RMS noise. The stroke is a parameter because it is the hexapod's, not the
    /// chain's.
    pub fn new(stroke_m: f64) -> Self {
        Self {
            sample_rate_hz: UW_SAMPLE_RATE_HZ,
            dac: Quantizer::bits16(100.0),
            force_adc: Quantizer::bits16(200.0),
            force_noise_rms: 5e-3,
            acc_adc: Quantizer::bits16(50.0),
            acc_noise_rms: 2e-3,
            stroke_m,
        }
    }
}

impl ChainConfig {
    pub(super) fn check(&self) -> Result<(), SimError> {
        let pos = |field: &str, v: f64, nonneg: bool| {
            let ok = v.is_finite() && if nonneg { v >= 0.0 } else { v > 0.0 };
            if ok {
                Ok(())
            } else {
                Err(SimError::BadConfig {
                    field: field.into(),
                    requirement: if nonneg {
                        "non-negative and finite"
                    } else {
                        "positive and finite"
                    },
                    value: v,
                })
            }
        };
        pos("sample_rate_hz", self.sample_rate_hz, false)?;
        pos("force_noise_rms", self.force_noise_rms, true)?;
        pos("acc_noise_rms", self.acc_noise_rms, true)?;
        pos("stroke_m", self.stroke_m, false)?;
        self.dac.check("dac")?;
        self.force_adc.check("force_adc")?;
        self.acc_adc.check("acc_adc")
    }
}

/// The true signals of an experiment (noise-free, unquantized), per strut, one value per
/// sample; see [`super::PlantOutput`] for the definitions.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct ExperimentTruth {
    /// Base forces `f_b` (N).
    pub fb: [Vec<f64>; 6],
    /// Accelerations along the current strut directions `u_i . p_i''` (m/s^2).
    pub acc: [Vec<f64>; 6],
    /// Accelerations along the home strut directions `u_i0 . p_i''` (m/s^2).
    pub acc_fixed: [Vec<f64>; 6],
    /// Coriolis terms `u_i' . p_i'` (m/s^2).
    pub coriolis: [Vec<f64>; 6],
    /// Strut extensions `l - l_0` (m).
    pub extension: [Vec<f64>; 6],
}

/// A simulated experiment: the measurement [`Record`] (what a real recording would hold)
/// and the simulation-only truth beside it.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Experiment {
    /// What the sensors measured, with the clip counts (`clips` is always `Some`).
    pub record: Record,
    /// The true (noise-free, unquantized) signals.
    pub truth: ExperimentTruth,
}

fn check_excitation(fm_cmd: &[Vec<f64>]) -> Result<usize, SimError> {
    if fm_cmd.len() != 6 {
        return Err(SimError::Excitation(format!(
            "expected 6 motor force channels, got {}",
            fm_cmd.len()
        )));
    }
    let n = fm_cmd[0].len();
    if n == 0 {
        return Err(SimError::Excitation("channel 1 has no samples".into()));
    }
    for (c, col) in fm_cmd.iter().enumerate() {
        if col.len() != n {
            return Err(SimError::Excitation(format!(
                "channel {} has {} samples, channel 1 has {n}",
                c + 1,
                col.len()
            )));
        }
        if let Some((k, v)) = col.iter().enumerate().find(|(_, v)| !v.is_finite()) {
            return Err(SimError::Excitation(format!(
                "channel {} sample {k} is not finite ({v})",
                c + 1
            )));
        }
    }
    Ok(n)
}

/// Run an experiment with the base at rest and no exogenous wrench: see
/// [`run_experiment_with`].
///
/// # Errors
/// As [`run_experiment_with`].
pub fn run_experiment<P: Plant + ?Sized>(
    plant: &mut P,
    fm_cmd: &[Vec<f64>],
    chain: &ChainConfig,
    seed: u64,
) -> Result<Record, SimError> {
    run_experiment_with(plant, fm_cmd, chain, seed, |_, _| {})
}

/// Run an experiment with the base at rest and no exogenous wrench, keeping the true
/// (noise-free, unquantized) signals beside the record: see [`run_experiment_with`]. The
/// record (and the noise drawn) is the one [`run_experiment`] returns for the same arguments.
///
/// # Errors
/// As [`run_experiment_with`].
pub fn run_experiment_with_truth<P: Plant + ?Sized>(
    plant: &mut P,
    fm_cmd: &[Vec<f64>],
    chain: &ChainConfig,
    seed: u64,
) -> Result<Experiment, SimError> {
    // capacity only: `run` checks the excitation
    let n = fm_cmd.first().map_or(0, Vec::len);
    let col = || Vec::with_capacity(n);
    let cols = || std::array::from_fn::<Vec<f64>, 6, _>(|_| col());
    let mut truth = ExperimentTruth {
        fb: cols(),
        acc: cols(),
        acc_fixed: cols(),
        coriolis: cols(),
        extension: cols(),
    };
    let tr = &mut truth;
    let record = run(
        plant,
        fm_cmd,
        chain,
        RunMode { seed, ideal: false },
        |_, _| {},
        |_, _, out: &PlantOutput| {
            for i in 0..6 {
                tr.fb[i].push(out.f_b[i]);
                tr.acc[i].push(out.acc[i]);
                tr.acc_fixed[i].push(out.acc_fixed[i]);
                tr.coriolis[i].push(out.coriolis[i]);
                tr.extension[i].push(out.extension[i]);
            }
        },
    )?;
    Ok(Experiment { record, truth })
}

/// Run an experiment: reset the plant, then for each sample `k` quantize the force command
/// `fm_cmd[i][k]` through the DAC, let `inputs(k, &mut input)` set the base motion and the
/// exogenous wrench (the motor forces are already set; the input keeps what the closure set
/// at the previous sample, and starts with the base at rest at [`Plant::rest_base`] and no
/// wrench), step the plant, add white noise to the base forces and
/// accelerations and quantize them through the ADCs, and count DAC/ADC clipping and stroke
/// saturation per channel (the record's `clips`, always `Some`). Noise is drawn from `ChaCha8Rng::seed_from_u64(seed)`, per sample
/// six force noises then six acceleration noises.
///
/// Shapes: `fm_cmd` is 6 channels (struts 1..6) of `n` samples (N).
///
/// # Errors
/// [`SimError::Excitation`] for a wrong number of channels, unequal lengths, no samples or a
/// non-finite command (naming channel and sample); [`SimError::BadConfig`] for a bad chain;
/// [`SimError::SampleRate`] when the plant's `dt` is not `1 / sample_rate_hz` (to 1e-9
/// relative); the plant's errors.
pub fn run_experiment_with<P, F>(
    plant: &mut P,
    fm_cmd: &[Vec<f64>],
    chain: &ChainConfig,
    seed: u64,
    inputs: F,
) -> Result<Record, SimError>
where
    P: Plant + ?Sized,
    F: FnMut(usize, &mut PlantInput),
{
    run(
        plant,
        fm_cmd,
        chain,
        RunMode { seed, ideal: false },
        inputs,
        |_, _, _| {},
    )
}

/// How [`run`] treats the measurement chain.
#[derive(Debug, Clone, Copy)]
pub(super) struct RunMode {
    /// Seed of the sensor noise.
    pub seed: u64,
    /// Ideal sensors: no DAC, no noise, no ADC (no quantization, no clipping).
    pub ideal: bool,
}

/// The measurement chain's per-sample work, shared by [`run`] and [`Simulator`]: the DAC,
/// the plant step, the sensor noise and ADCs, the clip counts.
struct Stepper {
    chain: ChainConfig,
    mode: RunMode,
    dt: f64,
    rng: ChaCha8Rng,
    input: PlantInput,
    out: PlantOutput,
    clips: ClipCounts,
    k: usize,
}

impl Stepper {
    /// Check the plant's `dt` against the chain (the chain is checked by the caller), reset
    /// the plant and start at sample 0 with the base at rest at [`Plant::rest_base`].
    fn new<P: Plant + ?Sized>(
        plant: &mut P,
        chain: &ChainConfig,
        mode: RunMode,
    ) -> Result<Self, SimError> {
        let chain_dt = 1.0 / chain.sample_rate_hz;
        if ((plant.dt() - chain_dt) / chain_dt).abs() > 1e-9 {
            return Err(SimError::SampleRate {
                plant_dt: plant.dt(),
                rate_hz: chain.sample_rate_hz,
                chain_dt,
            });
        }
        plant.reset();
        Ok(Self {
            chain: *chain,
            mode,
            dt: chain_dt,
            rng: ChaCha8Rng::seed_from_u64(mode.seed),
            input: PlantInput {
                base: plant.rest_base(),
                ..PlantInput::default()
            },
            out: PlantOutput::default(),
            clips: ClipCounts::default(),
            k: 0,
        })
    }

    /// One sample `k`: the command through the DAC (or as is, ideal), `inputs(k, &mut
    /// input)`, the plant step, the sensors; the measured values go to `m`, the truth stays
    /// in `self.out`.
    // the six struts index several arrays in lockstep
    #[allow(clippy::needless_range_loop)]
    fn step<P, F>(
        &mut self,
        plant: &mut P,
        fm_cmd: &[f64; 6],
        inputs: F,
        m: &mut SimSample,
    ) -> Result<(), SimError>
    where
        P: Plant + ?Sized,
        F: FnOnce(usize, &mut PlantInput),
    {
        let (chain, k) = (&self.chain, self.k);
        let sat = &mut self.clips;
        for i in 0..6 {
            if self.mode.ideal {
                self.input.f_m[i] = fm_cmd[i];
            } else {
                let (f, clip) = chain.dac.apply(fm_cmd[i]);
                sat.dac[i] += clip as usize;
                self.input.f_m[i] = f;
            }
        }
        inputs(k, &mut self.input);
        plant.step(&self.input, &mut self.out)?;
        let out = &self.out;
        m.t = k as f64 * self.dt;
        for i in 0..6 {
            m.fm[i] = self.input.f_m[i];
        }
        if self.mode.ideal {
            for i in 0..6 {
                m.fb[i] = out.f_b[i];
                m.acc[i] = out.acc[i];
                let e = out.extension[i].abs();
                sat.stroke[i] += (e > chain.stroke_m) as usize;
                if !(e <= sat.max_abs_extension_m[i]) {
                    sat.max_abs_extension_m[i] = e;
                }
            }
        } else {
            for i in 0..6 {
                let noise: f64 = self.rng.sample(StandardNormal);
                let (f, clip) = chain
                    .force_adc
                    .apply(out.f_b[i] + chain.force_noise_rms * noise);
                sat.force_adc[i] += clip as usize;
                m.fb[i] = f;
            }
            for i in 0..6 {
                let noise: f64 = self.rng.sample(StandardNormal);
                let (a, clip) = chain
                    .acc_adc
                    .apply(out.acc[i] + chain.acc_noise_rms * noise);
                sat.acc_adc[i] += clip as usize;
                m.acc[i] = a;
                let e = out.extension[i].abs();
                sat.stroke[i] += (e > chain.stroke_m) as usize;
                if !(e <= sat.max_abs_extension_m[i]) {
                    sat.max_abs_extension_m[i] = e;
                }
            }
        }
        m.truth = *out;
        self.k += 1;
        Ok(())
    }
}

/// The experiment loop of [`run_experiment_with`]; `observe(k, &input, &output)` sees the
/// plant's true signals of every sample. With `mode.ideal` the chain is bypassed: the motor
/// force is the command, the recorded `fb`/`acc` are the plant's true `f_b`/`acc`, no noise is
/// drawn and only the stroke is counted (the converter clip counts stay zero).
// Indexing `fm_cmd[i][k]` is safe: `check_excitation` has checked 6 channels of `n` samples.
#[allow(clippy::needless_range_loop)]
pub(super) fn run<P, F, O>(
    plant: &mut P,
    fm_cmd: &[Vec<f64>],
    chain: &ChainConfig,
    mode: RunMode,
    mut inputs: F,
    mut observe: O,
) -> Result<Record, SimError>
where
    P: Plant + ?Sized,
    F: FnMut(usize, &mut PlantInput),
    O: FnMut(usize, &PlantInput, &PlantOutput),
{
    chain.check()?;
    let n = check_excitation(fm_cmd)?;
    let mut st = Stepper::new(plant, chain, mode)?;
    let col = || Vec::with_capacity(n);
    let cols = || std::array::from_fn::<Vec<f64>, 6, _>(|_| col());
    let mut t = col();
    let mut fm = cols();
    let mut fb = cols();
    let mut acc = cols();
    let mut m = SimSample::default();
    for k in 0..n {
        let cmd: [f64; 6] = std::array::from_fn(|i| fm_cmd[i][k]);
        st.step(plant, &cmd, &mut inputs, &mut m)?;
        t.push(m.t);
        for i in 0..6 {
            fm[i].push(m.fm[i]);
            fb[i].push(m.fb[i]);
            acc[i].push(m.acc[i]);
        }
        observe(k, &st.input, &st.out);
    }
    Ok(Record {
        rate_hz: chain.sample_rate_hz,
        t,
        fm: Some(fm),
        fb,
        acc,
        clips: Some(st.clips),
    })
}

/// One simulated sample of a [`Simulator`]: what the measurement chain recorded (the
/// columns of a [`Record`]) and the plant's true signals.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct SimSample {
    /// Sample time `t_k = k / sample_rate_hz` (s), computed as `k * (1 / sample_rate_hz)`.
    pub t: f64,
    /// The applied motor forces (N): the DAC's output, or the command with ideal sensors.
    pub fm: [f64; 6],
    /// Measured base forces `fb1..6` (N): noise and force ADC, or the true `f_b` (ideal).
    pub fb: [f64; 6],
    /// Measured strut-axis accelerations `acc1..6` (m/s^2): noise and accelerometer ADC, or
    /// the true `acc` (ideal).
    pub acc: [f64; 6],
    /// The plant's true signals of this sample ([`PlantOutput`]).
    pub truth: PlantOutput,
}

/// A simulated experiment stepped sample by sample or block by block, in memory that does
/// not grow with its length: the loop of [`run_experiment`] (and of
/// [`super::simulate`]) with its state (plant, noise stream, clip counts) held between
/// calls. Feeding the commands of `fm_cmd` in order through [`Simulator::step_block`] (in
/// blocks of any sizes) gives, sample for sample and bit for bit, the record
/// [`super::simulate`] returns for the same options; the base is at rest and there is no
/// exogenous wrench.
pub struct Simulator {
    plant: Box<dyn Plant>,
    st: Stepper,
}

impl std::fmt::Debug for Simulator {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Simulator")
            .field("samples", &self.st.k)
            .field("rate_hz", &self.st.chain.sample_rate_hz)
            .finish_non_exhaustive()
    }
}

impl Simulator {
    /// A simulator of `plant` through `chain` (noise seed `seed`; `ideal` bypasses the DAC,
    /// the noise and the ADCs as [`super::SimulateOptions::ideal_sensors`]). The plant is reset.
    ///
    /// # Errors
    /// [`SimError::BadConfig`] for a bad chain; [`SimError::SampleRate`] when the plant's
    /// `dt` is not `1 / sample_rate_hz` (to 1e-9 relative).
    pub fn new(
        mut plant: Box<dyn Plant>,
        chain: &ChainConfig,
        seed: u64,
        ideal: bool,
    ) -> Result<Self, SimError> {
        chain.check()?;
        let st = Stepper::new(plant.as_mut(), chain, RunMode { seed, ideal })?;
        Ok(Self { plant, st })
    }

    /// Simulate one sample with the motor force commands `fm_cmd` (N, struts 1..6), held
    /// over the sample period, into `out`.
    ///
    /// # Errors
    /// [`SimError::Excitation`] for a non-finite command (naming channel and sample); the
    /// plant's errors ([`SimError::Diverged`]).
    pub fn step(&mut self, fm_cmd: &[f64; 6], out: &mut SimSample) -> Result<(), SimError> {
        if let Some((c, v)) = fm_cmd.iter().enumerate().find(|(_, v)| !v.is_finite()) {
            return Err(SimError::Excitation(format!(
                "channel {} sample {} is not finite ({v})",
                c + 1,
                self.st.k
            )));
        }
        self.st.step(self.plant.as_mut(), fm_cmd, |_, _| {}, out)
    }

    /// Simulate `fm_cmd.len()` samples (rows `[fm1..fm6]`, N) into `out[..fm_cmd.len()]`
    /// (resized to that length; no other allocation once it has the capacity).
    ///
    /// # Errors
    /// As [`Simulator::step`]; the samples before the failing one are in `out`.
    pub fn step_block(
        &mut self,
        fm_cmd: &[[f64; 6]],
        out: &mut Vec<SimSample>,
    ) -> Result<(), SimError> {
        out.resize(fm_cmd.len(), SimSample::default());
        for (cmd, o) in fm_cmd.iter().zip(out.iter_mut()) {
            self.step(cmd, o)?;
        }
        Ok(())
    }

    /// Samples simulated so far.
    pub fn samples(&self) -> usize {
        self.st.k
    }

    /// Sample rate (Hz) of the chain.
    pub fn rate_hz(&self) -> f64 {
        self.st.chain.sample_rate_hz
    }

    /// DAC/ADC clipping and stroke counts so far (those of the record's `clips`).
    pub fn clips(&self) -> &ClipCounts {
        &self.st.clips
    }
}

/// Measured Coriolis energy ratios of an experiment (for comparison with the bound of
/// Chen & McInroy Appendix eq. (28)), per strut and over all struts. Each is an energy of a
/// difference divided by the energy `E_1 = sum_k acc_meas[k]^2` of the measured acceleration.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CoriolisRatio {
    /// `sum (u_i0 . p'' - u_i . p'')^2 / sum acc_meas^2`: the linear model's `p_s''` (fixed home
    /// direction) against the accelerometer (current direction), per strut.
    pub fixed_axis: [f64; 6],
    /// The same over all struts (sums over struts and samples).
    pub fixed_axis_total: f64,
    /// `E_2 / E_1 = sum (u_i' . p_i')^2 / sum acc_meas^2`: the Coriolis term of Chen & McInroy
    /// Sec. IV (`l'' = p_u'' + C` for a base at rest), per strut.
    pub coriolis: [f64; 6],
    /// The same over all struts.
    pub coriolis_total: f64,
}

/// The measured Coriolis energy ratios of an experiment ([`CoriolisRatio`]), from its measured
/// accelerations and its truth ([`run_experiment_with_truth`]).
///
/// # Errors
/// [`SimError::Record`] when the measured acceleration of a strut has zero energy.
pub fn coriolis_energy_ratio(exp: &Experiment) -> Result<CoriolisRatio, SimError> {
    let (rec, tr) = (&exp.record, &exp.truth);
    let mut fixed = [0.0; 6];
    let mut cor = [0.0; 6];
    let (mut ef, mut ec, mut e1) = (0.0, 0.0, 0.0);
    for i in 0..6 {
        let meas: f64 = rec.acc[i].iter().map(|a| a * a).sum();
        if !(meas > 0.0) {
            return Err(SimError::Record(format!(
                "strut {}: the measured acceleration has zero energy",
                i + 1
            )));
        }
        let df: f64 = tr.acc_fixed[i]
            .iter()
            .zip(&tr.acc[i])
            .map(|(a, b)| (a - b) * (a - b))
            .sum();
        let dc: f64 = tr.coriolis[i].iter().map(|c| c * c).sum();
        fixed[i] = df / meas;
        cor[i] = dc / meas;
        ef += df;
        ec += dc;
        e1 += meas;
    }
    Ok(CoriolisRatio {
        fixed_axis: fixed,
        fixed_axis_total: ef / e1,
        coriolis: cor,
        coriolis_total: ec / e1,
    })
}
