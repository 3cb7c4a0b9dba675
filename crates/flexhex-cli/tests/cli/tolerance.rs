//! `flexhex tolerance`: the files it writes, `--shard K/N` + `flexhex merge` equal to one
//! run byte for byte, a TOML spread file equal to `typical` when it holds the same numbers,
//! 1,000 experiments within the minute, and bad input (exit 2, the flag or key
//! named, nothing written).

use crate::common::{flexhex, tmpdir};
use std::path::Path;

const FILES: [&str; 4] = [
    "tolerance.json",
    "tolerance.csv",
    "tolerance_sensitivity.csv",
    "tolerance.svg",
];

fn s(p: &Path) -> String {
    p.to_str().unwrap().to_string()
}

fn run_ok(args: &[&str]) -> String {
    let (code, out, err) = flexhex(args);
    assert_eq!(code, 0, "{args:?}: {err}");
    out
}

#[test]
fn tolerance_shards_merge_byte_for_byte_and_spread_file_equals_typical() {
    let d = tmpdir("tolerance-shards");
    let (single, shards, merged, file) = (
        d.join("single"),
        d.join("shards"),
        d.join("merged"),
        d.join("file"),
    );
    let base = ["tolerance", "--preset", "cubic", "--experiments", "30"];
    let with = |extra: &[&str]| -> Vec<String> {
        base.iter()
            .chain(extra)
            .map(|x| x.to_string())
            .collect::<Vec<_>>()
    };
    let call = |v: Vec<String>| run_ok(&v.iter().map(String::as_str).collect::<Vec<_>>());
    call(with(&[
        "--spread",
        "typical",
        "--seed",
        "5",
        "--out",
        &s(&single),
    ]));
    for k in ["2/3", "3/3", "1/3"] {
        call(with(&[
            "--spread",
            "typical",
            "--seed",
            "5",
            "--shard",
            k,
            "--out",
            &s(&shards),
        ]));
    }
    run_ok(&["merge", &s(&shards), "--out", &s(&merged)]);
    for n in FILES {
        let a = std::fs::read(single.join(n)).unwrap();
        let b = std::fs::read(merged.join(n)).unwrap();
        assert!(a == b, "{n} differs between the single run and the merge");
    }
    // The same numbers as a TOML file give the same study.
    let spread = d.join("spread.toml");
    std::fs::write(
        &spread,
        "joint_position_m = 10e-6\nstrut_stiffness_rel = 0.05\nstrut_damping_rel = 0.10\n\
         strut_moving_mass_rel = 0.02\npayload_mass_rel = 0.01\npayload_com_m = 0.5e-3\n\
         payload_inertia_rel = 0.05\n",
    )
    .unwrap();
    call(with(&[
        "--spread",
        &s(&spread),
        "--seed",
        "5",
        "--out",
        &s(&file),
    ]));
    for n in FILES {
        assert_eq!(
            std::fs::read(single.join(n)).unwrap(),
            std::fs::read(file.join(n)).unwrap(),
            "{n}"
        );
    }
    // The JSON: percentiles bracket the median, the CSVs have one row per output.
    let r: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(single.join("tolerance.json")).unwrap())
            .unwrap();
    assert_eq!(r["target"], "tolerance");
    let outputs = r["outputs"].as_array().unwrap();
    assert_eq!(outputs.len(), 18);
    for o in outputs {
        let p: Vec<f64> = o["percentiles"]
            .as_array()
            .unwrap()
            .iter()
            .map(|v| v.as_f64().unwrap())
            .collect();
        assert!(p[0] <= p[1] && p[1] <= p[2], "{o}");
    }
    assert_eq!(r["parameters"].as_array().unwrap().len(), 61);
    let csv = std::fs::read_to_string(single.join("tolerance.csv")).unwrap();
    assert_eq!(csv.lines().count(), 19);
    assert!(csv.starts_with("output,unit,nominal,p5,p50,p95,mean,std,first_order_std\n"));
    let sens = std::fs::read_to_string(single.join("tolerance_sensitivity.csv")).unwrap();
    assert_eq!(sens.lines().count(), 19);
    assert_eq!(sens.lines().next().unwrap().split(',').count(), 62);
}

#[test]
fn tolerance_1000_experiments_under_a_minute() {
    let d = tmpdir("tolerance-1000");
    let t = std::time::Instant::now();
    run_ok(&[
        "tolerance",
        "--preset",
        "uw",
        "--spread",
        "typical",
        "--experiments",
        "1000",
        "--out",
        &s(&d),
    ]);
    let secs = t.elapsed().as_secs_f64();
    eprintln!("tolerance: 1000 experiments in {secs:.2} s");
    assert!(secs < 60.0, "{secs} s");
    let r: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(d.join("tolerance.json")).unwrap()).unwrap();
    assert_eq!(r["experiments"], 1000);
    assert_eq!(r["failures"], 0);
}

#[test]
fn tolerance_bad_input_exits_2_naming_the_flag_and_writes_nothing() {
    let d = tmpdir("tolerance-bad");
    let out = d.join("out");
    let bad = |extra: &[&str], want: &str| {
        let mut args = vec!["tolerance", "--out", out.to_str().unwrap()];
        args.extend_from_slice(extra);
        let (code, _, err) = flexhex(&args);
        assert_eq!(code, 2, "{extra:?}: {err}");
        assert!(err.contains(want), "{extra:?}: {err}");
        assert!(!out.exists(), "{extra:?} wrote output");
    };
    let file = |name: &str, text: &str| {
        let p = d.join(name);
        std::fs::write(&p, text).unwrap();
        s(&p)
    };
    let unknown = file("unknown.toml", "joint_position = 1e-5\n");
    bad(&["--spread", &unknown], "unknown field `joint_position`");
    let negative = file("negative.toml", "strut_stiffness_rel = -0.1\n");
    bad(
        &["--spread", &negative],
        "--spread strut_stiffness_rel: -0.1: must be finite and non-negative",
    );
    let huge = file("huge.toml", "payload_mass_rel = 2.0\n");
    bad(&["--spread", &huge], "--spread payload_mass_rel: 2");
    bad(
        &["--spread", &s(&d.join("missing.toml"))],
        "give `typical` or a TOML file",
    );
    bad(
        &["--spread", "typical", "--experiments", "1"],
        "--experiments: 1: at least 2",
    );
    bad(
        &["--spread", "typical", "--band", "50", "10"],
        "--band: 50 10: need 0 < LO < HI",
    );
    bad(&["--spread", "typical", "--shard", "5/4"], "--shard");
    bad(&["--spread", "typical", "--preset", "nope"], "nope");
}
