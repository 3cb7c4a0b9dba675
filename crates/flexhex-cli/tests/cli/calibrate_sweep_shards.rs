//! `flexhex calibrate --experiments N [--shard K/N]`: the Monte Carlo of the calibration over
//! seeds. Four shards (one through a fake Slurm array environment) merged by `flexhex merge`
//! equal one run byte for byte (`sweep.json`, `sweep.csv`); every experiment is the plain
//! `flexhex calibrate --seed S` of its seed; the statistics are those of the per-experiment
//! figures; bad uses exit 2. A short record on the linear plant keeps each calibration fast.

use crate::common::{self, flexhex, tmpdir};
use serde_json::Value;
use std::path::Path;

const SHORT: &[&str] = &[
    "--plant",
    "linear",
    "--samples",
    "8192",
    "--nperseg",
    "512",
    "--validation-samples",
    "4096",
];

fn calibrate(extra: &[&str], out: &Path) -> (i32, String, String) {
    let mut args = vec!["calibrate"];
    args.extend_from_slice(SHORT);
    args.extend_from_slice(extra);
    let o = out.to_str().unwrap();
    args.extend_from_slice(&["--out", o, "--json"]);
    flexhex(&args)
}

fn ok(extra: &[&str], out: &Path) -> Value {
    let (code, stdout, err) = calibrate(extra, out);
    assert_eq!(code, 0, "{extra:?}: {err}");
    serde_json::from_str(&stdout).unwrap()
}

#[test]
fn calibrate_sweep_four_shards_merged_equal_one_run_byte_for_byte() {
    let d = tmpdir("calibrate-sweep");
    let (single, shards, merged) = (d.join("single"), d.join("shards"), d.join("merged"));
    let sweep = ["--experiments", "4", "--seed", "5"];
    let doc = ok(&sweep, &single);
    for k in ["3/4", "1/4", "4/4"] {
        ok(&[&sweep[..], &["--shard", k]].concat(), &shards);
    }
    // Shard 2/4 as Slurm array task 11 of --array=10-13.
    let mut args: Vec<&str> = vec!["calibrate"];
    args.extend_from_slice(SHORT);
    args.extend_from_slice(&sweep);
    args.extend_from_slice(&["--shard", "slurm", "--out", shards.to_str().unwrap()]);
    let (code, _, err) = common::flexhex_env(
        &args,
        &[
            ("SLURM_ARRAY_TASK_ID", "11"),
            ("SLURM_ARRAY_TASK_MIN", "10"),
            ("SLURM_ARRAY_TASK_COUNT", "4"),
        ],
    );
    assert_eq!(code, 0, "{err}");
    assert!(shards.join("partial-2-of-4.json").exists());
    let (code, _, err) = flexhex(&[
        "merge",
        shards.to_str().unwrap(),
        "--out",
        merged.to_str().unwrap(),
        "--json",
    ]);
    assert_eq!(code, 0, "{err}");
    for f in ["sweep.json", "sweep.csv"] {
        let (a, b) = (
            std::fs::read(single.join(f)).unwrap(),
            std::fs::read(merged.join(f)).unwrap(),
        );
        assert!(a == b, "{f} differs between the single run and the merge");
    }

    // The statistics are those of the per-experiment figures.
    assert_eq!(doc["target"], "calibrate");
    let per = doc["per_experiment"].as_array().unwrap();
    assert_eq!(per.len(), 4);
    let seeds: Vec<u64> = per.iter().map(|e| e["seed"].as_u64().unwrap()).collect();
    assert!(seeds.windows(2).all(|w| w[0] != w[1]), "{seeds:?}");
    let decouplers = doc["separation_db"].as_array().unwrap();
    assert_eq!(decouplers.len(), 3);
    for (j, d) in decouplers.iter().enumerate() {
        let v: Vec<f64> = per
            .iter()
            .map(|e| e["separation_db"][j].as_f64().unwrap())
            .collect();
        let s = &d["separation_db"];
        let mean = v.iter().sum::<f64>() / 4.0;
        let std = (v.iter().map(|x| (x - mean).powi(2)).sum::<f64>() / 3.0).sqrt();
        let f = |k: &str| s[k].as_f64().unwrap();
        assert!((f("mean") - mean).abs() <= 1e-12 * mean.abs(), "{d}");
        assert!((f("std") - std).abs() <= 1e-9 * std, "{d}");
        assert_eq!(f("min"), v.iter().copied().fold(f64::INFINITY, f64::min));
        assert_eq!(
            f("max"),
            v.iter().copied().fold(f64::NEG_INFINITY, f64::max)
        );
        assert!(f("min") <= f("p5") && f("p5") <= f("p50") && f("p50") <= f("p95"));
        assert!(f("p95") <= f("max") && s["n"] == 4);
    }
    assert!(doc["mp_relative_error"]["max"].as_f64().unwrap() > 0.0);

    // Experiment 3 is the plain calibration with its seed.
    let one = ok(&["--seed", &seeds[2].to_string()], &d.join("one"));
    let names: Vec<&str> = decouplers
        .iter()
        .map(|d| d["decoupler"].as_str().unwrap())
        .collect();
    for (j, name) in names.iter().enumerate() {
        assert_eq!(
            one["separation_db"][*name].as_f64(),
            per[2]["separation_db"][j].as_f64(),
            "{name}: {}",
            one["separation_db"]
        );
    }
    assert_eq!(one["mp_relative_error"], per[2]["mp_relative_error"]);
}

#[test]
fn calibrate_sweep_bad_uses_exit_2() {
    let d = tmpdir("calibrate-sweep-bad");
    for (extra, says) in [
        (&["--experiments", "1"][..], "at least 2"),
        (&["--shard", "1/2"][..], "--experiments"),
        (&["--experiments", "2", "--shard", "3/2"][..], "K/N"),
    ] {
        let (code, _, err) = calibrate(extra, &d.join("out"));
        assert_eq!(code, 2, "{extra:?}: {err}");
        assert!(err.contains(says), "{extra:?}: {err}");
    }
    let data = d.join("x.csv");
    std::fs::write(&data, "t,fm1\n").unwrap();
    let (code, _, err) = calibrate(
        &["--experiments", "2", "--data", data.to_str().unwrap()],
        &d.join("out"),
    );
    assert_eq!(code, 2, "{err}");
    assert!(err.contains("not with --data"), "{err}");
}
