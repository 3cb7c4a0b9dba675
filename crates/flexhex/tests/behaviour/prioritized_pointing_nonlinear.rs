//! Fault-tolerant pointing of the UW hexapod verified in the nonlinear plant (issue 7, "beyond
//! the dissertation"): for each of the six position failures (strut `k` locked) the optimal
//! pointing mapping of [`fault_tolerant_pointing`] (joint displacement per
//! `[theta_x, theta_y]`) turns a small pointing step into strut length changes `dl`, which the
//! nonlinear rigid-body plant (gravity on, the `uw` damping) realizes quasi-statically through
//! the motor forces `f_m = K dl`, ramped smoothly.
//!
//! Why `f_m = K dl`: the struts are force actuators in parallel with springs, so the static
//! equilibrium of the free payload is `J^T (f_m - K (l - l_0)) = 0` (the gravity preload
//! cancels at home, Chen 2001 Sec. 1.2); with `J` invertible this is `l - l_0 = K^-1 f_m = dl`
//! to first order. The locked strut gets `f_m,k = 0`, so its extension stays zero only if the
//! mapping really needs no motion of it.
//!
//! Run with gravity on and off. With gravity on, the preload `K (l_r - l_0)` (about 0.4 mm
//! of spring deflection on 0.41 m struts) adds a geometric stiffness the linear `f_m = K dl`
//! ignores, a residual of order 1e-3 of the command; with gravity off only the second-order
//! geometry is left (order 1e-6). Both are asserted against the 1 % of the issue.
//!
//! The six torque failures are infeasible (the free motion `J^-1 e_k` tilts the pointing
//! axis; asserted in `prioritized_pointing_uw.rs`): there is no mapping to verify.

use flexhex::kinematics;
use flexhex::prioritized::pointing::fault_tolerant_pointing;
use flexhex::prioritized::{Failure, Objective};
use flexhex::reference;
use flexhex::sim::{NonlinearConfig, NonlinearPlant, Plant, PlantInput, PlantOutput};
use flexhex::{Matrix6, Vector6};
use nalgebra::{DVector, Vector3};
use std::f64::consts::PI;

/// Pointing command (rad): `[theta_x, theta_y]`.
const THETA: [f64; 2] = [2e-5, -1e-5];
/// Raised-cosine force ramp duration (s), long against the slowest suspension period
/// (about 1/20 s).
const RAMP_S: f64 = 0.5;
/// Settling time after the ramp (s): the slowest mode decays with time constant
/// `2 / (alpha w^2)` = 0.4 s at 20 Hz, so 1.5 s is almost four time constants.
const SETTLE_S: f64 = 1.5;
/// Window at the end over which the pointing must be steady (s).
const WINDOW_S: f64 = 0.1;

struct Settled {
    chi: Vector6,
    extension: Vector6,
    /// max over the final window of `|theta(t) - theta(end)|` (rad).
    drift: f64,
}

fn realize(plant: &mut NonlinearPlant, k: &Vector6, dl: &Vector6) -> Settled {
    plant.reset();
    let dt = plant.dt();
    let n_ramp = (RAMP_S / dt).round() as usize;
    let n = n_ramp + (SETTLE_S / dt).round() as usize;
    let n_window = (WINDOW_S / dt).round() as usize;
    let f_full = k.component_mul(dl);
    let mut input = PlantInput {
        base: plant.rest_base(),
        ..PlantInput::default()
    };
    let mut out = PlantOutput::default();
    let mut window = Vec::with_capacity(n_window);
    // n + 1 steps: the output of step i is the state after i steps
    for i in 0..=n {
        let s = if i >= n_ramp {
            1.0
        } else {
            0.5 * (1.0 - (PI * i as f64 / n_ramp as f64).cos())
        };
        input.f_m = f_full * s;
        plant.step(&input, &mut out).unwrap();
        if i + n_window > n {
            window.push([out.chi[0], out.chi[1]]);
        }
    }
    let last = [out.chi[0], out.chi[1]];
    let drift = window
        .iter()
        .map(|w| ((w[0] - last[0]).powi(2) + (w[1] - last[1]).powi(2)).sqrt())
        .fold(0.0, f64::max);
    Settled {
        chi: out.chi,
        extension: out.extension,
        drift,
    }
}

#[test]
fn position_failure_mappings_point_in_the_nonlinear_plant() {
    let hex = reference::uw();
    let j: Matrix6 = kinematics::jacobian(&hex, &hex.home_bp).unwrap();
    let jinv = j.try_inverse().unwrap();
    let k = Vector6::from_fn(|i, _| hex.struts[i].stiffness);
    // gravity on (home is the equilibrium, the preload adds geometric stiffness) and off
    let mut plants = [NonlinearConfig::default().gravity_u, Vector3::zeros()].map(|g| {
        let cfg = NonlinearConfig {
            substeps: 2,
            gravity_u: g,
            ..NonlinearConfig::default()
        };
        NonlinearPlant::new(&hex, cfg).unwrap()
    });
    let theta = DVector::from_column_slice(&THETA);
    let size = theta.norm();
    for locked in 0..6 {
        let plan =
            fault_tolerant_pointing(&j, &[Failure::position(locked)], Objective::Joint, None)
                .unwrap();
        assert!(plan.feasibility.is_feasible(), "position:{}", locked + 1);
        let s = plan.strut_mapping.as_ref().unwrap();
        let dl = Vector6::from_iterator((s * &theta).iter().copied());
        assert_eq!(dl[locked], 0.0, "the mapping commands the locked strut");
        for plant in plants.iter_mut() {
            let gravity = plant.config().gravity_u.norm() > 0.0;
            let r = realize(plant, &k, &dl);

            let err = ((r.chi[0] - THETA[0]).powi(2) + (r.chi[1] - THETA[1]).powi(2)).sqrt();
            let ext_max = r.extension.amax();
            let ext_locked = r.extension[locked].abs();
            // the linear prediction of the whole payload motion, secondary DOF included
            let chi_lin = jinv * dl;
            let chi_err = (r.chi - chi_lin).norm() / chi_lin.norm();
            println!(
                "position:{} gravity {gravity}: |dl| max {:.3e} m; theta = [{:.6e}, {:.6e}] rad, error {:.3e} ({:.3e} of command); \
             locked extension {:.3e} m ({:.3e} of max {:.3e} m); final-window drift {:.2e} rad; \
             max |ext - dl| {:.2e} m; |chi - J^-1 dl| / |J^-1 dl| {:.1e}",
                locked + 1,
                dl.amax(),
                r.chi[0],
                r.chi[1],
                err,
                err / size,
                ext_locked,
                ext_locked / ext_max,
                ext_max,
                r.drift,
                (r.extension - dl).amax(),
                chi_err,
            );
            assert!(
                r.drift < 1e-3 * size,
                "position:{}: not settled, drift {:e} rad over the last {WINDOW_S} s",
                locked + 1,
                r.drift
            );
            assert!(
                err < 1e-2 * size,
                "position:{}: pointing error {err:e} rad for a {size:e} rad command",
                locked + 1
            );
            assert!(
                ext_locked < 1e-2 * ext_max,
                "position:{}: locked strut moved {ext_locked:e} m (largest extension {ext_max:e} m)",
                locked + 1
            );
        }
    }
}
