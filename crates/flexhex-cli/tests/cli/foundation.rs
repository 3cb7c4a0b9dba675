//! The `model` and `decouple` verbs: outputs, JSON keys, and every error path with its
//! message and exit status 2.

use crate::common;
use common::{flexhex, tmpdir};

#[test]
fn model_json_has_the_documented_keys() {
    let (code, out, err) = flexhex(&["model", "--preset", "uw", "--json"]);
    assert_eq!(code, 0, "{err}");
    let v: serde_json::Value = serde_json::from_str(&out).unwrap();
    for key in [
        "jacobian",
        "mass_matrix",
        "stiffness",
        "damping",
        "strut_mass",
        "natural_frequencies_hz",
        "cartesian_stiffness",
        "compliance",
        "preconditions",
    ] {
        assert!(v.get(key).is_some(), "missing {key}");
    }
    let mp = &v["mass_matrix"];
    assert!((mp[0][3].as_f64().unwrap() - 1.798).abs() < 1e-3);
    assert_eq!(v["preconditions"]["jtj_diagonal"]["holds"], false);
}

#[test]
fn model_about_the_cube_centre_makes_cubic_stiffness_diagonal() {
    // uw's centre of mass is 12.09 mm above the cube centre: about the cube centre its
    // Cartesian stiffness is diagonal.
    let (code, out, _) = flexhex(&[
        "model",
        "--preset",
        "uw",
        "--about",
        "0,0,-0.01209",
        "--json",
    ]);
    assert_eq!(code, 0);
    let v: serde_json::Value = serde_json::from_str(&out).unwrap();
    let k = &v["cartesian_stiffness"];
    let scale = k[3][3].as_f64().unwrap();
    for i in 0..6 {
        for j in 0..6 {
            if i != j {
                assert!(k[i][j].as_f64().unwrap().abs() < 1e-9 * scale, "[{i}][{j}]");
            }
        }
    }
}

#[test]
fn shipped_uw_toml_is_the_uw_preset() {
    let cfg = concat!(env!("CARGO_MANIFEST_DIR"), "/../../examples/uw.toml");
    let (c1, a, _) = flexhex(&["model", "--config", cfg, "--json"]);
    let (c2, b, _) = flexhex(&["model", "--preset", "uw", "--json"]);
    assert_eq!((c1, c2), (0, 0));
    let (a, b): (serde_json::Value, serde_json::Value) = (
        serde_json::from_str(&a).unwrap(),
        serde_json::from_str(&b).unwrap(),
    );
    for i in 0..6 {
        for j in 0..6 {
            let (x, y) = (
                a["mass_matrix"][i][j].as_f64().unwrap(),
                b["mass_matrix"][i][j].as_f64().unwrap(),
            );
            assert!((x - y).abs() < 1e-12);
        }
    }
}

#[test]
fn decouple_json_and_exports() {
    let d = tmpdir("decouple");
    for ext in ["json", "csv", "h"] {
        let path = d.join(format!("dec.{ext}"));
        let (code, out, err) = flexhex(&[
            "decouple",
            "--preset",
            "uw",
            "--method",
            "congruence",
            "--json",
            "--export",
            path.to_str().unwrap(),
        ]);
        assert_eq!(code, 0, "{err}");
        let v: serde_json::Value = serde_json::from_str(&out).unwrap();
        for key in [
            "method",
            "input_transform",
            "output_transform",
            "separation_db",
            "rga_number",
        ] {
            assert!(v.get(key).is_some(), "missing {key}");
        }
        assert!(v["rga_number"].as_f64().unwrap() < 1e-9);
        let body = std::fs::read_to_string(&path).unwrap();
        match ext {
            "h" => assert!(body.contains("static const double FLEXHEX_INPUT_TRANSFORM[6][6]")),
            "csv" => assert!(body.starts_with("matrix,row,c1")),
            _ => assert!(body.contains("\"separation_db\"")),
        }
    }
    std::fs::remove_dir_all(d).unwrap();
}

