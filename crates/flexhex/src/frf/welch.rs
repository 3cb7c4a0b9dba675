//! The Welch engine: segment, detrend, window, one real FFT per channel and segment.

use super::{FrfError, WelchConfig};
use crate::signal::window::hann;
use num_complex::Complex64;
use realfft::{RealFftPlanner, RealToComplex};
use std::sync::Arc;

/// Segmenting and transforming state, reused over segments (no allocation per segment).
pub(crate) struct Engine {
    pub nperseg: usize,
    pub step: usize,
    pub nfreq: usize,
    detrend_mean: bool,
    window: Vec<f64>,
    r2c: Arc<dyn RealToComplex<f64>>,
    inbuf: Vec<f64>,
    scratch: Vec<Complex64>,
    spec: Vec<Complex64>,
    /// Spectra of a batch of segments, split into real and imaginary parts:
    /// `re[(channel * BATCH + slot) * nfreq + k]`.
    re: Vec<f64>,
    im: Vec<f64>,
}

/// Segments transformed before their products are accumulated (each accumulator is then
/// read and written once per batch instead of once per segment).
const BATCH: usize = 8;
/// Frequency bins per block of the accumulation loop (keeps the block in cache).
const CHUNK: usize = 128;

/// Check the segmenting parameters: `nperseg >= 2`, `noverlap < nperseg`.
pub(crate) fn check_config(cfg: &WelchConfig) -> Result<(), FrfError> {
    if cfg.nperseg < 2 {
        return Err(FrfError::Config {
            name: "nperseg",
            value: cfg.nperseg,
            rule: "must be at least 2".into(),
        });
    }
    let noverlap = cfg.noverlap();
    if noverlap >= cfg.nperseg {
        return Err(FrfError::Config {
            name: "noverlap",
            value: noverlap,
            rule: format!("must be below nperseg = {}", cfg.nperseg),
        });
    }
    Ok(())
}

/// The error of a record of `n` samples shorter than one segment.
pub(crate) fn too_short(cfg: &WelchConfig, n: usize) -> FrfError {
    FrfError::Config {
        name: "nperseg",
        value: cfg.nperseg,
        rule: format!("must not exceed the number of samples, {n}"),
    }
}

pub(crate) fn validate(
    channels: &[(&str, usize, &[f64])],
    rate_hz: f64,
    cfg: &WelchConfig,
) -> Result<usize, FrfError> {
    if !(rate_hz.is_finite() && rate_hz > 0.0) {
        return Err(FrfError::Rate(rate_hz));
    }
    let n = channels.first().map_or(0, |c| c.2.len());
    for &(kind, index, x) in channels {
        if x.len() != n {
            return Err(FrfError::Length {
                channel: format!("{kind} {index}"),
                len: x.len(),
                expected: n,
            });
        }
        if let Some(k) = x.iter().position(|v| !v.is_finite()) {
            return Err(FrfError::NonFinite {
                channel: format!("{kind} {index}"),
                sample: k,
                value: x[k],
            });
        }
    }
    check_config(cfg)?;
    if n < cfg.nperseg {
        return Err(too_short(cfg, n));
    }
    Ok(n)
}

impl Engine {
    pub fn new(nchannels: usize, cfg: &WelchConfig) -> Self {
        let nfreq = cfg.nperseg / 2 + 1;
        let nperseg = cfg.nperseg;
        let step = nperseg - cfg.noverlap();
        let mut planner = RealFftPlanner::<f64>::new();
        let r2c = planner.plan_fft_forward(nperseg);
        let inbuf = r2c.make_input_vec();
        let scratch = r2c.make_scratch_vec();
        let spec = r2c.make_output_vec();
        Self {
            nperseg,
            step,
            nfreq,
            detrend_mean: cfg.detrend_mean,
            window: hann(nperseg),
            re: vec![0.0; nchannels * BATCH * nfreq],
            im: vec![0.0; nchannels * BATCH * nfreq],
            r2c,
            inbuf,
            scratch,
            spec,
        }
    }

