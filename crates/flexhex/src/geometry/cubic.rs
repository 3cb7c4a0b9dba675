//! The cubic (mutually orthogonal) configuration: six struts along six edges of a cube whose
//! body diagonal is vertical (McInroy & Hamann; Chen & McInroy Sec. V and Appendix).
//!
//! The cube's two vertices on the vertical diagonal are not used; the other six alternate
//! between a lower triangle (base joints) at `z = -a/(2 sqrt 3)` and an upper triangle
//! (payload joints) at `z = +a/(2 sqrt 3)`, both on the circle of radius `a sqrt(2/3)`, the
//! upper triangle turned 60 degrees. The zig-zag of edges between them holds the struts.
//!
//! Strut numbering (1-based, going round the zig-zag): with lower vertices `L1, L2, L3` at
//! azimuths `phi0`, `phi0 + 120` and `phi0 + 240` degrees and upper vertices `U1, U2, U3` at
//! `phi0 + 60`, `phi0 + 180` and `phi0 + 300` degrees, strut 1 is `L1-U1`, 2 is `L2-U1`, 3 is `L2-U2`, 4 is `L3-U2`, 5 is `L3-U3`, 6 is
//! `L1-U3`. So struts 1 and 2 share a payload joint, and the parallel pairs are (1,4), (2,5),
//! (3,6), as on the UW hexapod. With this numbering the `uw` preset reproduces the Mp printed
//! in Chen 2001 Sec. 3.4 without relabelling.
//!
//! When `strut_length < edge`, each strut is the middle part of its edge (joints moved along
//! the edge towards its midpoint), so joints are no longer shared; the struts stay mutually
//! orthogonal in pairs.

use super::{GeometryError, Hexapod, RigidBody, Strut, Validation};
use nalgebra::{Point3, Vector3};

/// Parameters of a cubic hexapod. {B} has its origin at the cube centre, z along the
/// vertical body diagonal (pointing from base to payload).
#[derive(Debug, Clone, PartialEq)]
pub struct CubicDesign {
    /// Name of the hexapod.
    pub name: String,
    /// Cube edge `a` (m).
    pub edge: f64,
    /// Strut length between joint centres (m); at most `edge`, equal to it for joints at
    /// the cube vertices.
    pub strut_length: f64,
    /// Azimuth of the first lower (base) vertex, `phi0` (rad).
    pub phi0: f64,
    /// Payload centre of mass relative to the cube centre, in {B} (m). Zero makes `J^T J`
    /// diagonal about the centre of mass (the condition of the earlier decoupling methods).
    pub com_from_centre: Vector3<f64>,
    /// The payload.
    pub payload: RigidBody,
    /// The struts, 1..6 in the numbering of the module doc.
    pub struts: [Strut; 6],
}

/// Build the cubic hexapod of `design` (see the module doc for the layout and numbering).
///
/// # Errors
/// [`GeometryError::OutOfRange`] for a non-positive edge or a strut length outside
/// `(0, edge]`; otherwise what [`Hexapod::validate_geometry`] reports (the home Jacobian is
/// checked by [`crate::kinematics::check_home`]).
pub fn cubic_hexapod(design: &CubicDesign) -> Result<(Hexapod, Validation), GeometryError> {
    let a = design.edge;
    if !(a.is_finite() && a > 0.0) {
        return Err(GeometryError::OutOfRange {
            field: "cube edge".into(),
            requirement: "positive and finite",
            value: a,
        });
    }
    let l = design.strut_length;
    if !(l.is_finite() && l > 0.0 && l <= a * (1.0 + 1e-12)) {
        return Err(GeometryError::OutOfRange {
            field: "strut_length".into(),
            requirement: "in (0, cube edge]",
            value: l,
        });
    }
    let (base, top) = cubic_layout(a, l, design.phi0);
    Hexapod::from_home_points(
        design.name.clone(),
        base,
        top,
        Point3::from(design.com_from_centre),
        design.payload,
        design.struts,
    )
}

/// Joint centres of a cubic layout: (base joints, payload joints) in {B} with the cube centre
/// at the origin, for cube edge `a`, strut length `l` and azimuth `phi0` (module doc).
pub(crate) fn cubic_layout(a: f64, l: f64, phi0: f64) -> ([Point3<f64>; 6], [Point3<f64>; 6]) {
    let h = a / (2.0 * 3f64.sqrt());
    let r = a * (2.0f64 / 3.0).sqrt();
    let vertex = |deg: f64, z: f64| {
        let t = phi0 + deg.to_radians();
        Point3::new(r * t.cos(), r * t.sin(), z)
    };
    let lower: [Point3<f64>; 3] = std::array::from_fn(|k| vertex(120.0 * k as f64, -h));
    let upper: [Point3<f64>; 3] = std::array::from_fn(|k| vertex(60.0 + 120.0 * k as f64, h));
    // (lower vertex, upper vertex) of struts 1..6.
    let pairs = [(0, 0), (1, 0), (1, 1), (2, 1), (2, 2), (0, 2)];
    let mut base = [Point3::origin(); 6];
    let mut top = [Point3::origin(); 6];
    for (i, &(lo, up)) in pairs.iter().enumerate() {
        let (q, p) = (lower[lo], upper[up]);
        let mid = Point3::from((q.coords + p.coords) / 2.0);
        let u = (p - q) / (p - q).norm();
        base[i] = mid - u * (l / 2.0);
        top[i] = mid + u * (l / 2.0);
    }
    (base, top)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::kinematics::jacobian;

    #[test]
    fn struts_are_mutually_orthogonal_in_pairs() {
        let hex = crate::reference::cubic();
        let j = jacobian(&hex, &hex.home_bp).unwrap();
        let u: Vec<Vector3<f64>> = (0..6)
            .map(|i| Vector3::new(j[(i, 3)], j[(i, 4)], j[(i, 5)]))
            .collect();
        // Parallel pairs (1,4), (2,5), (3,6); every other pair orthogonal.
        for i in 0..6 {
            for k in 0..6 {
                let d = u[i].dot(&u[k]).abs();
                if i == k || (i + 3) % 6 == k {
                    assert!((d - 1.0).abs() < 1e-12);
                } else {
                    assert!(d < 1e-12, "struts {} and {}: {d}", i + 1, k + 1);
                }
            }
        }
    }

    #[test]
    fn bad_edge_is_named() {
        let mut d = crate::reference::uw_design();
        d.edge = -1.0;
        assert_eq!(
            cubic_hexapod(&d).unwrap_err().to_string(),
            "cube edge must be positive and finite, got -1"
        );
        let mut d = crate::reference::uw_design();
        d.strut_length = 1.0;
        assert!(
            cubic_hexapod(&d)
                .unwrap_err()
                .to_string()
                .starts_with("strut_length must be in (0, cube edge]")
        );
    }
}
