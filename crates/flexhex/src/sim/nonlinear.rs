//! The nonlinear rigid-body plant.

use super::{BaseMotion, Plant, PlantInput, PlantOutput, SimError, UW_SAMPLE_RATE_HZ, check_dt};
use crate::geometry::Hexapod;
use crate::spatial::{Pose, join, rigid_body_inertia, split};
use crate::{Matrix6, Vector6};
use nalgebra::{
    Matrix3, Point3, Quaternion, SVector, Translation3, UnitQuaternion, Vector3, Vector4,
};

/// Standard gravity (m/s^2).
pub const STANDARD_GRAVITY: f64 = 9.80665;

/// Options of [`NonlinearPlant`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct NonlinearConfig {
    /// Sample period (s); default 1/5000 (the UW experiment's 5 kHz).
    pub dt: f64,
    /// RK4 steps per sample period; default 4 (a 50 us step at 5 kHz, about 1/440 of the
    /// fastest suspension period of the `uw` preset).
    pub substeps: usize,
    /// Gravity acceleration in {U} (m/s^2); default `[0, 0, -9.80665]`, zero switches gravity
    /// off. Its static part is absorbed by the springs (see [`NonlinearPlant`]).
    pub gravity_u: Vector3<f64>,
    /// Pose of {B} in {U} at rest, `x_ub`: the initial base pose and the pose at which the
    /// relaxed strut lengths are set so that home is the equilibrium. A base motion given to
    /// [`Plant::step`] must start here.
    pub base_rest_u: Pose,
}

impl Default for NonlinearConfig {
    fn default() -> Self {
        Self {
            dt: 1.0 / UW_SAMPLE_RATE_HZ,
            substeps: 4,
            gravity_u: Vector3::new(0.0, 0.0, -STANDARD_GRAVITY),
            base_rest_u: Pose::identity(),
        }
    }
}

/// State vector: `[c (3); quaternion coords (i, j, k, w) (4); v (3); omega (3)]`, all in {U}.
type State = SVector<f64, 13>;

/// Base joints over one sample period: `q(tau) = q0 + qd0 tau + qdd0 tau^2 / 2` (constant
/// acceleration), in {U}.
#[derive(Debug, Clone, Copy, Default)]
struct BaseTrajectory {
    q0: [Vector3<f64>; 6],
    qd0: [Vector3<f64>; 6],
    qdd0: [Vector3<f64>; 6],
}

impl BaseTrajectory {
    fn at(&self, i: usize, tau: f64) -> (Vector3<f64>, Vector3<f64>) {
        (
            self.q0[i] + self.qd0[i] * tau + self.qdd0[i] * (0.5 * tau * tau),
            self.qd0[i] + self.qdd0[i] * tau,
        )
    }
}

/// Per-evaluation signals (everything a sample's output needs), filled by `eval`.
#[derive(Debug, Clone, Copy, Default)]
struct Signals {
    length: Vector6,
    length_rate: Vector6,
    f_b_total: Vector6,
    coriolis: Vector6,
    joint_acc: [Vector3<f64>; 6],
    units: [Vector3<f64>; 6],
}

