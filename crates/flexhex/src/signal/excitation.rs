//! Excitation signals for identification experiments: six independent band-limited
//! channels, one per strut (motor force commands, N).
//!
//! Chen & McInroy Sec. V: "six independent random-noise signals pass through six digital
//! low-pass filters with cutoff frequencies at 80 Hz ... 256K samples" at 5 kHz; the band
//! follows the Appendix bound ([`super::coriolis`]). [`band_limited_noise`] does exactly
//! that (Gaussian white noise through a Butterworth low-pass); [`multisine`] is the
//! alternative with a lower crest factor and exact periodicity (no leakage when the FRF
//! segment length equals the period).
//!
//! Every channel has its own random stream: `ChaCha8Rng::seed_from_u64(seed)` with stream
//! number = channel index (0..5), so channel `i` does not depend on how many other channels
//! are generated.

use super::{Band, SignalError, butter, check_freq, check_rate};
use num_complex::Complex64;
use rand::RngExt;
use rand::SeedableRng;
use rand::rngs::ChaCha8Rng;
use rand_distr::StandardNormal;
use realfft::RealFftPlanner;
use std::f64::consts::PI;

/// Number of channels (struts) of an excitation.
pub const CHANNELS: usize = 6;

/// How each channel is scaled after generation.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Amplitude {
    /// Every channel has exactly this RMS value (N).
    Rms(f64),
    /// Every channel has exactly this peak absolute value (N).
    Peak(f64),
}

impl Amplitude {
    fn check(self) -> Result<(), SignalError> {
        let (name, v) = match self {
            Amplitude::Rms(v) => ("rms", v),
            Amplitude::Peak(v) => ("peak", v),
        };
        if v.is_finite() && v > 0.0 {
            Ok(())
        } else {
            Err(SignalError::Parameter {
                name,
                value: v,
                rule: "amplitude must be positive and finite",
            })
        }
    }
}

/// Band-limited Gaussian noise: white noise through a Butterworth low-pass.
#[derive(Debug, Clone, PartialEq)]
pub struct NoiseConfig {
    /// Sample rate (Hz). Default 5000 (the UW experiment).
    pub rate_hz: f64,
    /// Samples per channel. Default 262,144 (256K, the UW experiment).
    pub samples: usize,
    /// Low-pass -3 dB cutoff (Hz). Default 80 (Chen & McInroy Sec. V).
    pub cutoff_hz: f64,
    /// Butterworth order. Default 4 (the paper does not state its order).
    pub order: usize,
    /// Scaling of each channel. Default RMS 1 N.
    pub amplitude: Amplitude,
    /// Seed of the random streams.
    pub seed: u64,
}

impl Default for NoiseConfig {
    fn default() -> Self {
        Self {
            rate_hz: 5000.0,
            samples: 262_144,
            cutoff_hz: 80.0,
            order: 4,
            amplitude: Amplitude::Rms(1.0),
            seed: 0,
        }
    }
}

/// Random-phase multisine: equal-amplitude cosines on every DFT bin of one period inside
/// `[low_hz, high_hz]`, phases uniform on `[0, 2 pi)`, independent per channel.
#[derive(Debug, Clone, PartialEq)]
pub struct MultisineConfig {
    /// Sample rate (Hz).
    pub rate_hz: f64,
    /// Samples per period `P`; the lines are at `k rate_hz / P`.
    pub period_samples: usize,
    /// Number of periods (total samples = `periods * period_samples`).
    pub periods: usize,
    /// Lowest line (Hz, >= 0; the DC line is never used).
    pub low_hz: f64,
    /// Highest line (Hz, below Nyquist).
    pub high_hz: f64,
    /// Scaling of each channel.
    pub amplitude: Amplitude,
    /// Seed of the random phases.
    pub seed: u64,
}

