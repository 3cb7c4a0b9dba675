//! The Yang 2016 experiments through the library's experiment layer
//! (`flexhex::scenario::{yang2016_modes, yang2016_fig8, mvs_tracking, yang2016_gains}`), the
//! functions the `flexhex reproduce yang2016-*` targets and `flexhex mvs` call. Short
//! horizons and a 20 kHz controller for the tracking runs; the full runs are the reproduce
//! targets.

#![allow(clippy::needless_range_loop)]

use flexhex::mvs::ParamWarning;
use flexhex::mvs::control::GainScaling;
use flexhex::reference::yang2016;
use flexhex::scenario::mvs_tracking::{self, AppliedRobust, ControllerKind};
use flexhex::scenario::yang2016_gains::{self, ROBUST_VARIANTS};
use flexhex::scenario::{NoProgress, ScenarioError, yang2016_fig8, yang2016_modes};

#[test]
fn fig6_modes_within_7_percent_of_fem_and_table2_inertia_warns() {
    let s = yang2016_modes::run(&yang2016_modes::Options::default(), &NoProgress).unwrap();
    assert!(s.within_7_percent_of_fem);
    let f = s.comparison.modes.natural_frequencies_hz;
    for k in 0..6 {
        let dev = (f[k] - yang2016::FEM_FIG6_HZ[k]) / yang2016::FEM_FIG6_HZ[k];
        assert!(dev.abs() < 0.07, "mode {}: {} Hz", k + 1, f[k]);
        assert!((100.0 * dev - s.comparison.deviation_percent[k]).abs() < 1e-12);
    }
    assert!(s.comparison.warnings.iter().any(|w| matches!(
        w,
        ParamWarning::InertiaTriangle { inequality, .. } if inequality.contains("Izz")
    )));
    // Removing the flexures or the legs' mass moves every mode the expected way.
    for k in 0..6 {
        assert!(s.membranes_only_hz[k] <= f[k] + 1e-9, "mode {k}");
        assert!(s.massless_legs_hz[k] >= f[k] - 1e-9, "mode {k}");
    }
}

#[test]
fn modes_log_sensitivities_to_all_stiffnesses_sum_to_one_half() {
    // f scales as sqrt(stiffness): scaling k_e and k_theta together by s scales every
    // frequency by sqrt(s), so the two log-sensitivities add up to 1/2 (to O(ln^2 s)).
    let s = yang2016_modes::run(&yang2016_modes::Options::default(), &NoProgress).unwrap();
    assert_eq!(s.log_sensitivity.len(), 7);
    let get = |name: &str| {
        s.log_sensitivity
            .iter()
            .find(|x| x.parameter.starts_with(name))
            .unwrap()
            .d_ln_f_d_ln_p
    };
    let (ke, kt) = (get("membrane_stiffness"), get("flexure_stiffness"));
    for k in 0..6 {
        assert!(
            (ke[k] + kt[k] - 0.5).abs() < 1e-3,
            "mode {k}: {}",
            ke[k] + kt[k]
        );
    }
    let bad = yang2016_modes::Options {
        sensitivity_factor: 1.0,
        ..Default::default()
    };
    assert!(matches!(
        yang2016_modes::run(&bad, &NoProgress),
        Err(ScenarioError::Option { .. })
    ));
}

#[test]
fn sec5_fig8_cosimulation_reproduces_accelerations_within_half_a_percent() {
    let r = yang2016_fig8::run(&yang2016_fig8::Options::default(), &NoProgress).unwrap();
    assert_eq!(r.relative_error, r.cosimulation.relative_error());
    for a in 0..6 {
        assert!(
            r.relative_error[a] < 5e-3,
            "axis {a}: {:e}",
            r.relative_error[a]
        );
    }
}

fn short(gain: f64) -> mvs_tracking::Options {
    mvs_tracking::Options {
        gain,
        sample_rate_hz: 20_000.0,
        duration_s: 0.2,
        ..Default::default()
    }
}

