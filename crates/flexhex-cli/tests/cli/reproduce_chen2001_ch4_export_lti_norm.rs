//! `flexhex reproduce chen2001-ch4` exports the state-space loops of its exact norms as
//! `ch4_systems/NAME.json`, and `flexhex lti norm` re-reading one gives the norm of
//! `ch4.json` (the Theorem 4.3 claims are tested through the library in
//! crates/flexhex/tests/scenario_chen2001_ch4_thm4_3_exact_hinf.rs).

use std::process::Command;

const BIN: &str = env!("CARGO_BIN_EXE_flexhex");

#[test]
fn ch4_exported_loop_has_the_same_norm_through_lti_norm() {
    let dir = tempfile::tempdir().unwrap();
    let o = Command::new(BIN)
        .args(["reproduce", "chen2001-ch4", "--out"])
        .arg(dir.path())
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    assert!(dir.path().join("ch4_loops.svg").exists());
    let j: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.path().join("ch4.json")).unwrap())
            .unwrap();
    assert_eq!(j["norm_method"], "hamiltonian");
    let exact = j["hinf_weighted_t_o"].as_object().unwrap();
    assert_eq!(exact.len(), 9);
    for name in exact.keys() {
        assert!(
            dir.path()
                .join("ch4_systems")
                .join(format!("{name}.json"))
                .exists()
        );
    }
    let o = Command::new(BIN)
        .args(["lti", "norm", "--json", "--system"])
        .arg(dir.path().join("ch4_systems").join("random_4.json"))
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let n: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    let h = n["hinf"].as_f64().unwrap();
    let want = exact["random_4"].as_f64().unwrap();
    assert!((h - want).abs() < 1e-9 * want, "lti norm {h} vs {want}");
}
