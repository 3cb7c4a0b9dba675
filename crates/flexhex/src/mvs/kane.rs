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
use super::kinematics::{
    Kinematics, LegKinematics, Mechanism, PlatformKinematics, rotation_and_rate_matrix,
};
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

#[cfg(test)]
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

/// Reference (slow) mass matrix from the body Jacobians of [`Kinematics`].
#[cfg(test)]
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

/// Reference (slow) `C(q, q') q'` from the velocity-product accelerations.
#[cfg(test)]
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
/// As [`mass_and_bias`].
pub fn mass_matrix(mech: &Mechanism, q: &Vector6) -> Result<Matrix6, MvsError> {
    Ok(assemble::<MASS_BIAS>(mech, q, &Vector6::zeros())?.mass())
}

/// `f_el(q) = K(q) q`: the elastic generalized force (N, N m), the gradient of the stored
/// energy of [`super::energy::potential_energy`].
///
/// # Errors
/// As [`mass_and_bias`].
pub fn elastic_force(mech: &Mechanism, q: &Vector6) -> Result<Vector6, MvsError> {
    Ok(assemble::<MASS_BIAS>(mech, q, &Vector6::zeros())?.elastic())
}

/// `M(q)`, `h = C(q, q') q' + K(q) q` and `J_dq` in one pass (what forward dynamics needs).
/// Fixed-size, allocation-free.
///
/// # Errors
/// [`MvsError::NonFinite`] for NaN/infinite input, [`MvsError::Unreachable`] /
/// [`MvsError::SingularLeg`] (eqs. 12, 24) and [`MvsError::JointSingular`] (eqs. 41, 45).
#[inline]
pub fn mass_and_bias(mech: &Mechanism, q: &Vector6, qd: &Vector6) -> Result<MassBias, MvsError> {
    let a = assemble::<MASS_BIAS>(mech, q, qd)?;
    Ok(MassBias {
        m: a.mass(),
        h: a.coriolis() + a.elastic(),
        j_dq: a.j_dq,
    })
}