#[test]
fn table4_final_gains_track_table3_within_1_percent_sec6_3() {
    let r = mvs_tracking::run(&short(yang2016::FINAL_GAIN), &NoProgress).unwrap();
    let out = &r.outcome;
    assert!(out.diverged_at_s.is_none());
    let c = out.comparison.as_ref().unwrap();
    assert_eq!(c.frequencies_hz, yang2016::TABLE3_FREQUENCIES_HZ.to_vec());
    let (worst, _, _) = c.worst();
    assert!(worst < 1.0, "worst {worst} %");
    assert!((out.analysis_window_s - 0.1).abs() < 1e-12);
    assert_eq!(r.run.time.len() - out.start, 2000);
    let lin = out.linear.as_ref().unwrap();
    assert!(lin.linear.sampled_stable());
    assert!(lin.predicted_worst_percent().unwrap() < 1.0);
    assert!(matches!(out.robust, AppliedRobust::BoundaryLayer { .. }));
}

#[test]
fn sec6_3_gain_minus_10_is_unstable_and_ctc_has_no_linear_prediction() {
    let r = mvs_tracking::run(&short(-10.0), &NoProgress).unwrap();
    let lin = r.outcome.linear.as_ref().unwrap();
    assert!(!lin.linear.sampled_stable());
    let ctc = mvs_tracking::Options {
        controller: ControllerKind::Ctc,
        ..short(yang2016::FINAL_GAIN)
    };
    let r = mvs_tracking::run(&ctc, &NoProgress).unwrap();
    assert!(r.outcome.linear.is_none());
    assert_eq!(r.outcome.robust, AppliedRobust::Ctc);
}

#[test]
fn tracking_options_out_of_range_name_the_option() {
    let cases = [
        (
            mvs_tracking::Options {
                offset: -1.0,
                ..short(1.0)
            },
            "--offset",
        ),
        (
            mvs_tracking::Options {
                duration_s: 0.1,
                ..short(1.0)
            },
            "--duration",
        ),
        (
            mvs_tracking::Options {
                layer_bandwidth_hz: Some(-1.0),
                ..short(1.0)
            },
            "--layer-bandwidth-hz",
        ),
        (
            mvs_tracking::Options {
                sample_rate_hz: 0.0,
                ..short(1.0)
            },
            "--sample-rate",
        ),
    ];
    for (o, name) in cases {
        match mvs_tracking::run(&o, &NoProgress) {
            Err(ScenarioError::Option { option, .. }) => assert_eq!(option, name),
            other => panic!("{name}: {other:?}"),
        }
    }
}

#[test]
fn gain_study_default_reading_cases_and_fig10_trace() {
    let o = yang2016_gains::Options {
        scalings: vec![GainScaling::ModelInertia],
        offsets: vec![yang2016::MODEL_OFFSET],
        gains: vec![-10.0, yang2016::FINAL_GAIN],
        robust_variants: vec![ROBUST_VARIANTS[0]],
        sample_rate_hz: 20_000.0,
        duration_s: 0.2,
        ..Default::default()
    };
    let s = yang2016_gains::run(&o, &NoProgress).unwrap();
    assert_eq!(s.cases.len(), 2);
    assert!(s.cases.iter().all(|c| c.default_reading));
    let fig10 = s.fig10.as_ref().unwrap();
    assert_eq!(
        fig10.t.len(),
        (0.2 * 20_000.0_f64) as usize / o.trace_stride
    );
    assert_eq!(fig10.t.len(), fig10.achieved.len());
    assert!(s.fig11.is_none());
    let pred =
        |c: &yang2016_gains::GainCase| c.outcome.linear.as_ref().unwrap().linear.sampled_stable();
    assert!(!pred(&s.cases[0]));
    assert!(pred(&s.cases[1]));
    assert!(s.cases[1].outcome.diverged_at_s.is_none());
}
