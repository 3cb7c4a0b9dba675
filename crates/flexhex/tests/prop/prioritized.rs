//! Invariants of the prioritized-manipulation mappings (Chen 2001 Chapter 5), on random
//! Jacobians and weights drawn from fixed seeds.
//!
//! - every mapping achieves the major DOF exactly: `J_m major = I`, and its desired-motion
//!   gains do not disturb them (`J_m joint_desired = 0`, `J_m secondary_desired = 0`);
//! - Theorem 5.3 (and 5.4, 5.5) is no worse in its cost than random feasible alternatives;
//! - Theorems 5.7-5.9 give torques that satisfy (5.45) and are no worse than alternatives;
//! - Theorem 5.13's `H` attains `sigma_t / sigma_m`, random orthonormal `H` do not beat it;
//! - reconfiguration after failures follows (5.21) and (5.25)-(5.26).

use flexhex::prioritized::force::{self, ForceWeights};
use flexhex::prioritized::isotropic;
use flexhex::prioritized::linalg;
use flexhex::prioritized::velocity::{self, VelocityWeights};
use flexhex::prioritized::{ConstrainedModel, Failure, JointKind};
use nalgebra::{DMatrix, DVector};
use rand::rngs::ChaCha8Rng;
use rand::{RngExt, SeedableRng};

const CASES: u64 = 60;

fn rmat(rng: &mut ChaCha8Rng, r: usize, c: usize) -> DMatrix<f64> {
    DMatrix::from_fn(r, c, |_, _| rng.random_range(-1.0..1.0))
}
fn rvec(rng: &mut ChaCha8Rng, n: usize) -> DVector<f64> {
    DVector::from_fn(n, |_, _| rng.random_range(-1.0..1.0))
}
/// A well-conditioned random weight (identity plus a random perturbation).
fn rweight(rng: &mut ChaCha8Rng, n: usize) -> DMatrix<f64> {
    DMatrix::identity(n, n) + 0.4 * rmat(rng, n, n)
}
/// Sizes: n joints, m1 major, m2 secondary with m1 <= n.
fn sizes(rng: &mut ChaCha8Rng) -> (usize, usize, usize) {
    let n = rng.random_range(2..8usize);
    let m1 = rng.random_range(1..=n.min(3));
    let m2 = rng.random_range(1..5usize);
    (n, m1, m2)
}

fn max_abs(m: &DMatrix<f64>) -> f64 {
    m.iter().fold(0.0_f64, |a, &x| a.max(x.abs()))
}

#[test]
fn every_velocity_mapping_achieves_the_major_dof_exactly() {
    for seed in 0..CASES {
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        let (n, m1, m2) = sizes(&mut rng);
        let jm = rmat(&mut rng, m1, n);
        let js = rmat(&mut rng, m2, n);
        let (w1, w2) = (rweight(&mut rng, n), rweight(&mut rng, m2));
        let maps = [
            velocity::joint_and_secondary(&jm, &js, &w1, &w2).unwrap(),
            velocity::min_joint(&jm, &js, &w1).unwrap(),
            velocity::min_secondary(&jm, &js, &w2).unwrap(),
        ];
        for map in &maps {
            let e = max_abs(&(&jm * &map.major - DMatrix::identity(m1, m1)));
            assert!(
                e < 1e-9,
                "seed {seed} {:?}: J_m major - I = {e:e}",
                map.theorem
            );
            assert!(max_abs(&(&jm * &map.joint_desired)) < 1e-9, "seed {seed}");
            assert!(
                max_abs(&(&jm * &map.secondary_desired)) < 1e-9,
                "seed {seed}"
            );
        }
        if n > m1 {
            let iso = isotropic::isotropic_mapping(&jm).unwrap();
            let e = max_abs(&(&jm * &iso.mapping - DMatrix::identity(m1, m1)));
            assert!(e < 1e-9, "seed {seed}: J S - I = {e:e}");
        }
    }
}

