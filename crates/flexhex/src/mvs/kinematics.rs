//! Kinematics of the 6-MVS, Yang 2016 eqs. (1)-(28): platform pose and velocity, actuator
//! lengths (12), sliding velocities (13)/(24) and the Jacobian `J_dq` (26), sliding
//! accelerations (14), rod angular velocity and acceleration (17)-(19), centroid velocities
//! and accelerations (20)-(28).
//!
//! Every velocity is written as a Jacobian times `q'` (the partial velocities of Sec. 3.2 are
//! its columns) and every acceleration as `J q'' + (J' q')`; the velocity-product terms
//! `J' q'` are computed directly as vectors (`*_bias` fields), the full `J'` matrices only on
//! request (for `C(q, q')`).

use super::params::MvsParams;
use super::{MvsError, check_finite};
use crate::Vector6;
use crate::spatial::skew;
use nalgebra::{Matrix3, Matrix3x6, RowVector6, Vector3};

/// The built mechanism: parameters plus the derived joint geometry (SI units).
#[derive(Debug, Clone, PartialEq)]
pub struct Mechanism {
    /// The parameters it was built from.
    pub params: MvsParams,
    /// `^B b_i`: base joints (start of the actuator lines) in {B} (m).
    pub base_b: [Vector3<f64>; 6],
    /// `^P p_i`: upper flexure joints in {P} (m).
    pub platform_p: [Vector3<f64>; 6],
    /// Height `H` of {P} above {B} at home (m), after the length policy.
    pub height: f64,
    /// Actuator rest length `d_0` (m): the membranes are unstressed at `d_i = d_0`.
    pub d0: f64,
    /// `^B_{d_i} R = [d1, d2, d3]`: the fixed actuator frames (`d3_i` the sliding direction).
    pub r_d: [Matrix3<f64>; 6],
    /// `^P rho_c = [0, 0, Z_cm]`: platform centroid in {P} (m).
    pub rho_c: Vector3<f64>,
    /// `^P I_c = diag(I_xx, I_yy, I_zz)`: platform inertia about its centroid (kg m^2).
    pub inertia_p: Matrix3<f64>,
}

impl Mechanism {
    /// Build the mechanism from its parameters (joint layout of [`super::params`]).
    ///
    /// # Errors
    /// [`MvsError::Parameter`] from [`MvsParams::validate`] or the length policy.
    pub fn new(params: &MvsParams) -> Result<Self, MvsError> {
        let g = params.joint_points_home()?;
        let base_b: [Vector3<f64>; 6] = std::array::from_fn(|i| g.base_b[i].coords);
        let platform_p: [Vector3<f64>; 6] = std::array::from_fn(|i| g.platform_p[i].coords);
        let r_d = std::array::from_fn(|i| {
            let d3 = (g.platform_b[i] - g.base_b[i]).normalize();
            let d1 = Vector3::z().cross(&d3).normalize();
            let d2 = d3.cross(&d1);
            Matrix3::from_columns(&[d1, d2, d3])
        });
        Ok(Mechanism {
            params: params.clone(),
            base_b,
            platform_p,
            height: g.height,
            d0: g.actuator_rest_length,
            r_d,
            rho_c: Vector3::new(0.0, 0.0, params.centroid_height),
            inertia_p: Matrix3::from_diagonal(&params.platform_inertia),
        })
    }

    /// The sliding direction `d3_i` of leg `i` (0-based) in {B}.
    pub fn d3(&self, i: usize) -> Vector3<f64> {
        self.r_d[i].column(2).into_owned()
    }
}

/// `^B_P R` of eq. (2): X-Y-Z fixed angles, `R = Rz(alpha) Ry(beta) Rx(gamma)`.
pub fn rotation_xyz_fixed(gamma: f64, beta: f64, alpha: f64) -> Matrix3<f64> {
    rotation_and_rate_matrix(gamma, beta, alpha).0
}

