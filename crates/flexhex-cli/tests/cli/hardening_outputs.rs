//! Issue 13, all-or-nothing outputs: calibrate's report directory is swapped in whole (a
//! `kill -9` during its write phase never leaves a mixed set), stale temporaries of dead
//! processes are cleaned, an output naming an input is refused.

use crate::common;
use common::{flexhex, tmpdir};
use std::collections::BTreeMap;
use std::path::Path;
use std::process::{Command, Stdio};
use std::time::{Duration, Instant};

/// Every file of a directory: name -> bytes.
fn files(d: &Path) -> BTreeMap<String, Vec<u8>> {
    std::fs::read_dir(d)
        .unwrap()
        .map(|e| {
            let e = e.unwrap();
            (
                e.file_name().to_string_lossy().into_owned(),
                std::fs::read(e.path()).unwrap(),
            )
        })
        .collect()
}

fn calibrate_args<'a>(out: &'a str, seed: &'a str) -> Vec<&'a str> {
    vec![
        "calibrate",
        "--samples",
        "2048",
        "--nperseg",
        "256",
        "--seed",
        seed,
        "--out",
        out,
        "--json",
    ]
}

#[test]
fn hardening_killed_calibrate_never_leaves_a_mixed_report() {
    let d = tmpdir("hard-kill");
    let rep = d.join("rep");
    let r = rep.to_str().unwrap();
    let (code, _, err) = flexhex(&calibrate_args(r, "1"));
    assert_eq!(code, 0, "{err}");
    let old = files(&rep);
    assert!(old.contains_key("summary.json") && old.contains_key("report.html"));
    let mut caught = false;
    for seed in ["2", "3", "4"] {
        let mut child = Command::new(env!("CARGO_BIN_EXE_flexhex"))
            .args(calibrate_args(r, seed))
            .stdout(Stdio::null())
            .stderr(Stdio::null())
            .spawn()
            .unwrap();
        let tmp = d.join(format!("rep.tmp-{}", child.id()));
        let t0 = Instant::now();
        // poll for the write phase (the temporary sibling) and kill -9 inside it
        let killed = loop {
            if tmp.exists() {
                child.kill().unwrap();
                break true;
            }
            if child.try_wait().unwrap().is_some() || t0.elapsed() > Duration::from_secs(300) {
                break false;
            }
            std::thread::sleep(Duration::from_micros(200));
        };
        let _ = child.wait();
        caught |= killed;
        // the directory is the complete old set, or absent, or a complete new set
        if rep.exists() {
            let now = files(&rep);
            let names_now: Vec<_> = now.keys().collect();
            let names_old: Vec<_> = old.keys().collect();
            assert_eq!(names_now, names_old, "file set changed (seed {seed})");
            let same: Vec<bool> = now.iter().map(|(k, v)| old[k] == *v).collect();
            assert!(
                same.iter().all(|&s| s) || same.iter().all(|&s| !s),
                "mixed report after kill (seed {seed}): {:?}",
                now.keys().zip(&same).collect::<Vec<_>>()
            );
        }
        if killed {
            break;
        }
    }
    // the next run cleans the dead run's temporaries and writes a complete set
    let (code, _, err) = flexhex(&calibrate_args(r, "5"));
    assert_eq!(code, 0, "{err}");
    let left: Vec<String> = std::fs::read_dir(&d)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .filter(|n| n != "rep")
        .collect();
    assert!(left.is_empty(), "stale temporaries left: {left:?}");
    assert_eq!(
        files(&rep).keys().collect::<Vec<_>>(),
        old.keys().collect::<Vec<_>>()
    );
    if !caught {
        eprintln!(
            "note: the write phase finished before it could be killed (the set stayed whole)"
        );
    }
}

#[test]
fn hardening_calibrate_refuses_to_replace_a_directory_with_foreign_files() {
    let d = tmpdir("hard-foreign");
    let keep = d.join("data.csv");
    std::fs::write(&keep, "precious\n").unwrap();
    let (code, _, err) = flexhex(&calibrate_args(d.to_str().unwrap(), "1"));
    assert_eq!(code, 2, "{err}");
    assert!(err.contains("data.csv"), "{err}");
    assert_eq!(std::fs::read_to_string(&keep).unwrap(), "precious\n");
}

#[test]
fn hardening_stale_temporaries_of_dead_processes_are_cleaned() {
    let d = tmpdir("hard-stale");
    let out = d.join("model.json");
    // pid 999999999 is above Linux's pid_max (2^22): never alive; our own pid is alive
    let dead = d.join("model.json.tmp-999999999");
    let live = d.join(format!("model.json.tmp-{}", std::process::id()));
    std::fs::write(&dead, "half").unwrap();
    std::fs::write(&live, "busy").unwrap();
    let (code, _, err) = flexhex(&["model", "--out", out.to_str().unwrap()]);
    assert_eq!(code, 0, "{err}");
    assert!(out.exists());
    if cfg!(target_os = "linux") {
        assert!(!dead.exists(), "stale temporary kept");
    }
    assert!(live.exists(), "a live process's temporary was removed");
}

#[test]
fn hardening_output_equal_to_input_is_refused_naming_both_flags() {
    let d = tmpdir("hard-same");
    let data = d.join("x.csv");
    let text =
        "fb1,fb2,fb3,fb4,fb5,fb6,acc1,acc2,acc3,acc4,acc5,acc6\n1,2,3,4,5,6,7,8,9,10,11,12\n";
    std::fs::write(&data, text).unwrap();
    let x = data.to_str().unwrap();
    let dotted = format!("{}/./x.csv", d.display());
    for args in [
        vec!["identify", "--data", x, "--out", x],
        vec!["identify", "--data", x, "--out", &dotted],
        vec!["psd", "--data", x, "--out", x],
        vec!["frf", "--data", x, "--out", "o.json", "--csv", x],
    ] {
        let (code, _, err) = flexhex(&args);
        assert_eq!(code, 2, "{args:?}: {err}");
        assert!(
            err.contains("--data") && err.contains("same file"),
            "{args:?}: {err}"
        );
        assert_eq!(std::fs::read_to_string(&data).unwrap(), text, "{args:?}");
    }
    let (code, _, err) = flexhex(&["frf", "--data", x, "--out", "o.json", "--csv", x]);
    assert!(code == 2 && err.contains("--csv"), "{err}");
    assert!(!Path::new("o.json").exists());
}