#[test]
fn theorem_5_3_is_no_worse_than_random_feasible_alternatives() {
    for seed in 0..CASES {
        let mut rng = ChaCha8Rng::seed_from_u64(100 + seed);
        let (n, m1, m2) = sizes(&mut rng);
        let jm = rmat(&mut rng, m1, n);
        let js = rmat(&mut rng, m2, n);
        let w = VelocityWeights {
            w1: rweight(&mut rng, n),
            w2: rweight(&mut rng, m2),
        };
        let (dchi_m, dtheta_d, dchi_s) =
            (rvec(&mut rng, m1), rvec(&mut rng, n), rvec(&mut rng, m2));
        let map = velocity::joint_and_secondary(&jm, &js, &w.w1, &w.w2).unwrap();
        let best = map.apply(&dchi_m, &dtheta_d, &dchi_s).unwrap();
        let best_cost = velocity::velocity_cost(&js, &w, &best, &dtheta_d, &dchi_s).unwrap();
        let null = linalg::null_space("J_m", &jm).unwrap();
        for k in 0..20 {
            // every solution of (5.28): J_m^+ dchi_m + null(J_m) zeta (5.31); also
            // perturbations of the optimum, which probe its neighbourhood
            let zeta = rvec(&mut rng, null.ncols());
            let alt = if k % 2 == 0 {
                linalg::pinv("J_m", &jm).unwrap() * &dchi_m + &null * &zeta
            } else {
                &best + &null * zeta * 1e-3
            };
            assert!(
                max_abs(&DMatrix::from_column_slice(
                    m1,
                    1,
                    (&jm * &alt - &dchi_m).as_slice()
                )) < 1e-9
            );
            let c = velocity::velocity_cost(&js, &w, &alt, &dtheta_d, &dchi_s).unwrap();
            assert!(
                best_cost <= c + 1e-12,
                "seed {seed}: optimum {best_cost} > alternative {c}"
            );
        }
    }
}

#[test]
fn theorems_5_4_and_5_5_minimize_their_terms() {
    for seed in 0..CASES {
        let mut rng = ChaCha8Rng::seed_from_u64(200 + seed);
        let (n, m1, m2) = sizes(&mut rng);
        let jm = rmat(&mut rng, m1, n);
        let js = rmat(&mut rng, m2, n);
        let (w1, w2) = (rweight(&mut rng, n), rweight(&mut rng, m2));
        let (dchi_m, dtheta_d, dchi_s) =
            (rvec(&mut rng, m1), rvec(&mut rng, n), rvec(&mut rng, m2));
        let joint_only = VelocityWeights {
            w1: w1.clone(),
            w2: DMatrix::zeros(m2, m2),
        };
        let sec_only = VelocityWeights {
            w1: DMatrix::zeros(n, n),
            w2: w2.clone(),
        };
        let t54 = velocity::min_joint(&jm, &js, &w1)
            .unwrap()
            .apply(&dchi_m, &dtheta_d, &dchi_s)
            .unwrap();
        let t55 = velocity::min_secondary(&jm, &js, &w2)
            .unwrap()
            .apply(&dchi_m, &dtheta_d, &dchi_s)
            .unwrap();
        let c54 = velocity::velocity_cost(&js, &joint_only, &t54, &dtheta_d, &dchi_s).unwrap();
        let c55 = velocity::velocity_cost(&js, &sec_only, &t55, &dtheta_d, &dchi_s).unwrap();
        let null = linalg::null_space("J_m", &jm).unwrap();
        for _ in 0..20 {
            let zeta = rvec(&mut rng, null.ncols());
            let a54 = &t54 + &null * &zeta;
            let a55 = &t55 + &null * &zeta;
            let d54 = velocity::velocity_cost(&js, &joint_only, &a54, &dtheta_d, &dchi_s).unwrap();
            let d55 = velocity::velocity_cost(&js, &sec_only, &a55, &dtheta_d, &dchi_s).unwrap();
            assert!(c54 <= d54 + 1e-12, "seed {seed}: 5.4 {c54} > {d54}");
            assert!(c55 <= d55 + 1e-12, "seed {seed}: 5.5 {c55} > {d55}");
            // among the minimizers of the secondary term, Theorem 5.5's has minimum norm
            if (d55 - c55).abs() < 1e-12 {
                assert!(
                    t55.norm() <= a55.norm() + 1e-12,
                    "seed {seed}: 5.5 not min-norm"
                );
            }
        }
    }
}

