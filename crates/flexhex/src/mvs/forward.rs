//! Forward dynamics of the 6-MVS: eq. (61) solved for `q''`,
//! `q'' = M(q)^-1 (J_dq^T F_d - C(q, q') q' - K(q) q)`, integrated with the classical
//! fourth-order Runge-Kutta method (fixed step).

use super::kane::{inverse_dynamics, mass_and_bias};
use super::kinematics::Mechanism;
use super::spectrum::Trajectory;
use super::{MvsError, check_finite};
use crate::Vector6;

/// The state `(q, q')` of the simulator (Yang's order; m, rad, m/s, rad/s).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct MvsState {
    /// `q = [x, y, z, gamma, beta, alpha]` from home.
    pub q: Vector6,
    /// `q'`.
    pub qd: Vector6,
}

/// `q''` for actuator forces `F_d` (N) at `(q, q')`: eq. (61) solved by Cholesky.
///
/// # Errors
/// As [`mass_and_bias`]; [`MvsError::Singular`] if `M(q)` is not positive definite;
/// [`MvsError::NonFinite`] for a non-finite force.
#[inline]
pub fn acceleration(
    mech: &Mechanism,
    q: &Vector6,
    qd: &Vector6,
    force: &Vector6,
) -> Result<Vector6, MvsError> {
    check_finite("force", force)?;
    let mb = mass_and_bias(mech, q, qd)?;
    let rhs = mb.j_dq.tr_mul(force) - mb.h;
    solve_spd6(&mb.m, &rhs).ok_or(MvsError::Singular { what: "M(q)" })
}

/// Solve `M x = b` for a symmetric positive definite 6x6 `M` by a Cholesky factorization
/// `M = L L^T` on the stack (reads the lower triangle). `None` if a pivot is not positive.
/// The same arithmetic as a textbook Cholesky-Banachiewicz; agrees with
/// `nalgebra::Cholesky` to round-off (tested), without its generic overhead.
#[inline]
#[allow(clippy::needless_range_loop)] // index loops mirror the textbook algorithm
pub(crate) fn solve_spd6(m: &crate::Matrix6, b: &Vector6) -> Option<Vector6> {
    let mut l = [[0.0f64; 6]; 6];
    for j in 0..6 {
        let mut d = m[(j, j)];
        for k in 0..j {
            d -= l[j][k] * l[j][k];
        }
        if !(d > 0.0) {
            return None;
        }
        let d = d.sqrt();
        l[j][j] = d;
        let inv = 1.0 / d;
        for i in j + 1..6 {
            let mut s = m[(i, j)];
            for k in 0..j {
                s -= l[i][k] * l[j][k];
            }
            l[i][j] = s * inv;
        }
    }
    let mut y = [0.0f64; 6];
    for i in 0..6 {
        let mut s = b[i];
        for k in 0..i {
            s -= l[i][k] * y[k];
        }
        y[i] = s / l[i][i];
    }
    let mut x = Vector6::zeros();
    for i in (0..6).rev() {
        let mut s = y[i];
        for k in i + 1..6 {
            s -= l[k][i] * x[k];
        }
        x[i] = s / l[i][i];
    }
    Some(x)
}

/// One RK4 step of length `dt` from `x` at time `t`; `force(t)` gives `F_d` (N) at the
/// stage times `t`, `t + dt/2`, `t + dt`.
///
/// # Errors
/// As [`acceleration`].
pub fn rk4_step<F: FnMut(f64) -> Vector6>(
    mech: &Mechanism,
    x: &MvsState,
    t: f64,
    dt: f64,
    force: &mut F,
) -> Result<MvsState, MvsError> {
    let f0 = force(t);
    let fm = force(t + 0.5 * dt);
    let f1 = force(t + dt);
    let k1v = acceleration(mech, &x.q, &x.qd, &f0)?;
    let k1q = x.qd;
    let q2 = x.q + k1q * (0.5 * dt);
    let v2 = x.qd + k1v * (0.5 * dt);
    let k2v = acceleration(mech, &q2, &v2, &fm)?;
    let q3 = x.q + v2 * (0.5 * dt);
    let v3 = x.qd + k2v * (0.5 * dt);
    let k3v = acceleration(mech, &q3, &v3, &fm)?;
    let q4 = x.q + v3 * dt;
    let v4 = x.qd + k3v * dt;
    let k4v = acceleration(mech, &q4, &v4, &f1)?;
    Ok(MvsState {
        q: x.q + (k1q + v2 * 2.0 + v3 * 2.0 + v4) * (dt / 6.0),
        qd: x.qd + (k1v + k2v * 2.0 + k3v * 2.0 + k4v) * (dt / 6.0),
    })
}

/// Integrate `steps` RK4 steps of `dt` from `x0` at `t0`, calling `observe(t, &state)` after
/// every step (and once at `t0`). No allocation per step.
///
/// # Errors
/// As [`rk4_step`]; [`MvsError::Parameter`] for a non-positive `dt`;
/// [`MvsError::Diverged`] if the state leaves `|q| < 1` (1 m or 1 rad).
pub fn simulate<F, O>(
    mech: &Mechanism,
    x0: &MvsState,
    t0: f64,
    dt: f64,
    steps: usize,
    mut force: F,
    mut observe: O,
) -> Result<MvsState, MvsError>
where
    F: FnMut(f64) -> Vector6,
    O: FnMut(f64, &MvsState),
{
    if !(dt.is_finite() && dt > 0.0) {
        return Err(MvsError::Parameter {
            name: "dt",
            value: dt,
            reason: "time step must be positive and finite",
        });
    }
    let mut x = *x0;
    observe(t0, &x);
    for k in 0..steps {
        let t = t0 + k as f64 * dt;
        x = rk4_step(mech, &x, t, dt, &mut force)?;
        if !x.q.iter().all(|v| v.abs() < 1.0) {
            return Err(MvsError::Diverged {
                time: t + dt,
                what: "|q| >= 1",
            });
        }
        observe(t + dt, &x);
    }
    Ok(x)
}