/// A flexure-jointed hexapod as a nonlinear multibody system, our stand-in for ADAMS /
/// Simscape (Chen 2001 eq. 1.2 with nothing linearized).
///
/// **What is modelled.**
/// * The payload: a 6-DOF rigid body of mass `m` and inertia `I_c` about its centre of mass
///   (the origin of {P}), attitude a unit quaternion, Newton-Euler in {U}:
///   `I_U w' + w x (I_U w) = torque`, `m c'' = force`, with `I_U = R I_c R^T` rotated to the
///   current attitude at every evaluation.
/// * The struts, recomputed from the exact geometry at every evaluation: payload joint
///   `p_i = c + R p_i^P`, base joint `q_i(t)` moving with the base, length `l_i = |p_i - q_i|`,
///   direction `u_i = (p_i - q_i) / l_i`, rate `l_i' = u_i . (p_i' - q_i')`. Each strut pushes
///   the payload joint along `u_i` with the spring, damper and motor force of Chen 2001
///   eq. (1.6), `f_b,i = f_m,i - k_i (l_i - l_r,i) - b_i l_i'`, and the same force acts on the
///   base: the strut's lower part is massless, so `f_b` is also the force at the bottom.
/// * The strut moving mass `m_s,i`: a mass lumped at the payload joint that moves with the
///   payload joint *along the strut axis only*. Its velocity is `w_i = u_i . p_i'` (the axial
///   component of the joint's inertial velocity), its kinetic energy `m_s w_i^2 / 2`, and it
///   needs the axial force `m_s w_i'`, `w_i' = u_i . p_i'' + u_i' . p_i'`, which the payload
///   supplies through the joint. Its lateral inertia is neglected (it is not a rigid point
///   mass on the payload), which is what makes `Ms` enter the joint-space mass matrix as a
///   diagonal: the Cartesian mass matrix is `Mx_U + J^T Ms J`, so at home
///   `J^-T (Mx_U + J^T Ms J) J^-1 = Mp` of eq. (1.10) exactly. Its weight `m_s g` acts at the
///   payload joint in full (a conservative force field, so energy is conserved).
/// * Gravity `g` on the payload and the strut masses, its static part absorbed by the
///   springs (Chen 2001 Sec. 1.2): the relaxed lengths are `l_r = l_0 - K^-1 J^-T G`, where
///   `l_0` are the home lengths, `J` the Jacobian at home in {U} axes and `G` the gravity
///   wrench about the centre of mass, so home is the equilibrium with the base at
///   [`NonlinearConfig::base_rest_u`].
/// * A moving base: prescribed pose, twist and acceleration ([`BaseMotion`]) at each sample,
///   extrapolated with constant acceleration over the sample period.
/// * An exogenous payload wrench at the centre of mass.
/// * Flexure joint stiffness ([`crate::geometry::FlexureJoints`], skipped when all zero): from
///   the actual strut direction `u_i`, the base joint bends by the angle between `u_i` and its
///   home direction carried with the base, the payload joint by the angle between `R^T u_i`
///   and the home direction in {P}, and the two torsion springs in series take the twist about
///   `u_i` of the payload's rotation relative to the base since home (swing-twist split of
///   that rotation). Their potential `V = sum_i (k_bb a_b^2 + k_bt a_t^2 + k_t psi^2) / 2`
///   is relaxed at home; its wrench on the payload, `-dV/d[theta; c]`, is taken by central
///   differences (step 1e-6 rad and 1e-6 of the mean strut length). To first order this is
///   the `K_j` of [`crate::model::joint_cartesian_stiffness`]. Over a sample the base
///   attitude is held at its value at the sample start; the joint reaction on the base is not
///   in [`PlantOutput::f_b`] (the axial strut force).
/// * Integration: fixed-step classical RK4, [`NonlinearConfig::substeps`] steps per sample,
///   inputs held over the sample; the quaternion is renormalized after every step.
///
/// Dropped by the linear model and kept here: the change of `J`, `u_i` and `R` with the pose,
/// the gyroscopic term, the centripetal term `u_i . w x (w x r_i)` and the Coriolis term
/// `u_i' . p_i'` of the strut masses, the geometric stiffness of the gravity preload, the
/// dynamic part of gravity under a tilting base.
///
/// Outputs ([`PlantOutput`]): `acc` is `u_i . p_i''` on the current direction, `acc_fixed`
/// is `u_i0 . p_i''` on the home direction (carried with the base), `coriolis` is
/// `u_i' . p_i'`.
#[derive(Debug, Clone, PartialEq)]
pub struct NonlinearPlant {
    cfg: NonlinearConfig,
    h: f64,
    payload_p: [Vector3<f64>; 6],
    base_b: [Point3<f64>; 6],
    home_bp: Pose,
    mass: f64,
    inertia_c: Matrix3<f64>,
    ms: Vector6,
    k: Vector6,
    b: Vector6,
    l_home: Vector6,
    l_relaxed: Vector6,
    units_home_b: [Vector3<f64>; 6],
    joints: [crate::geometry::FlexureJoints; 6],
    stiff_joints: bool,
    units_home_p: [Vector3<f64>; 6],
    fd_step_lin: f64,
    c_home_u: Vector3<f64>,
    joints_home_u: [Vector3<f64>; 6],
    x0: State,
    x: State,
    step_index: u64,
}

