//! # flexhex
//!
//! Flexure-jointed hexapods (Stewart platforms) for precision vibration isolation,
//! pointing and micro-vibration simulation: the joint-space dynamics, static decoupling
//! into six SISO channels, identification of the joint-space mass-inertia matrix, decoupled
//! control and robustness analysis, prioritized and fault-tolerant manipulation, and the
//! 6-DOF micro-vibration simulator.
//!
//! The library does no IO: no files, no printing, no plotting. Three crates sit on it:
//! `flexhex-io` (every file format flexhex reads or writes: hexapod TOML, recordings, MAT,
//! FMU, JSON, SVG, HTML), the `flexhex` command line (`flexhex-cli`: flags, progress, tables)
//! and the Python package (`flexhex-py`). Experiments are library functions
//! ([`scenario`]): `run(&Options, &dyn Progress) -> Result<Outcome, ScenarioError>`.
//!
//! ## Sources
//!
//! | cite as | document |
//! | --- | --- |
//! | Chen & McInroy, eq. (N) | Chen & McInroy, *Decoupled Control of Flexure Jointed Hexapods Using Estimated Joint-Space Mass-Inertia Matrix*, IEEE TCST |
//! | Chen 2001, eq. (c.N) | Y. Chen, *Decoupling Control of Flexure Jointed Hexapods*, PhD dissertation, U. Wyoming, 2001 |
//! | Yang 2016, eq. (N) | Yang, Xu, Wu, Zhu, He, Qin, *Dynamic modeling and control of a 6-DOF micro-vibration simulator*, Mech. Mach. Theory 2016 |
//!
//! ## Notation
//!
//! | symbol | meaning | code |
//! | --- | --- | --- |
//! | {U}, {B}, {P} | inertial, base, payload frames | suffix `_u`, `_b`, `_p` (`p_b`: a point in {B}) |
//! | `r_bp` | rotation {P} -> {B} | `Rotation3<f64>` |
//! | `x_bp` | pose of {P} in {B} | `Isometry3<f64>` ([`spatial::Pose`]) |
//! | chi | payload motion `[theta_x, theta_y, theta_z, T_x, T_y, T_z]` (Chen 2001 eq. 1.12) | [`Vector6`], `[angular; linear]` |
//! | wrench | `[torque; force]` | [`Vector6`] |
//! | J | strut Jacobian, `dl = J dchi`; strut forces f give the payload wrench `J^T f` | [`Matrix6`] |
//! | Mp, Mq, Ms | joint-space mass-inertia matrices (Chen 2001 eqs. 1.10-1.11), strut moving mass | [`Matrix6`] |
//! | B, K | strut damping, stiffness (diagonal) | [`Matrix6`] |
//! | p_s, q_s | payload/base attachment points projected on the struts (eqs. 1.3-1.5) | [`Vector6`] |
//! | f_m, f_b | motor forces, base forces (N) | [`Vector6`] |
//!
//! Units are SI everywhere (m, kg, s, N, rad); a name ending in `_hz` is in hertz. Struts are
//! numbered 1..6 in documents and output, 0..5 in code.
#![deny(missing_docs)]
// `!(x > 0.0)` is used on purpose: it also rejects NaN.
#![allow(clippy::neg_cmp_op_on_partial_ord)]
#![warn(clippy::unwrap_used, clippy::expect_used)]
#![cfg_attr(test, allow(clippy::unwrap_used, clippy::expect_used))]

pub mod analysis;
pub mod control;
pub mod data;
pub mod decouple;
pub mod frf;
pub mod geometry;
pub mod identify;
pub mod kinematics;
pub mod linalg;
pub mod lti;
pub mod model;
pub mod mvs;
pub mod prioritized;
pub mod reference;
pub mod scenario;
pub mod signal;
pub mod sim;
pub mod spatial;

/// A 6x6 real matrix (joint-space and Cartesian quantities).
pub type Matrix6 = nalgebra::Matrix6<f64>;
/// A 6-vector (joint-space quantities, spatial vectors `[angular; linear]`).
pub type Vector6 = nalgebra::Vector6<f64>;