/// [`rotation_xyz_fixed`] and [`euler_rate_matrix`] from one set of `sin_cos` calls (the
/// one place both are written out).
pub(crate) fn rotation_and_rate_matrix(
    gamma: f64,
    beta: f64,
    alpha: f64,
) -> (Matrix3<f64>, Matrix3<f64>) {
    let (sa, ca) = alpha.sin_cos();
    let (sb, cb) = beta.sin_cos();
    let (sg, cg) = gamma.sin_cos();
    (
        Matrix3::new(
            ca * cb,
            ca * sb * sg - sa * cg,
            ca * sb * cg + sa * sg,
            sa * cb,
            sa * sb * sg + ca * cg,
            sa * sb * cg - ca * sg,
            -sb,
            cb * sg,
            cb * cg,
        ),
        Matrix3::new(ca * cb, -sa, 0.0, sa * cb, ca, 0.0, -sb, 0.0, 1.0),
    )
}

/// `E(beta, alpha)` with `omega = E [gamma', beta', alpha']` for the X-Y-Z fixed angles:
/// columns `Rz(alpha) Ry(beta) x`, `Rz(alpha) y`, `z`. At home `E = I`, the paper's
/// `omega = [gamma', beta', alpha']` (Sec. 3.1; see the module doc of [`super`]).
pub fn euler_rate_matrix(beta: f64, alpha: f64) -> Matrix3<f64> {
    let (sa, ca) = alpha.sin_cos();
    let (sb, cb) = beta.sin_cos();
    Matrix3::new(ca * cb, -sa, 0.0, sa * cb, ca, 0.0, -sb, 0.0, 1.0)
}

/// Pose and velocity of the upper platform at `(q, q')`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PlatformKinematics {
    /// `t = [x, y, H + z]`: origin of {P} in {B} (m), eq. (1).
    pub t: Vector3<f64>,
    /// `t'` (m/s).
    pub t_dot: Vector3<f64>,
    /// `^B_P R` (eq. 2).
    pub r_bp: Matrix3<f64>,
    /// `E(q)`: `omega = E [gamma', beta', alpha']`.
    pub e: Matrix3<f64>,
    /// `E'` (1/s).
    pub e_dot: Matrix3<f64>,
    /// `omega`: angular velocity of the platform in {B} (rad/s).
    pub omega: Vector3<f64>,
    /// `E' [gamma', beta', alpha']`: the velocity-product part of the angular acceleration
    /// (rad/s^2).
    pub alpha_bias: Vector3<f64>,
}

impl PlatformKinematics {
    /// Platform kinematics at `(q, q')` (Yang's order).
    pub fn new(mech: &Mechanism, q: &Vector6, qd: &Vector6) -> Self {
        let (gamma, beta, alpha) = (q[3], q[4], q[5]);
        let r_bp = rotation_xyz_fixed(gamma, beta, alpha);
        let e = euler_rate_matrix(beta, alpha);
        let rates = Vector3::new(qd[3], qd[4], qd[5]);
        let omega = e * rates;
        let col_g = e.column(0).into_owned();
        let col_b = e.column(1).into_owned();
        let w_b = Vector3::z() * qd[5];
        let w_g = w_b + col_b * qd[4];
        let e_dot =
            Matrix3::from_columns(&[w_g.cross(&col_g), w_b.cross(&col_b), Vector3::zeros()]);
        PlatformKinematics {
            t: Vector3::new(q[0], q[1], mech.height + q[2]),
            t_dot: Vector3::new(qd[0], qd[1], qd[2]),
            r_bp,
            e,
            e_dot,
            omega,
            alpha_bias: e_dot * rates,
        }
    }

