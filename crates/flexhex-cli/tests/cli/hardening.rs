//! Issue 13 regressions: size-driven inputs are refused before allocation (exit 2 naming the
//! flag, the estimate and the limit), the filter warm-up is bounded, badly scaled systems
//! get finite norms, and no non-finite number is written. Each case finishes in well under
//! 20 s (they are refused before any work).

use crate::common;
use common::{flexhex, refused_within_20s, tmpdir};
use std::time::{Duration, Instant};

/// Run, check exit 2 with every `needles` in stderr, within 20 s, and no file at `out`.
fn refused(args: &[&str], needles: &[&str], out: &std::path::Path) {
    refused_within_20s(args, needles, &[]);
    assert!(!out.exists(), "{args:?} left {}", out.display());
}

#[test]
fn hardening_excite_output_size_is_capped_before_writing() {
    let d = tmpdir("hard-excite");
    let out = d.join("e.csv");
    let o = out.to_str().unwrap();
    let max = u64::MAX.to_string();
    refused(
        &["excite", "--samples", &max, "--out", o],
        &["--samples", "output size limit"],
        &out,
    );
    refused(
        &["excite", "--samples", "1000000000000", "--out", o],
        &[
            "--samples 1000000000000",
            "would write an estimated 216000.000 GB (216 B per row)",
            "output size limit 4.295 GB",
        ],
        &out,
    );
    refused(
        &["excite", "--seconds", "200000", "--out", o],
        &["--seconds", "output size limit"],
        &out,
    );
    // the override raises (or lowers) the limit
    refused(
        &[
            "--max-memory",
            "0.0001",
            "excite",
            "--samples",
            "1000000",
            "--out",
            o,
        ],
        &["--samples 1000000", "0.000 GB"],
        &out,
    );
}

#[test]
fn hardening_excite_warmup_is_bounded() {
    let d = tmpdir("hard-warmup");
    let out = d.join("e.csv");
    let o = out.to_str().unwrap();
    for args in [
        vec!["excite", "--rate", "1e308", "--out", o],
        vec!["excite", "--cutoff", "1e-300", "--out", o],
        vec![
            "excite",
            "--cutoff",
            "0.001",
            "--samples",
            "100",
            "--out",
            o,
        ],
    ] {
        refused(&args, &["--cutoff", "warm-up", "limit"], &out);
    }
}

#[test]
fn hardening_calibrate_reproduce_control_sizes() {
    let d = tmpdir("hard-sizes");
    let out = d.join("o");
    let o = out.to_str().unwrap();
    let max = u64::MAX.to_string();
    refused(
        &["calibrate", "--samples", &max, "--out", o],
        &["--samples", "memory limit"],
        &out,
    );
    refused(
        &["calibrate", "--samples", "1000000000", "--out", o],
        &["--samples 1000000000", "400.000 GB"],
        &out,
    );
    for t in ["chen2001-fig3.2", "chen2001-fig3.3"] {
        refused(
            &["reproduce", t, "--experiments", &max, "--out", o],
            &["--experiments", "memory limit"],
            &out,
        );
        refused(
            &["reproduce", t, "--experiments", "1000000000000", "--out", o],
            &["--experiments 1000000000000", "memory limit"],
            &out,
        );
    }
}

#[test]
fn hardening_excite_rms_1e308_refused_naming_rms() {
    let d = tmpdir("hard-rms");
    let out = d.join("e.csv");
    let o = out.to_str().unwrap();
    refused(
        &["excite", "--rms", "1e308", "--samples", "1000", "--out", o],
        &["--rms", "non-finite"],
        &out,
    );
}

fn lti_norm(dir: &std::path::Path, name: &str, sys: &str) -> serde_json::Value {
    let p = dir.join(name);
    std::fs::write(&p, sys).unwrap();
    let t0 = Instant::now();
    let (code, out, err) = flexhex(&["lti", "norm", "--system", p.to_str().unwrap(), "--json"]);
    assert!(t0.elapsed() < Duration::from_secs(20));
    assert_eq!(code, 0, "{err}");
    serde_json::from_str(&out).unwrap()
}

/// G = diag(2/(s+1), 1/(s+2)) has H-inf 2 and H2 sqrt(2 + 1/4) = 1.5 (analytic). Scaling A
/// and B by 2^k (time) and C by s leaves H-inf at s*2 (exact power-of-two scaling) and
/// multiplies H2 by s*sqrt(2^k).
#[test]
fn hardening_lti_norm_of_1e160_scaled_system_is_finite_and_scales() {
    let d = tmpdir("hard-lti");
    let base = lti_norm(
        &d,
        "u.json",
        r#"{"a": [[-1, 0], [0, -2]], "b": [[1, 0], [0, 1]], "c": [[2, 0], [0, 1]]}"#,
    );
    assert!((base["hinf"].as_f64().unwrap() - 2.0).abs() < 1e-9);
    assert!((base["h2"].as_f64().unwrap() - 1.5).abs() < 1e-9);
    // A, B and C all near 1e160: G(s) = diag(2e160/(s/1e160 + 1), ...)
    let big = lti_norm(
        &d,
        "s.json",
        r#"{"a": [[-1e160, 0], [0, -2e160]], "b": [[1e160, 0], [0, 1e160]], "c": [[2e160, 0], [0, 1e160]]}"#,
    );
    let h = big["hinf"].as_f64().unwrap();
    assert!((h / 2e160 - 1.0).abs() < 1e-9, "hinf {h}");
    let h2 = big["h2"].as_f64().unwrap();
    assert!((h2 / 1.5e240 - 1.0).abs() < 1e-9, "h2 {h2}");
    // 2-input system with B and C near 1e77 (entries of G near 1e155), as in the issue
    let g = lti_norm(
        &d,
        "g.json",
        r#"{"a": [[-1, 0.5], [0, -2]], "b": [[1e77, 0], [0, 1e77]], "c": [[2e77, 0], [0, 1e78]]}"#,
    );
    let hg = g["hinf"].as_f64().unwrap();
    assert!(hg.is_finite() && hg > 1e154, "hinf {hg}");
}

#[test]
fn hardening_lti_norm_overflowing_result_is_a_typed_refusal() {
    let d = tmpdir("hard-lti-inf");
    let p = d.join("g.json");
    // G(0) = diag(2e310, 5e309): the norm is beyond f64
    std::fs::write(
        &p,
        r#"{"a": [[-1, 0], [0, -2]], "b": [[1e155, 0], [0, 1e155]], "c": [[2e155, 0], [0, 1e155]]}"#,
    )
    .unwrap();
    let (code, out, err) = flexhex(&["lti", "norm", "--system", p.to_str().unwrap(), "--json"]);
    assert_eq!(code, 2, "{out}{err}");
    assert!(err.contains("hinf") && err.contains("not finite"), "{err}");
    assert!(!out.contains("null") || out.is_empty());
}
