//! Hexapod geometry: attachment points, struts, payload rigid body, and validation.
//!
//! A [`Hexapod`] follows Chen 2001 Sec. 1.2: the payload frame {P} has its origin at the
//! payload's centre of mass, the base frame {B} is attached to the base. Six struts join base
//! joint `q_i` (in {B}) to payload joint `p_i` (in {P}); each strut has a moving mass
//! (`Ms`), an axial stiffness (`K`) and an axial damping (`B`), all diagonal.
//!
//! Struts are numbered 1..6 in documents and messages, 0..5 in code.

mod cubic;

pub(crate) use cubic::cubic_layout;
pub use cubic::{CubicDesign, cubic_hexapod};

use crate::spatial::Pose;
use nalgebra::{Matrix3, Point3, Vector3};

/// Errors of hexapod validation (geometry, masses, stiffnesses).
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum GeometryError {
    /// A parameter is NaN or infinite.
    #[error("{field} is not finite ({value})")]
    NonFinite {
        /// The parameter, e.g. `base joint 3 (y)` or `strut 2 stiffness`.
        field: String,
        /// Its value.
        value: f64,
    },
    /// A parameter that must be positive (or non-negative) is not.
    #[error("{field} must be {requirement}, got {value}")]
    OutOfRange {
        /// The parameter.
        field: String,
        /// What it must be (`positive`, `non-negative`).
        requirement: &'static str,
        /// Its value.
        value: f64,
    },
    /// A joint coordinate exceeds [`MAX_COORDINATE`] in magnitude: squared lengths, the
    /// Jacobian and `Mp` would overflow into infinity or NaN far from the cause.
    #[error("{field} = {value:e} m exceeds the largest joint coordinate {limit:e} m in magnitude")]
    TooLarge {
        /// The coordinate, e.g. `payload joint 1 (x)`.
        field: String,
        /// Its value (m).
        value: f64,
        /// The limit, [`MAX_COORDINATE`] (m).
        limit: f64,
    },
    /// A strut has (nearly) zero length: its two joints coincide.
    #[error("strut {strut}: base and payload joints coincide (length {length:e} m)")]
    ZeroLengthStrut {
        /// Strut number (1..6).
        strut: usize,
        /// Its length at home (m).
        length: f64,
    },
    /// All base (or payload) joints lie on one line: the Jacobian is singular.
    #[error(
        "the {which} joints are collinear (spread across the line {spread:e} m): singular geometry"
    )]
    Collinear {
        /// `base` or `payload`.
        which: &'static str,
        /// The largest distance of a joint from the best-fit line (m).
        spread: f64,
    },
    /// The payload inertia tensor is not symmetric.
    #[error("payload inertia is not symmetric: |I - I^T| = {asymmetry:e} kg m^2")]
    InertiaAsymmetric {
        /// Largest asymmetric entry.
        asymmetry: f64,
    },
    /// The payload inertia tensor is not positive definite.
    #[error(
        "payload inertia is not positive definite: smallest principal moment {min_moment:e} kg m^2"
    )]
    InertiaNotPositive {
        /// Smallest eigenvalue.
        min_moment: f64,
    },
    /// The strut Jacobian at home is singular.
    #[error("singular geometry: the strut Jacobian at home has condition number {condition:e}")]
    SingularJacobian {
        /// Its 2-norm condition number.
        condition: f64,
    },
}

/// One strut's axial properties (Chen 2001 Sec. 1.2: diagonal entries of Ms, K, B).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Strut {
    /// Moving mass along the strut axis (kg), an entry of `Ms`.
    pub moving_mass: f64,
    /// Axial stiffness (N/m), an entry of `K`.
    pub stiffness: f64,
    /// Axial damping (N s/m), an entry of `B`.
    pub damping: f64,
    /// Rotational stiffness of the strut's two flexure joints (all zero: ideal spherical
    /// joints, the model of Chen 2001). See [`crate::model::joint_cartesian_stiffness`].
    pub joints: FlexureJoints,
}

