//! `flexhex simulate` as a reference simulator: `--no-gravity --ideal-sensors --columns ...`
//! on `uw` against the independent rigid-body computation of
//! `tests/data/sim_reference/make.py` (through the CLI, CSV in and out), the new flags'
//! defaults and their input errors.

use crate::common::{flexhex, s, tmpdir, write_excitation};
use std::collections::HashMap;
use std::path::Path;

const DIR: &str = concat!(
    env!("CARGO_MANIFEST_DIR"),
    "/../../tests/data/sim_reference"
);

/// `flexhex simulate --preset uw --excitation EXC --out OUT extra...`.
fn simulate_uw(exc: &Path, out: &Path, extra: &[&str]) -> (i32, String, String) {
    let mut args = vec!["simulate", "--preset", "uw", "--excitation", s(exc)];
    args.extend(["--out", s(out)]);
    args.extend_from_slice(extra);
    flexhex(&args)
}

/// A dataset CSV as columns by name, and its `# rate_hz=` comment.
fn read_table(path: &std::path::Path) -> (f64, HashMap<String, Vec<f64>>) {
    let text = std::fs::read_to_string(path).unwrap();
    let mut lines = text.lines();
    let rate: f64 = lines
        .next()
        .unwrap()
        .strip_prefix("# rate_hz=")
        .unwrap()
        .parse()
        .unwrap();
    let names: Vec<String> = lines.next().unwrap().split(',').map(String::from).collect();
    let mut cols: Vec<Vec<f64>> = vec![Vec::new(); names.len()];
    for l in lines {
        for (c, v) in l.split(',').enumerate() {
            cols[c].push(v.parse().unwrap());
        }
    }
    (rate, names.into_iter().zip(cols).collect())
}

#[test]
fn simulate_no_gravity_ideal_sensors_csv_matches_independent_rigid_body_to_1e_8() {
    let d = tmpdir("simref-cli");
    let out = d.join("ref.csv");
    let (code, _, err) = simulate_uw(
        Path::new(&format!("{DIR}/excitation.csv")),
        &out,
        &[
            "--no-gravity",
            "--ideal-sensors",
            "--columns",
            "fm,fb,acc,dl,ld,pose,twist,acc_home",
        ],
    );
    assert_eq!(code, 0, "{err}");
    let (rate, t) = read_table(&out);
    assert_eq!(rate, 5000.0);
    let reference: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(format!("{DIR}/reference.json")).unwrap())
            .unwrap();
    let idx: Vec<usize> = reference["index"]
        .as_array()
        .unwrap()
        .iter()
        .map(|v| v.as_u64().unwrap() as usize)
        .collect();
    assert_eq!(
        t["time"].len(),
        reference["samples"].as_u64().unwrap() as usize
    );
    let mut worst = 0.0f64;
    for (group, names) in reference["columns"].as_object().unwrap() {
        let names: Vec<&str> = names
            .as_array()
            .unwrap()
            .iter()
            .map(|n| n.as_str().unwrap())
            .collect();
        let sig = reference["signals"][group].as_array().unwrap();
        // qw is compared on its own (it stays near 1); every other group against its peak
        let mut sets: Vec<Vec<usize>> = vec![(0..names.len()).collect()];
        if group == "pose" {
            sets = vec![vec![0, 1, 2], vec![4, 5, 6]];
        }
        for set in sets {
            let (mut e, mut peak) = (0.0f64, 0.0f64);
            for (row, &k) in idx.iter().enumerate() {
                for &c in &set {
                    let r = sig[row][c].as_f64().unwrap();
                    e = e.max((t[names[c]][k] - r).abs());
                    peak = peak.max(r.abs());
                }
            }
            println!("{group} {set:?}: max error / peak {:.2e}", e / peak);
            worst = worst.max(e / peak);
        }
    }
    assert!(worst < 1e-8, "worst relative error {worst:e}");
}

