//! Frequency-response estimation from measured (or simulated) input/output records:
//! Welch spectral densities, the MIMO H1 estimator and coherence.
//!
//! This is how Chen & McInroy (Sec. V, Figs. 2-4) show decoupling: Bode magnitude of the
//! estimated transfer functions from one decoupled input `u_5` to all six outputs, with
//! the coherence beneath.
//!
//! ## Method
//!
//! Every record is cut into segments of `nperseg` samples overlapping by `noverlap`
//! (segment `s` starts at `s (nperseg - noverlap)`; `floor((N - noverlap) / (nperseg -
//! noverlap))` segments, trailing samples dropped), each segment optionally has its mean
//! removed, is multiplied by the periodic Hann window `w` and transformed once with a real
//! FFT (`X_c^s[k]` for channel `c`). All spectra are then sums over segments:
//!
//! ```text
//! P_ab[k] = scale[k] / n_seg * sum_s conj(A^s[k]) B^s[k],   scale[k] = c_k / (rate_hz sum w^2)
//! ```
//!
//! with `c_k = 1` at DC and (even `nperseg`) Nyquist and 2 elsewhere: one-sided density
//! scaling, identical to `scipy.signal.csd(a, b, fs, window='hann', nperseg, noverlap,
//! detrend='constant' | False)` ([`csd`], [`welch`] for `a = b`).
//!
//! **H1**: with `S_uu[j][l] = E[U_j conj(U_l)]` (m x m, Hermitian) and `S_yu[i][j] = E[Y_i
//! conj(U_j)]` (p x m), `H = S_yu S_uu^{-1}` at every frequency, the estimator that is
//! unbiased for noise on the outputs. Solved by a Cholesky factorization of `S_uu`.
//!
//! **Streaming**: [`WelchAccumulator`], [`H1Accumulator`] and [`H1RecordAccumulator`] take
//! the samples in chunks of any size, keep one segment per channel and the spectral sums,
//! and finish into the same results as [`csd`]/[`welch`], [`h1`] and [`h1_record`] of the
//! whole record, bit for bit (those functions are one-chunk uses of them).
//!
//! The estimate is the crate's one frequency-response type [`FreqResponse`] (from `lti`),
//! with its [`Coherence`] filled in.
//!
//! **Coherence**: [`Coherence::ordinary`] is the *ordinary* coherence of each (output, input)
//! pair, `|S_yu[i][j]|^2 / (S_uu[j][j] S_yy[i][i])`, what the paper plots and what
//! `scipy.signal.coherence(u_j, y_i)` gives. With several inputs excited at once it is
//! below 1 even without noise (the other inputs also drive `y_i`); the fit of the whole
//! MIMO model to output `i` is the *multiple* coherence [`Coherence::multiple`],
//! `S_yu[i] S_uu^{-1} S_yu[i]^H / S_yy[i][i]`, which is 1 for noise-free linear data.

mod stream;
mod welch;

use crate::lti::{Coherence, FreqResponse};
use nalgebra::{DMatrix, DVector};
use num_complex::Complex64;
pub use stream::{H1Accumulator, H1RecordAccumulator, WelchAccumulator};
use welch::{Engine, validate};

