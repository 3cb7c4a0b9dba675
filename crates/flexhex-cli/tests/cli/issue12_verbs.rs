//! Issue 12: `prioritize --config/--preset` (with `--model fsm|uw` kept), `decouple --about`
//! and the band default of `decouple` from the modes.

use crate::common;
use common::flexhex;
use serde_json::Value;
use std::path::Path;

fn example(f: &str) -> String {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../../examples")
        .join(f)
        .display()
        .to_string()
}

#[test]
fn issue12_prioritize_takes_a_config_and_matches_model_uw() {
    let (c, by_model, e) = flexhex(&[
        "prioritize",
        "--model",
        "uw",
        "--failure",
        "torque:2",
        "--json",
    ]);
    assert_eq!(c, 0, "{e}");
    let (c, by_config, e) = flexhex(&[
        "prioritize",
        "--config",
        &example("uw.toml"),
        "--failure",
        "torque:2",
        "--json",
    ]);
    assert_eq!(c, 0, "{e}");
    let (a, b): (Value, Value) = (
        serde_json::from_str(&by_model).unwrap(),
        serde_json::from_str(&by_config).unwrap(),
    );
    // The same hexapod through the file: the same mapping (to round-off of the parsed file).
    let flat = |v: &Value| -> Vec<f64> {
        let mut out = Vec::new();
        fn walk(v: &Value, out: &mut Vec<f64>) {
            match v {
                Value::Number(n) => out.push(n.as_f64().unwrap()),
                Value::Array(a) => a.iter().for_each(|x| walk(x, out)),
                Value::Object(o) => o.values().for_each(|x| walk(x, out)),
                _ => {}
            }
        }
        walk(v, &mut out);
        out
    };
    let (fa, fb) = (flat(&a), flat(&b));
    assert_eq!(fa.len(), fb.len());
    for (x, y) in fa.iter().zip(&fb) {
        assert!((x - y).abs() <= 1e-9 * x.abs().max(1.0), "{x} vs {y}");
    }
    let (c, out, e) = flexhex(&[
        "prioritize",
        "--config",
        &example("dehaeze_general.toml"),
        "--single-failures",
        "--json",
    ]);
    assert_eq!(c, 0, "{e}");
    assert!(out.contains("dehaeze_general"), "{out}");
    let (c, _, e) = flexhex(&["prioritize", "--preset", "fsm", "--json"]);
    assert_eq!(c, 0, "{e}");
    let (c, _, e) = flexhex(&["prioritize", "--json"]);
    assert_eq!(c, 2, "{e}");
}

#[test]
fn issue12_decouple_about_and_band_from_the_modes() {
    let cfg = example("dehaeze_general.toml");
    let (c, out, e) = flexhex(&[
        "decouple",
        "--config",
        &cfg,
        "--method",
        "similarity",
        "--json",
    ]);
    assert_eq!(c, 0, "{e}");
    let v: Value = serde_json::from_str(&out).unwrap();
    let (c, m, e) = flexhex(&["model", "--config", &cfg, "--json"]);
    assert_eq!(c, 0, "{e}");
    let m: Value = serde_json::from_str(&m).unwrap();
    let f: Vec<f64> = m["natural_frequencies_hz"]
        .as_array()
        .unwrap()
        .iter()
        .map(|x| x.as_f64().unwrap())
        .collect();
    let band = v["band_hz"].as_array().unwrap();
    // 1.5 x the lowest mode to 2.25 x the highest (the UW band's ratios): the highest inside.
    let (lo, hi) = (band[0].as_f64().unwrap(), band[1].as_f64().unwrap());
    assert!(lo < f[5] && f[5] < hi, "{band:?} vs {f:?}");
    assert!((lo - 1.5 * f[0]).abs() < 1e-9 * f[0], "{lo}");
    // uw keeps 30-100 Hz.
    let (_, out, _) = flexhex(&["decouple", "--method", "similarity", "--json"]);
    let v: Value = serde_json::from_str(&out).unwrap();
    assert_eq!(v["band_hz"], serde_json::json!([30.0, 100.0]));
    // --about changes the J^T decoupler (Cartesian channels about another point) but not V.
    let run = |method: &str, about: Option<&str>| -> Value {
        let mut a = vec!["decouple", "--method", method, "--json"];
        if let Some(p) = about {
            a.extend(["--about", p]);
        }
        let (c, out, e) = flexhex(&a);
        assert_eq!(c, 0, "{e}");
        serde_json::from_str(&out).unwrap()
    };
    let (j0, j1) = (
        run("jacobian-transpose", None),
        run("jacobian-transpose", Some("0,0,-0.01209")),
    );
    assert_ne!(j0["input_transform"], j1["input_transform"]);
    assert_eq!(j1["about_p"], serde_json::json!([0.0, 0.0, -0.01209]));
    let (v0, v1) = (
        run("similarity", None),
        run("similarity", Some("0,0,-0.01209")),
    );
    assert_eq!(v0["input_transform"], v1["input_transform"]);
}
