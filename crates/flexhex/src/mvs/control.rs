//! Control of the 6-MVS, Yang 2016 eqs. (62)-(79): computed torque with PD feedback
//! (Sec. 6.1) and the CTC-based robust PI controller (Sec. 6.2), run as a sampled-data
//! controller (zero-order hold) on the full nonlinear forward dynamics of
//! [`super::forward`].
//!
//! * **CTC + PD**, eqs. (63), (65): `F_q = M^ u + H^`, `u = q_d'' + K_D e' + K_P e`,
//!   `e = q_d - q`.
//! * **Robust PI**, eqs. (69)-(73): `r = e' + Lambda e`, `q_r' = q_d' + Lambda e`,
//!   `q_r'' = q_d'' + Lambda e'`, `F_q = M^ q_r'' + C^ q_r' + K^ q + K_P r + K_i int r + tau_r`
//!   with `tau_r = K_r sgn(r)` (eq. 73) or, against chattering, the boundary-layer
//!   saturation `tau_r = K_r sat(r / phi)` ([`RobustTerm`]).
//!
//! Hats are the controller's model: a [`Mechanism`] built from parameters offset from the
//! plant's (Sec. 6.3: mass properties and stiffness coefficients +25 %,
//! [`super::params::MvsParams::offset`]). The actuator forces are `F_d = J_dq^-T F_q` with the
//! model's `J_dq` (the geometry is not offset, so it equals the plant's). The controller
//! measures `q, q'` exactly at every sample, holds `F_d` over the sample period, and the plant
//! is integrated by RK4 with `plant_substeps` steps per sample. The integral `int r` is
//! accumulated by the rectangle rule. Gains are diagonal (vectors).
//!
//! # Gain units: a departure from the printed eq. (72)
//!
//! Eq. (72) adds `K_P r + K_i int r` to the generalized force, so `K_P` would be in N s/m
//! (N m s/rad) and `K_i` in N/m ([`GainScaling::Absolute`]). With the printed numbers that
//! reading cannot give the paper's Sec. 6.3: linearized about home (see
//! [`super::linearized`]) each axis has the characteristic polynomial
//! `M s^3 + (M^ Lambda + K_P) s^2 + (K_P Lambda + K_i - E_K) s + K_i Lambda` with
//! `E_K = K^ - K`; with the +25 % model the translational membrane stiffness makes
//! `K_P Lambda + K_i = 2100 < E_K` for `k = 100`, which is unstable, whereas the paper
//! finds it stable. [`GainScaling::ModelInertia`] reads the gains at the acceleration level,
//! as in a computed-torque outer loop: `F_q = F_m + M^(q) (K_P r + K_i int r) + tau_r`
//! (`K_P` in 1/s, `K_i` in 1/s^2; `tau_r` stays a force, `K_r >= |E_EOR|` in N as eq. 73
//! requires). Which reading reproduces Figs. 10-11 and Table 4 is reported by
//! `flexhex reproduce yang2016-gains` (both are kept).

use super::forward::{MvsState, acceleration, rk4_step};
use super::kane::{eq61, mass_and_bias, solve_transpose};
use super::kinematics::Mechanism;
use super::spectrum::Trajectory;
use super::{MvsError, check_finite};
use crate::Vector6;

/// The robustness term `tau_r` of eq. (73).
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum RobustTerm {
    /// `K_r sgn(r)` as printed (eq. 73); chatters at the sample rate in discrete time.
    Sign,
    /// `K_r sat(r_i / phi_i)`: linear with gain `K_r / phi` inside the layer `|r_i| < phi_i`
    /// (m/s or rad/s per axis).
    BoundaryLayer {
        /// Layer widths `phi` (per axis, Yang's order).
        width: Vector6,
    },
}

/// How `K_P` and `K_i` enter the control law (module doc, "Gain units").
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum GainScaling {
    /// As printed in eq. (72): `F_q = F_m + K_P r + K_i int r + tau_r` (`K_P` in N s/m or
    /// N m s/rad, `K_i` in N/m or N m/rad).
    #[default]
    Absolute,
    /// Acceleration-level gains through the model inertia:
    /// `F_q = F_m + M^(q) (K_P r + K_i int r) + tau_r` (`K_P` in 1/s, `K_i` in 1/s^2).
    ModelInertia,
}

