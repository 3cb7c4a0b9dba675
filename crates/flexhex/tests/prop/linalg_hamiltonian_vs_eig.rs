//! Van Loan's square-reduced Hamiltonian eigenvalues (`linalg::HamiltonianWorkspace`)
//! against the unstructured 2n x 2n solver (`linalg::EigenvalueWorkspace`) on random
//! Hamiltonians `[[A, B B^T], [-C^T C, -A^T]]` and on the H-infinity Hamiltonian of the
//! stored 24-state loop `hinf_24` (tests/data/lti/bench_systems.json).
use flexhex::linalg::{EigenvalueWorkspace, HamiltonianWorkspace};
use nalgebra::DMatrix;
use num_complex::Complex64;
use proptest::prelude::*;

/// Deterministic pseudo-random matrix (splitmix64, entries uniform in [-1, 1)).
fn rand_mat(r: usize, c: usize, seed: &mut u64) -> DMatrix<f64> {
    DMatrix::from_fn(r, c, |_, _| {
        *seed = seed.wrapping_add(0x9e37_79b9_7f4a_7c15);
        let mut z = *seed;
        z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
        z ^= z >> 31;
        (z >> 11) as f64 / (1u64 << 52) as f64 - 1.0
    })
}

/// Worst distance from an eigenvalue of the full solver to the nearest square-reduced one,
/// relative to `max |M_ij|`; also whether the accuracy test passed and whether the
/// square-reduced spectrum is exactly symmetric (`lambda`, `-lambda` pairs).
fn compare(a: &DMatrix<f64>, g: &DMatrix<f64>, q: &DMatrix<f64>) -> (f64, bool, bool) {
    let n = a.nrows();
    let mut m = DMatrix::zeros(2 * n, 2 * n);
    m.view_mut((0, 0), (n, n)).copy_from(a);
    m.view_mut((0, n), (n, n)).copy_from(g);
    m.view_mut((n, 0), (n, n)).copy_from(q);
    m.view_mut((n, n), (n, n)).copy_from(&(-a.transpose()));
    let mut full = Vec::new();
    EigenvalueWorkspace::new(2 * n)
        .compute(&m, &mut full)
        .unwrap();
    let mut sq = Vec::new();
    let accurate = HamiltonianWorkspace::new(n)
        .compute(a, g, q, &mut sq)
        .unwrap();
    assert_eq!(sq.len(), 2 * n);
    let symmetric = sq.chunks(2).all(|p| p[1] == -p[0]);
    let scale = m.amax();
    let worst = full
        .iter()
        .map(|z| {
            sq.iter()
                .map(|y: &Complex64| (y - z).norm())
                .fold(f64::INFINITY, f64::min)
        })
        .fold(0.0, f64::max);
    (worst / scale, accurate, symmetric)
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(64))]
    #[test]
    fn square_reduced_matches_full_solver_on_random_hamiltonians(n in 1usize..=30, s in 0u64..u64::MAX) {
        let mut seed = s;
        let a = rand_mat(n, n, &mut seed);
        let b = rand_mat(n, 3, &mut seed);
        let c = rand_mat(2, n, &mut seed);
        let g = &b * b.transpose();
        let q = -(c.transpose() * &c);
        let (worst, accurate, symmetric) = compare(&a, &g, &q);
        prop_assert!(symmetric);
        if accurate {
            prop_assert!(worst < 1e-6, "n = {n}: worst relative difference {worst:.2e}");
        }
    }
}

#[test]
fn square_reduced_matches_full_solver_on_the_hinf_24_hamiltonian() {
    let v: serde_json::Value = serde_json::from_str(
        &std::fs::read_to_string(concat!(
            env!("CARGO_MANIFEST_DIR"),
            "/../../tests/data/lti/bench_systems.json"
        ))
        .unwrap(),
    )
    .unwrap();
    let mat = |x: &serde_json::Value| {
        let rows = x.as_array().unwrap();
        let nc = rows[0].as_array().unwrap().len();
        DMatrix::from_fn(rows.len(), nc, |i, j| rows[i][j].as_f64().unwrap())
    };
    let s = &v["hinf_24"];
    let (a, b, c) = (mat(&s["a"]), mat(&s["b"]), mat(&s["c"]));
    // D = 0: M(gamma) = [[A, B B^T / gamma^2], [-C^T C, -A^T]], at gamma above and below
    // the norm (159844.04, bench/lti_vs_python.json): no crossing, and crossings.
    for gamma in [2.0e5, 1.6e5, 1.0e5] {
        let g = &b * b.transpose() / (gamma * gamma);
        let q = -(c.transpose() * &c);
        let (worst, accurate, symmetric) = compare(&a, &g, &q);
        assert!(symmetric);
        assert!(accurate, "gamma {gamma}: accuracy test failed");
        eprintln!("gamma {gamma}: worst relative difference {worst:.2e}");
        assert!(
            worst < 1e-6,
            "gamma {gamma}: worst relative difference {worst:.2e}"
        );
    }
}
