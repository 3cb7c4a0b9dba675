//! `frf` and `calibrate --data` parse a CSV once (`flexhex_io::dataset::TwoPass`: the first
//! pass spills the parsed samples to an unlinked temporary, the second replays them); their
//! results equal those on the NPY of the same values, which is read twice, byte for byte.

use crate::common::{XorShift, flexhex, npy_header, s, uw_mp_times};
use std::path::Path;

/// `n` rows of `fm1..fm6, fb1..fb6, acc1..acc6` at 5 kHz (independent white motor forces
/// and accelerations, fb = Mp acc + noise) as a CSV (shortest round-trip values, so the
/// CSV parses to the same doubles) and as an NPY with its sidecar.
fn write_both(dir: &Path, n: usize) {
    let names: Vec<String> = ["fm", "fb", "acc"]
        .iter()
        .flat_map(|p| (1..=6).map(move |i| format!("{p}{i}")))
        .collect();
    let mut rng = XorShift::new(0x2545_F491_4F6C_DD1D);
    let mut csv = format!("# rate_hz=5000\n{}\n", names.join(","));
    let mut npy = npy_header(n, 18, false);
    for _ in 0..n {
        let fm: [f64; 6] = std::array::from_fn(|_| 10.0 * rng.next_centered());
        let acc: [f64; 6] = std::array::from_fn(|_| rng.next_centered());
        let f = uw_mp_times(&acc);
        let fb: [f64; 6] = std::array::from_fn(|i| f[i] + 1e-3 * rng.next_centered());
        let row: Vec<f64> = fm.iter().chain(&fb).chain(&acc).copied().collect();
        let cells: Vec<String> = row.iter().map(|v| format!("{v}")).collect();
        csv.push_str(&cells.join(","));
        csv.push('\n');
        for v in row {
            npy.extend_from_slice(&v.to_le_bytes());
        }
    }
    std::fs::write(dir.join("d.csv"), csv).unwrap();
    std::fs::write(dir.join("d.npy"), npy).unwrap();
    let cols: Vec<String> = names.iter().map(|c| format!("\"{c}\"")).collect();
    std::fs::write(
        dir.join("d.npy.json"),
        format!("{{\"columns\": [{}], \"rate_hz\": 5000}}", cols.join(", ")),
    )
    .unwrap();
}

#[test]
fn frf_and_calibrate_data_on_a_csv_parsed_once_equal_the_npy_result() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    write_both(d, 60_000);
    for ext in ["csv", "npy"] {
        let data = d.join(format!("d.{ext}"));
        let (c, _, e) = flexhex(&[
            "frf",
            "--data",
            s(&data),
            "--out",
            s(&d.join(format!("frf_{ext}.json"))),
        ]);
        assert_eq!(c, 0, "frf {ext}: {e}");
        let (c, _, e) = flexhex(&[
            "calibrate",
            "--data",
            s(&data),
            "--out",
            s(&d.join(format!("rep_{ext}"))),
            "--json",
        ]);
        assert_eq!(c, 0, "calibrate {ext}: {e}");
    }
    let read = |p: &str| std::fs::read_to_string(d.join(p)).unwrap();
    assert_eq!(read("frf_csv.json"), read("frf_npy.json"));
    let summary =
        |ext: &str| read(&format!("rep_{ext}/summary.json")).replace(&format!("d.{ext}"), "d.X");
    let (a, b) = (summary("csv"), summary("npy"));
    assert!(a.contains("mass_matrix") || a.len() > 1000, "{a}");
    assert_eq!(a, b);
}
