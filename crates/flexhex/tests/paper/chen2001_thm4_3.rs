//! Chen 2001 Theorem 4.3 / Remark 4.4: among loops with the same characteristic loci,
//! `P K = X L_d X^-1`, the normal (unitary X) loop minimizes `||W1 T_o||` for a scalar
//! weight; for a non-scalar diagonal weight it does not (the counterexample documented in
//! `flexhex::control::robust`).

use flexhex::control::Compensator;
use flexhex::control::robust::{CMatrix, Weight, WeightSide, weighted_t_peak};
use flexhex::lti::log_grid_rad as log_grid;
use nalgebra::DVector;
use num_complex::Complex64;

fn c(re: f64) -> Complex64 {
    Complex64::new(re, 0.0)
}

fn real(rows: &[&[f64]]) -> CMatrix {
    CMatrix::from_fn(rows.len(), rows.len(), |i, j| c(rows[i][j]))
}

#[test]
fn thm4_3_scalar_weight_unitary_is_optimal() {
    // 3 channels with different loci l_i(s) = w_i / s * lead, a scalar high-pass weight
    let omega = log_grid(0.1, 1e4, 400).unwrap();
    let loci: Vec<Compensator> = [10.0, 60.0, 300.0]
        .iter()
        .map(|wc| {
            Compensator::integrator(*wc)
                .unwrap()
                .then(&Compensator::lead_at(*wc, 0.5).unwrap())
        })
        .collect();
    let l_d: Vec<DVector<Complex64>> = omega
        .iter()
        .map(|w| DVector::from_iterator(3, loci.iter().map(|l| l.freq(*w))))
        .collect();
    let w1 = Weight::Scalar(Compensator::lead_lag(0.2, 50.0, 5e3).unwrap());
    // unitary X: a rotation
    let (ca, sa) = (0.6f64, 0.8f64);
    let u = real(&[&[ca, -sa, 0.0], &[sa, ca, 0.0], &[0.0, 0.0, 1.0]]);
    let normal = weighted_t_peak(&omega, &l_d, &u, &w1, WeightSide::Left).unwrap();
    let ident = weighted_t_peak(
        &omega,
        &l_d,
        &CMatrix::identity(3, 3),
        &w1,
        WeightSide::Left,
    )
    .unwrap();
    assert!((normal.peak - ident.peak).abs() < 1e-12 * ident.peak);
    // the bound sup |w| max |t_i| is attained
    let mut bound = 0.0f64;
    for (k, w) in omega.iter().enumerate() {
        let wv = Compensator::lead_lag(0.2, 50.0, 5e3)
            .unwrap()
            .freq(*w)
            .norm();
        for l in l_d[k].iter() {
            bound = bound.max(wv * (l / (1.0 + l)).norm());
        }
    }
    assert!((normal.peak - bound).abs() < 1e-12 * bound);
    // non-unitary X with the same loci are never better, and strictly worse here
    for x in [
        real(&[&[1.0, 0.5, 0.0], &[0.0, 1.0, 0.3], &[0.0, 0.0, 1.0]]),
        real(&[&[2.0, 0.0, 0.0], &[1.0, 1.0, 0.0], &[0.3, -0.4, 0.5]]),
        real(&[&[1.0, 0.9, 0.8], &[0.1, 1.0, 0.2], &[-0.3, 0.4, 1.0]]),
    ] {
        let p = weighted_t_peak(&omega, &l_d, &x, &w1, WeightSide::Left).unwrap();
        assert!(
            p.peak > normal.peak * (1.0 + 1e-3),
            "{} vs normal {}",
            p.peak,
            normal.peak
        );
        let pr = weighted_t_peak(&omega, &l_d, &x, &w1, WeightSide::Right).unwrap();
        assert!(
            (pr.peak - p.peak).abs() < 1e-12 * p.peak,
            "scalar weight: side irrelevant"
        );
    }
}

#[test]
fn thm4_3_nonscalar_weight_counterexample() {
    // constant loci l = (2, 1): t = (2/3, 1/2); W1 = diag(10, 0.1)
    let omega = [1.0, 10.0, 100.0];
    let l_d: Vec<DVector<Complex64>> = omega
        .iter()
        .map(|_| DVector::from_vec(vec![c(2.0), c(1.0)]))
        .collect();
    let w1 = Weight::Diagonal(vec![
        Compensator::gain(10.0).unwrap(),
        Compensator::gain(0.1).unwrap(),
    ]);
    let at = |x: &CMatrix, side| weighted_t_peak(&omega, &l_d, x, &w1, side).unwrap().peak;
    let normal = at(&CMatrix::identity(2, 2), WeightSide::Left);
    let swapped = at(&real(&[&[0.0, 1.0], &[1.0, 0.0]]), WeightSide::Left);
    // T' = X T X^-1 = [[0, 0.05], [-6.667, 7/6]] with X = [[b, b], [t1, t2]], b = 0.05
    let x = real(&[&[0.05, 0.05], &[2.0 / 3.0, 0.5]]);
    let non_normal = at(&x, WeightSide::Left);
    assert!((normal - 20.0 / 3.0).abs() < 1e-12, "{normal}");
    assert!((swapped - 5.0).abs() < 1e-12, "{swapped}");
    assert!((non_normal - 0.687_964_04).abs() < 1e-7, "{non_normal}");
    assert!(non_normal < swapped / 7.0 && non_normal < normal / 9.0);
    // the bound sigma_max >= sqrt |det(W1 T)| = sqrt(10 * 0.1 * 2/3 * 1/2)
    assert!(non_normal >= (1.0f64 / 3.0).sqrt());
    // with W1 on the right (eq. 4.24) the transposed similarity does the same
    let xt = x.transpose().try_inverse().unwrap();
    let right = at(&xt, WeightSide::Right);
    assert!((right - non_normal).abs() < 1e-12, "{right}");
    // an upper-triangular X (loci kept in their channels) never beats the decoupled loop
    for cc in [0.3, -2.0, 10.0] {
        let xu = real(&[&[1.0, cc], &[0.0, 1.0]]);
        assert!(at(&xu, WeightSide::Left) >= normal * (1.0 - 1e-12));
    }
}
