//! `flexhex identify` end to end: a good dataset (CSV and NPY) gives the true Mp with the
//! documented JSON keys; every bad-data case exits with status 2, names the row/column/value,
//! and writes no output file.

use crate::common::{UW_MP as MP, XorShift, flexhex as run, uw_mp_times};
use std::path::{Path, PathBuf};

/// Rows of (time, fb1..6, acc1..6) with fb = Mp acc exactly (`common::UW_MP`).
fn rows(n: usize) -> Vec<[f64; 13]> {
    let mut rng = XorShift::new(0x9E3779B97F4A7C15);
    (0..n)
        .map(|k| {
            let acc: [f64; 6] = std::array::from_fn(|_| rng.next_centered());
            let fb = uw_mp_times(&acc);
            let mut r = [0.0; 13];
            r[0] = k as f64 / 5000.0;
            r[1..7].copy_from_slice(&fb);
            r[7..].copy_from_slice(&acc);
            r
        })
        .collect()
}

const HEADER: &str = "time,fb1,fb2,fb3,fb4,fb5,fb6,acc1,acc2,acc3,acc4,acc5,acc6";

fn csv_text(rows: &[[f64; 13]]) -> String {
    let mut s = format!("# rate_hz=5000\n{HEADER}\n");
    for r in rows {
        let cells: Vec<String> = r.iter().map(|v| format!("{v}")).collect();
        s.push_str(&cells.join(","));
        s.push('\n');
    }
    s
}

fn write(dir: &Path, name: &str, text: &str) -> PathBuf {
    let p = dir.join(name);
    std::fs::write(&p, text).unwrap();
    p
}

/// Run identify on `text`, expect exit 2 with `needle` in stderr, and no --out file.
fn bad(text: &str, needle: &str) {
    let dir = tempfile::tempdir().unwrap();
    let p = write(dir.path(), "d.csv", text);
    let out = dir.path().join("out.json");
    let (code, _, err) = run(&[
        "identify",
        "--data",
        p.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
    ]);
    assert_eq!(code, 2, "stderr: {err}");
    assert!(err.contains(needle), "expected {needle:?} in {err:?}");
    assert!(!out.exists(), "partial output written");
}

fn with_cell(row: usize, col: usize, value: &str) -> String {
    let mut lines: Vec<String> = csv_text(&rows(50)).lines().map(str::to_string).collect();
    let mut cells: Vec<String> = lines[row + 1].split(',').map(str::to_string).collect();
    cells[col - 1] = value.to_string();
    lines[row + 1] = cells.join(",");
    lines.join("\n") + "\n"
}

#[test]
fn good_csv_recovers_mp_with_json_keys() {
    let dir = tempfile::tempdir().unwrap();
    let p = write(dir.path(), "d.csv", &csv_text(&rows(500)));
    let out = dir.path().join("r.json");
    for method in ["spde", "sp", "ls"] {
        let (code, stdout, err) = run(&[
            "identify",
            "--data",
            p.to_str().unwrap(),
            "--method",
            method,
            "--json",
            "--out",
            out.to_str().unwrap(),
        ]);
        assert_eq!(code, 0, "{err}");
        let v: serde_json::Value = serde_json::from_str(&stdout).unwrap();
        let file: serde_json::Value =
            serde_json::from_str(&std::fs::read_to_string(&out).unwrap()).unwrap();
        assert_eq!(v, file);
        for key in [
            "method",
            "estimate",
            "samples",
            "condition_a",
            "condition_b",
            "residual",
            "eigenvalues",
        ] {
            assert!(v.get(key).is_some(), "missing key {key}");
        }
        assert_eq!(v["method"], method);
        assert_eq!(v["samples"], 500);
        assert_eq!(v["rate_hz"], 5000.0);
        for i in 0..6 {
            for j in 0..6 {
                let e = v["estimate"][i][j].as_f64().unwrap();
                assert!((e - MP[i][j]).abs() < 1e-9, "{method} [{i}][{j}] {e}");
            }
        }
        assert_eq!(v["eigenvalues"].as_array().unwrap().len(), 6);
    }
    // readable table
    let (code, stdout, _) = run(&["identify", "--data", p.to_str().unwrap()]);
    assert_eq!(code, 0);
    assert!(
        stdout.contains("Mp estimate (spde, kg) from 500 samples"),
        "{stdout}"
    );
}

#[test]
fn good_npy_with_sidecar_and_with_columns_flag() {
    let dir = tempfile::tempdir().unwrap();
    let data = rows(200);
    let mut header = format!(
        "{{'descr': '<f8', 'fortran_order': False, 'shape': ({}, 13), }}",
        data.len()
    );
    while (10 + header.len() + 1) % 64 != 0 {
        header.push(' ');
    }
    header.push('\n');
    let mut bytes = b"\x93NUMPY\x01\x00".to_vec();
    bytes.extend_from_slice(&(header.len() as u16).to_le_bytes());
    bytes.extend_from_slice(header.as_bytes());
    for r in &data {
        for v in r {
            bytes.extend_from_slice(&v.to_le_bytes());
        }
    }
    let p = dir.path().join("d.npy");
    std::fs::write(&p, &bytes).unwrap();
    // no sidecar: error naming the fix
    let (code, _, err) = run(&["identify", "--data", p.to_str().unwrap()]);
    assert_eq!(code, 2);
    assert!(
        err.contains("NPY column names unknown") && err.contains("d.npy.json"),
        "{err}"
    );
    // flag
    let (code, stdout, err) = run(&[
        "identify",
        "--data",
        p.to_str().unwrap(),
        "--json",
        "--columns",
        &HEADER.replace(' ', ""),
    ]);
    assert_eq!(code, 0, "{err}");
    let v: serde_json::Value = serde_json::from_str(&stdout).unwrap();
    assert!((v["estimate"][0][3].as_f64().unwrap() - 1.798).abs() < 1e-9);
    // sidecar
    let cols: Vec<&str> = HEADER.split(',').collect();
    std::fs::write(
        dir.path().join("d.npy.json"),
        serde_json::json!({"columns": cols, "rate_hz": 5000}).to_string(),
    )
    .unwrap();
    let (code, stdout, err) = run(&["identify", "--data", p.to_str().unwrap(), "--json"]);
    assert_eq!(code, 0, "{err}");
    let v: serde_json::Value = serde_json::from_str(&stdout).unwrap();
    assert_eq!(v["samples"], 200);
    assert_eq!(v["rate_hz"], 5000.0);
    // wrong column count in the flag
    let (code, _, err) = run(&[
        "identify",
        "--data",
        p.to_str().unwrap(),
        "--columns",
        "fb1,fb2",
    ]);
    assert_eq!(code, 2);
    assert!(
        err.contains("2 column names given, the array has 13 columns"),
        "{err}"
    );
}

