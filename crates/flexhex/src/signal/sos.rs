//! Second-order sections and their filtering (direct form II transposed, as
//! `scipy.signal.sosfilt`).

use super::SignalError;
use num_complex::Complex64;
use std::f64::consts::PI;

/// One second-order section in scipy's `sos` layout,
/// `H(z) = (b0 + b1 z^-1 + b2 z^-2) / (1 + a1 z^-1 + a2 z^-2)` with `a = [1, a1, a2]`:
/// the one SOS section type of the crate (the Butterworth cascades of [`SosCascade`], the
/// Tustin-discretized compensators of `control::discrete` and the real-time controller).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Sos {
    /// Numerator `[b0, b1, b2]`.
    pub b: [f64; 3],
    /// Denominator `[1, a1, a2]` (normalized, `a[0] = 1`).
    pub a: [f64; 3],
}

impl Sos {
    /// The identity section `H(z) = 1`.
    pub const IDENTITY: Sos = Sos {
        b: [1.0, 0.0, 0.0],
        a: [1.0, 0.0, 0.0],
    };

    /// A section from a scipy `sos` row `[b0, b1, b2, a0, a1, a2]` (unchecked).
    pub fn from_row(r: [f64; 6]) -> Self {
        Self {
            b: [r[0], r[1], r[2]],
            a: [r[3], r[4], r[5]],
        }
    }

    /// The scipy `sos` row `[b0, b1, b2, a0, a1, a2]`.
    pub fn to_row(&self) -> [f64; 6] {
        [
            self.b[0], self.b[1], self.b[2], self.a[0], self.a[1], self.a[2],
        ]
    }

    /// `H(z)` at complex `z`.
    pub fn eval(&self, z: Complex64) -> Complex64 {
        let zi = z.inv();
        let n = self.b[0] + zi * (self.b[1] + zi * self.b[2]);
        let d = self.a[0] + zi * (self.a[1] + zi * self.a[2]);
        n / d
    }

    /// Largest pole magnitude (the roots of `z^2 + a1 z + a2`).
    pub fn pole_radius(&self) -> f64 {
        let (a1, a2) = (self.a[1], self.a[2]);
        let disc = a1 * a1 - 4.0 * a2;
        if disc >= 0.0 {
            let r = disc.sqrt();
            ((-a1 + r) / 2.0).abs().max(((-a1 - r) / 2.0).abs())
        } else {
            a2.abs().sqrt()
        }
    }
}

/// A digital IIR filter as a cascade of second-order sections ([`Sos`]), `H = prod_s H_s`.
#[derive(Debug, Clone, PartialEq)]
pub struct SosCascade {
    sections: Vec<Sos>,
}

impl SosCascade {
    /// Sections given by the caller as scipy `sos` rows `[b0, b1, b2, a0, a1, a2]` (e.g. read
    /// from a file or from scipy).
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
        Ok(Self::from_sections_unchecked(sections))
    }

    pub(crate) fn from_sections_unchecked(sections: Vec<[f64; 6]>) -> Self {
        Self {
            sections: sections.into_iter().map(Sos::from_row).collect(),
        }
    }

    /// The sections, in signal order.
    pub fn sections(&self) -> &[Sos] {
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
            .map(|s| (s.b[0] + s.b[1] * z1 + s.b[2] * z2) / (s.a[0] + s.a[1] * z1 + s.a[2] * z2))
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
    sections: Vec<Sos>,
    state: Vec<[f64; 2]>,
}

impl SosFilter {
    /// Filter one sample (no allocation).
    #[inline]
    pub fn process(&mut self, x: f64) -> f64 {
        let mut v = x;
        for (s, z) in self.sections.iter().zip(self.state.iter_mut()) {
            let y = s.b[0] * v + z[0];
            z[0] = s.b[1] * v - s.a[1] * y + z[1];
            z[1] = s.b[2] * v - s.a[2] * y;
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
pub fn sosfilt(sos: &SosCascade, x: &[f64]) -> Vec<f64> {
    let mut f = sos.filter();
    let mut y = x.to_vec();
    f.process_in_place(&mut y);
    y
}
