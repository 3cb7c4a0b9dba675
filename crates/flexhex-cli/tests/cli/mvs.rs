//! The `mvs` verb and the Yang 2016 reproduce targets: JSON keys, CSV outputs, error paths.

use crate::common;
use common::{flexhex, tmpdir};

#[test]
fn mvs_modes_json_keys_and_warning_text() {
    // The Fig. 6 agreement itself is tested through the library
    // (crates/flexhex/tests/scenario_yang2016.rs); this checks the verb's JSON.
    let (code, out, err) = flexhex(&["mvs", "modes", "--json"]);
    assert_eq!(code, 0, "{err}");
    let v: serde_json::Value = serde_json::from_str(&out).unwrap();
    for key in [
        "natural_frequencies_hz",
        "mode_shapes",
        "dominant_axis",
        "fem_fig6_hz",
        "deviation_percent",
        "mass_matrix",
        "stiffness_matrix",
        "height_m",
        "actuator_rest_length_m",
    ] {
        assert!(!v[key].is_null(), "{key}");
    }
    assert_eq!(v["natural_frequencies_hz"].as_array().unwrap().len(), 6);
    assert_eq!(v["mode_shapes"].as_array().unwrap().len(), 6);
    assert!(
        v["warnings"]
            .as_array()
            .unwrap()
            .iter()
            .any(|w| w.as_str().unwrap().contains("Ixx + Iyy >= Izz"))
    );
}

#[test]
fn mvs_modes_inertia_override_removes_warning() {
    let (code, out, err) = flexhex(&[
        "mvs",
        "modes",
        "--json",
        "--platform-inertia",
        "0.3314,0.3125,0.6",
    ]);
    assert_eq!(code, 0, "{err}");
    let v: serde_json::Value = serde_json::from_str(&out).unwrap();
    assert!(
        !v["warnings"]
            .as_array()
            .unwrap()
            .iter()
            .any(|w| w.as_str().unwrap().contains("Izz"))
    );
    let (code, _, err) = flexhex(&["mvs", "modes", "--platform-inertia", "0.3,-1,0.6"]);
    assert_eq!(code, 2);
    assert!(err.contains("platform_inertia[1]"), "{err}");
}

#[test]
fn mvs_inverse_default_writes_time_f1_f6() {
    let d = tmpdir("inverse");
    let out = d.join("f.csv");
    let (code, _, err) = flexhex(&["mvs", "inverse", "--out", out.to_str().unwrap()]);
    assert_eq!(code, 0, "{err}");
    let text = std::fs::read_to_string(&out).unwrap();
    let mut lines = text.lines();
    assert_eq!(lines.next().unwrap(), "time,F1,F2,F3,F4,F5,F6");
    let rows: Vec<&str> = lines.collect();
    assert_eq!(rows.len(), 1001);
    let last: Vec<f64> = rows[1000].split(',').map(|s| s.parse().unwrap()).collect();
    assert!((last[0] - 1.0).abs() < 1e-12);
    assert!(last[1..].iter().all(|f| f.is_finite() && f.abs() < 10.0));
}

#[test]
fn mvs_inverse_bad_trajectory_is_input_error() {
    let d = tmpdir("badtraj");
    let traj = d.join("t.csv");
    let header = "time,q1,q2,q3,q4,q5,q6,qd1,qd2,qd3,qd4,qd5,qd6,qdd1,qdd2,qdd3,qdd4,qdd5,qdd6\n";
    std::fs::write(
        &traj,
        format!("{header}0,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0,x\n"),
    )
    .unwrap();
    let out = d.join("f.csv");
    let (code, _, err) = flexhex(&[
        "mvs",
        "inverse",
        "--trajectory",
        traj.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
    ]);
    assert_eq!(code, 2);
    assert!(err.contains("row 1 (line 2), column 19"), "{err}");
    assert!(!out.exists());
    std::fs::write(&traj, format!("{header}0,0,0,0\n")).unwrap();
    let (code, _, err) = flexhex(&[
        "mvs",
        "inverse",
        "--trajectory",
        traj.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
    ]);
    assert_eq!(code, 2);
    assert!(err.contains("has 4 fields, the header has 19"), "{err}");
}

#[test]
fn mvs_track_rejects_unknown_choices_and_bad_offset() {
    for flag in ["--robust", "--controller", "--gain-scaling"] {
        let (code, _, err) = flexhex(&["mvs", "track", flag, "bogus"]);
        assert_eq!(code, 2, "{flag}");
        assert!(err.contains(flag), "{err}");
    }
    let (code, _, err) = flexhex(&["mvs", "track", "--offset", "-1"]);
    assert_eq!(code, 2);
    assert!(err.contains("--offset"), "{err}");
}

#[test]
fn reproduce_yang2016_modes_writes_json_and_svg() {
    let d = tmpdir("repmodes");
    let (code, _, err) = flexhex(&["reproduce", "yang2016-modes", "--out", d.to_str().unwrap()]);
    assert_eq!(code, 0, "{err}");
    let v: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(d.join("yang2016_modes.json")).unwrap())
            .unwrap();
    assert!(v["within_7_percent_of_fem"].is_boolean());
    assert!(v["log_sensitivity_d_ln_f_d_ln_p"].is_object());
    assert!(
        std::fs::read_to_string(d.join("yang2016_modes.svg"))
            .unwrap()
            .contains("<svg")
    );
}

#[test]
fn mvs_modes_report_writes_a_3d_page_with_the_six_modes() {
    let d = tmpdir("mvs-report");
    let r = d.join("rep");
    let (code, _, err) = flexhex(&["mvs", "modes", "--report", r.to_str().unwrap()]);
    assert_eq!(code, 0, "{err}");
    let page = std::fs::read_to_string(r.join("index.html")).unwrap();
    assert_eq!(page.matches("<canvas").count(), 1);
    // the scene carries six modes, each with its frequency, and the table names them
    assert_eq!(page.matches("\"f_hz\"").count(), 6, "{page}");
    assert_eq!(page.matches("<tr><td>").count(), 6);
    assert!(page.contains("9.06") && page.contains("centre of the upper joints"));
    assert!(!page.contains("http://") && !page.contains("https://"));
    std::fs::remove_dir_all(&d).unwrap();
}
