//! `flexhex control`: margins per channel from a TOML design, the C header export, and the
//! error paths (message names the TOML key, exit status 2, no partial output).

use crate::common;
use common::{flexhex, tmpdir};
use std::path::{Path, PathBuf};

fn example() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../../tests/data/control/design_example.toml")
}

#[test]
fn control_example_json_reports_designed_margins() {
    let ex = example();
    let (code, out, err) = flexhex(&["control", "--design", ex.to_str().unwrap(), "--json"]);
    assert_eq!(code, 0, "{err}");
    let v: serde_json::Value = serde_json::from_str(&out).unwrap();
    let ch = v["channels"].as_array().unwrap();
    assert_eq!(ch.len(), 6);
    // channel 1 was loop-shaped to 50 Hz / 45 deg
    let c1 = &ch[0]["continuous"];
    assert!((c1["gain_crossover_hz"].as_f64().unwrap() - 50.0).abs() < 1e-6);
    assert!((c1["phase_margin_deg"].as_f64().unwrap() - 45.0).abs() < 1e-6);
    // the sampled loop (ZOH + Tustin) loses some phase at 5 kHz, but not much
    let pm_s = ch[0]["sampled"]["phase_margin_deg"].as_f64().unwrap();
    assert!(pm_s < 45.0 && pm_s > 40.0, "{pm_s}");
    for c in ch {
        assert_eq!(c["closed_loop_stable"], true, "{}", c["name"]);
        assert!(!c["sos"].as_array().unwrap().is_empty());
    }
    assert!(ch[5]["designed"].as_str().unwrap().starts_with("iff"));
}

#[test]
fn control_table_and_export_header() {
    let d = tmpdir("export");
    let h = d.join("ctl.h");
    let ex = example();
    let (code, out, err) = flexhex(&[
        "control",
        "--design",
        ex.to_str().unwrap(),
        "--export",
        h.to_str().unwrap(),
    ]);
    assert_eq!(code, 0, "{err}");
    assert!(
        out.contains("PM [deg]") && out.contains("designed: loop_shape"),
        "{out}"
    );
    let text = std::fs::read_to_string(&h).unwrap();
    for key in [
        "static const double FLEXHEX_CTRL_SOS[6][8][6]",
        "static const double FLEXHEX_CTRL_INPUT_TRANSFORM[6][6]",
        "static const double FLEXHEX_CTRL_OUTPUT_TRANSFORM[6][6]",
        "static const double FLEXHEX_CTRL_U_MAX[6]",
        "static const double FLEXHEX_CTRL_DT = 2.00000000000000010e-4;",
        "static const int FLEXHEX_CTRL_NSECTIONS[6] = {3, 3, 4, 1, 2, 1};",
    ] {
        assert!(text.contains(key), "missing {key}");
    }
    // channel 4 (one PID section) appears as 7 identity sections then the PID
    let (_, out, _) = flexhex(&["control", "--design", ex.to_str().unwrap(), "--json"]);
    let v: serde_json::Value = serde_json::from_str(&out).unwrap();
    let pid = &v["channels"][3]["sos"][0];
    let b0 = format!("{:.17e}", pid[0].as_f64().unwrap());
    assert!(text.contains(&b0), "PID b0 {b0} not in header");
    std::fs::remove_dir_all(&d).unwrap();
}

fn run_design(name: &str, toml: &str, extra: &[&str]) -> (i32, String, PathBuf) {
    let d = tmpdir(name);
    let p = d.join("design.toml");
    std::fs::write(&p, toml).unwrap();
    let mut args = vec!["control", "--design", p.to_str().unwrap()];
    args.extend_from_slice(extra);
    let (code, _, err) = flexhex(&args);
    (code, err, d)
}

const PLANT: &str = "plant = { mass = 1.0, damping = 1.0, stiffness = 1e4, output = \"position\" }";

