//! Streaming Welch and H1 estimators: samples arrive in chunks of any size (one sample, a
//! file block, a whole record) and only one segment per channel plus the spectral sums are
//! kept, so memory does not depend on the record length.
//!
//! Segments are cut exactly as by the whole-record functions (module doc of [`super`]):
//! segment `s` starts at sample `s (nperseg - noverlap)`, is transformed as soon as its last
//! sample arrives, and its products are added to the sums in segment order. The number of
//! segments is counted as samples arrive (`floor((N - noverlap) / step)` at the end, the
//! trailing partial segment dropped). The results are therefore bit-identical to [`welch`],
//! [`csd`] and [`h1`] of the whole record, which are themselves one-chunk uses of these
//! accumulators.

use super::welch::{Stream, check_config, too_short};
use super::{Csd, FrfError, Psd, WelchConfig, cholesky_in_place, cholesky_solve};
#[allow(unused_imports)] // doc links
use super::{csd, h1, welch};
use crate::lti::{Coherence, FreqResponse};
use crate::{Matrix6, Vector6};
use nalgebra::{DMatrix, DVector};
use num_complex::Complex64;

/// First non-finite value of a chunk: `(channel, offset in the chunk, value)`.
fn first_non_finite(chunk: &[&[f64]]) -> Option<(usize, usize, f64)> {
    chunk
        .iter()
        .enumerate()
        .find_map(|(c, x)| x.iter().position(|v| !v.is_finite()).map(|k| (c, k, x[k])))
}

/// Check a chunk against `channels`: count, equal lengths, finite samples; `name(c)` names
/// channel `c` in errors; `start` is the index of the chunk's first sample in the record.
fn check_chunk(
    chunk: &[&[f64]],
    channels: usize,
    start: usize,
    name: &dyn Fn(usize) -> String,
) -> Result<(), FrfError> {
    if chunk.len() != channels {
        return Err(FrfError::Config {
            name: "channels",
            value: chunk.len(),
            rule: format!("a chunk must hold every channel of the accumulator, {channels}"),
        });
    }
    let len = chunk.first().map_or(0, |c| c.len());
    for (c, x) in chunk.iter().enumerate() {
        if x.len() != len {
            return Err(FrfError::Length {
                channel: name(c),
                len: x.len(),
                expected: len,
            });
        }
    }
    if let Some((c, k, value)) = first_non_finite(chunk) {
        return Err(FrfError::NonFinite {
            channel: name(c),
            sample: start + k,
            value,
        });
    }
    Ok(())
}

/// A streaming Welch accumulator of the cross spectra of chosen channel pairs.
///
/// For each pair `(a, b)` it accumulates `sum_s conj(X_a^s[k]) X_b^s[k]` over the segments
/// `s` (module doc of [`super`]) and finishes into the density
/// `P_ab[k] = scale[k] / n_seg sum_s conj(X_a^s[k]) X_b^s[k]` exactly as [`csd`] (and, for
/// `a == b`, [`welch`]). Memory: `channels x nperseg` samples, `8 x channels x (nperseg/2 +
/// 1)` complex spectra of a batch and `pairs x (nperseg/2 + 1)` complex sums.
///
/// # Example
/// ```
/// use flexhex::frf::{WelchAccumulator, WelchConfig, welch};
/// let x: Vec<f64> = (0..5000).map(|k| ((k * 7919) % 104_729) as f64 / 104_729.0).collect();
/// let cfg = WelchConfig::new(256);
/// let mut acc = WelchAccumulator::new(1, vec![(0, 0)], &cfg).unwrap();
/// for chunk in x.chunks(333) {
///     acc.push(&[chunk]).unwrap();
/// }
/// let streamed = acc.finish_psd(1000.0).unwrap().remove(0);
/// assert_eq!(streamed, welch(&x, 1000.0, &cfg).unwrap());
/// ```
pub struct WelchAccumulator {
    pub(super) stream: Stream,
}