impl Default for MultisineConfig {
    fn default() -> Self {
        Self {
            rate_hz: 5000.0,
            period_samples: 4096,
            periods: 64,
            low_hz: 0.0,
            high_hz: 80.0,
            amplitude: Amplitude::Rms(1.0),
            seed: 0,
        }
    }
}

/// A six-channel excitation: the samples and the statistics a user checks before sending it
/// out (the same [`ExcitationStats`] an [`ExcitationStream`] gives without the samples).
#[derive(Debug, Clone, PartialEq)]
pub struct Excitation {
    /// The signals, `channels[i][k]` = strut `i + 1` at time `k / stats.rate_hz` (N); every
    /// channel has `stats.samples` samples.
    pub channels: [Vec<f64>; CHANNELS],
    /// Sample rate, band, per-channel RMS, peak and crest factor, and period.
    pub stats: ExcitationStats,
}

impl Excitation {
    /// Samples per channel.
    pub fn len(&self) -> usize {
        self.channels[0].len()
    }
    /// True when there are no samples (never for a generated excitation).
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }
}

fn rng_for(seed: u64, channel: usize) -> ChaCha8Rng {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    rng.set_stream(channel as u64);
    rng
}

/// Scales each channel in place to `amplitude` and returns its statistics (the batch form of
/// [`ExcitationStream`]'s first pass: the same sums in the same order, so the same bits).
fn finish(
    rate_hz: f64,
    mut channels: [Vec<f64>; CHANNELS],
    amplitude: Amplitude,
    band_hz: (f64, f64),
    period_samples: Option<usize>,
) -> Result<Excitation, SignalError> {
    let mut acc = [Accum::ZERO; CHANNELS];
    for (a, ch) in acc.iter_mut().zip(&channels) {
        ch.iter().for_each(|&v| a.push(v));
    }
    let samples = channels[0].len();
    let (gain, stats) = scale(acc, rate_hz, samples, amplitude, band_hz, period_samples)?;
    for (ch, g) in channels.iter_mut().zip(gain) {
        ch.iter_mut().for_each(|v| *v *= g);
    }
    Ok(Excitation { channels, stats })
}

/// The largest filter warm-up [`band_limited_noise`] runs (samples per channel): 4e6, about
/// 4 s of filtering; a longer one (`cutoff_hz` tiny against `rate_hz`) is refused.
pub const MAX_WARMUP_SAMPLES: usize = 4_000_000;

/// The checks of [`band_limited_noise`] and its filter and warm-up length (samples).
fn noise_setup(cfg: &NoiseConfig) -> Result<(super::SosCascade, usize), SignalError> {
    check_rate(cfg.rate_hz)?;
    check_freq("cutoff_hz", cfg.cutoff_hz, cfg.rate_hz)?;
    if cfg.samples < 2 {
        return Err(SignalError::Count {
            name: "samples",
            value: cfg.samples,
            min: 2,
        });
    }
    cfg.amplitude.check()?;
    let sos = butter(
        cfg.order,
        Band::Lowpass {
            cutoff_hz: cfg.cutoff_hz,
        },
        cfg.rate_hz,
    )?;
    let warmup = (20.0 * cfg.rate_hz / cfg.cutoff_hz).ceil();
    if !(warmup <= MAX_WARMUP_SAMPLES as f64) {
        return Err(SignalError::Parameter {
            name: "cutoff_hz",
            value: cfg.cutoff_hz,
            rule: "the filter warm-up ceil(20 rate_hz / cutoff_hz) exceeds MAX_WARMUP_SAMPLES; raise cutoff_hz or lower rate_hz",
        });
    }
    let warmup = warmup as usize;
    Ok((sos, warmup))
}

