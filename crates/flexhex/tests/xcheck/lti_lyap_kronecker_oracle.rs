//! Bartels-Stewart Lyapunov/Sylvester solvers against the Kronecker-product oracle
//! (`(I kron A + B^T kron I) vec X = vec C`), small n only: the oracle is O(n^6).

use flexhex::lti::{dlyap, lyap, solve_sylvester};
use nalgebra::DMatrix;
use rand::rngs::ChaCha8Rng;
use rand::{RngExt, SeedableRng};

fn kron(a: &DMatrix<f64>, b: &DMatrix<f64>) -> DMatrix<f64> {
    let (ar, ac) = a.shape();
    let (br, bc) = b.shape();
    DMatrix::from_fn(ar * br, ac * bc, |i, j| {
        a[(i / br, j / bc)] * b[(i % br, j % bc)]
    })
}

fn vec_of(x: &DMatrix<f64>) -> DMatrix<f64> {
    DMatrix::from_column_slice(x.len(), 1, x.as_slice())
}

fn random(rng: &mut ChaCha8Rng, r: usize, c: usize) -> DMatrix<f64> {
    DMatrix::from_fn(r, c, |_, _| rng.random_range(-1.0..1.0))
}

#[test]
fn sylvester_equals_kronecker_solve() {
    let mut rng = ChaCha8Rng::seed_from_u64(11);
    for &(n, m) in &[(1, 1), (2, 3), (5, 4), (7, 7)] {
        let a = random(&mut rng, n, n) - DMatrix::identity(n, n) * 2.0;
        let b = random(&mut rng, m, m) - DMatrix::identity(m, m) * 2.0;
        let c = random(&mut rng, n, m);
        let k = kron(&DMatrix::identity(m, m), &a) + kron(&b.transpose(), &DMatrix::identity(n, n));
        let x_or = k.lu().solve(&vec_of(&c)).unwrap();
        let x = solve_sylvester(&a, &b, &c).unwrap();
        assert!((vec_of(&x) - x_or).amax() < 1e-11, "n={n} m={m}");
    }
}

#[test]
fn lyapunov_equals_kronecker_solve() {
    let mut rng = ChaCha8Rng::seed_from_u64(12);
    for n in [1usize, 2, 4, 6, 8] {
        let a = random(&mut rng, n, n) - DMatrix::identity(n, n) * 1.5;
        let q0 = random(&mut rng, n, n);
        let q = &q0 * q0.transpose();
        let i = DMatrix::identity(n, n);
        // continuous: (I kron A + A kron I) vec X = -vec Q
        let k = kron(&i, &a) + kron(&a, &i);
        let x_or = k.lu().solve(&(-vec_of(&q))).unwrap();
        assert!(
            (vec_of(&lyap(&a, &q).unwrap()) - x_or).amax() < 1e-11,
            "lyap n={n}"
        );
        // discrete: (A kron A - I) vec X = -vec Q
        let ad = &a * 0.3;
        let k = kron(&ad, &ad) - DMatrix::identity(n * n, n * n);
        let x_or = k.lu().solve(&(-vec_of(&q))).unwrap();
        assert!(
            (vec_of(&dlyap(&ad, &q).unwrap()) - x_or).amax() < 1e-11,
            "dlyap n={n}"
        );
    }
}