impl WelchAccumulator {
    /// An accumulator of `channels` channels and the cross spectra of `pairs` (channel
    /// indices `(a, b)`, `0..channels`; scipy's `csd(a, b)` convention).
    ///
    /// # Errors
    /// [`FrfError::NoChannels`] for no channel or no pair, [`FrfError::Config`] for a bad
    /// segmenting or a pair index beyond the channels.
    pub fn new(
        channels: usize,
        pairs: Vec<(usize, usize)>,
        cfg: &WelchConfig,
    ) -> Result<Self, FrfError> {
        if channels == 0 {
            return Err(FrfError::NoChannels("signal"));
        }
        if pairs.is_empty() {
            return Err(FrfError::NoChannels("pair"));
        }
        if let Some(&(a, b)) = pairs.iter().find(|&&(a, b)| a >= channels || b >= channels) {
            return Err(FrfError::Config {
                name: "pairs",
                value: a.max(b),
                rule: format!("channel indices must be below {channels}"),
            });
        }
        check_config(cfg)?;
        Ok(Self {
            stream: Stream::new(channels, pairs, cfg),
        })
    }

    /// Add the next samples: `chunk[c]` of channel `c`, every channel the same length (any
    /// length, also 0 or 1).
    ///
    /// # Errors
    /// [`FrfError::Config`] for a wrong channel count, [`FrfError::Length`] for unequal
    /// lengths, [`FrfError::NonFinite`] (sample index in the whole record); the
    /// accumulator is then unchanged.
    pub fn push(&mut self, chunk: &[&[f64]]) -> Result<(), FrfError> {
        let start = self.stream.samples;
        check_chunk(chunk, self.stream.channels(), start, &|c| {
            format!("channel {c}")
        })?;
        self.stream.push(chunk);
        Ok(())
    }

    /// Samples seen per channel.
    pub fn samples(&self) -> usize {
        self.stream.samples
    }

    /// Complete segments seen so far.
    pub fn segments(&self) -> usize {
        self.stream.segments
    }

    fn scaled_check(&self, rate_hz: f64) -> Result<(), FrfError> {
        if !(rate_hz.is_finite() && rate_hz > 0.0) {
            return Err(FrfError::Rate(rate_hz));
        }
        if self.stream.segments == 0 {
            let nperseg = self.stream.engine.nperseg;
            return Err(too_short(&WelchConfig::new(nperseg), self.stream.samples));
        }
        Ok(())
    }

    /// The cross spectral densities of the pairs, in their order, as [`csd`].
    ///
    /// # Errors
    /// [`FrfError::Rate`]; [`FrfError::Config`] when fewer than `nperseg` samples arrived.
    pub fn finish_csd(mut self, rate_hz: f64) -> Result<Vec<Csd>, FrfError> {
        self.scaled_check(rate_hz)?;
        let sums = self.stream.sums();
        let e = &self.stream.engine;
        let nseg = self.stream.segments;
        Ok(sums
            .into_iter()
            .map(|acc| Csd {
                freq_hz: e.freq_hz(rate_hz),
                density: acc
                    .iter()
                    .enumerate()
                    .map(|(k, v)| v * (e.density_scale(k, rate_hz) / nseg as f64))
                    .collect(),
                segments: nseg,
            })
            .collect())
    }

    /// The real parts of the pair densities as power spectral densities, as [`welch`] (for
    /// auto pairs `(a, a)`; the imaginary part of those is zero).
    ///
    /// # Errors
    /// As [`WelchAccumulator::finish_csd`].
    pub fn finish_psd(mut self, rate_hz: f64) -> Result<Vec<Psd>, FrfError> {
        self.scaled_check(rate_hz)?;
        let sums = self.stream.sums();
        let e = &self.stream.engine;
        let nseg = self.stream.segments;
        Ok(sums
            .into_iter()
            .map(|acc| Psd {
                freq_hz: e.freq_hz(rate_hz),
                density: acc
                    .iter()
                    .enumerate()
                    .map(|(k, v)| v.re * e.density_scale(k, rate_hz) / nseg as f64)
                    .collect(),
                segments: nseg,
            })
            .collect())
    }
}

