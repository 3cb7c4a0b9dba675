//! `scenario::tolerance`: zero spread gives the nominal values exactly; the percentile band
//! widens with the spread; the central-difference sensitivities predict a small
//! perturbation to first order (against a direct rerun) and obey the homogeneity of the
//! model (Cartesian stiffness linear in the strut stiffnesses, natural frequencies of degree
//! 1/2 in the stiffnesses and -1/2 in the masses); shards merge into exactly the single run.

use flexhex::reference;
use flexhex::scenario::NoProgress;
use flexhex::scenario::shard::{Shard, merge, run_all, run_shard};
use flexhex::scenario::tolerance::{
    N_PARAMETERS, Options, Outcome, Spread, outputs_at, run, sensitivities,
};

fn opts(hex: &flexhex::geometry::Hexapod, spread: Spread, experiments: usize) -> Options {
    Options {
        experiments,
        seed: 3,
        ..Options::new(hex, spread)
    }
}

fn scaled(s: Spread, f: f64) -> Spread {
    Spread {
        joint_position_m: s.joint_position_m * f,
        strut_stiffness_rel: s.strut_stiffness_rel * f,
        strut_damping_rel: s.strut_damping_rel * f,
        strut_moving_mass_rel: s.strut_moving_mass_rel * f,
        payload_mass_rel: s.payload_mass_rel * f,
        payload_com_m: s.payload_com_m * f,
        payload_inertia_rel: s.payload_inertia_rel * f,
    }
}

fn index(r: &Outcome, name: &str) -> usize {
    r.outputs.iter().position(|o| o.name == name).unwrap()
}

#[test]
fn zero_spread_gives_the_nominal_values_exactly() {
    for hex in [reference::uw(), reference::cubic()] {
        let o = opts(&hex, Spread::default(), 20);
        let r = run(&o, &NoProgress).unwrap();
        let direct = outputs_at(&o, &[0.0; N_PARAMETERS]).unwrap().unwrap();
        assert_eq!(r.failures, 0);
        assert_eq!(r.outputs.len(), direct.len());
        for (s, d) in r.outputs.iter().zip(&direct) {
            assert_eq!(s.nominal, *d, "{}", s.name);
            assert_eq!(s.percentiles, [*d; 3], "{}", s.name);
            assert_eq!(s.mean, *d, "{}", s.name);
            assert_eq!(s.std, 0.0, "{}", s.name);
            assert_eq!(s.first_order_std.unwrap_or(0.0), 0.0, "{}", s.name);
        }
        // The nominal modes are the model's.
        let m = flexhex::model::JointSpaceModel::new(&hex)
            .unwrap()
            .modes()
            .unwrap();
        for k in 0..6 {
            assert_eq!(
                r.outputs[k].nominal, m.natural_frequencies_hz[k],
                "mode {k}"
            );
        }
        // The nominal decouplers of a design with equal struts are exact: separation at the cap.
        for d in ["similarity", "congruence"] {
            let k = index(&r, &format!("separation_db.{d}"));
            assert!(
                r.outputs[k].nominal > 250.0,
                "{d}: {}",
                r.outputs[k].nominal
            );
        }
    }
}

#[test]
fn percentile_band_widens_with_the_spread() {
    let hex = reference::uw();
    let widths: Vec<Vec<f64>> = [0.5, 1.0, 2.0]
        .iter()
        .map(|&f| {
            let r = run(&opts(&hex, scaled(Spread::typical(), f), 200), &NoProgress).unwrap();
            assert_eq!(r.failures, 0);
            r.outputs
                .iter()
                .map(|o| o.percentiles[2] - o.percentiles[0])
                .collect()
        })
        .collect();
    let r = run(&opts(&hex, Spread::typical(), 2), &NoProgress).unwrap();
    for (k, o) in r.outputs.iter().enumerate() {
        if o.name.starts_with("mode") || o.name.starts_with("stiffness_") {
            assert!(
                widths[0][k] < widths[1][k] && widths[1][k] < widths[2][k],
                "{}: 5-95 % widths {} {} {}",
                o.name,
                widths[0][k],
                widths[1][k],
                widths[2][k]
            );
            // Small spreads: the band scales about linearly (within 25 %).
            let ratio = widths[1][k] / widths[0][k];
            assert!((ratio - 2.0).abs() < 0.5, "{}: ratio {ratio}", o.name);
        }
    }
    // The exact nominal decouplers lose separation under the spread.
    let r = run(&opts(&hex, Spread::typical(), 200), &NoProgress).unwrap();
    let k = index(&r, "separation_db.congruence");
    assert!(r.outputs[k].percentiles[2] < 100.0, "{:?}", r.outputs[k]);
}

/// A deterministic pseudo-random deviation of about `scale` standard deviations.
fn deviation(o: &Options, scale: f64) -> [f64; N_PARAMETERS] {
    let p = o.parameters();
    std::array::from_fn(|j| scale * p[j].std * (((j * 37 + 11) % 17) as f64 / 8.0 - 1.0))
}

