//! MAT-files end to end: datasets written by scipy and GNU Octave (`tests/data/mat/`, made by
//! `make_fixtures.py` / `make_octave.m`) identify exactly as their CSV twin, the dSPACE
//! nested struct reads through `--map`, outputs load in scipy with the JSON names and
//! values, and malformed files exit 2 naming the problem.

use crate::common::flexhex as run;
use std::path::{Path, PathBuf};
use std::process::Command;

fn data(name: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../../tests/data/mat")
        .join(name)
}

/// `identify --json` on a dataset, without the `data` key (the file name).
fn identify(file: &Path, map: Option<&Path>) -> serde_json::Value {
    let f = file.to_str().unwrap();
    let mut args = vec!["identify", "--data", f, "--json"];
    let m;
    if let Some(p) = map {
        m = p.to_str().unwrap().to_string();
        args.extend(["--map", m.as_str()]);
    }
    let (code, out, err) = run(&args);
    assert_eq!(code, 0, "{f}: {err}");
    let mut v: serde_json::Value = serde_json::from_str(&out).unwrap();
    v.as_object_mut().unwrap().remove("data");
    v
}

#[test]
fn identify_on_scipy_and_octave_mat_equals_the_csv_result_exactly() {
    let csv = identify(&data("dataset.csv"), None);
    assert_eq!(csv["samples"], 256);
    for f in [
        "scipy_vars_v6.mat",
        "scipy_vars_v7.mat",
        "scipy_matrix_columns.mat",
        "octave_vars_v7.mat",
    ] {
        let mut got = identify(&data(f), None);
        if f == "scipy_vars_v7.mat" {
            // no rate_hz variable: the rate comes from the time column
            let r = got["rate_hz"].as_f64().unwrap();
            assert!((r - 5000.0).abs() < 1e-6, "{f}: rate {r}");
            got["rate_hz"] = csv["rate_hz"].clone();
        }
        assert_eq!(got, csv, "{f}");
    }
}

#[test]
fn dspace_nested_struct_reads_through_the_channel_map() {
    let csv = identify(&data("dataset.csv"), None);
    for (f, map) in [
        ("scipy_dspace.mat", "dspace_map.toml"),
        ("octave_dspace.mat", "octave_dspace_map.toml"),
    ] {
        let mut got = identify(&data(f), Some(&data(map)));
        let r = got["rate_hz"].as_f64().unwrap();
        assert!((r - 5000.0).abs() < 1e-6, "{f}: rate {r}");
        got["rate_hz"] = csv["rate_hz"].clone();
        assert_eq!(got, csv, "{f}");
    }
    // without a map the nested struct is not a dataset: exit 2, saying what was found
    let f = data("scipy_dspace.mat");
    let (code, _, err) = run(&["identify", "--data", f.to_str().unwrap()]);
    assert_eq!(code, 2, "{err}");
    assert!(
        err.contains("no dataset channels") && err.contains("exp (struct 1x1)"),
        "{err}"
    );
    // a wrong path in the map names the entry and the path
    let dir = tempfile::tempdir().unwrap();
    let map = dir.path().join("map.toml");
    let good = std::fs::read_to_string(data("dspace_map.toml")).unwrap();
    std::fs::write(&map, good.replace("exp.Y(2).Data", "exp.Y(2).Dat")).unwrap();
    let (code, _, err) = run(&[
        "identify",
        "--data",
        f.to_str().unwrap(),
        "--map",
        map.to_str().unwrap(),
    ]);
    assert_eq!(code, 2, "{err}");
    assert!(
        err.contains("acc1") && err.contains("no field `Dat`"),
        "{err}"
    );
}

/// A python with scipy: `$FLEXHEX_PYTHON`, else `python3` if it imports scipy.
fn python_with_scipy() -> Option<String> {
    let py = std::env::var("FLEXHEX_PYTHON").unwrap_or_else(|_| "python3".into());
    let ok = Command::new(&py)
        .args(["-c", "import scipy.io"])
        .output()
        .is_ok_and(|o| o.status.success());
    ok.then_some(py)
}