/// The full eq. (61) terms `M, C, K` (and `f_el`, `J_dq`) at `(q, q')`. Fixed-size,
/// allocation-free.
///
/// # Errors
/// As [`mass_and_bias`].
pub fn eq61(mech: &Mechanism, q: &Vector6, qd: &Vector6) -> Result<Eq61, MvsError> {
    let a = assemble_full(mech, q, qd)?;
    let elastic = a.elastic();
    let k_gn = congruence(&a.k_v, &a.e);
    let qn2 = q.norm_squared();
    let k = if qn2 > 1e-300 {
        k_gn + (elastic - k_gn * q) * (q.transpose() / qn2)
    } else {
        k_gn
    };
    Ok(Eq61 {
        m: a.mass(),
        c: a.c_matrix(),
        k,
        elastic,
        j_dq: a.j_dq,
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

// ---------------------------------------------------------------------------------------
// Fast assembly. The bodies' Jacobians are taken with respect to the generalized speeds
// v = [t'; omega] = T q' with T = diag(E_3, E), where every leg Jacobian factors through
// J_p = [E_3, -[p]x] (the partial velocities of P_i, eq. 3): J_d = a^T J_p with
// a = u / (u . d3), rod centroid (E_3 + d3 a^T) J_p / 2, rod angular velocity
// [u]x (E_3 - d3 a^T) J_p / s^2. So a leg's contribution to M_v is J_p^T N J_p with a 3x3 N,
// its velocity-product force J_p^T n, its elastic force J_p^T n_el + [0; mu]. Then
// M = T^T M_v T, C = T^T (C_v T + M_v T'), h = T^T (h_v + M_v T' q'), f_el = T^T f_v.
// ---------------------------------------------------------------------------------------

/// The angle with sine `sn` and cosine `cs` (`atan2(sn, cs)`), by the `asin` series when
/// `cs > 0` and `|sn| < 1e-2` (truncation below 1e-21 relative): the flexure angles of
/// micro-vibrations are tiny, and this avoids the cost of `atan2` in the hot path.
#[inline]
fn angle_from(sn: f64, cs: f64) -> f64 {
    if cs > 0.0 && sn.abs() < 1e-2 {
        let x2 = sn * sn;
        sn * (1.0
            + x2 * (1.0 / 6.0 + x2 * (3.0 / 40.0 + x2 * (5.0 / 112.0 + x2 * (35.0 / 1152.0)))))
    } else {
        sn.atan2(cs)
    }
}

/// `FULL = false`: `M`, `h`, `J_dq` only (the forward-dynamics path); `true`: also the
/// matrices `C` and `K_gn`. A const parameter so that the mass-and-bias path is compiled
/// without the full-only work and without moving the unused 6x6 blocks around.
const MASS_BIAS: bool = false;
const FULL: bool = true;

struct Assembly {
    m_v: Matrix6,
    h_v: Vector6,
    f_v: Vector6,
    c_v: Matrix6,
    k_v: Matrix6,
    e: Matrix3<f64>,
    e_dot: Matrix3<f64>,
    alpha_bias: Vector3<f64>,
    j_dq: Matrix6,
}

#[inline]
fn add_block(m: &mut Matrix6, r: usize, c: usize, b: &Matrix3<f64>) {
    let mut v = m.fixed_view_mut::<3, 3>(r, c);
    v += b;
}

/// `[v; p x v]`: `J_p^T v` for `J_p = [E_3, -[p]x]`.
#[inline]
fn jp_t(p: &Vector3<f64>, v: &Vector3<f64>) -> Vector6 {
    let w = p.cross(v);
    Vector6::new(v.x, v.y, v.z, w.x, w.y, w.z)
}

/// Add `J_p^T N J_p` to `m`.
#[inline]
fn add_jp_t_n_jp(m: &mut Matrix6, p: &Vector3<f64>, n: &Matrix3<f64>) {
    let n_spt = n_skew_t(p, n);
    add_block(m, 0, 0, n);
    add_block(m, 0, 3, &n_spt);
    add_block(m, 3, 0, &n_spt.transpose());
    add_block(m, 3, 3, &skew_mul(p, &n_spt));
}

/// `N [p]^T`, row `i` = `(p x n_i)^T` with `n_i` row `i` of `N` (cross products instead of a
/// product with the zeros of `[p]x`).
#[inline]
fn n_skew_t(p: &Vector3<f64>, n: &Matrix3<f64>) -> Matrix3<f64> {
    let mut out = Matrix3::zeros();
    for i in 0..3 {
        let ni = Vector3::new(n[(i, 0)], n[(i, 1)], n[(i, 2)]);
        let c = p.cross(&ni);
        out[(i, 0)] = c.x;
        out[(i, 1)] = c.y;
        out[(i, 2)] = c.z;
    }
    out
}

/// `[p]x X`, column `j` = `p x x_j`.
#[inline]
fn skew_mul(p: &Vector3<f64>, x: &Matrix3<f64>) -> Matrix3<f64> {
    let mut out = Matrix3::zeros();
    for j in 0..3 {
        let c = p.cross(&Vector3::new(x[(0, j)], x[(1, j)], x[(2, j)]));
        out[(0, j)] = c.x;
        out[(1, j)] = c.y;
        out[(2, j)] = c.z;
    }
    out
}

/// The full assembly, kept out of line (inlining it into [`eq61`] was slower).
#[inline(never)]
fn assemble_full(mech: &Mechanism, q: &Vector6, qd: &Vector6) -> Result<Assembly, MvsError> {
    assemble::<FULL>(mech, q, qd)
}

#[inline(always)]
fn assemble<const WANT_FULL: bool>(
    mech: &Mechanism,
    q: &Vector6,
    qd: &Vector6,
) -> Result<Assembly, MvsError> {
    check_finite("q", q)?;
    check_finite("q_dot", qd)?;
    let pr = &mech.params;
    let s = pr.rod_length;
    let s2 = s * s;
    let inv_s = 1.0 / s;
    let inv_s2 = inv_s * inv_s;
    let (ms, md, it) = (pr.rod_mass, pr.actuator_mass, pr.rod_inertia_transverse);
    let (ke, kt) = (pr.membrane_stiffness, pr.flexure_stiffness);
    let (r, e) = rotation_and_rate_matrix(q[3], q[4], q[5]);
    let rates = Vector3::new(qd[3], qd[4], qd[5]);
    let w = e * rates;
    let (col_g, col_b) = (e.column(0).into_owned(), e.column(1).into_owned());
    let w_b = Vector3::z() * qd[5];
    let w_g = w_b + col_b * qd[4];
    let e_dot = Matrix3::from_columns(&[w_g.cross(&col_g), w_b.cross(&col_b), Vector3::zeros()]);
    let alpha_bias = e_dot * rates;
    let t = Vector3::new(q[0], q[1], mech.height + q[2]);
    let t_dot = Vector3::new(qd[0], qd[1], qd[2]);
    let full = WANT_FULL;

    // Platform.
    let rho = r * mech.rho_c;
    let i_b = r * mech.inertia_p * r.transpose();
    let mp = pr.platform_mass;
    let mut m_v = Matrix6::zeros();
    add_jp_t_n_jp(&mut m_v, &rho, &(Matrix3::identity() * mp));
    add_block(&mut m_v, 3, 3, &i_b);
    let wr = w.cross(&rho);
    let mut h_v = jp_t(&rho, &(w.cross(&wr) * mp));
    let gyro = w.cross(&(i_b * w));
    h_v[3] += gyro.x;
    h_v[4] += gyro.y;
    h_v[5] += gyro.z;
    let mut c_v = Matrix6::zeros();
    let mut k_v = Matrix6::zeros();
    if full {
        let swr = skew(&wr) * (-mp);
        add_block(&mut c_v, 0, 3, &swr);
        add_block(&mut c_v, 3, 3, &(skew(&rho) * swr + skew(&w) * i_b));
    }
    let mut f_v = Vector6::zeros();
    let mut j_dq = Matrix6::zeros();
    let eye = Matrix3::identity();

    for i in 0..6 {
        let r_d = &mech.r_d[i];
        let d3 = r_d.column(2).into_owned();
        let p = r * mech.platform_p[i];
        let l = t + p - mech.base_b[i];
        let ad = d3.dot(&l);
        let disc = ad * ad - l.norm_squared() + s2;
        if disc.is_nan() || disc < 0.0 {
            return Err(MvsError::Unreachable {
                leg: i + 1,
                discriminant: disc,
            });
        }
        let d = ad - disc.sqrt();
        let u = l - d3 * d;
        let den = u.dot(&d3);
        if den.abs() < 1e-6 * s {
            return Err(MvsError::SingularLeg {
                leg: i + 1,
                cosine: den / s,
            });
        }
        let inv_den = 1.0 / den;
        let a = u * inv_den;
        let v_p = t_dot + w.cross(&p);
        let d_dot = a.dot(&v_p);
        let u_dot = v_p - d3 * d_dot;
        // Velocity-product accelerations in v-coordinates (v' = 0).
        let a_p_b = w.cross(&w.cross(&p));
        let dd_b = (u_dot.norm_squared() + u.dot(&a_p_b)) * inv_den;
        let u_b = a_p_b - d3 * dd_b;
        let a_cs_b = (d3 * dd_b + a_p_b) * 0.5;
        // Mass: N = ms A_cs^T A_cs + (It/s^2) A_u^T A_u + md a a^T.
        let it_s2 = it * inv_s2;
        let c_i = ms * 0.25 + it_s2;
        let c_x = ms * 0.25 - it_s2;
        let da = d3 * a.transpose();
        let aa = a * a.transpose();
        let n = eye * c_i + (da + da.transpose()) * c_x + aa * (c_i + md);
        add_jp_t_n_jp(&mut m_v, &p, &n);
        // Velocity products: n_h = ms A_cs^T a_cs + (It/s^2) A_u^T u_b + md dd_b a.
        let n_h = (a_cs_b + a * d3.dot(&a_cs_b)) * (0.5 * ms)
            + (u_b - a * d3.dot(&u_b)) * it_s2
            + a * (md * dd_b);
        h_v += jp_t(&p, &n_h);
        // J_dq row in q-coordinates: [a^T, (p x a)^T E].
        let pa = p.cross(&a);
        let pa_e = e.transpose() * pa;
        j_dq.set_row(
            i,
            &nalgebra::RowVector6::new(a.x, a.y, a.z, pa_e.x, pa_e.y, pa_e.z),
        );

        // Lower flexure (eqs. 38-41).
        let aa_d = r_d.transpose() * u;
        let n23 = aa_d.y * aa_d.y + aa_d.z * aa_d.z;
        let c2s = n23.sqrt();
        if c2s < 1e-9 * s {
            return Err(MvsError::JointSingular {
                leg: i + 1,
                joint: "lower",
                angle: aa_d.x.signum() * std::f64::consts::FRAC_PI_2,
            });
        }
        let inv_c2s = 1.0 / c2s;
        let inv_n23 = inv_c2s * inv_c2s;
        let (sl1, cl1) = (-aa_d.y * inv_c2s, aa_d.z * inv_c2s);
        let (sl2, cl2) = (aa_d.x * inv_s, c2s * inv_s);
        let ql1 = angle_from(sl1, cl1);
        let ql2 = angle_from(sl2, cl2);
        // Rx(Q1) Ry(Q2).
        let rxy = Matrix3::new(
            cl2,
            0.0,
            sl2,
            sl1 * sl2,
            cl1,
            -sl1 * cl2,
            -cl1 * sl2,
            sl1,
            cl1 * cl2,
        );
        let r_rod = r_d * rxy;
        // Upper flexure (eqs. 42-45): B = R_rod^T R R_d.
        let bm = r_rod.transpose() * (r * r_d);
        let c2u = (bm[(0, 0)] * bm[(0, 0)] + bm[(0, 1)] * bm[(0, 1)]).sqrt();
        if c2u < 1e-9 {
            return Err(MvsError::JointSingular {
                leg: i + 1,
                joint: "upper",
                angle: bm[(0, 2)].signum() * std::f64::consts::FRAC_PI_2,
            });
        }
        // For a rotation B23^2 + B33^2 = B11^2 + B12^2 = cos^2 Q2.
        let inv_c2u = 1.0 / c2u;
        let (su1, cu1) = (-bm[(1, 2)] * inv_c2u, bm[(2, 2)] * inv_c2u);
        let (su2, cu2) = (bm[(0, 2)], c2u);
        let (su3, cu3) = (-bm[(0, 1)] * inv_c2u, bm[(0, 0)] * inv_c2u);
        let qu1 = angle_from(su1, cu1);
        let qu2 = angle_from(su2, cu2);
        let qu3 = angle_from(su3, cu3);
        let g_inv = Matrix3::new(
            1.0,
            su1 * su2 * inv_c2u,
            -cu1 * su2 * inv_c2u,
            0.0,
            cu1,
            su1,
            0.0,
            -su1 * inv_c2u,
            cu1 * inv_c2u,
        );
        let qu = Vector3::new(qu1, qu2, qu3);
        // Upper elastic moment in {B}: mu = W^T k_theta Q^p with W = G^-1 R_rod^T.
        let mu = r_rod * (g_inv.transpose() * (qu * kt));
        // H = R_d [x, Rx(Q1) y] = [d1, cl1 d2 + sl1 d3].
        let h1 = r_d.column(0).into_owned();
        let h2 = r_d.column(1) * cl1 + d3 * sl1;
        let nu1 = kt * ql1 - h1.dot(&mu);
        let nu2 = kt * ql2 - h2.dot(&mu);
        // dQ/dA^T nu, then R_d, then A_u^T.
        let dq_t_nu = Vector3::new(
            nu2 * inv_c2s,
            -aa_d.z * inv_n23 * nu1,
            aa_d.y * inv_n23 * nu1,
        );
        let x_el = r_d * dq_t_nu;
        let n_el = a * (ke * (d - mech.d0)) + x_el - a * d3.dot(&x_el);
        f_v += jp_t(&p, &n_el);
        f_v[3] += mu.x;
        f_v[4] += mu.y;
        f_v[5] += mu.z;

        if full {
            // C_v: J_p^T x adot^T J_p + J_p^T N J_p'.
            let a_dot = (u_dot - u * (u_dot.dot(&d3) * inv_den)) * inv_den;
            let xv = (d3 + a) * (ms * 0.25) - (d3 - a) * it_s2 + a * md;
            let jx = jp_t(&p, &xv);
            let ja = jp_t(&p, &a_dot);
            c_v += jx * ja.transpose();
            let swp = skew(&w.cross(&p));
            let n_swp = n * swp * (-1.0);
            add_block(&mut c_v, 0, 3, &n_swp);
            add_block(&mut c_v, 3, 3, &(skew(&p) * n_swp));
            // K_gn_v: J_p^T (ke a a^T + kt L^T L) J_p + kt U^T U.
            let dq_da =
                nalgebra::Matrix2x3::new(0.0, -aa_d.z / n23, aa_d.y / n23, 1.0 / c2s, 0.0, 0.0);
            let a_u = eye - da;
            let l_mat = dq_da * r_d.transpose() * a_u; // 2x3
            let nk = aa * ke + l_mat.transpose() * l_mat * kt;
            add_jp_t_n_jp(&mut k_v, &p, &nk);
            let w_up = g_inv * r_rod.transpose(); // W: Q^p' = W (omega - omega_rod)
            let hm = nalgebra::Matrix3x2::from_columns(&[h1, h2]);
            let pm = w_up * hm * l_mat; // P = W H L
            let mut um = nalgebra::Matrix3x6::zeros();
            um.fixed_view_mut::<3, 3>(0, 0).copy_from(&(-pm));
            um.fixed_view_mut::<3, 3>(0, 3)
                .copy_from(&(w_up + pm * skew(&p)));
            k_v += um.tr_mul(&um) * kt;
        }
    }
    Ok(Assembly {
        m_v,
        h_v,
        f_v,
        c_v,
        k_v,
        e,
        e_dot,
        alpha_bias,
        j_dq,
    })
}

/// `T^T X T` for `T = diag(E_3, E)`.
fn congruence(x: &Matrix6, e: &Matrix3<f64>) -> Matrix6 {
    let mut out = *x;
    let tr = x.fixed_view::<3, 3>(0, 3) * e;
    let rt = e.transpose() * x.fixed_view::<3, 3>(3, 0);
    let rr = e.transpose() * x.fixed_view::<3, 3>(3, 3) * e;
    out.fixed_view_mut::<3, 3>(0, 3).copy_from(&tr);
    out.fixed_view_mut::<3, 3>(3, 0).copy_from(&rt);
    out.fixed_view_mut::<3, 3>(3, 3).copy_from(&rr);
    out
}

/// `T^T v`.
fn t_transpose(v: &Vector6, e: &Matrix3<f64>) -> Vector6 {
    let r = e.transpose() * Vector3::new(v[3], v[4], v[5]);
    Vector6::new(v[0], v[1], v[2], r.x, r.y, r.z)
}

impl Assembly {
    fn mass(&self) -> Matrix6 {
        congruence(&self.m_v, &self.e)
    }

    /// `h = T^T (h_v + M_v [0; alpha_bias])` (velocity products only).
    fn coriolis(&self) -> Vector6 {
        let extra = self.m_v.fixed_view::<6, 3>(0, 3) * self.alpha_bias;
        t_transpose(&(self.h_v + extra), &self.e)
    }

    fn elastic(&self) -> Vector6 {
        t_transpose(&self.f_v, &self.e)
    }

    /// `C = T^T (C_v T + M_v T')`.
    fn c_matrix(&self) -> Matrix6 {
        let mut ct = self.c_v;
        let right = self.c_v.fixed_view::<6, 3>(0, 3) * self.e
            + self.m_v.fixed_view::<6, 3>(0, 3) * self.e_dot;
        ct.fixed_view_mut::<6, 3>(0, 3).copy_from(&right);
        let mut out = ct;
        let bottom = self.e.transpose() * ct.fixed_view::<3, 6>(3, 0);
        out.fixed_view_mut::<3, 6>(3, 0).copy_from(&bottom);
        out
    }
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

    fn mech() -> Mechanism {
        Mechanism::new(&crate::reference::yang2016::params()).unwrap()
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
    fn fast_assembly_equals_reference_jacobians() {
        let m = mech();
        let (q, qd, _) = state();
        let kin = Kinematics::new(&m, &q, &qd).unwrap();
        let joints = joints_of(&m, &kin).unwrap();
        let mb = mass_and_bias(&m, &q, &qd).unwrap();
        let m_ref = mass_from(&m, &kin);
        let h_ref = coriolis_vector(&m, &kin) + elastic_from(&m, &kin, &joints);
        assert!((mb.m - m_ref).norm() < 1e-12 * m_ref.norm());
        assert!(
            (mb.h - h_ref).norm() < 1e-10 * h_ref.norm(),
            "{} {}",
            mb.h,
            h_ref
        );
        assert!((mb.j_dq - kin.j_dq()).norm() < 1e-12);
    }

    #[test]
    fn skew_helpers_match_matrix_products() {
        let p = Vector3::new(0.3, -1.2, 0.7);
        let n = Matrix3::new(1.0, 0.2, -0.3, 0.2, 2.0, 0.5, -0.3, 0.5, 3.0);
        let sp = skew(&p);
        assert!((n_skew_t(&p, &n) - n * sp.transpose()).norm() < 1e-15);
        assert!((skew_mul(&p, &n) - sp * n).norm() < 1e-15);
    }

    #[test]
    fn angle_series_matches_atan2() {
        for &a in &[0.0, 1e-8, -3e-4, 0.0099, -0.00999, 0.0101, 0.3, -1.2, 2.5] {
            let (sn, cs) = f64::sin_cos(a);
            assert!(
                (angle_from(sn, cs) - sn.atan2(cs)).abs() < 1e-16 * a.abs().max(1e-300) + 1e-18
            );
        }
    }

    #[test]
    fn k_at_home_is_tangent_stiffness() {
        let m = mech();
        let k0 = eq61(&m, &Vector6::zeros(), &Vector6::zeros()).unwrap().k;
        let h = 1e-7;
        for j in 0..6 {
            let mut e = Vector6::zeros();
            e[j] = h;
            let col =
                (elastic_force(&m, &e).unwrap() - elastic_force(&m, &(-e)).unwrap()) / (2.0 * h);
            assert!((col - k0.column(j)).norm() < 1e-6 * k0.norm(), "column {j}");
        }
        assert!((k0 - k0.transpose()).norm() < 1e-9 * k0.norm());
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
