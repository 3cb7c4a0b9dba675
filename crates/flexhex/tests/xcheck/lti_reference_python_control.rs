//! Cross-checks of the `lti` module against python-control 0.10 + slycot 0.7 and scipy
//! (values in tests/data/lti/reference.json, made by tests/data/lti/make_reference.py):
//! H-infinity norms of 20 random stable systems (slycot AB13DD, tol 1e-10) to 1e-6
//! relative, H2 norms, Gramians (`solve_continuous_lyapunov` / `solve_discrete_lyapunov`),
//! Sylvester (`solve_sylvester`), `cont2discrete` (ZOH, bilinear), `dlsim`,
//! `frequency_response`.

use crate::common::{data_json, dmatrix as mat};
use flexhex::lti::{Continuous, Discrete, StateSpace, solve_sylvester};
use nalgebra::DMatrix;
use serde_json::Value;

fn reference() -> Value {
    data_json("lti/reference.json")
}

/// Shape-aware matrix: python writes empty-row matrices as [] so use known sizes.
fn mat_sized(v: &Value, nr: usize, nc: usize) -> DMatrix<f64> {
    if nr == 0 || nc == 0 {
        return DMatrix::zeros(nr, nc);
    }
    mat(v)
}

enum Sys {
    C(StateSpace<Continuous>),
    D(StateSpace<Discrete>),
}

fn system(s: &Value) -> Sys {
    let a = mat(&s["a"]);
    let b = mat(&s["b"]);
    let c = mat(&s["c"]);
    let d = mat(&s["d"]);
    match s["dt"].as_f64() {
        None => Sys::C(StateSpace::<Continuous>::new(a, b, c, d).unwrap()),
        Some(dt) => Sys::D(StateSpace::<Discrete>::new(a, b, c, d, dt).unwrap()),
    }
}

fn rel(a: &DMatrix<f64>, b: &DMatrix<f64>) -> f64 {
    (a - b).amax() / b.amax().max(1e-300)
}

#[test]
fn hinf_matches_slycot_on_20_random_systems_to_1e_6() {
    let r = reference();
    let systems = r["systems"].as_array().unwrap();
    assert_eq!(systems.len(), 20);
    let mut worst: f64 = 0.0;
    for s in systems {
        let want = s["hinf"].as_f64().unwrap();
        let (got, peak_hz, dt) = match system(s) {
            Sys::C(sys) => {
                let h = sys.hinf_norm().unwrap();
                (h.norm, h.peak_frequency_hz, None)
            }
            Sys::D(sys) => {
                let h = sys.hinf_norm().unwrap();
                (h.norm, h.peak_frequency_hz, Some(sys.time.dt))
            }
        };
        let e = (got - want).abs() / want;
        worst = worst.max(e);
        assert!(
            e < 1e-6,
            "{}: hinf {got} vs slycot {want} (rel {e:.2e})",
            s["name"]
        );
        // The peak frequency agrees with slycot's (rad/s) where the peak is isolated.
        let want_w = s["hinf_peak_rad_s"].as_f64().unwrap();
        let got_w = 2.0 * std::f64::consts::PI * peak_hz;
        let scale = match dt {
            Some(dt) => std::f64::consts::PI / dt,
            None => want_w.max(1e-3),
        };
        assert!(
            (got_w - want_w).abs() < 1e-3 * scale,
            "{}: peak {got_w} rad/s vs slycot {want_w}",
            s["name"]
        );
    }
    eprintln!("worst hinf relative difference vs slycot: {worst:.2e}");
}

#[test]
fn h2_matches_python_control() {
    let r = reference();
    for s in r["systems"].as_array().unwrap() {
        match (system(s), s["h2"].as_f64()) {
            (Sys::C(sys), Some(want)) => {
                let got = sys.h2_norm().unwrap();
                assert!(
                    (got - want).abs() < 1e-8 * want,
                    "{}: {got} vs {want}",
                    s["name"]
                );
            }
            (Sys::C(sys), None) => {
                assert!(
                    sys.h2_norm().is_err(),
                    "{}: D != 0 must be an error",
                    s["name"]
                );
            }
            (Sys::D(sys), Some(want)) => {
                let got = sys.h2_norm().unwrap();
                assert!(
                    (got - want).abs() < 1e-8 * want,
                    "{}: {got} vs {want}",
                    s["name"]
                );
            }
            (Sys::D(_), None) => panic!("discrete h2 missing"),
        }
    }
}

/// Agreement with scipy is limited by the conditioning of the equations (the worst case,
/// sys19, is a 24-state discrete system with |z| up to 0.9994 and a Gramian of condition
/// number 2e8, on which scipy's own relative residual is 7e-12), so the test asserts (a) our
/// relative residual is comparable to that of scipy's solution (at most 10x, or 1e-13), and
/// (b) agreement to 1e-7.
#[test]
fn gramians_match_scipy_lyapunov_solvers() {
    let r = reference();
    for s in r["systems"].as_array().unwrap() {
        let want = mat(&s["gramian"]);
        let (got, res_got, res_want) = match system(s) {
            Sys::C(sys) => {
                let x = sys.controllability_gramian().unwrap();
                let q = &sys.b * sys.b.transpose();
                let res =
                    |x: &DMatrix<f64>| (&sys.a * x + x * sys.a.transpose() + &q).amax() / x.amax();
                (x.clone(), res(&x), res(&want))
            }
            Sys::D(sys) => {
                let x = sys.controllability_gramian().unwrap();
                let q = &sys.b * sys.b.transpose();
                let res =
                    |x: &DMatrix<f64>| (&sys.a * x * sys.a.transpose() - x + &q).amax() / x.amax();
                (x.clone(), res(&x), res(&want))
            }
        };
        let e = rel(&got, &want);
        assert!(e < 1e-7, "{}: gramian rel diff {e:.2e}", s["name"]);
        assert!(
            res_got <= (10.0 * res_want).max(1e-13),
            "{}: residual {res_got:.2e} vs scipy's {res_want:.2e}",
            s["name"]
        );
    }
}

