//! Golden outputs: every `reproduce` target, `calibrate` (seed 1), `model`, `mvs modes` and
//! `prioritize` give the JSON recorded before the experiments moved from the CLI into the
//! library (tests/data/golden/make.sh, commit 7c295b4). Every key of the recorded JSON must
//! still be there and every number equal to 1e-9 relative (plus 1e-12 of the largest entry
//! of the same array, for round-off-level entries of a matrix); strings must be equal.
//! Keys that hold wall-clock measurements are skipped. New keys are allowed.
//!
//! Two kinds of H-infinity by-products are compared at the accuracy the norm guarantees,
//! not at 1e-9 (the peak search changed in issue 14 section 5, parabolic refinement and the
//! square-reduced Hamiltonian solver, which move them within that accuracy):
//! - the peak frequency (`hinf_peak_omega`): the norm is found to a relative tolerance
//!   tol = 1e-10, and near a maximum sigma(w) = sigma* (1 - c (dw/w)^2), so the location is
//!   only determined to about sqrt(tol) = 1e-5 relative;
//! - gaps relative to the exact norm (`*_rel_gap`): the exact norm is known to 2 tol, so
//!   these agree to 2e-10 absolute.
use crate::common;

use serde_json::Value;
use std::path::{Path, PathBuf};

/// The commands of make.sh: (name, arguments); `OUT` is replaced by a scratch directory.
const CASES: &[(&str, &[&str])] = &[
    ("calibrate", &["calibrate", "--out", "OUT", "--json"]),
    (
        "chen2002-decoupling",
        &["reproduce", "chen2002-decoupling", "--out", "OUT", "--json"],
    ),
    (
        "chen2001-pointing",
        &["reproduce", "chen2001-pointing", "--out", "OUT", "--json"],
    ),
    (
        "yang2016-modes",
        &["reproduce", "yang2016-modes", "--out", "OUT", "--json"],
    ),
    (
        "yang2016-fig8",
        &["reproduce", "yang2016-fig8", "--out", "OUT", "--json"],
    ),
    (
        "yang2016-gains",
        &["reproduce", "yang2016-gains", "--out", "OUT", "--json"],
    ),
    (
        "yang2016-table4",
        &["reproduce", "yang2016-table4", "--out", "OUT", "--json"],
    ),
    (
        "chen2001-sec5-3",
        &["reproduce", "chen2001-sec5-3", "--out", "OUT", "--json"],
    ),
    (
        "chen2001-ch4",
        &["reproduce", "chen2001-ch4", "--out", "OUT", "--json"],
    ),
    (
        "isolation",
        &["reproduce", "isolation", "--out", "OUT", "--json"],
    ),
    (
        "chen2001-fig3.3",
        &[
            "reproduce",
            "chen2001-fig3.3",
            "--experiments",
            "40",
            "--out",
            "OUT",
            "--json",
        ],
    ),
    (
        "chen2001-fig3.2",
        &[
            "reproduce",
            "chen2001-fig3.2",
            "--experiments",
            "3",
            "--out",
            "OUT",
            "--json",
        ],
    ),
    ("model", &["model", "--preset", "uw", "--json"]),
    (
        "model-about",
        &[
            "model",
            "--config",
            "EXAMPLES/uw.toml",
            "--about",
            "0,0,-0.01209",
            "--json",
        ],
    ),
    ("mvs-modes", &["mvs", "modes", "--json"]),
    (
        "prioritize",
        &["prioritize", "--model", "uw", "--single-failures", "--json"],
    ),
];

fn golden_dir() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../../tests/data/golden/out")
}

/// Keys holding wall-clock measurements, which no run reproduces.
fn is_timing_key(k: &str) -> bool {
    let k = k.to_ascii_lowercase();
    k.contains("wall") || k.contains("elapsed") || k.starts_with("real_time_factor")
}

/// Compare `new` against `old` at `path`, pushing every difference into `diffs`.
fn compare(old: &Value, new: &Value, path: &str, scale: f64, diffs: &mut Vec<String>) {
    match (old, new) {
        (Value::Object(o), Value::Object(n)) => {
            for (k, v) in o {
                if is_timing_key(k) {
                    continue;
                }
                match n.get(k) {
                    Some(w) => compare(v, w, &format!("{path}.{k}"), 0.0, diffs),
                    None => diffs.push(format!("{path}.{k}: missing")),
                }
            }
        }
        (Value::Array(o), Value::Array(n)) => {
            if o.len() != n.len() {
                diffs.push(format!("{path}: length {} -> {}", o.len(), n.len()));
                return;
            }
            let s = o
                .iter()
                .filter_map(Value::as_f64)
                .fold(scale, |m, x| m.max(x.abs()));
            for (i, (v, w)) in o.iter().zip(n).enumerate() {
                compare(v, w, &format!("{path}[{i}]"), s, diffs);
            }
        }
        (Value::Number(a), Value::Number(b)) => {
            let (a, b) = (
                a.as_f64().unwrap_or(f64::NAN),
                b.as_f64().unwrap_or(f64::NAN),
            );
            let tol = if path.contains(".hinf_peak_omega") {
                1e-5 * a.abs().max(b.abs())
            } else if path.ends_with("_rel_gap") {
                2e-10
            } else {
                1e-9 * a.abs().max(b.abs()) + 1e-12 * scale
            };
            let within = (a - b).abs() <= tol; // false for NaN
            if !within {
                diffs.push(format!("{path}: {a:e} -> {b:e}"));
            }
        }
        _ => {
            if old != new {
                diffs.push(format!("{path}: {old} -> {new}"));
            }
        }
    }
}

