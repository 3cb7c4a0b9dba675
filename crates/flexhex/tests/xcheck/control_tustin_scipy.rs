//! Tustin discretization and SOS filtering against scipy (tests/data/control/reference.json,
//! made by tests/data/control/make_reference.py), and compensator frequency responses
//! against their closed forms.

use crate::control_common;
use control_common::*;
use flexhex::control::discrete::sosfilt;
use flexhex::control::poly::poly_mul;
use flexhex::control::{Compensator, Sos};
use num_complex::Complex64;

#[test]
fn tustin_matches_scipy_cont2discrete_bilinear() {
    let r = reference();
    for case in r["tustin"].as_array().unwrap() {
        let name = case["name"].as_str().unwrap();
        let k = chain(&case["comps"]);
        let dt = num(&case["dt"]);
        let prewarp = case["prewarp"].as_f64();
        let d = k.tustin(dt, prewarp).unwrap();
        // coefficients: product of the sections in powers of z^-1 equals scipy's TF in z
        let (b, a) = d.sections.iter().fold((vec![1.0], vec![1.0]), |(b, a), s| {
            (poly_mul(&b, &s.b), poly_mul(&a, &s.a))
        });
        let (nd, dd) = (vec(&case["numd"]), vec(&case["dend"]));
        // scipy drops nothing; ours has trailing zeros from first-order sections
        for (ours, theirs, what) in [(&b, &nd, "num"), (&a, &dd, "den")] {
            let scale = theirs.iter().fold(0.0f64, |m, v| m.max(v.abs()));
            for (i, t) in theirs.iter().enumerate() {
                assert!(
                    (ours[i] - t).abs() <= 1e-10 * scale,
                    "{name} {what}[{i}]: {} vs scipy {t}",
                    ours[i]
                );
            }
            for o in &ours[theirs.len()..] {
                assert!(o.abs() <= 1e-12 * scale, "{name} {what} extra {o}");
            }
        }
        // frequency response
        let (w, hr, hi) = (vec(&case["omega"]), vec(&case["h_re"]), vec(&case["h_im"]));
        for ((w, hr), hi) in w.iter().zip(&hr).zip(&hi) {
            let h = Complex64::new(*hr, *hi);
            let ours = d.freq(*w);
            assert!(
                (ours - h).norm() <= 1e-9 * h.norm(),
                "{name} at {w}: {ours} vs {h}"
            );
        }
    }
}

#[test]
fn sos_filter_matches_scipy_sosfilt() {
    let r = reference();
    let case = r["tustin"]
        .as_array()
        .unwrap()
        .iter()
        .find(|c| c["name"] == "chain")
        .unwrap();
    let d = chain(&case["comps"])
        .tustin(num(&case["dt"]), None)
        .unwrap();
    let x = vec(&r["sosfilt"]["x"]);
    let y = vec(&r["sosfilt"]["y"]);
    let ours = d.filter(&x);
    let scale = y.iter().fold(0.0f64, |m, v| m.max(v.abs()));
    for (k, (a, b)) in ours.iter().zip(&y).enumerate() {
        assert!(
            (a - b).abs() <= 1e-9 * scale,
            "sample {k}: {a} vs scipy {b}"
        );
    }
    // a sanity check that the signal is not trivial
    assert!(scale > 0.1);
}

fn j(w: f64) -> Complex64 {
    Complex64::new(0.0, w)
}

#[test]
fn compensators_match_closed_forms() {
    type ClosedForm = Box<dyn Fn(Complex64) -> Complex64>;
    let cases: Vec<(Compensator, ClosedForm)> = vec![
        (
            Compensator::lead_lag(2.0, 10.0, 200.0).unwrap(),
            Box::new(|s| 2.0 * (s / 10.0 + 1.0) / (s / 200.0 + 1.0)),
        ),
        (
            Compensator::iff(50.0, 2.0).unwrap(),
            Box::new(|s| 50.0 / (s + 2.0)),
        ),
        (
            Compensator::lowpass2(300.0, 0.2).unwrap(),
            Box::new(|s| 9e4 / (s * s + 120.0 * s + 9e4)),
        ),
        (
            Compensator::filtered_derivative(3.0, 1e3).unwrap(),
            Box::new(|s| 3.0 * s / (s / 1e3 + 1.0)),
        ),
        (
            Compensator::dvf(7.0).unwrap(),
            Box::new(|_| Complex64::new(7.0, 0.0)),
        ),
        (
            Compensator::pid(1.0, 0.0, 0.1, 0.01).unwrap(),
            Box::new(|s| 1.0 + 0.1 * s / (0.01 * s + 1.0)),
        ),
        (
            Compensator::notch(100.0, 0.0, 0.3).unwrap(),
            Box::new(|s| (s * s + 1e4) / (s * s + 60.0 * s + 1e4)),
        ),
    ];
    for (k, f) in &cases {
        for w in [0.3, 10.0, 99.0, 100.0, 2e3, 1e5] {
            let (a, b) = (k.freq(w), f(j(w)));
            assert!(
                (a - b).norm() <= 1e-12 * b.norm().max(1e-300),
                "{k:?} at {w}: {a} vs {b}"
            );
        }
    }
    // the ideal notch has a zero at w0
    assert!(cases[6].0.freq(100.0).norm() < 1e-12);
}

#[test]
fn identity_section_is_identity() {
    assert_eq!(
        Sos::IDENTITY.eval(Complex64::new(0.3, 0.9)),
        Complex64::new(1.0, 0.0)
    );
    assert_eq!(sosfilt(&[Sos::IDENTITY], &[1.0, -2.0]), vec![1.0, -2.0]);
}
