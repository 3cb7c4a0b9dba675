//! Property tests of the foundation (issue acceptance 4): IK(FK(l)) = l and FK(IK(x)) = x
//! near home; C^T Mp C = I and C^T B C = Lambda for random SPD Mp and B = alpha K; cubic
//! natural frequencies against a hand derivation.

use flexhex::decouple::congruence_transform;
use flexhex::kinematics::{ForwardOptions, forward, inverse};
use flexhex::model::JointSpaceModel;
use flexhex::spatial::{Pose, pose_from_chi};
use flexhex::{Matrix6, Vector6, reference};
use proptest::prelude::*;

fn small_chi() -> impl Strategy<Value = Vector6> {
    // Within a few strokes: +-2 mrad, +-2 mm.
    prop::array::uniform6(-1.0f64..1.0).prop_map(|a| {
        Vector6::new(
            2e-3 * a[0],
            2e-3 * a[1],
            2e-3 * a[2],
            2e-3 * a[3],
            2e-3 * a[4],
            2e-3 * a[5],
        )
    })
}

fn displaced(home: &Pose, chi: &Vector6) -> Pose {
    let s = pose_from_chi(chi);
    Pose::from_parts(
        (home.translation.vector + s.translation.vector).into(),
        s.rotation * home.rotation,
    )
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(64))]

    #[test]
    fn fk_of_ik_is_identity(chi in small_chi()) {
        let hex = reference::uw();
        let x = displaced(&hex.home_bp, &chi);
        let l = inverse(&hex, &x).unwrap().lengths;
        let sol = forward(&hex, &l, &hex.home_bp, ForwardOptions::default()).unwrap();
        let dt = (sol.x_bp.translation.vector - x.translation.vector).norm();
        let dr = sol.x_bp.rotation.angle_to(&x.rotation);
        prop_assert!(dt < 1e-12 && dr < 1e-12, "dt {dt} dr {dr}");
        // and IK(FK(l)) = l
        let l2 = inverse(&hex, &sol.x_bp).unwrap().lengths;
        prop_assert!((l2 - l).amax() < 1e-13);
    }

    #[test]
    fn congruence_diagonalizes_random_spd(seed in prop::array::uniform32(-1.0f64..1.0), kd in prop::array::uniform6(0.1f64..10.0), alpha in 1e-5f64..1e-2) {
        let mut a = Matrix6::zeros();
        for i in 0..6 { for j in 0..6 { a[(i, j)] = seed[(i * 6 + j) % 32] + if i == j { 0.0 } else { 0.1 * (i as f64 - j as f64) }; } }
        let mp = a * a.transpose() + Matrix6::identity() * 0.5;
        let k = Matrix6::from_diagonal(&Vector6::from_row_slice(&kd)) * 1e4;
        let b = k * alpha;
        let (c, omega) = congruence_transform(&mp, &k).unwrap();
        let ctmc = c.transpose() * mp * c;
        prop_assert!((ctmc - Matrix6::identity()).amax() < 1e-10, "{}", ctmc);
        let ctbc = c.transpose() * b * c;
        let lambda = Matrix6::from_diagonal(&Vector6::from_fn(|i, _| alpha * omega[i]));
        prop_assert!((ctbc - lambda).amax() < 1e-10 * lambda.amax());
    }
}

#[test]
fn cubic_natural_frequencies_match_hand_derivation() {
    // Hand derivation, cube edge a, body diagonal vertical, reference point the cube centre.
    // Each strut direction u is a cube axis, each used twice: sum u u^T = 2 I.
    // A payload joint p sits at a cube vertex, |p| = a sqrt(3)/2; for a strut along the cube
    // axis e, p x u = (a/2)(e' + e'') has |p x u|^2 = a^2/2, of which a^2/3 along the
    // vertical body diagonal and a^2/6 across it. Summed over the six struts (the cross terms
    // cancel by symmetry): sum (p x u)(p x u)^T = diag(a^2/2, a^2/2, 2 a^2) in {B}.
    // With Mp = J^-T Mx J^-1 + m_s I, J^T Mp J = Mx + m_s J^T J, J^T K J = k J^T J, so
    //   translation (x, y, z):  w^2 = 2 k / (m + 2 m_s)
    //   rotation about x, y:    w^2 = (k a^2/2) / (I_c + m_s a^2/2)
    //   rotation about z:       w^2 = 2 k a^2 / (I_c + 2 m_s a^2)
    let hex = reference::cubic();
    let m = JointSpaceModel::new(&hex).unwrap();
    let f = m.modes().unwrap().natural_frequencies_hz;
    let (k, a) = (reference::UW_STIFFNESS, reference::UW_STRUT_LENGTH);
    let (mass, ic, ms) = (
        reference::UW_PAYLOAD_MASS,
        reference::UW_PAYLOAD_INERTIA,
        reference::UW_STRUT_MASS,
    );
    let two_pi = 2.0 * std::f64::consts::PI;
    let ft = (2.0 * k / (mass + 2.0 * ms)).sqrt() / two_pi;
    let fxy = (k * a * a / 2.0 / (ic + ms * a * a / 2.0)).sqrt() / two_pi;
    let fz = (2.0 * k * a * a / (ic + 2.0 * ms * a * a)).sqrt() / two_pi;
    let mut expect = [ft, ft, ft, fxy, fxy, fz];
    expect.sort_by(f64::total_cmp);
    println!("cubic modes {f:?} vs hand {expect:?}");
    for i in 0..6 {
        assert!(
            (f[i] - expect[i]).abs() < 1e-9 * expect[i],
            "{i}: {} vs {}",
            f[i],
            expect[i]
        );
    }
}

#[test]
fn uw_modes_span_20_to_45_hz() {
    let m = JointSpaceModel::new(&reference::uw()).unwrap();
    let f = m.modes().unwrap().natural_frequencies_hz;
    println!("uw modes (Hz): {f:?}");
    assert!(
        f[0] > 15.0 && f[0] < 25.0 && f[5] > 30.0 && f[5] < 50.0,
        "{f:?}"
    );
}