/// Six independent channels of Gaussian white noise through an order-`order` Butterworth
/// low-pass at `cutoff_hz` ([`butter`]), each scaled to `amplitude`.
///
/// The filter runs over `ceil(20 rate_hz / cutoff_hz)` extra leading samples that are
/// discarded, so the output starts in the filter's stationary regime (no start transient).
///
/// # Errors
/// [`SignalError::Rate`], [`SignalError::Frequency`] (cutoff not in (0, Nyquist)),
/// [`SignalError::Order`], [`SignalError::Count`] (fewer than 2 samples),
/// [`SignalError::Parameter`] (amplitude not positive, or a warm-up longer than
/// [`MAX_WARMUP_SAMPLES`]).
///
/// # Example
/// ```
/// use flexhex::signal::excitation::{band_limited_noise, NoiseConfig, Amplitude};
/// let cfg = NoiseConfig { samples: 10_000, amplitude: Amplitude::Rms(2.0), seed: 7,
///                         ..NoiseConfig::default() };
/// let e = band_limited_noise(&cfg).unwrap();
/// assert_eq!(e.channels[5].len(), 10_000);
/// assert!((e.stats.rms[0] - 2.0).abs() < 1e-12);
/// ```
pub fn band_limited_noise(cfg: &NoiseConfig) -> Result<Excitation, SignalError> {
    let (sos, warmup) = noise_setup(cfg)?;
    let channels: [Vec<f64>; CHANNELS] = std::array::from_fn(|i| {
        let mut rng = rng_for(cfg.seed, i);
        let mut f = sos.filter();
        for _ in 0..warmup {
            let w: f64 = rng.sample(StandardNormal);
            f.process(w);
        }
        (0..cfg.samples)
            .map(|_| {
                let w: f64 = rng.sample(StandardNormal);
                f.process(w)
            })
            .collect()
    });
    finish(
        cfg.rate_hz,
        channels,
        cfg.amplitude,
        (0.0, cfg.cutoff_hz),
        None,
    )
}

/// Six independent random-phase multisines, exactly periodic with period
/// `period_samples`, repeated `periods` times, each scaled to `amplitude`:
/// `x_i[n] = g_i sum_{k = k_lo}^{k_hi} cos(2 pi k n / P + phi_{ik})`, `phi` uniform.
///
/// `k_lo = max(1, ceil(low_hz P / rate_hz))`, `k_hi = floor(high_hz P / rate_hz)`. Built with
/// one inverse real FFT per channel.
///
/// # Errors
/// [`SignalError::Rate`], [`SignalError::Frequency`] (`high_hz` not in (0, Nyquist)),
/// [`SignalError::Parameter`] (`low_hz` negative or above `high_hz`, amplitude not
/// positive), [`SignalError::Count`] (period under 4 samples, zero periods, or no DFT line
/// inside the band).
pub fn multisine(cfg: &MultisineConfig) -> Result<Excitation, SignalError> {
    let (periods, band_hz) = multisine_periods(cfg)?;
    let p = cfg.period_samples;
    let channels = periods.map(|period| {
        let mut x = Vec::with_capacity(p * cfg.periods);
        for _ in 0..cfg.periods {
            x.extend_from_slice(&period);
        }
        x
    });
    finish(cfg.rate_hz, channels, cfg.amplitude, band_hz, Some(p))
}

/// One unscaled period of each channel and the band of the lines used (Hz).
type Periods = ([Vec<f64>; CHANNELS], (f64, f64));