#[test]
fn simulate_initial_pose_and_twist_appear_in_the_first_row() {
    let d = tmpdir("simref-init");
    let exc = d.join("exc.csv");
    write_excitation(&exc, 3, |_, _| "0".into());
    let out = d.join("o.csv");
    let (code, _, err) = simulate_uw(
        &exc,
        &out,
        &[
            "--gravity=0,0,0",
            "--ideal-sensors",
            "--substeps",
            "8",
            "--initial-pose=1e-4,-2e-4,3e-4,0,0,2e-3",
            "--initial-twist=0,0,1e-3,0,0,0",
            "--columns",
            "pose,twist,dl",
        ],
    );
    assert_eq!(code, 0, "{err}");
    let (_, t) = read_table(&out);
    let close = |a: f64, b: f64| (a - b).abs() < 1e-15;
    assert!(close(t["x"][0], 1e-4) && close(t["y"][0], -2e-4) && close(t["z"][0], 3e-4));
    // a rotation of 2e-3 rad about z: q = (cos 1e-3, 0, 0, sin 1e-3)
    assert!(close(t["qw"][0], 1e-3f64.cos()) && close(t["qz"][0], 1e-3f64.sin()));
    assert!(close(t["qx"][0], 0.0) && close(t["qy"][0], 0.0));
    assert!(close(t["vz"][0], 1e-3) && close(t["wx"][0], 0.0));
    // the payload moves on upwards, slower than vz (spring and damper pull it back to home)
    let dz = t["z"][1] - t["z"][0];
    assert!(dz > 0.0 && dz < 1e-3 * 2e-4, "{dz:e}");
    // the struts are stretched at t = 0
    assert!(t["dl1"][0].abs() > 1e-5);
    assert!(!t.contains_key("fb1"));
}

#[test]
fn simulate_new_flags_reject_bad_values_with_exit_2_and_no_output() {
    let d = tmpdir("simref-bad");
    let exc = d.join("exc.csv");
    write_excitation(&exc, 2, |_, _| "0".into());
    let out = d.join("o.csv");
    let cases: [(&[&str], &str); 7] = [
        (&["--gravity=0,0"], "--gravity"),
        (&["--columns", "fb,bogus"], "bogus"),
        (&["--columns", "fb,fb"], "twice"),
        (&["--substeps", "0"], "substeps"),
        (&["--initial-pose=0,0,0,0,0"], "--initial-pose"),
        (&["--plant", "linear", "--substeps", "2"], "substeps"),
        (
            &["--plant", "linear", "--initial-twist=0,0,1,0,0,0"],
            "initial_chi_rate",
        ),
    ];
    for (extra, needle) in cases {
        let (code, _, err) = simulate_uw(&exc, &out, extra);
        assert_eq!(code, 2, "{extra:?}: {err}");
        assert!(err.contains(needle), "{extra:?}: {err}");
        assert!(!out.exists(), "{extra:?} left {}", out.display());
    }
    // --gravity and --no-gravity together is a usage error
    let (code, _, _) = simulate_uw(&exc, &out, &["--no-gravity", "--gravity=0,0,-1"]);
    assert_eq!(code, 2);
}

#[test]
fn simulate_default_columns_equal_explicit_fb_acc_fm() {
    let d = tmpdir("simref-default");
    let exc = d.join("exc.csv");
    write_excitation(&exc, 50, |k, i| match i {
        0 => format!("{}", (k as f64 * 0.3).sin()),
        5 => "-1".into(),
        _ => "0".into(),
    });
    let run = |name: &str, extra: &[&str]| {
        let out = d.join(name);
        let (code, _, err) = simulate_uw(&exc, &out, extra);
        assert_eq!(code, 0, "{err}");
        std::fs::read(out).unwrap()
    };
    let a = run("a.csv", &[]);
    let b = run("b.csv", &["--columns", "fb,acc,fm"]);
    let c = run(
        "c.csv",
        &[
            "--columns",
            "fb, acc ,fm",
            "--gravity=0,0,-9.80665",
            "--substeps",
            "4",
        ],
    );
    assert_eq!(a, b);
    assert_eq!(a, c);
    // ideal sensors differ from the quantized, noisy default
    let e = run("e.csv", &["--ideal-sensors"]);
    assert_ne!(a, e);
}