    /// Jacobian of the velocity of a point fixed to the platform at `r_b = R ^P r` (in {B},
    /// relative to the origin of {P}): `[E_3, -[r_b]x E]` (eq. 3 with the exact `E`).
    pub fn point_jacobian(&self, r_b: &Vector3<f64>) -> Matrix3x6<f64> {
        let mut j = Matrix3x6::zeros();
        j.fixed_view_mut::<3, 3>(0, 0)
            .copy_from(&Matrix3::identity());
        j.fixed_view_mut::<3, 3>(0, 3)
            .copy_from(&(-skew(r_b) * self.e));
        j
    }

    /// Time derivative of [`Self::point_jacobian`]: `[0, -[omega x r_b]x E - [r_b]x E']`.
    pub fn point_jacobian_dot(&self, r_b: &Vector3<f64>) -> Matrix3x6<f64> {
        let mut j = Matrix3x6::zeros();
        let blk = -skew(&self.omega.cross(r_b)) * self.e - skew(r_b) * self.e_dot;
        j.fixed_view_mut::<3, 3>(0, 3).copy_from(&blk);
        j
    }

    /// Velocity-product acceleration of a platform point at `r_b`:
    /// `alpha_bias x r_b + omega x (omega x r_b)` (the `q'' = 0` part of eq. 5/7).
    pub fn point_bias(&self, r_b: &Vector3<f64>) -> Vector3<f64> {
        self.alpha_bias.cross(r_b) + self.omega.cross(&self.omega.cross(r_b))
    }

    /// Jacobian of the platform angular velocity: `[0, E]` (eqs. 30, 32).
    pub fn angular_jacobian(&self) -> Matrix3x6<f64> {
        let mut j = Matrix3x6::zeros();
        j.fixed_view_mut::<3, 3>(0, 3).copy_from(&self.e);
        j
    }
}

/// Kinematics of leg `i` at `(q, q')`: eqs. (8)-(26) and the velocity-product terms of
/// eqs. (14), (19), (28). Vectors in {B}.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LegKinematics {
    /// `^B p_i = R ^P p_i` (m).
    pub p_b: Vector3<f64>,
    /// `l_BP^i = t + ^B p_i - b_i` (m), eq. (8).
    pub l_bp: Vector3<f64>,
    /// `d_i`: actuator length (m), eq. (12).
    pub d: f64,
    /// `u = s_i s3_i = l_BP - d_i d3_i`: the rod vector (m), eq. (9).
    pub u: Vector3<f64>,
    /// `s3_i`: unit vector along the rod.
    pub s3: Vector3<f64>,
    /// `u . d3_i = s (s3 . d3)` (m): the denominator of eqs. (13), (24).
    pub den: f64,
    /// `J_pi,q` (3x6): velocity of `P_i`, eq. (4).
    pub j_p: Matrix3x6<f64>,
    /// Row `i` of `J_dq` (1x6): sliding velocity, eqs. (24)-(26).
    pub j_d: RowVector6<f64>,
    /// `J_u = J_p - d3 J_d` (3x6): rate of the rod vector, `u' = s omega_si x s3`.
    pub j_u: Matrix3x6<f64>,
    /// `v_pi` (m/s), eq. (4).
    pub v_p: Vector3<f64>,
    /// `d_i'` (m/s), eq. (13).
    pub d_dot: f64,
    /// `u'` (m/s).
    pub u_dot: Vector3<f64>,
    /// `omega_si` (rad/s), eq. (17).
    pub omega_s: Vector3<f64>,
    /// `J_p' q'`: velocity-product acceleration of `P_i` (m/s^2), eq. (5) with `q'' = 0`.
    pub a_p_bias: Vector3<f64>,
    /// `J_d' q'` (m/s^2), eq. (14) with `q'' = 0`: `(|u'|^2 + u . a_p_bias) / (u . d3)`.
    pub d_ddot_bias: f64,
    /// `J_u' q'` (m/s^2).
    pub u_ddot_bias: Vector3<f64>,
    /// `J_omega_s' q'` (rad/s^2), eq. (19) with `q'' = 0`.
    pub eps_s_bias: Vector3<f64>,
}

