//! Digital Butterworth filters as second-order sections.
//!
//! The design follows the classical route, step for step as `scipy.signal.butter(N, Wn,
//! btype, fs=rate_hz, output='sos')`, so its coefficients agree with scipy to rounding:
//!
//! 1. analog prototype poles `p_m = -exp(j pi m / (2N))`, `m = -N+1, -N+3, ..., N-1`
//!    (unit cutoff, no zeros, gain 1);
//! 2. prewarping of each band edge `f`: `w_a = 4 tan(pi f / rate_hz)` (rad/s, for the
//!    bilinear transform with `fs = 2`);
//! 3. frequency transformation (low-pass `s -> s / w_a`, high-pass `s -> w_a / s`,
//!    band-pass `s -> (s^2 + w_0^2) / (B s)`, `w_0 = sqrt(w_1 w_2)`, `B = w_2 - w_1`);
//! 4. bilinear transform `z = (4 + s) / (4 - s)`, zeros at infinity moved to `z = -1`;
//! 5. pairing of poles and zeros into sections, "nearest" rule of scipy's `zpk2sos`: the
//!    pole closest to the unit circle goes into the last section with its nearest zero;
//!    the overall gain sits in the first section.
//!
//! The resulting magnitude response of an order-N low-pass with cutoff `f_c` is exactly
//! `|H(e^{jw})|^2 = 1 / (1 + (tan(w/2) / tan(w_c/2))^{2N})`, `w = 2 pi f / rate_hz`.

use super::{SignalError, SosCascade, check_freq, check_rate};
use num_complex::Complex64;
use std::f64::consts::PI;

/// The pass band of a Butterworth design (edges in Hz, each strictly between 0 and Nyquist).
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Band {
    /// Low-pass with the -3 dB cutoff `cutoff_hz`.
    Lowpass {
        /// -3 dB cutoff (Hz).
        cutoff_hz: f64,
    },
    /// High-pass with the -3 dB cutoff `cutoff_hz`.
    Highpass {
        /// -3 dB cutoff (Hz).
        cutoff_hz: f64,
    },
    /// Band-pass between the -3 dB edges `low_hz < high_hz` (the design has order 2N).
    Bandpass {
        /// Lower -3 dB edge (Hz).
        low_hz: f64,
        /// Upper -3 dB edge (Hz).
        high_hz: f64,
    },
}

