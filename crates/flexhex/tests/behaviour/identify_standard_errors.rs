//! Issue 12: the batch-means standard errors of the identified Mp
//! (`flexhex::identify::uncertainty`) cover the true error: over 50 simulated experiments of
//! the linear `uw` plant (excitation and sensor noise seeded per experiment, true Mp = the
//! design's), about 95 % of the 36 entries lie within two standard errors of the truth
//! (t with 15 degrees of freedom: 93.6 % expected).

use flexhex::model::JointSpaceModel;
use flexhex::scenario::calibrate::identify_with_errors;
use flexhex::signal::excitation::{Amplitude, NoiseConfig, band_limited_noise};
use flexhex::sim::{LinearPlant, run_experiment};

#[test]
fn identify_mp_standard_errors_cover_the_true_error_monte_carlo() {
    let hex = flexhex::reference::uw();
    let mp = JointSpaceModel::new(&hex).unwrap().mp;
    let (mut inside, mut total) = (0usize, 0usize);
    for e in 0..50u64 {
        let exc = band_limited_noise(&NoiseConfig {
            samples: 16_384,
            amplitude: Amplitude::Rms(4.0),
            seed: 100 + e,
            ..NoiseConfig::default()
        })
        .unwrap();
        let mut plant = LinearPlant::new(&hex, 1.0 / 5000.0).unwrap();
        let rec = run_experiment(
            &mut plant,
            &exc.channels,
            &flexhex::reference::uw_chain(),
            500 + e,
        )
        .unwrap();
        let (id, se) = identify_with_errors(&rec).unwrap();
        let se = se.expect("16 segments of 1024 samples");
        assert_eq!(se.segments, 16);
        for i in 0..6 {
            for j in 0..6 {
                let err = (id.spde.x[(i, j)] - mp[(i, j)]).abs();
                assert!(se.se[(i, j)] > 0.0);
                inside += usize::from(err <= 2.0 * se.se[(i, j)]);
                total += 1;
            }
        }
    }
    let coverage = inside as f64 / total as f64;
    println!("coverage of two standard errors: {coverage:.3} ({inside} of {total})");
    assert!(
        (0.88..=0.99).contains(&coverage),
        "coverage {coverage} outside 0.88..0.99"
    );
}