#[test]
fn non_numeric_cell_names_row_line_and_column() {
    // data row 3 is file line 5 (comment, header, rows 1-2 before it)
    bad(
        &with_cell(3, 3, "abc"),
        "row 3 (line 5), column 3 (fb2): cannot parse \"abc\" as a number",
    );
    bad(
        &with_cell(7, 9, ""),
        "row 7 (line 9), column 9 (acc2): cannot parse \"\" as a number",
    );
}

#[test]
fn nan_and_inf_are_rejected_with_row_and_column() {
    bad(
        &with_cell(4, 8, "NaN"),
        "row 4 (line 6), column 8 (acc1): value NaN is not finite",
    );
    bad(
        &with_cell(10, 13, "inf"),
        "row 10 (line 12), column 13 (acc6): value inf is not finite",
    );
    bad(
        &with_cell(11, 2, "-Infinity"),
        "row 11 (line 13), column 2 (fb1): value -inf is not finite",
    );
}

#[test]
fn ragged_row() {
    let mut t: Vec<String> = csv_text(&rows(20)).lines().map(str::to_string).collect();
    t[3] = t[3].rsplit_once(',').unwrap().0.to_string(); // row 2 loses a field
    bad(
        &(t.join("\n") + "\n"),
        "row 2 (line 4) has 12 fields, the header has 13 (ragged row)",
    );
}

#[test]
fn missing_channel() {
    let t = csv_text(&rows(20)).replace(",acc6\n", ",acc_6\n");
    bad(&t, "missing channel(s) acc6 (columns found: time, fb1,");
    let t = csv_text(&rows(20)).replace("fb1,fb2", "fbx,fby");
    bad(&t, "missing channel(s) fb1, fb2");
}

#[test]
fn too_few_samples() {
    bad(
        &csv_text(&rows(3)),
        "too few samples: 3, at least 6 (= n) are needed",
    );
    bad(
        &format!("{HEADER}\n"),
        "too few samples: the file has no data rows",
    );
}

#[test]
fn constant_dead_channel() {
    let mut r = rows(50);
    for row in &mut r {
        row[4] = 0.25; // fb4
    }
    bad(
        &csv_text(&r),
        "channel fb4 (column 5) is constant (0.25) over all 50 rows: dead sensor",
    );
}

#[test]
fn time_must_increase_and_agree_with_rate() {
    bad(
        &with_cell(5, 1, "0"),
        "row 5 (line 7), column 1 (time): time 0 s does not increase",
    );
    let t = csv_text(&rows(50)).replace("rate_hz=5000", "rate_hz=1000");
    bad(
        &t,
        "sample rate 1000 Hz disagrees with the time column (5000",
    );
}

#[test]
fn rank_deficient_accelerations_report_singular_values() {
    let mut r = rows(50);
    for row in &mut r {
        row[12] = row[11]; // acc6 = acc5
    }
    bad(
        &csv_text(&r),
        "A is rank deficient (numerical rank 5 of 6): singular values [",
    );
}

#[test]
fn missing_file() {
    let (code, _, err) = run(&["identify", "--data", "/nonexistent/d.csv"]);
    assert_eq!(code, 2);
    assert!(
        err.contains("dataset /nonexistent/d.csv: cannot open"),
        "{err}"
    );
}

#[test]
fn invalid_utf8_names_the_row() {
    let dir = tempfile::tempdir().unwrap();
    let mut bytes = with_cell(7, 3, "1.0X").into_bytes();
    let at = bytes.iter().position(|b| *b == b'X').unwrap();
    bytes[at] = 0xff;
    let p = dir.path().join("d.csv");
    std::fs::write(&p, bytes).unwrap();
    let (code, _, err) = run(&["identify", "--data", p.to_str().unwrap()]);
    assert_eq!(code, 2, "stderr: {err}");
    assert!(err.contains("row 7") && err.contains("UTF-8"), "{err}");
}

#[test]
fn padded_cells_and_header_are_trimmed() {
    let text = csv_text(&rows(50)).replace(',', " , ");
    let dir = tempfile::tempdir().unwrap();
    let p = write(dir.path(), "d.csv", &text);
    let (code, out, err) = run(&["identify", "--data", p.to_str().unwrap(), "--json"]);
    assert_eq!(code, 0, "stderr: {err}");
    assert!(out.contains("\"estimate\""));
}

#[test]
fn constant_channel_of_1e308_is_printed_in_short_form() {
    // issue 13: the value was printed as a 309-digit decimal
    let mut r = rows(50);
    for row in &mut r {
        row[4] = 1e308; // fb4
    }
    bad(
        &csv_text(&r),
        "channel fb4 (column 5) is constant (1e308) over all 50 rows: dead sensor",
    );
}