/// Errors of the `frf` module.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum FrfError {
    /// The sample rate is not positive and finite.
    #[error("sample rate rate_hz must be positive and finite, got {0}")]
    Rate(f64),
    /// No input or no output channel was given.
    #[error("need at least one {0} channel")]
    NoChannels(&'static str),
    /// Channels have different lengths.
    #[error(
        "{channel} has {len} samples, expected {expected} (all channels must have the same length)"
    )]
    Length {
        /// Which channel (`input j` / `output i`, 0-based).
        channel: String,
        /// Its length.
        len: usize,
        /// The length of the first channel.
        expected: usize,
    },
    /// A sample is NaN or infinite.
    #[error("{channel} sample {sample} is {value}")]
    NonFinite {
        /// Which channel (`input j` / `output i`, 0-based).
        channel: String,
        /// Sample index (0-based).
        sample: usize,
        /// The value.
        value: f64,
    },
    /// The segmenting parameters are unusable.
    #[error("{name} = {value}: {rule}")]
    Config {
        /// Which parameter (`nperseg`, `noverlap`).
        name: &'static str,
        /// Its value.
        value: usize,
        /// What it must satisfy.
        rule: String,
    },
    /// An input channel has no power at all (after mean removal): constant or zero.
    #[error("input {0} has zero power (constant or dead channel): H1 needs every input excited")]
    DeadInput(usize),
    /// The input spectral matrix is singular at every frequency (inputs linearly dependent).
    #[error(
        "input spectral matrix is singular at all {0} frequencies: the inputs are linearly \
         dependent (excite them independently)"
    )]
    DependentInputs(usize),
    /// The measurement record lacks a channel or is malformed.
    #[error(transparent)]
    Record(#[from] crate::data::DataError),
}

/// Segmenting of a Welch estimate.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct WelchConfig {
    /// Samples per segment (also the FFT length). Resolution is `rate_hz / nperseg`.
    pub nperseg: usize,
    /// Overlap between segments; `None` means `nperseg / 2` (50 %, scipy's default).
    pub overlap: Option<usize>,
    /// Subtract each segment's mean before windowing (scipy `detrend='constant'`).
    pub detrend_mean: bool,
}

impl Default for WelchConfig {
    /// `nperseg = 4096`, 50 % overlap, mean removed.
    fn default() -> Self {
        Self {
            nperseg: 4096,
            overlap: None,
            detrend_mean: true,
        }
    }
}

impl WelchConfig {
    /// `nperseg` samples per segment, 50 % overlap, mean removed.
    pub fn new(nperseg: usize) -> Self {
        Self {
            nperseg,
            ..Self::default()
        }
    }
    /// The overlap in samples.
    pub fn noverlap(&self) -> usize {
        self.overlap.unwrap_or(self.nperseg / 2)
    }
}

/// A one-sided power spectral density (units of x squared per Hz).
#[derive(Debug, Clone, PartialEq)]
pub struct Psd {
    /// Frequencies (Hz), `k rate_hz / nperseg`, `k = 0..=nperseg/2`.
    pub freq_hz: Vec<f64>,
    /// Density at each frequency.
    pub density: Vec<f64>,
    /// Number of averaged segments.
    pub segments: usize,
}

/// A one-sided cross spectral density `P_xy = E[conj(X) Y]` (scipy's `csd(x, y)`).
#[derive(Debug, Clone, PartialEq)]
pub struct Csd {
    /// Frequencies (Hz).
    pub freq_hz: Vec<f64>,
    /// Complex density at each frequency.
    pub density: Vec<Complex64>,
    /// Number of averaged segments.
    pub segments: usize,
}

/// One-sided power spectral density of `x` (as `scipy.signal.welch(x, fs=rate_hz,
/// window='hann', nperseg, noverlap, detrend)` with density scaling and mean averaging).
///
/// # Errors
/// [`FrfError::Rate`], [`FrfError::NonFinite`], [`FrfError::Config`] (nperseg < 2, overlap
/// >= nperseg, nperseg above the record length).
pub fn welch(x: &[f64], rate_hz: f64, cfg: &WelchConfig) -> Result<Psd, FrfError> {
    validate(&[("signal", 0, x)], rate_hz, cfg)?;
    let mut a = WelchAccumulator::new(1, vec![(0, 0)], cfg)?;
    a.stream.push(&[x]);
    let mut psd = a.finish_psd(rate_hz)?;
    Ok(psd.swap_remove(0))
}

