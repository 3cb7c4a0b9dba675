//! `flexhex transmissibility`, `compliance` and `psd` against independent numpy/scipy
//! computations (`tests/data/analysis/make_reference.py`, values in
//! `tests/data/analysis/reference.json`), and their acceptance figures: static compliance =
//! `model`'s Cartesian compliance, transmissibility -> identity below the modes, IFF peaks
//! damped, Parseval for the cumulative power.

use crate::common;
use common::{flexhex, tmpdir};
use serde_json::Value;

fn data(name: &str) -> std::path::PathBuf {
    std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../../tests/data/analysis")
        .join(name)
}

fn reference() -> Value {
    serde_json::from_str(&std::fs::read_to_string(data("reference.json")).unwrap()).unwrap()
}

fn f(v: &Value) -> f64 {
    v.as_f64().unwrap()
}

fn run(verb: &str, lp: &str, dir: &std::path::Path, extra: &[&str]) -> Value {
    let mut args = vec![
        verb,
        "--preset",
        "uw",
        "--loop",
        lp,
        "--about",
        "0.01,-0.02,0.05",
        "--out",
        dir.to_str().unwrap(),
        "--json",
    ];
    args.extend_from_slice(extra);
    let (code, _, err) = flexhex(&args);
    assert_eq!(code, 0, "{err}");
    serde_json::from_str(&std::fs::read_to_string(dir.join(format!("{verb}.json"))).unwrap())
        .unwrap()
}

#[test]
fn transmissibility_and_compliance_match_numpy_second_order_form() {
    let r = reference();
    let grid = [
        "--f-min".to_string(),
        r["f_min_hz"].to_string(),
        "--f-max".to_string(),
        r["f_max_hz"].to_string(),
        "--points".to_string(),
        r["points"].to_string(),
    ];
    let grid: Vec<&str> = grid.iter().map(|s| s.as_str()).collect();
    let mut worst: f64 = 0.0;
    for verb in ["transmissibility", "compliance"] {
        for lp in ["open", "iff", "dvf"] {
            let d = tmpdir(&format!("xa-{verb}-{lp}"));
            let out = run(verb, lp, &d, &grid);
            let want = &r["cases"][format!("{verb}_{lp}")];
            let got = &out["response"];
            for k in 0..r["points"].as_u64().unwrap() as usize {
                let scale = f(&want["sigma_max"][k]);
                for i in 0..6 {
                    for j in 0..6 {
                        let dre = f(&got["re"][k][i][j]) - f(&want["re"][k][i][j]);
                        let dim = f(&got["im"][k][i][j]) - f(&want["im"][k][i][j]);
                        let e = dre.hypot(dim) / scale;
                        worst = worst.max(e);
                        assert!(e < 1e-9, "{verb} {lp} k {k} ({i},{j}): rel {e:e}");
                    }
                }
                for key in ["sigma_max", "frobenius"] {
                    let e = (f(&got[key][k]) - f(&want[key][k])).abs() / f(&want[key][k]);
                    assert!(e < 1e-9, "{verb} {lp} {key} k {k}: rel {e:e}");
                }
            }
        }
    }
    eprintln!("largest deviation from numpy, relative to sigma_max: {worst:e}");
}

#[test]
fn compliance_at_low_frequency_is_static_cartesian_compliance() {
    let r = reference();
    let d = tmpdir("xa-static");
    // f_min = f_1 / 1e4, so the dynamic correction (f / f_1)^2 is 1e-8
    let out = run(
        "compliance",
        "open",
        &d,
        &["--f-min", "1e-3", "--points", "50"],
    );
    let f1 = f(&out["summary"]["natural_frequencies_hz"][0]);
    assert!(1e-3 <= f1 * 1e-3, "lowest mode {f1} Hz");
    let c = &r["static_compliance"];
    let mut worst: f64 = 0.0;
    let scale = (0..6)
        .flat_map(|i| (0..6).map(move |j| (i, j)))
        .map(|(i, j)| f(&c[i][j]).abs())
        .fold(0.0, f64::max);
    for i in 0..6 {
        for j in 0..6 {
            let lo = f(&out["response"]["re"][0][i][j]);
            let dc = f(&out["summary"]["static_gain"][i][j]);
            worst = worst.max((lo - f(&c[i][j])).abs() / scale);
            assert!(
                (dc - f(&c[i][j])).abs() <= 1e-9 * scale,
                "static ({i},{j}) {dc} vs {}",
                f(&c[i][j])
            );
        }
    }
    eprintln!(
        "compliance at {} Hz vs K_cart^-1 of model: max rel {worst:e}",
        1e-3
    );
    assert!(worst < 1e-6, "{worst:e}");
}

