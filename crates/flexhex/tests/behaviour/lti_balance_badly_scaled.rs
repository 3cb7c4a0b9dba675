//! Regression: frequency response and H-infinity norm of badly scaled systems (the balancing
//! of `flexhex::lti::balance`).
//!
//! Before the balancing, the Hessenberg evaluation of the 24-state weighted loop of
//! `reproduce chen2001-ch4` (SI units, `|A|` up to 2.6e12 next to entries of order 1) was
//! wrong by up to 500 % and `hinf_norm` returned 6.47 for a norm of 1.29.
//!
//! References: (1) those loops (tests/data/lti/badly_scaled.json, made by
//! tests/data/lti/make_badly_scaled.py) with `sigma_max(G(jw))` computed in exact rational
//! arithmetic and the norm maximised from it, plus slycot AB13DD (`control.linfnorm`,
//! tol 1e-12); (2) an analytic system: six lightly damped oscillators in SI-like
//! coordinates, states scaled by factors 1e-6..1e6 and inputs/outputs mixed by an orthogonal
//! matrix, whose norm is `max_i 1 / (2 zeta_i sqrt(1 - zeta_i^2))`.

use crate::common::{data_json, dmatrix as mat};
use flexhex::lti::{Continuous, StateSpace};
use nalgebra::DMatrix;
use serde_json::Value;

fn data() -> Value {
    data_json("lti/badly_scaled.json")
}

#[test]
fn ch4_loops_hinf_and_sigma_match_exact_rational_and_slycot() {
    let r = data();
    let omega: Vec<f64> = r["omega_rad_s"]
        .as_array()
        .unwrap()
        .iter()
        .map(|v| v.as_f64().unwrap())
        .collect();
    let freqs: Vec<f64> = omega
        .iter()
        .map(|w| w / (2.0 * std::f64::consts::PI))
        .collect();
    let systems = r["systems"].as_array().unwrap();
    assert_eq!(systems.len(), 4);
    for s in systems {
        let name = s["name"].as_str().unwrap();
        let sys =
            StateSpace::<Continuous>::new(mat(&s["a"]), mat(&s["b"]), mat(&s["c"]), mat(&s["d"]))
                .unwrap();
        assert!(sys.a.amax() > 1e12, "{name}: not badly scaled");
        // frequency response against exact rational arithmetic
        let sig = sys.sigma(&freqs).unwrap();
        for (k, want) in s["sigma_exact"].as_array().unwrap().iter().enumerate() {
            let want = want.as_f64().unwrap();
            let got = sig.sv[k][0];
            assert!(
                (got - want).abs() <= 1e-10 * want,
                "{name}: sigma_max at {} rad/s = {got}, exact {want}",
                omega[k]
            );
        }
        // H-infinity norm
        let h = sys.hinf_norm().unwrap();
        let exact = s["hinf_exact"].as_f64().unwrap();
        let slycot = s["hinf_slycot"].as_f64().unwrap();
        for (what, want) in [("exact", exact), ("slycot", slycot)] {
            let e = (h.norm - want).abs() / want;
            assert!(
                e < 1e-9,
                "{name}: hinf {} vs {what} {want} (rel {e:.2e})",
                h.norm
            );
        }
        let w = 2.0 * std::f64::consts::PI * h.peak_frequency_hz;
        let want_w = s["hinf_exact_peak_rad_s"].as_f64().unwrap();
        assert!(
            (w - want_w).abs() < 1e-3 * want_w,
            "{name}: peak {w} rad/s vs {want_w}"
        );
    }
}