/// The checks of [`multisine`] and one unscaled period of each channel, with the band of the
/// lines used `(k_lo df, k_hi df)` (Hz).
fn multisine_periods(cfg: &MultisineConfig) -> Result<Periods, SignalError> {
    check_rate(cfg.rate_hz)?;
    check_freq("high_hz", cfg.high_hz, cfg.rate_hz)?;
    if !(cfg.low_hz.is_finite() && cfg.low_hz >= 0.0 && cfg.low_hz <= cfg.high_hz) {
        return Err(SignalError::Parameter {
            name: "low_hz",
            value: cfg.low_hz,
            rule: "must be >= 0 and <= high_hz",
        });
    }
    if cfg.period_samples < 4 {
        return Err(SignalError::Count {
            name: "period_samples",
            value: cfg.period_samples,
            min: 4,
        });
    }
    if cfg.periods < 1 {
        return Err(SignalError::Count {
            name: "periods",
            value: cfg.periods,
            min: 1,
        });
    }
    cfg.amplitude.check()?;
    let p = cfg.period_samples;
    let df = cfg.rate_hz / p as f64;
    let k_lo = ((cfg.low_hz / df).ceil() as usize).max(1);
    let k_hi = ((cfg.high_hz / df).floor() as usize).min((p - 1) / 2);
    if k_hi < k_lo {
        return Err(SignalError::Count {
            name: "multisine lines in band (raise period_samples or widen the band)",
            value: 0,
            min: 1,
        });
    }
    let mut planner = RealFftPlanner::<f64>::new();
    let c2r = planner.plan_fft_inverse(p);
    let mut spec = c2r.make_input_vec();
    let mut period = c2r.make_output_vec();
    let mut scratch = c2r.make_scratch_vec();
    let mut periods: [Vec<f64>; CHANNELS] = Default::default();
    for (i, ch) in periods.iter_mut().enumerate() {
        let mut rng = rng_for(cfg.seed, i);
        spec.iter_mut().for_each(|c| *c = Complex64::new(0.0, 0.0));
        for c in &mut spec[k_lo..=k_hi] {
            let phi: f64 = rng.random::<f64>() * 2.0 * PI;
            *c = Complex64::from_polar(0.5, phi);
        }
        // DC and Nyquist bins are zero, so the inverse transform cannot fail.
        if c2r
            .process_with_scratch(&mut spec, &mut period, &mut scratch)
            .is_err()
        {
            return Err(SignalError::Count {
                name: "period_samples (inverse FFT failed)",
                value: p,
                min: 4,
            });
        }
        *ch = period.clone();
    }
    Ok((periods, (k_lo as f64 * df, k_hi as f64 * df)))
}

/// The statistics of an excitation, known before its first sample is sent: held by a batch
/// [`Excitation`] (`stats`) and given by an [`ExcitationStream`] ([`ExcitationStream::stats`]).
#[derive(Debug, Clone, PartialEq)]
pub struct ExcitationStats {
    /// Sample rate (Hz).
    pub rate_hz: f64,
    /// Samples per channel.
    pub samples: usize,
    /// The nominal band `(low_hz, high_hz)` (for noise: `(0, cutoff_hz)`).
    pub band_hz: (f64, f64),
    /// RMS of each channel (N).
    pub rms: [f64; CHANNELS],
    /// Peak absolute value of each channel (N).
    pub peak: [f64; CHANNELS],
    /// Crest factor `peak / rms` of each channel (sqrt 2 for a single sine; about 4-5 for
    /// Gaussian noise of this length; about 3-4 for a random-phase multisine).
    pub crest_factor: [f64; CHANNELS],
    /// Exact period in samples (multisine), `None` for noise.
    pub period_samples: Option<usize>,
}

impl ExcitationStats {
    /// Samples per channel.
    pub fn len(&self) -> usize {
        self.samples
    }
    /// True when there are no samples (never for a generated excitation).
    pub fn is_empty(&self) -> bool {
        self.samples == 0
    }
}

/// Where the samples of an [`ExcitationStream`] come from.
#[derive(Debug)]
enum Source {
    /// The filter, warm-up length and seed, and per channel the random stream and the
    /// filter state after the samples taken so far.
    Noise {
        sos: super::SosCascade,
        warmup: usize,
        seed: u64,
        state: Box<[(ChaCha8Rng, super::SosFilter); CHANNELS]>,
    },
    /// One unscaled period per channel.
    Multisine([Vec<f64>; CHANNELS]),
}

