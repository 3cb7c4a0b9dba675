//! Chen 2001 Chapter 3: the SPDE closed form (3.11) solves X P X = Q (3.10), equals the
//! matrix geometric mean P^-1 # Q, attains the minimum 2 Tr(Sigma_Q~ - A^T B) of the area
//! criterion (Corollary 3.5), and recovers the 2x2 example of Sec. 3.4 exactly.

use crate::identify_common;
use flexhex::identify::{Gram, spde, symmetric_procrustes};
use flexhex::reference::chen2001_sec3_4;
use identify_common::{data, rel, spd};
use nalgebra::DMatrix;

fn sqrtm_spd(m: &DMatrix<f64>) -> DMatrix<f64> {
    let e = m.clone().symmetric_eigen();
    let d = DMatrix::from_diagonal(&e.eigenvalues.map(f64::sqrt));
    &e.eigenvectors * d * e.eigenvectors.transpose()
}

#[test]
fn chen2001_sec3_4_example_recovered_exactly_without_noise() {
    let p = chen2001_sec3_4();
    // the example is consistent: B = A X
    assert_eq!(&p.a * &p.x, p.b);
    let g = Gram::from_matrices(&p.a, &p.b).unwrap();
    let s = spde(&g).unwrap();
    let sp = symmetric_procrustes(&g).unwrap();
    assert!((&s.x - &p.x).amax() < 1e-12, "{}", s.x);
    assert!((&sp.x - &p.x).amax() < 1e-12, "{}", sp.x);
    // exact fit: the area criterion is zero, and so is Corollary 3.5's minimum
    assert!(s.diagnostics.area_criterion.abs() < 1e-10);
    assert!(s.area_minimum.abs() < 1e-10);
}

/// Noisy data (both sides), n = 2..7: eq. (3.10), the geometric-mean identity and
/// Corollary 3.5.
#[test]
fn spde_solves_eq3_10_equals_geometric_mean_and_attains_corollary3_5() {
    for (k, n) in (2..=7).enumerate() {
        let seed = 40 + k as u64;
        let x0 = spd(n, 10.0, seed);
        let a0 = data(200, n, 5.0, seed);
        let noise_a = data(200, n, 2.0, seed + 1000) * 0.1;
        let noise_b = data(200, n, 2.0, seed + 2000) * 0.1;
        let a = &a0 + noise_a;
        let b = &a0 * &x0 + noise_b;
        let g = Gram::from_matrices(&a, &b).unwrap();
        let s = spde(&g).unwrap();
        let pm = a.transpose() * &a;
        let qm = b.transpose() * &b;
        // (3.10)
        assert!(rel(&(&s.x * &pm * &s.x), &qm) < 1e-12, "n={n}");
        // geometric mean P^-1 # Q = P^-1/2 (P^1/2 Q P^1/2)^1/2 P^-1/2
        let ph = sqrtm_spd(&pm);
        let phi = ph.clone().try_inverse().unwrap();
        let gm = &phi * sqrtm_spd(&(&ph * &qm * &ph)) * &phi;
        assert!(rel(&s.x, &gm) < 1e-11, "n={n}");
        // Corollary 3.5: the area criterion at X* equals 2 Tr(Sigma_Q~ - A^T B)
        let direct_area = {
            // f(Y) = ||A Y - B Y^-T||_F^2 with X = Y Y^T, Y = Cholesky factor
            let y = s.x.clone().cholesky().unwrap().l();
            let yit = y.clone().try_inverse().unwrap().transpose();
            (&a * &y - &b * yit).norm_squared()
        };
        assert!((direct_area - s.area_minimum).abs() < 1e-9 * direct_area.abs().max(1.0));
        assert!(
            (s.diagnostics.area_criterion - s.area_minimum).abs()
                < 1e-9 * direct_area.abs().max(1.0)
        );
        // and it is a minimum: SPD perturbations of X* only increase the criterion
        let h = |x: &DMatrix<f64>| {
            let y = x.clone().cholesky().unwrap().l();
            let yit = y.clone().try_inverse().unwrap().transpose();
            (&a * &y - &b * yit).norm_squared()
        };
        for t in 1..=10 {
            let d = spd(n, 3.0, 500 + t) * 1e-3;
            let e = DMatrix::from_fn(n, n, |i, j| {
                d[(i, j)]
                    * if (i + j + t as usize).is_multiple_of(2) {
                        1.0
                    } else {
                        -1.0
                    }
            });
            let xp = &s.x + &e;
            if xp.clone().cholesky().is_some() {
                assert!(
                    h(&xp) > direct_area,
                    "perturbation {t} lowered the criterion"
                );
            }
        }
    }
}