/// `M^-1 rhs` by the Cholesky factorization `M = L L^T` of the symmetric 6x6 `m` (only its
/// lower triangle is read), then `L y = rhs` forward and `L^T x = y` backward: nalgebra's
/// `Cholesky::new(m)?.solve(rhs)` (nalgebra 0.35 `cholesky.rs` `new_internal`, `solve.rs`
/// `solve_lower_triangular_vector_unchecked_mut` and `xx_solve_lower_triangular_vector_
/// unchecked_mut`) operation for operation, so the same bits, on fixed arrays instead of
/// strided views. `None` when a pivot is zero, negative or NaN (not positive definite).
// the factor and the two substitutions index rows and columns of one array in lockstep
#[allow(clippy::needless_range_loop)]
fn cholesky_solve(m: &Matrix6, rhs: &Vector6) -> Option<Vector6> {
    // a[c][r] = m[(r, c)]: column-major, as nalgebra stores it
    let mut a = [[0.0f64; 6]; 6];
    for (c, col) in a.iter_mut().enumerate() {
        for (r, x) in col.iter_mut().enumerate() {
            *x = m[(r, c)];
        }
    }
    for j in 0..6 {
        for k in 0..j {
            // column j, rows j..: y = (-L_jk) x + y with x column k (axpy with b = 1)
            let factor = -a[k][j];
            let col_k = a[k];
            for i in j..6 {
                a[j][i] += factor * col_k[i];
            }
        }
        let diag = a[j][j];
        // `is_zero`, then `try_sqrt` (None below zero and for NaN)
        if diag == 0.0 || !(diag >= 0.0) {
            return None;
        }
        let denom = diag.sqrt();
        a[j][j] = denom;
        for i in j + 1..6 {
            a[j][i] /= denom;
        }
    }
    let mut b = [0.0f64; 6];
    b.copy_from_slice(rhs.as_slice());
    for i in 0..6 {
        let coeff = b[i] / a[i][i];
        b[i] = coeff;
        for r in i + 1..6 {
            b[r] += -coeff * a[i][r];
        }
    }
    for i in (0..6).rev() {
        // nalgebra's dot on a dynamic view shorter than 8: 0 + the products in order
        let mut dot = 0.0;
        for r in i + 1..6 {
            dot += a[i][r] * b[r];
        }
        b[i] = (b[i] - dot) / a[i][i];
    }
    Some(Vector6::from(b))
}

fn quat(s: &State) -> Quaternion<f64> {
    Quaternion::from(Vector4::new(s[3], s[4], s[5], s[6]))
}

impl NonlinearPlant {
    /// The nonlinear plant of `hex` with options `cfg`, at rest at home.
    ///
    /// # Errors
    /// [`SimError::BadConfig`] for a bad `dt`, zero substeps or non-finite gravity; the
    /// hexapod's validation errors; a singular Jacobian at home.
    pub fn new(hex: &Hexapod, cfg: NonlinearConfig) -> Result<Self, SimError> {
        check_dt(cfg.dt)?;
        if cfg.substeps == 0 {
            return Err(SimError::BadConfig {
                field: "substeps".into(),
                requirement: "at least 1",
                value: 0.0,
            });
        }
        for k in 0..3 {
            if !cfg.gravity_u[k].is_finite() {
                return Err(SimError::BadConfig {
                    field: format!("gravity_u[{k}]"),
                    requirement: "finite",
                    value: cfg.gravity_u[k],
                });
            }
        }
        crate::kinematics::validate(hex)?;
        let st = crate::kinematics::inverse(hex, &hex.home_bp)?;
        let x_up = cfg.base_rest_u * hex.home_bp;
        let c_home_u = x_up.translation.vector;
        let joints_home_u = hex.payload_p.map(|p| (x_up * p).coords);
        let ms = Vector6::from_fn(|i, _| hex.struts[i].moving_mass);
        let k = Vector6::from_fn(|i, _| hex.struts[i].stiffness);
        let b = Vector6::from_fn(|i, _| hex.struts[i].damping);
        // Relaxed lengths: home is the equilibrium under gravity.
        let j_b = crate::kinematics::jacobian(hex, &hex.home_bp)?;
        let r_ub = cfg.base_rest_u.rotation.to_rotation_matrix();
        let j_u = j_b * crate::spatial::block_rotation(&r_ub).transpose();
        let g = cfg.gravity_u;
        let mut gw = join(&Vector3::zeros(), &(g * hex.payload.mass));
        for i in 0..6 {
            let r = joints_home_u[i] - c_home_u;
            let f = g * ms[i];
            gw += join(&r.cross(&f), &f);
        }
        let jit = j_u.transpose().try_inverse().ok_or(SimError::Model(
            crate::model::ModelError::NotSpd {
                matrix: "J",
                detail: "singular at home".into(),
            },
        ))?;
        let static_force = -(jit * gw); // strut forces on the payload at rest
        let l_relaxed = st.lengths + static_force.component_div(&k);
        let q = x_up.rotation.into_inner().coords;
        let mut x0 = State::zeros();
        x0.fixed_rows_mut::<3>(0).copy_from(&c_home_u);
        x0.fixed_rows_mut::<4>(3).copy_from(&q);
        Ok(Self {
            cfg,
            h: cfg.dt / cfg.substeps as f64,
            payload_p: hex.payload_p.map(|p| p.coords),
            base_b: hex.base_b,
            home_bp: hex.home_bp,
            mass: hex.payload.mass,
            inertia_c: hex.payload.inertia_c,
            ms,
            k,
            b,
            l_home: st.lengths,
            l_relaxed,
            units_home_b: st.units_b.map(|u| u.into_inner()),
            joints: hex.struts.map(|s| s.joints),
            stiff_joints: hex.struts.iter().any(|s| !s.joints.is_zero()),
            units_home_p: st
                .units_b
                .map(|u| hex.home_bp.rotation.inverse() * u.into_inner()),
            fd_step_lin: 1e-6 * st.lengths.mean(),
            c_home_u,
            joints_home_u,
            x0,
            x: x0,
            step_index: 0,
        })
    }

