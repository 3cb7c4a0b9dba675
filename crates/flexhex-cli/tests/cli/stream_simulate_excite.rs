//! Issue 14 section 2 and issue 13 item 3 for `excite` and `simulate`: both stream (peak
//! memory bounded and flat in the record length), their files are byte for byte those of
//! the library's batch functions and writers, and a failed `simulate` leaves no output.
//!
//! Bound: peak RSS under [`RSS_BOUND_KB`] (64 MB) at every length, and 1e6 samples within
//! [`RSS_GROWTH_KB`] (8 MB) of 1e5. Measured (2-core machine under load, release build):
//! `excite` 1e6: 7.6 MB (was 177 MB); `simulate --plant linear` 1e6 rows: 16.6 MB (was
//! 489 MB). The 1e7 cases are ignored (minutes on 2 cores); run once: see
//! `stream_peak_rss_1e7_samples`.

use crate::common::{flexhex, peak_rss_kb, s, tmpdir, write_excitation};
use std::path::{Path, PathBuf};

/// The fixed bound on the peak resident set of `excite` and `simulate` (kB).
const RSS_BOUND_KB: u64 = 64 * 1024;
/// How much more 10x the samples may take (kB): flat up to allocator noise.
const RSS_GROWTH_KB: u64 = 8 * 1024;

fn excite(dir: &Path, n: usize) -> (PathBuf, u64) {
    let p = dir.join(format!("e{n}.csv"));
    let rss = peak_rss_kb(
        dir,
        &["excite", "--samples", &n.to_string(), "--out", s(&p)],
    );
    (p, rss)
}

/// Peak RSS (kB) of `simulate --plant linear` from excitation `e` to `out`, run in `dir`.
fn simulate_rss(dir: &Path, e: &Path, out: &Path) -> u64 {
    peak_rss_kb(
        dir,
        &[
            "simulate",
            "--plant",
            "linear",
            "--excitation",
            s(e),
            "--out",
            s(out),
        ],
    )
}

fn assert_bounded_and_flat(what: &str, small: u64, big: u64) {
    assert!(
        small < RSS_BOUND_KB,
        "{what}: {small} kB at the short length"
    );
    assert!(big < RSS_BOUND_KB, "{what}: {big} kB at the long length");
    assert!(
        big < small + RSS_GROWTH_KB,
        "{what}: grows with length: {small} kB -> {big} kB"
    );
}

#[test]
fn stream_excite_and_simulate_peak_rss_bounded_and_flat_1e5_1e6() {
    let d = tmpdir("stream-rss");
    let (e5, x5) = excite(&d, 100_000);
    let (e6, x6) = excite(&d, 1_000_000);
    assert_bounded_and_flat("excite", x5, x6);
    let sim = |e: &Path, out: &Path| simulate_rss(&d, e, out);
    let (o5, o6) = (d.join("s5.csv"), d.join("s6.csv"));
    let (r5, r6) = (sim(&e5, &o5), sim(&e6, &o6));
    assert_bounded_and_flat("simulate", r5, r6);
    // the whole record came out: comment, header and one line per sample
    let lines = std::fs::read(&o6)
        .unwrap()
        .iter()
        .filter(|&&b| b == b'\n')
        .count();
    assert_eq!(lines, 1_000_000 + 2);
    eprintln!("peak RSS kB: excite 1e5 {x5}, 1e6 {x6}; simulate 1e5 {r5}, 1e6 {r6}");
    let _ = std::fs::remove_dir_all(&d);
}

/// Run once (2-core machine under load, release; `/usr/bin/time -f %M`): excite 1e6 7.6 MB,
/// 1e7 7.5 MB (78 s, 1.27 GB CSV); simulate --plant linear 1e6 rows 16.6 MB, 1e7 rows: CSV
/// 16.6 MB (263 s, 2.9 GB), NPY 16.8 MB (120 s, 1.5 GB). Since simulate streams in one pass
/// and formats with ryu the whole test takes about a minute, so it runs with the others.
#[test]
fn stream_peak_rss_1e7_samples() {
    let d = tmpdir("stream-rss-1e7");
    let (e6, x6) = excite(&d, 1_000_000);
    let (e7, x7) = excite(&d, 10_000_000);
    assert_bounded_and_flat("excite", x6, x7);
    let sim = |e: &Path, out: &Path| simulate_rss(&d, e, out);
    let r6 = sim(&e6, &d.join("s6.csv"));
    let r7 = sim(&e7, &d.join("s7.csv"));
    assert_bounded_and_flat("simulate csv", r6, r7);
    let n7 = sim(&e7, &d.join("s7.npy"));
    assert_bounded_and_flat("simulate npy", r6, n7);
    eprintln!("peak RSS kB: excite 1e6 {x6}, 1e7 {x7}; simulate 1e6 {r6}, 1e7 csv {r7}, npy {n7}");
    let _ = std::fs::remove_dir_all(&d);
}

