//! Issue 13, remaining defects: each case exits 0 with a finite result or exits 2 naming the
//! right input, within 20 s, and leaves no output behind.

use crate::common;
use common::{excite_and_simulate, flexhex, refused_within_20s as refused, tmpdir};
use std::process::{Command, Stdio};
use std::time::{Duration, Instant};

/// The uw preset as TOML with one line replaced.
fn uw_with(dir: &std::path::Path, name: &str, from: &str, to: &str) -> String {
    let base = dir.join("uw.toml");
    if !base.exists() {
        let (code, _, err) = flexhex(&["model", "--save-config", base.to_str().unwrap()]);
        assert_eq!(code, 0, "{err}");
    }
    let text = std::fs::read_to_string(&base).unwrap();
    assert!(text.contains(from), "uw.toml lacks {from}");
    let p = dir.join(name);
    std::fs::write(&p, text.replacen(from, to, 1)).unwrap();
    p.to_str().unwrap().to_string()
}

#[test]
fn hardening_decouple_svd_at_1e154_hz_is_refused_not_hung() {
    refused(
        &[
            "decouple",
            "--method",
            "svd",
            "--svd-freq",
            "1e154",
            "--json",
        ],
        &["not finite", "1e154"],
        &[],
    );
    // a high but representable frequency still decouples, with finite numbers
    let t0 = Instant::now();
    let (code, out, err) = flexhex(&[
        "decouple",
        "--method",
        "svd",
        "--svd-freq",
        "1e100",
        "--json",
    ]);
    assert!(t0.elapsed() < Duration::from_secs(20));
    assert!(code == 0 || code == 2, "{err}");
    if code == 0 {
        // every number of the transforms is finite (`about_p` is null when --about is absent)
        let v: serde_json::Value = serde_json::from_str(&out).unwrap();
        for key in ["input_transform", "output_transform"] {
            let rows = v[key].as_array().unwrap();
            assert!(
                rows.iter()
                    .flat_map(|r| r.as_array().unwrap())
                    .all(|x| x.as_f64().is_some_and(f64::is_finite)),
                "{key}: {out}"
            );
        }
    }
}

#[test]
fn hardening_model_about_1e160_is_refused_naming_about() {
    let err = refused(
        &["model", "--about", "1e160,0,0", "--json"],
        &["--about 1e160,0,0", "not finite"],
        &[],
    );
    assert!(!err.contains("null"));
}

#[test]
fn hardening_config_out_of_range_names_the_key_in_short_form() {
    let d = tmpdir("hard-defects-config");
    // strut mass 1e300: was NaN separations from decouple
    let m = uw_with(
        &d,
        "m.toml",
        "moving_mass = [0.4706",
        "moving_mass = [1e300",
    );
    refused(
        &[
            "decouple",
            "--method",
            "congruence",
            "--config",
            &m,
            "--json",
        ],
        &["struts.moving_mass[0] = 1e300", "out of range"],
        &["000000000000"],
    );
    // stiffness 1e308: blamed --about, which was not given
    let k = uw_with(&d, "k.toml", "stiffness = [100000.0", "stiffness = [1e308");
    refused(
        &["model", "--config", &k, "--json"],
        &["struts.stiffness[0] = 1e308"],
        &["--about", "000000000000"],
    );
    // a payload joint at 1e300: blamed the base joints
    let pj = uw_with(
        &d,
        "pj.toml",
        "[payload]\njoints = [\n  [0.16591210524451394",
        "[payload]\njoints = [\n  [1e300",
    );
    refused(
        &["model", "--config", &pj],
        &["payload.joints[0][0] = 1e300"],
        &["base joints", "000000000000"],
    );
    // a negative value far out of range is printed in short form
    let neg = uw_with(&d, "n.toml", "mass = 12.031", "mass = -1e300");
    refused(
        &["model", "--config", &neg],
        &["payload.mass = -1e300"],
        &["000000000000"],
    );
}

#[test]
fn hardening_time_step_5e_324_is_refused_naming_the_time_column() {
    let d = tmpdir("hard-defects-dt");
    let mut text = String::from("time,fb1,fb2,fb3,fb4,fb5,fb6,acc1,acc2,acc3,acc4,acc5,acc6\n");
    for k in 0..64 {
        let t = k as f64 * 5e-324;
        let vals: Vec<String> = (0..12)
            .map(|i| ((k * 7 + i * 3) % 11).to_string())
            .collect();
        text.push_str(&format!("{t:e},{}\n", vals.join(",")));
    }
    let data = d.join("tiny.csv");
    std::fs::write(&data, text).unwrap();
    let out = d.join("frf.json");
    refused(
        &[
            "frf",
            "--data",
            data.to_str().unwrap(),
            "--out",
            out.to_str().unwrap(),
        ],
        &["time column", "sample rate"],
        &["inf Hz"],
    );
    assert!(!out.exists());
}