/// Channel `i`'s random stream and filter right after the warm-up of [`band_limited_noise`].
fn noise_start(
    sos: &super::SosCascade,
    warmup: usize,
    seed: u64,
    i: usize,
) -> (ChaCha8Rng, super::SosFilter) {
    let mut rng = rng_for(seed, i);
    let mut f = sos.filter();
    for _ in 0..warmup {
        let w: f64 = rng.sample(StandardNormal);
        f.process(w);
    }
    (rng, f)
}

/// An excitation generated row by row, in memory that does not grow with its length: the
/// samples of [`band_limited_noise`] or [`multisine`] for the same configuration, bit for
/// bit, one row `[fm1, ..., fm6]` (N) per [`Iterator::next`].
///
/// The scaling to the requested amplitude needs each channel's RMS or peak over the whole
/// record, so construction makes a first pass over the signal (generating and discarding
/// it, accumulating `sum x^2` and `max |x|` in sample order, exactly as the batch functions
/// do) and the iterator a second one with the gain applied. Noise holds the six random
/// streams and filters (constant memory); a multisine holds one period per channel
/// (`48 period_samples` bytes).
#[derive(Debug)]
pub struct ExcitationStream {
    source: Source,
    gain: [f64; CHANNELS],
    stats: ExcitationStats,
    next: usize,
}

/// Per-channel sums in sample order: `(sum x^2, max |x|)` of the unscaled signal.
#[derive(Clone, Copy)]
struct Accum {
    sum_sq: f64,
    peak: f64,
}

impl Accum {
    const ZERO: Accum = Accum {
        sum_sq: 0.0,
        peak: 0.0,
    };
    #[inline]
    fn push(&mut self, v: f64) {
        self.sum_sq += v * v;
        self.peak = self.peak.max(v.abs());
    }
}

/// Per channel the gain to `amplitude` and the statistics of the scaled signal, from the
/// unscaled sums over `samples` samples: `rms = sqrt(sum x^2 / samples)`, `peak = max |x|`,
/// `gain = amplitude / rms` (or `/ peak`), crest factor `peak / rms` (unchanged by the gain).
///
/// # Errors
/// [`SignalError::Parameter`] when a channel's RMS is zero or not finite.
fn scale(
    acc: [Accum; CHANNELS],
    rate_hz: f64,
    samples: usize,
    amplitude: Amplitude,
    band_hz: (f64, f64),
    period_samples: Option<usize>,
) -> Result<([f64; CHANNELS], ExcitationStats), SignalError> {
    let n = samples.max(1) as f64;
    let mut gain = [0.0; CHANNELS];
    let mut rms = [0.0; CHANNELS];
    let mut peak = [0.0; CHANNELS];
    let mut crest_factor = [0.0; CHANNELS];
    for (i, a) in acc.iter().enumerate() {
        let (r, p) = ((a.sum_sq / n).sqrt(), a.peak);
        if !(r > 0.0 && r.is_finite()) {
            return Err(SignalError::Parameter {
                name: "channel rms before scaling",
                value: r,
                rule: "the generated signal is zero or not finite (band too narrow?)",
            });
        }
        let g = match amplitude {
            Amplitude::Rms(v) => v / r,
            Amplitude::Peak(v) => v / p,
        };
        gain[i] = g;
        rms[i] = r * g;
        peak[i] = p * g;
        crest_factor[i] = p / r;
    }
    let stats = ExcitationStats {
        rate_hz,
        samples,
        band_hz,
        rms,
        peak,
        crest_factor,
        period_samples,
    };
    Ok((gain, stats))
}

