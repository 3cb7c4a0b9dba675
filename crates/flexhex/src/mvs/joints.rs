//! Flexure joint angles, Yang 2016 eqs. (37)-(45), their gradients with respect to `q`, and
//! the elastic generalized forces they produce (eqs. 47-53).
//!
//! * Lower (Hooke-like) joint, eqs. (37)-(41): with `A = ^B_d R^T (l_BP - d d3) = ^B_d R^T u`,
//!   `A = Rx(Q1) Ry(Q2) [0, 0, s]`, so `Q1 = atan2(-A2, A3)`, `Q2 = asin(A1 / s)`; the rod frame
//!   is `^B_s R = ^B_d R Rx(Q1) Ry(Q2)`.
//! * Upper (three-axis) joint, eqs. (42)-(45): `B = ^B_s R^T ^B_P R ^P_s* R = Rx(Q1) Ry(Q2)
//!   Rz(Q3)` (eq. 43), so `Q1 = atan2(-B23, B33)`, `Q2 = asin(B13)`, `Q3 = atan2(-B12, B11)`
//!   (eq. 45). The installation frame `s*` is the `d` frame at home (`^P_s* R = ^B_d R`), so
//!   every angle is zero at home.
//!
//! Gradients: `dQ^s/dq = (dQ/dA) ^B_d R^T J_u`; the rod's angular velocity implied by the
//! Hooke joint is `^B_d R (Q1' x + Q2' Rx(Q1) y)` (axes `c_1`, `m_2` of eq. 49); the upper
//! angles follow from `G(Q) Q^p' = ^B_s R^T (omega - omega_rod)` with
//! `G = [x, Rx(Q1) y, Rx(Q1) Ry(Q2) z]` (the axes `c_1, m_2, n_3` of eqs. 50-51).

use super::MvsError;
use super::kinematics::{LegKinematics, Mechanism, PlatformKinematics};
use nalgebra::{Matrix2x3, Matrix2x6, Matrix3, Matrix3x2, Matrix3x6, Vector2, Vector3};

/// Angles and gradients of the two flexures of one leg.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LegJoints {
    /// `[Q1^si, Q2^si]`: lower joint angles (rad), eq. (41).
    pub lower: Vector2<f64>,
    /// `d lower / dq` (2x6, 1/m and rad/rad).
    pub lower_grad: Matrix2x6<f64>,
    /// `[Q1^pi, Q2^pi, Q3^pi]`: upper joint angles (rad), eq. (45).
    pub upper: Vector3<f64>,
    /// `d upper / dq` (3x6).
    pub upper_grad: Matrix3x6<f64>,
    /// `^B_s R`: orientation of the rod frame (z along the rod).
    pub r_rod: Matrix3<f64>,
}

fn rx(a: f64) -> Matrix3<f64> {
    let (s, c) = a.sin_cos();
    Matrix3::new(1.0, 0.0, 0.0, 0.0, c, -s, 0.0, s, c)
}

fn ry(a: f64) -> Matrix3<f64> {
    let (s, c) = a.sin_cos();
    Matrix3::new(c, 0.0, s, 0.0, 1.0, 0.0, -s, 0.0, c)
}

fn asin_checked(x: f64, leg: usize, joint: &'static str) -> Result<f64, MvsError> {
    if x.is_nan() || x.abs() >= 1.0 - 1e-12 {
        return Err(MvsError::JointSingular {
            leg,
            joint,
            angle: x.clamp(-1.0, 1.0).asin(),
        });
    }
    Ok(x.asin())
}

/// Lower joint angles `[Q1, Q2]` (eq. 41) and the rod frame `^B_s R` from the rod vector `u`.
///
/// # Errors
/// [`MvsError::JointSingular`] at `|Q2| = pi/2`.
pub fn lower_angles(
    mech: &Mechanism,
    i: usize,
    u: &Vector3<f64>,
) -> Result<(Vector2<f64>, Matrix3<f64>), MvsError> {
    let s = mech.params.rod_length;
    let a = mech.r_d[i].transpose() * u;
    let q1 = (-a.y).atan2(a.z);
    let q2 = asin_checked(a.x / s, i + 1, "lower")?;
    Ok((Vector2::new(q1, q2), mech.r_d[i] * rx(q1) * ry(q2)))
}

/// Upper joint angles `[Q1, Q2, Q3]` (eq. 45) from the rod frame and the platform rotation.
///
/// # Errors
/// [`MvsError::JointSingular`] at `|Q2| = pi/2`.
pub fn upper_angles(
    mech: &Mechanism,
    i: usize,
    r_rod: &Matrix3<f64>,
    r_bp: &Matrix3<f64>,
) -> Result<Vector3<f64>, MvsError> {
    let b = r_rod.transpose() * r_bp * mech.r_d[i];
    let q1 = (-b[(1, 2)]).atan2(b[(2, 2)]);
    let q2 = asin_checked(b[(0, 2)], i + 1, "upper")?;
    let q3 = (-b[(0, 1)]).atan2(b[(0, 0)]);
    Ok(Vector3::new(q1, q2, q3))
}

