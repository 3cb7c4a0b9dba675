//! Welch PSD, CSD and coherence against scipy 1.17 (`scipy.signal.welch`, `csd`,
//! `coherence`, Hann window, density scaling), values stored in
//! tests/data/signal/welch.json by tests/data/signal/make_reference.py; also the SISO
//! H1 estimate against `csd(x, y) / welch(x)`.

#![allow(clippy::needless_range_loop)]

use crate::common::{data_json, floats};
use flexhex::frf::{WelchConfig, coherence, csd, h1, welch};
use serde_json::Value;

fn load() -> Value {
    data_json("signal/welch.json")
}

fn assert_close(got: &[f64], want: &[f64], scale: f64, tol: f64, what: &str) {
    assert_eq!(got.len(), want.len(), "{what}: length");
    for (k, (g, w)) in got.iter().zip(want).enumerate() {
        assert!(
            (g - w).abs() <= tol * scale,
            "{what} bin {k}: {g:e} vs scipy {w:e}"
        );
    }
}

fn max_abs(v: &[f64]) -> f64 {
    v.iter().fold(0.0f64, |m, x| m.max(x.abs()))
}

#[test]
fn welch_csd_coherence_match_scipy() {
    let data = load();
    let rate = data["rate_hz"].as_f64().unwrap();
    let x = floats(&data["x"]);
    let y = floats(&data["y"]);
    let cases = data["cases"].as_array().unwrap();
    assert_eq!(cases.len(), 4);
    for c in cases {
        let cfg = WelchConfig {
            nperseg: c["nperseg"].as_u64().unwrap() as usize,
            overlap: Some(c["noverlap"].as_u64().unwrap() as usize),
            detrend_mean: c["detrend_mean"].as_bool().unwrap(),
        };
        let what = format!("{cfg:?}");
        let pxx = welch(&x, rate, &cfg).unwrap();
        let want_f = floats(&c["freq_hz"]);
        assert_close(&pxx.freq_hz, &want_f, 1.0, 1e-12, &format!("{what} freq"));
        let want = floats(&c["pxx"]);
        assert_close(
            &pxx.density,
            &want,
            max_abs(&want),
            1e-12,
            &format!("{what} pxx"),
        );
        let pyy = welch(&y, rate, &cfg).unwrap();
        let want = floats(&c["pyy"]);
        assert_close(
            &pyy.density,
            &want,
            max_abs(&want),
            1e-12,
            &format!("{what} pyy"),
        );
        let pxy = csd(&x, &y, rate, &cfg).unwrap();
        let (re, im) = (floats(&c["pxy_re"]), floats(&c["pxy_im"]));
        let scale = max_abs(&re).max(max_abs(&im));
        let got_re: Vec<f64> = pxy.density.iter().map(|z| z.re).collect();
        let got_im: Vec<f64> = pxy.density.iter().map(|z| z.im).collect();
        assert_close(&got_re, &re, scale, 1e-12, &format!("{what} pxy re"));
        assert_close(&got_im, &im, scale, 1e-12, &format!("{what} pxy im"));
        let cxy = coherence(&x, &y, rate, &cfg).unwrap();
        assert_close(
            &cxy.density,
            &floats(&c["cxy"]),
            1.0,
            1e-9,
            &format!("{what} cxy"),
        );
        // SISO H1 = Pxy / Pxx, and its ordinary coherence is scipy's.
        let frf = h1(&[&x], &[&y], rate, &cfg).unwrap();
        let px = floats(&c["pxx"]);
        for k in 1..px.len() {
            let want = num_complex::Complex64::new(re[k], im[k]) / px[k];
            let got = frf.h[k][(0, 0)];
            assert!(
                (got - want).norm() <= 1e-9 * want.norm() + 1e-300,
                "{what} H1 bin {k}"
            );
        }
        assert_close(
            &frf.ordinary_coherence(0, 0),
            &floats(&c["cxy"]),
            1.0,
            1e-9,
            &format!("{what} coh"),
        );
        // With one input, multiple coherence is the ordinary coherence.
        assert_close(
            &frf.coherence
                .as_ref()
                .unwrap()
                .multiple
                .iter()
                .map(|m| m[0])
                .collect::<Vec<f64>>(),
            &floats(&c["cxy"]),
            1.0,
            1e-9,
            &format!("{what} mcoh"),
        );
    }
}
