//! The block feeds of the Gram accumulators ([`Gram::push_samples`],
//! [`SegmentedGram::push_samples`], what `flexhex identify` uses on a CSV block) hold the
//! state of one [`Gram::push_sample`] per sample, bit for bit (the Debug text of every sum
//! and pending value), for any chunking, across the chunk rolls of the segmented Gram
//! (which double their length past 128 chunks), and stop at a non-finite sample with the
//! same error. The segments fed together with the total ([`SegmentedGram::push_samples_and`])
//! give the same segments and the same total sums.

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
        // the segments and the total fed together (shared partial sums)
        let mut g3 = Gram::new(6).unwrap();
        let mut s3 = SegmentedGram::new(6).unwrap();
        for chunk in s.chunks(size) {
            s3.push_samples_and(&mut g3, chunk).unwrap();
        }
        // (the total's buffer past its pending samples is stale, never read: compare the
        // sums with the pending samples folded, and the count)
        assert_eq!(g1.samples(), g3.samples());
        assert_eq!(
            format!("{:?}", g1.matrices()),
            format!("{:?}", g3.matrices()),
            "together, chunk {size}"
        );
        assert_eq!(
            format!("{s1:?}"),
            format!("{s3:?}"),
            "together, chunk {size}"
        );
    }
    // a total that already holds other samples is fed on its own, still exact
    let mut g4 = Gram::new(6).unwrap();
    g4.push_sample(&s[5]).unwrap();
    let mut g5 = g4.clone();
    let mut s4 = SegmentedGram::new(6).unwrap();
    s4.push_samples_and(&mut g4, &s[..3000]).unwrap();
    g5.push_samples(&s[..3000]).unwrap();
    assert_eq!(format!("{g4:?}"), format!("{g5:?}"));
    let mut s5 = SegmentedGram::new(6).unwrap();
    s5.push_samples(&s[..3000]).unwrap();
    assert_eq!(format!("{s4:?}"), format!("{s5:?}"));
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
