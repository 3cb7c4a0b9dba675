//! Chen 2001 Sec. 3.4, Fig. 3.2 through the library ([`flexhex::scenario::chen2001_fig3_2`]):
//! the result does not depend on the thread count, and at reduced size (6 experiments) the
//! parts of the claim that do not need 100 experiments show:
//! * the measured biases of LS (symmetric Procrustes) and SPDE follow the first-order
//!   errors-in-variables theory (LS: `p0 dX + dX p0 = -2 s Mp`; SPDE:
//!   `(Mp p0) dX + dX (p0 Mp) = t I - s Mp^2`) wherever the bias stands out of the scatter;
//! * with the same relative noise on both sides at 30 dB SNR, SPDE is more precise for all 21
//!   entries (the 100-experiment run: 21/21 from 70 dB down);
//! * with noise-free accelerations, SPDE is biased by the force noise and LS is not (SPDE no
//!   better, as Chen 2001 says of Fig. 3.3 at STD{v_a} = 0).
//!
//! And the bias theory (solved by Bartels-Stewart) equals a 36 x 36 Kronecker solve.

use crate::common::on_threads;
use flexhex::scenario::NoProgress;
use flexhex::scenario::chen2001_fig3_2::{Options, Outcome, Sweep, bias_theory, run};
use nalgebra::DMatrix;

fn run_on(threads: usize) -> Outcome {
    let o = Options {
        seed: 3,
        experiments: 6,
        ..Options::default()
    };
    on_threads(threads, || run(&o, &NoProgress)).unwrap()
}

#[test]
fn fig3_2_thread_independent_biases_follow_theory_spde_wins_at_equal_noise() {
    let a = run_on(1);
    assert_eq!(a, run_on(2));
    assert_eq!(a.experiments, 6);
    assert_eq!(a.entries.len(), 21);
    assert_eq!((a.entries[0].i, a.entries[0].j), (1, 1));
    // the uw Mp of Chen 2001 Sec. 3.4: m11 = 4.688, m14 = 1.798
    assert!((a.entries[0].truth - 4.688).abs() < 5e-3);
    assert!((a.entries[3].truth - 1.798).abs() < 5e-3);
    assert_eq!(a.saturated_samples, 0);
    let main = &a.conditions[0];
    assert_eq!((main.sweep, main.force_snr_db), (Sweep::Main, Some(40.0)));
    let mut checked = 0;
    for c in &a.conditions {
        // where the LS bias is at least 5x the per-entry scatter, both biases match theory
        if c.bias_over_spread >= 5.0 {
            for r in [
                c.ls_bias_rel / c.ls_bias_theory,
                c.spde_bias_rel / c.spde_bias_theory,
            ] {
                assert!((0.8..1.25).contains(&r), "{r}: {c:?}");
            }
            checked += 1;
        }
    }
    assert!(checked >= 4, "only {checked} conditions with a clear bias");
    let equal30 = a
        .conditions
        .iter()
        .find(|c| c.sweep == Sweep::EqualRelativeNoise && c.force_snr_db == Some(30.0))
        .unwrap();
    assert_eq!(equal30.spde_more_precise.by_rms, 21, "{equal30:?}");
    let clean_a = a
        .conditions
        .iter()
        .find(|c| c.sweep == Sweep::AccelerometerNoise && c.acc_snr_db.is_none())
        .unwrap();
    // theory: LS unbiased, SPDE biased by the force noise; measured SPDE bias as predicted
    assert_eq!(clean_a.ls_bias_theory, 0.0);
    let r = clean_a.spde_bias_rel / clean_a.spde_bias_theory;
    assert!((0.8..1.25).contains(&r), "{clean_a:?}");
    assert!(clean_a.spde_more_precise.by_rms <= 10, "{clean_a:?}");
    assert!(clean_a.mean_rms_ratio_ls_over_spde < 1.0, "{clean_a:?}");
}

/// `G dX + dX F = R` as `(I kron G + F^T kron I) vec(dX) = vec(R)`, column-major: the small-n
/// oracle for the Sylvester solver.
fn kronecker_bias(p0: &DMatrix<f64>, mp: &DMatrix<f64>, s: f64, t: f64, spde: bool) -> f64 {
    let n = mp.nrows();
    let eye = DMatrix::<f64>::identity(n, n);
    let (g, f, r) = if spde {
        (mp * p0, p0 * mp, &eye * t - mp * mp * s)
    } else {
        (p0.clone(), p0.clone(), mp * (-2.0 * s))
    };
    let k = eye.kronecker(&g) + f.transpose().kronecker(&eye);
    let rhs = DMatrix::from_column_slice(n * n, 1, r.as_slice());
    k.lu().solve(&rhs).unwrap().norm() / mp.norm()
}

#[test]
fn bias_theory_by_sylvester_equals_the_kronecker_solve() {
    let m = flexhex::reference::chen2001_mp();
    let mp = DMatrix::from_fn(6, 6, |i, j| m[(i, j)]);
    // an SPD acceleration covariance, well away from the identity
    let l = DMatrix::from_fn(6, 6, |i, j| {
        ((i * 7 + j * 3) % 5) as f64 - 1.5 + if i == j { 4.0 } else { 0.0 }
    });
    let p0 = &l * l.transpose() * 0.3;
    for (s, t, spde) in [(1e-3, 0.0, false), (2e-3, 5e-4, true), (0.0, 1e-2, true)] {
        let a = bias_theory(&p0, &mp, s, t, spde).unwrap();
        let b = kronecker_bias(&p0, &mp, s, t, spde);
        assert!((a - b).abs() <= 1e-12 * b.abs(), "{a} vs {b}");
    }
    assert_eq!(bias_theory(&p0, &mp, 0.0, 0.0, false).unwrap(), 0.0);
}

#[test]
fn one_experiment_is_an_option_error() {
    let o = Options {
        experiments: 1,
        ..Options::default()
    };
    let e = run(&o, &NoProgress).unwrap_err();
    assert!(
        e.to_string().contains("--experiments: 1: at least 2"),
        "{e}"
    );
}
