//! `flexhex simulate` -> `flexhex calibrate --data` (a user's own CSV) and `flexhex frf`,
//! plus the calibrate error paths (exit status 2, message naming the problem).

use crate::common;
use common::{flexhex, simulated_record};

#[test]
fn calibrate_from_a_simulated_csv_dataset() {
    let d = std::env::temp_dir().join(format!("flexhex-cal-{}", std::process::id()));
    std::fs::create_dir_all(&d).unwrap();
    let p = |n: &str| d.join(n).display().to_string();
    // The true plant differs from the design: calibrate the `uw` design on data of `cubic`
    // (the same struts, centre of mass 12 mm lower).
    let (_, out) = simulated_record(&d, "cubic", 32768, 3);
    assert!(out.contains("stroke 0"), "{out}");
    let (c, out, e) = flexhex(&[
        "calibrate",
        "--preset",
        "uw",
        "--data",
        &p("data.csv"),
        "--nperseg",
        "2048",
        "--out",
        &p("report"),
        "--json",
    ]);
    assert_eq!(c, 0, "{e}");
    let s: serde_json::Value = serde_json::from_str(&out).unwrap();
    for key in [
        "separation_db",
        "rga_number",
        "mp_relative_error",
        "saturation_count",
        "samples",
    ] {
        assert!(s.get(key).is_some(), "missing {key}");
    }
    assert_eq!(s["samples"], 32768);
    let sep = &s["separation_db"];
    let (b, c5) = (
        sep["design_similarity"].as_f64().unwrap(),
        sep["identified_similarity"].as_f64().unwrap(),
    );
    // The identified Mp is the true plant's (cubic), the design's is not: the identified
    // decoupler must separate better and have the smaller RGA number.
    assert!(c5 > b, "identified {c5} dB vs design {b} dB");
    let rga = &s["rga_number"];
    let (rb, rc) = (
        rga["design_similarity"].as_f64().unwrap(),
        rga["identified_similarity"].as_f64().unwrap(),
    );
    assert!(rc < rb, "RGA identified {rc} vs design {rb}");
    assert!(
        s["mp_relative_error"].is_null(),
        "no truth for measured data"
    );
    for f in [
        "summary.json",
        "summary.mat",
        "report.html",
        "jacobian_transpose.svg",
        "design_similarity.svg",
        "identified_similarity.svg",
    ] {
        assert!(d.join("report").join(f).exists(), "{f}");
    }
    // frf through the identified decoupler's transforms would need its JSON; use the design one.
    let (c, _, e) = flexhex(&[
        "decouple",
        "--preset",
        "cubic",
        "--method",
        "similarity",
        "--export",
        &p("dec.json"),
    ]);
    assert_eq!(c, 0, "{e}");
    let (c, _, e) = flexhex(&[
        "frf",
        "--data",
        &p("data.csv"),
        "--decoupler",
        &p("dec.json"),
        "--nperseg",
        "2048",
        "--out",
        &p("frf.json"),
        "--plot",
        &p("frf.svg"),
    ]);
    assert_eq!(c, 0, "{e}");
    let v: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(d.join("frf.json")).unwrap()).unwrap();
    for key in ["freq_hz", "magnitude_db", "phase_deg", "coherence"] {
        assert!(v.get(key).is_some(), "missing {key}");
    }
    std::fs::remove_dir_all(&d).unwrap();
}

#[test]
fn calibrate_errors_exit_2() {
    let d = std::env::temp_dir().join(format!("flexhex-calerr-{}", std::process::id()));
    std::fs::create_dir_all(&d).unwrap();
    let nofm = d.join("nofm.csv");
    let mut s =
        String::from("# rate_hz=5000\nfb1,fb2,fb3,fb4,fb5,fb6,acc1,acc2,acc3,acc4,acc5,acc6\n");
    for k in 0..50 {
        let x = k as f64;
        s.push_str(&format!(
            "{},{},{},{},{},{},{},{},{},{},{},{}\n",
            x.sin(),
            x.cos(),
            (2.0 * x).sin(),
            (3.0 * x).cos(),
            (5.0 * x).sin(),
            (7.0 * x).cos(),
            x.cos(),
            x.sin(),
            (2.0 * x).cos(),
            (3.0 * x).sin(),
            (5.0 * x).cos(),
            (7.0 * x).sin()
        ));
    }
    std::fs::write(&nofm, s).unwrap();
    let out = d.join("rep");
    let cases: Vec<(Vec<String>, &str)> = vec![
        (
            vec!["--plant".into(), "quantum".into()],
            "invalid value 'quantum' for '--plant <PLANT>'",
        ),
        (
            vec!["--samples".into(), "100".into()],
            "samples must be at least 4 x nperseg (a record too short for the Welch segments), got 100",
        ),
        (
            vec!["--data".into(), nofm.display().to_string()],
            "calibration needs the motor forces fm1..fm6",
        ),
        (vec!["--data".into(), "/no/such.csv".into()], "/no/such.csv"),
    ];
    for (extra, want) in cases {
        let mut a = vec![
            "calibrate".to_string(),
            "--out".into(),
            out.display().to_string(),
        ];
        a.extend(extra);
        let a: Vec<&str> = a.iter().map(|s| s.as_str()).collect();
        let (c, _, e) = flexhex(&a);
        assert_eq!(c, 2, "{a:?}: {e}");
        assert!(e.contains(want), "{a:?}: {e}");
        assert!(!out.join("summary.json").exists(), "partial output");
    }
    std::fs::remove_dir_all(&d).unwrap();
}
