//! Yang, Xu, Wu, Zhu, He, Qin, *Dynamic modeling and control of a 6-DOF micro-vibration
//! simulator*, Mech. Mach. Theory 2016: every number of the paper that flexhex uses, in SI
//! units, in one place.
//!
//! * [`params`]: the structural parameters (Table 1) and mass properties (Table 2).
//! * [`FEM_FIG6_HZ`], [`FEM_FIG6_LABELS`]: the six body modes of the finite element model (Fig. 6).
//! * [`sec5_trajectory`]: the 2 Hz + 5 Hz test trajectory of the co-simulation (Sec. 5, Fig. 8).
//! * [`TABLE3_FREQUENCIES_HZ`], [`TABLE3_AMPLITUDES`], [`table3_trajectory`]: the target
//!   spectrum (Table 3); [`TABLE4_PAPER_PERCENT`]: the paper's tracking differences (Table 4).
//! * [`GAIN_CASES`], [`FINAL_GAIN`], [`LAMBDA`], [`K_R`], [`MODEL_OFFSET`],
//!   [`robust_pi_gains`]: the controller design of Sec. 6.3.
//!
//! The models ([`crate::mvs`]) take these as parameters and never import this module.
//!
//! # Units of Table 3
//!
//! Table 3 heads every column `mm s^-2`, also the angular ones (`A_rx, A_ry, A_rz`), which
//! cannot be right. We read the translational columns in mm/s^2 and the angular columns in
//! rad/s^2: the angular values (0.01-0.02) are then the same size as the angular
//! accelerations of the Sec. 5 trajectory, which the text gives in rad/s^2 (0.01-0.02), and
//! 0.02 rad/s^2 at 10 Hz is a 1 arcsec rotation, the scale of spacecraft micro-vibrations.

use crate::Vector6;
use crate::mvs::control::{GainScaling, RobustPiGains, RobustTerm};
use crate::mvs::spectrum::{CosineComponent, CosineTrajectory};
use crate::mvs::{LengthPolicy, MvsParams};
use nalgebra::Vector3;

/// The values of Yang 2016, Tables 1 and 2, in SI units, with [`LengthPolicy::KeepHeight`]
/// (the joint layout read from them is documented in [`crate::mvs::params`]).
pub fn params() -> MvsParams {
    MvsParams {
        platform_radius: 0.220,
        base_radius: 0.230,
        height: 0.146,
        platform_angle: 10.8_f64.to_radians(),
        base_angle: 120.0_f64.to_radians(),
        rod_length: 0.100,
        actuator_length: 0.15268,
        centroid_height: 0.00172,
        membrane_stiffness: 2.16e4,
        flexure_stiffness: 48.67,
        platform_mass: 19.0,
        platform_inertia: Vector3::new(0.3314, 0.3125, 0.6571),
        rod_mass: 0.068,
        rod_inertia_transverse: 6.1e-5,
        rod_inertia_axial: 1.1e-5,
        actuator_mass: 0.206,
        length_policy: LengthPolicy::KeepHeight,
    }
}

/// The six body modes of the FEM model, Yang 2016 Fig. 6 (a)-(f) (Hz): tilting along y and
/// x (9.06), piston along z (10.2), twist about z (12.88), rolling about x and y (13.69).
pub const FEM_FIG6_HZ: [f64; 6] = [9.06, 9.06, 10.2, 12.88, 13.69, 13.69];

/// The mode descriptions of Fig. 6 (a)-(f), in the order of [`FEM_FIG6_HZ`].
pub const FEM_FIG6_LABELS: [&str; 6] = [
    "tilting along y",
    "tilting along x",
    "piston along z",
    "twist about z",
    "rolling about x",
    "rolling about y",
];

/// Sec. 5 test trajectory: the 2 Hz amplitudes of `q_d''` per axis `[x, y, z, gamma, beta,
/// alpha]` (m/s^2, rad/s^2).
pub const SEC5_AMPLITUDES_2HZ: [f64; 6] = [0.004, 0.001, 0.005, 0.02, 0.01, 0.01];

/// Sec. 5 test trajectory: the 5 Hz amplitudes of `q_d''` per axis (m/s^2, rad/s^2).
pub const SEC5_AMPLITUDES_5HZ: [f64; 6] = [0.004, 0.002, 0.0015, 0.012, 0.014, 0.02];