/// Gains of the CTC-based robust PI controller (eqs. 69-73), diagonal.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RobustPiGains {
    /// `K_P` (N s/m, N m s/rad; 1/s with [`GainScaling::ModelInertia`]).
    pub kp: Vector6,
    /// `K_i` (N/m, N m/rad; 1/s^2 with [`GainScaling::ModelInertia`]).
    pub ki: Vector6,
    /// `Lambda` (1/s).
    pub lambda: Vector6,
    /// `K_r` (N, N m).
    pub kr: Vector6,
    /// The form of `tau_r`.
    pub robust: RobustTerm,
    /// The units of `K_P`, `K_i`.
    pub scaling: GainScaling,
}

/// The boundary-layer widths `phi_i = K_r,i / (omega_bl M^_ii)`: inside the layer the robust
/// term is a proportional gain `omega_bl M^_ii` on `r_i`, which closes the `r` loop at about
/// `omega_bl` (rad/s) on every axis. `mass` is the model's `M^(0)`. With
/// `omega_bl = Lambda_i` this is the balance condition `K_r / phi = Lambda` of a constant
/// boundary layer (Slotine & Li 1991, Ch. 7, sliding control with a boundary layer): the layer's slope then equals the bandwidth
/// of the sliding surface and leaves the PI design in charge; a much larger `omega_bl` makes
/// the layer's slope dominate `K_P`.
pub fn boundary_layer_widths(kr: &Vector6, mass: &crate::Matrix6, omega_bl: f64) -> Vector6 {
    Vector6::from_fn(|i, _| kr[i] / (omega_bl * mass[(i, i)]))
}

/// Gains of the computed-torque controller with PD feedback (eqs. 63, 65), diagonal.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CtcPdGains {
    /// `K_P` (1/s^2).
    pub kp: Vector6,
    /// `K_D` (1/s).
    pub kd: Vector6,
}

impl CtcPdGains {
    /// Critically damped error dynamics `e'' + 2 w e' + w^2 e = 0` (eq. 66) at `w` rad/s.
    pub fn critically_damped(omega: f64) -> Self {
        CtcPdGains {
            kp: Vector6::repeat(omega * omega),
            kd: Vector6::repeat(2.0 * omega),
        }
    }
}

/// The controller.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Controller {
    /// Computed torque with PD feedback (Sec. 6.1).
    CtcPd(CtcPdGains),
    /// CTC-based robust PI (Sec. 6.2).
    RobustPi(RobustPiGains),
}

/// Sampling and horizon of a closed-loop run.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ClosedLoopConfig {
    /// Controller sample rate (Hz).
    pub sample_rate_hz: f64,
    /// RK4 steps of the plant per sample.
    pub plant_substeps: usize,
    /// Simulated time (s).
    pub duration: f64,
    /// The run is stopped as diverged when any `|q_i|` exceeds this (m or rad).
    pub divergence_bound: f64,
    /// Also evaluate the uncertainty `E_EOR` of eq. (71) at every sample (costs one more
    /// `M, C, K` evaluation of the plant per sample).
    pub track_uncertainty: bool,
}

impl ClosedLoopConfig {
    /// 100 kHz sampling, one plant RK4 step per sample, divergence at 1 mm / 1 mrad.
    pub fn new(duration: f64) -> Self {
        ClosedLoopConfig {
            sample_rate_hz: 100_000.0,
            plant_substeps: 1,
            duration,
            divergence_bound: 1e-3,
            track_uncertainty: false,
        }
    }
}

/// The record of a closed-loop run, one entry per sample.
#[derive(Debug, Clone, PartialEq)]
pub struct ClosedLoopRun {
    /// Sample times (s).
    pub time: Vec<f64>,
    /// Desired accelerations `q_d''` (m/s^2, rad/s^2).
    pub desired: Vec<Vector6>,
    /// Plant accelerations `q''` at the sample instants under the applied force.
    pub achieved: Vec<Vector6>,
    /// Actuator forces `F_d` (N).
    pub force: Vec<Vector6>,
    /// `r = e' + Lambda e` (robust PI) or `e'` (CTC) (m/s, rad/s).
    pub r: Vec<Vector6>,
    /// Time at which the run diverged (state beyond the bound), if it did.
    pub diverged_at: Option<f64>,
    /// Per axis, `max |E_EOR|` (N, N m) when tracked (eq. 71; the paper: 0.8).
    pub max_uncertainty: Option<Vector6>,
}

