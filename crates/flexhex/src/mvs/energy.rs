//! Energies of the 6-MVS and an independent mass matrix.
//!
//! * Stored energy `V(q) = sum_i [k_e (d_i - d_0)^2 / 2 + k_theta (|Q^si|^2 + |Q^pi|^2) / 2]`
//!   (membranes, eq. 53; flexures, eqs. 47-48).
//! * Kinetic energy of the 13 bodies, `T = sum [m |v_c|^2 / 2 + w . I w / 2]`.
//! * [`mass_matrix_from_energy`]: `M(q)` from `T = q'^T M q' / 2` with every body's velocity
//!   Jacobian obtained by central differences of its *position and orientation* as functions
//!   of `q` (platform centroid and `R(q)` of eq. 2; actuator position `d_i(q) d3_i` of eq. 12;
//!   rod centroid and rod frame `^B_d R Rx(Q1) Ry(Q2)` of eqs. 37-41). It shares no velocity
//!   or Jacobian code with [`super::kane`], so it checks the Kane mass matrix independently.

use super::joints::{LegJoints, lower_angles};
use super::kinematics::{Kinematics, Mechanism, rotation_xyz_fixed};
use super::{MvsError, check_finite};
use crate::{Matrix6, Vector6};
use nalgebra::{Matrix3, Matrix3x6, Vector3};

/// Stored elastic energy `V(q)` (J).
///
/// # Errors
/// As [`Kinematics::new`] and [`LegJoints::new`].
pub fn potential_energy(mech: &Mechanism, q: &Vector6) -> Result<f64, MvsError> {
    let kin = Kinematics::new(mech, q, &Vector6::zeros())?;
    let p = &mech.params;
    let mut v = 0.0;
    for (i, leg) in kin.legs.iter().enumerate() {
        let j = LegJoints::new(mech, i, &kin.platform, leg)?;
        v += 0.5 * p.membrane_stiffness * (leg.d - mech.d0).powi(2) + j.energy(p.flexure_stiffness);
    }
    Ok(v)
}

/// Kinetic energy of the 13 bodies at `(q, q')` (J), from the body velocities of eqs. (6),
/// (17), (20), (21).
///
/// # Errors
/// As [`Kinematics::new`].
pub fn kinetic_energy(mech: &Mechanism, q: &Vector6, qd: &Vector6) -> Result<f64, MvsError> {
    let kin = Kinematics::new(mech, q, qd)?;
    let p = &mech.params;
    let plat = &kin.platform;
    let rho_b = plat.r_bp * mech.rho_c;
    let v_c = plat.t_dot + plat.omega.cross(&rho_b);
    let i_b = plat.r_bp * mech.inertia_p * plat.r_bp.transpose();
    let mut t =
        0.5 * p.platform_mass * v_c.norm_squared() + 0.5 * plat.omega.dot(&(i_b * plat.omega));
    for (i, leg) in kin.legs.iter().enumerate() {
        let d3 = mech.d3(i);
        let v_s = (d3 * leg.d_dot + leg.v_p) * 0.5;
        let i_s = Matrix3::identity() * p.rod_inertia_transverse
            + leg.s3 * leg.s3.transpose() * (p.rod_inertia_axial - p.rod_inertia_transverse);
        t += 0.5 * p.rod_mass * v_s.norm_squared()
            + 0.5 * leg.omega_s.dot(&(i_s * leg.omega_s))
            + 0.5 * p.actuator_mass * leg.d_dot * leg.d_dot;
    }
    Ok(t)
}

/// Total mechanical energy `T + V` (J).
///
/// # Errors
/// As [`kinetic_energy`] and [`potential_energy`].
pub fn total_energy(mech: &Mechanism, q: &Vector6, qd: &Vector6) -> Result<f64, MvsError> {
    Ok(kinetic_energy(mech, q, qd)? + potential_energy(mech, q)?)
}

/// Positions and orientations of the 13 bodies as functions of `q` alone.
struct Bodies {
    platform_c: Vector3<f64>,
    platform_r: Matrix3<f64>,
    actuator: [Vector3<f64>; 6],
    rod_c: [Vector3<f64>; 6],
    rod_r: [Matrix3<f64>; 6],
}

