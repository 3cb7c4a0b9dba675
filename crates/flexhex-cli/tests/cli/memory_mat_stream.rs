//! Peak memory of `identify`, `frf` and `calibrate --data` on a MAT-file does not grow with
//! the record length: the MAT reader indexes the file's structure and then streams each
//! channel in blocks (`flexhex_io::mat::select::open`), so 1e6-row and 1e7-row files stay
//! within [`BOUND_KB`], uncompressed (`-v6`) and compressed (`-v7`), and the streamed
//! result equals the CSV of the same values.
//!
//! Peak RSS is the child's maximum resident set size (`common::peak_rss_kb`: GNU
//! `/usr/bin/time -f %M`, else `VmHWM` from `/proc`). Measured on the loaded 2-core machine
//! (the 1e7-row case is ignored in CI: a 1.44 GB file, 104 s for the test):
//!
//! | rows | file | `identify` | `frf` | `calibrate --data` |
//! | --- | --- | --- | --- | --- |
//! | 1e6 | v6, 144 MB | 16.6-16.8 MB | 25.7-26.0 MB | 52.8-53.4 MB |
//! | 1e6 | v7 (zlib level 1) | 17.2 MB | 25.9 MB | 53.5 MB |
//! | 1e7 | v6, 1.44 GB | 16.9 MB | 25.9 MB | 51.7 MB |
//!
//! Before (the whole file read and every variable decoded: main at 0ff87e1), `identify`
//! on 1e6-row files of the same layout: 287 MB (v6) and 290 MB (v7). (The v7 file's
//! numeric data passes through an unlinked temporary: disk, not resident memory.)

use crate::common::{BIN, UW_MP, peak_rss_kb};
use std::io::{Seek, SeekFrom, Write};
use std::path::Path;
use std::process::Command;

/// Peak RSS bound of every command at any record length (kB): 64 MB.
const BOUND_KB: u64 = 64 * 1024;

/// A uniform value in [-0.5, 0.5) for stream `c`, row `k` (splitmix64: any row of any
/// channel without state, so the file is written one variable at a time).
fn u(c: u64, k: u64) -> f64 {
    let mut z = (c << 40 ^ k).wrapping_add(0x9E37_79B9_7F4A_7C15);
    z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
    z ^= z >> 31;
    (z >> 11) as f64 / (1u64 << 53) as f64 - 0.5
}

/// Channel `name` at row `k`: motor forces and accelerations independent, fb =
/// `common::UW_MP` acc + noise.
fn value(name: &str, k: u64) -> f64 {
    let i = name[name.len() - 1..].parse::<usize>().unwrap() - 1;
    match &name[..name.len() - 1] {
        "fm" => 10.0 * u(i as u64, k),
        "acc" => u(6 + i as u64, k),
        _ => {
            (0..6)
                .map(|j| UW_MP[i][j] * u(6 + j as u64, k))
                .sum::<f64>()
                + 1e-3 * u(12 + i as u64, k)
        }
    }
}

const NAMES: [&str; 18] = [
    "fm1", "fm2", "fm3", "fm4", "fm5", "fm6", "fb1", "fb2", "fb3", "fb4", "fb5", "fb6", "acc1",
    "acc2", "acc3", "acc4", "acc5", "acc6",
];

/// The bytes of an `miMATRIX` holding the `n x 1` double column `name`, streamed to `w`.
fn column(w: &mut dyn Write, name: &str, n: u64, f: &dyn Fn(u64) -> f64) {
    let name_pad = name.len().div_ceil(8) * 8;
    let len = 16 + 16 + 8 + name_pad as u64 + 8 + 8 * n;
    let mut h = Vec::new();
    for x in [
        14u32,
        len as u32,
        6,
        8,
        6,
        0,
        5,
        8,
        n as u32,
        1,
        1,
        name.len() as u32,
    ] {
        h.extend_from_slice(&x.to_le_bytes());
    }
    let mut nb = name.as_bytes().to_vec();
    nb.resize(name_pad, 0);
    h.extend(nb);
    h.extend_from_slice(&9u32.to_le_bytes());
    h.extend_from_slice(&((8 * n) as u32).to_le_bytes());
    w.write_all(&h).unwrap();
    let mut buf = Vec::with_capacity(1 << 16);
    for k in 0..n {
        buf.extend_from_slice(&f(k).to_le_bytes());
        if buf.len() >= 1 << 16 {
            w.write_all(&buf).unwrap();
            buf.clear();
        }
    }
    w.write_all(&buf).unwrap();
}

