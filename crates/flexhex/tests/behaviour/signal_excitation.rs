//! Excitation signals: six independent band-limited channels (Chen & McInroy Sec. V),
//! seeded, scaled exactly; multisines exactly periodic with flat line spectra.

#![allow(clippy::needless_range_loop)]

use flexhex::frf::{WelchConfig, welch};
use flexhex::signal::excitation::{
    Amplitude, MultisineConfig, NoiseConfig, band_limited_noise, multisine,
};
use flexhex::signal::{Band, SignalError, butter};
use realfft::RealFftPlanner;

fn noise_cfg(seed: u64) -> NoiseConfig {
    NoiseConfig {
        samples: 1 << 16,
        seed,
        ..NoiseConfig::default()
    }
}

#[test]
fn defaults_are_the_uw_experiment() {
    let d = NoiseConfig::default();
    assert_eq!((d.rate_hz, d.samples, d.cutoff_hz), (5000.0, 262_144, 80.0));
}

#[test]
fn noise_is_seeded_scaled_and_independent() {
    let a = band_limited_noise(&noise_cfg(3)).unwrap();
    let b = band_limited_noise(&noise_cfg(3)).unwrap();
    let c = band_limited_noise(&noise_cfg(4)).unwrap();
    assert_eq!(a, b);
    assert_ne!(a.channels[0], c.channels[0]);
    assert_eq!(a.len(), 1 << 16);
    for i in 0..6 {
        assert!((a.stats.rms[i] - 1.0).abs() < 1e-12);
        let rms = (a.channels[i].iter().map(|v| v * v).sum::<f64>() / a.len() as f64).sqrt();
        assert!((rms - 1.0).abs() < 1e-12);
        assert!(
            a.stats.crest_factor[i] > 3.0 && a.stats.crest_factor[i] < 6.0,
            "{}",
            a.stats.crest_factor[i]
        );
    }
    // Channels are mutually uncorrelated (|rho| < 0.05 for 65536 samples of 80 Hz noise:
    // about 2100 independent samples, rho std ~ 0.02).
    for i in 0..6 {
        for j in i + 1..6 {
            let rho: f64 = a.channels[i]
                .iter()
                .zip(&a.channels[j])
                .map(|(x, y)| x * y)
                .sum::<f64>()
                / a.len() as f64;
            assert!(rho.abs() < 0.08, "channels {i},{j}: rho = {rho}");
        }
    }
    let p = band_limited_noise(&NoiseConfig {
        amplitude: Amplitude::Peak(5.0),
        ..noise_cfg(3)
    })
    .unwrap();
    for i in 0..6 {
        let peak = p.channels[i].iter().fold(0.0f64, |m, v| m.max(v.abs()));
        assert!((peak - 5.0).abs() < 1e-12 && (p.stats.peak[i] - 5.0).abs() < 1e-12);
    }
}

#[test]
fn noise_spectrum_follows_the_filter() {
    let e = band_limited_noise(&NoiseConfig {
        samples: 1 << 18,
        ..noise_cfg(9)
    })
    .unwrap();
    let sos = butter(4, Band::Lowpass { cutoff_hz: 80.0 }, 5000.0).unwrap();
    let psd = welch(&e.channels[2], 5000.0, &WelchConfig::new(1024)).unwrap();
    // Average the PSD / |H|^2 ratio in band; it must be flat (white noise in).
    let mut level = Vec::new();
    for (k, &f) in psd.freq_hz.iter().enumerate() {
        if (5.0..=120.0).contains(&f) {
            level.push(psd.density[k] / sos.response(f, 5000.0).norm_sqr());
        }
    }
    let mean = level.iter().sum::<f64>() / level.len() as f64;
    for (i, l) in level.iter().enumerate() {
        assert!((l / mean - 1.0).abs() < 0.3, "bin {i}: {l} vs mean {mean}");
    }
    // Well above the cutoff the power is down by the design's roll-off.
    let k300 = psd.freq_hz.iter().position(|&f| f >= 300.0).unwrap();
    let drop_db = 10.0 * (psd.density[k300] / mean).log10();
    let want_db = 10.0 * sos.response(psd.freq_hz[k300], 5000.0).norm_sqr().log10();
    assert!((drop_db - want_db).abs() < 2.0, "{drop_db} vs {want_db}");
}

#[test]
fn multisine_is_periodic_with_a_flat_line_spectrum() {
    let cfg = MultisineConfig {
        period_samples: 2048,
        periods: 3,
        low_hz: 10.0,
        high_hz: 80.0,
        amplitude: Amplitude::Rms(2.0),
        seed: 5,
        ..MultisineConfig::default()
    };
    let e = multisine(&cfg).unwrap();
    assert_eq!(e.len(), 3 * 2048);
    assert_eq!(e.stats.period_samples, Some(2048));
    let df: f64 = 5000.0 / 2048.0;
    let (k_lo, k_hi) = ((10.0 / df).ceil() as usize, (80.0 / df).floor() as usize);
    assert_eq!(e.stats.band_hz, (k_lo as f64 * df, k_hi as f64 * df));
    let mut planner = RealFftPlanner::<f64>::new();
    let fft = planner.plan_fft_forward(2048);
    for i in 0..6 {
        let x = &e.channels[i];
        for k in 0..2048 {
            assert_eq!(x[k], x[k + 2048]);
            assert_eq!(x[k], x[k + 4096]);
        }
        assert!((e.stats.rms[i] - 2.0).abs() < 1e-12);
        assert!(
            e.stats.crest_factor[i] > 1.5 && e.stats.crest_factor[i] < 5.0,
            "{}",
            e.stats.crest_factor[i]
        );
        let mut buf = x[..2048].to_vec();
        let mut spec = fft.make_output_vec();
        fft.process(&mut buf, &mut spec).unwrap();
        let line = spec[k_lo].norm();
        for (k, c) in spec.iter().enumerate() {
            if (k_lo..=k_hi).contains(&k) {
                assert!((c.norm() / line - 1.0).abs() < 1e-9, "line {k}");
            } else {
                assert!(
                    c.norm() < 1e-9 * line,
                    "bin {k} outside the band: {}",
                    c.norm()
                );
            }
        }
    }
    // Independent phases: channels differ.
    assert_ne!(e.channels[0][..100], e.channels[1][..100]);
}

#[test]
fn excitation_errors_name_the_value() {
    let e = band_limited_noise(&NoiseConfig {
        cutoff_hz: 2500.0,
        ..noise_cfg(0)
    })
    .unwrap_err();
    assert!(matches!(
        e,
        SignalError::Frequency {
            name: "cutoff_hz",
            value: 2500.0,
            ..
        }
    ));
    let e = band_limited_noise(&NoiseConfig {
        samples: 0,
        ..noise_cfg(0)
    })
    .unwrap_err();
    assert_eq!(e.to_string(), "samples must be at least 2, got 0");
    let e = band_limited_noise(&NoiseConfig {
        amplitude: Amplitude::Rms(-1.0),
        ..noise_cfg(0)
    })
    .unwrap_err();
    assert!(e.to_string().contains("rms = -1"), "{e}");
    let e = multisine(&MultisineConfig {
        period_samples: 64,
        low_hz: 10.0,
        high_hz: 20.0,
        ..MultisineConfig::default()
    })
    .unwrap_err();
    assert!(matches!(e, SignalError::Count { .. }), "{e}");
}
