//! The tolerance study's perturbation and outputs against an independent numpy computation
//! (`tests/data/tolerance/make_reference.py`): for three deviation vectors (3 x, 1 x and 0 x
//! a deterministic pattern of the `typical` spread) on the UW hexapod, the natural
//! frequencies (Mp = J^-T Mx J^-1 + Ms, Chen 2001 eq. 1.10, `K v = w^2 Mp v`) and the
//! Cartesian stiffness diagonal about the nominal centre of mass agree to 1e-9 relative.

use crate::common::floats;
use flexhex::reference;
use flexhex::scenario::tolerance::{HexapodData, N_PARAMETERS, Options, Spread, outputs_at};
use serde_json::Value;

fn data(name: &str) -> String {
    std::fs::read_to_string(format!(
        "{}/../../tests/data/tolerance/{name}",
        env!("CARGO_MANIFEST_DIR")
    ))
    .unwrap()
}

/// Same structure, numbers equal to 1e-15 relative (serde_json's parse may be 1 ulp off).
fn close(a: &Value, b: &Value) -> bool {
    match (a, b) {
        (Value::Number(x), Value::Number(y)) => {
            let (x, y) = (x.as_f64().unwrap(), y.as_f64().unwrap());
            (x - y).abs() <= 1e-15 * x.abs().max(y.abs())
        }
        (Value::Array(x), Value::Array(y)) => {
            x.len() == y.len() && x.iter().zip(y).all(|(x, y)| close(x, y))
        }
        (Value::Object(x), Value::Object(y)) => {
            x.len() == y.len() && x.iter().all(|(k, v)| y.get(k).is_some_and(|w| close(v, w)))
        }
        _ => a == b,
    }
}

#[test]
fn tolerance_outputs_match_numpy_on_perturbed_uw() {
    let hex = reference::uw();
    // The script's input is this hexapod (to the last digit serde_json prints).
    let stored: HexapodData = serde_json::from_str(&data("uw_hexapod.json")).unwrap();
    let ours = HexapodData::from_hexapod(&hex);
    let a = serde_json::to_value(&stored).unwrap();
    let b = serde_json::to_value(&ours).unwrap();
    assert!(close(&a, &b), "uw_hexapod.json is not reference::uw()");
    let o = Options::new(&hex, Spread::typical());
    let r: Value = serde_json::from_str(&data("reference.json")).unwrap();
    let cases = r["cases"].as_array().unwrap();
    assert_eq!(cases.len(), 3);
    let mut worst: f64 = 0.0;
    for c in cases {
        let dv = floats(&c["deviation"]);
        let d: [f64; N_PARAMETERS] = std::array::from_fn(|j| dv[j]);
        let y = outputs_at(&o, &d).unwrap().unwrap();
        let want_modes = floats(&c["modes_hz"]);
        let want_k = floats(&c["stiffness_diag"]);
        let n = y.len();
        for k in 0..6 {
            let e = (y[k] - want_modes[k]).abs() / want_modes[k];
            worst = worst.max(e);
            assert!(
                e < 1e-9,
                "scale {}: mode {}: {} vs numpy {}",
                c["scale"],
                k + 1,
                y[k],
                want_modes[k]
            );
            let got = y[n - 6 + k];
            let e = (got - want_k[k]).abs() / want_k[k];
            worst = worst.max(e);
            assert!(
                e < 1e-9,
                "scale {}: stiffness {k}: {got} vs numpy {}",
                c["scale"],
                want_k[k]
            );
        }
    }
    eprintln!("tolerance vs numpy: max rel {worst:e}");
}
