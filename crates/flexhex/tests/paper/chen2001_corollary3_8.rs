//! Chen 2001 Corollary 3.8: with A of full rank and B of rank r < n, eq. (3.11) (on the
//! nonzero part of Sigma_Q~) gives the rank-r PSD minimizer of Tr(P X + X^+ Q); its minimum
//! is 2 Tr(Sigma_Q~), so the area criterion with X^+ is 2 Tr(Sigma_Q~ - A^T B).

use crate::identify_common;
use flexhex::identify::{Gram, IdentifyError, spde, spde_rank_deficient};
use identify_common::{data, rel};
use nalgebra::DMatrix;

#[test]
fn rank_deficient_b_noise_free_recovers_the_rank_r_x() {
    let n = 6;
    let r = 3;
    let w = data(n, r, 4.0, 11) * 2.0; // n x r
    let x0 = &w * w.transpose(); // PSD rank 3
    let a = data(300, n, 5.0, 12);
    let b = &a * &x0;
    let g = Gram::from_matrices(&a, &b).unwrap();
    match spde(&g) {
        Err(IdentifyError::RankDeficient { matrix, rank, .. }) => {
            assert_eq!(matrix, "B");
            assert_eq!(rank, r);
        }
        other => panic!("expected B rank deficiency, got {other:?}"),
    }
    let s = spde_rank_deficient(&g).unwrap();
    assert_eq!(s.rank, r);
    assert!(rel(&s.x, &x0) < 1e-10, "{}", rel(&s.x, &x0));
    assert_eq!(s.sigma_q.iter().filter(|&&v| v > 0.0).count(), r);
}

#[test]
fn rank_deficient_b_noisy_attains_corollary3_8_minimum() {
    let n = 5;
    let r = 2;
    let a = data(200, n, 3.0, 21) + data(200, n, 1.0, 22) * 0.1;
    // B of exact rank r, unrelated to A: B = C W^T
    let c = data(200, r, 2.0, 23) * 10.0;
    let w = data(n, r, 2.0, 24);
    let b = c * w.transpose();
    let g = Gram::from_matrices(&a, &b).unwrap();
    let s = spde_rank_deficient(&g).unwrap();
    assert_eq!(s.rank, r);
    let p = g.ata();
    let q = g.btb();
    // X P X = Q still holds (eq. 3.10), X is PSD of rank r
    assert!(rel(&(&s.x * &p * &s.x), &q) < 1e-10);
    assert!(s.diagnostics.eigenvalues[0] > -1e-10 * s.diagnostics.eigenvalues[n - 1]);
    let svd = s.x.clone().svd(false, false);
    let rank = svd
        .singular_values
        .iter()
        .filter(|&&v| v > 1e-9 * svd.singular_values.max())
        .count();
    assert_eq!(rank, r);
    // h-bar(X) = Tr(P X + X^+ Q) = 2 Tr(Sigma_Q~)
    let xp =
        s.x.clone()
            .pseudo_inverse(1e-9 * svd.singular_values.max())
            .unwrap();
    let hbar = (&p * &s.x).trace() + (&xp * &q).trace();
    let two_tr_sigma: f64 = 2.0 * s.sigma_q.iter().sum::<f64>();
    assert!((hbar - two_tr_sigma).abs() < 1e-9 * two_tr_sigma);
    assert!((s.diagnostics.area_criterion - s.area_minimum).abs() < 1e-9 * two_tr_sigma);
    // The minimum holds over rank-r PSD X with range(X) = range(Q) (= range(B^T), which is
    // range(X*) since X* P X* = Q): X = V S V^T with V an orthonormal basis of range(Q).
    let qe = q.clone().symmetric_eigen();
    let mut idx: Vec<usize> = (0..n).collect();
    idx.sort_by(|&i, &j| qe.eigenvalues[j].total_cmp(&qe.eigenvalues[i]));
    let v = DMatrix::from_fn(n, r, |i, k| qe.eigenvectors[(i, idx[k])]);
    let s_star = v.transpose() * &s.x * &v;
    assert!(
        rel(&(&v * &s_star * v.transpose()), &s.x) < 1e-10,
        "range(X*) = range(Q)"
    );
    for t in 0..20u64 {
        let d = data(r, r, 2.0, 100 + t) * 0.05 * s_star.norm();
        let cand_s = &s_star + (&d + d.transpose()) * 0.5;
        if cand_s.clone().cholesky().is_none() {
            continue;
        }
        let cand = &v * cand_s * v.transpose();
        let cs = cand.clone().svd(false, false);
        let cp = cand
            .clone()
            .pseudo_inverse(1e-9 * cs.singular_values.max())
            .unwrap();
        let h2 = (&p * &cand).trace() + (&cp * &q).trace();
        assert!(h2 > hbar, "candidate {t}: {h2} <= {hbar}");
    }
}

/// Corollary 3.8 as printed claims the minimum over *all* rank-r PSD X. That is false: a
/// rank-r X whose range avoids range(Q) has X^+ Q = 0, so h-bar(X) = Tr(P X) -> 0 as X -> 0,
/// below 2 Tr(Sigma_Q~) > 0. (flexhex documents the corrected statement: range(X) = range(Q).)
#[test]
fn corollary3_8_over_all_rank_r_psd_is_not_a_minimum() {
    let n = 4;
    let r = 1;
    let a = data(100, n, 2.0, 31);
    let w = DMatrix::from_column_slice(n, 1, &[1.0, 0.0, 0.0, 0.0]);
    let b = data(100, r, 1.0, 32) * w.transpose(); // range(Q) = e1
    let g = Gram::from_matrices(&a, &b).unwrap();
    let s = spde_rank_deficient(&g).unwrap();
    let two_tr_sigma = 2.0 * s.sigma_q.iter().sum::<f64>();
    assert!(two_tr_sigma > 0.0);
    let u = DMatrix::from_column_slice(n, 1, &[0.0, 1.0, 0.0, 0.0]); // orthogonal to e1
    let x = &u * u.transpose() * 1e-6;
    let xp = x.clone().pseudo_inverse(1e-20).unwrap();
    let hbar = (g.ata() * &x).trace() + (&xp * g.btb()).trace();
    assert!(hbar < 1e-3 * two_tr_sigma, "{hbar} vs {two_tr_sigma}");
}
