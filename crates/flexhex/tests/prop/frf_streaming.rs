//! The streaming Welch/H1 accumulators equal the whole-record estimators bit for bit,
//! whatever the chunking (1, 7, nperseg - 1, nperseg, a big chunk, one row at a time), and
//! the whole-record Welch estimates equal an independent direct-DFT Welch (the module doc's
//! formula, O(nperseg^2) per segment) to 1e-12 relative on a random record.

use flexhex::data::Record;
use flexhex::frf::{
    FrfError, H1Accumulator, H1RecordAccumulator, WelchAccumulator, WelchConfig, csd, h1,
    h1_record, welch,
};
use flexhex::lti::FreqResponse;
use flexhex::{Matrix6, Vector6};
use num_complex::Complex64;
use rand::rngs::ChaCha8Rng;
use rand::{RngExt, SeedableRng};

/// `n` samples of `ch` channels: random walks plus white noise, with offsets (so the mean
/// removal matters).
fn record(seed: u64, ch: usize, n: usize) -> Vec<Vec<f64>> {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    (0..ch)
        .map(|c| {
            let mut s = 3.0 * c as f64;
            (0..n)
                .map(|_| {
                    s += 0.1 * rng.random_range(-1.0..1.0);
                    s + rng.random_range(-1.0..1.0)
                })
                .collect()
        })
        .collect()
}

/// Every float of a response, for a bitwise comparison (NaN included).
fn bits(f: &FreqResponse) -> Vec<u64> {
    let mut v: Vec<u64> = f.freq_hz.iter().map(|x| x.to_bits()).collect();
    for h in &f.h {
        v.extend(h.iter().flat_map(|z| [z.re.to_bits(), z.im.to_bits()]));
    }
    let c = f.coherence.as_ref().expect("H1 fills coherence");
    for g in &c.ordinary {
        v.extend(g.iter().map(|x| x.to_bits()));
    }
    for g in &c.multiple {
        v.extend(g.iter().map(|x| x.to_bits()));
    }
    v.extend(c.singular_bins.iter().map(|&k| k as u64));
    v.push(c.segments as u64);
    v
}

fn configs() -> Vec<WelchConfig> {
    vec![
        WelchConfig::new(256),
        WelchConfig {
            nperseg: 200,
            overlap: Some(37),
            detrend_mean: false,
        },
        WelchConfig {
            nperseg: 129,
            overlap: Some(0),
            detrend_mean: true,
        },
    ]
}

fn chunk_sizes(cfg: &WelchConfig, n: usize) -> Vec<usize> {
    vec![1, 7, cfg.nperseg - 1, cfg.nperseg, 1000, n]
}

#[test]
fn h1_streamed_in_any_chunks_equals_h1_of_the_whole_record_bit_for_bit() {
    let n = 9_001;
    let x = record(11, 5, n);
    let (u, y) = x.split_at(3);
    let u: Vec<&[f64]> = u.iter().map(Vec::as_slice).collect();
    let y: Vec<&[f64]> = y.iter().map(Vec::as_slice).collect();
    for cfg in configs() {
        let whole = h1(&u, &y, 2000.0, &cfg).unwrap();
        let want = bits(&whole);
        for size in chunk_sizes(&cfg, n) {
            let mut acc = H1Accumulator::new(3, 2, &cfg).unwrap();
            let mut k = 0;
            while k < n {
                let e = (k + size).min(n);
                let ci: Vec<&[f64]> = u.iter().map(|c| &c[k..e]).collect();
                let co: Vec<&[f64]> = y.iter().map(|c| &c[k..e]).collect();
                acc.push(&ci, &co).unwrap();
                k = e;
            }
            assert_eq!(acc.samples(), n);
            let got = acc.finish(2000.0).unwrap();
            assert!(bits(&got) == want, "{cfg:?} chunk {size}: differs");
        }
        // One row at a time.
        let mut acc = H1Accumulator::new(3, 2, &cfg).unwrap();
        for k in 0..n {
            let r: Vec<f64> = u.iter().map(|c| c[k]).collect();
            let o: Vec<f64> = y.iter().map(|c| c[k]).collect();
            acc.push_row(&r, &o).unwrap();
        }
        assert!(bits(&acc.finish(2000.0).unwrap()) == want, "{cfg:?} rows");
    }
}