/// Six oscillators `g_i = w_i^2 / (s^2 + 2 zeta_i w_i s + w_i^2)`, states `[x_i; v_i]`
/// multiplied by `10^e` (`e` from -6 to 6, not powers of two, so the balancing cannot
/// undo them exactly), `G = R diag(g_i) R^T` with `R` orthogonal.
fn scaled_oscillators() -> (StateSpace<Continuous>, Vec<(f64, f64)>) {
    let modes: Vec<(f64, f64)> = vec![
        (120.0, 0.02),
        (850.0, 0.005),
        (3.1e3, 0.01),
        (9.7e3, 0.003),
        (2.2e4, 0.05),
        (4.4e4, 0.008),
    ];
    let expo = [
        -6.0, 3.0, 5.5, -2.5, 6.0, -4.0, 1.5, -5.5, 4.0, 0.5, -3.5, 2.0,
    ];
    let n = 12;
    let mut a = DMatrix::zeros(n, n);
    let mut b0 = DMatrix::zeros(n, 6);
    let mut c0 = DMatrix::zeros(6, n);
    for (i, &(w, z)) in modes.iter().enumerate() {
        let (x, v) = (2 * i, 2 * i + 1);
        a[(x, v)] = 1.0;
        a[(v, x)] = -w * w;
        a[(v, v)] = -2.0 * z * w;
        b0[(v, i)] = w * w;
        c0[(i, x)] = 1.0;
    }
    // physical state x = T x_s with T = diag(10^e): A_s = T^-1 A T, B_s = T^-1 B, C_s = C T
    let t: Vec<f64> = expo.iter().map(|e| 10f64.powf(*e)).collect();
    let a = DMatrix::from_fn(n, n, |i, j| a[(i, j)] / t[i] * t[j]);
    let b0 = DMatrix::from_fn(n, 6, |i, k| b0[(i, k)] / t[i]);
    let c0 = DMatrix::from_fn(6, n, |k, j| c0[(k, j)] * t[j]);
    let m = DMatrix::from_fn(6, 6, |i, j| {
        ((i * 7 + j * 3) % 11) as f64 - 5.0 + (i == j) as u8 as f64 * 4.0
    });
    let r = m.qr().q();
    let sys = StateSpace::<Continuous>::new(a, b0 * r.transpose(), &r * c0, DMatrix::zeros(6, 6))
        .unwrap();
    (sys, modes)
}

#[test]
fn scaled_oscillators_hinf_matches_analytic_peak() {
    let (sys, modes) = scaled_oscillators();
    assert!(sys.a.amax() > 1e15, "not badly scaled: {}", sys.a.amax());
    let (want, w_want) = modes
        .iter()
        .map(|&(w, z)| {
            (
                1.0 / (2.0 * z * (1.0 - z * z).sqrt()),
                w * (1.0 - 2.0 * z * z).sqrt(),
            )
        })
        .fold((0.0, 0.0), |acc, x| if x.0 > acc.0 { x } else { acc });
    let h = sys.hinf_norm().unwrap();
    assert!(
        (h.norm - want).abs() < 1e-9 * want,
        "hinf {} vs analytic {want}",
        h.norm
    );
    let w = 2.0 * std::f64::consts::PI * h.peak_frequency_hz;
    assert!((w - w_want).abs() < 1e-4 * w_want, "peak {w} vs {w_want}");
    // the frequency response at each natural frequency: sigma_max(G(j w_i)) >= |g_i(j w_i)|
    // = 1/(2 zeta_i), and equals it where that mode dominates
    let freqs: Vec<f64> = modes
        .iter()
        .map(|(w, _)| w / (2.0 * std::f64::consts::PI))
        .collect();
    let sig = sys.sigma(&freqs).unwrap();
    for (k, &(wk, zk)) in modes.iter().enumerate() {
        let s = num_complex::Complex64::new(0.0, wk);
        let mut mags: Vec<f64> = modes
            .iter()
            .map(|&(w, z)| (w * w / (s * s + 2.0 * z * w * s + w * w)).norm())
            .collect();
        mags.sort_by(|a, b| b.total_cmp(a));
        // G = R diag(g) R^T: its singular values are the |g_i(j w)|
        for (got, want) in sig.sv[k].iter().zip(&mags) {
            assert!(
                (got - want).abs() < 1e-9 * want.max(1.0),
                "mode {k} (zeta {zk}): singular values {:?} vs {mags:?}",
                sig.sv[k]
            );
        }
    }
}
