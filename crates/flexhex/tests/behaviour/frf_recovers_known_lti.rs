//! The MIMO H1 estimator recovers the exact frequency response of a known discrete 2x2
//! system from noise-free data (issue 4, acceptance 2: coherence > 0.999 and magnitude
//! error < 0.05 dB in band), and its errors name what is wrong.

#![allow(clippy::needless_range_loop)]

use flexhex::frf::{FrfError, WelchConfig, h1};
use flexhex::signal::excitation::{Amplitude, NoiseConfig, band_limited_noise};
use num_complex::Complex64;
use std::f64::consts::PI;

/// A biquad `(b0 + b1 z^-1 + b2 z^-2) / (1 + a1 z^-1 + a2 z^-2)` with its own difference
/// equation (direct form I), independent of the library's filters.
#[derive(Clone, Copy)]
struct Biquad {
    b: [f64; 3],
    a: [f64; 2],
}

impl Biquad {
    /// A resonance at `f0` Hz with damping ratio `zeta` (poles at radius exp(-zeta w0 T)),
    /// numerator shape `b` (zeros, delay), scaled to the DC gain `g`.
    fn resonance(f0: f64, zeta: f64, g: f64, b: [f64; 3], rate: f64) -> Self {
        let w0 = 2.0 * PI * f0 / rate;
        let r = (-zeta * w0).exp();
        let wd = w0 * (1.0 - zeta * zeta).sqrt();
        let a = [-2.0 * r * wd.cos(), r * r];
        let scale = g * (1.0 + a[0] + a[1]) / (b[0] + b[1] + b[2]);
        Biquad {
            b: [scale * b[0], scale * b[1], scale * b[2]],
            a,
        }
    }
    fn run(&self, u: &[f64]) -> Vec<f64> {
        let mut y = vec![0.0; u.len()];
        for k in 0..u.len() {
            let x = |d: usize| if k >= d { u[k - d] } else { 0.0 };
            let yp = |d: usize| if k >= d { y[k - d] } else { 0.0 };
            y[k] = self.b[0] * x(0) + self.b[1] * x(1) + self.b[2] * x(2)
                - self.a[0] * yp(1)
                - self.a[1] * yp(2);
        }
        y
    }
    fn response(&self, f: f64, rate: f64) -> Complex64 {
        let z1 = Complex64::from_polar(1.0, -2.0 * PI * f / rate);
        (self.b[0] + self.b[1] * z1 + self.b[2] * z1 * z1)
            / (1.0 + self.a[0] * z1 + self.a[1] * z1 * z1)
    }
}

/// Segment length of the recovery test. Even noise-free, a Welch estimate has a
/// leakage error: the windowed output is not G applied to the windowed input. To first
/// order it acts as output noise with a coherence loss of about
/// `(4 pi^2 / 3) (tau_g / T)^2` (Hann window, `T = nperseg / rate`, `tau_g = |G'/G|`, the
/// group delay, about `1 / (zeta w0)` at a resonance), and the error of a weak path of a
/// MIMO system grows with the ratio of the strong path to it. The system below (zeta >=
/// 0.45, paths within a factor of about 3) and `T = 3.3 s` put the coherence loss near 3e-5,
/// and 2^20 samples (127 segments) average the remaining random error to ~0.005 dB;
/// scipy's csd-based H1 on the same kind of data gives the same figures (max 0.018 dB).
/// With 2^18 samples, nperseg 4096 and zeta = 0.2 both estimators miss 0.05 dB by up to
/// 1 dB on the weak paths: that is the estimator, not the implementation.
const NPERSEG: usize = 16_384;