#[test]
fn segments_are_counted_as_samples_arrive() {
    let cfg = WelchConfig {
        nperseg: 100,
        overlap: Some(30),
        detrend_mean: true,
    };
    let x = record(3, 1, 1000);
    let mut acc = WelchAccumulator::new(1, vec![(0, 0)], &cfg).unwrap();
    for (k, v) in x[0].iter().enumerate() {
        acc.push(&[std::slice::from_ref(v)]).unwrap();
        let n = k + 1;
        // floor((n - noverlap) / step) complete segments, 0 below nperseg.
        let want = if n < 100 { 0 } else { (n - 30) / 70 };
        assert_eq!(acc.segments(), want, "after {n} samples");
    }
    // 1000 samples: segments start at 0, 70, ..., 840 (13); 60 trailing samples dropped.
    assert_eq!(acc.segments(), 13);
}

#[test]
fn csd_and_psd_streamed_equal_the_whole_record_functions_bit_for_bit() {
    let n = 5_003;
    let x = record(5, 2, n);
    for cfg in configs() {
        let c_whole = csd(&x[0], &x[1], 500.0, &cfg).unwrap();
        let p_whole = welch(&x[1], 500.0, &cfg).unwrap();
        for size in chunk_sizes(&cfg, n) {
            let mut a = WelchAccumulator::new(2, vec![(0, 1), (1, 1)], &cfg).unwrap();
            let mut b = WelchAccumulator::new(2, vec![(0, 1), (1, 1)], &cfg).unwrap();
            for (c0, c1) in x[0].chunks(size).zip(x[1].chunks(size)) {
                a.push(&[c0, c1]).unwrap();
                b.push(&[c0, c1]).unwrap();
            }
            let c = a.finish_csd(500.0).unwrap();
            let p = b.finish_psd(500.0).unwrap();
            let eq = |u: &[Complex64], v: &[Complex64]| {
                u.iter().zip(v).all(|(a, b)| {
                    a.re.to_bits() == b.re.to_bits() && a.im.to_bits() == b.im.to_bits()
                })
            };
            assert!(eq(&c[0].density, &c_whole.density), "{cfg:?} {size}: csd");
            assert_eq!(c[0].segments, c_whole.segments);
            assert_eq!(c[0].freq_hz, c_whole.freq_hz);
            let pb: Vec<u64> = p[1].density.iter().map(|v| v.to_bits()).collect();
            let wb: Vec<u64> = p_whole.density.iter().map(|v| v.to_bits()).collect();
            assert_eq!(pb, wb, "{cfg:?} {size}: psd");
        }
    }
}

/// Direct Welch: every segment's DFT summed naively (module doc formula), no FFT.
fn direct_csd(x: &[f64], y: &[f64], rate: f64, cfg: &WelchConfig) -> Vec<Complex64> {
    let np = cfg.nperseg;
    let step = np - cfg.noverlap();
    let nseg = (x.len() - cfg.noverlap()) / step;
    let w: Vec<f64> = (0..np)
        .map(|i| 0.5 - 0.5 * (2.0 * std::f64::consts::PI * i as f64 / np as f64).cos())
        .collect();
    let s2: f64 = w.iter().map(|v| v * v).sum();
    let nf = np / 2 + 1;
    let dft = |seg: &[f64]| -> Vec<Complex64> {
        let mean = if cfg.detrend_mean {
            seg.iter().sum::<f64>() / np as f64
        } else {
            0.0
        };
        (0..nf)
            .map(|k| {
                (0..np)
                    .map(|i| {
                        let a = -2.0 * std::f64::consts::PI * ((k * i) % np) as f64 / np as f64;
                        Complex64::from_polar((seg[i] - mean) * w[i], a)
                    })
                    .sum()
            })
            .collect()
    };
    let mut acc = vec![Complex64::new(0.0, 0.0); nf];
    for s in 0..nseg {
        let (a, b) = (dft(&x[s * step..][..np]), dft(&y[s * step..][..np]));
        for k in 0..nf {
            acc[k] += a[k].conj() * b[k];
        }
    }
    (0..nf)
        .map(|k| {
            let c = if k == 0 || (np.is_multiple_of(2) && k == np / 2) {
                1.0
            } else {
                2.0
            };
            acc[k] * (c / (rate * s2 * nseg as f64))
        })
        .collect()
}