fn check(name: &str, args: &[&str]) -> Vec<String> {
    let d = tempfile::tempdir().unwrap();
    let out = d.path().join("out");
    let examples = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../examples");
    let args: Vec<String> = args
        .iter()
        .map(|a| match *a {
            "OUT" => out.to_string_lossy().into_owned(),
            s if s.starts_with("EXAMPLES/") => examples
                .join(&s["EXAMPLES/".len()..])
                .to_string_lossy()
                .into_owned(),
            s => s.to_string(),
        })
        .collect();
    let argv: Vec<&str> = args.iter().map(String::as_str).collect();
    let (code, stdout, stderr) = common::flexhex(&argv);
    assert_eq!(code, 0, "{name}: {stderr}");
    let mut diffs = Vec::new();
    let read = |p: &Path| -> Value {
        serde_json::from_str(&std::fs::read_to_string(p).unwrap())
            .unwrap_or_else(|e| panic!("{}: {e}", p.display()))
    };
    let old = read(&golden_dir().join(format!("{name}.json")));
    let new: Value = serde_json::from_str(&stdout).unwrap_or_else(|e| panic!("{name}: {e}"));
    compare(&old, &new, &format!("{name}:stdout"), 0.0, &mut diffs);
    // Every JSON file the command wrote into its output directory.
    let files = golden_dir().join("files").join(name);
    if files.is_dir() {
        for f in walk(&files) {
            let rel = f.strip_prefix(&files).unwrap();
            let p = out.join(rel);
            if !p.exists() {
                diffs.push(format!("{name}/{}: not written", rel.display()));
                continue;
            }
            compare(
                &read(&f),
                &read(&p),
                &format!("{name}/{}", rel.display()),
                0.0,
                &mut diffs,
            );
        }
    }
    diffs
}

fn walk(d: &Path) -> Vec<PathBuf> {
    let mut v = Vec::new();
    for e in std::fs::read_dir(d).unwrap() {
        let p = e.unwrap().path();
        if p.is_dir() {
            v.extend(walk(&p));
        } else {
            v.push(p);
        }
    }
    v.sort();
    v
}

fn case(name: &str) {
    let (_, args) = CASES.iter().find(|(n, _)| *n == name).unwrap();
    let diffs = check(name, args);
    assert!(
        diffs.is_empty(),
        "{name}: {} differences:\n{}",
        diffs.len(),
        diffs
            .iter()
            .take(40)
            .cloned()
            .collect::<Vec<_>>()
            .join("\n")
    );
}

/// One test per case, so that the harness runs them in parallel.
macro_rules! golden {
    ($($f:ident => $name:literal),* $(,)?) => {
        $(#[test]
        fn $f() {
            case($name);
        })*

        #[test]
        fn every_case_has_a_test() {
            let tested = [$($name),*];
            for (n, _) in CASES {
                assert!(tested.contains(n), "{n} has no test");
            }
        }
    };
}

golden! {
    golden_calibrate => "calibrate",
    golden_chen2002_decoupling => "chen2002-decoupling",
    golden_chen2001_pointing => "chen2001-pointing",
    golden_yang2016_modes => "yang2016-modes",
    golden_yang2016_fig8 => "yang2016-fig8",
    golden_yang2016_gains => "yang2016-gains",
    golden_yang2016_table4 => "yang2016-table4",
    golden_chen2001_sec5_3 => "chen2001-sec5-3",
    golden_chen2001_ch4 => "chen2001-ch4",
    golden_isolation => "isolation",
    golden_chen2001_fig3_3 => "chen2001-fig3.3",
    golden_chen2001_fig3_2 => "chen2001-fig3.2",
    golden_model => "model",
    golden_model_about => "model-about",
    golden_mvs_modes => "mvs-modes",
    golden_prioritize => "prioritize",
}

#[test]
fn compare_detects_a_changed_number_a_missing_key_and_a_changed_string() {
    let old: Value =
        serde_json::json!({"a": [1.0, 2.0, 1e-20], "b": {"c": "x"}, "wall_time_s": 3.0});
    let same: Value = serde_json::json!({"a": [1.0, 2.0, 1.5e-20], "b": {"c": "x"}, "wall_time_s": 9.0, "new": 1});
    let mut d = Vec::new();
    compare(&old, &same, "", 0.0, &mut d);
    assert!(d.is_empty(), "{d:?}");
    let changed: Value = serde_json::json!({"a": [1.0, 2.0 + 1e-8, 1e-20], "b": {"c": "y"}});
    compare(&old, &changed, "", 0.0, &mut d);
    assert_eq!(d.len(), 2, "{d:?}");
    let missing: Value = serde_json::json!({"a": [1.0, 2.0, 1e-20]});
    d.clear();
    compare(&old, &missing, "", 0.0, &mut d);
    assert_eq!(d, vec![".b: missing".to_string()]);
}
