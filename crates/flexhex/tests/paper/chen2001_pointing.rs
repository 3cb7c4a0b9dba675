//! Chen 2001 Figs. 2.4-2.5 through the library ([`flexhex::scenario::chen2001_pointing`]): the
//! new pointing decoupler (eqs. 2.31-2.32) built from the SPDE-identified Mp separates
//! `theta_x` from `theta_y` better than the first two columns of J (eq. 2.24).

use flexhex::scenario::NoProgress;
use flexhex::scenario::chen2001_pointing::{Options, run};

#[test]
fn chen2001_figs_2_4_2_5_new_pointing_decoupler_beats_the_j_columns() {
    let res = run(&Options::default(), &NoProgress).unwrap();
    let names: Vec<&str> = res.validations.iter().map(|v| v.name).collect();
    assert_eq!(names, ["jacobian_columns", "new_method"]);
    let (j, new) = (&res.validations[0], &res.validations[1]);
    println!(
        "separation over 1-20 Hz: J columns {:.2} dB, new method {:.2} dB",
        j.separation_db, new.separation_db
    );
    // Fig. 2.5: about 20 dB between the two channels for the new method; better than the
    // J columns of Fig. 2.4.
    assert!(new.separation_db >= 20.0, "{}", new.separation_db);
    assert!(new.separation_db > j.separation_db);
    // The new method follows two modes; the J columns follow none.
    assert!(new.decoupler.modes.is_some() && j.decoupler.modes.is_none());
    // Coherent estimates over the reported band.
    let f = &new.frf.freq_hz;
    for k in (0..f.len()).filter(|&k| f[k] >= 1.0 && f[k] <= 20.0) {
        assert!(new.frf.ordinary_coherence(0, 0)[k] > 0.9, "{} Hz", f[k]);
    }
    assert_eq!(res.identification_samples, 262_144);
    assert!(res.mp_identified.iter().all(|x| x.is_finite()));
}