impl ExcitationStream {
    /// The stream of [`band_limited_noise`]`(cfg)`: the same samples, bit for bit.
    ///
    /// # Errors
    /// As [`band_limited_noise`].
    pub fn noise(cfg: &NoiseConfig) -> Result<Self, SignalError> {
        let (sos, warmup) = noise_setup(cfg)?;
        let mut acc = [Accum::ZERO; CHANNELS];
        for (i, a) in acc.iter_mut().enumerate() {
            let (mut rng, mut f) = noise_start(&sos, warmup, cfg.seed, i);
            for _ in 0..cfg.samples {
                let w: f64 = rng.sample(StandardNormal);
                a.push(f.process(w));
            }
        }
        let state = Box::new(std::array::from_fn(|i| {
            noise_start(&sos, warmup, cfg.seed, i)
        }));
        let band_hz = (0.0, cfg.cutoff_hz);
        let (gain, stats) = scale(acc, cfg.rate_hz, cfg.samples, cfg.amplitude, band_hz, None)?;
        Ok(Self {
            source: Source::Noise {
                sos,
                warmup,
                seed: cfg.seed,
                state,
            },
            gain,
            stats,
            next: 0,
        })
    }

    /// The stream of [`multisine`]`(cfg)`: the same samples, bit for bit.
    ///
    /// # Errors
    /// As [`multisine`].
    pub fn multisine(cfg: &MultisineConfig) -> Result<Self, SignalError> {
        let (periods, band_hz) = multisine_periods(cfg)?;
        let mut acc = [Accum::ZERO; CHANNELS];
        for (a, period) in acc.iter_mut().zip(&periods) {
            for _ in 0..cfg.periods {
                period.iter().for_each(|&v| a.push(v));
            }
        }
        let samples = cfg
            .period_samples
            .checked_mul(cfg.periods)
            .ok_or(SignalError::Count {
                name: "periods (periods * period_samples overflows)",
                value: cfg.periods,
                min: 1,
            })?;
        let period = Some(cfg.period_samples);
        let (gain, stats) = scale(acc, cfg.rate_hz, samples, cfg.amplitude, band_hz, period)?;
        Ok(Self {
            source: Source::Multisine(periods),
            gain,
            stats,
            next: 0,
        })
    }

    /// The statistics of the whole excitation (known before the first sample).
    pub fn stats(&self) -> &ExcitationStats {
        &self.stats
    }

    /// The first non-finite sample of the lowest channel that has one, `(channel index 0..5,
    /// value)`, scanning a fresh copy of the whole stream; `None` when every sample is
    /// finite. A channel holds a non-finite sample exactly when its scaled peak is not
    /// finite, so nothing is scanned then.
    pub fn first_non_finite(&self) -> Option<(usize, f64)> {
        let i = self.stats.peak.iter().position(|p| !p.is_finite())?;
        let source = match &self.source {
            Source::Noise {
                sos, warmup, seed, ..
            } => Source::Noise {
                sos: sos.clone(),
                warmup: *warmup,
                seed: *seed,
                state: Box::new(std::array::from_fn(|c| noise_start(sos, *warmup, *seed, c))),
            },
            Source::Multisine(p) => Source::Multisine(p.clone()),
        };
        let mut fresh = Self {
            source,
            gain: self.gain,
            stats: self.stats.clone(),
            next: 0,
        };
        fresh.find_map(|row| (!row[i].is_finite()).then_some((i, row[i])))
    }
}

impl Iterator for ExcitationStream {
    type Item = [f64; CHANNELS];

    /// The next row `[fm1, ..., fm6]` (N), `None` after `stats().samples` rows.
    fn next(&mut self) -> Option<[f64; CHANNELS]> {
        if self.next >= self.stats.samples {
            return None;
        }
        let k = self.next;
        self.next += 1;
        let g = &self.gain;
        Some(match &mut self.source {
            Source::Noise { state, .. } => std::array::from_fn(|i| {
                let (rng, f) = &mut state[i];
                let w: f64 = rng.sample(StandardNormal);
                f.process(w) * g[i]
            }),
            Source::Multisine(periods) => std::array::from_fn(|i| {
                let p = &periods[i];
                p[k % p.len()] * g[i]
            }),
        })
    }

    fn size_hint(&self) -> (usize, Option<usize>) {
        let left = self.stats.samples - self.next;
        (left, Some(left))
    }
}
