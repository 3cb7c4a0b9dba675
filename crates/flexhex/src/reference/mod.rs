//! Hexapods and data from the papers, one file per paper. Inch figures are converted to SI
//! here, once. This module sits above the models: geometry, kinematics, model, sim, mvs,
//! control, identify, decouple, frf and lti take parameters and never import it.
//!
//! | file | paper | what |
//! | --- | --- | --- |
//! | [`chen_mcinroy`] | Chen & McInroy (IEEE TCST) | the UW hexapod and its constants, `cubic`, the UW measurement chain |
//! | [`chen2001`] | Chen 2001 (dissertation) | `Mp` of Sec. 3.4, the 2 x 2 identification example of Sec. 3.4 |
//! | [`yang2016`] | Yang 2016 (Mech. Mach. Theory) | the 6-MVS parameters (Tables 1-2), Fig. 6 FEM modes, Sec. 5 trajectory, Table 3 spectrum, Table 4, the Sec. 6.3 gains |
//!
//! The Chen files are re-exported here (`reference::uw()`, `reference::UW_STROKE`, ...);
//! Yang 2016's data is used through its module (`reference::yang2016::params()`).
//! Shared by tests, examples, benches and the command line's presets.

use crate::geometry::{FlexureJoints, Hexapod, RigidBody, Strut};
use nalgebra::{Matrix3, Point3};

pub mod chen2001;
pub mod chen_mcinroy;
pub mod yang2016;

pub use chen_mcinroy::*;
pub use chen2001::*;

/// One inch in metres.
pub const INCH: f64 = 0.0254;

/// The micro-vibration simulator of Yang 2016 (Tables 1-2) as a joint-space hexapod (preset
/// `mvs`): base joints at the actuator line origins, payload joints at the upper flexures
/// (our reading of the layout is in [`crate::mvs::params`]), the platform (19 kg, Table 2
/// inertia about its centroid `Z_cm` above the upper-joint plane), strut moving mass =
/// actuator + rod mass, axial stiffness = membrane stiffness `k_e`, no damping (the paper gives
/// none). The flexures' rotational stiffness and the rods' transverse inertia are not in this
/// joint-space approximation; the full model is [`crate::mvs`]. The home leg length is
/// `|P_i - B_i|` = 252.968 mm, within 0.3 mm of `d0 + s` = 252.68 mm. Table 2's inertia violates
/// the triangle inequality: validation warns.
///
/// `None` if the Table 1 geometry cannot be laid out (it can: a test checks it).
pub fn mvs() -> Option<Hexapod> {
    let p = yang2016::params();
    let g = p.joint_points_home().ok()?;
    let com = Point3::new(0.0, 0.0, g.height + p.centroid_height);
    let strut = Strut {
        moving_mass: p.actuator_mass + p.rod_mass,
        stiffness: p.membrane_stiffness,
        damping: 0.0,
        joints: FlexureJoints::default(),
    };
    Some(Hexapod::assemble(
        "mvs",
        g.base_b,
        g.platform_b,
        com,
        RigidBody {
            mass: p.platform_mass,
            inertia_c: Matrix3::from_diagonal(&p.platform_inertia),
        },
        [strut; 6],
    ))
}

/// Names of the built-in presets.
pub const PRESETS: &[&str] = &["uw", "cubic", "mvs"];

/// A built-in preset by name.
pub fn preset(name: &str) -> Option<Hexapod> {
    match name {
        "uw" => Some(uw()),
        "cubic" => Some(cubic()),
        "mvs" => mvs(),
        _ => None,
    }
}

#[cfg(test)]
mod tests {
    #[test]
    fn mvs_home_legs_match_d0_plus_s_within_half_a_millimetre() {
        let hex = super::mvs().unwrap();
        let v = crate::kinematics::validate(&hex).unwrap();
        assert!(
            v.warnings
                .iter()
                .any(|w| w.to_string().contains("triangle inequality"))
        );
        for l in hex.home_lengths() {
            assert!((l - 0.25268).abs() < 0.5e-3, "{l}");
        }
    }
}