/// Design a digital Butterworth filter of order `order` as second-order sections.
///
/// Matches `scipy.signal.butter(order, Wn, btype, fs=rate_hz, output='sos')` (same sections
/// in the same order, to rounding). A low-/high-pass has `ceil(order / 2)` sections, a
/// band-pass `order` sections.
///
/// # Errors
/// [`SignalError::Rate`] for a non-positive rate, [`SignalError::Order`] for an order
/// outside 1..=64, [`SignalError::Frequency`] for a band edge not in (0, rate_hz / 2),
/// [`SignalError::BandOrder`] for `low_hz >= high_hz`.
///
/// # Example
/// ```
/// use flexhex::signal::{butter, Band};
/// let sos = butter(4, Band::Lowpass { cutoff_hz: 80.0 }, 5000.0).unwrap();
/// assert_eq!(sos.sections().len(), 2);
/// // unit gain at DC, -3 dB at the cutoff
/// assert!((sos.response(0.0, 5000.0).norm() - 1.0).abs() < 1e-12);
/// assert!((sos.response(80.0, 5000.0).norm_sqr() - 0.5).abs() < 1e-12);
/// ```
pub fn butter(order: usize, band: Band, rate_hz: f64) -> Result<SosCascade, SignalError> {
    check_rate(rate_hz)?;
    if !(1..=64).contains(&order) {
        return Err(SignalError::Order(order));
    }
    let warp = |f: f64| 4.0 * (PI * f / rate_hz).tan();
    // Step 1: analog prototype.
    let n = order as f64;
    let proto: Vec<Complex64> = (0..order)
        .map(|i| {
            let m = -(order as f64) + 1.0 + 2.0 * i as f64;
            -Complex64::new(0.0, PI * m / (2.0 * n)).exp()
        })
        .collect();
    // Steps 2-3: frequency transformation of (z = [], p, k = 1).
    let (z, p, k) = match band {
        Band::Lowpass { cutoff_hz } => {
            check_freq("cutoff_hz", cutoff_hz, rate_hz)?;
            let wo = warp(cutoff_hz);
            let p: Vec<Complex64> = proto.iter().map(|&q| q * wo).collect();
            (Vec::new(), p, wo.powi(order as i32))
        }
        Band::Highpass { cutoff_hz } => {
            check_freq("cutoff_hz", cutoff_hz, rate_hz)?;
            let wo = warp(cutoff_hz);
            let p: Vec<Complex64> = proto.iter().map(|&q| wo / q).collect();
            // k_hp = k * real(prod(-z) / prod(-p)) with the prototype's z = [].
            let prod: Complex64 = proto.iter().map(|&q| -q).product();
            let k = (Complex64::new(1.0, 0.0) / prod).re;
            (vec![Complex64::new(0.0, 0.0); order], p, k)
        }
        Band::Bandpass { low_hz, high_hz } => {
            check_freq("low_hz", low_hz, rate_hz)?;
            check_freq("high_hz", high_hz, rate_hz)?;
            if low_hz >= high_hz {
                return Err(SignalError::BandOrder { low_hz, high_hz });
            }
            let (w1, w2) = (warp(low_hz), warp(high_hz));
            let bw = w2 - w1;
            let wo = (w1 * w2).sqrt();
            let half: Vec<Complex64> = proto.iter().map(|&q| q * (bw / 2.0)).collect();
            let mut p: Vec<Complex64> =
                half.iter().map(|&q| q + (q * q - wo * wo).sqrt()).collect();
            p.extend(half.iter().map(|&q| q - (q * q - wo * wo).sqrt()));
            (
                vec![Complex64::new(0.0, 0.0); order],
                p,
                bw.powi(order as i32),
            )
        }
    };
    // Step 4: bilinear transform with fs = 2 (fs2 = 4).
    let fs2 = 4.0;
    let degree = p.len() - z.len();
    let mut zz: Vec<Complex64> = z.iter().map(|&q| (fs2 + q) / (fs2 - q)).collect();
    zz.extend(std::iter::repeat_n(Complex64::new(-1.0, 0.0), degree));
    let pz: Vec<Complex64> = p.iter().map(|&q| (fs2 + q) / (fs2 - q)).collect();
    let num: Complex64 = z.iter().map(|&q| fs2 - q).product();
    let den: Complex64 = p.iter().map(|&q| fs2 - q).product();
    let kz = k * (num / den).re;
    // Step 5.
    Ok(SosCascade::from_sections_unchecked(zpk2sos_nearest(
        zz, pz, kz,
    )))
}

/// Split into (complex with positive imaginary part, real), sorted as scipy's `_cplxreal`.
fn cplxreal(mut v: Vec<Complex64>) -> (Vec<Complex64>, Vec<f64>) {
    let tol = 100.0 * f64::EPSILON;
    v.sort_by(|a, b| {
        a.re.total_cmp(&b.re)
            .then(a.im.abs().total_cmp(&b.im.abs()))
    });
    let mut real = Vec::new();
    let mut pos = Vec::new();
    let mut neg = Vec::new();
    for q in v {
        if q.im.abs() <= tol * q.norm() {
            real.push(q.re);
        } else if q.im > 0.0 {
            pos.push(q);
        } else {
            neg.push(q);
        }
    }
    // Runs of (approximately) equal real part are sorted by |imag|.
    let mut start = 0;
    while start < pos.len() {
        let mut stop = start + 1;
        while stop < pos.len() && pos[stop].re - pos[stop - 1].re <= tol * pos[stop - 1].norm() {
            stop += 1;
        }
        pos[start..stop].sort_by(|a, b| a.im.abs().total_cmp(&b.im.abs()));
        if stop <= neg.len() {
            neg[start..stop].sort_by(|a, b| a.im.abs().total_cmp(&b.im.abs()));
        }
        start = stop;
    }
    let complex = pos
        .iter()
        .zip(neg.iter())
        .map(|(a, b)| (a + b.conj()) / 2.0)
        .collect();
    (complex, real)
}

/// Index into `from` of the element nearest to `to` among those of the requested kind.
fn nearest(from: &[Complex64], to: Complex64, want: Kind) -> usize {
    let mut best: Option<(usize, f64)> = None;
    for (i, q) in from.iter().enumerate() {
        let ok = match want {
            Kind::Any => true,
            Kind::Real => q.im == 0.0,
            Kind::Complex => q.im != 0.0,
        };
        let d = (q - to).norm();
        if ok && best.is_none_or(|(_, bd)| d < bd) {
            best = Some((i, d));
        }
    }
    best.map_or(0, |(i, _)| i)
}