/// Accelerations of the bodies of a leg for a given `q''`: eqs. (5), (14), (19), (27), (28).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LegAccelerations {
    /// `a_pi`: acceleration of the upper joint (m/s^2), eq. (5).
    pub a_p: Vector3<f64>,
    /// `d_i''`: sliding acceleration (m/s^2), eq. (14).
    pub d_ddot: f64,
    /// `epsilon_si`: rod angular acceleration (rad/s^2), eq. (19).
    pub eps_s: Vector3<f64>,
    /// `a_di^c = d_i'' d3_i`: actuator acceleration (m/s^2), eq. (27).
    pub a_actuator: Vector3<f64>,
    /// `a_si^c = (d_i'' d3_i + a_pi) / 2`: rod centroid acceleration (m/s^2), eq. (28).
    pub a_rod: Vector3<f64>,
}

impl LegKinematics {
    /// Leg `i` (0-based) at the platform state `plat` and velocity `q'`.
    ///
    /// # Errors
    /// [`MvsError::Unreachable`] if eq. (12) has no real root, [`MvsError::SingularLeg`] if
    /// the rod is nearly perpendicular to `d3_i` (`|s3 . d3| < 1e-6`).
    pub fn new(
        mech: &Mechanism,
        i: usize,
        plat: &PlatformKinematics,
        qd: &Vector6,
    ) -> Result<Self, MvsError> {
        let s = mech.params.rod_length;
        let d3 = mech.d3(i);
        let p_b = plat.r_bp * mech.platform_p[i];
        let l_bp = plat.t + p_b - mech.base_b[i];
        let a = d3.dot(&l_bp);
        let disc = a * a - l_bp.norm_squared() + s * s;
        if disc.is_nan() || disc < 0.0 {
            return Err(MvsError::Unreachable {
                leg: i + 1,
                discriminant: disc,
            });
        }
        let d = a - disc.sqrt();
        let u = l_bp - d3 * d;
        let den = u.dot(&d3);
        if den.abs() < 1e-6 * s {
            return Err(MvsError::SingularLeg {
                leg: i + 1,
                cosine: den / s,
            });
        }
        let s3 = u / s;
        let j_p = plat.point_jacobian(&p_b);
        let j_d = (u.transpose() * j_p) / den;
        let j_u = j_p - d3 * j_d;
        let v_p = j_p * qd;
        let d_dot = (j_d * qd)[0];
        let u_dot = v_p - d3 * d_dot;
        let omega_s = u.cross(&u_dot) / (s * s);
        let a_p_bias = plat.point_bias(&p_b);
        let d_ddot_bias = (u_dot.norm_squared() + u.dot(&a_p_bias)) / den;
        let u_ddot_bias = a_p_bias - d3 * d_ddot_bias;
        let eps_s_bias = u.cross(&u_ddot_bias) / (s * s);
        Ok(LegKinematics {
            p_b,
            l_bp,
            d,
            u,
            s3,
            den,
            j_p,
            j_d,
            j_u,
            v_p,
            d_dot,
            u_dot,
            omega_s,
            a_p_bias,
            d_ddot_bias,
            u_ddot_bias,
            eps_s_bias,
        })
    }

    /// `J_omega_s = [u]x J_u / s^2` (3x6): the rod's partial angular velocities, eq. (34).
    pub fn omega_s_jacobian(&self, rod_length: f64) -> Matrix3x6<f64> {
        skew(&self.u) * self.j_u / (rod_length * rod_length)
    }