/// The Sec. 5 co-simulation trajectory (Fig. 8): 2 Hz and 5 Hz on every axis,
/// `q_d1'' = 0.004 cos(4 pi t) + 0.004 cos(10 pi t)` ... (m/s^2, rad/s^2), from rest.
pub fn sec5_trajectory() -> CosineTrajectory {
    let mut components = Vec::with_capacity(12);
    for axis in 0..6 {
        components.push(CosineComponent {
            axis,
            amplitude: SEC5_AMPLITUDES_2HZ[axis],
            frequency_hz: 2.0,
        });
        components.push(CosineComponent {
            axis,
            amplitude: SEC5_AMPLITUDES_5HZ[axis],
            frequency_hz: 5.0,
        });
    }
    CosineTrajectory { components }
}

/// Frequencies of Table 3 (Hz).
pub const TABLE3_FREQUENCIES_HZ: [f64; 3] = [10.0, 50.0, 100.0];

/// Table 3 amplitudes as printed: rows 10, 50, 100 Hz; columns `A_x, A_y, A_z` (mm/s^2) and
/// `A_rx, A_ry, A_rz` (read as rad/s^2, module doc).
pub const TABLE3_AMPLITUDES: [[f64; 6]; 3] = [
    [2.0, 1.0, 1.5, 0.02, 0.01, 0.01],
    [1.2, 1.3, 1.1, 0.015, 0.014, 0.013],
    [1.1, 1.2, 1.0, 0.01, 0.012, 0.014],
];

/// Factors from the printed Table 3 units to SI (mm/s^2 -> m/s^2; rad/s^2 kept).
pub const TABLE3_UNITS_TO_SI: [f64; 6] = [1e-3, 1e-3, 1e-3, 1.0, 1.0, 1.0];

/// The Table 3 target spectrum, all six axes at once, in SI units (module doc), from rest.
pub fn table3_trajectory() -> CosineTrajectory {
    let mut components = Vec::with_capacity(18);
    for (fi, f) in TABLE3_FREQUENCIES_HZ.iter().enumerate() {
        for axis in 0..6 {
            components.push(CosineComponent {
                axis,
                amplitude: TABLE3_AMPLITUDES[fi][axis] * TABLE3_UNITS_TO_SI[axis],
                frequency_hz: *f,
            });
        }
    }
    CosineTrajectory { components }
}

/// Table 4 of the paper: spectrum differences (%) of the ADAMS co-simulation, rows 10, 50,
/// 100 Hz, columns `A_x .. A_rz`.
pub const TABLE4_PAPER_PERCENT: [[f64; 6]; 3] = [
    [1.27, 2.70, 2.84, 0.001, 0.09, 0.18],
    [0.85, 0.54, 0.71, 0.001, 0.02, 0.001],
    [1.37, 0.61, 0.31, 0.001, 0.06, 0.001],
];

/// The three gain cases `K_i = K_P = diag(k)` of Sec. 6.3: `-10` (unstable, Fig. 10), `100`
/// (stable, too large an error, Fig. 11) and the final `6672`.
pub const GAIN_CASES: [f64; 3] = [-10.0, 100.0, 6672.0];

/// The final gain of Sec. 6.3: `K_i = K_P = diag(6672)`.
pub const FINAL_GAIN: f64 = 6672.0;

/// `Lambda = diag(20)` of Sec. 6.3 (1/s).
pub const LAMBDA: f64 = 20.0;

/// `K_r = diag(15)` of Sec. 6.3 (N, N m).
pub const K_R: f64 = 15.0;

/// The offset of the controller model's mass properties and stiffness from the plant's in
/// Sec. 6.3 ("offset by 25 %"), as a fraction.
pub const MODEL_OFFSET: f64 = 0.25;

/// The gains of Sec. 6.3 with `K_i = K_P = diag(k)`, `Lambda = diag(`[`LAMBDA`]`)`,
/// `K_r = diag(`[`K_R`]`)`, the given robust term and gain units.
pub fn robust_pi_gains(k: f64, robust: RobustTerm, scaling: GainScaling) -> RobustPiGains {
    RobustPiGains {
        kp: Vector6::repeat(k),
        ki: Vector6::repeat(k),
        lambda: Vector6::repeat(LAMBDA),
        kr: Vector6::repeat(K_R),
        robust,
        scaling,
    }
}