    /// The options.
    pub fn config(&self) -> &NonlinearConfig {
        &self.cfg
    }

    /// Relaxed strut lengths `l_r` (m), set so that home is the equilibrium under gravity.
    pub fn relaxed_lengths(&self) -> Vector6 {
        self.l_relaxed
    }

    /// Home strut lengths `l_0` (m).
    pub fn home_lengths(&self) -> Vector6 {
        self.l_home
    }

    /// The static base forces at home, `K (l_r - l_0)` (N): the gravity preload that
    /// [`PlantOutput::f_b`] leaves out (positive: the strut pushes on the base).
    pub fn static_base_forces(&self) -> Vector6 {
        self.k.component_mul(&(self.l_relaxed - self.l_home))
    }

    /// Current payload pose in {U}, `x_up`.
    pub fn pose_u(&self) -> Pose {
        let q = UnitQuaternion::new_normalize(quat(&self.x));
        Pose::from_parts(
            Translation3::from(self.x.fixed_rows::<3>(0).into_owned()),
            q,
        )
    }

    /// Current payload twist `[omega; v]` in {U} (angular velocity, centre-of-mass velocity).
    pub fn twist_u(&self) -> Vector6 {
        join(
            &self.x.fixed_rows::<3>(10).into_owned(),
            &self.x.fixed_rows::<3>(7).into_owned(),
        )
    }

    /// Set the payload pose `x_up` and twist `[omega; v]` (in {U}), e.g. for a free response.
    /// The time is not changed.
    pub fn set_state(&mut self, x_up: &Pose, twist_u: &Vector6) {
        let (w, v) = split(twist_u);
        self.x
            .fixed_rows_mut::<3>(0)
            .copy_from(&x_up.translation.vector);
        self.x
            .fixed_rows_mut::<4>(3)
            .copy_from(&x_up.rotation.into_inner().coords);
        self.x.fixed_rows_mut::<3>(7).copy_from(&v);
        self.x.fixed_rows_mut::<3>(10).copy_from(&w);
    }

