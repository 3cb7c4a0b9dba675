//! Acceptance 1 of issue 3: on noise-free data `B = A X`, all three estimators (OLS,
//! symmetric Procrustes, SPDE) recover a random SPD 6x6 X to 1e-10 relative.

use crate::identify_common;
use flexhex::identify::{Gram, ols, spde, symmetric_procrustes};
use identify_common::{data, rel, spd};

#[test]
fn all_estimators_recover_random_spd_6x6_noise_free() {
    for seed in 0..20 {
        let x = spd(6, 50.0, seed);
        let a = data(500, 6, 10.0, seed + 100);
        let b = &a * &x;
        let g = Gram::from_matrices(&a, &b).unwrap();
        let o = ols(&g).unwrap();
        let sp = symmetric_procrustes(&g).unwrap();
        let sd = spde(&g).unwrap();
        assert!(rel(&o.x, &x) < 1e-10, "ols {}", rel(&o.x, &x));
        assert!(rel(&o.symmetric, &x) < 1e-10);
        assert!(rel(&sp.x, &x) < 1e-10, "sp {}", rel(&sp.x, &x));
        assert!(rel(&sd.x, &x) < 1e-10, "spde {}", rel(&sd.x, &x));
        // residual of an exact fit is at the cancellation floor sqrt(eps)*||B||
        assert!(sd.diagnostics.residual <= 1e-6 * b.norm());
        assert_eq!(sd.diagnostics.samples, 500);
        // eigenvalues of the estimate: those of X, 1..50, ascending
        let ev = &sd.diagnostics.eigenvalues;
        assert!(
            (ev[0] - 1.0).abs() < 1e-9 && (ev[5] - 50.0).abs() < 1e-8,
            "{ev:?}"
        );
        // condition numbers of A^T A (cond(A)^2 = 100) and of B^T B
        assert!((sd.diagnostics.condition_a - 100.0).abs() < 1e-8);
        assert!(sd.diagnostics.condition_b > 1.0);
    }
}

#[test]
fn streaming_push_equals_whole_matrix_grams() {
    let x = spd(6, 5.0, 7);
    let a = data(1000, 6, 3.0, 8);
    let b = &a * &x;
    let whole = Gram::from_matrices(&a, &b).unwrap();
    let mut stream = Gram::new(6).unwrap();
    let mut half = Gram::new(6).unwrap();
    for i in 0..1000 {
        let ar: Vec<f64> = a.row(i).iter().copied().collect();
        let br: Vec<f64> = b.row(i).iter().copied().collect();
        stream.push(&ar, &br).unwrap();
        if i < 333 {
            half.push(&ar, &br).unwrap();
        }
    }
    let mut rest = Gram::new(6).unwrap();
    for i in 333..1000 {
        let ar: Vec<f64> = a.row(i).iter().copied().collect();
        let br: Vec<f64> = b.row(i).iter().copied().collect();
        rest.push(&ar, &br).unwrap();
    }
    half.merge(&rest).unwrap();
    let (w, s, h) = (whole.matrices(), stream.matrices(), half.matrices());
    let direct = a.transpose() * &a;
    assert!(rel(&w.ata, &direct) < 1e-14);
    assert!(rel(&w.atb, &(a.transpose() * &b)) < 1e-14);
    assert!(rel(&w.btb, &(b.transpose() * &b)) < 1e-14);
    for m in [&s, &h] {
        assert!(rel(&m.ata, &w.ata) < 1e-14);
        assert!(rel(&m.atb, &w.atb) < 1e-14);
        assert!(rel(&m.btb, &w.btb) < 1e-14);
    }
    assert_eq!(stream.samples(), 1000);
    assert_eq!(half.samples(), 1000);
}
