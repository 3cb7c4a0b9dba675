//! The streaming excitation ([`ExcitationStream`]) gives the samples and statistics of the
//! batch generators bit for bit (noise and multisine, RMS and peak scaling), in rows.

use flexhex::signal::excitation::{
    Amplitude, Excitation, ExcitationStream, MultisineConfig, NoiseConfig, band_limited_noise,
    multisine,
};

fn assert_same(batch: &Excitation, stream: ExcitationStream) {
    // The batch and stream statistics are one type: equal field by field, bit for bit.
    let (st, bt) = (stream.stats().clone(), &batch.stats);
    assert_eq!(st.len(), batch.len());
    assert_eq!(bt.samples, batch.len());
    assert_eq!(
        (st.rate_hz, st.band_hz, st.period_samples),
        (bt.rate_hz, bt.band_hz, bt.period_samples)
    );
    for i in 0..6 {
        assert_eq!(st.rms[i].to_bits(), bt.rms[i].to_bits(), "rms {i}");
        assert_eq!(st.peak[i].to_bits(), bt.peak[i].to_bits(), "peak {i}");
        assert_eq!(st.crest_factor[i].to_bits(), bt.crest_factor[i].to_bits());
    }
    let mut n = 0;
    for (k, row) in stream.enumerate() {
        for i in 0..6 {
            assert_eq!(
                row[i].to_bits(),
                batch.channels[i][k].to_bits(),
                "sample {k} channel {i}"
            );
        }
        n += 1;
    }
    assert_eq!(n, batch.len());
}

#[test]
fn noise_stream_is_band_limited_noise_bit_for_bit() {
    for (amplitude, order, seed) in [
        (Amplitude::Rms(1.0), 4, 0),
        (Amplitude::Peak(2.5), 6, 7),
        (Amplitude::Rms(3.0), 1, 42),
    ] {
        let cfg = NoiseConfig {
            samples: 12_345,
            cutoff_hz: 120.0,
            order,
            amplitude,
            seed,
            ..NoiseConfig::default()
        };
        let batch = band_limited_noise(&cfg).unwrap();
        assert_same(&batch, ExcitationStream::noise(&cfg).unwrap());
    }
}

#[test]
fn multisine_stream_is_multisine_bit_for_bit() {
    for (period, periods, amplitude) in [
        (512, 5, Amplitude::Rms(1.0)),
        (1000, 1, Amplitude::Peak(4.0)),
    ] {
        let cfg = MultisineConfig {
            period_samples: period,
            periods,
            low_hz: 10.0,
            high_hz: 400.0,
            amplitude,
            seed: 3,
            ..MultisineConfig::default()
        };
        let batch = multisine(&cfg).unwrap();
        assert_same(&batch, ExcitationStream::multisine(&cfg).unwrap());
    }
}

#[test]
fn stream_errors_are_the_batch_errors_and_overflow_is_found() {
    let bad = NoiseConfig {
        samples: 1,
        ..NoiseConfig::default()
    };
    assert_eq!(
        ExcitationStream::noise(&bad).unwrap_err(),
        band_limited_noise(&bad).unwrap_err()
    );
    let ok = ExcitationStream::noise(&NoiseConfig {
        samples: 1000,
        ..NoiseConfig::default()
    })
    .unwrap();
    assert_eq!(ok.first_non_finite(), None);
    // RMS 1e308 overflows the peak samples: the first non-finite one of channel 1 is found
    let huge = NoiseConfig {
        samples: 1000,
        amplitude: Amplitude::Rms(1e308),
        ..NoiseConfig::default()
    };
    let batch = band_limited_noise(&huge).unwrap();
    let (i, v) = ExcitationStream::noise(&huge)
        .unwrap()
        .first_non_finite()
        .unwrap();
    let want = batch
        .channels
        .iter()
        .enumerate()
        .find_map(|(i, ch)| ch.iter().find(|v| !v.is_finite()).map(|v| (i, *v)))
        .unwrap();
    assert_eq!((i, v), want);
}
