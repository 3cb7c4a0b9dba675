//! Noise budgets of a recording: amplitude spectral density, cumulative power spectrum and
//! cumulative amplitude spectrum per channel.
//!
//! From the one-sided Welch power spectral density `P(f_k)` (units^2/Hz, Hann window, density
//! scaling, [`crate::frf::welch`], as `scipy.signal.welch`), with bin width
//! `df = rate_hz / nperseg`:
//!
//! ```text
//! ASD(f_k) = sqrt(P(f_k))                       units/sqrt(Hz)
//! CPS(f_k) = sum_{i <= k} P(f_i) df             units^2   (integrated from 0 Hz upwards)
//! CAS(f_k) = sqrt(CPS(f_k))                     units     (RMS of the content below f_k)
//! ```
//!
//! Parseval: `CPS` at the Nyquist frequency is the mean over segments of the window-weighted
//! variance of the detrended segment, `sum_n (w_n x_n)^2 / sum_n w_n^2`; for a stationary
//! record this estimates the variance of `x`.

use super::AnalysisError;
use crate::frf::{WelchConfig, welch};

/// The noise budget of one channel.
#[derive(Debug, Clone, PartialEq)]
pub struct NoiseBudget {
    /// Frequencies (Hz), `k rate_hz / nperseg`, `k = 0..=nperseg/2`.
    pub freq_hz: Vec<f64>,
    /// Power spectral density (units^2/Hz).
    pub psd: Vec<f64>,
    /// Amplitude spectral density `sqrt(psd)` (units/sqrt(Hz)).
    pub asd: Vec<f64>,
    /// Cumulative power spectrum, from 0 Hz up to each frequency (units^2).
    pub cps: Vec<f64>,
    /// Cumulative amplitude spectrum `sqrt(cps)` (units, RMS).
    pub cas: Vec<f64>,
    /// Bin width (Hz).
    pub df_hz: f64,
    /// Number of averaged Welch segments.
    pub segments: usize,
}

impl NoiseBudget {
    /// Total RMS: the cumulative amplitude at the highest frequency (units).
    pub fn rms(&self) -> f64 {
        self.cas.last().copied().unwrap_or(0.0)
    }
}

/// The noise budget of signal `x` sampled at `rate_hz` (see the module doc).
///
/// # Errors
/// Errors of [`crate::frf::welch`] ([`AnalysisError::Frf`]): a bad rate, non-finite samples,
/// a segment length below 2 or above the record.
pub fn noise_budget(
    x: &[f64],
    rate_hz: f64,
    cfg: &WelchConfig,
) -> Result<NoiseBudget, AnalysisError> {
    let p = welch(x, rate_hz, cfg)?;
    let df = rate_hz / cfg.nperseg as f64;
    let mut acc = 0.0;
    let cps: Vec<f64> = p
        .density
        .iter()
        .map(|v| {
            acc += v * df;
            acc
        })
        .collect();
    Ok(NoiseBudget {
        asd: p.density.iter().map(|v| v.max(0.0).sqrt()).collect(),
        cas: cps.iter().map(|v| v.max(0.0).sqrt()).collect(),
        cps,
        psd: p.density,
        freq_hz: p.freq_hz,
        df_hz: df,
        segments: p.segments,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn parseval_window_weighted_variance() {
        // one segment, no overlap question: CPS at Nyquist = sum (w x)^2 / sum w^2
        let n = 256;
        let x: Vec<f64> = (0..n)
            .map(|i| ((i * 37 % 101) as f64 - 50.0) * 0.01 + (i as f64 * 0.3).sin())
            .collect();
        let cfg = WelchConfig::new(n);
        let b = noise_budget(&x, 100.0, &cfg).unwrap();
        let w = crate::signal::window::hann(n);
        let mean = x.iter().sum::<f64>() / n as f64;
        let num: f64 = x
            .iter()
            .zip(&w)
            .map(|(v, w)| ((v - mean) * w).powi(2))
            .sum();
        let den: f64 = w.iter().map(|w| w * w).sum();
        let cps = *b.cps.last().unwrap();
        assert!(
            (cps - num / den).abs() <= 1e-12 * cps,
            "{cps} vs {}",
            num / den
        );
    }
}