#[test]
fn sylvester_matches_scipy() {
    let r = reference();
    for case in r["sylvester"].as_array().unwrap() {
        let (a, b, c, want) = (
            mat(&case["a"]),
            mat(&case["b"]),
            mat(&case["c"]),
            mat(&case["x"]),
        );
        let got = solve_sylvester(&a, &b, &c).unwrap();
        let e = rel(&got, &want);
        assert!(
            e < 1e-9,
            "sylvester {}x{}: rel diff {e:.2e}",
            a.nrows(),
            b.nrows()
        );
    }
}

/// Tolerance 1e-8 relative to the largest entry: on the worst case (sys13, lightly damped
/// modes, eigenvector condition 2e3) numpy's dense solve and python-control already differ by
/// 9e-10 relative.
#[test]
fn frequency_response_matches_python_control() {
    let r = reference();
    for s in r["systems"].as_array().unwrap() {
        let f: Vec<f64> = s["freq_hz"]
            .as_array()
            .unwrap()
            .iter()
            .map(|v| v.as_f64().unwrap())
            .collect();
        let h = match system(s) {
            Sys::C(sys) => sys.freqresp(&f).unwrap().h,
            Sys::D(sys) => sys.freqresp(&f).unwrap().h,
        };
        let (re, im) = (&s["fresp_re"], &s["fresp_im"]);
        for (k, g) in h.iter().enumerate() {
            let mut scale: f64 = 0.0;
            let mut err: f64 = 0.0;
            for i in 0..g.nrows() {
                for j in 0..g.ncols() {
                    let w = num_complex::Complex64::new(
                        re[i][j][k].as_f64().unwrap(),
                        im[i][j][k].as_f64().unwrap(),
                    );
                    scale = scale.max(w.norm());
                    err = err.max((g[(i, j)] - w).norm());
                }
            }
            assert!(
                err < 1e-8 * scale,
                "{} f={}: err {err:.2e} scale {scale:.2e}",
                s["name"],
                f[k]
            );
        }
    }
}

#[test]
fn c2d_zoh_and_bilinear_match_scipy_cont2discrete() {
    let r = reference();
    let systems = r["systems"].as_array().unwrap();
    for case in r["c2d"].as_array().unwrap() {
        let i = case["system"].as_u64().unwrap() as usize;
        let Sys::C(sys) = system(&systems[i]) else {
            panic!()
        };
        let dt = case["dt"].as_f64().unwrap();
        let z = sys.c2d_zoh(dt).unwrap();
        let t = sys.c2d_tustin(dt, None).unwrap();
        for (got, want) in [(&z, &case["zoh"]), (&t, &case["bilinear"])] {
            let w: Vec<DMatrix<f64>> = (0..4)
                .map(|k| {
                    let (nr, nc) = match k {
                        0 => (sys.nstates(), sys.nstates()),
                        1 => (sys.nstates(), sys.ninputs()),
                        2 => (sys.noutputs(), sys.nstates()),
                        _ => (sys.noutputs(), sys.ninputs()),
                    };
                    mat_sized(&want[k], nr, nc)
                })
                .collect();
            for (g, w) in [&got.a, &got.b, &got.c, &got.d].into_iter().zip(&w) {
                let e = (g - w).amax() / w.amax().max(1.0);
                assert!(e < 1e-10, "system {i}: c2d rel diff {e:.2e}");
            }
        }
    }
}

#[test]
fn lsim_matches_scipy_dlsim() {
    let r = reference();
    let systems = r["systems"].as_array().unwrap();
    for case in r["dlsim"].as_array().unwrap() {
        let i = case["system"].as_u64().unwrap() as usize;
        let Sys::D(sys) = system(&systems[i]) else {
            panic!()
        };
        let u = mat(&case["u"]);
        let want = mat(&case["y"]);
        let x0: Vec<f64> = case["x0"]
            .as_array()
            .unwrap()
            .iter()
            .map(|v| v.as_f64().unwrap())
            .collect();
        let uflat: Vec<f64> = (0..u.nrows())
            .flat_map(|k| (0..u.ncols()).map(move |j| (k, j)))
            .map(|(k, j)| u[(k, j)])
            .collect();
        let res = sys.lsim(&uflat, Some(&x0)).unwrap();
        let got = DMatrix::from_row_slice(u.nrows(), sys.noutputs(), &res.y);
        let e = rel(&got, &want);
        assert!(e < 1e-10, "system {i}: dlsim rel diff {e:.2e}");
    }
}
