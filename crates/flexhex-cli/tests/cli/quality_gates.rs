//! Issue 12, data-quality gates on measured data (`flexhex identify`, `frf`, `calibrate
//! --data`): a clipped accelerometer is refused with exit 2 naming the channel (and allowed
//! with `--allow-clipping`), a dead channel is refused, a low-coherence record gives
//! warnings and marks separations unreliable, saturation is "unknown", and a 2 s record at
//! 5 kHz runs with the default (adaptive) Welch segment length.

use crate::common;
use common::{flexhex, simulated_record};
use serde_json::Value;
use std::path::{Path, PathBuf};

/// A simulated `uw` record (linear plant) of `samples` samples at 5 kHz, as CSV.
fn record(dir: &Path, samples: usize) -> PathBuf {
    simulated_record(dir, "uw", samples, 5).0
}

/// Rewrite column `name` of a CSV through `f(row index, value)`.
fn edit_column(src: &Path, dst: &Path, name: &str, f: impl Fn(usize, f64) -> f64) {
    let text = std::fs::read_to_string(src).unwrap();
    let mut out = String::new();
    for l in text.lines().take_while(|l| l.starts_with('#')) {
        out.push_str(l);
        out.push('\n');
    }
    let mut lines = text.lines().skip_while(|l| l.starts_with('#'));
    let header = lines.next().unwrap();
    let col = header.split(',').position(|h| h.trim() == name).unwrap();
    out.push_str(header);
    out.push('\n');
    for (k, l) in lines.enumerate() {
        let mut cells: Vec<String> = l.split(',').map(str::to_string).collect();
        let v: f64 = cells[col].trim().parse().unwrap();
        cells[col] = format!("{:?}", f(k, v));
        out.push_str(&cells.join(","));
        out.push('\n');
    }
    std::fs::write(dst, out).unwrap();
}

fn max_abs(src: &Path, name: &str) -> f64 {
    let text = std::fs::read_to_string(src).unwrap();
    let mut lines = text.lines().skip_while(|l| l.starts_with('#'));
    let col = lines
        .next()
        .unwrap()
        .split(',')
        .position(|h| h.trim() == name)
        .unwrap();
    lines
        .map(|l| {
            l.split(',')
                .nth(col)
                .unwrap()
                .trim()
                .parse::<f64>()
                .unwrap()
                .abs()
        })
        .fold(0.0, f64::max)
}

#[test]
fn issue12_clipped_accelerometer_is_refused_naming_the_channel() {
    let d = tempfile::tempdir().unwrap();
    let data = record(d.path(), 32_768);
    let clipped = d.path().join("clipped.csv");
    // 30 % of full scale: most samples of acc3 pinned at +-limit.
    let lim = 0.3 * max_abs(&data, "acc3") / 4.0;
    edit_column(&data, &clipped, "acc3", |_, v| v.clamp(-lim, lim));
    let c_str = clipped.display().to_string();
    let (c, _, e) = flexhex(&["identify", "--data", &c_str]);
    assert_eq!(c, 2, "{e}");
    assert!(e.contains("acc3") && e.contains("clipped"), "{e}");
    let out = d.path().join("rep");
    let (c, _, e) = flexhex(&[
        "calibrate",
        "--data",
        &c_str,
        "--out",
        &out.display().to_string(),
    ]);
    assert_eq!(c, 2, "{e}");
    assert!(e.contains("acc3") && e.contains('%'), "{e}");
    assert!(!out.exists(), "no partial report");
    let (c, _, e) = flexhex(&[
        "frf",
        "--data",
        &c_str,
        "--out",
        &d.path().join("f.json").display().to_string(),
    ]);
    assert_eq!(c, 2, "{e}");
    assert!(e.contains("acc3"), "{e}");
    // Allowed on request, with a warning in the JSON.
    let (c, out, e) = flexhex(&["identify", "--data", &c_str, "--allow-clipping", "--json"]);
    assert_eq!(c, 0, "{e}");
    let v: Value = serde_json::from_str(&out).unwrap();
    assert_eq!(v["saturation_count"], "unknown");
    assert!(
        v["warnings"]
            .as_array()
            .unwrap()
            .iter()
            .any(|w| w.as_str().unwrap().contains("acc3")),
        "{v}"
    );
    // The unclipped record passes with no clipping warning.
    let (c, out, e) = flexhex(&["identify", "--data", &data.display().to_string(), "--json"]);
    assert_eq!(c, 0, "{e}");
    let v: Value = serde_json::from_str(&out).unwrap();
    assert!(
        v["data_quality"]
            .as_array()
            .unwrap()
            .iter()
            .all(|q| q["clip_fraction"].as_f64().unwrap() < 1e-3),
        "{v}"
    );
}

