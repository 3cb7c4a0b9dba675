//! Second-order sections and their filtering (direct form II transposed, as
//! `scipy.signal.sosfilt`).

use super::SignalError;
use num_complex::Complex64;
use std::f64::consts::PI;

/// A digital IIR filter as a cascade of second-order sections.
///
/// Each section is `[b0, b1, b2, a0, a1, a2]` with `a0 = 1` (scipy's SOS layout):
/// `H_s(z) = (b0 + b1 z^-1 + b2 z^-2) / (1 + a1 z^-1 + a2 z^-2)`, `H = prod_s H_s`.
#[derive(Debug, Clone, PartialEq)]
pub struct Sos {
    sections: Vec<[f64; 6]>,
}

impl Sos {
    /// Sections given by the caller (e.g. read from a file or from scipy).
    ///
    /// # Errors
    /// [`SignalError::Section`] when there is no section, a coefficient is not finite or
    /// `a0 != 1`.
    pub fn new(sections: Vec<[f64; 6]>) -> Result<Self, SignalError> {
        if sections.is_empty() {
            return Err(SignalError::Section {
                index: 0,
                what: "no sections".into(),
            });
        }
        for (index, s) in sections.iter().enumerate() {
            if let Some(c) = s.iter().position(|c| !c.is_finite()) {
                return Err(SignalError::Section {
                    index,
                    what: format!("coefficient {c} is {}", s[c]),
                });
            }
            if s[3] != 1.0 {
                return Err(SignalError::Section {
                    index,
                    what: format!("a0 must be 1, got {}", s[3]),
                });
            }
        }
        Ok(Self { sections })
    }

    pub(crate) fn from_sections_unchecked(sections: Vec<[f64; 6]>) -> Self {
        Self { sections }
    }

    /// The sections, `[b0, b1, b2, a0, a1, a2]` each.
    pub fn sections(&self) -> &[[f64; 6]] {
        &self.sections
    }

    /// Frequency response `H(e^{j 2 pi f / rate_hz})` at `f_hz` (Hz).
    pub fn response(&self, f_hz: f64, rate_hz: f64) -> Complex64 {
        self.response_at(2.0 * PI * f_hz / rate_hz)
    }

    /// Frequency response `H(e^{jw})` at the normalized angular frequency `w` (rad/sample).
    pub fn response_at(&self, w: f64) -> Complex64 {
        let z1 = Complex64::from_polar(1.0, -w);
        let z2 = z1 * z1;
        self.sections
            .iter()
            .map(|s| (s[0] + s[1] * z1 + s[2] * z2) / (s[3] + s[4] * z1 + s[5] * z2))
            .product()
    }

    /// A filter with zero initial state.
    pub fn filter(&self) -> SosFilter {
        SosFilter {
            sections: self.sections.clone(),
            state: vec![[0.0; 2]; self.sections.len()],
        }
    }
}

/// A running SOS filter: the sections plus their internal state.
///
/// Direct form II transposed in each section, exactly the recursion of
/// `scipy.signal.sosfilt`:
/// `y = b0 x + s0`, `s0 <- b1 x - a1 y + s1`, `s1 <- b2 x - a2 y`.
#[derive(Debug, Clone, PartialEq)]
pub struct SosFilter {
    sections: Vec<[f64; 6]>,
    state: Vec<[f64; 2]>,
}

impl SosFilter {
    /// Filter one sample (no allocation).
    #[inline]
    pub fn process(&mut self, x: f64) -> f64 {
        let mut v = x;
        for (s, z) in self.sections.iter().zip(self.state.iter_mut()) {
            let y = s[0] * v + z[0];
            z[0] = s[1] * v - s[4] * y + z[1];
            z[1] = s[2] * v - s[5] * y;
            v = y;
        }
        v
    }

    /// Filter a slice in place, continuing from the current state.
    pub fn process_in_place(&mut self, x: &mut [f64]) {
        for v in x.iter_mut() {
            *v = self.process(*v);
        }
    }

    /// Reset the state to zero.
    pub fn reset(&mut self) {
        self.state.iter_mut().for_each(|z| *z = [0.0; 2]);
    }
}

/// Filter a whole signal from zero initial state (as `scipy.signal.sosfilt(sos, x)`).
pub fn sosfilt(sos: &Sos, x: &[f64]) -> Vec<f64> {
    let mut f = sos.filter();
    let mut y = x.to_vec();
    f.process_in_place(&mut y);
    y
}