impl ClosedLoopRun {
    /// Per axis, the first sample time at which `|q'' - q_d''|` exceeds the peak `|q_d''|`
    /// of that axis over the run: when an unstable run visibly departs from its target
    /// (Fig. 10), before the state reaches [`ClosedLoopConfig::divergence_bound`].
    pub fn error_exceeds_peak_at(&self) -> [Option<f64>; 6] {
        let mut peak = Vector6::zeros();
        for d in &self.desired {
            peak = peak.zip_map(d, |m, e| m.max(e.abs()));
        }
        std::array::from_fn(|a| {
            self.time
                .iter()
                .zip(self.desired.iter().zip(&self.achieved))
                .find(|(_, (d, q))| (q[a] - d[a]).abs() > peak[a])
                .map(|(t, _)| *t)
        })
    }

    /// The records of axis `a` from sample `start` on: `(desired, achieved)`.
    pub fn axis(&self, a: usize, start: usize) -> (Vec<f64>, Vec<f64>) {
        let a = a.min(5);
        let s = start.min(self.time.len());
        (
            self.desired[s..].iter().map(|v| v[a]).collect(),
            self.achieved[s..].iter().map(|v| v[a]).collect(),
        )
    }

    /// Per axis, `max |q'' - q_d''| / max |q_d''|` over samples from `start`.
    pub fn relative_error(&self, start: usize) -> Vector6 {
        let mut err = Vector6::zeros();
        let mut peak = Vector6::zeros();
        for (d, a) in self.desired.iter().zip(&self.achieved).skip(start) {
            err = err.zip_map(&(a - d), |m, e| m.max(e.abs()));
            peak = peak.zip_map(d, |m, e| m.max(e.abs()));
        }
        err.component_div(&peak.map(|p| if p > 0.0 { p } else { 1.0 }))
    }
}

/// `sgn(x)`: -1, 0 or 1.
fn sgn(x: f64) -> f64 {
    if x > 0.0 {
        1.0
    } else if x < 0.0 {
        -1.0
    } else {
        0.0
    }
}

fn check_gains(c: &Controller) -> Result<(), MvsError> {
    let vs: Vec<(&'static str, &Vector6)> = match c {
        Controller::CtcPd(g) => vec![("kp", &g.kp), ("kd", &g.kd)],
        Controller::RobustPi(g) => {
            let mut v = vec![
                ("kp", &g.kp),
                ("ki", &g.ki),
                ("lambda", &g.lambda),
                ("kr", &g.kr),
            ];
            if let RobustTerm::BoundaryLayer { width } = &g.robust {
                v.push(("boundary layer width", width));
                for (i, &w) in width.iter().enumerate() {
                    if w.is_nan() || w <= 0.0 {
                        return Err(MvsError::Parameter {
                            name: "boundary layer width",
                            value: width[i],
                            reason: "must be positive",
                        });
                    }
                }
            }
            v
        }
    };
    for (what, v) in vs {
        check_finite(what, v)?;
    }
    Ok(())
}

