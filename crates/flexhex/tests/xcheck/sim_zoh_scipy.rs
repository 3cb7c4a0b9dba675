//! `sim::zoh` against `scipy.signal.cont2discrete(method='zoh')` on three UW-shaped joint-space
//! systems (tests/data/sim/zoh_reference.json; see the README there for how it was made).

use crate::common::dmatrix as matrix;
use flexhex::sim::zoh;

#[test]
fn zoh_matches_scipy_cont2discrete() {
    let text = std::fs::read_to_string(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../../tests/data/sim/zoh_reference.json"
    ))
    .unwrap();
    let data: serde_json::Value = serde_json::from_str(&text).unwrap();
    let cases = data["cases"].as_array().unwrap();
    assert_eq!(cases.len(), 3);
    let mut worst: f64 = 0.0;
    for case in cases {
        let a = matrix(&case["a"]);
        let b = matrix(&case["b"]);
        let dt = case["dt"].as_f64().unwrap();
        let (ad, bd) = zoh(&a, &b, dt).unwrap();
        let ad_ref = matrix(&case["ad"]);
        let bd_ref = matrix(&case["bd"]);
        worst = worst
            .max((&ad - &ad_ref).amax() / ad_ref.amax())
            .max((&bd - &bd_ref).amax() / bd_ref.amax());
    }
    println!("zoh vs scipy: max error / max entry {worst:.2e}");
    assert!(worst < 1e-12, "{worst:e}");
}