#[test]
fn transmissibility_tends_to_identity_and_iff_damps_the_peaks() {
    let d = tmpdir("xa-iff");
    let out = run(
        "transmissibility",
        "iff",
        &d,
        &["--f-min", "1e-2", "--points", "400"],
    );
    let resp = &out["open_loop"];
    let mut dev: f64 = 0.0;
    for i in 0..6 {
        for j in 0..6 {
            let want = if i == j { 1.0 } else { 0.0 };
            dev = dev.max((f(&resp["re"][0][i][j]) - want).hypot(f(&resp["im"][0][i][j])));
        }
    }
    let red = f(&out["summary"]["peak_reduction"]);
    eprintln!("open-loop |T - I| at 0.01 Hz: {dev:e}; IFF peak sigma_max reduction x{red:.2}");
    assert!(dev < 1e-4, "{dev:e}");
    assert!(red > 3.0, "IFF reduces the peak only x{red}");
    assert!(out["summary"]["stable"].as_bool().unwrap());
    // CSV: frequency first, one column per entry, (output, input) order
    let csv = std::fs::read_to_string(d.join("transmissibility.csv")).unwrap();
    let head: Vec<&str> = csv.lines().next().unwrap().split(',').collect();
    assert_eq!(head.len(), 1 + 36 + 2);
    assert_eq!(
        (head[0], head[2], head[7]),
        ("freq_hz", "T_r1_c2", "T_r2_c1")
    );
}

#[test]
fn psd_matches_scipy_welch_and_parseval() {
    let r = reference();
    let d = tmpdir("xa-psd");
    let (code, _, err) = flexhex(&[
        "psd",
        "--data",
        data("psd_signal.csv").to_str().unwrap(),
        "--nperseg",
        "256",
        "--rate",
        "5000",
        "--out",
        d.to_str().unwrap(),
    ]);
    assert_eq!(code, 0, "{err}");
    let out: Value =
        serde_json::from_str(&std::fs::read_to_string(d.join("psd.json")).unwrap()).unwrap();
    let chans = out["channels"].as_array().unwrap();
    let mut worst: f64 = 0.0;
    for name in ["fb1", "acc1"] {
        let got = chans.iter().find(|c| c["name"] == name).unwrap();
        let want = &r["psd"]["channels"][name];
        for key in ["asd", "cps", "cas"] {
            let (g, w) = (got[key].as_array().unwrap(), want[key].as_array().unwrap());
            assert_eq!(g.len(), w.len());
            let scale = w.iter().map(f).fold(0.0, f64::max);
            for (a, b) in g.iter().zip(w) {
                let e = (f(a) - f(b)).abs() / scale;
                worst = worst.max(e);
                assert!(e < 1e-10, "{name} {key}: {} vs {} ({e:e})", f(a), f(b));
            }
        }
        // Parseval: CPS at Nyquist estimates the variance
        let cps = f(got["cps"].as_array().unwrap().last().unwrap());
        let var = f(&want["variance"]);
        eprintln!(
            "{name}: CPS(Nyquist) {cps:.6e}, variance {var:.6e}, ratio {:.4}",
            cps / var
        );
        assert!((cps / var - 1.0).abs() < 0.05, "{name}: {cps} vs {var}");
    }
    eprintln!("psd vs scipy.signal.welch: max rel {worst:e}");
    let head = std::fs::read_to_string(d.join("psd_asd.csv")).unwrap();
    assert!(
        head.starts_with("freq_hz,fb1_N_per_rtHz,"),
        "{}",
        &head[..60]
    );
}