    /// Set the initial state (the state [`Plant::reset`] returns to, and the current state)
    /// from a displacement relative to home, with the base at rest at
    /// [`NonlinearConfig::base_rest_u`]. The quantities are those of [`PlantOutput::chi`] and
    /// [`PlantOutput::chi_rate`], so the first sample's output reports them back:
    ///
    /// * `chi = [theta; T]` in {B} axes: the payload is rotated from its home attitude by the
    ///   rotation vector `theta` (rad) about its reference point, the origin of {P} (the centre
    ///   of mass), and that point is moved by `T` (m): `R_bp = exp(theta) R_bp,home`,
    ///   `c_b = c_b,home + T`.
    /// * `chi_rate = [omega; v]` in {B} axes: angular velocity (rad/s) and centre-of-mass
    ///   velocity (m/s) relative to the base.
    ///
    /// # Errors
    /// [`SimError::BadConfig`] naming `initial_chi[k]` or `initial_chi_rate[k]` for a
    /// non-finite component, or `initial_chi` (its rotation angle) when `|theta| >= pi`.
    pub fn set_initial_state(&mut self, chi: &Vector6, chi_rate: &Vector6) -> Result<(), SimError> {
        for (name, v) in [("initial_chi", chi), ("initial_chi_rate", chi_rate)] {
            if let Some(k) = (0..6).find(|&k| !v[k].is_finite()) {
                return Err(SimError::BadConfig {
                    field: format!("{name}[{k}]"),
                    requirement: "finite",
                    value: v[k],
                });
            }
        }
        let (theta, t) = split(chi);
        if !(theta.norm() < std::f64::consts::PI) {
            return Err(SimError::BadConfig {
                field: "initial_chi (rotation angle |theta|, rad)".into(),
                requirement: "below pi",
                value: theta.norm(),
            });
        }
        let rest = self.cfg.base_rest_u;
        let x_bp = Pose::from_parts(
            Translation3::from(self.home_bp.translation.vector + t),
            UnitQuaternion::from_scaled_axis(theta) * self.home_bp.rotation,
        );
        let x_up = rest * x_bp;
        let (w_b, v_b) = split(chi_rate);
        let twist_u = join(&(rest.rotation * w_b), &(rest.rotation * v_b));
        self.set_state(&x_up, &twist_u);
        self.x0 = self.x;
        Ok(())
    }

    /// The Cartesian mass matrix about the centre of mass at the current pose, in {U} axes,
    /// `[angular; linear]`: `Mx_U + J^T Ms J` (kg, kg m, kg m^2), with the base at its rest
    /// pose. At home `J^-T M J^-1` is `Mp` of Chen 2001 eq. (1.10).
    pub fn mass_matrix(&self) -> Matrix6 {
        let (r, _) = self.rotation();
        let i_u = r * self.inertia_c * r.transpose();
        let mut m = rigid_body_inertia(self.mass, &i_u);
        let c = self.x.fixed_rows::<3>(0).into_owned();
        for i in 0..6 {
            let rr = r * self.payload_p[i];
            let q = self.cfg.base_rest_u * self.base_b[i];
            let u = (c + rr - q.coords).normalize();
            let row = join(&rr.cross(&u), &u);
            m += row * row.transpose() * self.ms[i];
        }
        m
    }

    /// Total mechanical energy relative to rest at home (J), for a base at rest at
    /// [`NonlinearConfig::base_rest_u`]: payload kinetic energy `w^T I_U w / 2 + m v^2 / 2`,
    /// strut-mass kinetic energy `sum m_s (u_i . p_i')^2 / 2`, spring potential
    /// `sum k_i ((l_i - l_r,i)^2 - (l_0,i - l_r,i)^2) / 2` and gravity potential
    /// `-g . (m (c - c_0) + sum m_s (p_i - p_i,0))`, plus the flexure-joint potential when the
    /// joints are stiff. Zero at rest at home, conserved when
    /// damping, motor forces and the exogenous wrench are zero.
    pub fn energy(&self) -> f64 {
        let (r, _) = self.rotation();
        let c = self.x.fixed_rows::<3>(0).into_owned();
        let v = self.x.fixed_rows::<3>(7).into_owned();
        let w = self.x.fixed_rows::<3>(10).into_owned();
        let i_u = r * self.inertia_c * r.transpose();
        let g = self.cfg.gravity_u;
        let mut e = 0.5 * w.dot(&(i_u * w)) + 0.5 * self.mass * v.norm_squared()
            - self.mass * g.dot(&(c - self.c_home_u));
        for i in 0..6 {
            let rr = r * self.payload_p[i];
            let p = c + rr;
            let pd = v + w.cross(&rr);
            let q = (self.cfg.base_rest_u * self.base_b[i]).coords;
            let d = p - q;
            let l = d.norm();
            let u = d / l;
            let wi = u.dot(&pd);
            let s = l - self.l_relaxed[i];
            let s0 = self.l_home[i] - self.l_relaxed[i];
            e += 0.5 * self.ms[i] * wi * wi + 0.5 * self.k[i] * (s * s - s0 * s0)
                - self.ms[i] * g.dot(&(p - self.joints_home_u[i]));
        }
        if self.stiff_joints {
            let rest = self.cfg.base_rest_u;
            let q = self.base_b.map(|b| (rest * b).coords);
            e += self.joint_potential(&c, &r, &rest.rotation, &q);
        }
        e
    }

