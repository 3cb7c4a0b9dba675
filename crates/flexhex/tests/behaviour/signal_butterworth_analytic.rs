//! The Butterworth designs meet their analytic magnitude responses: for the bilinear
//! transform with prewarping, an order-N low-pass with cutoff w_c has
//! |H(e^jw)|^2 = 1 / (1 + (tan(w/2) / tan(w_c/2))^(2N)) exactly (w in rad/sample);
//! the high-pass and band-pass follow from the same prototype.

#![allow(clippy::needless_range_loop)]

use flexhex::signal::{Band, SignalError, butter, sosfilt};
use std::f64::consts::PI;

fn freqs(rate: f64) -> Vec<f64> {
    // 400 frequencies from 0.1 Hz to just below Nyquist, log spaced.
    let (lo, hi) = (0.1f64.ln(), (0.499 * rate).ln());
    (0..400)
        .map(|i| (lo + (hi - lo) * i as f64 / 399.0).exp())
        .collect()
}

/// Compare in both absolute and relative terms: deep in the stop band |H|^2 is ~1e-30.
/// Evaluating a section's polynomials at w ~ 1e-3 rad/sample (a 5 Hz high-pass at 5 kHz,
/// 0.8 Hz) cancels about log10(1/w^2) = 6 digits (1 - 2 z^-1 + z^-2 ~ w^2), so the
/// relative tolerance is 1e-9, not machine precision.
fn close(got: f64, want: f64, what: &str) {
    let err = (got - want).abs();
    assert!(
        err <= 1e-9 * want + 1e-13,
        "{what}: |H|^2 = {got:e}, analytic {want:e}"
    );
}

#[test]
fn lowpass_magnitude_matches_analytic_for_orders_1_to_12() {
    let rate = 5000.0;
    for order in 1..=12 {
        for fc in [10.0, 80.0, 400.0, 1500.0, 2400.0] {
            let sos = butter(order, Band::Lowpass { cutoff_hz: fc }, rate).unwrap();
            assert_eq!(sos.sections().len(), order.div_ceil(2));
            let tc = (PI * fc / rate).tan();
            for f in freqs(rate) {
                let t = (PI * f / rate).tan();
                let want = 1.0 / (1.0 + (t / tc).powi(2 * order as i32));
                let got = sos.response(f, rate).norm_sqr();
                close(got, want, &format!("N={order} fc={fc} f={f}"));
            }
            // -3 dB at the cutoff, exactly 1/2 in power.
            assert!((sos.response(fc, rate).norm_sqr() - 0.5).abs() < 1e-12);
        }
    }
}

#[test]
fn highpass_magnitude_matches_analytic() {
    let rate = 5000.0;
    for order in 1..=8 {
        for fc in [5.0, 30.0, 700.0] {
            let sos = butter(order, Band::Highpass { cutoff_hz: fc }, rate).unwrap();
            let tc = (PI * fc / rate).tan();
            for f in freqs(rate) {
                let t = (PI * f / rate).tan();
                let want = 1.0 / (1.0 + (tc / t).powi(2 * order as i32));
                close(
                    sos.response(f, rate).norm_sqr(),
                    want,
                    &format!("N={order} fc={fc} f={f}"),
                );
            }
        }
    }
}

#[test]
fn bandpass_magnitude_matches_analytic() {
    let rate = 5000.0;
    for order in 1..=6 {
        for (lo, hi) in [(20.0, 100.0), (200.0, 1800.0)] {
            let sos = butter(
                order,
                Band::Bandpass {
                    low_hz: lo,
                    high_hz: hi,
                },
                rate,
            )
            .unwrap();
            assert_eq!(sos.sections().len(), order);
            // Analog frequencies of the bilinear transform with fs = 2.
            let wa = |f: f64| 4.0 * (PI * f / rate).tan();
            let (w1, w2) = (wa(lo), wa(hi));
            for f in freqs(rate) {
                let w = wa(f);
                let omega = (w * w - w1 * w2) / ((w2 - w1) * w);
                let want = 1.0 / (1.0 + omega.powi(2 * order as i32));
                close(
                    sos.response(f, rate).norm_sqr(),
                    want,
                    &format!("N={order} band=({lo},{hi}) f={f}"),
                );
            }
        }
    }
}

#[test]
fn filtered_sine_has_the_designed_gain() {
    // Steady-state amplitude of a sine through the filter equals |H| at its frequency.
    let rate = 5000.0;
    let sos = butter(4, Band::Lowpass { cutoff_hz: 80.0 }, rate).unwrap();
    for f in [20.0, 80.0, 150.0] {
        let x: Vec<f64> = (0..20_000)
            .map(|k| (2.0 * PI * f * k as f64 / rate).sin())
            .collect();
        let y = sosfilt(&sos, &x);
        let peak = y[10_000..].iter().fold(0.0f64, |m, v| m.max(v.abs()));
        let want = sos.response(f, rate).norm();
        assert!(
            (peak - want).abs() < 1e-3 * want + 1e-6,
            "f={f}: {peak} vs {want}"
        );
    }
}

#[test]
fn bad_designs_are_errors_naming_the_value() {
    let e = butter(4, Band::Lowpass { cutoff_hz: 2500.0 }, 5000.0).unwrap_err();
    assert!(matches!(
        e,
        SignalError::Frequency {
            name: "cutoff_hz",
            ..
        }
    ));
    assert!(e.to_string().contains("2500"), "{e}");
    assert_eq!(
        butter(0, Band::Lowpass { cutoff_hz: 80.0 }, 5000.0).unwrap_err(),
        SignalError::Order(0)
    );
    assert_eq!(
        butter(2, Band::Lowpass { cutoff_hz: 80.0 }, -1.0).unwrap_err(),
        SignalError::Rate(-1.0)
    );
    assert!(matches!(
        butter(
            2,
            Band::Bandpass {
                low_hz: 100.0,
                high_hz: 50.0
            },
            5000.0
        )
        .unwrap_err(),
        SignalError::BandOrder { .. }
    ));
}
