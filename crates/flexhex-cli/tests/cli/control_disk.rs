//! `flexhex control`'s disk margins on the design example against python-control's
//! `disk_margins` (`tests/data/control/make_disk_margins.py`, `example` of
//! `disk_margins_reference.json`, computed from the channel loops `loop_tf` of the JSON).

use crate::common;
use common::flexhex;
use serde_json::Value;

fn num(v: &Value) -> f64 {
    match v.as_str() {
        Some("inf") => f64::INFINITY,
        _ => v.as_f64().unwrap_or(f64::INFINITY),
    }
}

#[test]
fn control_example_disk_margins_match_python_control() {
    let root = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../../tests/data/control");
    let (code, out, err) = flexhex(&[
        "control",
        "--design",
        root.join("design_example.toml").to_str().unwrap(),
        "--json",
    ]);
    assert_eq!(code, 0, "{err}");
    let got: Value = serde_json::from_str(&out).unwrap();
    let r: Value = serde_json::from_str(
        &std::fs::read_to_string(root.join("disk_margins_reference.json")).unwrap(),
    )
    .unwrap();
    let want = &r["example"];
    let d = &got["disk_margins"];
    let mut worst: f64 = 0.0;
    let mut check = |what: String, g: &Value, w: &Value| {
        for key in ["alpha", "gain_margin_db", "phase_margin_deg"] {
            let (a, b) = (num(&g[key]), num(&w[key]));
            let e = if a == b { 0.0 } else { (a - b).abs() / b.abs() };
            worst = worst.max(e);
            assert!(e <= 1e-6, "{what} {key}: {a} vs python-control {b} ({e:e})");
        }
    };
    check("multi-loop".into(), &d["multi_loop"], &want["multi"]);
    for (i, w) in want["single"].as_array().unwrap().iter().enumerate() {
        check(format!("loop {}", i + 1), &d["single_loop"][i], w);
    }
    eprintln!("control example disk margins vs python-control: max rel {worst:e}");
}

#[test]
fn control_plot_writes_sigma_panels() {
    let root = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../../tests/data/control");
    let dir = tempfile::tempdir().unwrap();
    let svg = dir.path().join("robust.svg");
    let (code, _, err) = flexhex(&[
        "control",
        "--design",
        root.join("design_example.toml").to_str().unwrap(),
        "--plot",
        svg.to_str().unwrap(),
    ]);
    assert_eq!(code, 0, "{err}");
    let s = std::fs::read_to_string(&svg).unwrap();
    for t in [
        "loop transfer L",
        "sensitivity S",
        "complementary sensitivity T",
        "disk margin",
    ] {
        assert!(s.contains(t), "missing panel {t}");
    }
}
