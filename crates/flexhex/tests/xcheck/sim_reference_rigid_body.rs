//! The nonlinear plant with gravity off and ideal sensors (`sim::simulate`, the library side of
//! `flexhex simulate --no-gravity --ideal-sensors`) on `uw` against an independent rigid-body
//! computation: `tests/data/sim_reference/make.py` (Newton-Euler in body axes, axial strut
//! masses, scipy `solve_ivp` DOP853 at rtol 1e-12), 2 s of 20 N RMS random forces at 5 kHz.
//! See `tests/data/sim_reference/README.md`.

use crate::common::rows;
use flexhex::sim::{PlantInput, PlantKind, PlantOutput, SimulateOptions, simulate};
use nalgebra::Vector3;
use serde_json::Value;

const DIR: &str = concat!(
    env!("CARGO_MANIFEST_DIR"),
    "/../../tests/data/sim_reference"
);

/// The excitation as `flexhex simulate` reads it: rate from the time column, six channels.
fn excitation() -> (f64, Vec<Vec<f64>>) {
    let text = std::fs::read_to_string(format!("{DIR}/excitation.csv")).unwrap();
    let mut lines = text.lines();
    assert_eq!(lines.next().unwrap(), "time,fm1,fm2,fm3,fm4,fm5,fm6");
    let mut t = Vec::new();
    let mut fm = vec![Vec::new(); 6];
    for l in lines {
        let v: Vec<f64> = l.split(',').map(|c| c.parse().unwrap()).collect();
        t.push(v[0]);
        for i in 0..6 {
            fm[i].push(v[1 + i]);
        }
    }
    let rate = (t.len() - 1) as f64 / (t[t.len() - 1] - t[0]);
    (rate, fm)
}

/// max |ours - ref| / max |ref| over the listed columns of a group.
fn rel_err(ours: &[Vec<f64>], reference: &[Vec<f64>], cols: std::ops::Range<usize>) -> f64 {
    let (mut err, mut peak) = (0.0f64, 0.0f64);
    for (a, b) in ours.iter().zip(reference) {
        for c in cols.clone() {
            err = err.max((a[c] - b[c]).abs());
            peak = peak.max(b[c].abs());
        }
    }
    err / peak
}

#[test]
fn simulate_no_gravity_ideal_sensors_matches_independent_rigid_body_to_1e_8() {
    let reference: Value =
        serde_json::from_str(&std::fs::read_to_string(format!("{DIR}/reference.json")).unwrap())
            .unwrap();
    // The stored hexapod is the `uw` preset (the script reads examples/uw.toml).
    let hex = flexhex::reference::uw();
    let h = &reference["hexapod"];
    let base = rows(&h["base_b"]);
    let top = rows(&h["payload_b"]);
    for i in 0..6 {
        let p_b = hex.home_bp * hex.payload_p[i];
        for k in 0..3 {
            assert!((hex.base_b[i][k] - base[i][k]).abs() < 1e-15);
            assert!((p_b[k] - top[i][k]).abs() < 1e-15);
        }
        assert_eq!(hex.struts[i].stiffness, h["stiffness"][i].as_f64().unwrap());
        assert_eq!(hex.struts[i].damping, h["damping"][i].as_f64().unwrap());
        assert_eq!(
            hex.struts[i].moving_mass,
            h["moving_mass"][i].as_f64().unwrap()
        );
    }
    assert_eq!(hex.payload.mass, h["mass"].as_f64().unwrap());

    let (rate, fm) = excitation();
    assert_eq!(rate, reference["rate_hz"].as_f64().unwrap());
    let mut opts = SimulateOptions::new(flexhex::sim::ChainConfig {
        sample_rate_hz: rate,
        ..flexhex::reference::uw_chain()
    });
    opts.plant = PlantKind::Nonlinear;
    opts.ideal_sensors = true;
    opts.gravity_u = Some(Vector3::zeros());
    let idx: Vec<usize> = reference["index"]
        .as_array()
        .unwrap()
        .iter()
        .map(|v| v.as_u64().unwrap() as usize)
        .collect();
    let names = ["fb", "acc", "dl", "ld", "pose", "twist", "acc_home"];
    let mut ours: Vec<Vec<Vec<f64>>> = vec![Vec::new(); names.len()];
    let mut next = 0;
    let rec = simulate(&hex, &fm, &opts, |k, _: &PlantInput, o: &PlantOutput| {
        if next < idx.len() && idx[next] == k {
            next += 1;
            let q = o.rotation_from_home();
            let r = &o.chi_rate;
            let groups: [Vec<f64>; 7] = [
                o.f_b.as_slice().to_vec(),
                o.acc.as_slice().to_vec(),
                o.extension.as_slice().to_vec(),
                o.extension_rate.as_slice().to_vec(),
                vec![o.chi[3], o.chi[4], o.chi[5], q.w, q.i, q.j, q.k],
                vec![r[3], r[4], r[5], r[0], r[1], r[2]],
                o.acc_fixed.as_slice().to_vec(),
            ];
            for (g, v) in groups.into_iter().enumerate() {
                ours[g].push(v);
            }
        }
    })
    .unwrap();
    assert_eq!(next, idx.len());
    // ideal sensors: the record is the truth
    for i in 0..6 {
        assert_eq!(rec.fm.as_ref().unwrap()[i], fm[i]);
    }
    let clips = rec.clips.unwrap();
    assert_eq!(
        clips.dac.iter().sum::<usize>() + clips.force_adc.iter().sum::<usize>(),
        0
    );
    let sig = &reference["signals"];
    let mut worst = 0.0f64;
    for (g, name) in names.iter().enumerate() {
        let r = rows(&sig[name]);
        assert_eq!(r.len(), ours[g].len());
        // pose: the translation and the quaternion's vector part each against their own peak
        let parts: Vec<(String, std::ops::Range<usize>)> = if *name == "pose" {
            vec![("pose xyz".into(), 0..3), ("pose qxyz".into(), 4..7)]
        } else {
            vec![(name.to_string(), 0..r[0].len())]
        };
        for (label, cols) in parts {
            let e = rel_err(&ours[g], &r, cols);
            println!("{label}: max error / peak {e:.2e}");
            worst = worst.max(e);
        }
        if *name == "pose" {
            let e = ours[g]
                .iter()
                .zip(&r)
                .map(|(a, b)| (a[3] - b[3]).abs())
                .fold(0.0, f64::max);
            assert!(e < 1e-12, "qw differs by {e:e}");
        }
    }
    assert!(worst < 1e-8, "worst relative error {worst:e}");
}