#[test]
fn force_mappings_satisfy_5_45_and_are_optimal() {
    for seed in 0..CASES {
        let mut rng = ChaCha8Rng::seed_from_u64(300 + seed);
        let (n, m1, _) = sizes(&mut rng);
        // Theorem 5.9 needs J_s of full row rank: m2 <= n
        let m2 = rng.random_range(1..=n);
        let jm = rmat(&mut rng, m1, n);
        let js = rmat(&mut rng, m2, n);
        let w = ForceWeights {
            w3: rweight(&mut rng, n),
            w4: rweight(&mut rng, m2),
        };
        let (f_dm, tau_d, f_ds) = (rvec(&mut rng, m1), rvec(&mut rng, n), rvec(&mut rng, m2));
        let maps = [
            (
                force::torque_and_secondary(&jm, &js, &w.w3, &w.w4).unwrap(),
                w.clone(),
            ),
            (
                force::min_torque(&jm, &js, &w.w3).unwrap(),
                ForceWeights {
                    w3: w.w3.clone(),
                    w4: DMatrix::zeros(m2, m2),
                },
            ),
            (
                force::secondary_force(&jm, &js, &w.w4).unwrap(),
                ForceWeights {
                    w3: DMatrix::zeros(n, n),
                    w4: w.w4.clone(),
                },
            ),
        ];
        for (map, wk) in &maps {
            let tau = map.apply(&f_dm, &tau_d, &f_ds).unwrap();
            let c = force::force_cost(&jm, &js, wk, &tau, &f_dm, &tau_d, &f_ds).unwrap();
            assert!(
                c.residual < 1e-9,
                "seed {seed} {:?}: (5.45) residual {}",
                map.theorem,
                c.residual
            );
            for _ in 0..10 {
                let f_s = &c.f_s + rvec(&mut rng, m2) * 0.5;
                let alt = jm.transpose() * &f_dm + js.transpose() * &f_s;
                let d = force::force_cost(&jm, &js, wk, &alt, &f_dm, &tau_d, &f_ds).unwrap();
                assert!(
                    c.cost <= d.cost + 1e-12,
                    "seed {seed} {:?}: {} > {}",
                    map.theorem,
                    c.cost,
                    d.cost
                );
            }
        }
    }
}

/// A random n x m matrix with orthonormal columns.
fn rorthonormal(rng: &mut ChaCha8Rng, n: usize, m: usize) -> DMatrix<f64> {
    let q = rmat(rng, n, m).qr().q();
    q.columns(0, m).into_owned()
}

#[test]
fn theorem_5_13_attains_sigma_t_over_sigma_m_and_random_h_do_not_beat_it() {
    for seed in 0..CASES {
        let mut rng = ChaCha8Rng::seed_from_u64(400 + seed);
        let m = rng.random_range(1..5usize);
        let n = rng.random_range(m + 1..m + 5);
        let j = rmat(&mut rng, m, n);
        let iso = isotropic::isotropic_mapping(&j).unwrap();
        assert_eq!(iso.t, (n - m + 1).min(m));
        let rel = (iso.condition_number - iso.bound).abs() / iso.bound;
        assert!(
            rel < 1e-9,
            "seed {seed}: attained {} vs sigma_t/sigma_m {}",
            iso.condition_number,
            iso.bound
        );
        // H has orthonormal columns (Lemma 5.12)
        assert!(max_abs(&(iso.h.transpose() * &iso.h - DMatrix::identity(m, m))) < 1e-12);
        if n >= 2 * m - 1 {
            assert!(
                (iso.condition_number - 1.0).abs() < 1e-9,
                "seed {seed}: n >= 2m-1 gives 1"
            );
        }
        for _ in 0..30 {
            let h = rorthonormal(&mut rng, n, m);
            let s = isotropic::mapping_from_subspace(&j, &h).unwrap();
            let c = linalg::condition_number("S", &s).unwrap();
            assert!(
                c >= iso.bound * (1.0 - 1e-9),
                "seed {seed}: random H gives {c} < {}",
                iso.bound
            );
            // Lemma 5.12: a non-orthonormal H = Q R gives the same S as Q
            let r = DMatrix::identity(m, m) + 0.3 * rmat(&mut rng, m, m).upper_triangle();
            if r.determinant().abs() > 1e-3 {
                let s2 = isotropic::mapping_from_subspace(&j, &(&h * r)).unwrap();
                assert!(max_abs(&(s2 - &s)) < 1e-8 * (1.0 + max_abs(&s)));
            }
        }
    }
}

