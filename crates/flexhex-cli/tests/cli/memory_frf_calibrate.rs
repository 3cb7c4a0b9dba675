//! Peak memory of `flexhex frf` and `flexhex calibrate --data` does not grow with the
//! record length: both stream their dataset in two passes (quality + Grams + length, then
//! the H1 sums), so a 1e6-row and a 1e7-row NPY dataset stay within [`BOUND_KB`].
//!
//! Peak RSS is the child's maximum resident set size (`common::peak_rss_kb`: GNU
//! `/usr/bin/time -f %M`, else `VmHWM` polled from `/proc`). Measured once on the loaded 2-core machine
//! (the 1e7-row case is ignored: 70 s, a 1.44 GB file):
//!
//! | rows | `frf` | `calibrate --data` |
//! | --- | --- | --- |
//! | 1e6 | 25.4-25.7 MB | 52.7 MB |
//! | 1e7 | 25.5 MB | 51.7 MB |
//!
//! Before (the whole record held), on a 1e6-row NPY: 257 MB and 274 MB. What remains is the
//! Welch state (one segment of 12 channels, a batch of 8 spectra and the 63 + 96 spectral
//! sums per decoupler: three decouplers in `calibrate` at nperseg 8192, one in `frf` at
//! 4096), the three 6x6 FRFs of the report and the report itself.

use crate::common::{XorShift, npy_header, peak_rss_kb, uw_mp_times};
use std::io::Write;
use std::path::Path;

/// Peak RSS bound of either command at any record length (kB): 64 MB.
const BOUND_KB: u64 = 64 * 1024;

/// A C-order NPY dataset of `n` rows (fm1..6, fb1..6, acc1..6; independent white motor
/// forces and accelerations, fb = `common::UW_MP` acc + noise) with its sidecar (rate
/// 5000 Hz), written in blocks (the test itself stays small).
fn write_npy(path: &Path, n: usize) {
    let names: Vec<String> = (1..=6)
        .map(|i| format!("fm{i}"))
        .chain((1..=6).map(|i| format!("fb{i}")))
        .chain((1..=6).map(|i| format!("acc{i}")))
        .collect();
    let mut w = std::io::BufWriter::with_capacity(1 << 20, std::fs::File::create(path).unwrap());
    w.write_all(&npy_header(n, 18, false)).unwrap();
    let mut rng = XorShift::new(0x9E3779B97F4A7C15);
    let mut row = [0.0f64; 18];
    for _ in 0..n {
        for v in row.iter_mut().take(6) {
            *v = 10.0 * rng.next_centered();
        }
        let acc: [f64; 6] = std::array::from_fn(|_| rng.next_centered());
        let fb = uw_mp_times(&acc);
        for i in 0..6 {
            row[6 + i] = fb[i] + 1e-3 * rng.next_centered();
            row[12 + i] = acc[i];
        }
        for v in row {
            w.write_all(&v.to_le_bytes()).unwrap();
        }
    }
    w.flush().unwrap();
    let mut side = path.as_os_str().to_os_string();
    side.push(".json");
    let cols: Vec<String> = names.iter().map(|c| format!("\"{c}\"")).collect();
    std::fs::write(
        side,
        format!("{{\"columns\": [{}], \"rate_hz\": 5000}}", cols.join(", ")),
    )
    .unwrap();
}

/// Peak RSS (kB) of `frf` and `calibrate --data` on an `n`-row dataset.
fn peaks(n: usize) -> (u64, u64) {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    write_npy(&d.join("d.npy"), n);
    let frf = peak_rss_kb(d, &["frf", "--data", "d.npy", "--out", "frf.json"]);
    let cal = peak_rss_kb(
        d,
        &["calibrate", "--data", "d.npy", "--out", "rep", "--json"],
    );
    eprintln!("{n} rows: peak RSS frf {frf} kB, calibrate --data {cal} kB");
    (frf, cal)
}

#[test]
fn frf_and_calibrate_data_peak_memory_of_1e6_rows_is_within_the_bound() {
    let (frf, cal) = peaks(1_000_000);
    // The whole record alone (18 channels of 1e6 f64) would be 144 MB.
    assert!(frf < BOUND_KB, "frf peak RSS {frf} kB over {BOUND_KB} kB");
    assert!(
        cal < BOUND_KB,
        "calibrate peak RSS {cal} kB over {BOUND_KB} kB"
    );
}

/// 1e7 rows (a 1.44 GB file written and removed, about a minute on 2 cores).
#[test]
fn frf_and_calibrate_data_peak_memory_does_not_grow_from_1e6_to_1e7_rows() {
    let (f6, c6) = peaks(1_000_000);
    let (f7, c7) = peaks(10_000_000);
    for (what, a, b) in [("frf", f6, f7), ("calibrate", c6, c7)] {
        assert!(
            b < BOUND_KB,
            "{what}: 1e7 rows peak {b} kB over {BOUND_KB} kB"
        );
        // Ten times the rows: at most 4 MB more (allocator noise), not ten times the memory.
        assert!(
            b < a + 4096,
            "{what}: peak grew from {a} kB (1e6) to {b} kB (1e7)"
        );
    }
}
