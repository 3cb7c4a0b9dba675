//! Issue 13: `hinf_norm`/`h2_norm` stay finite and scale exactly under power-of-two
//! scaling across 1e-150..1e150: the H-inf norm is homogeneous in the output (C, D -> s C,
//! s D gives s ||G||) and invariant under time scaling (A, B -> t A, t B), and the H2 norm
//! of the time-scaled system is sqrt(t) times.

use flexhex::lti::StateSpace;
use nalgebra::DMatrix;
use proptest::prelude::*;

fn sys(t: f64, s: f64) -> StateSpace<flexhex::lti::Continuous> {
    let a = DMatrix::from_row_slice(3, 3, &[-1.0, 0.3, 0.0, -0.2, -0.5, 0.4, 0.0, -0.1, -2.0]) * t;
    let b = DMatrix::from_row_slice(3, 2, &[1.0, 0.0, 0.5, 1.0, 0.0, 2.0]) * t;
    let c = DMatrix::from_row_slice(2, 3, &[1.0, 0.0, 1.0, 0.0, 3.0, 0.5]) * s;
    let d = DMatrix::zeros(2, 2);
    StateSpace::<flexhex::lti::Continuous>::new(a, b, c, d).unwrap()
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(24))]
    #[test]
    fn lti_norm_scales_across_1e_minus150_to_1e150(et in -150.0f64..150.0, es in -150.0f64..150.0) {
        let (t, s) = (10f64.powf(et), 10f64.powf(es));
        let base = sys(1.0, 1.0);
        let h0 = base.hinf_norm().unwrap().norm;
        let g0 = base.h2_norm().unwrap();
        let sc = sys(t, s);
        let h = sc.hinf_norm().unwrap().norm;
        let g = sc.h2_norm().unwrap();
        prop_assert!(h.is_finite() && g.is_finite());
        prop_assert!((h / (s * h0) - 1.0).abs() < 1e-6, "hinf {} vs {}", h, s * h0);
        prop_assert!((g / (s * t.sqrt() * g0) - 1.0).abs() < 1e-6, "h2 {} vs {}", g, s * t.sqrt() * g0);
    }
}
