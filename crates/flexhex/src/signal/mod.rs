//! Signal processing for identification experiments: Butterworth IIR design as
//! second-order sections, SOS filtering, windows, excitation signals, and the Appendix
//! bound of Chen & McInroy on the neglected Coriolis term.
//!
//! | item | what |
//! | --- | --- |
//! | [`butter`], [`Sos`], [`SosCascade`], [`SosFilter`], [`sosfilt`] | digital Butterworth design (bilinear transform with prewarping, as `scipy.signal.butter(..., output='sos')`) and filtering (as `scipy.signal.sosfilt`) |
//! | [`window::hann`] | periodic Hann window (as `scipy.signal.get_window('hann', n)`) |
//! | [`excitation`] | six-channel band-limited noise and random-phase multisine (Chen & McInroy Sec. V) |
//! | [`coriolis`] | the energy-ratio bound of Chen & McInroy eq. (28) and its inverse |
//!
//! Frequencies are in hertz where a name says `_hz`; a sample rate is always `rate_hz`.

mod butterworth;
pub mod coriolis;
pub mod excitation;
mod sos;
pub mod window;

pub use butterworth::{Band, butter};
pub use sos::{Sos, SosCascade, SosFilter, sosfilt};

/// Errors of the `signal` module.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum SignalError {
    /// The sample rate is not positive and finite.
    #[error("sample rate rate_hz must be positive and finite, got {0}")]
    Rate(f64),
    /// A band edge is not strictly between 0 and the Nyquist frequency.
    #[error("{name} = {value} Hz must be > 0 and below the Nyquist frequency {nyquist_hz} Hz")]
    Frequency {
        /// Which frequency (`cutoff_hz`, `low_hz`, `high_hz`).
        name: &'static str,
        /// Its value (Hz).
        value: f64,
        /// Half the sample rate (Hz).
        nyquist_hz: f64,
    },
    /// The band edges of a band-pass are not increasing.
    #[error("band-pass needs low_hz < high_hz, got low_hz = {low_hz}, high_hz = {high_hz}")]
    BandOrder {
        /// Lower edge (Hz).
        low_hz: f64,
        /// Upper edge (Hz).
        high_hz: f64,
    },
    /// The filter order is outside 1..=64.
    #[error("filter order must be in 1..=64, got {0}")]
    Order(usize),
    /// A count (samples, periods) is zero or too small.
    #[error("{name} must be at least {min}, got {value}")]
    Count {
        /// Which count.
        name: &'static str,
        /// Its value.
        value: usize,
        /// The smallest allowed value.
        min: usize,
    },
    /// A scalar parameter is out of its domain (named, with the value and the rule).
    #[error("{name} = {value}: {rule}")]
    Parameter {
        /// Which parameter.
        name: &'static str,
        /// Its value.
        value: f64,
        /// What it must satisfy.
        rule: &'static str,
    },
    /// A section matrix does not have a0 = 1 or holds non-finite values.
    #[error("second-order section {index}: {what}")]
    Section {
        /// Section index (0-based).
        index: usize,
        /// What is wrong.
        what: String,
    },
}

pub(crate) fn check_rate(rate_hz: f64) -> Result<(), SignalError> {
    if rate_hz.is_finite() && rate_hz > 0.0 {
        Ok(())
    } else {
        Err(SignalError::Rate(rate_hz))
    }
}

pub(crate) fn check_freq(name: &'static str, value: f64, rate_hz: f64) -> Result<(), SignalError> {
    let nyquist_hz = 0.5 * rate_hz;
    if value.is_finite() && value > 0.0 && value < nyquist_hz {
        Ok(())
    } else {
        Err(SignalError::Frequency {
            name,
            value,
            nyquist_hz,
        })
    }
}