/// One-sided cross spectral density `P_xy = E[conj(X) Y]` (as `scipy.signal.csd(x, y, ...)`).
///
/// # Errors
/// As [`welch`], plus [`FrfError::Length`] when `x` and `y` differ in length.
pub fn csd(x: &[f64], y: &[f64], rate_hz: f64, cfg: &WelchConfig) -> Result<Csd, FrfError> {
    validate(&[("x", 0, x), ("y", 0, y)], rate_hz, cfg)?;
    let mut a = WelchAccumulator::new(2, vec![(0, 1)], cfg)?;
    a.stream.push(&[x, y]);
    let mut csd = a.finish_csd(rate_hz)?;
    Ok(csd.swap_remove(0))
}

/// Ordinary coherence `|P_xy|^2 / (P_xx P_yy)` (as `scipy.signal.coherence`); NaN where
/// `P_xx P_yy = 0`.
///
/// # Errors
/// As [`csd`].
pub fn coherence(x: &[f64], y: &[f64], rate_hz: f64, cfg: &WelchConfig) -> Result<Psd, FrfError> {
    let frf = h1(&[x], &[y], rate_hz, cfg).or_else(|e| match e {
        // A dead x has an undefined coherence everywhere, not an error of the caller.
        FrfError::DeadInput(_) | FrfError::DependentInputs(_) => {
            let e = Engine::new(1, cfg);
            let nan = Complex64::new(f64::NAN, f64::NAN);
            Ok(FreqResponse {
                freq_hz: e.freq_hz(rate_hz),
                h: vec![DMatrix::from_element(1, 1, nan); e.nfreq],
                coherence: Some(Coherence {
                    ordinary: vec![DMatrix::from_element(1, 1, f64::NAN); e.nfreq],
                    multiple: vec![DVector::from_element(1, f64::NAN); e.nfreq],
                    singular_bins: (0..e.nfreq).collect(),
                    segments: e.segments_of(x.len()),
                }),
            })
        }
        other => Err(other),
    })?;
    let coh = frf.coherence.ok_or(FrfError::NoChannels("coherence"))?;
    Ok(Psd {
        freq_hz: frf.freq_hz,
        density: coh.ordinary.iter().map(|g| g[(0, 0)]).collect(),
        segments: coh.segments,
    })
}

/// The MIMO H1 frequency-response estimate from `inputs` (m channels) to `outputs`
/// (p channels), with ordinary and multiple coherence (see the module docs): a
/// [`FreqResponse`] with `h[k]` p x m and `coherence: Some(..)`.
///
/// Each segment of each channel is transformed once; the m(m+1)/2 input cross spectra,
/// the p m output-input cross spectra and the p output auto spectra are accumulated from
/// those transforms into buffers allocated once.
///
/// # Errors
/// [`FrfError::NoChannels`], [`FrfError::Rate`], [`FrfError::Length`],
/// [`FrfError::NonFinite`], [`FrfError::Config`], [`FrfError::DeadInput`] (an input with
/// zero power), [`FrfError::DependentInputs`] (input spectral matrix singular at every
/// frequency).
///
/// # Example
/// ```
/// use flexhex::frf::{h1, WelchConfig};
/// // y = 2 u delayed by one sample: |H| = 2 at every frequency.
/// let u: Vec<f64> = (0..4096).map(|k| ((k * 7919) % 104_729) as f64 / 104_729.0 - 0.5).collect();
/// let y: Vec<f64> = (0..4096).map(|k| if k == 0 { 0.0 } else { 2.0 * u[k - 1] }).collect();
/// let frf = h1(&[&u], &[&y], 1000.0, &WelchConfig::new(256)).unwrap();
/// let mag = frf.h[40][(0, 0)].norm();
/// assert!((mag - 2.0).abs() < 0.05, "{mag}");
/// ```
#[allow(clippy::needless_range_loop)] // index arithmetic over (output, input, bin)
pub fn h1(
    inputs: &[&[f64]],
    outputs: &[&[f64]],
    rate_hz: f64,
    cfg: &WelchConfig,
) -> Result<FreqResponse, FrfError> {
    if inputs.is_empty() {
        return Err(FrfError::NoChannels("input"));
    }
    if outputs.is_empty() {
        return Err(FrfError::NoChannels("output"));
    }
    let named: Vec<(&str, usize, &[f64])> = inputs
        .iter()
        .enumerate()
        .map(|(j, x)| ("input", j, *x))
        .chain(outputs.iter().enumerate().map(|(i, x)| ("output", i, *x)))
        .collect();
    validate(&named, rate_hz, cfg)?;
    let mut a = H1Accumulator::new(inputs.len(), outputs.len(), cfg)?;
    let all: Vec<&[f64]> = inputs.iter().chain(outputs.iter()).copied().collect();
    a.stream.push(&all);
    a.finish(rate_hz)
}