#[test]
fn sensitivity_predicts_a_small_perturbation_to_first_order() {
    for hex in [reference::uw(), reference::cubic()] {
        let o = opts(&hex, Spread::typical(), 2);
        let s = sensitivities(&o).unwrap().matrix;
        let r = run(&o, &NoProgress).unwrap();
        let y0 = outputs_at(&o, &[0.0; N_PARAMETERS]).unwrap().unwrap();
        let d = deviation(&o, 1e-2);
        let y = outputs_at(&o, &d).unwrap().unwrap();
        let mut checked = 0;
        for (k, out) in r.outputs.iter().enumerate() {
            // Smooth outputs only: a mode at least 2 % from its neighbours (a repeated one
            // splits as |d|, a near one couples at second order over the small gap), the
            // Cartesian stiffness. (The RGA number sums moduli: entries that vanish at a
            // symmetric nominal make it a cusp.)
            let f = &y0[..6];
            let isolated = k < 6
                && (k == 0 || (f[k] - f[k - 1]) > 2e-2 * f[k])
                && (k == 5 || (f[k + 1] - f[k]) > 2e-2 * f[k]);
            let smooth = isolated || out.name.starts_with("stiffness_");
            if !smooth {
                continue;
            }
            let predicted: f64 = s[k].iter().zip(&d).map(|(s, d)| s.unwrap() * d).sum();
            let actual = y[k] - y0[k];
            assert!(actual != 0.0, "{}", out.name);
            assert!(
                (predicted - actual).abs() <= 1e-2 * actual.abs(),
                "{} of {}: first order {predicted:e}, rerun {actual:e}",
                out.name,
                hex.name
            );
            checked += 1;
        }
        assert!(checked >= 7, "{checked}");
    }
}

#[test]
fn sensitivities_obey_the_homogeneity_of_the_model() {
    let hex = reference::uw();
    let o = opts(&hex, Spread::typical(), 2);
    let r = run(&o, &NoProgress).unwrap();
    let p = o.parameters();
    let cols = |prefix: &str, suffix: &str| -> Vec<usize> {
        (0..p.len())
            .filter(|&j| p[j].name.starts_with(prefix) && p[j].name.ends_with(suffix))
            .collect()
    };
    let stiff = cols("strut", "_stiffness");
    assert_eq!(stiff.len(), 6);
    let masses: Vec<usize> = cols("strut", "_moving_mass")
        .into_iter()
        .chain(cols("payload_mass", ""))
        .chain(cols("payload_inertia_", ""))
        .collect();
    assert_eq!(masses.len(), 10);
    let sum = |k: usize, js: &[usize]| -> f64 {
        js.iter().map(|&j| r.sensitivities[k][j].unwrap()).sum()
    };
    for (k, out) in r.outputs.iter().enumerate() {
        if out.name.starts_with("stiffness_") {
            // J^T K J is linear in the k_i: sum_i k_i d/dk_i = itself.
            let s = sum(k, &stiff);
            assert!(
                (s - out.nominal).abs() <= 1e-6 * out.nominal,
                "{}: {s} vs {}",
                out.name,
                out.nominal
            );
            assert_eq!(sum(k, &masses), 0.0, "{}", out.name);
        }
    }
    // f ~ sqrt(k / m), per group of equal modes (the central difference of a repeated mode
    // gives the pair's mean rate only to first order in step / gap).
    let f: Vec<f64> = r.outputs[..6].iter().map(|o| o.nominal).collect();
    let mut start = 0;
    while start < 6 {
        let mut end = start + 1;
        while end < 6 && f[end] - f[end - 1] <= 1e-9 * f[end] {
            end += 1;
        }
        let group: f64 = f[start..end].iter().sum();
        let (sk, sm): (f64, f64) = (start..end)
            .map(|k| (sum(k, &stiff), sum(k, &masses)))
            .fold((0.0, 0.0), |a, b| (a.0 + b.0, a.1 + b.1));
        assert!(
            (sk - group / 2.0).abs() <= 1e-6 * group,
            "modes {}..={}: {sk} vs {}",
            start + 1,
            end,
            group / 2.0
        );
        assert!(
            (sm + group / 2.0).abs() <= 1e-6 * group,
            "modes {}..={}: {sm} vs {}",
            start + 1,
            end,
            -group / 2.0
        );
        start = end;
    }
}

#[test]
fn shards_merge_into_exactly_the_single_run() {
    let o = opts(&reference::cubic(), Spread::typical(), 37);
    let single = run_all(&o, &NoProgress).unwrap();
    assert_eq!(single, run(&o, &NoProgress).unwrap());
    let mut parts: Vec<_> = Shard::all(4)
        .map(|s| run_shard(&o, s, &NoProgress).unwrap())
        .collect();
    parts.reverse();
    assert_eq!(merge(parts).unwrap(), single);
    // A different seed is a different study.
    let other = Options { seed: 4, ..o };
    assert_ne!(run(&other, &NoProgress).unwrap(), single);
}

#[test]
fn bad_spread_and_options_are_option_errors_naming_the_field() {
    let hex = reference::uw();
    let e = run(
        &opts(
            &hex,
            Spread {
                strut_stiffness_rel: -0.1,
                ..Spread::default()
            },
            10,
        ),
        &NoProgress,
    )
    .unwrap_err();
    assert_eq!(
        e.to_string(),
        "--spread strut_stiffness_rel: -0.1: must be finite and non-negative"
    );
    let e = run(&opts(&hex, Spread::typical(), 1), &NoProgress).unwrap_err();
    assert!(
        e.to_string().starts_with("--experiments: 1: at least 2"),
        "{e}"
    );
    let e = run(
        &Options {
            band_hz: Some([10.0, 5.0]),
            ..opts(&hex, Spread::typical(), 10)
        },
        &NoProgress,
    )
    .unwrap_err();
    assert!(e.to_string().starts_with("--band: 10 5"), "{e}");
}