/// A MAT-file of `n` rows, named variables `fm1..fm6, fb1..fb6, acc1..acc6` and
/// `rate_hz = 5000`: `-v6` (uncompressed) or `-v7` (each variable one zlib element, its
/// length patched in after streaming the encoder).
fn write_mat(path: &Path, n: u64, compress: bool) {
    let mut f = std::io::BufWriter::with_capacity(1 << 20, std::fs::File::create(path).unwrap());
    let mut head = b"MATLAB 5.0 MAT-file, written by the flexhex memory test".to_vec();
    head.resize(116, b' ');
    head.extend_from_slice(&[0; 8]);
    head.extend_from_slice(&0x0100u16.to_le_bytes());
    head.extend_from_slice(b"IM");
    f.write_all(&head).unwrap();
    let vars: Vec<(&str, u64)> = NAMES
        .iter()
        .map(|s| (*s, n))
        .chain(std::iter::once(("rate_hz", 1)))
        .collect();
    for (name, rows) in vars {
        let g = |k: u64| {
            if name == "rate_hz" {
                5000.0
            } else {
                value(name, k)
            }
        };
        if compress {
            f.write_all(&15u32.to_le_bytes()).unwrap();
            f.write_all(&0u32.to_le_bytes()).unwrap();
            let start = f.stream_position().unwrap();
            let mut z = flate2::write::ZlibEncoder::new(&mut f, flate2::Compression::fast());
            column(&mut z, name, rows, &g);
            z.finish().unwrap();
            let end = f.stream_position().unwrap();
            f.seek(SeekFrom::Start(start - 4)).unwrap();
            f.write_all(&((end - start) as u32).to_le_bytes()).unwrap();
            f.seek(SeekFrom::Start(end)).unwrap();
        } else {
            column(&mut f, name, rows, &g);
        }
    }
    f.flush().unwrap();
}

/// Peak RSS (kB) of `identify`, `frf` and `calibrate --data` on an `n`-row MAT-file.
fn peaks(n: u64, compress: bool) -> [u64; 3] {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    write_mat(&d.join("d.mat"), n, compress);
    let id = peak_rss_kb(d, &["identify", "--data", "d.mat", "--json"]);
    let frf = peak_rss_kb(d, &["frf", "--data", "d.mat", "--out", "frf.json"]);
    let cal = peak_rss_kb(
        d,
        &["calibrate", "--data", "d.mat", "--out", "rep", "--json"],
    );
    eprintln!(
        "{n} rows ({}): peak RSS identify {id} kB, frf {frf} kB, calibrate --data {cal} kB",
        if compress { "v7" } else { "v6" }
    );
    [id, frf, cal]
}

fn check(n: u64, compress: bool) -> [u64; 3] {
    let p = peaks(n, compress);
    for (what, kb) in ["identify", "frf", "calibrate"].iter().zip(p) {
        assert!(
            kb < BOUND_KB,
            "{what} on {n} rows: peak RSS {kb} kB over {BOUND_KB} kB"
        );
    }
    p
}

/// The streamed MAT-file gives the CSV's result exactly (a small file: the values are
/// the same doubles, printed in shortest round-trip form).
#[test]
fn identify_on_a_generated_v6_and_v7_mat_file_equals_the_csv_of_the_same_values() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let n = 20_000u64;
    let mut csv = String::from("# rate_hz=5000\n");
    csv.push_str(&NAMES.join(","));
    csv.push('\n');
    for k in 0..n {
        let row: Vec<String> = NAMES.iter().map(|c| format!("{}", value(c, k))).collect();
        csv.push_str(&row.join(","));
        csv.push('\n');
    }
    std::fs::write(d.join("d.csv"), csv).unwrap();
    let run = |file: &str| {
        let o = Command::new(BIN)
            .args(["identify", "--data", file, "--json"])
            .current_dir(d)
            .output()
            .unwrap();
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
        String::from_utf8_lossy(&o.stdout).replace(file, "FILE")
    };
    let want = run("d.csv");
    for compress in [false, true] {
        write_mat(&d.join("d.mat"), n, compress);
        assert_eq!(run("d.mat"), want, "compressed: {compress}");
    }
}

#[test]
fn identify_frf_calibrate_peak_memory_on_1e6_row_mat_files_is_within_the_bound() {
    for compress in [false, true] {
        // The whole record alone (18 channels of 1e6 f64) would be 144 MB.
        check(1_000_000, compress);
    }
}

/// 1e7 rows (a 1.44 GB file written and removed, about a minute on 2 cores).
#[test]
fn identify_frf_calibrate_peak_memory_does_not_grow_from_1e6_to_1e7_mat_rows() {
    let a = check(1_000_000, false);
    let b = check(10_000_000, false);
    for ((what, a), b) in ["identify", "frf", "calibrate"].iter().zip(a).zip(b) {
        // Ten times the rows: at most 4 MB more (allocator noise), not ten times the memory.
        assert!(
            b < a + 4096,
            "{what}: peak grew from {a} kB (1e6) to {b} kB (1e7)"
        );
    }
}
