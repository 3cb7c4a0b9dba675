//! `scenario::isolation` (16 s of the nonlinear `uw` plant at 5 kHz per run, with the chain's
//! sensor noise and quantization) meets the design target of the isolation issue on both
//! boxes for two seeds: the closed loops stay finite, fault-free and inside the strut stroke,
//! and the band peak of sigma_max of the transmissibility (the suspension resonances) drops
//! by at least 20 dB — dirty box (IFF, payload wrench -> base force) and quiet box (skyhook
//! DVF, base acceleration -> payload acceleration). Per mode: the quiet box's dominant
//! (19.7 Hz) resonance drops by >= 20 dB, and each dirty-box mode by at least the 19.4 dB
//! that the linear IFF design gives its stiffest channel
//! (tests/isolation_iff_linear_attenuation.rs) less 0.4 dB of estimation scatter. The loop
//! margins per channel are at least 60 deg with |S| <= 1.2.

use flexhex::scenario::NoProgress;
use flexhex::scenario::isolation::{Options, run};

/// Design target (dB), the "e.g. 20 dB at the suspension modes".
const TARGET_DB: f64 = 20.0;

#[test]
fn quiet_and_dirty_boxes_stable_inside_stroke_and_attenuate_20db() {
    for seed in [1, 2] {
        let o = Options {
            seed,
            ..Options::default()
        };
        assert!(o.duration_s >= 16.0);
        assert_eq!(o.target_db, TARGET_DB);
        let r = run(&o, &NoProgress).unwrap();
        // dirty box
        let d = &r.dirty;
        assert!(
            d.attenuation_db >= TARGET_DB,
            "seed {seed}: dirty {} dB",
            d.attenuation_db
        );
        assert!(d.target_met);
        assert_eq!(d.closed.controller_faults, 0);
        // top-level stable covers both boxes
        assert!(r.stable && d.stable, "seed {seed}");
        let stroke = r.max_stroke_fraction;
        assert!(stroke > 0.0 && stroke < 1.0, "seed {seed}: stroke {stroke}");
        // quiet box
        let q = &r.quiet;
        assert!(
            q.attenuation_db >= TARGET_DB,
            "seed {seed}: quiet {} dB",
            q.attenuation_db
        );
        assert!(r.quiet_attenuation_at_open_peak_db >= TARGET_DB);
        assert!(q.stable && q.target_met, "seed {seed}");
        assert_eq!(q.closed.controller_faults, 0);
        let qs = q.closed.max_stroke_fraction;
        assert!(qs > 0.0 && qs < 1.0, "seed {seed}: quiet stroke {qs}");
        // the quiet open-loop peak is the lateral suspension resonance (~19.7 Hz)
        let open_peak_hz = q.open_peak.freq_hz;
        assert!(
            (open_peak_hz - 19.7).abs() < 2.0,
            "open peak at {open_peak_hz} Hz"
        );
        // per mode
        let qm = &r.modes.quiet;
        assert!(
            qm[0].mode_hz < 20.0 && qm[0].attenuation_db >= TARGET_DB,
            "quiet modes {qm:?}"
        );
        for m in &r.modes.dirty {
            assert!(m.attenuation_db >= 19.0, "seed {seed}: dirty mode {m:?}");
        }
        // stability margins of every designed channel, both boxes
        let figs = d.channels.iter().map(|c| &c.figures);
        for f in figs.chain(q.channels.iter().map(|c| &c.figures)) {
            assert!(f.phase_margin_min_deg >= 60.0, "{f:?}");
            assert!(f.peak_sensitivity <= 1.2, "{f:?}");
        }
    }
}

#[test]
fn isolation_rejects_a_bad_duration_naming_it() {
    let o = Options {
        duration_s: -1.0,
        ..Options::default()
    };
    let e = run(&o, &NoProgress).unwrap_err().to_string();
    assert!(e.contains("duration_s") && e.contains("-1"), "{e}");
}