    /// Segments of `n` samples: `floor((n - noverlap) / step)` (0 below `nperseg`).
    pub fn segments_of(&self, n: usize) -> usize {
        if n < self.nperseg {
            0
        } else {
            (n - self.nperseg) / self.step + 1
        }
    }

    /// Sum of squared window samples.
    pub fn window_power(&self) -> f64 {
        self.window.iter().map(|w| w * w).sum()
    }

    /// Density scaling of a one-sided spectrum bin `k`: `c / (rate_hz sum w^2)` with `c = 2`
    /// except at DC and (even `nperseg`) Nyquist, where `c = 1` (as scipy).
    pub fn density_scale(&self, k: usize, rate_hz: f64) -> f64 {
        let base = 1.0 / (rate_hz * self.window_power());
        let nyquist = self.nperseg.is_multiple_of(2) && k == self.nperseg / 2;
        if k == 0 || nyquist { base } else { 2.0 * base }
    }

    /// Transform one segment (`segs[c]`, `nperseg` samples of channel `c`) of every channel
    /// into batch slot `slot`.
    fn transform(&mut self, slot: usize, segs: &[Vec<f64>]) {
        let nf = self.nfreq;
        for (c, seg) in segs.iter().enumerate() {
            let seg = &seg[..self.nperseg];
            let mean = if self.detrend_mean {
                seg.iter().sum::<f64>() / self.nperseg as f64
            } else {
                0.0
            };
            for ((b, &v), &w) in self.inbuf.iter_mut().zip(seg).zip(&self.window) {
                *b = (v - mean) * w;
            }
            // Lengths come from the plan, so the transform cannot fail.
            let _ =
                self.r2c
                    .process_with_scratch(&mut self.inbuf, &mut self.spec, &mut self.scratch);
            let off = (c * BATCH + slot) * nf;
            for ((r, i), z) in self.re[off..off + nf]
                .iter_mut()
                .zip(&mut self.im[off..off + nf])
                .zip(&self.spec)
            {
                *r = z.re;
                *i = z.im;
            }
        }
    }

    /// Add `conj(X_a[k]) X_b[k]` of the first `count` batch slots to the sums of each pair
    /// `(a, b)` of channel indices (scipy's `csd(a, b)` convention; `a == b` gives the auto
    /// spectrum with a zero imaginary part), slot by slot in segment order. Unscaled:
    /// multiply by [`Engine::density_scale`] / segments.
    fn accumulate(
        &self,
        count: usize,
        pairs: &[(usize, usize)],
        acc_re: &mut [f64],
        acc_im: &mut [f64],
    ) {
        let nf = self.nfreq;
        for k0 in (0..nf).step_by(CHUNK) {
            let k1 = (k0 + CHUNK).min(nf);
            for (q, &(a, b)) in pairs.iter().enumerate() {
                let sr = &mut acc_re[q * nf + k0..q * nf + k1];
                let si = &mut acc_im[q * nf + k0..q * nf + k1];
                for slot in 0..count {
                    let oa = (a * BATCH + slot) * nf;
                    let ob = (b * BATCH + slot) * nf;
                    let ar = &self.re[oa + k0..oa + k1];
                    let ai = &self.im[oa + k0..oa + k1];
                    let br = &self.re[ob + k0..ob + k1];
                    let bi = &self.im[ob + k0..ob + k1];
                    for (((((r, i), &xr), &xi), &yr), &yi) in sr
                        .iter_mut()
                        .zip(si.iter_mut())
                        .zip(ar)
                        .zip(ai)
                        .zip(br)
                        .zip(bi)
                    {
                        *r += xr * yr + xi * yi;
                        *i += xr * yi - xi * yr;
                    }
                }
            }
        }
    }