/// A streaming MIMO H1 estimator from `m` inputs to `p` outputs (module doc of [`super`]):
/// accumulates the `m(m+1)/2` input cross spectra, the `p m` output-input cross spectra and
/// the `p` output auto spectra, and finishes into the same [`FreqResponse`] (with
/// [`Coherence`]) as [`h1`] of the whole record, bit for bit.
///
/// # Example
/// ```
/// use flexhex::frf::{H1Accumulator, WelchConfig, h1};
/// let u: Vec<f64> = (0..4096).map(|k| ((k * 7919) % 104_729) as f64 / 104_729.0 - 0.5).collect();
/// let y: Vec<f64> = (0..4096).map(|k| if k == 0 { 0.0 } else { 2.0 * u[k - 1] }).collect();
/// let cfg = WelchConfig::new(256);
/// let mut acc = H1Accumulator::new(1, 1, &cfg).unwrap();
/// for k in 0..u.len() {
///     acc.push_row(&[u[k]], &[y[k]]).unwrap();
/// }
/// assert_eq!(acc.finish(1000.0).unwrap(), h1(&[&u], &[&y], 1000.0, &cfg).unwrap());
/// ```
pub struct H1Accumulator {
    m: usize,
    p: usize,
    row: Vec<f64>,
    pub(super) stream: Stream,
}

impl H1Accumulator {
    /// An estimator of `m` inputs and `p` outputs.
    ///
    /// # Errors
    /// [`FrfError::NoChannels`] for `m = 0` or `p = 0`; [`FrfError::Config`] for a bad
    /// segmenting (nperseg < 2, overlap >= nperseg).
    pub fn new(m: usize, p: usize, cfg: &WelchConfig) -> Result<Self, FrfError> {
        if m == 0 {
            return Err(FrfError::NoChannels("input"));
        }
        if p == 0 {
            return Err(FrfError::NoChannels("output"));
        }
        check_config(cfg)?;
        // Input pairs (j, l >= j), then per output the output-input pairs and its auto.
        // Channel indices: inputs 0..m, outputs m..m+p.
        let mut pairs = Vec::with_capacity(m * (m + 1) / 2 + p * (m + 1));
        for j in 0..m {
            for l in j..m {
                pairs.push((j, l));
            }
        }
        for i in 0..p {
            for j in 0..m {
                pairs.push((j, m + i));
            }
            pairs.push((m + i, m + i));
        }
        Ok(Self {
            m,
            p,
            row: vec![0.0; m + p],
            stream: Stream::new(m + p, pairs, cfg),
        })
    }

    fn name(&self, c: usize) -> String {
        if c < self.m {
            format!("input {c}")
        } else {
            format!("output {}", c - self.m)
        }
    }

    /// Add the next samples: `inputs[j]` of input `j` (m channels) and `outputs[i]` of
    /// output `i` (p channels), all of one length (any, also 0 or 1).
    ///
    /// # Errors
    /// [`FrfError::Config`] for a wrong channel count, [`FrfError::Length`],
    /// [`FrfError::NonFinite`] (sample index in the whole record); the accumulator is then
    /// unchanged.
    pub fn push(&mut self, inputs: &[&[f64]], outputs: &[&[f64]]) -> Result<(), FrfError> {
        let all: Vec<&[f64]> = inputs.iter().chain(outputs).copied().collect();
        if inputs.len() != self.m || outputs.len() != self.p {
            return Err(FrfError::Config {
                name: "channels",
                value: all.len(),
                rule: format!(
                    "a chunk must hold the {} inputs and {} outputs of the estimator",
                    self.m, self.p
                ),
            });
        }
        check_chunk(&all, self.m + self.p, self.stream.samples, &|c| {
            self.name(c)
        })?;
        self.stream.push(&all);
        Ok(())
    }