/// Rotational stiffness of the two flexure joints of one strut (N m/rad), as in Dehaeze's
/// flexible-joint study of the nano-hexapod: bending resists the rotation of the strut axis
/// relative to the body the joint is fixed to, torsion the rotation about the strut axis. The
/// default (all zero) is an ideal spherical joint at each end.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct FlexureJoints {
    /// Bending stiffness of the base joint (N m/rad).
    pub bending_base: f64,
    /// Bending stiffness of the payload (top) joint (N m/rad).
    pub bending_top: f64,
    /// Torsion stiffness of the base joint about the strut axis (N m/rad).
    pub torsion_base: f64,
    /// Torsion stiffness of the payload (top) joint about the strut axis (N m/rad).
    pub torsion_top: f64,
}

impl FlexureJoints {
    /// The same bending stiffness `kb` and torsion stiffness `kt` at both ends (N m/rad).
    pub fn symmetric(kb: f64, kt: f64) -> Self {
        Self {
            bending_base: kb,
            bending_top: kb,
            torsion_base: kt,
            torsion_top: kt,
        }
    }

    /// True when every joint stiffness is zero (ideal spherical joints).
    pub fn is_zero(&self) -> bool {
        self.bending_base == 0.0
            && self.bending_top == 0.0
            && self.torsion_base == 0.0
            && self.torsion_top == 0.0
    }

    /// The torsion stiffness of the two joints in series (N m/rad), `kt_b kt_t / (kt_b +
    /// kt_t)`: the massless strut turns freely about its axis, so torsion resists the
    /// payload's rotation relative to the base about the strut axis only through both joints
    /// (zero when either is zero).
    pub fn torsion_series(&self) -> f64 {
        let s = self.torsion_base + self.torsion_top;
        if s > 0.0 {
            self.torsion_base * self.torsion_top / s
        } else {
            0.0
        }
    }
}

/// The payload rigid body: mass and inertia tensor about its centre of mass, in {P} axes.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RigidBody {
    /// Mass (kg).
    pub mass: f64,
    /// Inertia tensor about the centre of mass in {P} axes (kg m^2).
    pub inertia_c: Matrix3<f64>,
}

/// A flexure-jointed hexapod (Chen 2001 Fig. 1.3).
#[derive(Debug, Clone, PartialEq)]
pub struct Hexapod {
    /// A short name (`uw`, `cubic`, a config's name).
    pub name: String,
    /// Base joint centres `q_i` in {B} (m).
    pub base_b: [Point3<f64>; 6],
    /// Payload joint centres `p_i` in {P}, whose origin is the payload centre of mass (m).
    pub payload_p: [Point3<f64>; 6],
    /// Home pose of {P} in {B} (`x_bp`).
    pub home_bp: Pose,
    /// The six struts.
    pub struts: [Strut; 6],
    /// The payload (mass and inertia about its centre of mass).
    pub payload: RigidBody,
}

/// A finding of validation that does not stop a computation. `Display` gives the sentence
/// shown to people.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum GeometryWarning {
    /// The payload's principal moments violate the triangle inequality `I1 + I2 >= I3`
    /// (no rigid body does this; Yang 2016 Table 2 does, so the data is kept as given).
    TriangleInequality {
        /// Principal moments about the centre of mass, ascending (kg m^2).
        moments: [f64; 3],
    },
}

impl std::fmt::Display for GeometryWarning {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            GeometryWarning::TriangleInequality { moments } => write!(
                f,
                "payload principal moments {:.6}, {:.6}, {:.6} kg m^2 violate the triangle \
                 inequality I1 + I2 >= I3 (no rigid body does this; kept as given)",
                moments[0], moments[1], moments[2]
            ),
        }
    }
}

/// Result of [`Hexapod::validate_geometry`] and [`crate::kinematics::validate`]: warnings that
/// do not stop a computation.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Validation {
    /// Warnings (e.g. a principal-moment triangle inequality violated).
    pub warnings: Vec<GeometryWarning>,
}

fn finite(field: impl FnOnce() -> String, value: f64) -> Result<(), GeometryError> {
    if value.is_finite() {
        Ok(())
    } else {
        Err(GeometryError::NonFinite {
            field: field(),
            value,
        })
    }
}

