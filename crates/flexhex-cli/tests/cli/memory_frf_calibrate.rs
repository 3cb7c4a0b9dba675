//! Peak memory of `flexhex frf` and `flexhex calibrate --data` does not grow with the
//! record length: both stream their dataset in two passes (quality + Grams + length, then
//! the H1 sums), so a 1e6-row and a 1e7-row NPY dataset stay within [`BOUND_KB`].
//!
//! Peak RSS is the child's maximum resident set size reported by GNU `/usr/bin/time -f %M`
//! (skipped, with a note, where it is absent). Measured once on the loaded 2-core machine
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

use std::io::Write;
use std::path::Path;
use std::process::Command;

const BIN: &str = env!("CARGO_BIN_EXE_flexhex");

/// Peak RSS bound of either command at any record length (kB): 64 MB.
const BOUND_KB: u64 = 64 * 1024;

/// The UW Mp of Chen 2001 Sec. 3.4 (kg): fb = Mp acc + small noise.
const MP: [[f64; 6]; 6] = [
    [4.688, 0.198, -0.404, 1.798, -0.405, 0.611],
    [0.198, 4.688, 0.611, -0.405, 1.798, -0.404],
    [-0.404, 0.611, 4.688, 0.198, -0.404, 1.798],
    [1.798, -0.405, 0.198, 4.688, 0.611, -0.404],
    [-0.405, 1.798, -0.404, 0.611, 4.688, 0.198],
    [0.611, -0.404, 1.798, -0.404, 0.198, 4.688],
];

/// A C-order NPY dataset of `n` rows (fm1..6, fb1..6, acc1..6; independent white motor
/// forces and accelerations, fb = Mp acc + noise) with its sidecar (rate 5000 Hz), written
/// in blocks (the test itself stays small).
fn write_npy(path: &Path, n: usize) {
    let names: Vec<String> = (1..=6)
        .map(|i| format!("fm{i}"))
        .chain((1..=6).map(|i| format!("fb{i}")))
        .chain((1..=6).map(|i| format!("acc{i}")))
        .collect();
    let mut header = format!("{{'descr': '<f8', 'fortran_order': False, 'shape': ({n}, 18), }}");
    while (10 + header.len() + 1) % 64 != 0 {
        header.push(' ');
    }
    header.push('\n');
    let mut w = std::io::BufWriter::with_capacity(1 << 20, std::fs::File::create(path).unwrap());
    w.write_all(b"\x93NUMPY\x01\x00").unwrap();
    w.write_all(&(header.len() as u16).to_le_bytes()).unwrap();
    w.write_all(header.as_bytes()).unwrap();
    let mut state = 0x9E3779B97F4A7C15u64;
    let mut next = || {
        state ^= state << 13;
        state ^= state >> 7;
        state ^= state << 17;
        (state >> 11) as f64 / (1u64 << 53) as f64 - 0.5
    };
    let mut row = [0.0f64; 18];
    for _ in 0..n {
        for v in row.iter_mut().take(6) {
            *v = 10.0 * next();
        }
        let acc: [f64; 6] = std::array::from_fn(|_| next());
        for i in 0..6 {
            row[6 + i] = (0..6).map(|j| MP[i][j] * acc[j]).sum::<f64>() + 1e-3 * next();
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

/// Peak RSS (kB) of `flexhex ARGS`, which must succeed; `None` without GNU time.
fn peak_kb(dir: &Path, args: &[&str]) -> Option<u64> {
    let time = Path::new("/usr/bin/time");
    if !time.exists() {
        eprintln!("no /usr/bin/time: peak memory not measured");
        return None;
    }
    let out = dir.join("time.txt");
    let o = Command::new(time)
        .arg("-f")
        .arg("%M")
        .arg("-o")
        .arg(&out)
        .arg(BIN)
        .args(args)
        .current_dir(dir)
        .output()
        .unwrap();
    assert!(
        o.status.success(),
        "{args:?}: {}",
        String::from_utf8_lossy(&o.stderr)
    );
    let text = std::fs::read_to_string(&out).unwrap();
    Some(text.trim().lines().last().unwrap().trim().parse().unwrap())
}

/// Peak RSS (kB) of `frf` and `calibrate --data` on an `n`-row dataset.
fn peaks(n: usize) -> Option<(u64, u64)> {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    write_npy(&d.join("d.npy"), n);
    let frf = peak_kb(d, &["frf", "--data", "d.npy", "--out", "frf.json"])?;
    let cal = peak_kb(
        d,
        &["calibrate", "--data", "d.npy", "--out", "rep", "--json"],
    )?;
    eprintln!("{n} rows: peak RSS frf {frf} kB, calibrate --data {cal} kB");
    Some((frf, cal))
}

#[test]
fn frf_and_calibrate_data_peak_memory_of_1e6_rows_is_within_the_bound() {
    let Some((frf, cal)) = peaks(1_000_000) else {
        return;
    };
    // The whole record alone (18 channels of 1e6 f64) would be 144 MB.
    assert!(frf < BOUND_KB, "frf peak RSS {frf} kB over {BOUND_KB} kB");
    assert!(
        cal < BOUND_KB,
        "calibrate peak RSS {cal} kB over {BOUND_KB} kB"
    );
}

/// 1e7 rows (a 1.44 GB file, about a minute): run with `-- --ignored`.
#[test]
#[ignore = "1e7 rows: a 1.44 GB file and about a minute; run with -- --ignored"]
fn frf_and_calibrate_data_peak_memory_does_not_grow_from_1e6_to_1e7_rows() {
    let Some((f6, c6)) = peaks(1_000_000) else {
        return;
    };
    let Some((f7, c7)) = peaks(10_000_000) else {
        return;
    };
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