    /// Add one sample: `u[j]` of input `j`, `y[i]` of output `i`.
    ///
    /// # Errors
    /// As [`H1Accumulator::push`].
    pub fn push_row(&mut self, u: &[f64], y: &[f64]) -> Result<(), FrfError> {
        if u.len() != self.m || y.len() != self.p {
            return Err(FrfError::Config {
                name: "channels",
                value: u.len() + y.len(),
                rule: format!(
                    "a sample must hold the {} inputs and {} outputs of the estimator",
                    self.m, self.p
                ),
            });
        }
        for (c, &v) in u.iter().chain(y).enumerate() {
            if !v.is_finite() {
                return Err(FrfError::NonFinite {
                    channel: self.name(c),
                    sample: self.stream.samples,
                    value: v,
                });
            }
            self.row[c] = v;
        }
        self.stream.push_row(&self.row);
        Ok(())
    }

    /// Samples seen per channel.
    pub fn samples(&self) -> usize {
        self.stream.samples
    }

    /// Complete segments seen so far.
    pub fn segments(&self) -> usize {
        self.stream.segments
    }

    /// The estimate, as [`h1`] of the whole record.
    ///
    /// # Errors
    /// [`FrfError::Rate`], [`FrfError::Config`] (fewer than `nperseg` samples),
    /// [`FrfError::DeadInput`], [`FrfError::DependentInputs`].
    #[allow(clippy::needless_range_loop)] // index arithmetic over (output, input, bin)
    pub fn finish(mut self, rate_hz: f64) -> Result<FreqResponse, FrfError> {
        if !(rate_hz.is_finite() && rate_hz > 0.0) {
            return Err(FrfError::Rate(rate_hz));
        }
        if self.stream.segments == 0 {
            let nperseg = self.stream.engine.nperseg;
            return Err(too_short(&WelchConfig::new(nperseg), self.stream.samples));
        }
        let (m, p) = (self.m, self.p);
        let nf = self.stream.engine.nfreq;
        let zero = Complex64::new(0.0, 0.0);
        let mut sums = self.stream.sums().into_iter();
        // guu[j][l] for l >= j holds sum conj(U_j) U_l = conj(S_uu[j][l]).
        let mut guu: Vec<Vec<Vec<Complex64>>> = vec![vec![Vec::new(); m]; m];
        for j in 0..m {
            for l in j..m {
                guu[j][l] = sums.next().unwrap_or_default();
            }
        }
        // gyu[i][j] holds sum conj(U_j) Y_i = S_yu[i][j]; gyy[i] sum |Y_i|^2.
        let mut gyu = vec![Vec::with_capacity(m); p];
        let mut gyy = Vec::with_capacity(p);
        for row in gyu.iter_mut() {
            for _ in 0..m {
                row.push(sums.next().unwrap_or_default());
            }
            let auto: Vec<f64> = sums
                .next()
                .unwrap_or_default()
                .iter()
                .map(|c| c.re)
                .collect();
            gyy.push(auto);
        }
        for (j, row) in guu.iter().enumerate() {
            if row[j].iter().all(|c| c.re == 0.0) {
                return Err(FrfError::DeadInput(j));
            }
        }
        let mut h = vec![DMatrix::from_element(p, m, zero); nf];
        let mut coh = vec![DMatrix::from_element(p, m, 0.0); nf];
        let mut mcoh = vec![DVector::from_element(p, 0.0); nf];
        let mut singular_bins = Vec::new();
        let mut g = vec![zero; m * m];
        let mut x = vec![zero; m * p];
        let mut d = vec![0.0; m];
        for k in 0..nf {
            for i in 0..p {
                for j in 0..m {
                    let num = gyu[i][j][k].norm_sqr();
                    let den = guu[j][j][k].re * gyy[i][k];
                    coh[k][(i, j)] = if den > 0.0 { num / den } else { f64::NAN };
                }
            }
            // Normalized input matrix G = D^-1/2 S_uu D^-1/2 (unit diagonal), row-major.
            for j in 0..m {
                d[j] = guu[j][j][k].re.sqrt();
            }
            let ok = d.iter().all(|&v| v > 0.0) && {
                for j in 0..m {
                    for l in 0..m {
                        // S_uu[j][l] = E[U_j conj(U_l)] = conj(guu[j][l]) for l >= j.
                        let v = if l >= j {
                            guu[j][l][k].conj()
                        } else {
                            guu[l][j][k]
                        };
                        g[j * m + l] = v / (d[j] * d[l]);
                    }
                }
                cholesky_in_place(&mut g, m)
            };
            if !ok {
                singular_bins.push(k);
                for i in 0..p {
                    for j in 0..m {
                        h[k][(i, j)] = Complex64::new(f64::NAN, f64::NAN);
                    }
                    mcoh[k][i] = f64::NAN;
                }
                continue;
            }
            // Solve G X = R^H with R = S_yu D^-1/2 scaled: X[:, i] = G^-1 (D^-1/2 S_yu[i]^H).
            for i in 0..p {
                for j in 0..m {
                    x[j * p + i] = gyu[i][j][k].conj() / d[j];
                }
            }
            cholesky_solve(&g, m, &mut x, p);
            for i in 0..p {
                let mut fit = 0.0;
                for j in 0..m {
                    // H = S_yu S_uu^-1 = (D^-1/2 X)^H.
                    let hij = (x[j * p + i] / d[j]).conj();
                    h[k][(i, j)] = hij;
                    fit += (hij * gyu[i][j][k].conj()).re;
                }
                mcoh[k][i] = if gyy[i][k] > 0.0 {
                    fit / gyy[i][k]
                } else {
                    f64::NAN
                };
            }
        }
        if singular_bins.len() == nf {
            return Err(FrfError::DependentInputs(nf));
        }
        Ok(FreqResponse {
            freq_hz: self.stream.engine.freq_hz(rate_hz),
            h,
            coherence: Some(Coherence {
                ordinary: coh,
                multiple: mcoh,
                singular_bins,
                segments: self.stream.segments,
            }),
        })
    }
}