/// `simulate` and `excite` write exactly what the library's batch functions and writers
/// (`band_limited_noise`, `simulate`, `write_csv`, `write_npy`) give for the same inputs.
#[test]
fn stream_outputs_equal_the_batch_library_bytes() {
    use flexhex::signal::excitation::{NoiseConfig, band_limited_noise};
    use flexhex::sim::{SimulateOptions, simulate};
    let d = tmpdir("stream-bytes");
    let exc = d.join("e.csv");
    let (code, _, err) = flexhex(&[
        "excite",
        "--samples",
        "3000",
        "--seed",
        "4",
        "--out",
        s(&exc),
    ]);
    assert_eq!(code, 0, "{err}");
    let e = band_limited_noise(&NoiseConfig {
        samples: 3000,
        seed: 4,
        ..NoiseConfig::default()
    })
    .unwrap();
    let mut text = String::from("time,fm1,fm2,fm3,fm4,fm5,fm6\n");
    for k in 0..3000 {
        text.push_str(&format!("{}", k as f64 / e.stats.rate_hz));
        for ch in &e.channels {
            text.push_str(&format!(",{}", ch[k]));
        }
        text.push('\n');
    }
    assert!(
        std::fs::read_to_string(&exc).unwrap() == text,
        "excite CSV differs"
    );
    let ex = flexhex_io::dataset::read_excitation(&exc).unwrap();
    let opts = SimulateOptions::new(flexhex::sim::ChainConfig {
        sample_rate_hz: ex.rate_hz,
        ..flexhex::reference::uw_chain()
    });
    let rec = simulate(&flexhex::reference::uw(), &ex.fm, &opts, |_, _, _| {}).unwrap();
    for ext in ["csv", "npy"] {
        let (a, b) = (d.join(format!("a.{ext}")), d.join(format!("b.{ext}")));
        let (code, _, err) = flexhex(&["simulate", "--excitation", s(&exc), "--out", s(&b)]);
        assert_eq!(code, 0, "{err}");
        if ext == "csv" {
            flexhex_io::dataset::write_csv(&a, &rec).unwrap();
        } else {
            flexhex_io::dataset::write_npy(&a, &rec).unwrap();
            let side = flexhex_io::dataset::sidecar_path;
            assert_eq!(
                std::fs::read(side(&a)).unwrap(),
                std::fs::read(side(&b)).unwrap()
            );
        }
        assert!(
            std::fs::read(&a).unwrap() == std::fs::read(&b).unwrap(),
            "{ext} differs"
        );
    }
    let _ = std::fs::remove_dir_all(&d);
}

/// The files of `dir` (sorted names).
fn listing(dir: &Path) -> Vec<String> {
    let mut v: Vec<String> = std::fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    v.sort();
    v
}

/// A failing case: excitation file name, extra flags, cell of row k, stderr needle.
type Case = (
    &'static str,
    Vec<&'static str>,
    fn(usize) -> String,
    &'static str,
);

#[test]
fn stream_simulate_failed_run_leaves_no_output_and_keeps_the_old_set() {
    let d = tmpdir("stream-fail");
    let cases: [Case; 3] = [
        // a bad cell midway: refused by the first pass, before anything is written
        (
            "bad.csv",
            vec![],
            |k| if k == 600 { "abc".into() } else { "0.1".into() },
            "row 601",
        ),
        // the nonlinear plant diverges midway (ideal sensors: no DAC clipping)
        (
            "div.csv",
            vec!["--ideal-sensors"],
            |k| {
                if k >= 500 {
                    "1e300".into()
                } else {
                    "0.1".into()
                }
            },
            "diverged",
        ),
        // the linear plant overflows midway: a non-finite result is refused, not written
        (
            "inf.csv",
            vec!["--ideal-sensors", "--plant", "linear"],
            |k| {
                if k >= 500 {
                    "1.79e308".into()
                } else {
                    "0.1".into()
                }
            },
            "not finite",
        ),
    ];
    for (name, extra, f, needle) in cases {
        let exc = d.join(name);
        write_excitation(&exc, 1000, |k, _| f(k));
        for out in ["o.npy", "o.csv"] {
            let (o, t) = (d.join(out), d.join("truth.csv"));
            let mut args = vec!["simulate", "--excitation", s(&exc), "--out", s(&o)];
            args.extend(["--truth", s(&t)]);
            args.extend(extra.iter().copied());
            let before = listing(&d);
            let (code, _, err) = flexhex(&args);
            assert_eq!(code, 2, "{name} -> {out}: {err}");
            assert!(
                err.contains(needle),
                "{name}: stderr lacks {needle:?}: {err}"
            );
            assert_eq!(listing(&d), before, "{name} -> {out} left files");
        }
    }
    // an old complete set is left untouched by a failed run, replaced by a good one
    let good = d.join("good.csv");
    write_excitation(&good, 1000, |_, _| "0.1".into());
    let o = d.join("set.npy");
    let side = flexhex_io::dataset::sidecar_path(&o);
    std::fs::write(&o, b"old data").unwrap();
    std::fs::write(&side, b"old sidecar").unwrap();
    let exc = d.join("div.csv");
    let (code, _, _) = flexhex(&[
        "simulate",
        "--ideal-sensors",
        "--excitation",
        s(&exc),
        "--out",
        s(&o),
    ]);
    assert_eq!(code, 2);
    assert_eq!(std::fs::read(&o).unwrap(), b"old data");
    assert_eq!(std::fs::read(&side).unwrap(), b"old sidecar");
    let (code, _, err) = flexhex(&["simulate", "--excitation", s(&good), "--out", s(&o)]);
    assert_eq!(code, 0, "{err}");
    assert_eq!(std::fs::read(&o).unwrap().len(), 128 + 1000 * 19 * 8);
    assert!(std::fs::read_to_string(&side).unwrap().contains("\"fm6\""));
    assert!(
        !listing(&d).iter().any(|n| n.contains(".tmp-")),
        "{:?}",
        listing(&d)
    );
    let _ = std::fs::remove_dir_all(&d);
}