impl LegJoints {
    /// Angles and gradients of leg `i` (0-based).
    ///
    /// # Errors
    /// [`MvsError::JointSingular`] at a `|Q2| = pi/2` singularity.
    pub fn new(
        mech: &Mechanism,
        i: usize,
        plat: &PlatformKinematics,
        leg: &LegKinematics,
    ) -> Result<Self, MvsError> {
        let s = mech.params.rod_length;
        let r_d = &mech.r_d[i];
        let a = r_d.transpose() * leg.u;
        let (lower, r_rod) = lower_angles(mech, i, &leg.u)?;
        let n23 = a.y * a.y + a.z * a.z;
        let c2s = (s * s - a.x * a.x).max(n23).sqrt();
        let dq_da = Matrix2x3::new(0.0, -a.z / n23, a.y / n23, 1.0 / c2s, 0.0, 0.0);
        let lower_grad = (dq_da * r_d.transpose()) * leg.j_u;
        // Rod angular velocity from the Hooke joint rates: R_d [x, Rx(Q1) y] Q^s'.
        let (s1, c1) = lower.x.sin_cos();
        let h = r_d * Matrix3x2::new(1.0, 0.0, 0.0, c1, 0.0, s1);
        let j_w_rod = h * lower_grad;
        let upper = upper_angles(mech, i, &r_rod, &plat.r_bp)?;
        let (t1, k1) = upper.x.sin_cos();
        let (t2, k2) = upper.y.sin_cos();
        // G^-1 for G = [x, Rx(Q1) y, Rx(Q1) Ry(Q2) z].
        let g_inv = Matrix3::new(
            1.0,
            t1 * t2 / k2,
            -k1 * t2 / k2,
            0.0,
            k1,
            t1,
            0.0,
            -t1 / k2,
            k1 / k2,
        );
        let mut j_rel = -j_w_rod;
        {
            let mut blk = j_rel.fixed_view_mut::<3, 3>(0, 3);
            blk += plat.e;
        }
        let upper_grad = (g_inv * r_rod.transpose()) * j_rel;
        Ok(LegJoints {
            lower,
            lower_grad,
            upper,
            upper_grad,
            r_rod,
        })
    }

    /// Stored flexure energy of this leg: `k_theta (|Q^s|^2 + |Q^p|^2) / 2` (J).
    pub fn energy(&self, k_theta: f64) -> f64 {
        0.5 * k_theta * (self.lower.norm_squared() + self.upper.norm_squared())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::Vector6;
    use crate::mvs::kinematics::Kinematics;

    fn angles(m: &Mechanism, q: &Vector6) -> [f64; 30] {
        let k = Kinematics::new(m, q, &Vector6::zeros()).unwrap();
        let mut out = [0.0; 30];
        for i in 0..6 {
            let j = LegJoints::new(m, i, &k.platform, &k.legs[i]).unwrap();
            out[5 * i] = j.lower.x;
            out[5 * i + 1] = j.lower.y;
            out[5 * i + 2] = j.upper.x;
            out[5 * i + 3] = j.upper.y;
            out[5 * i + 4] = j.upper.z;
        }
        out
    }

    #[test]
    fn zero_at_home_and_gradients_match_differences() {
        let m = Mechanism::new(&crate::reference::yang2016::params()).unwrap();
        assert!(
            angles(&m, &Vector6::zeros())
                .iter()
                .all(|a| a.abs() < 1e-14)
        );
        let q = Vector6::new(2e-3, -1e-3, 1e-3, 0.02, -0.01, 0.03);
        let k = Kinematics::new(&m, &q, &Vector6::zeros()).unwrap();
        let h = 1e-7;
        for j in 0..6 {
            let mut qp = q;
            qp[j] += h;
            let mut qm = q;
            qm[j] -= h;
            let (ap, am) = (angles(&m, &qp), angles(&m, &qm));
            for i in 0..6 {
                let lj = LegJoints::new(&m, i, &k.platform, &k.legs[i]).unwrap();
                for r in 0..2 {
                    let fd = (ap[5 * i + r] - am[5 * i + r]) / (2.0 * h);
                    assert!(
                        (lj.lower_grad[(r, j)] - fd).abs() < 1e-6,
                        "lower {i} {r} {j}"
                    );
                }
                for r in 0..3 {
                    let fd = (ap[5 * i + 2 + r] - am[5 * i + 2 + r]) / (2.0 * h);
                    assert!(
                        (lj.upper_grad[(r, j)] - fd).abs() < 1e-6,
                        "upper {i} {r} {j}"
                    );
                }
            }
        }
    }
}