/// The largest magnitude of a joint coordinate (m) that [`Hexapod::validate_geometry`]
/// accepts: far beyond any mechanism, and small enough that squares, products with masses and
/// stiffnesses and the Gram-type sums of the model stay finite (the hexapod TOML reader uses
/// the same bound for every parameter).
pub const MAX_COORDINATE: f64 = 1e30;

fn check_point(what: &str, i: usize, p: &Point3<f64>) -> Result<(), GeometryError> {
    for (k, axis) in ["x", "y", "z"].iter().enumerate() {
        let field = || format!("{what} joint {} ({axis})", i + 1);
        finite(field, p[k])?;
        if p[k].abs() > MAX_COORDINATE {
            return Err(GeometryError::TooLarge {
                field: field(),
                value: p[k],
                limit: MAX_COORDINATE,
            });
        }
    }
    Ok(())
}

/// The largest distance of the points from their mean (m): the extent of one joint set.
fn extent(points: &[Point3<f64>; 6]) -> f64 {
    let mean = points.iter().map(|p| p.coords).sum::<Vector3<f64>>() / 6.0;
    points
        .iter()
        .map(|p| (p.coords - mean).norm())
        .fold(0.0, f64::max)
}

/// Largest distance of the points from their best-fit line (0 when collinear).
fn line_spread(points: &[Point3<f64>; 6]) -> f64 {
    let mean = points.iter().map(|p| p.coords).sum::<Vector3<f64>>() / 6.0;
    let mut cov = Matrix3::zeros();
    for p in points {
        let d = p.coords - mean;
        cov += d * d.transpose();
    }
    // The best-fit line is along the principal eigenvector; the distance from it is
    // governed by the two smaller eigenvalues.
    let eig = cov.symmetric_eigen();
    let mut ev: Vec<f64> = eig.eigenvalues.iter().copied().collect();
    ev.sort_by(f64::total_cmp);
    (ev[0].max(0.0) + ev[1].max(0.0)).sqrt()
}

impl Hexapod {
    /// Build a hexapod from points given at the home pose in {B}: base joints, payload joints
    /// and the payload centre of mass, with the payload inertia about the centre of mass in
    /// {B} axes. {P} is placed at the centre of mass with the orientation of {B}.
    ///
    /// Only the geometry stage of validation runs here ([`Hexapod::validate_geometry`]); a
    /// caller that needs the home Jacobian checked too calls [`crate::kinematics::check_home`]
    /// on the result.
    ///
    /// # Errors
    /// Whatever [`Hexapod::validate_geometry`] reports.
    pub fn from_home_points(
        name: impl Into<String>,
        base_b: [Point3<f64>; 6],
        payload_home_b: [Point3<f64>; 6],
        com_home_b: Point3<f64>,
        payload: RigidBody,
        struts: [Strut; 6],
    ) -> Result<(Self, Validation), GeometryError> {
        let hex = Self::assemble(name, base_b, payload_home_b, com_home_b, payload, struts);
        let v = hex.validate_geometry()?;
        Ok((hex, v))
    }

    /// As [`Hexapod::from_home_points`] without validation (for the built-in presets, whose
    /// validity is a test).
    pub(crate) fn assemble(
        name: impl Into<String>,
        base_b: [Point3<f64>; 6],
        payload_home_b: [Point3<f64>; 6],
        com_home_b: Point3<f64>,
        payload: RigidBody,
        struts: [Strut; 6],
    ) -> Self {
        Hexapod {
            name: name.into(),
            base_b,
            payload_p: payload_home_b.map(|p| Point3::from(p - com_home_b)),
            home_bp: Pose::translation(com_home_b.x, com_home_b.y, com_home_b.z),
            struts,
            payload,
        }
    }

    /// Payload joints in {B} at the home pose.
    pub fn payload_home_b(&self) -> [Point3<f64>; 6] {
        self.payload_p.map(|p| self.home_bp * p)
    }

    /// The payload centre of mass in {B} at home.
    pub fn com_home_b(&self) -> Point3<f64> {
        Point3::from(self.home_bp.translation.vector)
    }

    /// Strut lengths at home `|p_i - q_i|` (m).
    pub fn home_lengths(&self) -> [f64; 6] {
        let p = self.payload_home_b();
        std::array::from_fn(|i| (p[i] - self.base_b[i]).norm())
    }

