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
    pub nseg: usize,
    pub nfreq: usize,
    detrend_mean: bool,
    window: Vec<f64>,
    r2c: Arc<dyn RealToComplex<f64>>,
    inbuf: Vec<f64>,
    scratch: Vec<Complex64>,
    /// The current segment's spectra, `ffts[channel][k]`.
    pub ffts: Vec<Vec<Complex64>>,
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
    if n < cfg.nperseg {
        return Err(FrfError::Config {
            name: "nperseg",
            value: cfg.nperseg,
            rule: format!("must not exceed the number of samples, {n}"),
        });
    }
    Ok(n)
}

impl Engine {
    pub fn new(n: usize, nchannels: usize, cfg: &WelchConfig) -> Self {
        let nperseg = cfg.nperseg;
        let step = nperseg - cfg.noverlap();
        let nseg = (n - cfg.noverlap()) / step;
        let mut planner = RealFftPlanner::<f64>::new();
        let r2c = planner.plan_fft_forward(nperseg);
        let inbuf = r2c.make_input_vec();
        let scratch = r2c.make_scratch_vec();
        let nfreq = nperseg / 2 + 1;
        Self {
            nperseg,
            step,
            nseg,
            nfreq,
            detrend_mean: cfg.detrend_mean,
            window: hann(nperseg),
            ffts: vec![vec![Complex64::new(0.0, 0.0); nfreq]; nchannels],
            r2c,
            inbuf,
            scratch,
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
        let nyquist = self.nperseg % 2 == 0 && k == self.nperseg / 2;
        if k == 0 || nyquist { base } else { 2.0 * base }
    }

    /// Transform segment `s` of every channel into `self.ffts`.
    pub fn transform(&mut self, s: usize, channels: &[&[f64]]) {
        let start = s * self.step;
        for (c, x) in channels.iter().enumerate() {
            let seg = &x[start..start + self.nperseg];
            let mean = if self.detrend_mean {
                seg.iter().sum::<f64>() / self.nperseg as f64
            } else {
                0.0
            };
            for ((b, &v), &w) in self.inbuf.iter_mut().zip(seg).zip(&self.window) {
                *b = (v - mean) * w;
            }
            // Lengths come from the plan, so the transform cannot fail.
            let _ = self.r2c.process_with_scratch(
                &mut self.inbuf,
                &mut self.ffts[c],
                &mut self.scratch,
            );
        }
    }

    pub fn freq_hz(&self, rate_hz: f64) -> Vec<f64> {
        (0..self.nfreq)
            .map(|k| k as f64 * rate_hz / self.nperseg as f64)
            .collect()
    }
}

/// `acc[k] += conj(a[k]) b[k]` (scipy's `csd(a, b)` convention).
#[inline]
pub(crate) fn accumulate_cross(acc: &mut [Complex64], a: &[Complex64], b: &[Complex64]) {
    for ((s, x), y) in acc.iter_mut().zip(a).zip(b) {
        s.re += x.re * y.re + x.im * y.im;
        s.im += x.re * y.im - x.im * y.re;
    }
}

/// `acc[k] += |a[k]|^2`.
#[inline]
pub(crate) fn accumulate_auto(acc: &mut [f64], a: &[Complex64]) {
    for (s, x) in acc.iter_mut().zip(a) {
        *s += x.re * x.re + x.im * x.im;
    }
}