    /// The accelerations of eqs. (5), (14), (19), (27), (28) for `q''`, leg direction `d3`.
    pub fn accelerations(
        &self,
        d3: &Vector3<f64>,
        rod_length: f64,
        qdd: &Vector6,
    ) -> LegAccelerations {
        let a_p = self.j_p * qdd + self.a_p_bias;
        let d_ddot = (self.j_d * qdd)[0] + self.d_ddot_bias;
        let u_ddot = a_p - d3 * d_ddot;
        let eps_s = self.u.cross(&u_ddot) / (rod_length * rod_length);
        LegAccelerations {
            a_p,
            d_ddot,
            eps_s,
            a_actuator: d3 * d_ddot,
            a_rod: (d3 * d_ddot + a_p) / 2.0,
        }
    }

    /// The time derivatives `(J_p', J_d', J_u')` of the leg Jacobians (for `C(q, q')`).
    pub fn jacobian_dots(
        &self,
        plat: &PlatformKinematics,
        d3: &Vector3<f64>,
    ) -> (Matrix3x6<f64>, RowVector6<f64>, Matrix3x6<f64>) {
        let j_p_dot = plat.point_jacobian_dot(&self.p_b);
        let j_d_dot = (self.u_dot.transpose() * self.j_p + self.u.transpose() * j_p_dot
            - self.j_d * self.u_dot.dot(d3))
            / self.den;
        let j_u_dot = j_p_dot - d3 * j_d_dot;
        (j_p_dot, j_d_dot, j_u_dot)
    }
}

/// The kinematics of the platform and the six legs at `(q, q')`.
#[derive(Debug, Clone, PartialEq)]
pub struct Kinematics {
    /// Platform pose and velocity.
    pub platform: PlatformKinematics,
    /// Legs 1..6 (index 0..5).
    pub legs: [LegKinematics; 6],
}

impl Kinematics {
    /// Evaluate at `(q, q')` (Yang's order).
    ///
    /// # Errors
    /// [`MvsError::NonFinite`] for NaN/infinite input, and the errors of
    /// [`LegKinematics::new`].
    pub fn new(mech: &Mechanism, q: &Vector6, qd: &Vector6) -> Result<Self, MvsError> {
        check_finite("q", q)?;
        check_finite("q_dot", qd)?;
        let platform = PlatformKinematics::new(mech, q, qd);
        let l0 = LegKinematics::new(mech, 0, &platform, qd)?;
        let mut legs = [l0; 6];
        for (i, leg) in legs.iter_mut().enumerate().skip(1) {
            *leg = LegKinematics::new(mech, i, &platform, qd)?;
        }
        Ok(Kinematics { platform, legs })
    }

    /// `J_dq` (6x6, row `i` = leg `i+1`): `D' = J_dq q'`, eq. (25).
    pub fn j_dq(&self) -> crate::Matrix6 {
        let mut j = crate::Matrix6::zeros();
        for (i, leg) in self.legs.iter().enumerate() {
            j.set_row(i, &leg.j_d);
        }
        j
    }

    /// The actuator lengths `D = [d_1 .. d_6]` (m), eq. (12).
    pub fn actuator_lengths(&self) -> Vector6 {
        Vector6::from_fn(|i, _| self.legs[i].d)
    }
}

/// Actuator lengths `d_i(q)` (m), eq. (12), for a pose `q` (Yang's order).
///
/// # Errors
/// As [`Kinematics::new`].
pub fn actuator_lengths(mech: &Mechanism, q: &Vector6) -> Result<Vector6, MvsError> {
    Ok(Kinematics::new(mech, q, &Vector6::zeros())?.actuator_lengths())
}

#[cfg(test)]
mod tests {
    use super::*;

    fn mech() -> Mechanism {
        Mechanism::new(&crate::reference::yang2016::params()).unwrap()
    }

    fn pose() -> (Vector6, Vector6, Vector6) {
        (
            Vector6::new(1e-3, -2e-3, 1.5e-3, 0.01, -0.02, 0.015),
            Vector6::new(0.01, 0.02, -0.03, 0.2, -0.1, 0.3),
            Vector6::new(0.5, -0.3, 0.2, 2.0, 1.0, -1.5),
        )
    }