#[test]
fn bad_inputs_exit_2_with_a_named_message() {
    let d = tmpdir("bad");
    let bad_toml = d.join("bad.toml");
    let good = std::fs::read_to_string(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../../examples/uw.toml"
    ))
    .unwrap();
    std::fs::write(&bad_toml, good.replace("mass = 12.031", "mass = -2.0")).unwrap();
    let vertical = d.join("vertical.toml");
    // Every strut vertical: singular geometry.
    let v = "name = \"v\"\n[base]\njoints = [[0.3,0,0],[0.15,0.26,0],[-0.15,0.26,0],[-0.3,0,0],[-0.15,-0.26,0],[0.15,-0.26,0]]\n[payload]\njoints = [[0.3,0,0.4],[0.15,0.26,0.4],[-0.15,0.26,0.4],[-0.3,0,0.4],[-0.15,-0.26,0.4],[0.15,-0.26,0.4]]\nmass = 10.0\ncom = [0,0,0.4]\ninertia = [[0.2,0,0],[0,0.2,0],[0,0,0.3]]\n[struts]\nmoving_mass = 0.4\nstiffness = 1e5\nalpha = 1e-3\n";
    std::fs::write(&vertical, v).unwrap();
    let cases: Vec<(Vec<String>, &str)> = vec![
        (
            vec!["model".into(), "--preset".into(), "nope".into()],
            "invalid value 'nope' for '--preset <PRESET>'\n  [possible values: uw, cubic, mvs]",
        ),
        (
            vec![
                "model".into(),
                "--config".into(),
                bad_toml.display().to_string(),
            ],
            "payload.mass must be positive, got -2",
        ),
        (
            vec![
                "model".into(),
                "--config".into(),
                "/no/such/file.toml".into(),
            ],
            "--config /no/such/file.toml",
        ),
        (
            vec![
                "model".into(),
                "--config".into(),
                vertical.display().to_string(),
            ],
            "geometry: singular geometry: the strut Jacobian at home has condition number",
        ),
        (
            vec!["model".into(), "--about".into(), "1,2".into()],
            "--about: \"1,2\" must be three finite numbers",
        ),
        (
            vec!["decouple".into(), "--method".into(), "magic".into()],
            "invalid value 'magic' for '--method <METHOD>'",
        ),
        (
            vec![
                "decouple".into(),
                "--method".into(),
                "svd".into(),
                "--band".into(),
                "100".into(),
                "30".into(),
            ],
            "--band: need 0 < LO < HI, got 100 30",
        ),
        (
            vec![
                "decouple".into(),
                "--method".into(),
                "congruence".into(),
                "--problem".into(),
                "muddy".into(),
            ],
            "invalid value 'muddy' for '--problem <PROBLEM>'",
        ),
        (
            vec![
                "decouple".into(),
                "--method".into(),
                "congruence".into(),
                "--export".into(),
                d.join("x.txt").display().to_string(),
            ],
            "extension must be .json, .csv, .h or .mat",
        ),
    ];
    for (args, want) in cases {
        let a: Vec<&str> = args.iter().map(|s| s.as_str()).collect();
        let (code, out, err) = flexhex(&a);
        assert_eq!(code, 2, "{args:?}: {err}");
        assert!(err.contains(want), "{args:?}: {err:?} lacks {want:?}");
        assert!(out.is_empty(), "partial output on error: {out}");
    }
    assert!(!d.join("x.txt").exists());
    std::fs::remove_dir_all(d).unwrap();
}

#[test]
fn decouple_precondition_violation_is_named() {
    let d = tmpdir("prec");
    let good = std::fs::read_to_string(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../../examples/uw.toml"
    ))
    .unwrap();
    let cfg = d.join("uneven.toml");
    std::fs::write(&cfg, good.replace("damping = [32.0, ", "damping = [64.0, ")).unwrap();
    let (code, _, err) = flexhex(&[
        "decouple",
        "--config",
        cfg.to_str().unwrap(),
        "--method",
        "congruence",
    ]);
    assert_eq!(code, 2);
    assert!(
        err.contains("B != alpha K: the ratios b_i/k_i spread by"),
        "{err}"
    );
    let (code, _, err) = flexhex(&[
        "decouple",
        "--config",
        cfg.to_str().unwrap(),
        "--method",
        "similarity",
    ]);
    assert_eq!(code, 2);
    assert!(
        err.contains("similarity decoupling needs scaled-identity B and K"),
        "{err}"
    );
    std::fs::remove_dir_all(d).unwrap();
}

#[test]
fn closed_stdout_ends_quietly_like_a_unix_filter() {
    use std::process::{Command, Stdio};
    // The reader goes away: the write fails with EPIPE. The output (about 100 kB) is larger
    // than a pipe buffer (64 kB), so the write cannot complete before the reader is gone,
    // however the two processes are scheduled.
    let mut child = Command::new(env!("CARGO_BIN_EXE_flexhex"))
        .args([
            "stroke",
            "--mobility",
            "50e-6,50e-6,50e-6,30e-6,30e-6,0",
            "--json",
        ])
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    drop(child.stdout.take());
    let out = child.wait_with_output().unwrap();
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(!err.contains("panicked"), "{err}");
    assert_eq!(out.status.code(), Some(141), "{err}");
}
