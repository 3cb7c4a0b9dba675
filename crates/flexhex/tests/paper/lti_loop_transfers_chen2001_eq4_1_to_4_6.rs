//! The state-space loop matrices of Chen 2001 eqs. (4.1)-(4.6) equal the transfer-matrix
//! formulas `K P`, `P K`, `(I + L)^{-1}`, `L (I + L)^{-1}` evaluated pointwise, and the
//! closed-loop poles decide internal stability.

use flexhex::lti::connect::{closed_loop_poles, internal_stability_margin};
use flexhex::lti::{Continuous, FreqRespWorkspace, LoopTransfers, StateSpace};
use nalgebra::DMatrix;
use num_complex::Complex64;
use rand::rngs::ChaCha8Rng;
use rand::{RngExt, SeedableRng};

fn random_sys(rng: &mut ChaCha8Rng, n: usize, p: usize, m: usize) -> StateSpace<Continuous> {
    let a = DMatrix::from_fn(n, n, |i, j| {
        rng.random_range(-1.0..1.0) - if i == j { 3.0 } else { 0.0 }
    });
    let b = DMatrix::from_fn(n, m, |_, _| rng.random_range(-1.0..1.0));
    let c = DMatrix::from_fn(p, n, |_, _| rng.random_range(-1.0..1.0));
    let d = DMatrix::from_fn(p, m, |_, _| rng.random_range(-0.3..0.3));
    StateSpace::<Continuous>::new(a, b, c, d).unwrap()
}

fn at(sys: &StateSpace<Continuous>, s: Complex64) -> DMatrix<Complex64> {
    let mut g = DMatrix::zeros(0, 0);
    FreqRespWorkspace::new(sys).eval_at(s, &mut g).unwrap();
    g
}

#[test]
fn loop_matrices_equal_pointwise_formulas() {
    let mut rng = ChaCha8Rng::seed_from_u64(4);
    let plant = random_sys(&mut rng, 5, 3, 2); // 3 outputs, 2 inputs
    let ctrl = random_sys(&mut rng, 4, 2, 3); // 2 outputs, 3 inputs
    let l = LoopTransfers::new(&plant, &ctrl).unwrap();
    for s in [
        Complex64::new(0.0, 0.3),
        Complex64::new(0.2, 5.0),
        Complex64::new(0.0, 40.0),
    ] {
        let p = at(&plant, s);
        let k = at(&ctrl, s);
        let li = &k * &p;
        let lo = &p * &k;
        let im = DMatrix::<Complex64>::identity(2, 2);
        let ip = DMatrix::<Complex64>::identity(3, 3);
        let si = (&im + &li).try_inverse().unwrap();
        let so = (&ip + &lo).try_inverse().unwrap();
        let ti = &li * &si;
        let to = &lo * &so;
        for (name, sys, want) in [
            ("L_i (4.1)", &l.li, &li),
            ("L_o (4.2)", &l.lo, &lo),
            ("S_i (4.3)", &l.si, &si),
            ("S_o (4.4)", &l.so, &so),
            ("T_i (4.5)", &l.ti, &ti),
            ("T_o (4.6)", &l.to, &to),
        ] {
            let got = at(sys, s);
            assert!(
                (&got - want).norm() < 1e-12 * (1.0 + want.norm()),
                "{name} at {s}"
            );
        }
        // T = I - S (4.5), (4.6)
        assert!((at(&l.ti, s) + at(&l.si, s) - &im).norm() < 1e-12);
        assert!((at(&l.to, s) + at(&l.so, s) - &ip).norm() < 1e-12);
    }
}

#[test]
fn siso_closed_loop_poles_and_internal_stability() {
    // P = 1/(s - 1) (unstable), K = k: closed-loop pole 1 - k.
    let p = StateSpace::<Continuous>::new(
        DMatrix::from_element(1, 1, 1.0),
        DMatrix::from_element(1, 1, 1.0),
        DMatrix::from_element(1, 1, 1.0),
        DMatrix::zeros(1, 1),
    )
    .unwrap();
    for k in [0.5, 3.0] {
        let kk =
            StateSpace::<Continuous>::gain(DMatrix::from_element(1, 1, k), Continuous).unwrap();
        let poles = closed_loop_poles(&p, &kk).unwrap();
        assert_eq!(poles.len(), 1);
        assert!((poles[0].re - (1.0 - k)).abs() < 1e-14);
        let margin = internal_stability_margin(&p, &kk).unwrap();
        assert_eq!(margin > 0.0, k > 1.0);
    }
}

#[test]
fn series_parallel_append_match_pointwise() {
    let mut rng = ChaCha8Rng::seed_from_u64(5);
    let g1 = random_sys(&mut rng, 3, 2, 2);
    let g2 = random_sys(&mut rng, 4, 2, 2);
    let s = Complex64::new(0.1, 1.7);
    let (a, b) = (at(&g1, s), at(&g2, s));
    assert!((at(&g1.series(&g2).unwrap(), s) - &b * &a).norm() < 1e-12);
    assert!((at(&g1.parallel(&g2).unwrap(), s) - (&a + &b)).norm() < 1e-12);
    let ap = at(&g1.append(&g2).unwrap(), s);
    assert!((ap.view((0, 0), (2, 2)) - &a).norm() < 1e-12);
    assert!((ap.view((2, 2), (2, 2)) - &b).norm() < 1e-12);
    assert!(ap.view((0, 2), (2, 2)).norm() == 0.0);
    let fb = at(&g1.feedback(&g2).unwrap(), s);
    let want = (DMatrix::<Complex64>::identity(2, 2) + &a * &b)
        .try_inverse()
        .unwrap()
        * &a;
    assert!((fb - want).norm() < 1e-12);
}