    #[test]
    fn home_lengths_are_d0() {
        let m = mech();
        let d = actuator_lengths(&m, &Vector6::zeros()).unwrap();
        for i in 0..6 {
            assert!((d[i] - m.d0).abs() < 1e-14);
        }
    }

    #[test]
    fn rotation_matches_axis_product() {
        let (g, b, a) = (0.1, -0.2, 0.3);
        let r = rotation_xyz_fixed(g, b, a);
        let r2 = nalgebra::Rotation3::from_axis_angle(&Vector3::z_axis(), a)
            * nalgebra::Rotation3::from_axis_angle(&Vector3::y_axis(), b)
            * nalgebra::Rotation3::from_axis_angle(&Vector3::x_axis(), g);
        assert!((r - r2.matrix()).norm() < 1e-14);
    }

    #[test]
    fn omega_from_rotation_derivative() {
        let (q, qd, _) = pose();
        let h = 1e-6;
        let rp = rotation_xyz_fixed(q[3] + h * qd[3], q[4] + h * qd[4], q[5] + h * qd[5]);
        let rm = rotation_xyz_fixed(q[3] - h * qd[3], q[4] - h * qd[4], q[5] - h * qd[5]);
        let r = rotation_xyz_fixed(q[3], q[4], q[5]);
        let w = (rp - rm) / (2.0 * h) * r.transpose();
        let plat = PlatformKinematics::new(&mech(), &q, &qd);
        let om = Vector3::new(w[(2, 1)], w[(0, 2)], w[(1, 0)]);
        assert!((om - plat.omega).norm() < 1e-8, "{om} {}", plat.omega);
    }

    #[test]
    fn eq13_eq14_by_finite_differences() {
        // d' (eq. 13/24) and d'' (eq. 14 as corrected) against differences of eq. (12).
        let m = mech();
        let (q, qd, qdd) = pose();
        let h = 1e-5;
        let path = |t: f64| q + qd * t + qdd * (0.5 * t * t);
        let d = |t: f64| actuator_lengths(&m, &path(t)).unwrap();
        let k = Kinematics::new(&m, &q, &qd).unwrap();
        let d_dot_fd = (d(h) - d(-h)) / (2.0 * h);
        let d_ddot_fd = (d(h) - d(0.0) * 2.0 + d(-h)) / (h * h);
        for i in 0..6 {
            let leg = &k.legs[i];
            assert!((leg.d_dot - d_dot_fd[i]).abs() < 1e-9);
            let acc = leg.accelerations(&m.d3(i), m.params.rod_length, &qdd);
            assert!(
                (acc.d_ddot - d_ddot_fd[i]).abs() < 1e-5,
                "{} {}",
                acc.d_ddot,
                d_ddot_fd[i]
            );
            // The printed form of eq. (14) with the parenthesis closed after u . a_p.
            let eq14 = (leg.u_dot.norm_squared() + leg.u.dot(&acc.a_p)) / leg.den;
            assert!((acc.d_ddot - eq14).abs() < 1e-12);
            // eq. (17): omega_s perpendicular to the rod, and u' = omega_s x u.
            assert!(leg.omega_s.dot(&leg.s3).abs() < 1e-12);
            assert!((leg.omega_s.cross(&leg.u) - leg.u_dot).norm() < 1e-12);
        }
    }

    #[test]
    fn jacobian_dots_match_bias() {
        let m = mech();
        let (q, qd, _) = pose();
        let k = Kinematics::new(&m, &q, &qd).unwrap();
        for i in 0..6 {
            let leg = &k.legs[i];
            let (jpd, jdd, jud) = leg.jacobian_dots(&k.platform, &m.d3(i));
            assert!((jpd * qd - leg.a_p_bias).norm() < 1e-12);
            assert!(((jdd * qd)[0] - leg.d_ddot_bias).abs() < 1e-12);
            assert!((jud * qd - leg.u_ddot_bias).norm() < 1e-12);
        }
    }
}
