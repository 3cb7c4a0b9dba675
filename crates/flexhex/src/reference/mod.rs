//! Hexapods and data from the papers, one cited function each. Inch figures are converted
//! to SI here, once.
//!
//! Shared by tests, examples, benches and the command line's presets.

pub mod yang2016;

use crate::Matrix6;
use crate::geometry::{CubicDesign, Hexapod, RigidBody, Strut, cubic_layout};
use nalgebra::{Matrix3, Point3, Vector3};

/// One inch in metres.
pub const INCH: f64 = 0.0254;

/// UW hexapod strut length = cube edge, 16 in (Chen & McInroy, Appendix: `L = 16` inches).
pub const UW_STRUT_LENGTH: f64 = 16.0 * INCH;

/// UW strut stroke, +-0.025 in (Chen & McInroy Sec. V and Appendix).
pub const UW_STROKE: f64 = 0.025 * INCH;

/// UW payload mass (kg). Our reconstruction (see [`uw_design`]).
pub const UW_PAYLOAD_MASS: f64 = 12.031;

/// UW payload isotropic inertia about its centre of mass (kg m^2). Our reconstruction.
pub const UW_PAYLOAD_INERTIA: f64 = 0.26484;

/// UW centre of mass height above the cube centre (m). Our reconstruction.
pub const UW_COM_HEIGHT: f64 = 0.01209;

/// UW strut moving mass (kg). Our reconstruction.
pub const UW_STRUT_MASS: f64 = 0.4706;

/// UW strut axial stiffness (N/m): suspension modes from about 20 to 45 Hz; the full
/// stroke then takes `k S` = 63.5 N, within a voice coil's reach.
pub const UW_STIFFNESS: f64 = 1.0e5;

/// UW proportional damping `B = alpha K` (s): about 2 % modal damping at the first mode.
pub const UW_ALPHA: f64 = 3.2e-4;

/// The UW hexapod's design parameters (Chen & McInroy Sec. V and Appendix; Chen 2001
/// Sec. 1.1 and 3.4).
///
/// Cubic, strut length = cube edge = 16 in, body diagonal vertical, base joints at
/// `z = -0.1173 m` and payload joints at `z = +0.1173 m` on a circle of radius 0.332 m, the
/// payload triangle turned 60 degrees, struts in parallel pairs (1,4), (2,5), (3,6), struts 1
/// and 2 sharing a payload joint. The papers do not print the payload data; the set used
/// here (payload 12.031 kg with its centre of mass on the vertical axis 12.09 mm above the
/// cube centre, isotropic inertia 0.26484 kg m^2 about it, strut moving mass 0.4706 kg) is our
/// reconstruction, chosen so that `Mp` reproduces the matrix printed in Chen 2001 Sec. 3.4
/// ([`chen2001_mp`]) to within 0.001 in every entry, with the strut numbering of
/// [`crate::geometry::cubic_hexapod`] and no relabelling.
pub fn uw_design() -> CubicDesign {
    let strut = Strut {
        moving_mass: UW_STRUT_MASS,
        stiffness: UW_STIFFNESS,
        damping: UW_ALPHA * UW_STIFFNESS,
    };
    CubicDesign {
        name: "uw".into(),
        edge: UW_STRUT_LENGTH,
        strut_length: UW_STRUT_LENGTH,
        phi0: 0.0,
        com_from_centre: Vector3::new(0.0, 0.0, UW_COM_HEIGHT),
        payload: RigidBody {
            mass: UW_PAYLOAD_MASS,
            inertia_c: Matrix3::identity() * UW_PAYLOAD_INERTIA,
        },
        struts: [strut; 6],
    }
}

fn from_design(d: &CubicDesign) -> Hexapod {
    let (base, top) = cubic_layout(d.edge, d.strut_length, d.phi0);
    Hexapod::assemble(
        d.name.clone(),
        base,
        top,
        Point3::from(d.com_from_centre),
        d.payload,
        d.struts,
    )
}

/// The UW hexapod (preset `uw`): [`uw_design`] built.
pub fn uw() -> Hexapod {
    from_design(&uw_design())
}

/// The UW geometry with the payload centre of mass at the cube centre (preset `cubic`):
/// `J^T J` is diagonal at home, the condition of McInroy & Hamann's decoupling
/// (Chen 2001 Sec. 2.1).
pub fn cubic() -> Hexapod {
    let mut d = uw_design();
    d.name = "cubic".into();
    d.com_from_centre = Vector3::zeros();
    from_design(&d)
}

/// The joint-space mass-inertia matrix of the UW hexapod printed in Chen 2001 Sec. 3.4
/// ("calculated from the real design parameters", kg), struts 1..6.
pub fn chen2001_mp() -> Matrix6 {
    Matrix6::from_row_slice(&[
        4.688, 0.198, -0.404, 1.798, -0.405, 0.611, //
        0.198, 4.688, 0.611, -0.405, 1.798, -0.404, //
        -0.404, 0.611, 4.688, 0.198, -0.404, 1.798, //
        1.798, -0.405, 0.198, 4.688, 0.611, -0.404, //
        -0.405, 1.798, -0.404, 0.611, 4.688, 0.198, //
        0.611, -0.404, 1.798, -0.404, 0.198, 4.688,
    ])
}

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
        let v = hex.validate().unwrap();
        assert!(v.warnings.iter().any(|w| w.contains("triangle inequality")));
        for l in hex.home_lengths() {
            assert!((l - 0.25268).abs() < 0.5e-3, "{l}");
        }
    }
}