    pub fn freq_hz(&self, rate_hz: f64) -> Vec<f64> {
        (0..self.nfreq)
            .map(|k| k as f64 * rate_hz / self.nperseg as f64)
            .collect()
    }
}

/// The streaming core of every Welch estimate: a buffer of one segment per channel (the
/// samples since the current segment's start, at most `nperseg`), a batch of transformed
/// segments and the unscaled pair sums. A segment is transformed as soon as its last sample
/// arrives and its products are added in segment order, so the sums are bit-identical
/// whatever the chunking of the input. Memory: `channels x nperseg` samples, `channels x
/// BATCH x nfreq` spectra and `pairs x nfreq` sums, independent of the record length.
pub(crate) struct Stream {
    pub engine: Engine,
    pairs: Vec<(usize, usize)>,
    ring: Vec<Vec<f64>>,
    pending: usize,
    /// Complete segments seen.
    pub segments: usize,
    /// Samples seen (per channel).
    pub samples: usize,
    acc_re: Vec<f64>,
    acc_im: Vec<f64>,
}

impl Stream {
    /// A stream of `nchannels` channels accumulating `pairs`; `cfg` checked by the caller
    /// ([`check_config`]).
    pub fn new(nchannels: usize, pairs: Vec<(usize, usize)>, cfg: &WelchConfig) -> Self {
        let engine = Engine::new(nchannels, cfg);
        let nf = engine.nfreq;
        let np = cfg.nperseg;
        Self {
            ring: (0..nchannels).map(|_| Vec::with_capacity(np)).collect(),
            acc_re: vec![0.0; pairs.len() * nf],
            acc_im: vec![0.0; pairs.len() * nf],
            pairs,
            engine,
            pending: 0,
            segments: 0,
            samples: 0,
        }
    }

    /// Number of channels.
    pub fn channels(&self) -> usize {
        self.ring.len()
    }

    /// Add a chunk: `chunk[c]` the next samples of channel `c`, all of the same length and
    /// finite (checked by the caller).
    pub fn push(&mut self, chunk: &[&[f64]]) {
        let len = chunk.first().map_or(0, |c| c.len());
        let np = self.engine.nperseg;
        let mut off = 0;
        while off < len {
            let fill = self.ring.first().map_or(0, Vec::len);
            let take = (np - fill).min(len - off);
            for (r, x) in self.ring.iter_mut().zip(chunk) {
                r.extend_from_slice(&x[off..off + take]);
            }
            off += take;
            if fill + take == np {
                self.segment_complete();
            }
        }
        self.samples += len;
    }

    /// Add one sample of every channel (`row[c]` of channel `c`, finite).
    pub fn push_row(&mut self, row: &[f64]) {
        for (r, &x) in self.ring.iter_mut().zip(row) {
            r.push(x);
        }
        self.samples += 1;
        if self.ring.first().map_or(0, Vec::len) == self.engine.nperseg {
            self.segment_complete();
        }
    }

    fn segment_complete(&mut self) {
        self.engine.transform(self.pending, &self.ring);
        self.pending += 1;
        self.segments += 1;
        if self.pending == BATCH {
            self.flush();
        }
        let step = self.engine.step;
        for r in &mut self.ring {
            r.drain(..step);
        }
    }

    fn flush(&mut self) {
        if self.pending > 0 {
            self.engine.accumulate(
                self.pending,
                &self.pairs,
                &mut self.acc_re,
                &mut self.acc_im,
            );
            self.pending = 0;
        }
    }

    /// The unscaled sums of every pair (in the order given), after the last chunk.
    pub fn sums(&mut self) -> Vec<Vec<Complex64>> {
        self.flush();
        let nf = self.engine.nfreq;
        (0..self.pairs.len())
            .map(|q| {
                self.acc_re[q * nf..(q + 1) * nf]
                    .iter()
                    .zip(&self.acc_im[q * nf..(q + 1) * nf])
                    .map(|(&r, &i)| Complex64::new(r, i))
                    .collect()
            })
            .collect()
    }
}
