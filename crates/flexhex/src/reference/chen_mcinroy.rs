//! Chen & McInroy, *Decoupled Control of Flexure Jointed Hexapods Using Estimated Joint-Space
//! Mass-Inertia Matrix* (IEEE TCST): the UW hexapod (Sec. V and Appendix), its constants,
//! the `cubic` variant and the UW measurement chain. Inch figures are converted to SI here.

use super::INCH;
use crate::geometry::{CubicDesign, Hexapod, RigidBody, Strut, cubic_layout};
use crate::sim::ChainConfig;
use nalgebra::{Matrix3, Point3, Vector3};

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
/// ([`super::chen2001_mp`]) to within 0.001 in every entry, with the strut numbering of
/// [`crate::geometry::cubic_hexapod`] and no relabelling.
pub fn uw_design() -> CubicDesign {
    let strut = Strut {
        moving_mass: UW_STRUT_MASS,
        stiffness: UW_STIFFNESS,
        damping: UW_ALPHA * UW_STIFFNESS,
        joints: crate::geometry::FlexureJoints::default(),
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

/// The measurement chain of the UW experiment (Chen & McInroy Sec. V: 16-bit converters,
/// 5 kHz) with the UW strut stroke [`UW_STROKE`]; ranges and noise levels as documented on
/// [`ChainConfig::new`] (our choice for the `uw` preset).
pub fn uw_chain() -> ChainConfig {
    ChainConfig::new(UW_STROKE)
}
