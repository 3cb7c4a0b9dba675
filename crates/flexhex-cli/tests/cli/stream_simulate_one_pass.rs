//! Issue 14 section 3 (`simulate` as a reference simulator, speed through the CLI): `simulate`
//! reads its excitation once, on the rate and row count guessed from the file's lines
//! (`flexhex_io::dataset::excitation_hint`), and falls back to the check-then-stream two
//! passes when the pass finds otherwise or fails. These tests hold the one-pass run to the
//! two-pass results: every spelling of one excitation gives the same bytes, and a file that
//! is bad late gives the first pass's error (not the simulator's), with no output left.

use crate::common;
use common::{flexhex, tmpdir};
use std::path::Path;

fn s(p: &Path) -> &str {
    p.to_str().unwrap()
}

/// Row `k` of a 1200-row excitation at 5 kHz: time and six forces (N).
fn row(k: usize) -> (f64, [f64; 6]) {
    let t = k as f64 / 5000.0;
    (
        t,
        std::array::from_fn(|c| 15.0 * (0.013 * (c + 1) as f64 * k as f64).sin()),
    )
}

/// The excitation in one spelling: `crlf` line ends, a BOM, comments and empty lines
/// between rows, quoted time cells, a `rate_hz` comment, no final line end.
fn spelling(path: &Path, crlf: bool, noise: bool, quoted: bool, rate: bool) {
    let nl = if crlf { "\r\n" } else { "\n" };
    let mut t = String::new();
    if noise {
        t.push('\u{feff}');
        t.push_str(&format!("# made by a test{nl}{nl}"));
    }
    if rate {
        t.push_str(&format!("# rate_hz=5000{nl}"));
    }
    t.push_str(&format!("time,fm1,fm2,fm3,fm4,fm5,fm6{nl}"));
    for k in 0..1200 {
        let (time, f) = row(k);
        if quoted {
            t.push_str(&format!("\"{time}\""));
        } else {
            t.push_str(&format!("{time}"));
        }
        for v in f {
            t.push_str(&format!(",{v}"));
        }
        if k + 1 < 1200 || !noise {
            t.push_str(nl);
        }
        if noise && k % 400 == 7 {
            t.push_str(&format!("# a comment{nl}{nl}"));
        }
    }
    std::fs::write(path, t).unwrap();
}

/// The outputs (data file, sidecar or nothing, truth) and stdout of one run.
fn run(d: &Path, exc: &Path, ext: &str) -> Vec<Vec<u8>> {
    let (o, t) = (d.join(format!("o.{ext}")), d.join("truth.csv"));
    let (code, out, err) = flexhex(&[
        "simulate",
        "--excitation",
        s(exc),
        "--out",
        s(&o),
        "--truth",
        s(&t),
        "--columns",
        "fb,dl,pose",
    ]);
    assert_eq!(code, 0, "{}: {err}", exc.display());
    let side = flexhex_io::dataset::sidecar_path(&o);
    let files = vec![
        std::fs::read(&o).unwrap(),
        std::fs::read(&side).unwrap_or_default(),
        std::fs::read(&t).unwrap(),
        out.replace(s(&o), "OUT").into_bytes(),
    ];
    for p in [o, side, t] {
        let _ = std::fs::remove_file(p);
    }
    files
}

#[test]
fn stream_simulate_one_pass_every_spelling_of_an_excitation_gives_the_same_bytes() {
    let d = tmpdir("one-pass-spellings");
    let plain = d.join("plain.csv");
    spelling(&plain, false, false, false, false);
    for ext in ["csv", "npy"] {
        let want = run(&d, &plain, ext);
        assert!(
            want.first().is_some_and(|f| f.len() > 1200 * 8),
            "{ext}: short output"
        );
        for (i, (crlf, noise, quoted, rate)) in [
            (true, false, false, false),
            (false, true, false, false),
            (true, true, true, false),
            (false, false, false, true),
            (true, true, true, true),
        ]
        .into_iter()
        .enumerate()
        {
            let p = d.join(format!("v{i}.csv"));
            spelling(&p, crlf, noise, quoted, rate);
            let got = run(&d, &p, ext);
            for (j, (a, b)) in want.iter().zip(&got).enumerate() {
                assert!(a == b, "{ext}, spelling {i}: output {j} differs");
            }
        }
    }
    // no time column: the rate is the comment's
    let mut t = String::from("# rate_hz=5000\nfm1,fm2,fm3,fm4,fm5,fm6\n");
    for k in 0..1200 {
        let f = row(k).1.map(|v| v.to_string());
        t.push_str(&f.join(","));
        t.push('\n');
    }
    let p = d.join("no_time.csv");
    std::fs::write(&p, t).unwrap();
    for ext in ["csv", "npy"] {
        let got = run(&d, &p, ext);
        let stdout = String::from_utf8_lossy(got.last().unwrap()).into_owned();
        assert!(stdout.starts_with("1200 samples at 5000 Hz"), "{stdout}");
    }
    let _ = std::fs::remove_dir_all(&d);
}

/// A late failure: file name, cell of row k, time of row k (s), stderr needle.
type LateCase = (
    &'static str,
    fn(usize) -> String,
    fn(usize) -> f64,
    &'static str,
);

#[test]
fn stream_simulate_one_pass_a_file_bad_late_gives_the_first_pass_error_and_no_output() {
    let d = tmpdir("one-pass-late");
    // (name, cell of (row, channel), extra time edit, stderr needle); the forces from row
    // 500 on make the plant diverge, so the streaming pass fails there first
    let cases: [LateCase; 3] = [
        (
            "bad_cell.csv",
            |k| match k {
                900 => "abc".into(),
                k if k >= 500 => "1e300".into(),
                _ => "0.1".into(),
            },
            |k| k as f64 / 5000.0,
            "row 901",
        ),
        (
            "time_back.csv",
            |k| {
                if k >= 500 {
                    "1e300".into()
                } else {
                    "0.1".into()
                }
            },
            |k| if k == 800 { 0.0 } else { k as f64 / 5000.0 },
            "does not increase",
        ),
        (
            "rate_off.csv",
            |_| "0.1".into(),
            |k| k as f64 / 4000.0,
            "disagrees",
        ),
    ];
    for (name, cell, time, needle) in cases {
        let exc = d.join(name);
        let mut t = String::from("# rate_hz=5000\ntime,fm1,fm2,fm3,fm4,fm5,fm6\n");
        for k in 0..1000 {
            let v = cell(k);
            t.push_str(&format!("{},{v},{v},{v},{v},{v},{v}\n", time(k)));
        }
        std::fs::write(&exc, t).unwrap();
        for out in ["o.csv", "o.npy"] {
            let o = d.join(out);
            let before: Vec<_> = std::fs::read_dir(&d)
                .unwrap()
                .map(|e| e.unwrap().file_name())
                .collect();
            let (code, _, err) = flexhex(&[
                "simulate",
                "--ideal-sensors",
                "--excitation",
                s(&exc),
                "--out",
                s(&o),
            ]);
            assert_eq!(code, 2, "{name} -> {out}: {err}");
            assert!(
                err.contains(needle),
                "{name}: stderr lacks {needle:?}: {err}"
            );
            assert!(!err.contains("diverged"), "{name}: {err}");
            let after: Vec<_> = std::fs::read_dir(&d)
                .unwrap()
                .map(|e| e.unwrap().file_name())
                .collect();
            assert_eq!(
                after.len(),
                before.len(),
                "{name} -> {out} left files: {after:?}"
            );
        }
    }
    let _ = std::fs::remove_dir_all(&d);
}
