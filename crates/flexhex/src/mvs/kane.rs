//! Kane dynamics of the 6-MVS, Yang 2016 eqs. (29)-(61), and the inverse dynamics.
//!
//! The partial velocities of Sec. 3.2 are the columns of the body Jacobians of
//! [`super::kinematics`]: platform centroid `J_c = [E_3, -[R rho_c]x E]` and angular
//! velocity `[0, E]` (eqs. 31-32), rod centroid `(d3 J_d + J_p) / 2` (eq. 33), rod angular
//! velocity `[u]x J_u / s^2` (eq. 34), actuator `d3 J_d` (eq. 35); the rod's partial angular
//! velocity relative to the platform is their difference (eq. 36).
//!
//! Kane's equations (59)-(60) with gravity dropped (Sec. 3.4) read
//!
//! ```text
//! sum_bodies [ v_qj . m a + w_qj . (I eps + w x I w) ] + f_el,j = (J_dq^T F_d)_j
//! ```
//!
//! with `f_el` the elastic generalized force of the membranes (eq. 53, `k_e (d_i - d_0)`) and
//! flexures (eqs. 47-52). Collecting the `q''` terms gives eq. (61):
//!
//! * `M(q) = sum m J_v^T J_v + J_w^T I J_w` (13 bodies; the rod's axial inertia drops out since
//!   `omega_si . s3 = 0`),
//! * `C(q, q') = sum m J_v^T J_v' + J_w^T I J_w' + J_w^T [w]x I J_w` (the last term for the
//!   platform only; it vanishes for the axisymmetric, non-spinning rods): this factorization
//!   makes `M' - 2 C` skew-symmetric (eq. 76-77),
//! * `K(q)`: the secant stiffness `K = K_gn + (f_el - K_gn q) q^T / |q|^2` with
//!   `K_gn = sum_g k_g grad(g)^T grad(g)` over the 36 elastic coordinates
//!   `g in {d_i - d_0, Q^si, Q^pi}`; `K(q) q = f_el(q)` exactly, and `K(0) = K_gn(0)` is the
//!   tangent (linear) stiffness at home.
//!
//! [`generalized_forces`] evaluates eq. (60) body by body from the accelerations of eqs. (5),
//! (7), (14), (19), (27), (28), independently of the assembled `M, C, K`; the two agree (tested).

use super::joints::LegJoints;
use super::kinematics::{Kinematics, LegKinematics, Mechanism, PlatformKinematics};
use super::{MvsError, check_finite};
use crate::spatial::skew;
use crate::{Matrix6, Vector6};
use nalgebra::{Matrix3, Matrix3x6, Vector3};

/// The terms of eq. (61) at `(q, q')`: `M q'' + C q' + K q = J_dq^T F_d`.
#[derive(Debug, Clone, PartialEq)]
pub struct Eq61 {
    /// `M(q)` (6x6, symmetric positive definite; kg, kg m, kg m^2 blocks).
    pub m: Matrix6,
    /// `C(q, q')` (6x6): Coriolis and centrifugal matrix, `M' - 2 C` skew.
    pub c: Matrix6,
    /// `K(q)` (6x6): secant stiffness, `K q = f_el(q)` (module doc).
    pub k: Matrix6,
    /// `f_el(q) = K(q) q`: elastic generalized force (N, N m).
    pub elastic: Vector6,
    /// `J_dq` (6x6), eq. (26): `J_dq^T F_d` is the generalized actuator force.
    pub j_dq: Matrix6,
}

/// Mass matrix and bias `h = C q' + f_el` (the fast path used by the simulators).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct MassBias {
    /// `M(q)`.
    pub m: Matrix6,
    /// `C(q, q') q' + K(q) q` (N, N m): the `H(q, q')` of eq. (62).
    pub h: Vector6,
    /// `J_dq`, eq. (26).
    pub j_dq: Matrix6,
}

/// Result of the inverse dynamics.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct InverseDynamics {
    /// `F_d`: actuator forces along `d3_i` (N), legs 1..6.
    pub force: Vector6,
    /// `F_q = J_dq^T F_d = M q'' + C q' + K q` (N, N m), eq. (62).
    pub generalized: Vector6,
}

fn rod_centroid_jacobian(leg: &LegKinematics, d3: &Vector3<f64>) -> Matrix3x6<f64> {
    (d3 * leg.j_d + leg.j_p) * 0.5
}

fn add_lower_right(m: &mut Matrix6, blk: &Matrix3<f64>) {
    let mut v = m.fixed_view_mut::<3, 3>(3, 3);
    v += blk;
}

/// Platform centroid offset in {B} and inertia `^B I_c = R ^P I_c R^T`.
fn platform_terms(mech: &Mechanism, plat: &PlatformKinematics) -> (Vector3<f64>, Matrix3<f64>) {
    let rho_b = plat.r_bp * mech.rho_c;
    let i_b = plat.r_bp * mech.inertia_p * plat.r_bp.transpose();
    (rho_b, i_b)
}

