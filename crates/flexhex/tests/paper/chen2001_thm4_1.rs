//! Chen 2001 Theorems 4.1 and 4.2 as numbers: with `D1 P D2` and `D1 D2` diagonal the
//! decoupled controller `K' = D2 K D1` (eq. 4.15) gives `L_i = L_o`, `S_i = S_o`, `T_i = T_o`
//! to round-off (eqs. 4.18-4.19, 4.28-4.29), hence equal robust-stability margins for S1/S2
//! and S3/S4 (eqs. 4.30-4.31); a decoupler breaking the conditions does not.

use flexhex::Matrix6;
use flexhex::control::Compensator;
use flexhex::control::robust::{
    CMatrix, Weight, decoupling_symmetry, joint_space_frf, robust_stability,
};
use flexhex::lti::log_grid_rad as log_grid;
use nalgebra::DVector;
use num_complex::Complex64;

fn mp() -> Matrix6 {
    // a symmetric positive definite joint-space mass matrix (kg), strongly coupled
    let a = Matrix6::from_fn(|i, j| ((i * 3 + j * 5) % 7) as f64 * 0.1 - 0.3);
    a * a.transpose() + Matrix6::identity() * 2.0
}

fn to_c(m: &Matrix6) -> CMatrix {
    CMatrix::from_fn(6, 6, |i, j| Complex64::new(m[(i, j)], 0.0))
}

struct Setup {
    omega: Vec<f64>,
    p: Vec<CMatrix>,
    v: Matrix6,
    d: DVector<f64>,
    k_diag: Vec<DVector<Complex64>>,
}

fn setup() -> Setup {
    let m = mp();
    let (kk, alpha) = (2e4, 1e-3);
    let k = Matrix6::identity() * kk;
    let b = k * alpha;
    let omega = log_grid(1.0, 1e4, 300).unwrap();
    let p = joint_space_frf(&m, &b, &k, &omega).unwrap();
    let eig = m.symmetric_eigen();
    // six different channel compensators (PID with roll-off)
    let comps: Vec<Compensator> = (0..6)
        .map(|i| {
            Compensator::pid(3e4 * (1.0 + 0.1 * i as f64), 2e5, 80.0, 1e-4)
                .unwrap()
                .then(&Compensator::lowpass2(5e3, 0.6).unwrap())
        })
        .collect();
    let k_diag = omega
        .iter()
        .map(|w| DVector::from_iterator(6, comps.iter().map(|c| c.freq(*w))))
        .collect();
    Setup {
        omega,
        p,
        v: eig.eigenvectors,
        d: DVector::from_iterator(6, eig.eigenvalues.iter().copied()),
        k_diag,
    }
}

#[test]
fn thm4_1_similarity_gives_li_equal_lo() {
    let s = setup();
    // similarity (Chen 2001 eq. 2.4-2.5): D1 = V^T, D2 = V, D1 D2 = I
    let sym = decoupling_symmetry(
        &s.omega,
        &s.p,
        &to_c(&s.v.transpose()),
        &to_c(&s.v),
        &s.k_diag,
    )
    .unwrap();
    assert!(
        sym.offdiag_d1_p_d2 < 1e-12,
        "Lambda not diagonal: {}",
        sym.offdiag_d1_p_d2
    );
    assert!(sym.li_minus_lo_max < 1e-12 * sym.lo_max, "{sym:?}");
    assert!(
        sym.ti_minus_to_max < 1e-12 && sym.si_minus_so_max < 1e-12,
        "{sym:?}"
    );
}