#[test]
fn welch_equals_a_direct_dft_welch_on_a_random_record_to_1e_12() {
    let x = record(7, 2, 3_000);
    for cfg in configs() {
        let got = csd(&x[0], &x[1], 1000.0, &cfg).unwrap().density;
        let want = direct_csd(&x[0], &x[1], 1000.0, &cfg);
        let scale = want.iter().map(|z| z.norm()).fold(0.0, f64::max);
        for (k, (g, w)) in got.iter().zip(&want).enumerate() {
            assert!(
                (g - w).norm() <= 1e-12 * scale,
                "{cfg:?} bin {k}: {g} vs direct {w}"
            );
        }
        let p = welch(&x[0], 1000.0, &cfg).unwrap().density;
        let pw = direct_csd(&x[0], &x[0], 1000.0, &cfg);
        let scale = pw.iter().map(|z| z.re).fold(0.0, f64::max);
        for (g, w) in p.iter().zip(&pw) {
            assert!((g - w.re).abs() <= 1e-12 * scale, "{cfg:?}: psd {g} vs {w}");
        }
    }
}

#[test]
fn a_record_shorter_than_a_segment_and_a_bad_sample_are_typed_errors() {
    let cfg = WelchConfig::new(64);
    let x = record(1, 2, 200);
    let mut acc = H1Accumulator::new(1, 1, &cfg).unwrap();
    acc.push(&[&x[0][..63]], &[&x[1][..63]]).unwrap();
    match acc.finish(100.0) {
        Err(FrfError::Config {
            name: "nperseg", ..
        }) => {}
        other => panic!("{other:?}"),
    }
    // A NaN is refused with its index in the whole record; the accumulator is unchanged.
    let mut acc = H1Accumulator::new(1, 1, &cfg).unwrap();
    acc.push(&[&x[0][..50]], &[&x[1][..50]]).unwrap();
    let mut bad = x[1][50..60].to_vec();
    bad[3] = f64::NAN;
    match acc.push(&[&x[0][50..60]], &[&bad]) {
        Err(FrfError::NonFinite {
            channel, sample, ..
        }) => assert_eq!((channel.as_str(), sample), ("output 0", 53)),
        other => panic!("{other:?}"),
    }
    acc.push(&[&x[0][50..]], &[&x[1][50..]]).unwrap();
    let whole = h1(&[&x[0]], &[&x[1]], 100.0, &cfg).unwrap();
    assert!(bits(&acc.finish(100.0).unwrap()) == bits(&whole));
    assert!(WelchAccumulator::new(2, vec![(0, 2)], &cfg).is_err());
    assert!(H1Accumulator::new(1, 1, &WelchConfig::new(1)).is_err());
}

#[test]
fn record_h1_streamed_by_samples_equals_h1_record_bit_for_bit() {
    let n = 6_000;
    let x = record(9, 18, n);
    let col = |c: usize| x[c].clone();
    let rec = Record {
        rate_hz: 1000.0,
        t: (0..n).map(|k| k as f64 / 1000.0).collect(),
        fm: Some(std::array::from_fn(col)),
        fb: std::array::from_fn(|i| col(i + 6)),
        acc: std::array::from_fn(|i| col(i + 12)),
        clips: None,
    };
    let tu_inv = Matrix6::from_fn(|i, j| if i == j { 2.0 } else { 0.1 * (i + j) as f64 });
    let ty = Matrix6::from_diagonal(&Vector6::new(1.0, -1.0, 0.5, 2.0, 1.5, 0.25));
    let cfg = WelchConfig::new(512);
    let whole = h1_record(&rec, &tu_inv, &ty, &cfg).unwrap();
    let mut acc = H1RecordAccumulator::new(&tu_inv, &ty, &cfg).unwrap();
    let mut k = 0;
    while let Some(s) = rec.sample(k) {
        acc.push_sample(&s).unwrap();
        k += 1;
    }
    assert_eq!(acc.samples(), n);
    assert!(bits(&acc.finish(1000.0).unwrap()) == bits(&whole));
    // A sample without motor forces is refused.
    let mut acc = H1RecordAccumulator::new(&tu_inv, &ty, &cfg).unwrap();
    let mut s = rec.sample(0).unwrap();
    s.fm = None;
    assert!(matches!(acc.push_sample(&s), Err(FrfError::Record(_))));
}