/// Run `controller` (with model `model`) on the nonlinear `plant` along `traj`, from the
/// trajectory's initial state (module doc). A divergence is not an error: the run stops and
/// reports [`ClosedLoopRun::diverged_at`].
///
/// # Errors
/// [`MvsError::Parameter`] for a bad configuration or gains; the dynamics errors of
/// [`eq61`] / [`rk4_step`] (other than divergence).
pub fn run_closed_loop<T: Trajectory>(
    plant: &Mechanism,
    model: &Mechanism,
    controller: &Controller,
    traj: &T,
    cfg: &ClosedLoopConfig,
) -> Result<ClosedLoopRun, MvsError> {
    check_gains(controller)?;
    for (name, v) in [
        ("sample_rate_hz", cfg.sample_rate_hz),
        ("duration", cfg.duration),
        ("divergence_bound", cfg.divergence_bound),
    ] {
        if !(v.is_finite() && v > 0.0) {
            return Err(MvsError::Parameter {
                name,
                value: v,
                reason: "must be positive and finite",
            });
        }
    }
    if cfg.plant_substeps == 0 {
        return Err(MvsError::Parameter {
            name: "plant_substeps",
            value: 0.0,
            reason: "must be at least 1",
        });
    }
    let ts = 1.0 / cfg.sample_rate_hz;
    let n = (cfg.duration * cfg.sample_rate_hz).round() as usize;
    let h = ts / cfg.plant_substeps as f64;
    let r0 = traj.at(0.0);
    let mut x = MvsState { q: r0.q, qd: r0.qd };
    let mut integral = Vector6::zeros();
    let mut run = ClosedLoopRun {
        time: Vec::with_capacity(n),
        desired: Vec::with_capacity(n),
        achieved: Vec::with_capacity(n),
        force: Vec::with_capacity(n),
        r: Vec::with_capacity(n),
        diverged_at: None,
        max_uncertainty: cfg.track_uncertainty.then(Vector6::zeros),
    };
    for k in 0..n {
        let t = k as f64 * ts;
        if !x.q.iter().all(|v| v.abs() < cfg.divergence_bound) {
            run.diverged_at = Some(t);
            break;
        }
        let rf = traj.at(t);
        let e = rf.q - x.q;
        let ed = rf.qd - x.qd;
        let (fq, r, j_dq) = match controller {
            Controller::CtcPd(g) => {
                let mb = mass_and_bias(model, &x.q, &x.qd)?;
                let u = rf.qdd + g.kd.component_mul(&ed) + g.kp.component_mul(&e);
                (mb.m * u + mb.h, ed, mb.j_dq)
            }
            Controller::RobustPi(g) => {
                let t61 = eq61(model, &x.q, &x.qd)?;
                let r = ed + g.lambda.component_mul(&e);
                let qr_d = rf.qd + g.lambda.component_mul(&e);
                let qr_dd = rf.qdd + g.lambda.component_mul(&ed);
                let fm = t61.m * qr_dd + t61.c * qr_d + t61.elastic;
                let tau = match &g.robust {
                    RobustTerm::Sign => r.zip_map(&g.kr, |ri, k| k * sgn(ri)),
                    RobustTerm::BoundaryLayer { width } => {
                        Vector6::from_fn(|i, _| g.kr[i] * (r[i] / width[i]).clamp(-1.0, 1.0))
                    }
                };
                if let Some(mu) = run.max_uncertainty.as_mut() {
                    let p61 = eq61(plant, &x.q, &x.qd)?;
                    let eeor = (t61.m - p61.m) * qr_dd
                        + (t61.c - p61.c) * qr_d
                        + (t61.elastic - p61.elastic);
                    *mu = mu.zip_map(&eeor, |a, b| a.max(b.abs()));
                }
                let pi = g.kp.component_mul(&r) + g.ki.component_mul(&integral);
                let pi = match g.scaling {
                    GainScaling::Absolute => pi,
                    GainScaling::ModelInertia => t61.m * pi,
                };
                let fq = fm + pi + tau;
                integral += r * ts;
                (fq, r, t61.j_dq)
            }
        };
        let force = solve_transpose(&j_dq, &fq)?;
        let qdd = acceleration(plant, &x.q, &x.qd, &force)?;
        run.time.push(t);
        run.desired.push(rf.qdd);
        run.achieved.push(qdd);
        run.force.push(force);
        run.r.push(r);
        let mut hold = |_t: f64| force;
        let mut ok = true;
        for j in 0..cfg.plant_substeps {
            match rk4_step(plant, &x, t + j as f64 * h, h, &mut hold) {
                Ok(nx) => x = nx,
                Err(MvsError::Unreachable { .. })
                | Err(MvsError::SingularLeg { .. })
                | Err(MvsError::JointSingular { .. })
                | Err(MvsError::Singular { .. }) => {
                    ok = false;
                    break;
                }
                Err(e) => return Err(e),
            }
        }
        if !ok || !x.q.iter().chain(x.qd.iter()).all(|v| v.is_finite()) {
            run.diverged_at = Some(t + ts);
            break;
        }
    }
    Ok(run)
}
