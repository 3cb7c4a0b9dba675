//! The block feeds of the Gram accumulators ([`Gram::push_samples`],
//! [`SegmentedGram::push_samples`], what `flexhex identify` uses on a CSV block) hold the
//! state of one [`Gram::push_sample`] per sample, bit for bit (the Debug text of every sum
//! and pending value), for any chunking, across the chunk rolls of the segmented Gram
//! (which double their length past 128 chunks), and stop at a non-finite sample with the
//! same error.

use flexhex::data::Sample;
use flexhex::identify::{Gram, SegmentedGram};

fn samples(n: usize) -> Vec<Sample> {
    let mut x = 0x2545_F491_4F6C_DD1Du64;
    let mut next = move || {
        x ^= x << 13;
        x ^= x >> 7;
        x ^= x << 17;
        (x >> 11) as f64 / (1u64 << 53) as f64 - 0.5
    };
    (0..n)
        .map(|_| Sample {
            t: None,
            fm: None,
            acc: std::array::from_fn(|_| next() * 3.0),
            fb: std::array::from_fn(|_| next() * 1e3 + 1.0),
        })
        .collect()
}

#[test]
fn push_samples_equals_push_sample_bit_for_bit() {
    let s = samples(70_001);
    let mut g1 = Gram::new(6).unwrap();
    let mut s1 = SegmentedGram::new(6).unwrap();
    for x in &s {
        g1.push_sample(x).unwrap();
        s1.push_sample(x).unwrap();
    }
    for size in [1, 7, 255, 256, 1000, 1777, s.len()] {
        let mut g2 = Gram::new(6).unwrap();
        let mut s2 = SegmentedGram::new(6).unwrap();
        for chunk in s.chunks(size) {
            g2.push_samples(chunk).unwrap();
            s2.push_samples(chunk).unwrap();
        }
        assert_eq!(format!("{g1:?}"), format!("{g2:?}"), "chunk {size}");
        assert_eq!(format!("{s1:?}"), format!("{s2:?}"), "chunk {size}");
    }
}

#[test]
fn push_samples_stops_at_a_non_finite_sample_as_push_sample_does() {
    let mut s = samples(1000);
    s[700].fb[3] = f64::NAN;
    let mut g1 = Gram::new(6).unwrap();
    let e1 = s.iter().try_for_each(|x| g1.push_sample(x)).unwrap_err();
    let mut g2 = Gram::new(6).unwrap();
    let e2 = g2.push_samples(&s).unwrap_err();
    assert_eq!(e1.to_string(), e2.to_string());
    assert_eq!(format!("{g1:?}"), format!("{g2:?}"));
    assert_eq!(g2.samples(), 700);
}