    /// Check the hexapod's geometry and mass data (stage one of validation): finite values,
    /// positive masses and stiffnesses, non-negative damping, struts of non-zero length,
    /// non-collinear joints and a symmetric positive definite inertia. The second stage, a
    /// non-singular strut Jacobian at home, needs the kinematics (a layer above geometry):
    /// [`crate::kinematics::validate`] runs both, [`crate::kinematics::check_home`] the second.
    ///
    /// A violated triangle inequality of the principal moments (`I1 + I2 >= I3`, which no
    /// physical body violates) is a warning, not an error, because a paper's own data does it
    /// (Yang 2016 Table 2).
    ///
    /// # Errors
    /// The first [`GeometryError`] found.
    pub fn validate_geometry(&self) -> Result<Validation, GeometryError> {
        let mut warnings = Vec::new();
        for i in 0..6 {
            check_point("base", i, &self.base_b[i])?;
            check_point("payload", i, &self.payload_p[i])?;
            let s = &self.struts[i];
            let n = i + 1;
            finite(|| format!("strut {n} moving_mass"), s.moving_mass)?;
            finite(|| format!("strut {n} stiffness"), s.stiffness)?;
            finite(|| format!("strut {n} damping"), s.damping)?;
            if s.moving_mass < 0.0 {
                return Err(GeometryError::OutOfRange {
                    field: format!("strut {n} moving_mass"),
                    requirement: "non-negative",
                    value: s.moving_mass,
                });
            }
            if s.stiffness <= 0.0 {
                return Err(GeometryError::OutOfRange {
                    field: format!("strut {n} stiffness"),
                    requirement: "positive",
                    value: s.stiffness,
                });
            }
            if s.damping < 0.0 {
                return Err(GeometryError::OutOfRange {
                    field: format!("strut {n} damping"),
                    requirement: "non-negative",
                    value: s.damping,
                });
            }
            let j = &s.joints;
            for (what, v) in [
                ("joint bending_base", j.bending_base),
                ("joint bending_top", j.bending_top),
                ("joint torsion_base", j.torsion_base),
                ("joint torsion_top", j.torsion_top),
            ] {
                finite(|| format!("strut {n} {what}"), v)?;
                if v < 0.0 {
                    return Err(GeometryError::OutOfRange {
                        field: format!("strut {n} {what}"),
                        requirement: "non-negative",
                        value: v,
                    });
                }
            }
        }
        let t = self.home_bp.translation.vector;
        for (k, axis) in ["x", "y", "z"].iter().enumerate() {
            finite(|| format!("home pose translation ({axis})"), t[k])?;
        }
        let q = self.home_bp.rotation.quaternion().coords;
        for k in 0..4 {
            finite(|| "home pose rotation".to_string(), q[k])?;
        }
        finite(|| "payload mass".to_string(), self.payload.mass)?;
        if self.payload.mass <= 0.0 {
            return Err(GeometryError::OutOfRange {
                field: "payload mass".into(),
                requirement: "positive",
                value: self.payload.mass,
            });
        }
        let inertia = &self.payload.inertia_c;
        for r in 0..3 {
            for c in 0..3 {
                finite(|| format!("payload inertia[{r}][{c}]"), inertia[(r, c)])?;
            }
        }
        let asym = (inertia - inertia.transpose()).abs().max();
        if asym > 1e-9 * inertia.abs().max().max(1e-300) {
            return Err(GeometryError::InertiaAsymmetric { asymmetry: asym });
        }
        let mut moments: Vec<f64> = inertia
            .symmetric_eigen()
            .eigenvalues
            .iter()
            .copied()
            .collect();
        moments.sort_by(f64::total_cmp);
        if moments[0] <= 0.0 {
            return Err(GeometryError::InertiaNotPositive {
                min_moment: moments[0],
            });
        }
        if moments[0] + moments[1] < moments[2] * (1.0 - 1e-12) {
            warnings.push(GeometryWarning::TriangleInequality {
                moments: [moments[0], moments[1], moments[2]],
            });
        }
        let lengths = self.home_lengths();
        for (i, &l) in lengths.iter().enumerate() {
            if l < 1e-9 {
                return Err(GeometryError::ZeroLengthStrut {
                    strut: i + 1,
                    length: l,
                });
            }
        }
        // Each joint set is judged against its own extent, not the strut length: a payload
        // far from the base (a huge payload coordinate) must not make the base look collinear.
        for (which, pts) in [("base", self.base_b), ("payload", self.payload_home_b())] {
            let spread = line_spread(&pts);
            if !(spread >= 1e-9 * extent(&pts).max(1e-300)) {
                return Err(GeometryError::Collinear { which, spread });
            }
        }
        Ok(Validation { warnings })
    }

