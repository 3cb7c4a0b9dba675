//! `flexhex prioritize`: JSON keys and values (Chen 2001 (5.74)-(5.79) for the fsm model,
//! the single-failure table of the uw model), and input errors exiting 2 with the value named.

use crate::common;
use serde_json::Value;

/// `flexhex prioritize args...`.
fn run(args: &[&str]) -> (i32, String, String) {
    let mut all = vec!["prioritize"];
    all.extend_from_slice(args);
    common::flexhex(&all)
}

fn json(args: &[&str]) -> Value {
    let mut a = args.to_vec();
    a.push("--json");
    let (code, out, err) = run(&a);
    assert_eq!(code, 0, "stderr: {err}");
    serde_json::from_str(&out).unwrap()
}

fn matrix(v: &Value) -> Vec<Vec<f64>> {
    v.as_array()
        .unwrap()
        .iter()
        .map(|r| {
            r.as_array()
                .unwrap()
                .iter()
                .map(|x| x.as_f64().unwrap())
                .collect()
        })
        .collect()
}

fn assert_matrix(got: &Value, printed: &[&[f64]], what: &str) {
    let g = matrix(got);
    assert_eq!(g.len(), printed.len(), "{what}: rows");
    for (r, p) in g.iter().zip(printed) {
        assert_eq!(r.len(), p.len(), "{what}: columns");
        for (a, b) in r.iter().zip(p.iter()) {
            assert!((a - b).abs() < 1e-12, "{what}: {a} vs printed {b}");
        }
    }
}

#[test]
fn fsm_json_reproduces_eq5_74_and_5_75() {
    let v = json(&["--model", "fsm"]);
    for key in [
        "task_jacobian",
        "mapping",
        "feasible",
        "singularity",
        "condition_number",
    ] {
        assert!(v.get(key).is_some(), "missing key {key}");
    }
    assert_matrix(
        &v["task_jacobian"],
        &[
            &[-0.5, -0.5, 0.5, 0.5],
            &[0.5, -0.5, -0.5, 0.5],
            &[0.25, 0.25, 0.25, 0.25],
        ],
        "(5.74)",
    );
    assert_matrix(
        &v["mapping"],
        &[&[-0.5, 0.5], &[-0.5, -0.5], &[0.5, -0.5], &[0.5, 0.5]],
        "(5.75)",
    );
    assert_eq!(v["feasible"], Value::Bool(true));
    assert!((v["condition_number"].as_f64().unwrap() - 1.0).abs() < 1e-12);
}

#[test]
fn fsm_json_after_torque_failure_reproduces_eq5_76_to_5_79() {
    let third = 1.0 / 3.0;
    let cases: [(&str, Vec<Vec<f64>>, &str); 3] = [
        (
            "joint",
            vec![
                vec![-2.0 * third, -third],
                vec![third, -third],
                vec![third, 2.0 * third],
            ],
            "(5.77)",
        ),
        (
            "secondary",
            vec![vec![-0.5, -0.5], vec![0.5, -0.5], vec![0.5, 0.5]],
            "(5.78)",
        ),
        (
            "both",
            vec![
                vec![-0.625, -0.375],
                vec![0.375, -0.375],
                vec![0.375, 0.625],
            ],
            "(5.79)",
        ),
    ];
    for (obj, printed, eq) in cases {
        let v = json(&[
            "--model",
            "fsm",
            "--failure",
            "torque:1",
            "--objective",
            obj,
        ]);
        assert_matrix(
            &v["task_jacobian"],
            &[&[-1.0, 1.0, 0.0], &[0.0, -1.0, 1.0], &[0.5, 0.0, 0.5]],
            "(5.76)",
        );
        let p: Vec<&[f64]> = printed.iter().map(|r| r.as_slice()).collect();
        assert_matrix(&v["mapping"], &p, eq);
        assert_eq!(v["active_joints"], serde_json::json!([2, 3, 4]));
    }
}

#[test]
fn uw_torque_failure_is_infeasible_and_position_failure_is_not() {
    let v = json(&["--model", "uw", "--failure", "torque:2"]);
    assert_eq!(v["feasible"], Value::Bool(false));
    assert!(v["mapping"].is_null());
    assert_eq!(v["singularity"]["unstable"], Value::Bool(true));
    assert!(v["reason"].as_str().unwrap().contains("unstable"));
    let v = json(&[
        "--model",
        "uw",
        "--failure",
        "position:2",
        "--objective",
        "joint",
    ]);
    assert_eq!(v["feasible"], Value::Bool(true));
    assert_eq!(matrix(&v["mapping"]).len(), 5);
    assert_eq!(v["active_joints"], serde_json::json!([1, 3, 4, 5, 6]));
    let t = json(&["--model", "uw", "--single-failures", "--objective", "joint"]);
    let cases = t.as_array().unwrap();
    assert_eq!(cases.len(), 12);
    let feasible: Vec<bool> = cases
        .iter()
        .map(|c| c["feasible"].as_bool().unwrap())
        .collect();
    assert_eq!(feasible, [vec![false; 6], vec![true; 6]].concat());
}