#[test]
fn decouple_and_model_mat_outputs_load_in_scipy_with_the_json_names_and_values() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let p = |n: &str| d.join(n).to_str().unwrap().to_string();
    let (code, dec_json, err) = run(&[
        "decouple",
        "--preset",
        "uw",
        "--method",
        "similarity",
        "--json",
        "--out",
        &p("dec.mat"),
    ]);
    assert_eq!(code, 0, "{err}");
    std::fs::write(d.join("dec.json"), &dec_json).unwrap();
    let (code, m_json, err) = run(&["model", "--preset", "uw", "--json", "--out", &p("m.mat")]);
    assert_eq!(code, 0, "{err}");
    std::fs::write(d.join("m.json"), &m_json).unwrap();
    // what scipy read from these outputs when the fixtures were made (check_outputs.py
    // --store): the names and the exact doubles of today's JSON
    let stored: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(data("scipy_read_outputs.json")).unwrap())
            .unwrap();
    let dec: serde_json::Value = serde_json::from_str(&dec_json).unwrap();
    let model: serde_json::Value = serde_json::from_str(&m_json).unwrap();
    for (doc, part, keys) in [
        (
            &dec,
            "decouple",
            &["input_transform", "output_transform", "hexapod", "method"][..],
        ),
        (
            &model,
            "model",
            &[
                "mass_matrix",
                "jacobian",
                "stiffness",
                "damping",
                "compliance",
            ][..],
        ),
    ] {
        for k in keys {
            assert_eq!(&doc[k], &stored[part][k], "{part}.{k}");
        }
    }
    match python_with_scipy() {
        Some(py) => {
            let o = Command::new(py)
                .arg(data("check_outputs.py"))
                .arg(d)
                .output()
                .unwrap();
            assert!(
                o.status.success(),
                "scipy check failed: {}{}",
                String::from_utf8_lossy(&o.stdout),
                String::from_utf8_lossy(&o.stderr)
            );
        }
        None => {
            eprintln!("python3 with scipy not found: live scipy check skipped (stored check ran)")
        }
    }
}

#[test]
fn frf_and_lti_write_mat_files() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("frf.mat");
    let (code, _, err) = run(&[
        "frf",
        "--data",
        data("octave_vars_v7.mat").to_str().unwrap(),
        "--nperseg",
        "64",
        "--out",
        out.to_str().unwrap(),
    ]);
    assert_eq!(code, 0, "{err}");
    let bytes = std::fs::read(&out).unwrap();
    assert!(bytes.starts_with(b"MATLAB 5.0 MAT-file"));
    assert_eq!(&bytes[126..128], b"IM");
    let sys = dir.path().join("sys.json");
    std::fs::write(
        &sys,
        r#"{"a": [[-1, 0], [0, -2]], "b": [[1], [1]], "c": [[1, 1]]}"#,
    )
    .unwrap();
    let out = dir.path().join("sys.mat");
    let (code, _, err) = run(&[
        "lti",
        "norm",
        "--system",
        sys.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
    ]);
    assert_eq!(code, 0, "{err}");
    assert!(std::fs::read(&out).unwrap().starts_with(b"MATLAB"));
}

#[test]
fn malformed_mat_files_exit_2_naming_the_problem_and_never_panic() {
    let dir = tempfile::tempdir().unwrap();
    let bad = dir.path().join("bad.mat");
    let out = dir.path().join("out.json");
    let try_file = |bytes: &[u8]| {
        std::fs::write(&bad, bytes).unwrap();
        run(&[
            "identify",
            "--data",
            bad.to_str().unwrap(),
            "--out",
            out.to_str().unwrap(),
        ])
    };
    let v6 = std::fs::read(data("scipy_vars_v6.mat")).unwrap();
    let (code, _, err) = try_file(&v6[..v6.len() / 2]);
    assert_eq!(code, 2, "{err}");
    assert!(
        err.contains("bad.mat") && err.contains("file offset"),
        "{err}"
    );
    let (code, _, err) = try_file(b"MATLAB 7.3 MAT-file, but only 30 bytes");
    assert_eq!(code, 2, "{err}");
    assert!(err.contains("not a MAT-file"), "{err}");
    assert!(!out.exists(), "partial output");
    // deterministic byte mutations of a compressed and an uncompressed file: 0 or 2
    let v7 = std::fs::read(data("octave_vars_v7.mat")).unwrap();
    for (name, base) in [("v6", &v6), ("v7", &v7)] {
        for k in 0..40usize {
            let mut b = base.clone();
            let at = 120 + (k * 7919) % (b.len() - 120);
            b[at] = b[at].wrapping_add(1 + k as u8);
            let (code, _, err) = try_file(&b);
            assert!(
                code == 0 || code == 2,
                "{name} mutation at {at}: exit {code}: {err}"
            );
            if code == 2 {
                // a reader error names the file; a mutated value can also make the data
                // itself unusable (rank deficient), which identify reports
                // (data-quality warnings may come first on stderr)
                assert!(
                    err.lines().any(|l| l.starts_with("flexhex: error: ")),
                    "{err}"
                );
                assert!(err.contains("bad.mat"), "{err}");
            }
        }
    }
}