/// A streaming H1 of a measurement record through a static decoupler (as
/// [`super::h1_record`]): each [`crate::data::Sample`] gives `u = T_u^-1 f_m` (6) and
/// `y = T_y f_b` (6), fed to an [`H1Accumulator`].
pub struct H1RecordAccumulator {
    tu_inv: Matrix6,
    ty: Matrix6,
    h1: H1Accumulator,
}

impl H1RecordAccumulator {
    /// The estimator of the decoupler `(T_u^-1, T_y)` (identities: the plant from motor to
    /// base forces).
    ///
    /// # Errors
    /// As [`H1Accumulator::new`].
    pub fn new(tu_inv: &Matrix6, ty: &Matrix6, cfg: &WelchConfig) -> Result<Self, FrfError> {
        Ok(Self {
            tu_inv: *tu_inv,
            ty: *ty,
            h1: H1Accumulator::new(6, 6, cfg)?,
        })
    }

    /// Add one sample (it must carry the motor forces).
    ///
    /// # Errors
    /// [`FrfError::Record`] for a sample without motor forces; as
    /// [`H1Accumulator::push_row`].
    pub fn push_sample(&mut self, s: &crate::data::Sample) -> Result<(), FrfError> {
        let fm = s.fm.ok_or(crate::data::DataError::Missing {
            channel: "motor force (fm1..fm6)",
            needed_for: "the FRF is from the motor forces",
        })?;
        let u = self.tu_inv * Vector6::from_fn(|i, _| fm[i]);
        let y = self.ty * Vector6::from_fn(|i, _| s.fb[i]);
        self.h1.push_row(u.as_slice(), y.as_slice())
    }

    /// Samples seen.
    pub fn samples(&self) -> usize {
        self.h1.samples()
    }

    /// The estimate, as [`super::h1_record`] of the whole record.
    ///
    /// # Errors
    /// As [`H1Accumulator::finish`].
    pub fn finish(self, rate_hz: f64) -> Result<FreqResponse, FrfError> {
        self.h1.finish(rate_hz)
    }
}
