//! `flexhex reproduce isolation` writes its JSON table and both SVG figures, and the table
//! carries the library's result (the design target itself is tested through the library in
//! crates/flexhex/tests/scenario_isolation_design_target.rs).

use std::process::Command;

const BIN: &str = env!("CARGO_BIN_EXE_flexhex");

#[test]
fn isolation_writes_table_and_figures_with_both_boxes() {
    let dir = tempfile::tempdir().unwrap();
    let o = Command::new(BIN)
        .args(["reproduce", "isolation", "--seed", "2", "--out"])
        .arg(dir.path())
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    assert!(dir.path().join("isolation_quiet.svg").exists());
    assert!(dir.path().join("isolation_dirty.svg").exists());
    let j: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.path().join("isolation.json")).unwrap())
            .unwrap();
    assert_eq!(j["seed"], 2);
    assert_eq!(j["target_met"], true);
    assert_eq!(j["quiet"]["target_met"], true);
    let quiet = j["attenuation_db"]["quiet"].as_f64().unwrap();
    assert_eq!(j["quiet"]["attenuation_db"].as_f64().unwrap(), quiet);
    assert!(quiet >= 20.0, "quiet {quiet} dB");
    // six channel rows per box, the loop figures flattened into each
    for rows in [&j["margins"], &j["quiet"]["margins"]] {
        let rows = rows.as_array().unwrap();
        assert_eq!(rows.len(), 6);
        assert!(rows[5]["phase_margin_min_deg"].as_f64().unwrap() >= 60.0);
        assert_eq!(rows[5]["channel"], 6);
    }
}