#[test]
fn issue12_dead_channel_is_refused() {
    let d = tempfile::tempdir().unwrap();
    let data = record(d.path(), 16_384);
    let dead = d.path().join("dead.csv");
    edit_column(&data, &dead, "fb4", |_, _| 0.0);
    let (c, _, e) = flexhex(&["identify", "--data", &dead.display().to_string()]);
    assert_eq!(c, 2, "{e}");
    assert!(e.contains("fb4") && e.contains("dead"), "{e}");
}

#[test]
fn issue12_low_coherence_is_a_warning_and_marks_separation_unreliable() {
    let d = tempfile::tempdir().unwrap();
    let data = record(d.path(), 32_768);
    // Base forces drowned in a deterministic pseudo-random noise 30x their size.
    let mut noisy = data.clone();
    for i in 1..=6 {
        let name = format!("fb{i}");
        let a = 30.0 * max_abs(&noisy, &name);
        let dst = d.path().join(format!("noisy{i}.csv"));
        edit_column(&noisy, &dst, &name, |k, v| {
            let mut x = (k as u64 + 1)
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407 * i as u64);
            x ^= x >> 33;
            v + a * ((x % 2001) as f64 / 1000.0 - 1.0)
        });
        noisy = dst;
    }
    let out = d.path().join("rep");
    let (c, stdout, e) = flexhex(&[
        "calibrate",
        "--data",
        &noisy.display().to_string(),
        "--out",
        &out.display().to_string(),
        "--json",
    ]);
    assert_eq!(c, 0, "{e}");
    let s: Value = serde_json::from_str(&stdout).unwrap();
    assert_eq!(s["saturation_count"], "unknown");
    let w = s["warnings"].as_array().unwrap();
    assert!(
        w.iter().any(|w| w.as_str().unwrap().contains("unreliable")),
        "{s}"
    );
    let rel = &s["separation_reliable_by_channel"]["identified_similarity"];
    assert!(rel.as_array().unwrap().iter().any(|r| r == false), "{s}");
    assert!(
        std::fs::read_to_string(out.join("report.html"))
            .unwrap()
            .contains("unreliable")
    );
}

#[test]
fn issue12_two_second_record_at_5khz_runs_with_the_default_nperseg() {
    let d = tempfile::tempdir().unwrap();
    let data = record(d.path(), 10_001);
    let out = d.path().join("rep");
    let (c, stdout, e) = flexhex(&[
        "calibrate",
        "--data",
        &data.display().to_string(),
        "--out",
        &out.display().to_string(),
        "--json",
    ]);
    assert_eq!(c, 0, "{e}");
    let s: Value = serde_json::from_str(&stdout).unwrap();
    let n = s["welch_nperseg"].as_u64().unwrap();
    assert!(
        n <= 1024 && s["welch_averages"].as_u64().unwrap() >= 15,
        "{s}"
    );
    // Asking for one segment says the record is too short, not "linearly dependent".
    let (c, _, e) = flexhex(&[
        "calibrate",
        "--data",
        &data.display().to_string(),
        "--nperseg",
        "8192",
        "--out",
        &d.path().join("r2").display().to_string(),
    ]);
    assert_eq!(c, 2, "{e}");
    assert!(e.contains("too short"), "{e}");
}
