//! Disk margins against python-control's `disk_margins` (0.10.2, slycot AB13MD for the
//! multi-loop mu bound) on random MIMO loops: `tests/data/control/disk_margins_reference.json`,
//! made by `tests/data/control/make_disk_margins.py`.

use crate::common::dmatrix as mat;
use flexhex::control::{disk_margins, loop_at_a_time};
use flexhex::lti::{Continuous, StateSpace};
use serde_json::Value;

/// A number, or the strings "inf" / "-inf" the script writes for infinities.
fn num(v: &Value) -> f64 {
    match v.as_str() {
        Some("inf") => f64::INFINITY,
        Some("-inf") => f64::NEG_INFINITY,
        _ => v.as_f64().unwrap(),
    }
}

fn close(what: &str, got: f64, want: f64, tol: f64) {
    let err = if want.is_infinite() && got == want {
        0.0
    } else {
        (got - want).abs() / want.abs().max(1e-300)
    };
    assert!(
        err <= tol,
        "{what}: got {got}, python-control {want} (rel {err:e})"
    );
}

#[test]
fn disk_margins_match_python_control_on_random_loops() {
    let text = std::fs::read_to_string(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../../tests/data/control/disk_margins_reference.json"
    ))
    .unwrap();
    let r: Value = serde_json::from_str(&text).unwrap();
    let mut worst: f64 = 0.0;
    for case in r["random"].as_array().unwrap() {
        let sys = StateSpace::<Continuous>::new(
            mat(&case["a"]),
            mat(&case["b"]),
            mat(&case["c"]),
            mat(&case["d"]),
        )
        .unwrap();
        let omega: Vec<f64> = case["omega"]
            .as_array()
            .unwrap()
            .iter()
            .map(|x| x.as_f64().unwrap())
            .collect();
        let f_hz: Vec<f64> = omega
            .iter()
            .map(|w| w / (2.0 * std::f64::consts::PI))
            .collect();
        let l = sys.freqresp(&f_hz).unwrap().h;
        let seed = case["seed"].as_u64().unwrap();
        for (skew, want) in case["multi"].as_object().unwrap() {
            let s: f64 = skew.parse().unwrap();
            let c = disk_margins(&l, &omega, s).unwrap();
            let w = c.worst();
            close(
                &format!("seed {seed} skew {s} alpha"),
                w.alpha,
                num(&want["alpha"]),
                1e-6,
            );
            close(
                &format!("seed {seed} skew {s} DGM"),
                w.gain_margin_db,
                num(&want["gain_margin_db"]),
                1e-6,
            );
            close(
                &format!("seed {seed} skew {s} DPM"),
                w.phase_margin_deg,
                num(&want["phase_margin_deg"]),
                1e-6,
            );
            let wa = num(&want["alpha"]);
            worst = worst.max((w.alpha - wa).abs() / wa);
        }
        let single = loop_at_a_time(&l, &omega, 0.0).unwrap();
        for (i, want) in case["single"].as_array().unwrap().iter().enumerate() {
            let w = single[i].worst();
            close(
                &format!("seed {seed} loop {i} alpha"),
                w.alpha,
                num(&want["alpha"]),
                1e-6,
            );
            close(
                &format!("seed {seed} loop {i} DGM"),
                w.gain_margin_db,
                num(&want["gain_margin_db"]),
                1e-6,
            );
            close(
                &format!("seed {seed} loop {i} DPM"),
                w.phase_margin_deg,
                num(&want["phase_margin_deg"]),
                1e-6,
            );
        }
    }
    eprintln!("largest relative difference of the multi-loop alpha: {worst:e}");
}
