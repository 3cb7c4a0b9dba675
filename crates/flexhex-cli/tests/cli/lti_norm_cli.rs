//! `flexhex lti norm`: JSON output keys and values on known systems, the unstable-system
//! error (exit 2) and `--linf`, malformed input naming the key (exit 2).

use crate::common::{flexhex, s};

/// `flexhex lti norm --system FILE extra...` on `json` written to a scratch file.
fn run(json: &str, extra: &[&str]) -> (i32, String, String) {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("sys.json");
    std::fs::write(&path, json).unwrap();
    let mut args = vec!["lti", "norm", "--system", s(&path)];
    args.extend_from_slice(extra);
    flexhex(&args)
}

/// G = w0^2/(s^2 + 2 zeta w0 s + w0^2): peak 1/(2 zeta sqrt(1 - zeta^2)) at
/// w0 sqrt(1 - 2 zeta^2); H2^2 = w0/(4 zeta).
#[test]
fn oscillator_norms_in_json() {
    let (w0, zeta) = (10.0f64, 0.05f64);
    let sys = format!(
        r#"{{"a": [[0, 1], [{}, {}]], "b": [[0], [{}]], "c": [[1, 0]], "d": [[0]]}}"#,
        -w0 * w0,
        -2.0 * zeta * w0,
        w0 * w0
    );
    let (code, out, err) = run(&sys, &["--json"]);
    assert_eq!(code, 0, "{err}");
    let v: serde_json::Value = serde_json::from_str(&out).unwrap();
    let hinf = v["hinf"].as_f64().unwrap();
    let want = 1.0 / (2.0 * zeta * (1.0 - zeta * zeta).sqrt());
    assert!((hinf - want).abs() < 1e-9 * want, "{hinf} vs {want}");
    let f = v["peak_frequency_hz"].as_f64().unwrap();
    let fw = w0 * (1.0 - 2.0 * zeta * zeta).sqrt() / (2.0 * std::f64::consts::PI);
    assert!((f - fw).abs() < 1e-4 * fw);
    let h2 = v["h2"].as_f64().unwrap();
    assert!((h2 - (w0 / (4.0 * zeta)).sqrt()).abs() < 1e-9 * h2);
    assert_eq!(v["stable"], serde_json::Value::Bool(true));
}

#[test]
fn discrete_system_and_table_output() {
    // y[k] = 0.5 y[k-1] + u[k-1]: G(z) = 1/(z - 0.5), peak 2 at z = 1 (0 Hz).
    let (code, out, err) = run(
        r#"{"a": [[0.5]], "b": [[1]], "c": [[1]], "d": [[0]], "dt": 0.1}"#,
        &[],
    );
    assert_eq!(code, 0, "{err}");
    assert!(out.contains("discrete (dt = 0.1 s)"), "{out}");
    assert!(out.contains("hinf               2.0000000000e0"), "{out}");
}

#[test]
fn unstable_is_exit_2_unless_linf() {
    let sys = r#"{"a": [[1]], "b": [[1]], "c": [[1]], "d": [[0]]}"#;
    let (code, _, err) = run(sys, &["--json"]);
    assert_eq!(code, 2);
    assert!(err.contains("unstable") && err.contains("--linf"), "{err}");
    let (code, out, err) = run(sys, &["--json", "--linf"]);
    assert_eq!(code, 0, "{err}");
    let v: serde_json::Value = serde_json::from_str(&out).unwrap();
    assert!((v["linf"].as_f64().unwrap() - 1.0).abs() < 1e-12);
    assert!(v["hinf"].is_null());
    assert_eq!(v["stable"], serde_json::Value::Bool(false));
}

#[test]
fn malformed_input_names_the_key() {
    for (json, key) in [
        (r#"{"a": [[1, 2]], "b": [[1]], "c": [[1]]}"#, "`a`"),
        (r#"{"a": [[-1]], "b": [[1], [2]], "c": [[1]]}"#, "`b`"),
        (r#"{"a": [[-1]], "b": [[1]], "c": [["x"]]}"#, "`c`"),
        (
            r#"{"a": [[-1]], "b": [[1]], "c": [[1]], "d": [[0, 1]]}"#,
            "`d`",
        ),
        (r#"{"a": [[-1]], "b": [[1]]}"#, "`c`"),
        (r#"{"a": [[-1]], "b": [[1]], "c": [[1]], "dt": -1}"#, "`dt`"),
        (r#"{"a": [[-1]], "#, "malformed JSON"),
    ] {
        let (code, _, err) = run(json, &[]);
        assert_eq!(code, 2, "{json}: {err}");
        assert!(err.contains(key), "{json}: {err}");
    }
}