#[test]
fn control_errors_name_the_key() {
    let cases: Vec<(String, &str)> = vec![
        (
            format!("sample_rate_hz = 5000.0\n[[channel]]\n{PLANT}\ncompensator = [{{ type = \"pid\", kp = 1.0, ki = 0.0, kd = 1.0, tf = 0.0 }}]\n"),
            "channel[0].compensator[0]: parameter tf = 0",
        ),
        (
            format!("sample_rate_hz = 5000.0\n[[channel]]\n{PLANT}\ncompensator = [{{ type = \"lowpass2\", f0_hz = 100.0, zeta = -1.0 }}]\n"),
            "channel[0].compensator[0]: parameter zeta = -1",
        ),
        (
            format!("sample_rate_hz = 5000.0\n[[channel]]\n{PLANT}\ncompensator = [{{ type = \"pid\", kp = 1.0, kii = 2.0 }}]\n"),
            "kii",
        ),
        (
            "sample_rate_hz = 5000.0\n[[channel]]\nplant = { mass = 1.0, damping = 1.0, stiffness = 1e4, output = \"torque\" }\n".to_string(),
            "channel[0].plant.output: unknown \"torque\"",
        ),
        (
            "sample_rate_hz = 5000.0\n[[channel]]\nplant = { mass = -1.0, damping = 1.0, stiffness = 1e4, output = \"position\" }\n".to_string(),
            "channel[0].plant: parameter mass = -1",
        ),
        (
            format!("sample_rate_hz = 5000.0\n[transforms]\ninput = [[1.0]]\n[[channel]]\n{PLANT}\n"),
            "transforms.input must have 6 rows, got 1",
        ),
        (
            format!("sample_rate_hz = 5000.0\nprewarp_hz = 3000.0\n[[channel]]\n{PLANT}\n"),
            "prewarp_hz must lie in (0, sample_rate_hz/2 = 2500)",
        ),
        (
            format!("sample_rate_hz = 5000.0\n[limits]\nu_max = [1.0, 2.0]\n[[channel]]\n{PLANT}\n"),
            "limits.u_max must be one number or a list of 6",
        ),
        (
            format!("sample_rate_hz = 5000.0\n[[channel]]\n{PLANT}\ndesign = {{ method = \"loop_shape\", crossover_hz = 50.0, phase_margin_deg = 200.0 }}\n"),
            "channel[0].design (loop_shape): parameter pm_deg = 200",
        ),
        ("sample_rate_hz = 5000.0\nchannel = []\n".to_string(), "channel: give 1 to 6"),
    ];
    for (i, (toml, want)) in cases.iter().enumerate() {
        let (code, err, d) = run_design(&format!("err{i}"), toml, &["--json"]);
        assert_eq!(code, 2, "case {i}: {err}");
        assert!(err.contains(want), "case {i}: want {want:?} in {err}");
        std::fs::remove_dir_all(&d).unwrap();
    }
}

#[test]
fn control_export_needs_six_channels_and_writes_nothing_on_error() {
    let toml = format!(
        "sample_rate_hz = 5000.0\n[[channel]]\n{PLANT}\ncompensator = [{{ type = \"gain\", k = 1e3 }}]\n"
    );
    let d0 = tmpdir("six");
    let h = d0.join("out.h");
    let (code, err, d) = run_design("six-design", &toml, &["--export", h.to_str().unwrap()]);
    assert_eq!(code, 2, "{err}");
    assert!(
        err.contains("--export needs exactly 6 [[channel]] tables, got 1"),
        "{err}"
    );
    assert!(!h.exists());
    std::fs::remove_dir_all(&d).unwrap();
    std::fs::remove_dir_all(&d0).unwrap();
}

/// The names in a directory (sorted).
fn names(d: &Path) -> Vec<String> {
    let mut v: Vec<String> = std::fs::read_dir(d)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    v.sort();
    v
}

#[test]
fn control_export_and_plot_are_all_or_nothing() {
    // issue 13: the header and the C step were written before the disk margins and the
    // plot; a failure after them left the export behind.
    let ex = example();
    let d = tmpdir("export-aon");
    let out = d.join("out");
    std::fs::create_dir_all(&out).unwrap();
    let h = out.join("ctl.h");
    let svg = out.join("robust.svg");
    let (hs, ss) = (h.to_str().unwrap(), svg.to_str().unwrap());
    let design = ex.to_str().unwrap();
    // a bad --skew fails in the disk margins, after the controller was built
    let (code, _, err) = flexhex(&[
        "control", "--design", design, "--export", hs, "--plot", ss, "--skew", "nan",
    ]);
    assert_eq!(code, 2, "{err}");
    assert!(err.contains("--skew"), "{err}");
    assert!(names(&out).is_empty(), "left behind: {:?}", names(&out));
    // a plot that cannot be written (its directory is a file) leaves no export either
    std::fs::write(d.join("file"), b"x").unwrap();
    let bad = d.join("file").join("robust.svg");
    let (code, _, err) = flexhex(&[
        "control",
        "--design",
        design,
        "--export",
        hs,
        "--plot",
        bad.to_str().unwrap(),
    ]);
    assert_ne!(code, 0, "{err}");
    assert!(names(&out).is_empty(), "left behind: {:?}", names(&out));
    // success writes the whole set and no temporaries
    let (code, _, err) = flexhex(&["control", "--design", design, "--export", hs, "--plot", ss]);
    assert_eq!(code, 0, "{err}");
    assert_eq!(
        names(&out),
        [
            "ctl.h",
            "flexhex_controller.c",
            "flexhex_controller.h",
            "robust.svg"
        ]
    );
    std::fs::remove_dir_all(&d).unwrap();
}
