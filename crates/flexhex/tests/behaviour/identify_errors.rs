//! The identification errors name the quantity and the value (issue 3: typed errors for too
//! few samples, non-finite data, rank loss with singular values, shape mismatch).

use crate::identify_common;
use flexhex::identify::{Gram, IdentifyError, ols, spde, symmetric_procrustes};
use identify_common::data;
use nalgebra::DMatrix;

#[test]
fn too_few_samples() {
    let mut g = Gram::new(6).unwrap();
    for _ in 0..3 {
        g.push(&[1.0; 6], &[1.0; 6]).unwrap();
    }
    let e = spde(&g).unwrap_err();
    assert_eq!(
        e,
        IdentifyError::TooFewSamples {
            samples: 3,
            needed: 6
        }
    );
    assert_eq!(
        e.to_string(),
        "identify: too few samples: 3, at least 6 (= n) are needed"
    );
}

#[test]
fn non_finite_sample_named_by_row_and_column() {
    let mut g = Gram::new(2).unwrap();
    g.push(&[1.0, 2.0], &[3.0, 4.0]).unwrap();
    let e = g.push(&[1.0, 2.0], &[3.0, f64::NAN]).unwrap_err();
    assert_eq!(
        e.to_string(),
        "identify: non-finite value NaN in B at sample 1 (0-based), column 1 (0-based)"
    );
    // the accumulator is unchanged
    assert_eq!(g.samples(), 1);
    let a = DMatrix::from_row_slice(2, 2, &[1.0, f64::INFINITY, 0.0, 1.0]);
    let e = Gram::from_matrices(&a, &DMatrix::identity(2, 2)).unwrap_err();
    assert!(
        e.to_string()
            .contains("inf in A at sample 0 (0-based), column 1"),
        "{e}"
    );
}

#[test]
fn shape_mismatch_and_zero_size() {
    let mut g = Gram::new(3).unwrap();
    let e = g.push(&[1.0, 2.0], &[1.0, 2.0, 3.0]).unwrap_err();
    assert_eq!(e.to_string(), "identify: A row has 2 columns, expected 3");
    assert_eq!(
        Gram::new(0).unwrap_err().to_string(),
        "identify: matrix size n must be at least 1, got 0"
    );
    let e = Gram::from_matrices(&DMatrix::zeros(4, 2), &DMatrix::zeros(4, 3)).unwrap_err();
    assert_eq!(e.to_string(), "identify: B has 3 columns, expected 2");
}

#[test]
fn a_rank_loss_reports_singular_values_for_every_estimator() {
    let mut a = data(100, 4, 2.0, 3);
    let c0 = a.column(0).clone_owned();
    a.set_column(3, &(c0 * 2.0)); // column 4 = 2 x column 1: rank 3
    let b = data(100, 4, 2.0, 4);
    let g = Gram::from_matrices(&a, &b).unwrap();
    for e in [
        spde(&g).unwrap_err(),
        symmetric_procrustes(&g).unwrap_err(),
        ols(&g).unwrap_err(),
    ] {
        match &e {
            IdentifyError::RankDeficient {
                matrix,
                rank,
                n,
                singular_values,
                ratio,
                ..
            } => {
                assert_eq!(*matrix, "A");
                assert_eq!((*rank, *n), (3, 4));
                assert_eq!(singular_values.len(), 4);
                assert!(*ratio < 1e-7);
            }
            other => panic!("{other:?}"),
        }
        let msg = e.to_string();
        assert!(
            msg.starts_with(
                "identify: A is rank deficient (numerical rank 3 of 4): singular values ["
            ),
            "{msg}"
        );
        assert!(msg.contains("the estimate does not exist"), "{msg}");
    }
}

#[test]
fn b_rank_loss_points_to_corollary_3_8() {
    let a = data(50, 3, 2.0, 5);
    let mut b = data(50, 3, 2.0, 6);
    b.set_column(2, &DMatrix::zeros(50, 1).column(0));
    let e = spde(&Gram::from_matrices(&a, &b).unwrap()).unwrap_err();
    let msg = e.to_string();
    assert!(
        msg.contains("B is rank deficient (numerical rank 2 of 3)"),
        "{msg}"
    );
    assert!(msg.contains("Corollary 3.8"), "{msg}");
}

#[test]
fn gram_overflow_of_finite_data_is_named_not_called_rank_deficient() {
    // issue 13: data of 1e200 (finite) squared overflow the Gram; the estimators called it
    // "A is rank deficient (numerical rank 0 of 6)"
    let mut g = Gram::new(6).unwrap();
    for k in 0..12 {
        let a: Vec<f64> = (0..6)
            .map(|i| if i == k % 6 { 1e200 } else { 1.0 })
            .collect();
        g.push(&a, &a).unwrap();
    }
    for e in [
        spde(&g).unwrap_err(),
        ols(&g).unwrap_err(),
        symmetric_procrustes(&g).unwrap_err(),
    ] {
        assert!(
            matches!(e, IdentifyError::GramOverflow { gram: "A^T A", value, .. } if value.is_infinite()),
            "{e:?}"
        );
        let msg = e.to_string();
        assert!(
            msg.contains("overflows") && msg.contains("rescale"),
            "{msg}"
        );
        assert!(!msg.contains("rank deficient"), "{msg}");
    }
}