/// Threshold on the smallest squared pivot of the unit-diagonal input matrix.
const PIVOT_TOL: f64 = 1e-12;

/// In-place Cholesky `G = L L^H` of an n x n Hermitian row-major matrix with unit diagonal;
/// `L` in the lower triangle. False when a squared pivot falls below [`PIVOT_TOL`].
#[allow(clippy::needless_range_loop)] // index arithmetic over (output, input, bin)
fn cholesky_in_place(g: &mut [Complex64], n: usize) -> bool {
    for j in 0..n {
        let mut djj = g[j * n + j].re;
        for l in 0..j {
            djj -= g[j * n + l].norm_sqr();
        }
        if djj.is_nan() || djj <= PIVOT_TOL {
            return false;
        }
        let ljj = djj.sqrt();
        g[j * n + j] = Complex64::new(ljj, 0.0);
        for i in j + 1..n {
            let mut v = g[i * n + j];
            for l in 0..j {
                v -= g[i * n + l] * g[j * n + l].conj();
            }
            g[i * n + j] = v / ljj;
        }
    }
    true
}

/// Solve `L L^H X = B` in place for the n x r row-major `B` (`L` from [`cholesky_in_place`]).
#[allow(clippy::needless_range_loop)] // index arithmetic over (output, input, bin)
fn cholesky_solve(l: &[Complex64], n: usize, b: &mut [Complex64], r: usize) {
    for c in 0..r {
        // Forward: L z = b.
        for i in 0..n {
            let mut v = b[i * r + c];
            for q in 0..i {
                v -= l[i * n + q] * b[q * r + c];
            }
            b[i * r + c] = v / l[i * n + i].re;
        }
        // Back: L^H x = z.
        for i in (0..n).rev() {
            let mut v = b[i * r + c];
            for q in i + 1..n {
                v -= l[q * n + i].conj() * b[q * r + c];
            }
            b[i * r + c] = v / l[i * n + i].re;
        }
    }
}

/// H1 of a measurement record from the decoupled inputs `u = T_u^-1 f_m` (6) to the decoupled
/// outputs `y = T_y f_b` (6) of a static decoupler (Chen & McInroy eq. 12; identities give the
/// plant from motor to base forces), at the record's rate. `tu_inv` is `T_u^-1`.
///
/// # Errors
/// [`FrfError::Record`] when the record has no motor forces; those of [`h1`].
pub fn h1_record(
    rec: &crate::data::Record,
    tu_inv: &crate::Matrix6,
    ty: &crate::Matrix6,
    cfg: &WelchConfig,
) -> Result<FreqResponse, FrfError> {
    let u = crate::data::transform(tu_inv, rec.fm("the FRF is from the motor forces")?);
    let y = crate::data::transform(ty, &rec.fb);
    let ins: Vec<&[f64]> = u.iter().map(|c| c.as_slice()).collect();
    let outs: Vec<&[f64]> = y.iter().map(|c| c.as_slice()).collect();
    h1(&ins, &outs, rec.rate_hz, cfg)
}