fn bodies(mech: &Mechanism, q: &Vector6) -> Result<Bodies, MvsError> {
    let s = mech.params.rod_length;
    let r = rotation_xyz_fixed(q[3], q[4], q[5]);
    let t = Vector3::new(q[0], q[1], mech.height + q[2]);
    let mut actuator = [Vector3::zeros(); 6];
    let mut rod_c = [Vector3::zeros(); 6];
    let mut rod_r = [Matrix3::zeros(); 6];
    for i in 0..6 {
        let d3 = mech.d3(i);
        let l = t + r * mech.platform_p[i] - mech.base_b[i];
        let a = d3.dot(&l);
        let disc = a * a - l.norm_squared() + s * s;
        if disc.is_nan() || disc < 0.0 {
            return Err(MvsError::Unreachable {
                leg: i + 1,
                discriminant: disc,
            });
        }
        let d = a - disc.sqrt();
        let u = l - d3 * d;
        actuator[i] = mech.base_b[i] + d3 * d;
        rod_c[i] = mech.base_b[i] + d3 * d + u * 0.5;
        rod_r[i] = lower_angles(mech, i, &u)?.1;
    }
    Ok(Bodies {
        platform_c: t + r * mech.rho_c,
        platform_r: r,
        actuator,
        rod_c,
        rod_r,
    })
}

fn vee_skew(m: &Matrix3<f64>) -> Vector3<f64> {
    Vector3::new(
        0.5 * (m[(2, 1)] - m[(1, 2)]),
        0.5 * (m[(0, 2)] - m[(2, 0)]),
        0.5 * (m[(1, 0)] - m[(0, 1)]),
    )
}

/// `M(q)` from the kinetic energy of the 13 bodies with velocity Jacobians by central
/// differences of step `h` (module doc). `h` about `1e-6` gives ~1e-9 relative accuracy.
///
/// # Errors
/// As [`Kinematics::new`]; [`MvsError::Parameter`] for a non-positive step.
pub fn mass_matrix_from_energy(mech: &Mechanism, q: &Vector6, h: f64) -> Result<Matrix6, MvsError> {
    check_finite("q", q)?;
    if !(h.is_finite() && h > 0.0) {
        return Err(MvsError::Parameter {
            name: "h",
            value: h,
            reason: "difference step must be positive and finite",
        });
    }
    let p = &mech.params;
    let b0 = bodies(mech, q)?;
    let mut jv_p = Matrix3x6::zeros();
    let mut jw_p = Matrix3x6::zeros();
    let mut jv_a = [Matrix3x6::zeros(); 6];
    let mut jv_s = [Matrix3x6::zeros(); 6];
    let mut jw_s = [Matrix3x6::zeros(); 6];
    for k in 0..6 {
        let mut qp = *q;
        qp[k] += h;
        let mut qm = *q;
        qm[k] -= h;
        let (bp, bm) = (bodies(mech, &qp)?, bodies(mech, &qm)?);
        let inv2h = 1.0 / (2.0 * h);
        jv_p.set_column(k, &((bp.platform_c - bm.platform_c) * inv2h));
        jw_p.set_column(
            k,
            &vee_skew(&((bp.platform_r - bm.platform_r) * inv2h * b0.platform_r.transpose())),
        );
        for i in 0..6 {
            jv_a[i].set_column(k, &((bp.actuator[i] - bm.actuator[i]) * inv2h));
            jv_s[i].set_column(k, &((bp.rod_c[i] - bm.rod_c[i]) * inv2h));
            jw_s[i].set_column(
                k,
                &vee_skew(&((bp.rod_r[i] - bm.rod_r[i]) * inv2h * b0.rod_r[i].transpose())),
            );
        }
    }
    let i_b = b0.platform_r * mech.inertia_p * b0.platform_r.transpose();
    let mut m = jv_p.tr_mul(&jv_p) * p.platform_mass + jw_p.transpose() * i_b * jw_p;
    let i_rod_body = Matrix3::from_diagonal(&Vector3::new(
        p.rod_inertia_transverse,
        p.rod_inertia_transverse,
        p.rod_inertia_axial,
    ));
    for i in 0..6 {
        let i_rod = b0.rod_r[i] * i_rod_body * b0.rod_r[i].transpose();
        m += jv_a[i].tr_mul(&jv_a[i]) * p.actuator_mass
            + jv_s[i].tr_mul(&jv_s[i]) * p.rod_mass
            + jw_s[i].transpose() * i_rod * jw_s[i];
    }
    Ok(m)
}