    /// Flexure-joint potential (J) at payload centre `c` and attitude `r` (in {U}), base
    /// attitude `r_ub` and base joints `q` (in {U}); see the type's doc.
    fn joint_potential(
        &self,
        c: &Vector3<f64>,
        r: &Matrix3<f64>,
        r_ub: &UnitQuaternion<f64>,
        q: &[Vector3<f64>; 6],
    ) -> f64 {
        let angle = |a: &Vector3<f64>, b: &Vector3<f64>| a.cross(b).norm().atan2(a.dot(b));
        let r_up = UnitQuaternion::from_matrix(r);
        // payload rotation relative to the base since home, in {B}
        let mut rel = (r_ub.inverse() * r_up * self.home_bp.rotation.inverse()).into_inner();
        if rel.w < 0.0 {
            rel = -rel;
        }
        let mut v = 0.0;
        #[allow(clippy::needless_range_loop)] // i indexes five per-strut arrays
        for i in 0..6 {
            let j = &self.joints[i];
            if j.is_zero() {
                continue;
            }
            let d = c + r * self.payload_p[i] - q[i];
            let u = d / d.norm();
            let a_b = angle(&(r_ub * self.units_home_b[i]), &u);
            let a_t = angle(&(r.transpose() * u), &self.units_home_p[i]);
            let axis = r_ub.inverse() * u;
            let psi = 2.0 * rel.imag().dot(&axis).atan2(rel.w);
            v += 0.5
                * (j.bending_base * a_b * a_b
                    + j.bending_top * a_t * a_t
                    + j.torsion_series() * psi * psi);
        }
        v
    }

    /// The flexure joints' wrench `[torque; force]` on the payload about its centre of mass
    /// in {U}, `-dV/d[theta; c]` by central differences.
    fn joint_wrench(
        &self,
        c: &Vector3<f64>,
        r: &Matrix3<f64>,
        r_ub: &UnitQuaternion<f64>,
        q: &[Vector3<f64>; 6],
    ) -> Vector6 {
        let hr = 1e-6;
        let hl = self.fd_step_lin;
        let mut w = Vector6::zeros();
        for k in 0..3 {
            let e = Vector3::ith(k, 1.0);
            let rp = nalgebra::Rotation3::from_scaled_axis(e * hr).into_inner() * r;
            let rm = nalgebra::Rotation3::from_scaled_axis(e * -hr).into_inner() * r;
            w[k] = -(self.joint_potential(c, &rp, r_ub, q) - self.joint_potential(c, &rm, r_ub, q))
                / (2.0 * hr);
            let cp = c + e * hl;
            let cm = c - e * hl;
            w[3 + k] = -(self.joint_potential(&cp, r, r_ub, q)
                - self.joint_potential(&cm, r, r_ub, q))
                / (2.0 * hl);
        }
        w
    }

    fn rotation(&self) -> (Matrix3<f64>, f64) {
        let q = quat(&self.x);
        let n = q.norm();
        (
            UnitQuaternion::new_unchecked(q / n)
                .to_rotation_matrix()
                .into_inner(),
            n,
        )
    }

    fn diverged(&self, tau: f64, detail: impl Into<String>) -> SimError {
        SimError::Diverged {
            time: self.step_index as f64 * self.cfg.dt + tau,
            detail: detail.into(),
        }
    }

