//! Issue 13: wide datasets. The duplicate-column check of the header is linear (50,000
//! columns took 5.7 s of CPU when it was quadratic), and a Fortran-order NPY with 100,000
//! columns is read through one file handle (it opened one file per column: "Too many open
//! files"), with the same values as its C-order twin.

use flexhex_io::dataset::{ReadOptions, read};
use std::time::{Duration, Instant};

fn names(n: usize) -> Vec<String> {
    (1..=6)
        .map(|i| format!("fb{i}"))
        .chain((1..=6).map(|i| format!("acc{i}")))
        .chain((13..=n).map(|i| format!("x{i}")))
        .collect()
}

#[test]
fn hardening_header_of_50000_columns_is_checked_in_linear_time() {
    let d = tempfile::tempdir().unwrap();
    let mut cols = names(50_000);
    cols[49_999] = "x17".into(); // duplicates column 17
    let p = d.path().join("wide.csv");
    let row = vec!["1"; cols.len()].join(",");
    std::fs::write(&p, format!("{}\n{row}\n{row}\n", cols.join(","))).unwrap();
    let t0 = Instant::now();
    let opts = ReadOptions {
        rate_hz: Some(1000.0),
        ..Default::default()
    };
    let e = match read(&p, &opts) {
        Ok(_) => panic!("duplicate accepted"),
        Err(e) => e,
    };
    assert!(
        e.to_string()
            .contains("column 50000 \"x17\" duplicates column 17"),
        "{e}"
    );
    assert!(t0.elapsed() < Duration::from_secs(5), "{:?}", t0.elapsed());
}

/// A 2-D little-endian float64 NPY (v1.0), `fortran` order or C order.
fn npy(rows: usize, cols: usize, fortran: bool, value: impl Fn(usize, usize) -> f64) -> Vec<u8> {
    let mut b = crate::common::npy_header(rows, cols, fortran);
    let idx: Vec<(usize, usize)> = if fortran {
        (0..cols)
            .flat_map(|c| (0..rows).map(move |r| (r, c)))
            .collect()
    } else {
        (0..rows)
            .flat_map(|r| (0..cols).map(move |c| (r, c)))
            .collect()
    };
    for (r, c) in idx {
        b.extend_from_slice(&value(r, c).to_le_bytes());
    }
    b
}

#[test]
fn hardening_fortran_npy_with_100000_columns_reads_like_c_order() {
    let d = tempfile::tempdir().unwrap();
    let (rows, cols) = (3, 100_000);
    let value = |r: usize, c: usize| (r * 31 + c * 7) as f64 * 0.5 - 3.0;
    let opts = ReadOptions {
        rate_hz: Some(1000.0),
        columns: Some(names(cols)),
        ..Default::default()
    };
    let pf = d.path().join("f.npy");
    let pc = d.path().join("c.npy");
    std::fs::write(&pf, npy(rows, cols, true, value)).unwrap();
    std::fs::write(&pc, npy(rows, cols, false, value)).unwrap();
    let f = read(&pf, &opts).unwrap_or_else(|e| panic!("{e}"));
    let c = read(&pc, &opts).unwrap_or_else(|e| panic!("{e}"));
    assert_eq!(f.len(), rows);
    for i in 0..6 {
        assert_eq!(f.fb[i], c.fb[i]);
        assert_eq!(f.acc[i], c.acc[i]);
        for r in 0..rows {
            assert_eq!(f.fb[i][r], value(r, i));
            assert_eq!(f.acc[i][r], value(r, 6 + i));
        }
    }
}
