//! `flexhex reproduce chen2001-fig3.2` (Chen 2001 Sec. 3.4, Fig. 3.2) writes its JSON table
//! and SVG, its numbers do not depend on the thread count, and at reduced size the robust
//! part of the claim shows: with the accelerometers noisy (relative noise power of A at least
//! 100 times that of B) the SPDE bias is half of LS's (first-order errors-in-variables analysis: LS solves
//! `(P0 + N s^2 I) X + X (...) = 2 P0 Mp`, bias `-N s^2 P0^-1 Mp`; SPDE `X P X = Q`, bias
//! `-N s^2 P0^-1 Mp / 2`), and at 1000 times SPDE is more precise than LS for all 21
//! entries of the uw Mp. (With 6 experiments the per-entry comparison is decided by sampling
//! scatter at lower accelerometer noise; the 100-experiment run shows 21/21 from a ratio of
//! about 1.2 upwards.)

use std::process::Command;

const BIN: &str = env!("CARGO_BIN_EXE_flexhex");

fn run(dir: &std::path::Path, threads: &str) -> serde_json::Value {
    let o = Command::new(BIN)
        .args([
            "reproduce",
            "chen2001-fig3.2",
            "--experiments",
            "6",
            "--seed",
            "3",
            "--out",
        ])
        .arg(dir)
        .env("RAYON_NUM_THREADS", threads)
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    assert!(dir.join("fig3_2.svg").exists());
    serde_json::from_str(&std::fs::read_to_string(dir.join("fig3_2.json")).unwrap()).unwrap()
}

#[test]
fn fig3_2_is_thread_independent_and_spde_wins_when_accelerations_are_noisy() {
    let d1 = tempfile::tempdir().unwrap();
    let d2 = tempfile::tempdir().unwrap();
    let a = run(d1.path(), "1");
    let b = run(d2.path(), "2");
    assert_eq!(a, b);
    assert_eq!(a["experiments"], 6);
    let entries = a["entries"].as_array().unwrap();
    assert_eq!(entries.len(), 21);
    assert_eq!(
        (entries[0]["i"].as_u64(), entries[0]["j"].as_u64()),
        (Some(1), Some(1))
    );
    // the uw Mp of Chen 2001 Sec. 3.4: m11 = 4.688, m14 = 1.798
    assert!((entries[0]["truth"].as_f64().unwrap() - 4.688).abs() < 5e-3);
    assert!((entries[3]["truth"].as_f64().unwrap() - 1.798).abs() < 5e-3);
    assert_eq!(a["saturated_samples"], 0);
    let conds = a["conditions"].as_array().unwrap();
    let noisy: Vec<_> = conds
        .iter()
        .filter(|c| c["relative_noise_ratio"].as_f64().unwrap() >= 100.0)
        .collect();
    assert!(!noisy.is_empty());
    for c in noisy {
        if c["relative_noise_ratio"].as_f64().unwrap() >= 1000.0 {
            assert_eq!(c["spde_more_precise"]["by_rms"], 21, "{c}");
        }
        let r = c["ls_bias_rel"].as_f64().unwrap() / c["spde_bias_rel"].as_f64().unwrap();
        assert!((1.7..2.3).contains(&r), "LS/SPDE bias ratio {r}: {c}");
    }
}

#[test]
fn too_few_experiments_is_an_input_error() {
    let d = tempfile::tempdir().unwrap();
    let o = Command::new(BIN)
        .args([
            "reproduce",
            "chen2001-fig3.2",
            "--experiments",
            "1",
            "--out",
        ])
        .arg(d.path())
        .output()
        .unwrap();
    assert_eq!(o.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&o.stderr).contains("--experiments 1: at least 2"));
}