#[test]
fn weights_file_changes_the_mapping_and_is_checked() {
    let dir = tempfile::tempdir().unwrap();
    let good = dir.path().join("w.toml");
    std::fs::write(&good, "w1 = [[1, 0, 0], [0, 4, 0], [0, 0, 9]]\n").unwrap();
    let v = json(&[
        "--model",
        "fsm",
        "--failure",
        "torque:1",
        "--objective",
        "joint",
        "--weights",
        good.to_str().unwrap(),
    ]);
    let s = matrix(&v["mapping"]);
    // still achieves the pointing exactly with the (5.76) rows ...
    let jm = [[-1.0, 1.0, 0.0], [0.0, -1.0, 1.0]];
    for (i, row) in jm.iter().enumerate() {
        #[allow(clippy::needless_range_loop)]
        for c in 0..2 {
            let x: f64 = row.iter().zip(&s).map(|(a, sk)| a * sk[c]).sum();
            assert!((x - if i == c { 1.0 } else { 0.0 }).abs() < 1e-12);
        }
    }
    // ... but is no longer (5.77)
    assert!((s[0][0] + 2.0 / 3.0).abs() > 1e-3);

    let wrong = dir.path().join("wrong.toml");
    std::fs::write(&wrong, "w1 = [[1, 0], [0, 1]]\n").unwrap();
    let (code, _, err) = run(&[
        "--model",
        "fsm",
        "--failure",
        "torque:1",
        "--weights",
        wrong.to_str().unwrap(),
    ]);
    assert_eq!(code, 2);
    assert!(err.contains("w1 is 2x2, must be 3x3"), "{err}");

    let singular = dir.path().join("singular.toml");
    std::fs::write(&singular, "w1 = [[1, 0, 0], [0, 1, 0], [0, 0, 0]]\n").unwrap();
    let (code, _, err) = run(&[
        "--model",
        "fsm",
        "--failure",
        "torque:1",
        "--weights",
        singular.to_str().unwrap(),
    ]);
    assert_eq!(code, 2);
    assert!(err.contains("W1") && err.contains("rank 2"), "{err}");

    let ragged = dir.path().join("ragged.toml");
    std::fs::write(&ragged, "w2 = [[1, 2]]\n").unwrap();
    let (code, _, err) = run(&["--model", "fsm", "--weights", ragged.to_str().unwrap()]);
    assert_eq!(code, 2);
    assert!(err.contains("w2 row 1 has 2 entries"), "{err}");

    let (code, _, err) = run(&["--model", "fsm", "--weights", "/nonexistent/w.toml"]);
    assert_eq!(code, 2);
    assert!(err.contains("/nonexistent/w.toml"), "{err}");
}

#[test]
fn bad_flags_exit_2_naming_the_value() {
    for (args, needle) in [
        (vec!["--model", "hexa"], "'hexa'"),
        (
            vec!["--model", "fsm", "--objective", "fastest"],
            "'fastest'",
        ),
        (vec!["--model", "fsm", "--failure", "torque:5"], "torque:5"),
        (vec!["--model", "uw", "--failure", "torque:0"], "torque:0"),
        (vec!["--model", "uw", "--failure", "position:x"], "\"x\""),
        (vec!["--model", "uw", "--failure", "melt:1"], "melt:1"),
        (vec!["--model", "uw", "--failure", "3"], "\"3\""),
    ] {
        let (code, out, err) = run(&args);
        assert_eq!(code, 2, "{args:?}: {err}");
        assert!(out.is_empty(), "{args:?}: no output on error");
        assert!(err.contains(needle), "{args:?}: {err}");
    }
}

#[test]
fn readable_table_names_the_theorem() {
    let (code, out, _) = run(&[
        "--model",
        "fsm",
        "--failure",
        "torque:1",
        "--objective",
        "secondary",
    ]);
    assert_eq!(code, 0);
    assert!(out.contains("Theorem 5.5"), "{out}");
    let (code, out, _) = run(&[
        "--model",
        "fsm",
        "--failure",
        "torque:1",
        "--failure",
        "torque:2",
    ]);
    assert_eq!(code, 0);
    assert!(out.contains("INFEASIBLE: unstable"), "{out}");
}