#[test]
fn position_failure_keeps_the_columns_5_21_and_serial_torque_failure_is_unstable() {
    for seed in 0..CASES {
        let mut rng = ChaCha8Rng::seed_from_u64(500 + seed);
        let n = rng.random_range(3..8usize);
        let m = rng.random_range(2..=n.min(6));
        let jt = rmat(&mut rng, m, n);
        let model = ConstrainedModel::serial(jt.clone(), 1).unwrap();
        let k = rng.random_range(0..n);
        let locked = model.with_failures(&[Failure::position(k)]).unwrap();
        let dk = locked.differential_kinematics().unwrap();
        let cols: Vec<usize> = (0..n).filter(|&i| i != k).collect();
        assert_eq!(dk.active_joints, cols);
        let expect = DMatrix::from_fn(m, n - 1, |r, c| jt[(r, cols[c])]);
        assert!(max_abs(&(&dk.manipulability_jacobian - expect)) < 1e-14);
        assert!(!dk.singularity.unstable);
        // Sec. 5.1.2: serial manipulators cannot resist a torque failure
        let dk = model
            .with_failures(&[Failure::torque(k)])
            .unwrap()
            .differential_kinematics()
            .unwrap();
        assert!(dk.singularity.unstable, "seed {seed}");
        assert_eq!(dk.singularity.free_motion_dim, 1);
        // a locked joint stays locked whatever else fails, in any order
        let a = model
            .with_failures(&[Failure::position(k), Failure::torque(k)])
            .unwrap();
        let b = model
            .with_failures(&[Failure::torque(k), Failure::position(k)])
            .unwrap();
        assert_eq!(a, b);
        assert_eq!(a.kinds()[k], JointKind::Locked);
    }
}

#[test]
fn constrained_model_5_15_matches_elimination_of_the_passive_joints() {
    // a random constrained system whose passive joints are determined by the active ones
    // (J_Cp square invertible): J = J_Ta - J_Tp J_Cp^-1 J_Ca exactly
    for seed in 0..CASES {
        let mut rng = ChaCha8Rng::seed_from_u64(600 + seed);
        let na = rng.random_range(1..5usize);
        let np = rng.random_range(1..5usize);
        let m = rng.random_range(1..5usize);
        let jt = rmat(&mut rng, m, na + np);
        let jc = rmat(&mut rng, np, na + np);
        let mut kinds = vec![JointKind::Active; na];
        kinds.extend(vec![JointKind::Passive; np]);
        let dk = ConstrainedModel::new(jt.clone(), jc.clone(), kinds, 1)
            .unwrap()
            .differential_kinematics()
            .unwrap();
        let jcp = jc.columns(na, np).into_owned();
        let Some(inv) = jcp.clone().try_inverse() else {
            continue;
        };
        if linalg::condition_number("J_Cp", &jcp).unwrap() > 1e6 {
            continue;
        }
        let expect = jt.columns(0, na) - jt.columns(na, np) * inv * jc.columns(0, na);
        let err = max_abs(&(&dk.manipulability_jacobian - expect));
        assert!(err < 1e-8, "seed {seed}: {err:e}");
        assert_eq!(dk.singularity.free_motion_dim, 0);
        assert_eq!(dk.singularity.internal_force_dim, 0);
        assert_eq!(dk.compatibility.nrows(), 0);
    }
}
