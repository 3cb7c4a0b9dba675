//! The data-quality gates stream: a [`QualityMonitor`] fed in chunks of any size gives the
//! same report (clipping runs, dead channels, SNR bound) and the same gate as [`assess`] of
//! the whole record, so `frf` and `calibrate --data` can gate a file they never hold.

use flexhex::data::quality::{QualityMonitor, assess};
use flexhex::data::{Record, Sample};

/// A record with clipped runs (fb1 pinned at its extremes), a dead channel (acc6) and a
/// noisy one, 5000 samples.
fn record() -> Record {
    let n = 5000;
    let mut state = 0x2545F4914F6CDD1Du64;
    let mut next = move || {
        state ^= state << 13;
        state ^= state >> 7;
        state ^= state << 17;
        (state >> 11) as f64 / (1u64 << 53) as f64 - 0.5
    };
    let col = |f: &mut dyn FnMut(usize) -> f64| (0..n).map(f).collect::<Vec<f64>>();
    let fb = std::array::from_fn(|i| {
        col(&mut |k| {
            let x = (0.01 * (k * (i + 1)) as f64).sin();
            if i == 0 { x.clamp(-0.9, 0.9) } else { x }
        })
    });
    let acc = std::array::from_fn(|i| col(&mut |_| if i == 5 { 2.0 } else { next() }));
    let fm = std::array::from_fn(|_| col(&mut |_| next()));
    Record {
        rate_hz: 1000.0,
        t: (0..n).map(|k| k as f64 / 1000.0).collect(),
        fm: Some(fm),
        fb,
        acc,
        clips: None,
    }
}

#[test]
fn quality_monitor_in_chunks_equals_assess_of_the_whole_record() {
    let rec = record();
    let whole = assess(&rec);
    assert!(
        whole.channels[6].clipped > 0,
        "fb1 is clipped: {:?}",
        whole.channels[6]
    );
    assert!(whole.channels[17].dead, "acc6 is dead");
    let samples: Vec<Sample> = (0..rec.len()).filter_map(|k| rec.sample(k)).collect();
    for size in [1, 7, 63, 64, 1000, samples.len()] {
        let mut m = QualityMonitor::new();
        for chunk in samples.chunks(size) {
            m.push_all(chunk);
        }
        assert_eq!(m.samples(), rec.len());
        let r = m.report();
        // Debug text: every number (the dead channel's SNR is NaN, unequal to itself).
        assert_eq!(format!("{r:?}"), format!("{whole:?}"), "chunk {size}");
        assert_eq!(r.gate(false), whole.gate(false), "chunk {size}");
        assert_eq!(r.gate(true), whole.gate(true), "chunk {size}");
    }
}
