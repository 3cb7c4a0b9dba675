//! Property tests of the identification estimators (issue 3, acceptance 2): for random,
//! ill-conditioned full-rank data (cond(A^T A) up to 1e8), SPDE is symmetric positive
//! definite and solves X P X = Q (Chen 2001 eq. 3.10); symmetric Procrustes satisfies its
//! Lyapunov equation P X + X P = A^T B + B^T A to 1e-10 (normwise backward error).

use crate::identify_common;
use flexhex::identify::{Gram, spde, symmetric_procrustes};
use identify_common::{data, spd};
use proptest::prelude::*;

proptest! {
    #![proptest_config(ProptestConfig::with_cases(96))]

    #[test]
    fn spde_is_spd_and_solves_eq3_10(
        n in 1usize..=8,
        extra in 0usize..40,
        log_cond_a in 0.0f64..4.0,   // cond(A) up to 1e4, cond(A^T A) up to 1e8
        log_cond_b in 0.0f64..4.0,
        seed in 0u64..1_000_000,
        correlated in any::<bool>(),
    ) {
        let m = n + extra;
        let a = data(m, n, 10f64.powf(log_cond_a), seed);
        // B either unrelated to A or a noisy A X0: SPDE must be SPD either way.
        let b = if correlated {
            &a * spd(n, 10f64.powf(log_cond_b), seed + 1) + data(m, n, 1.0, seed + 2) * 1e-3
        } else {
            data(m, n, 10f64.powf(log_cond_b), seed + 3)
        };
        let g = Gram::from_matrices(&a, &b).unwrap();
        let s = spde(&g).unwrap();
        prop_assert!(s.x.clone().cholesky().is_some(), "not SPD: {}", s.x);
        prop_assert!(s.diagnostics.eigenvalues[0] > 0.0);
        prop_assert_eq!(&s.x, &s.x.transpose());
        let p = g.ata();
        let q = g.btb();
        // backward error of X P X = Q
        let r = (&s.x * &p * &s.x - &q).norm() / (s.x.norm().powi(2) * p.norm() + q.norm());
        prop_assert!(r < 1e-10, "X P X = Q backward error {r:e}");
        prop_assert!(s.diagnostics.condition_a <= 1.0001e8);
    }

    #[test]
    fn symmetric_procrustes_solves_its_lyapunov_equation(
        n in 1usize..=8,
        extra in 0usize..40,
        log_cond_a in 0.0f64..4.0,
        seed in 0u64..1_000_000,
    ) {
        let m = n + extra;
        let a = data(m, n, 10f64.powf(log_cond_a), seed);
        let b = data(m, n, 3.0, seed + 7);
        let g = Gram::from_matrices(&a, &b).unwrap();
        let sp = symmetric_procrustes(&g).unwrap();
        let p = g.ata();
        let c = g.atb() + g.atb().transpose();
        let res = &p * &sp.x + &sp.x * &p - &c;
        let r = res.norm() / (2.0 * p.norm() * sp.x.norm() + c.norm());
        prop_assert!(r < 1e-10, "Lyapunov backward error {r:e}");
        prop_assert_eq!(&sp.x, &sp.x.transpose());
    }
}