#[test]
fn thm4_1_congruence_with_identical_struts_also_symmetric() {
    // congruence C = V D^-1/2 (C^T Mp C = I): D1 = C^T, D2 = C, D1 D2 = D^-1 is diagonal
    // when the struts are identical, so Theorem 4.1 applies to it as well
    let s = setup();
    let c =
        s.v * Matrix6::from_diagonal(&s.d.map(|d| 1.0 / d.sqrt()).fixed_rows::<6>(0).into_owned());
    let sym =
        decoupling_symmetry(&s.omega, &s.p, &to_c(&c.transpose()), &to_c(&c), &s.k_diag).unwrap();
    assert!(
        sym.offdiag_d1_d2 < 1e-12,
        "D1 D2 not diagonal: {}",
        sym.offdiag_d1_d2
    );
    assert!(sym.li_minus_lo_max < 1e-12 * sym.lo_max, "{sym:?}");
}

#[test]
fn thm4_1_fails_when_lambda_is_not_diagonal() {
    // D1 = R, D2 = R^-1 with a non-orthogonal R: D1 D2 = I but D1 P D2 is not diagonal
    let s = setup();
    let r = Matrix6::identity() + Matrix6::from_fn(|i, j| if j == i + 1 { 0.5 } else { 0.0 });
    let ri = r.try_inverse().unwrap();
    let sym = decoupling_symmetry(&s.omega, &s.p, &to_c(&r), &to_c(&ri), &s.k_diag).unwrap();
    assert!(sym.offdiag_d1_p_d2 > 1e-2);
    assert!(sym.li_minus_lo_max > 1e-2 * sym.lo_max, "{sym:?}");
}

#[test]
fn thm4_2_equal_margins_for_s1_s2_and_s3_s4() {
    let s = setup();
    let (d1, d2) = (to_c(&s.v.transpose()), to_c(&s.v));
    let k: Vec<CMatrix> = s
        .k_diag
        .iter()
        .map(|kd| &d2 * CMatrix::from_diagonal(kd) * &d1)
        .collect();
    // a high-pass multiplicative uncertainty weight, scalar (eq. 4.20-4.21)
    let w1 = Weight::Scalar(Compensator::lead_lag(0.1, 300.0, 3e4).unwrap());
    let rs = robust_stability(&s.omega, &s.p, &k, &w1, &Weight::Identity).unwrap();
    assert!(
        (rs.s1.gamma_min - rs.s2.gamma_min).abs() < 1e-12 * rs.s1.gamma_min,
        "{rs:?}"
    );
    assert!(
        (rs.s3.gamma_min - rs.s4.gamma_min).abs() < 1e-12 * rs.s3.gamma_min,
        "{rs:?}"
    );
    // the decoupled closed loop: ||w T_o|| = max over channels of |w t_i| (T_o = V T_d V^T)
    let mut direct = 0.0f64;
    for (kk, (pk, kd)) in s.p.iter().zip(&s.k_diag).enumerate() {
        let lam = &d1 * pk * &d2;
        let w = Compensator::lead_lag(0.1, 300.0, 3e4)
            .unwrap()
            .freq(s.omega[kk]);
        for i in 0..6 {
            let l = lam[(i, i)] * kd[i];
            direct = direct.max((w * l / (1.0 + l)).norm());
        }
    }
    assert!(
        (rs.s1.gamma_min - direct).abs() < 1e-10 * direct,
        "{} vs {direct}",
        rs.s1.gamma_min
    );
    // with a non-conforming decoupler the input and output margins differ
    let r = Matrix6::identity() + Matrix6::from_fn(|i, j| if j == i + 1 { 0.5 } else { 0.0 });
    let (d1, d2) = (to_c(&r), to_c(&r.try_inverse().unwrap()));
    let k: Vec<CMatrix> = s
        .k_diag
        .iter()
        .map(|kd| &d2 * CMatrix::from_diagonal(kd) * &d1)
        .collect();
    let rs = robust_stability(&s.omega, &s.p, &k, &w1, &Weight::Identity).unwrap();
    assert!(
        (rs.s1.gamma_min - rs.s2.gamma_min).abs() > 1e-3 * rs.s1.gamma_min,
        "{rs:?}"
    );
}
