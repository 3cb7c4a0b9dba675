//! Cross-check of `flexhex::prioritized` against numpy values computed by a different
//! method (tests/data/prioritized/make_reference.py: KKT / lstsq solutions of Problems 5.1
//! and 5.6, an independent assembly of the fast steering mirror).

use flexhex::prioritized::fsm::FastSteeringMirror;
use flexhex::prioritized::{Failure, force, isotropic, velocity};
use nalgebra::{DMatrix, DVector};
use serde_json::Value;

fn reference() -> Value {
    let path = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../../tests/data/prioritized/reference.json"
    );
    serde_json::from_str(&std::fs::read_to_string(path).unwrap()).unwrap()
}

fn mat(v: &Value) -> DMatrix<f64> {
    let rows: Vec<Vec<f64>> = serde_json::from_value(v.clone()).unwrap();
    let (r, c) = (rows.len(), rows.first().map_or(0, |x| x.len()));
    DMatrix::from_fn(r, c, |i, j| rows[i][j])
}

fn vec(v: &Value) -> DVector<f64> {
    let x: Vec<f64> = serde_json::from_value(v.clone()).unwrap();
    DVector::from_vec(x)
}

#[test]
fn fsm_jacobians_match_numpy_assembly() {
    let r = reference();
    let model = FastSteeringMirror::unit_cube().constrained_model().unwrap();
    let j = model
        .differential_kinematics()
        .unwrap()
        .manipulability_jacobian;
    assert!((j - mat(&r["fsm_eq5_74"])).abs().max() < 1e-13);
    let j1 = model
        .with_failures(&[Failure::torque(0)])
        .unwrap()
        .differential_kinematics()
        .unwrap()
        .manipulability_jacobian;
    assert!((j1 - mat(&r["fsm_eq5_76"])).abs().max() < 1e-13);
}

#[test]
fn theorems_match_numpy_kkt_solutions() {
    let r = reference();
    for (k, c) in r["cases"].as_array().unwrap().iter().enumerate() {
        let (jm, js, w1, w2) = (mat(&c["jm"]), mat(&c["js"]), mat(&c["w1"]), mat(&c["w2"]));
        let (dchi_m, dth_d, dchi_s) = (vec(&c["dchi_m"]), vec(&c["dtheta_d"]), vec(&c["dchi_s"]));
        let (f_dm, tau_d, f_ds) = (vec(&c["f_dm"]), vec(&c["tau_d"]), vec(&c["f_ds"]));
        let check = |name: &str, got: DVector<f64>| {
            let want = vec(&c[name]);
            let err = (&got - &want).abs().max();
            assert!(err < 1e-10, "case {k} {name}: error {err:e}");
        };
        let t53 = velocity::joint_and_secondary(&jm, &js, &w1, &w2).unwrap();
        check("theorem_5_3", t53.apply(&dchi_m, &dth_d, &dchi_s).unwrap());
        let t54 = velocity::min_joint(&jm, &js, &w1).unwrap();
        check("theorem_5_4", t54.apply(&dchi_m, &dth_d, &dchi_s).unwrap());
        let t55 = velocity::min_secondary(&jm, &js, &w2).unwrap();
        check("theorem_5_5", t55.apply(&dchi_m, &dth_d, &dchi_s).unwrap());
        let t57 = force::torque_and_secondary(&jm, &js, &w1, &w2).unwrap();
        check("theorem_5_7", t57.apply(&f_dm, &tau_d, &f_ds).unwrap());
        let t58 = force::min_torque(&jm, &js, &w1).unwrap();
        check("theorem_5_8", t58.apply(&f_dm, &tau_d, &f_ds).unwrap());
        if let Some(bound) = c["isotropic_bound"].as_f64() {
            let iso = isotropic::isotropic_mapping(&jm).unwrap();
            assert!((iso.bound - bound).abs() < 1e-12 * bound, "case {k}");
            assert!(
                (iso.condition_number - bound).abs() < 1e-9 * bound,
                "case {k}"
            );
        }
    }
}
