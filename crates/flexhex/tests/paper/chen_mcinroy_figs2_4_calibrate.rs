//! The calibration pipeline through the library ([`flexhex::scenario::calibrate`]): the
//! paper's UW experiment (Chen & McInroy Figs. 2-4), calibration from a measured record, and
//! the pipeline's errors.

use flexhex::data::Record;
use flexhex::frf::FrfError;
use flexhex::scenario::calibrate::{self, CalibrateError, MeasuredOptions};
use flexhex::scenario::chen2002_decoupling::{self, PAPER_CLAIMS};
use flexhex::scenario::{NoProgress, Progress, ScenarioError};
use flexhex::signal::excitation::{Amplitude, NoiseConfig, band_limited_noise};
use flexhex::sim::{LinearPlant, run_experiment};
use std::sync::Mutex;

/// Records the stages a run reports.
#[derive(Default)]
struct Log(Mutex<Vec<(String, u64, u64)>>);

impl Progress for Log {
    fn start(&self, label: &str, total: u64) {
        self.0.lock().unwrap().push((label.to_string(), total, 0));
    }
    fn advance(&self, n: u64) {
        if let Some(last) = self.0.lock().unwrap().last_mut() {
            last.2 += n;
        }
    }
    fn finish(&self) {}
}

#[test]
fn chen_mcinroy_figs_2_to_4_identified_mp_decouples_channel_5_best() {
    let log = Log::default();
    let out = chen2002_decoupling::run(&chen2002_decoupling::Options { seed: 1 }, &log).unwrap();
    let cal = &out.calibration;
    let sep: Vec<(&str, f64)> = cal
        .validations
        .iter()
        .map(|v| (v.name, v.separation_db))
        .collect();
    println!("channel-5 separation (dB): {sep:?}");
    let names: Vec<&str> = PAPER_CLAIMS.iter().map(|c| c.decoupler).collect();
    assert_eq!(
        sep.iter().map(|s| s.0).collect::<Vec<_>>(),
        names,
        "one validation per claim, in order"
    );
    let (jt, design, identified) = (sep[0].1, sep[1].1, sep[2].1);
    // Fig. 4 / 2.3: the identified-Mp decoupler separates channel 5 about 20 dB better than
    // the J^T one (Fig. 2 / 2.1); it also beats the design-Mp decoupler (Fig. 3 / 2.2).
    assert!(
        identified > jt + 10.0,
        "identified {identified} vs J^T {jt}"
    );
    assert!(
        identified > design + 10.0,
        "identified {identified} vs design {design}"
    );
    assert!(identified >= 30.0, "{identified}");
    let rga: Vec<f64> = cal.validations.iter().map(|v| v.rga_number).collect();
    assert!(rga[2] < rga[1] && rga[2] < rga[0], "{rga:?}");
    // SPDE recovers the true plant's Mp far better than the design model knows it.
    let (e_id, e_design) = (
        cal.mp_relative_error.unwrap(),
        cal.design_relative_error.unwrap(),
    );
    assert!(
        e_id < 0.1 * e_design,
        "identified {e_id} vs design {e_design}"
    );
    // Nothing clipped or left the stroke in any experiment (the record says so).
    assert_eq!(cal.saturation.unwrap().total(), 0);
    for v in &cal.validations {
        assert_eq!(v.saturation.unwrap().total(), 0, "{}", v.name);
    }
    assert!(
        cal.coriolis.is_some(),
        "nonlinear plant: measured Coriolis ratio"
    );
    let stages: Vec<(String, u64, u64)> = log.0.into_inner().unwrap();
    assert_eq!(
        stages,
        vec![
            ("identification experiment".to_string(), 1, 1),
            ("SPDE estimate of Mp".to_string(), 1, 1),
            ("validation experiments".to_string(), 3, 3),
        ]
    );
}

/// A record of the linear `cubic` plant (the UW struts, centre of mass 12 mm lower) at 5 kHz.
fn cubic_record(samples: usize) -> Record {
    let hex = flexhex::reference::preset("cubic").unwrap();
    let exc = band_limited_noise(&NoiseConfig {
        samples,
        amplitude: Amplitude::Rms(4.0),
        seed: 3,
        ..NoiseConfig::default()
    })
    .unwrap();
    let mut plant = LinearPlant::new(&hex, 1.0 / 5000.0).unwrap();
    run_experiment(
        &mut plant,
        &exc.channels,
        &flexhex::reference::uw_chain(),
        1,
    )
    .unwrap()
}

#[test]
fn measured_record_identified_decoupler_beats_the_design_model() {
    // The true plant (cubic) differs from the design (uw): calibrating the design on the
    // record, the identified Mp is the true plant's, so its decoupler separates better and
    // has the smaller RGA number.
    let rec = cubic_record(32_768);
    let opts = MeasuredOptions {
        nperseg: Some(2048),
        ..MeasuredOptions::new(flexhex::reference::uw())
    };
    let cal = calibrate::run_measured(&opts, &rec).unwrap();
    let (b, c) = (&cal.validations[1], &cal.validations[2]);
    assert_eq!(
        (b.name, c.name),
        ("design_similarity", "identified_similarity")
    );
    assert!(
        c.separation_db > b.separation_db,
        "{} vs {}",
        c.separation_db,
        b.separation_db
    );
    assert!(
        c.rga_number < b.rga_number,
        "{} vs {}",
        c.rga_number,
        b.rga_number
    );
    assert!(cal.mp_relative_error.is_none() && cal.mp_true.is_none());
    assert_eq!(cal.samples, 32_768);
    // The simulated record knows its clip counts; the validations ran no experiment.
    assert_eq!(cal.saturation, rec.clips);
    assert!(cal.validations.iter().all(|v| v.saturation.is_none()));
    // The same record without its clip counts (as read from a file) calibrates identically.
    let unknown = Record {
        clips: None,
        ..rec.clone()
    };
    let again = calibrate::run_measured(&opts, &unknown).unwrap();
    assert_eq!(again.validations, cal.validations);
    assert_eq!(again.saturation, None);
}

#[test]
fn calibration_errors_name_the_problem() {
    let rec = cubic_record(8192);
    let mut opts = MeasuredOptions::new(flexhex::reference::uw());
    opts.nperseg = Some(1024);
    // No motor forces: the validation FRFs cannot be estimated.
    let no_fm = Record {
        fm: None,
        ..rec.clone()
    };
    let e = calibrate::run_measured(&opts, &no_fm).unwrap_err();
    assert!(
        matches!(e, CalibrateError::Frf(FrfError::Record(_))),
        "{e:?}"
    );
    assert!(e.to_string().contains("fm1..fm6"), "{e}");
    opts.channel = 6;
    let e = calibrate::run_measured(&opts, &rec).unwrap_err();
    assert_eq!(e.to_string(), "channel must be 0..=5, got 6");
    assert_eq!(
        ScenarioError::from(e),
        ScenarioError::option("channel", "channel must be 0..=5, got 6")
    );
    let sim = calibrate::Options {
        validation_rms_n: 0.0,
        ..calibrate::Options::default()
    };
    let e = calibrate::run(&sim, &NoProgress).unwrap_err();
    assert!(
        matches!(
            e,
            CalibrateError::Parameter {
                field: "validation_rms_n",
                ..
            }
        ),
        "{e:?}"
    );
}