#[test]
fn h1_recovers_exact_2x2_response_from_noise_free_data() {
    let rate = 5000.0;
    let n = 1 << 20;
    let cfg = NoiseConfig {
        samples: n,
        cutoff_hz: 400.0,
        order: 4,
        amplitude: Amplitude::Rms(1.0),
        seed: 11,
        ..NoiseConfig::default()
    };
    let exc = band_limited_noise(&cfg).unwrap();
    let (u1, u2) = (&exc.channels[0], &exc.channels[1]);
    let g = [
        [
            Biquad::resonance(60.0, 0.5, 1.0, [1.0, 0.0, 0.0], rate),
            Biquad::resonance(150.0, 0.6, 0.8, [0.0, 1.0, 0.0], rate),
        ],
        [
            Biquad::resonance(100.0, 0.45, 0.7, [1.0, -0.5, 0.0], rate),
            Biquad::resonance(220.0, 0.5, 1.0, [0.0, 0.0, 1.0], rate),
        ],
    ];
    let y: Vec<Vec<f64>> = (0..2)
        .map(|i| {
            let a = g[i][0].run(u1);
            let b = g[i][1].run(u2);
            a.iter().zip(&b).map(|(p, q)| p + q).collect()
        })
        .collect();
    let frf = h1(&[u1, u2], &[&y[0], &y[1]], rate, &WelchConfig::new(NPERSEG)).unwrap();
    assert_eq!(frf.noutputs(), 2);
    assert_eq!(frf.ninputs(), 2);
    assert_eq!(frf.segments(), (n - NPERSEG / 2) / (NPERSEG / 2));
    let coh = frf.coherence.as_ref().unwrap();
    let mut worst_db: f64 = 0.0;
    let mut worst_coh: f64 = 1.0;
    let mut bins = 0;
    for (k, &f) in frf.freq_hz.iter().enumerate() {
        if !(5.0..=350.0).contains(&f) {
            continue;
        }
        bins += 1;
        for i in 0..2 {
            worst_coh = worst_coh.min(coh.multiple[k][i]);
            for j in 0..2 {
                let want = g[i][j].response(f, rate);
                let got = frf.h[k][(i, j)];
                worst_db = worst_db.max((20.0 * (got.norm() / want.norm()).log10()).abs());
                let phase_err = (got / want).arg().abs();
                assert!(
                    phase_err < 0.01,
                    "phase error {phase_err} rad at {f} Hz, ({i},{j})"
                );
            }
        }
    }
    eprintln!(
        "bins {bins}: worst magnitude error {worst_db:.4} dB, min multiple coherence {worst_coh:.6}"
    );
    assert!(bins > 1000, "{bins}");
    assert!(worst_db < 0.05, "magnitude error {worst_db} dB");
    assert!(worst_coh > 0.999, "multiple coherence {worst_coh}");
    // Ordinary coherence is below 1 for a MIMO system driven by both inputs at once: it
    // is the share of output power from that input. At 220 Hz y2 is mostly from u2.
    let k = frf.freq_hz.iter().position(|&f| f >= 220.0).unwrap();
    let c21 = coh.ordinary[k][(1, 0)];
    let c22 = coh.ordinary[k][(1, 1)];
    assert!(
        c22 > 0.9 && c21 < 0.1 && (c21 + c22 - 1.0).abs() < 0.01,
        "{c21} {c22}"
    );
}

#[test]
fn h1_errors_name_the_problem() {
    let u: Vec<f64> = (0..1000).map(|k| (k as f64 * 0.37).sin()).collect();
    let short = vec![0.0; 999];
    let cfg = WelchConfig::new(256);
    let e = h1(&[&u], &[&short], 100.0, &cfg).unwrap_err();
    assert!(
        e.to_string()
            .contains("output 0 has 999 samples, expected 1000"),
        "{e}"
    );
    let mut bad = u.clone();
    bad[17] = f64::NAN;
    let e = h1(&[&u], &[&bad], 100.0, &cfg).unwrap_err();
    assert_eq!(e.to_string(), "output 0 sample 17 is NaN");
    let e = h1(&[&u], &[&u], 100.0, &WelchConfig::new(2000)).unwrap_err();
    assert!(
        matches!(
            e,
            FrfError::Config {
                name: "nperseg",
                value: 2000,
                ..
            }
        ),
        "{e}"
    );
    let e = h1(
        &[&u],
        &[&u],
        100.0,
        &WelchConfig {
            nperseg: 256,
            overlap: Some(256),
            detrend_mean: true,
        },
    )
    .unwrap_err();
    assert!(
        matches!(
            e,
            FrfError::Config {
                name: "noverlap",
                ..
            }
        ),
        "{e}"
    );
    let dead = vec![3.0; 1000];
    assert_eq!(
        h1(&[&u, &dead], &[&u], 100.0, &cfg).unwrap_err(),
        FrfError::DeadInput(1)
    );
    // Two identical inputs: S_uu singular everywhere.
    let e = h1(&[&u, &u], &[&u], 100.0, &cfg).unwrap_err();
    assert!(matches!(e, FrfError::DependentInputs(_)), "{e}");
    assert_eq!(
        h1(&[], &[&u], 100.0, &cfg).unwrap_err(),
        FrfError::NoChannels("input")
    );
    assert_eq!(
        h1(&[&u], &[&u], 0.0, &cfg).unwrap_err(),
        FrfError::Rate(0.0)
    );
}
