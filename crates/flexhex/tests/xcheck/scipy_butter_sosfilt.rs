//! Butterworth SOS coefficients and sosfilt output against scipy 1.17
//! (`scipy.signal.butter(..., output='sos')`, `sosfilt`), values stored in
//! tests/data/signal/butter_sos.json by tests/data/signal/make_reference.py.

#![allow(clippy::needless_range_loop)]

use crate::common::{data_json, floats};
use flexhex::signal::{Band, SosCascade, butter, sosfilt};
use serde_json::Value;

fn load() -> Value {
    data_json("signal/butter_sos.json")
}

fn band(kind: &str, f: &[f64]) -> Band {
    match kind {
        "lowpass" => Band::Lowpass { cutoff_hz: f[0] },
        "highpass" => Band::Highpass { cutoff_hz: f[0] },
        "bandpass" => Band::Bandpass {
            low_hz: f[0],
            high_hz: f[1],
        },
        _ => panic!("{kind}"),
    }
}

#[test]
fn butter_sos_matches_scipy() {
    let data = load();
    let cases = data["cases"].as_array().unwrap();
    assert!(cases.len() >= 10);
    for c in cases {
        let order = c["order"].as_u64().unwrap() as usize;
        let kind = c["kind"].as_str().unwrap();
        let f = floats(&c["freqs_hz"]);
        let rate = c["rate_hz"].as_f64().unwrap();
        let sos = butter(order, band(kind, &f), rate).unwrap();
        let want: Vec<Vec<f64>> = c["sos"].as_array().unwrap().iter().map(floats).collect();
        assert_eq!(sos.sections().len(), want.len(), "{kind} N={order} {f:?}");
        // Coefficients are O(1) except the gain in section 0; compare relative to the
        // largest coefficient of the row.
        for (s, (got, w)) in sos.sections().iter().zip(&want).enumerate() {
            let scale = w.iter().fold(0.0f64, |m, v| m.max(v.abs()));
            for (i, (g, wv)) in got.to_row().iter().zip(w).enumerate() {
                assert!(
                    (g - wv).abs() <= 1e-12 * scale,
                    "{kind} N={order} {f:?} section {s} coeff {i}: {g:e} vs scipy {wv:e}"
                );
            }
        }
    }
}

#[test]
fn sosfilt_matches_scipy() {
    let data = load();
    let x = floats(&data["sosfilt_input"]);
    for c in data["cases"].as_array().unwrap() {
        // Filter scipy's own sections so this test checks the recursion alone ...
        let sections: Vec<[f64; 6]> = c["sos"]
            .as_array()
            .unwrap()
            .iter()
            .map(|r| {
                let v = floats(r);
                [v[0], v[1], v[2], v[3], v[4], v[5]]
            })
            .collect();
        let want = floats(&c["sosfilt_output"]);
        let scale = want.iter().fold(0.0f64, |m, v| m.max(v.abs()));
        let y = sosfilt(&SosCascade::new(sections).unwrap(), &x);
        for (k, (a, b)) in y.iter().zip(&want).enumerate() {
            assert!((a - b).abs() <= 1e-12 * scale, "sample {k}: {a} vs {b}");
        }
        // ... and our own design end to end.
        let order = c["order"].as_u64().unwrap() as usize;
        let f = floats(&c["freqs_hz"]);
        let sos = butter(
            order,
            band(c["kind"].as_str().unwrap(), &f),
            c["rate_hz"].as_f64().unwrap(),
        )
        .unwrap();
        let y = sosfilt(&sos, &x);
        for (k, (a, b)) in y.iter().zip(&want).enumerate() {
            assert!(
                (a - b).abs() <= 1e-9 * scale,
                "design {f:?} N={order} sample {k}: {a} vs {b}"
            );
        }
    }
}

#[test]
fn streaming_filter_equals_whole_slice() {
    let data = load();
    let x = floats(&data["sosfilt_input"]);
    let sos = butter(5, Band::Lowpass { cutoff_hz: 80.0 }, 5000.0).unwrap();
    let whole = sosfilt(&sos, &x);
    let mut f = sos.filter();
    let (a, b) = x.split_at(777);
    let mut y: Vec<f64> = a.iter().map(|&v| f.process(v)).collect();
    let mut rest = b.to_vec();
    f.process_in_place(&mut rest);
    y.extend(rest);
    assert_eq!(y, whole);
}