    /// The state derivative at `tau` into the sample period, and the signals there.
    fn eval(
        &self,
        s: &State,
        tau: f64,
        base: &BaseTrajectory,
        input: &PlantInput,
        sig: &mut Signals,
    ) -> Result<State, SimError> {
        let c = s.fixed_rows::<3>(0).into_owned();
        let qt = quat(s);
        let v = s.fixed_rows::<3>(7).into_owned();
        let w = s.fixed_rows::<3>(10).into_owned();
        let n = qt.norm();
        if !(n > 0.0 && n.is_finite()) {
            return Err(self.diverged(tau, format!("attitude quaternion norm {n}")));
        }
        let r = UnitQuaternion::new_unchecked(qt / n)
            .to_rotation_matrix()
            .into_inner();
        let i_u = r * self.inertia_c * r.transpose();
        let g = self.cfg.gravity_u;
        let mut m = rigid_body_inertia(self.mass, &i_u);
        let mut rhs = join(&(-w.cross(&(i_u * w))), &(g * self.mass)) + input.wrench_e;
        let mut offsets = [Vector3::zeros(); 6];
        let mut cent = [Vector3::zeros(); 6];
        for i in 0..6 {
            let rr = r * self.payload_p[i];
            let p = c + rr;
            let (q, qd) = base.at(i, tau);
            let d = p - q;
            let l = d.norm();
            if !(l > 0.0 && l.is_finite()) {
                return Err(self.diverged(tau, format!("strut {} length {l}", i + 1)));
            }
            let u = d / l;
            let pd = v + w.cross(&rr);
            let rel = pd - qd;
            let ld = u.dot(&rel);
            let ud = (rel - u * ld) / l;
            let fb = input.f_m[i] - self.k[i] * (l - self.l_relaxed[i]) - self.b[i] * ld;
            let wxr = w.cross(&rr);
            let cc = w.cross(&wxr);
            let coriolis = ud.dot(&pd);
            let ci = u.dot(&cc) + coriolis;
            let row = join(&rr.cross(&u), &u);
            m += row * row.transpose() * self.ms[i];
            rhs += row * (fb - self.ms[i] * ci);
            let fg = g * self.ms[i];
            rhs += join(&rr.cross(&fg), &fg);
            sig.length[i] = l;
            sig.length_rate[i] = ld;
            sig.f_b_total[i] = fb;
            sig.coriolis[i] = coriolis;
            sig.units[i] = u;
            offsets[i] = rr;
            cent[i] = cc;
        }
        if self.stiff_joints {
            let q = std::array::from_fn(|i| base.at(i, tau).0);
            rhs += self.joint_wrench(&c, &r, &input.base.pose.rotation, &q);
        }
        let acc = cholesky_solve(&m, &rhs)
            .ok_or_else(|| self.diverged(tau, "mass matrix not positive definite"))?;
        let (wd, vd) = split(&acc);
        for i in 0..6 {
            sig.joint_acc[i] = vd + wd.cross(&offsets[i]) + cent[i];
        }
        let qdot = Quaternion::from_imag(w) * qt * 0.5;
        let mut out = State::zeros();
        out.fixed_rows_mut::<3>(0).copy_from(&v);
        out.fixed_rows_mut::<4>(3).copy_from(&qdot.coords);
        out.fixed_rows_mut::<3>(7).copy_from(&vd);
        out.fixed_rows_mut::<3>(10).copy_from(&wd);
        Ok(out)
    }

    fn base_trajectory(&self, base: &BaseMotion) -> BaseTrajectory {
        let mut t = BaseTrajectory::default();
        for i in 0..6 {
            let (q, qd, qdd) = base.point_kinematics(&self.base_b[i]);
            t.q0[i] = q.coords;
            t.qd0[i] = qd;
            t.qdd0[i] = qdd;
        }
        t
    }

    fn fill_output(&self, input: &PlantInput, sig: &Signals, out: &mut PlantOutput) {
        let base = &input.base;
        let r_ub = base.pose.rotation;
        let r_bu = r_ub.inverse();
        out.t = self.step_index as f64 * self.cfg.dt;
        for i in 0..6 {
            let u0 = r_ub * self.units_home_b[i];
            out.acc[i] = sig.units[i].dot(&sig.joint_acc[i]);
            out.acc_fixed[i] = u0.dot(&sig.joint_acc[i]);
        }
        out.coriolis = sig.coriolis;
        out.length = sig.length;
        out.extension = sig.length - self.l_home;
        out.extension_rate = sig.length_rate;
        out.f_b = sig.f_b_total - self.static_base_forces();
        // Pose and twist relative to the base.
        let c = self.x.fixed_rows::<3>(0).into_owned();
        let v = self.x.fixed_rows::<3>(7).into_owned();
        let w = self.x.fixed_rows::<3>(10).into_owned();
        let q_up = UnitQuaternion::new_normalize(quat(&self.x));
        let q_bp = r_bu * q_up;
        let dq = q_bp * self.home_bp.rotation.inverse();
        let o_b = base.pose.translation.vector;
        let c_b = r_bu * (c - o_b);
        out.chi = join(&dq.scaled_axis(), &(c_b - self.home_bp.translation.vector));
        let (wb, vb) = split(&base.twist);
        out.chi_rate = join(
            &(r_bu * (w - wb)),
            &(r_bu * (v - vb - wb.cross(&(c - o_b)))),
        );
    }
}

