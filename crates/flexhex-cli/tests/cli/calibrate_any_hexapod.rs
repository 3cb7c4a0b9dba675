//! Issue 12 acceptance: `calibrate --config` from defaults on hexapods other than `uw`: the
//! experiment is derived from the modes (band containing the highest mode), the identified-Mp
//! decoupler separates the worst reported channel by at least 30 dB and by at least 10 dB more
//! than the design-Mp decoupler's worst channel, and the identified Mp is within 1 %.

use crate::common;
use common::flexhex;
use serde_json::Value;
use std::path::Path;

fn calibrate_example(file: &str) -> Value {
    let d = tempfile::tempdir().unwrap();
    let cfg = Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../../examples")
        .join(file);
    let out = d.path().join("report");
    let (c, stdout, e) = flexhex(&[
        "calibrate",
        "--config",
        &cfg.display().to_string(),
        "--out",
        &out.display().to_string(),
        "--json",
    ]);
    assert_eq!(c, 0, "{file}: {e}");
    let s: Value = serde_json::from_str(&stdout).unwrap();
    let written: Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("summary.json")).unwrap()).unwrap();
    assert_eq!(s["band"], written["band"]);
    s
}

fn check(file: &str) {
    let s = calibrate_example(file);
    let f = |v: &Value| v.as_f64().unwrap();
    let modes: Vec<f64> = s["design_modes_hz"]
        .as_array()
        .unwrap()
        .iter()
        .map(f)
        .collect();
    let band = s["band"].as_array().unwrap();
    let (lo, hi) = (f(&band[0]), f(&band[1]));
    let top = modes[5];
    // The band contains the highest mode (issue 12).
    assert!(
        lo < top && top < hi,
        "{file}: band {lo}-{hi} Hz, modes {modes:?}"
    );
    let by = &s["separation_db_by_channel"];
    for name in [
        "jacobian_transpose",
        "design_similarity",
        "identified_similarity",
    ] {
        assert_eq!(by[name].as_array().unwrap().len(), 6, "{file}: {name}");
    }
    let worst = |name: &str| f(&s["worst_reported_separation_db"][name]);
    let (dv, iv) = (worst("design_similarity"), worst("identified_similarity"));
    println!(
        "{file}: modes {modes:?}, band {lo}-{hi} Hz, worst V design {dv:.1} dB, identified {iv:.1} dB, Mp error {}",
        s["mp_relative_error"]
    );
    assert!(iv >= 30.0, "{file}: identified V worst channel {iv} dB");
    assert!(
        iv >= dv + 10.0,
        "{file}: identified {iv} dB vs design {dv} dB"
    );
    let e = f(&s["mp_relative_error"]);
    assert!(e < 0.01, "{file}: Mp relative error {e}");
    // The studied channel is the design-V decoupler's worst reported channel.
    let ch = s["channel"].as_u64().unwrap() as usize;
    assert!((f(&by["design_similarity"][ch - 1]) - dv).abs() < 1e-12);
}

// Measured with the default rules (rate 100 kHz, nperseg 4096, 31 averages, band 1373-3876 Hz,
// modes 915-1723 Hz): identified-V worst channel 34.2 dB, design-V worst 22.1 dB, Mp error
// 4.6e-5; about 15 s. The exact (noise-free, infinite-record) FRFs of the same decouplers on
// the true plant give 35.0 and 22.7 dB: the Welch estimate loses about 1 dB to noise and
// quantization, not to resolution (6.1 Hz with as many averages: 34.1 dB; 4 x the averages:
// 34.8 dB). The exact figure is limited by the true plant's 3 % strut-stiffness spread (V uses
// the design K) in the band's stiffness-controlled part. With the payload's centre of mass
// 45 mm above Dehaeze's top plate (this example before it held his default plate, centred on
// {M}), the band lay mostly below the true top modes and the exact figure was 29.1 dB (Welch
// 28.0).
#[test]
fn issue12_calibrate_dehaeze_general_from_defaults() {
    check("dehaeze_general.toml");
}

#[test]
fn issue12_calibrate_soft_cubic_isolator_from_defaults() {
    check("soft_isolator.toml");
}

#[test]
fn issue12_calibrate_table_and_flags_set_the_experiment() {
    let d = tempfile::tempdir().unwrap();
    let cfg = d.path().join("soft.toml");
    let text = std::fs::read_to_string(
        Path::new(env!("CARGO_MANIFEST_DIR")).join("../../examples/soft_isolator.toml"),
    )
    .unwrap();
    std::fs::write(
        &cfg,
        format!("{text}\n[calibrate]\nband_hz = [5.0, 30.0]\nchannels = [1, 2]\nchannel = 2\ncounterweight_mass = 0.0\n"),
    )
    .unwrap();
    let out = d.path().join("r");
    let (c, stdout, e) = flexhex(&[
        "calibrate",
        "--config",
        &cfg.display().to_string(),
        "--band",
        "6,25",
        "--out",
        &out.display().to_string(),
        "--json",
    ]);
    assert_eq!(c, 0, "{e}");
    let s: Value = serde_json::from_str(&stdout).unwrap();
    assert_eq!(s["band"], serde_json::json!([6.0, 25.0]), "the flag wins");
    assert_eq!(s["channels"], serde_json::json!([1, 2]));
    assert_eq!(s["channel"], 2);
    assert!(
        s["source"].as_str().unwrap().contains("no counterweight"),
        "{}",
        s["source"]
    );
    // A counterweight heavier than the payload is refused, naming the key.
    let (c, _, e) = flexhex(&[
        "calibrate",
        "--config",
        &cfg.display().to_string(),
        "--counterweight-mass",
        "300",
        "--out",
        &d.path().join("bad").display().to_string(),
    ]);
    assert_eq!(c, 2, "{e}");
    assert!(e.contains("counterweight_mass"), "{e}");
    assert!(!d.path().join("bad").exists());
}
