//! Chen 2001 Theorem 4.1 on the `uw` preset: the similarity decoupler (`D1 = V^T`,
//! `D2 = V`) and the congruence decoupler (identical struts) give `L_i = L_o` to round-off
//! with six different channel compensators; the `J^T` decoupler does not (its
//! `T_y P T_u` is not diagonal on `uw`).

use flexhex::Matrix6;
use flexhex::control::Compensator;
use flexhex::control::robust::{CMatrix, decoupling_symmetry, joint_space_frf};
use flexhex::decouple::{DecoupleOptions, Method, decouple};
use flexhex::lti::log_grid_rad as log_grid;
use flexhex::model::{JointSpaceModel, Problem};
use nalgebra::DVector;
use num_complex::Complex64;

fn to_c(m: &Matrix6) -> CMatrix {
    CMatrix::from_fn(6, 6, |i, j| Complex64::new(m[(i, j)], 0.0))
}

#[test]
fn uw_similarity_and_congruence_li_equals_lo_jt_not() {
    let model = JointSpaceModel::new(&flexhex::reference::uw()).unwrap();
    let omega = log_grid(1.0, 1e5, 200).unwrap();
    let p = joint_space_frf(&model.mp, &model.b, &model.k, &omega).unwrap();
    let comps: Vec<Compensator> = (0..6)
        .map(|i| {
            Compensator::lead_at(500.0 * 1.6f64.powi(i), 50f64.to_radians())
                .unwrap()
                .scaled(1e4 * (1.0 + i as f64))
        })
        .collect();
    let k_diag: Vec<DVector<Complex64>> = omega
        .iter()
        .map(|w| DVector::from_iterator(6, comps.iter().map(|c| c.freq(*w))))
        .collect();
    let rel = |m: Method| {
        let d = decouple(&model, m, Problem::Quiet, DecoupleOptions::default()).unwrap();
        let s = decoupling_symmetry(
            &omega,
            &p,
            &to_c(&d.output_transform),
            &to_c(&d.input_transform),
            &k_diag,
        )
        .unwrap();
        s.li_minus_lo_max / s.lo_max
    };
    let sim = rel(Method::Similarity);
    let con = rel(Method::Congruence);
    let jt = rel(Method::JacobianTranspose);
    assert!(sim < 1e-12, "similarity: {sim:e}");
    assert!(con < 1e-12, "congruence: {con:e}");
    assert!(jt > 1e-3, "J^T: {jt:e}");
}
