//! `flexhex excite`: the CSV it writes, its JSON summary with the Chen & McInroy eq. (28)
//! bound, and every flag error with its message and exit status 2 (no file written).

use crate::common;
use common::{flexhex, tmpdir};

#[test]
fn excite_writes_the_csv_and_reports_eq28() {
    let dir = tmpdir("csv");
    let out = dir.join("exc.csv");
    let o = out.to_str().unwrap();
    let (code, stdout, err) = flexhex(&[
        "excite",
        "--samples",
        "5000",
        "--seed",
        "3",
        "--rms",
        "2.5",
        "--out",
        o,
        "--json",
    ]);
    assert_eq!(code, 0, "{err}");
    let v: serde_json::Value = serde_json::from_str(&stdout).unwrap();
    assert_eq!(v["samples"], 5000);
    assert_eq!(v["rate_hz"], 5000.0);
    assert_eq!(v["kind"], "noise");
    for r in v["rms"].as_array().unwrap() {
        assert!((r.as_f64().unwrap() - 2.5).abs() < 1e-9);
    }
    let c = &v["coriolis"];
    let bound = c["bound"].as_f64().unwrap();
    assert!((bound - 0.0087).abs() < 5e-5, "{bound}");
    assert!((c["strut_length_m"].as_f64().unwrap() - 0.4064).abs() < 1e-12);
    let bounds: Vec<f64> = c["bounds"]
        .as_array()
        .unwrap()
        .iter()
        .map(|b| b["bound"].as_f64().unwrap())
        .collect();
    assert!(
        bounds.windows(2).all(|w| (w[1] / w[0] - 4.0).abs() < 1e-9),
        "{bounds:?}"
    );
    let widest = c["widest_band_hz_for_bound_0_01"].as_f64().unwrap();
    assert!(widest > 80.0 && widest < 90.0, "{widest}");

    let text = std::fs::read_to_string(&out).unwrap();
    let mut lines = text.lines();
    assert_eq!(lines.next().unwrap(), "time,fm1,fm2,fm3,fm4,fm5,fm6");
    let rows: Vec<Vec<f64>> = lines
        .map(|l| l.split(',').map(|x| x.parse().unwrap()).collect())
        .collect();
    assert_eq!(rows.len(), 5000);
    assert!(rows.iter().all(|r| r.len() == 7));
    assert!((rows[1][0] - 2e-4).abs() < 1e-15);
    let rms = (rows.iter().map(|r| r[3] * r[3]).sum::<f64>() / 5000.0).sqrt();
    assert!((rms - 2.5).abs() < 1e-9, "{rms}");
    // No temporary file left next to the output.
    let names: Vec<_> = std::fs::read_dir(&dir)
        .unwrap()
        .map(|e| e.unwrap().file_name())
        .collect();
    assert_eq!(names.len(), 1, "{names:?}");

    // Same seed, same file; another seed, another file.
    let again = dir.join("again.csv");
    let (code, _, _) = flexhex(&[
        "excite",
        "--samples",
        "5000",
        "--seed",
        "3",
        "--rms",
        "2.5",
        "--out",
        again.to_str().unwrap(),
    ]);
    assert_eq!(code, 0);
    assert_eq!(std::fs::read(&again).unwrap(), text.as_bytes());
    let other = dir.join("other.csv");
    flexhex(&[
        "excite",
        "--samples",
        "5000",
        "--seed",
        "4",
        "--out",
        other.to_str().unwrap(),
    ]);
    assert_ne!(std::fs::read(&other).unwrap(), text.as_bytes());
}

#[test]
fn excite_table_shows_the_bound_for_several_bands() {
    let dir = tmpdir("table");
    let out = dir.join("ms.csv");
    let (code, stdout, err) = flexhex(&[
        "excite",
        "--kind",
        "multisine",
        "--seconds",
        "1",
        "--cutoff",
        "100",
        "--peak",
        "3",
        "--out",
        out.to_str().unwrap(),
    ]);
    assert_eq!(code, 0, "{err}");
    assert!(stdout.contains("multisine"), "{stdout}");
    assert!(stdout.contains("eq. (28)"), "{stdout}");
    assert!(stdout.contains("<- chosen"), "{stdout}");
    for band in ["20.0", "80.0", "100.0", "640.0"] {
        assert!(stdout.contains(band), "missing band {band}: {stdout}");
    }
    let text = std::fs::read_to_string(&out).unwrap();
    assert_eq!(text.lines().count(), 5001);
}

#[test]
fn excite_flag_errors_exit_2_naming_flag_and_value() {
    let dir = tmpdir("errors");
    let out = dir.join("never.csv");
    let o = out.to_str().unwrap();
    let cases: &[(&[&str], &str)] = &[
        (&["--rate", "-3"], "--rate -3"),
        (&["--rate", "0"], "--rate 0"),
        (&["--cutoff", "2500"], "--cutoff 2500"),
        (&["--rate", "1000", "--cutoff", "600"], "--cutoff 600"),
        (&["--cutoff", "0"], "--cutoff 0"),
        (&["--samples", "0"], "--samples 0"),
        (&["--samples", "1"], "--samples 1"),
        (&["--seconds", "-1"], "--seconds -1"),
        (&["--seconds", "0.0001"], "--seconds 0.0001"),
        (&["--order", "0"], "--order 0"),
        (&["--rms", "-2"], "--rms -2"),
        (&["--peak", "0"], "--peak 0"),
        (
            &[
                "--kind",
                "multisine",
                "--samples",
                "5000",
                "--period",
                "3000",
            ],
            "--period 3000",
        ),
        (&["--kind", "multisine", "--low", "90"], "--low 90"),
        (&["--stroke", "1"], "--stroke 1"),
    ];
    for (flags, want) in cases {
        let mut args = vec!["excite"];
        args.extend_from_slice(flags);
        args.extend_from_slice(&["--out", o]);
        let (code, _, err) = flexhex(&args);
        assert_eq!(code, 2, "{flags:?}: {err}");
        assert!(err.contains(want), "{flags:?}: {err}");
        assert!(!out.exists(), "{flags:?} left a file");
    }
    // clap's own errors (unparsable number) also exit 2.
    let (code, _, _) = flexhex(&["excite", "--rate", "fast", "--out", o]);
    assert_eq!(code, 2);
    assert_eq!(std::fs::read_dir(&dir).unwrap().count(), 0);
}