/// The mass matrix `M(q)` and the elastic force from precomputed kinematics and joints.
fn mass_from(mech: &Mechanism, kin: &Kinematics) -> Matrix6 {
    let p = &mech.params;
    let plat = &kin.platform;
    let (rho_b, i_b) = platform_terms(mech, plat);
    let j_c = plat.point_jacobian(&rho_b);
    let mut m = j_c.tr_mul(&j_c) * p.platform_mass;
    add_lower_right(&mut m, &(plat.e.transpose() * i_b * plat.e));
    let it_s2 = p.rod_inertia_transverse / (p.rod_length.powi(4));
    for (i, leg) in kin.legs.iter().enumerate() {
        let d3 = mech.d3(i);
        let j_cs = rod_centroid_jacobian(leg, &d3);
        let j_ws = skew(&leg.u) * leg.j_u; // times 1/s^2
        m += j_cs.tr_mul(&j_cs) * p.rod_mass
            + j_ws.tr_mul(&j_ws) * it_s2
            + leg.j_d.tr_mul(&leg.j_d) * p.actuator_mass;
    }
    m
}

/// Elastic generalized force `f_el = sum k_e (d_i - d_0) J_di^T + k_theta (grad Q)^T Q`.
fn elastic_from(mech: &Mechanism, kin: &Kinematics, joints: &[LegJoints; 6]) -> Vector6 {
    let p = &mech.params;
    let mut f = Vector6::zeros();
    for (leg, j) in kin.legs.iter().zip(joints.iter()) {
        f += leg.j_d.transpose() * (p.membrane_stiffness * (leg.d - mech.d0))
            + j.lower_grad.tr_mul(&j.lower) * p.flexure_stiffness
            + j.upper_grad.tr_mul(&j.upper) * p.flexure_stiffness;
    }
    f
}

fn joints_of(mech: &Mechanism, kin: &Kinematics) -> Result<[LegJoints; 6], MvsError> {
    let j0 = LegJoints::new(mech, 0, &kin.platform, &kin.legs[0])?;
    let mut out = [j0; 6];
    for (i, j) in out.iter_mut().enumerate().skip(1) {
        *j = LegJoints::new(mech, i, &kin.platform, &kin.legs[i])?;
    }
    Ok(out)
}

/// `C(q, q') q'` computed from the velocity-product accelerations (no `J'` matrices).
fn coriolis_vector(mech: &Mechanism, kin: &Kinematics) -> Vector6 {
    let p = &mech.params;
    let plat = &kin.platform;
    let (rho_b, i_b) = platform_terms(mech, plat);
    let j_c = plat.point_jacobian(&rho_b);
    let mut h = j_c.tr_mul(&plat.point_bias(&rho_b)) * p.platform_mass;
    let torque = i_b * plat.alpha_bias + plat.omega.cross(&(i_b * plat.omega));
    let tq = plat.e.transpose() * torque;
    h[3] += tq.x;
    h[4] += tq.y;
    h[5] += tq.z;
    let it_s2 = p.rod_inertia_transverse / (p.rod_length.powi(4));
    for (i, leg) in kin.legs.iter().enumerate() {
        let d3 = mech.d3(i);
        let j_cs = rod_centroid_jacobian(leg, &d3);
        let a_cs = (d3 * leg.d_ddot_bias + leg.a_p_bias) * 0.5;
        let j_ws = skew(&leg.u) * leg.j_u;
        let eps = leg.u.cross(&leg.u_ddot_bias);
        h += j_cs.tr_mul(&a_cs) * p.rod_mass
            + j_ws.tr_mul(&eps) * it_s2
            + leg.j_d.transpose() * (p.actuator_mass * leg.d_ddot_bias);
    }
    h
}

/// `M(q)` alone.
///
/// # Errors
/// As [`Kinematics::new`].
pub fn mass_matrix(mech: &Mechanism, q: &Vector6) -> Result<Matrix6, MvsError> {
    let kin = Kinematics::new(mech, q, &Vector6::zeros())?;
    Ok(mass_from(mech, &kin))
}

/// `f_el(q) = K(q) q`: the elastic generalized force (N, N m), the gradient of the stored
/// energy of [`super::energy::potential_energy`].
///
/// # Errors
/// As [`Kinematics::new`] and [`LegJoints::new`].
pub fn elastic_force(mech: &Mechanism, q: &Vector6) -> Result<Vector6, MvsError> {
    let kin = Kinematics::new(mech, q, &Vector6::zeros())?;
    let joints = joints_of(mech, &kin)?;
    Ok(elastic_from(mech, &kin, &joints))
}

