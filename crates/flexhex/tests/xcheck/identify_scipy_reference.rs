//! Cross-check against scipy (tests/data/identify/reference.json, made by
//! tests/data/identify/make_reference.py): symmetric Procrustes vs
//! scipy.linalg.solve_continuous_lyapunov, SPDE vs the sqrtm geometric mean, OLS vs lstsq.

use flexhex::identify::{Gram, ols, spde, symmetric_procrustes};
use nalgebra::DMatrix;

fn mat(v: &serde_json::Value) -> DMatrix<f64> {
    let rows: Vec<Vec<f64>> = serde_json::from_value(v.clone()).unwrap();
    DMatrix::from_fn(rows.len(), rows[0].len(), |i, j| rows[i][j])
}

#[test]
fn estimators_match_scipy_reference() {
    let path = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../../tests/data/identify/reference.json"
    );
    let r: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(path).unwrap()).unwrap();
    let (a, b) = (mat(&r["a"]), mat(&r["b"]));
    let g = Gram::from_matrices(&a, &b).unwrap();
    let rel = |x: &DMatrix<f64>, y: &DMatrix<f64>| (x - y).norm() / y.norm();
    let sp = symmetric_procrustes(&g).unwrap().x;
    let sd = spde(&g).unwrap().x;
    let ls = ols(&g).unwrap().x;
    assert!(
        rel(&sp, &mat(&r["symmetric_procrustes"])) < 1e-12,
        "{}",
        rel(&sp, &mat(&r["symmetric_procrustes"]))
    );
    assert!(
        rel(&sd, &mat(&r["spde"])) < 1e-12,
        "{}",
        rel(&sd, &mat(&r["spde"]))
    );
    assert!(
        rel(&ls, &mat(&r["ols"])) < 1e-12,
        "{}",
        rel(&ls, &mat(&r["ols"]))
    );
    // the noisy problem is far from exact: the three estimates really differ
    assert!(rel(&sd, &sp) > 1e-3);
}