/// Result of the Sec. 5 co-simulation: inverse-dynamics forces fed to the forward dynamics.
#[derive(Debug, Clone, PartialEq)]
pub struct Cosimulation {
    /// Force sample times (s).
    pub time: Vec<f64>,
    /// Inverse-dynamics actuator forces `F_d` at those times (N).
    pub forces: Vec<Vector6>,
    /// Desired accelerations `q_d''` (m/s^2, rad/s^2).
    pub desired: Vec<Vector6>,
    /// Accelerations of the forward simulation at the same times.
    pub achieved: Vec<Vector6>,
    /// Per axis, `max_t |achieved - desired|` (m/s^2, rad/s^2).
    pub max_error: Vector6,
    /// Per axis, `max_t |desired|`.
    pub peak: Vector6,
}

impl Cosimulation {
    /// Per axis, `max_error / peak`.
    pub fn relative_error(&self) -> Vector6 {
        self.max_error
            .component_div(&self.peak.map(|p| if p > 0.0 { p } else { 1.0 }))
    }
}

/// The co-simulation of Sec. 5 (Fig. 7-8): compute `F_d` by [`inverse_dynamics`] along the
/// desired trajectory every `force_dt` s over `duration`, feed the forces (linearly
/// interpolated between samples) to the RK4 forward dynamics with step
/// `force_dt / substeps`, starting from the trajectory's initial state, and compare the
/// simulated accelerations with the desired ones at the force sample times.
///
/// # Errors
/// As [`inverse_dynamics`] and [`simulate`]; [`MvsError::Parameter`] for non-positive
/// `duration`, `force_dt` or `substeps == 0`.
pub fn cosimulate<T: Trajectory>(
    mech: &Mechanism,
    traj: &T,
    duration: f64,
    force_dt: f64,
    substeps: usize,
) -> Result<Cosimulation, MvsError> {
    for (name, v) in [("duration", duration), ("force_dt", force_dt)] {
        if !(v.is_finite() && v > 0.0) {
            return Err(MvsError::Parameter {
                name,
                value: v,
                reason: "must be positive and finite",
            });
        }
    }
    if substeps == 0 {
        return Err(MvsError::Parameter {
            name: "substeps",
            value: 0.0,
            reason: "must be at least 1",
        });
    }
    let n = (duration / force_dt).round() as usize;
    let mut time = Vec::with_capacity(n + 1);
    let mut forces = Vec::with_capacity(n + 1);
    let mut desired = Vec::with_capacity(n + 1);
    for k in 0..=n {
        let t = k as f64 * force_dt;
        let r = traj.at(t);
        forces.push(inverse_dynamics(mech, &r.q, &r.qd, &r.qdd)?.force);
        desired.push(r.qdd);
        time.push(t);
    }
    let r0 = traj.at(0.0);
    let mut x = MvsState { q: r0.q, qd: r0.qd };
    let h = force_dt / substeps as f64;
    let mut achieved = Vec::with_capacity(n + 1);
    let mut max_error = Vector6::zeros();
    let mut peak = Vector6::zeros();
    for k in 0..=n {
        let a = acceleration(mech, &x.q, &x.qd, &forces[k])?;
        max_error = max_error.zip_map(&(a - desired[k]), |m, e| m.max(e.abs()));
        peak = peak.zip_map(&desired[k], |m, e| m.max(e.abs()));
        achieved.push(a);
        if k == n {
            break;
        }
        let (f0, f1, t0) = (forces[k], forces[k + 1], time[k]);
        let mut fofh = |t: f64| f0 + (f1 - f0) * ((t - t0) / force_dt);
        for j in 0..substeps {
            x = rk4_step(mech, &x, t0 + j as f64 * h, h, &mut fofh)?;
        }
    }
    Ok(Cosimulation {
        time,
        forces,
        desired,
        achieved,
        max_error,
        peak,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn solve_spd6_matches_nalgebra_cholesky() {
        let m = Mechanism::new(&crate::reference::yang2016::params()).unwrap();
        let q = Vector6::new(1e-3, -2e-3, 1.5e-3, 0.01, -0.02, 0.015);
        let mm = crate::mvs::kane::mass_matrix(&m, &q).unwrap();
        let b = Vector6::new(0.3, -1.0, 2.0, 0.01, -0.02, 0.5);
        let x = solve_spd6(&mm, &b).unwrap();
        let x_ref = mm.cholesky().unwrap().solve(&b);
        assert!((x - x_ref).norm() < 1e-13 * x_ref.norm(), "{x} {x_ref}");
        assert!((mm * x - b).norm() < 1e-12 * b.norm());
        let mut bad = mm;
        bad[(2, 2)] = -1.0;
        assert!(solve_spd6(&bad, &b).is_none());
    }

    #[test]
    fn static_force_gives_static_equilibrium() {
        // Constant forces F = J^-T K q* hold q* at rest.
        let m = Mechanism::new(&crate::reference::yang2016::params()).unwrap();
        let qs = Vector6::new(1e-5, -2e-5, 3e-5, 1e-4, 2e-4, -1e-4);
        let inv = crate::mvs::kane::inverse_dynamics(&m, &qs, &Vector6::zeros(), &Vector6::zeros())
            .unwrap();
        let x0 = MvsState {
            q: qs,
            qd: Vector6::zeros(),
        };
        let x = simulate(&m, &x0, 0.0, 1e-3, 100, |_| inv.force, |_, _| {}).unwrap();
        assert!((x.q - qs).norm() < 1e-12);
    }
}