/// `M(q)`, `h = C(q, q') q' + K(q) q` and `J_dq` in one pass (what forward dynamics needs).
///
/// # Errors
/// As [`Kinematics::new`] and [`LegJoints::new`].
pub fn mass_and_bias(mech: &Mechanism, q: &Vector6, qd: &Vector6) -> Result<MassBias, MvsError> {
    let kin = Kinematics::new(mech, q, qd)?;
    let joints = joints_of(mech, &kin)?;
    Ok(MassBias {
        m: mass_from(mech, &kin),
        h: coriolis_vector(mech, &kin) + elastic_from(mech, &kin, &joints),
        j_dq: kin.j_dq(),
    })
}

/// The full eq. (61) terms `M, C, K` (and `f_el`, `J_dq`) at `(q, q')`.
///
/// # Errors
/// As [`Kinematics::new`] and [`LegJoints::new`].
pub fn eq61(mech: &Mechanism, q: &Vector6, qd: &Vector6) -> Result<Eq61, MvsError> {
    let p = &mech.params;
    let kin = Kinematics::new(mech, q, qd)?;
    let joints = joints_of(mech, &kin)?;
    let m = mass_from(mech, &kin);
    let elastic = elastic_from(mech, &kin, &joints);
    // C(q, q').
    let plat = &kin.platform;
    let (rho_b, i_b) = platform_terms(mech, plat);
    let j_c = plat.point_jacobian(&rho_b);
    let j_c_dot = plat.point_jacobian_dot(&rho_b);
    let mut c = j_c.tr_mul(&j_c_dot) * p.platform_mass;
    let e_t = plat.e.transpose();
    add_lower_right(
        &mut c,
        &(e_t * i_b * plat.e_dot + e_t * skew(&plat.omega) * i_b * plat.e),
    );
    let s2 = p.rod_length * p.rod_length;
    let it = p.rod_inertia_transverse;
    let mut k_gn = Matrix6::zeros();
    for (i, (leg, j)) in kin.legs.iter().zip(joints.iter()).enumerate() {
        let d3 = mech.d3(i);
        let (j_p_dot, j_d_dot, j_u_dot) = leg.jacobian_dots(plat, &d3);
        let j_cs = rod_centroid_jacobian(leg, &d3);
        let j_cs_dot = (d3 * j_d_dot + j_p_dot) * 0.5;
        let j_ws = skew(&leg.u) * leg.j_u / s2;
        let j_ws_dot = (skew(&leg.u_dot) * leg.j_u + skew(&leg.u) * j_u_dot) / s2;
        c += j_cs.tr_mul(&j_cs_dot) * p.rod_mass
            + j_ws.tr_mul(&j_ws_dot) * it
            + leg.j_d.tr_mul(&j_d_dot) * p.actuator_mass;
        k_gn += leg.j_d.tr_mul(&leg.j_d) * p.membrane_stiffness
            + (j.lower_grad.tr_mul(&j.lower_grad) + j.upper_grad.tr_mul(&j.upper_grad))
                * p.flexure_stiffness;
    }
    let qn2 = q.norm_squared();
    let k = if qn2 > 1e-300 {
        k_gn + (elastic - k_gn * q) * (q.transpose() / qn2)
    } else {
        k_gn
    };
    Ok(Eq61 {
        m,
        c,
        k,
        elastic,
        j_dq: kin.j_dq(),
    })
}

/// Eq. (60) evaluated body by body: `sum [v_qj . m a + w_qj . (I eps + w x I w)] + f_el`,
/// with the body accelerations of eqs. (5), (7), (14), (19), (27), (28) for `q''`. This is
/// the generalized actuator force `J_dq^T F_d` that produces `q''` at `(q, q')`.
///
/// # Errors
/// As [`Kinematics::new`] and [`LegJoints::new`]; [`MvsError::NonFinite`] for `q''`.
pub fn generalized_forces(
    mech: &Mechanism,
    q: &Vector6,
    qd: &Vector6,
    qdd: &Vector6,
) -> Result<Vector6, MvsError> {
    check_finite("q_ddot", qdd)?;
    let p = &mech.params;
    let kin = Kinematics::new(mech, q, qd)?;
    let joints = joints_of(mech, &kin)?;
    let plat = &kin.platform;
    let (rho_b, i_b) = platform_terms(mech, plat);
    // Platform, eq. (54): a_c of eq. (7), angular acceleration E q_a'' + E' q_a'.
    let j_c = plat.point_jacobian(&rho_b);
    let a_c = j_c * qdd + plat.point_bias(&rho_b);
    let eps = plat.e * Vector3::new(qdd[3], qdd[4], qdd[5]) + plat.alpha_bias;
    let torque = i_b * eps + plat.omega.cross(&(i_b * plat.omega));
    let mut f = j_c.tr_mul(&a_c) * p.platform_mass + plat.angular_jacobian().tr_mul(&torque);
    for (i, leg) in kin.legs.iter().enumerate() {
        let d3 = mech.d3(i);
        let acc = leg.accelerations(&d3, p.rod_length, qdd);
        // Rod, eq. (55), with the full rod inertia tensor in {B}.
        let i_s = Matrix3::identity() * p.rod_inertia_transverse
            + leg.s3 * leg.s3.transpose() * (p.rod_inertia_axial - p.rod_inertia_transverse);
        let j_cs = rod_centroid_jacobian(leg, &d3);
        let j_ws = leg.omega_s_jacobian(p.rod_length);
        let rod_torque = i_s * acc.eps_s + leg.omega_s.cross(&(i_s * leg.omega_s));
        f += j_cs.tr_mul(&acc.a_rod) * p.rod_mass + j_ws.tr_mul(&rod_torque);
        // Actuator, eq. (56) with m_di: v_di,qj = J_d[j] d3.
        f += (d3 * leg.j_d).tr_mul(&acc.a_actuator) * p.actuator_mass;
    }
    Ok(f + elastic_from(mech, &kin, &joints))
}

