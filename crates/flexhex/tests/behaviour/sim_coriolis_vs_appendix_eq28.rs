//! The Coriolis term measured in the nonlinear simulation of the identification experiment
//! (Chen & McInroy Sec. IV-V: 80 Hz band-limited noise on all six voice coils, base at rest)
//! against the Appendix bound, eq. (28).

use flexhex::reference::{self, UW_STRUT_LENGTH};
use flexhex::signal::coriolis::{SIGMA_UNIFORM, energy_ratio_bound, energy_ratio_stationary};
use flexhex::signal::excitation::{Amplitude, NoiseConfig, band_limited_noise};
use flexhex::sim::{
    NonlinearConfig, NonlinearPlant, coriolis_energy_ratio, run_experiment_with_truth,
};
use std::f64::consts::PI;

#[test]
fn measured_coriolis_energy_ratio_is_below_eq_28() {
    let hex = reference::uw();
    let exc = band_limited_noise(&NoiseConfig {
        samples: 10_000,
        amplitude: Amplitude::Rms(5.0),
        seed: 7,
        ..NoiseConfig::default()
    })
    .unwrap();
    let chain = flexhex::reference::uw_chain();
    let mut plant = NonlinearPlant::new(&hex, NonlinearConfig::default()).unwrap();
    let exp = run_experiment_with_truth(&mut plant, &exc.channels, &chain, 1).unwrap();
    let sat = exp.record.clips.unwrap();
    assert_eq!(sat.total(), 0, "{sat:?}");
    let r = coriolis_energy_ratio(&exp).unwrap();
    let stroke = chain.stroke_m;
    let bound = energy_ratio_bound(UW_STRUT_LENGTH, stroke, 160.0 * PI, SIGMA_UNIFORM).unwrap();
    // The stationary estimate with the measured RMS extension as sigma A.
    let tr = &exp.truth;
    let n = exp.record.len() as f64;
    let rms_ext = (tr
        .extension
        .iter()
        .flat_map(|c| c.iter())
        .map(|e| e * e)
        .sum::<f64>()
        / (6.0 * n))
        .sqrt();
    let sigma = rms_ext / (0.5 * stroke);
    let stationary = energy_ratio_stationary(UW_STRUT_LENGTH, stroke, sigma).unwrap();
    println!(
        "80 Hz noise, RMS 5 N per coil: peak |l - l0| {:.3?} mm (stroke {:.3} mm); measured \
         Coriolis E2/E1 = {:.2e} (per strut {:?}), fixed-axis ratio {:.2e}; eq. (28) bound \
         {bound:.4}; stationary estimate at sigma = {sigma:.3}: {stationary:.2e}",
        sat.max_abs_extension_m.map(|e| e * 1e3),
        stroke * 1e3,
        r.coriolis_total,
        r.coriolis.map(|x| format!("{x:.2e}")),
        r.fixed_axis_total
    );
    assert!(r.coriolis_total > 1e-10, "{}", r.coriolis_total);
    assert!(r.coriolis_total < bound);
    assert!(r.fixed_axis_total < bound);
}