    /// Strut moving masses as the diagonal matrix `Ms` (kg).
    pub fn ms(&self) -> crate::Matrix6 {
        crate::Matrix6::from_diagonal(&crate::Vector6::from_fn(|i, _| self.struts[i].moving_mass))
    }

    /// Strut stiffnesses as the diagonal matrix `K` (N/m).
    pub fn k(&self) -> crate::Matrix6 {
        crate::Matrix6::from_diagonal(&crate::Vector6::from_fn(|i, _| self.struts[i].stiffness))
    }

    /// Strut dampings as the diagonal matrix `B` (N s/m).
    pub fn b(&self) -> crate::Matrix6 {
        crate::Matrix6::from_diagonal(&crate::Vector6::from_fn(|i, _| self.struts[i].damping))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::reference;

    #[test]
    fn nan_joint_is_named() {
        let mut h = reference::uw();
        h.base_b[2].y = f64::NAN;
        let e = h.validate_geometry().unwrap_err();
        assert_eq!(e.to_string(), "base joint 3 (y) is not finite (NaN)");
    }

    #[test]
    fn negative_stiffness_is_named() {
        let mut h = reference::uw();
        h.struts[4].stiffness = -1.0;
        let e = h.validate_geometry().unwrap_err();
        assert_eq!(e.to_string(), "strut 5 stiffness must be positive, got -1");
    }

    #[test]
    fn negative_mass_is_named() {
        let mut h = reference::uw();
        h.struts[0].moving_mass = -0.1;
        assert!(
            h.validate_geometry()
                .unwrap_err()
                .to_string()
                .contains("strut 1 moving_mass must be non-negative")
        );
        let mut h = reference::uw();
        h.payload.mass = 0.0;
        assert!(
            h.validate_geometry()
                .unwrap_err()
                .to_string()
                .contains("payload mass must be positive, got 0")
        );
    }

    #[test]
    fn coincident_joints_rejected() {
        let mut h = reference::uw();
        h.base_b[1] = h.home_bp * h.payload_p[1];
        let e = h.validate_geometry().unwrap_err();
        assert!(
            matches!(e, GeometryError::ZeroLengthStrut { strut: 2, .. }),
            "{e}"
        );
        assert!(
            e.to_string()
                .contains("strut 2: base and payload joints coincide")
        );
    }

    #[test]
    fn collinear_base_rejected() {
        let mut h = reference::uw();
        for i in 0..6 {
            h.base_b[i] = Point3::new(0.1 * i as f64, 0.0, -0.3);
        }
        let e = h.validate_geometry().unwrap_err();
        assert!(
            e.to_string().starts_with("the base joints are collinear"),
            "{e}"
        );
    }

    #[test]
    fn inertia_checks() {
        let mut h = reference::uw();
        h.payload.inertia_c[(0, 1)] = 0.1;
        assert!(matches!(
            h.validate_geometry(),
            Err(GeometryError::InertiaAsymmetric { .. })
        ));
        let mut h = reference::uw();
        h.payload.inertia_c = Matrix3::from_diagonal(&Vector3::new(0.1, 0.2, -0.3));
        let e = h.validate_geometry().unwrap_err();
        assert!(
            e.to_string()
                .contains("not positive definite: smallest principal moment -3e-1"),
            "{e}"
        );
        let mut h = reference::uw();
        h.payload.inertia_c = Matrix3::from_diagonal(&Vector3::new(0.1, 0.1, 0.3));
        let v = h.validate_geometry().unwrap();
        assert_eq!(v.warnings.len(), 1);
        assert!(v.warnings[0].to_string().contains("triangle inequality"));
    }
}