#[test]
fn hardening_frf_plot_png_is_refused_naming_the_flag() {
    let d = tmpdir("hard-defects-png");
    let out = d.join("frf.json");
    let png = d.join("p.png");
    refused(
        &[
            "frf",
            "--data",
            "no-such-data.csv",
            "--out",
            out.to_str().unwrap(),
            "--plot",
            png.to_str().unwrap(),
        ],
        &["--plot", ".svg"],
        &[],
    );
    assert!(!out.exists() && !png.exists());
}

#[test]
fn hardening_out_into_missing_directories_says_so() {
    let d = tmpdir("hard-defects-outdir");
    let f = d.join("no/such/dir/model.json");
    let (code, _, err) = flexhex(&["model", "--out", f.to_str().unwrap()]);
    assert_eq!(code, 0, "{err}");
    assert!(f.exists());
    assert!(
        err.contains("created directory") && err.contains("no/such/dir"),
        "{err}"
    );
    // an existing directory: no note
    let (code, _, err) = flexhex(&["model", "--out", f.to_str().unwrap()]);
    assert_eq!(code, 0, "{err}");
    assert!(!err.contains("created directory"), "{err}");
}

/// Run with a closed standard error (the read end of its pipe dropped): the exit status.
fn status_with_broken_stderr(args: &[&str]) -> i32 {
    let mut child = Command::new(env!("CARGO_BIN_EXE_flexhex"))
        .args(args)
        .stdout(Stdio::null())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    drop(child.stderr.take());
    child.wait().unwrap().code().unwrap_or(-1)
}

#[test]
fn hardening_broken_stderr_keeps_the_exit_status() {
    assert_eq!(
        status_with_broken_stderr(&["model", "--config", "no-such-file.toml"]),
        2
    );
    assert_eq!(status_with_broken_stderr(&["mvs", "modes"]), 0);
}

#[test]
fn hardening_frf_1e308_decoupler_blames_the_decoupler_not_the_data() {
    // issue 13: "--data data.csv: output 0 sample 176 is -inf" for a finite record
    let d = tmpdir("hard-defects-dec");
    let (data, _) = excite_and_simulate(&d, &["--samples", "4096"], &[]);
    let diag: Vec<Vec<f64>> = (0..6)
        .map(|i| (0..6).map(|j| if i == j { 1e308 } else { 0.0 }).collect())
        .collect();
    let dec = d.join("dec.json");
    std::fs::write(
        &dec,
        serde_json::json!({"input_transform": diag, "output_transform": diag}).to_string(),
    )
    .unwrap();
    let out = d.join("f.json");
    refused(
        &[
            "frf",
            "--data",
            data.to_str().unwrap(),
            "--decoupler",
            dec.to_str().unwrap(),
            "--out",
            out.to_str().unwrap(),
        ],
        &["--decoupler", "dec.json", "overflow"],
        &["--data"],
    );
    assert!(!out.exists());
    std::fs::remove_dir_all(&d).unwrap();
}

#[test]
fn hardening_identify_1e307_data_is_a_gram_overflow_not_a_rank_loss() {
    // issue 13: "A is rank deficient (numerical rank 0 of 6)" for finite data of 1e307
    let d = tmpdir("hard-defects-gram");
    let (data, _) = excite_and_simulate(&d, &["--samples", "2048"], &[]);
    let text = std::fs::read_to_string(&data).unwrap();
    let big: Vec<String> = text
        .lines()
        .map(|l| {
            if l.starts_with('#') || l.starts_with("time") {
                l.to_string()
            } else {
                l.split(',')
                    .enumerate()
                    .map(|(k, c)| {
                        if k == 0 {
                            c.to_string()
                        } else {
                            format!("{:e}", c.parse::<f64>().unwrap() * 1e307)
                        }
                    })
                    .collect::<Vec<_>>()
                    .join(",")
            }
        })
        .collect();
    let p = d.join("big.csv");
    std::fs::write(&p, big.join("\n") + "\n").unwrap();
    refused(
        &["identify", "--data", p.to_str().unwrap(), "--json"],
        &["overflows", "rescale"],
        &["rank deficient"],
    );
    std::fs::remove_dir_all(&d).unwrap();
}
