//! What a 3-D view of a hexapod draws: the base and payload joint centres, the payload frame,
//! and each natural mode as a rigid payload motion with its strut length changes.
//!
//! A mode `K v = w^2 Mp v` ([`super::JointSpaceModel::modes`]) is a joint-space shape `v`
//! (strut length changes, Chen 2001 eq. 1.9 undamped). The payload moves by
//! `chi = J^-1 v` (`dl = J dchi`, Chen 2001 Sec. 1.2; `[angular; linear]` about the payload
//! centre of mass), and in time `x(t) = Re(phi e^{j w t}) = phi cos(w t)` for the real
//! undamped shape. A joint centre `p` of the payload (in {B}) moves by
//! `dp = theta x (p - c) + T` with `chi = [theta; T]` and `c` the centre of mass. Each shape is
//! scaled so that its largest joint displacement is 1 m (a viewer picks the drawn amplitude).

use super::{JointSpaceModel, ModelError};
use crate::geometry::Hexapod;
use nalgebra::Vector3;

/// One mode as a motion of the drawn hexapod.
#[derive(Debug, Clone, PartialEq)]
pub struct ModeMotion {
    /// Natural frequency (Hz).
    pub frequency_hz: f64,
    /// Payload motion `chi = J^-1 v` `[theta (rad); T (m)]`, scaled so the largest payload
    /// joint displacement is 1 m.
    pub chi: [f64; 6],
    /// Displacement of each payload joint centre in {B} per unit of the scaled shape (m).
    pub joint_motion_b: [[f64; 3]; 6],
    /// Strut length changes `v = J chi` of the scaled shape (m).
    pub strut_dl: [f64; 6],
}

/// The hexapod at home in {B} (m) and its modes.
#[derive(Debug, Clone, PartialEq)]
pub struct Scene {
    /// Name of the hexapod.
    pub name: String,
    /// Base joint centres in {B} (m).
    pub base_b: [[f64; 3]; 6],
    /// Payload joint centres at home in {B} (m).
    pub payload_b: [[f64; 3]; 6],
    /// Payload centre of mass at home in {B} (m): the origin of the payload frame drawn.
    pub com_b: [f64; 3],
    /// Axes of {P} at home in {B} (columns of `^B_P R`: x, y, z).
    pub r_bp: [[f64; 3]; 3],
    /// The six modes, ascending frequency.
    pub modes: Vec<ModeMotion>,
}

fn arr(v: &Vector3<f64>) -> [f64; 3] {
    [v.x, v.y, v.z]
}

/// The scene of `hex` with the modes of its joint-space model.
///
/// # Errors
/// [`ModelError`] from [`JointSpaceModel::new`], the modes, or a singular `J`.
pub fn scene(hex: &Hexapod) -> Result<Scene, ModelError> {
    let model = JointSpaceModel::new(hex)?;
    let modes = model.modes()?;
    let jinv = super::inv("J", &model.jacobian)?;
    let payload = hex.payload_home_b();
    let c = hex.com_home_b();
    let r = hex.home_bp.rotation.to_rotation_matrix();
    let m = r.matrix();
    let mut out = Vec::with_capacity(6);
    for k in 0..6 {
        let v = modes.shapes.column(k).into_owned();
        let chi = jinv * v;
        let disp = |chi: &crate::Vector6| -> [Vector3<f64>; 6] {
            let th = Vector3::new(chi[0], chi[1], chi[2]);
            let t = Vector3::new(chi[3], chi[4], chi[5]);
            std::array::from_fn(|i| th.cross(&(payload[i] - c)) + t)
        };
        let d = disp(&chi);
        let largest = d.iter().map(|x| x.norm()).fold(0.0, f64::max);
        let s = if largest > 0.0 { 1.0 / largest } else { 0.0 };
        let chi_s = chi * s;
        let d = disp(&chi_s);
        let dl = model.jacobian * chi_s;
        out.push(ModeMotion {
            frequency_hz: modes.natural_frequencies_hz[k],
            chi: std::array::from_fn(|i| chi_s[i]),
            joint_motion_b: std::array::from_fn(|i| arr(&d[i])),
            strut_dl: std::array::from_fn(|i| dl[i]),
        });
    }
    Ok(Scene {
        name: hex.name.clone(),
        base_b: std::array::from_fn(|i| arr(&hex.base_b[i].coords)),
        payload_b: std::array::from_fn(|i| arr(&payload[i].coords)),
        com_b: arr(&c.coords),
        r_bp: std::array::from_fn(|j| arr(&m.column(j).into_owned())),
        modes: out,
    })
}