/// Inverse dynamics: the actuator forces `F_d = J_dq^-T (M q'' + C q' + K q)` (N) that
/// produce `q''` at `(q, q')`, eqs. (60)-(62).
///
/// # Errors
/// As [`mass_and_bias`]; [`MvsError::Singular`] if `J_dq` is singular.
pub fn inverse_dynamics(
    mech: &Mechanism,
    q: &Vector6,
    qd: &Vector6,
    qdd: &Vector6,
) -> Result<InverseDynamics, MvsError> {
    check_finite("q_ddot", qdd)?;
    let mb = mass_and_bias(mech, q, qd)?;
    let generalized = mb.m * qdd + mb.h;
    let force = solve_transpose(&mb.j_dq, &generalized)?;
    Ok(InverseDynamics { force, generalized })
}

/// Solve `J^T x = b` (LU with partial pivoting).
///
/// # Errors
/// [`MvsError::Singular`] naming `J_dq`.
pub(crate) fn solve_transpose(j: &Matrix6, b: &Vector6) -> Result<Vector6, MvsError> {
    j.transpose()
        .lu()
        .solve(b)
        .ok_or(MvsError::Singular { what: "J_dq" })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::mvs::params::MvsParams;

    fn mech() -> Mechanism {
        Mechanism::new(&MvsParams::yang2016()).unwrap()
    }

    fn state() -> (Vector6, Vector6, Vector6) {
        (
            Vector6::new(1e-3, -2e-3, 1.5e-3, 0.01, -0.02, 0.015),
            Vector6::new(0.01, 0.02, -0.03, 0.2, -0.1, 0.3),
            Vector6::new(0.5, -0.3, 0.2, 2.0, 1.0, -1.5),
        )
    }

    #[test]
    fn assembled_eq61_equals_body_by_body_kane() {
        let m = mech();
        let (q, qd, qdd) = state();
        let t = eq61(&m, &q, &qd).unwrap();
        let lhs = t.m * qdd + t.c * qd + t.k * q;
        let kane = generalized_forces(&m, &q, &qd, &qdd).unwrap();
        assert!((lhs - kane).norm() < 1e-10 * kane.norm(), "{lhs} {kane}");
        let mb = mass_and_bias(&m, &q, &qd).unwrap();
        assert!((mb.h - (t.c * qd + t.elastic)).norm() < 1e-12 * mb.h.norm());
        assert!((t.k * q - t.elastic).norm() < 1e-12 * t.elastic.norm());
    }

    #[test]
    fn m_dot_minus_2c_is_skew() {
        let m = mech();
        let (q, qd, _) = state();
        let h = 1e-6;
        let mp = mass_matrix(&m, &(q + qd * h)).unwrap();
        let mm = mass_matrix(&m, &(q - qd * h)).unwrap();
        let m_dot = (mp - mm) / (2.0 * h);
        let c = eq61(&m, &q, &qd).unwrap().c;
        let s = m_dot - c * 2.0;
        assert!(
            (s + s.transpose()).norm() < 1e-7 * m_dot.norm().max(1e-3),
            "{s}"
        );
    }

    #[test]
    fn inverse_dynamics_round_trip() {
        let m = mech();
        let (q, qd, qdd) = state();
        let inv = inverse_dynamics(&m, &q, &qd, &qdd).unwrap();
        let t = eq61(&m, &q, &qd).unwrap();
        let back =
            t.m.cholesky()
                .unwrap()
                .solve(&(t.j_dq.transpose() * inv.force - t.c * qd - t.elastic));
        assert!((back - qdd).norm() < 1e-9);
    }
}