#[derive(Clone, Copy)]
enum Kind {
    Any,
    Real,
    Complex,
}

/// The index of the entry closest to the unit circle (first on ties, as `np.argmin`).
fn worst(p: &[Complex64]) -> usize {
    let mut best = 0;
    let mut bd = f64::INFINITY;
    for (i, q) in p.iter().enumerate() {
        let d = (1.0 - q.norm()).abs();
        if d < bd {
            bd = d;
            best = i;
        }
    }
    best
}

/// One section `[b0, b1, b2, 1, a1, a2]` from up to two zeros and two poles (gain 1).
fn single(z: &[Complex64], p: &[Complex64]) -> [f64; 6] {
    let poly = |r: &[Complex64]| -> [f64; 3] {
        match r {
            [] => [0.0, 0.0, 1.0],
            [a] => [0.0, 1.0, -a.re],
            [a, b] => [1.0, -(a + b).re, (a * b).re],
            _ => [f64::NAN; 3],
        }
    };
    let b = poly(z);
    let a = poly(p);
    [b[0], b[1], b[2], a[0], a[1], a[2]]
}

/// scipy's `zpk2sos(z, p, k, pairing='nearest')` for a digital system with as many zeros
/// as poles (true after the bilinear transform).
fn zpk2sos_nearest(z: Vec<Complex64>, p: Vec<Complex64>, k: f64) -> Vec<[f64; 6]> {
    let (mut z, mut p) = (z, p);
    if p.len() % 2 == 1 {
        p.push(Complex64::new(0.0, 0.0));
        z.push(Complex64::new(0.0, 0.0));
    }
    let n_sections = p.len() / 2;
    let join = |(c, r): (Vec<Complex64>, Vec<f64>)| -> Vec<Complex64> {
        let mut v = c;
        v.extend(r.into_iter().map(|x| Complex64::new(x, 0.0)));
        v
    };
    let mut z = join(cplxreal(z));
    let mut p = join(cplxreal(p));
    let mut sos = vec![[0.0; 6]; n_sections];
    let is_real = |q: &Complex64| q.im == 0.0;
    for si in (0..n_sections).rev() {
        let p1 = p.remove(worst(&p));
        let n_real_p = p.iter().filter(|q| is_real(q)).count();
        let n_real_z = z.iter().filter(|q| is_real(q)).count();
        if is_real(&p1) && n_real_p == 0 {
            // Special case (1): the last remaining real pole.
            let z1 = z.remove(nearest(&z, p1, Kind::Real));
            sos[si] = single(
                &[z1, Complex64::new(0.0, 0.0)],
                &[p1, Complex64::new(0.0, 0.0)],
            );
        } else if p.len() + 1 == z.len() && !is_real(&p1) && n_real_p == 1 && n_real_z == 1 {
            // Special case (2): must pair with a complex zero.
            let z1 = z.remove(nearest(&z, p1, Kind::Complex));
            sos[si] = single(&[z1, z1.conj()], &[p1, p1.conj()]);
        } else {
            let p2 = if is_real(&p1) {
                let reals: Vec<usize> = (0..p.len()).filter(|&i| is_real(&p[i])).collect();
                let sub: Vec<Complex64> = reals.iter().map(|&i| p[i]).collect();
                p.remove(reals[worst(&sub)])
            } else {
                p1.conj()
            };
            if z.is_empty() {
                sos[si] = single(&[], &[p1, p2]);
            } else {
                let z1 = z.remove(nearest(&z, p1, Kind::Any));
                if !is_real(&z1) {
                    sos[si] = single(&[z1, z1.conj()], &[p1, p2]);
                } else if z.is_empty() {
                    sos[si] = single(&[z1], &[p1, p2]);
                } else {
                    let z2 = z.remove(nearest(&z, p1, Kind::Real));
                    sos[si] = single(&[z1, z2], &[p1, p2]);
                }
            }
        }
    }
    if let Some(first) = sos.first_mut() {
        for c in first.iter_mut().take(3) {
            *c *= k;
        }
    }
    sos
}