impl Plant for NonlinearPlant {
    fn dt(&self) -> f64 {
        self.cfg.dt
    }

    fn reset(&mut self) {
        self.x = self.x0;
        self.step_index = 0;
    }

    fn rest_base(&self) -> BaseMotion {
        BaseMotion::stationary(self.cfg.base_rest_u)
    }

    fn step(&mut self, input: &PlantInput, out: &mut PlantOutput) -> Result<(), SimError> {
        let traj = self.base_trajectory(&input.base);
        let mut sig = Signals::default();
        let mut scratch = Signals::default();
        let h = self.h;
        let mut x = self.x;
        let mut k1 = self.eval(&x, 0.0, &traj, input, &mut sig)?;
        self.fill_output(input, &sig, out);
        for n in 0..self.cfg.substeps {
            let tau = n as f64 * h;
            if n > 0 {
                k1 = self.eval(&x, tau, &traj, input, &mut scratch)?;
            }
            let k2 = self.eval(
                &(x + k1 * (0.5 * h)),
                tau + 0.5 * h,
                &traj,
                input,
                &mut scratch,
            )?;
            let k3 = self.eval(
                &(x + k2 * (0.5 * h)),
                tau + 0.5 * h,
                &traj,
                input,
                &mut scratch,
            )?;
            let k4 = self.eval(&(x + k3 * h), tau + h, &traj, input, &mut scratch)?;
            x += (k1 + (k2 + k3) * 2.0 + k4) * (h / 6.0);
            let qn = x.fixed_rows::<4>(3).norm();
            if !(qn > 0.0 && qn.is_finite()) || x.iter().any(|v| !v.is_finite()) {
                return Err(self.diverged(tau + h, "non-finite state"));
            }
            let qv = x.fixed_rows::<4>(3) / qn;
            x.fixed_rows_mut::<4>(3).copy_from(&qv);
        }
        self.x = x;
        self.step_index += 1;
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// `cholesky_solve` gives nalgebra's `Cholesky::new(m)?.solve(rhs)` bit for bit (every
    /// component's bits, signed zeros included) on random symmetric positive definite
    /// matrices over many scales (a perturbed upper triangle, which is never read), and refuses the
    /// same indefinite, singular and NaN matrices.
    #[test]
    fn cholesky_solve_is_nalgebras_bit_for_bit() {
        let mut x = 0x2545_F491_4F6C_DD1Du64;
        let mut next = move || {
            x ^= x << 13;
            x ^= x >> 7;
            x ^= x << 17;
            (x >> 11) as f64 / (1u64 << 53) as f64 - 0.5
        };
        let same = |m: &Matrix6, r: &Vector6| {
            let want = nalgebra::Cholesky::new(*m).map(|c| c.solve(r));
            let got = cholesky_solve(m, r);
            match (want, got) {
                (None, None) => true,
                (Some(w), Some(g)) => w
                    .iter()
                    .zip(g.iter())
                    .all(|(a, b)| a.to_bits() == b.to_bits()),
                _ => false,
            }
        };
        for case in 0..200_000u32 {
            let g = Matrix6::from_fn(|_, _| next());
            let scale = 10f64.powi((case % 13) as i32 - 6);
            let mut m = g * g.transpose() * scale;
            if case % 7 == 0 {
                m += Matrix6::identity() * (next() * 1e-3);
            }
            if case % 11 == 0 {
                m[(0, 3)] = next(); // the upper triangle is never read
            }
            let r = Vector6::from_fn(|_, _| next() * 10f64.powi((case % 5) as i32));
            assert!(same(&m, &r), "case {case}: {m} {r}");
        }
        let r = Vector6::from_fn(|i, _| i as f64 - 2.5);
        for m in [
            Matrix6::zeros(),
            -Matrix6::identity(),
            Matrix6::identity() * f64::NAN,
        ] {
            assert!(same(&m, &r));
            assert!(cholesky_solve(&m, &r).is_none());
        }
        let mut m = Matrix6::identity();
        m[(4, 4)] = 0.0;
        assert!(same(&m, &r) && cholesky_solve(&m, &r).is_none());
        let mut m = Matrix6::identity() * 2.0;
        m[(5, 0)] = -0.0;
        assert!(same(&m, &Vector6::zeros()));
        assert!(same(&m, &(-Vector6::zeros())));
    }
}
