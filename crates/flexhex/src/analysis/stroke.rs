//! Stroke, mobility and workspace: the strut extension a mobility box needs, the mobility a
//! stroke allows, the flexure joint angles, and a conditioning map of the strut Jacobian.
//!
//! # Motion convention
//!
//! A motion is `chi = [theta; t]` (Chen 2001 eq. 1.12 order, `[angular; linear]`) of a
//! reference point `o` rigidly attached to the payload, given in {P} (`about_p`, m):
//! the payload is rotated by the **rotation vector** `theta` (axis-angle, rad, axis in {B})
//! about `o`, then `o` is translated by `t` (m, in {B}). The pose of {P} in {B} is
//!
//! ```text
//! x_bp(chi) = Trans(o_b + t) * Rot(exp([theta]x)) * Trans(-o_b) * x_bp(home),   o_b = x_bp(home) o_p
//! ```
//!
//! To first order every rotation convention agrees: `exp([theta]x) = I + [theta]x + O(theta^2)`,
//! so the Jacobian results (a) and the IK results differ by `O(theta^2)` relative, i.e. below
//! `1e-9` relative for micro-radian rotations. For large rotations the table in the README
//! (section "Stroke and rotation conventions") relates the rotation vector to fixed-axis
//! X-Y-Z angles and to PI's U-V-W.
//!
//! # What is computed (Jacobian `J_o` of [`crate::kinematics::jacobian_about`], `dl = J_o dchi`)
//!
//! - (a) **each axis alone**, first order: strut `i` moves by `+-|J_o[i,k]| m_k` for the pure
//!   motion `+-m_k` along axis `k`; and the first-order box: `+-sum_k |J_o[i,k]| m_k` (the
//!   extreme of the linear map over the box is reached at a corner, where every term has the
//!   sign of `J_o[i,k]`).
//! - (b) **exact inverse kinematics over the corners**: `l_i(x_bp(chi_c)) - l_i(home)` for the
//!   `2^k` corners `chi_c` of the box spanned by the `k` non-zero axes; per strut min and max.
//! - (c) **reachable mobility** for a stroke `+-s`: per axis, the largest `a` with
//!   `max_i |l_i(a e_k) - l_i(home)| <= s` for both signs, and the largest scale `lambda` of the
//!   box whose corners stay inside the stroke; both by bisection on exact IK (relative
//!   tolerance `1e-12`), starting from the first-order values `s / max_i |J_o[i,k]|` and
//!   `s / max_i sum_k |J_o[i,k]| m_k`.
//! - (d) **flexure joint angles**: the bending angle of each joint between the strut
//!   direction at home and at the pose, base joint `acos(u_i(home) . u_i)` (base fixed) and
//!   payload joint `acos(u_i(home) . R^T u_i)` (in the payload's own axes, `R` the rotation of
//!   the motion); max over the corners.
//! - (e) **conditioning map**: over a grid of two chosen axes (other axes zero), the 2-norm
//!   condition number of the dimensionless Jacobian `J_n = J_o diag(1/L, 1/L, 1/L, 1, 1, 1)`
//!   (`L` the RMS distance of the payload joints from `o`, so rotation and translation columns
//!   are comparable), and the distance to singularity `sigma_min(J_n) / sigma_min(J_n(home))`
//!   (1 at home, 0 at a singular pose).

use super::AnalysisError;
use crate::geometry::Hexapod;
use crate::kinematics::{inverse, jacobian_about};
use crate::spatial::Pose;
use crate::{Matrix6, Vector6};
use nalgebra::{Point3, Translation3, UnitQuaternion, Vector3};

/// Names of the six motion axes in `chi` order (`[theta; t]`).
pub const AXES: [&str; 6] = ["rx", "ry", "rz", "x", "y", "z"];

/// The pose of {P} in {B} after the motion `chi = [theta; t]` of the point `about_p` (in {P})
/// from home (module doc, "Motion convention").
pub fn pose_after(hex: &Hexapod, about_p: &Point3<f64>, chi: &Vector6) -> Pose {
    let o_b = hex.home_bp * about_p;
    let theta = Vector3::new(chi[0], chi[1], chi[2]);
    let t = Vector3::new(chi[3], chi[4], chi[5]);
    let rot = UnitQuaternion::from_scaled_axis(theta);
    let x = Translation3::from(o_b.coords + t)
        * nalgebra::Isometry3::from_parts(Translation3::identity(), rot)
        * Translation3::from(-o_b.coords);
    x * hex.home_bp
}

/// Per-strut extension range (m), strut `i` at index `i` (struts 1..6).
#[derive(Debug, Clone, PartialEq)]
pub struct StrutRange {
    /// Smallest change of length `l_i - l_i(home)` (m).
    pub min: [f64; 6],
    /// Largest change of length (m).
    pub max: [f64; 6],
}

impl StrutRange {
    /// Smallest change over all struts (m).
    pub fn overall_min(&self) -> f64 {
        self.min.iter().copied().fold(f64::INFINITY, f64::min)
    }
    /// Largest change over all struts (m).
    pub fn overall_max(&self) -> f64 {
        self.max.iter().copied().fold(f64::NEG_INFINITY, f64::max)
    }
    /// Total stroke needed: `overall_max - overall_min` (m).
    pub fn total(&self) -> f64 {
        self.overall_max() - self.overall_min()
    }
}

/// Flexure joint bending angles (rad), max over the box corners, per strut.
#[derive(Debug, Clone, PartialEq)]
pub struct JointAngles {
    /// Base joint angle per strut (rad).
    pub base: [f64; 6],
    /// Payload joint angle per strut (rad).
    pub payload: [f64; 6],
}

/// The stroke study of a mobility box (module doc, items a, b, d).
#[derive(Debug, Clone, PartialEq)]
pub struct StrokeStudy {
    /// Half-ranges of the box in `chi` order (rad, rad, rad, m, m, m).
    pub mobility: Vector6,
    /// Reference point in {P} (m).
    pub about_p: Point3<f64>,
    /// Jacobian `J_o` about the reference point at home (6x6).
    pub jacobian: Matrix6,
    /// (a) per axis `k` (chi order) and strut `i`: `|J_o[i,k]| m_k` (m); the pure motion
    /// `+-m_k` moves strut `i` by `+-` this.
    pub per_axis: [[f64; 6]; 6],
    /// (a) first-order box range: `+-sum_k |J_o[i,k]| m_k` per strut (m).
    pub jacobian_box: StrutRange,
    /// (b) exact inverse kinematics over the corners of the box.
    pub ik_corners: StrutRange,
    /// Number of corners evaluated (`2^k`, `k` non-zero axes).
    pub corners: usize,
    /// (d) flexure joint angles needed.
    pub joint_angles: JointAngles,
}

fn check_mobility(mobility: &Vector6) -> Result<(), AnalysisError> {
    for k in 0..6 {
        let m = mobility[k];
        if !(m.is_finite() && m >= 0.0) {
            return Err(AnalysisError::Parameter {
                name: "mobility",
                value: m,
                why: "each half-range must be finite and non-negative",
            });
        }
    }
    Ok(())
}

fn kin(e: crate::kinematics::KinematicsError) -> AnalysisError {
    AnalysisError::Kinematics(e)
}

/// The corners of the box `+-mobility` over its non-zero axes (`2^k` of them; the home pose
/// alone when every half-range is zero).
pub fn corners(mobility: &Vector6) -> Vec<Vector6> {
    let axes: Vec<usize> = (0..6).filter(|&k| mobility[k] != 0.0).collect();
    let n = 1usize << axes.len();
    (0..n)
        .map(|c| {
            let mut chi = Vector6::zeros();
            for (b, &k) in axes.iter().enumerate() {
                chi[k] = if c >> b & 1 == 1 {
                    mobility[k]
                } else {
                    -mobility[k]
                };
            }
            chi
        })
        .collect()
}

/// Change of strut lengths from home at motion `chi` (m), exact inverse kinematics.
///
/// # Errors
/// [`AnalysisError::Kinematics`] when a strut has zero length.
pub fn extension(
    hex: &Hexapod,
    about_p: &Point3<f64>,
    chi: &Vector6,
) -> Result<Vector6, AnalysisError> {
    let l0 = inverse(hex, &hex.home_bp).map_err(kin)?.lengths;
    Ok(inverse(hex, &pose_after(hex, about_p, chi))
        .map_err(kin)?
        .lengths
        - l0)
}

/// The stroke study of the box `+-mobility` (chi order, rad and m) about `about_p` (in {P}):
/// items (a), (b) and (d) of the module doc.
///
/// # Errors
/// [`AnalysisError::Parameter`] for a negative or non-finite half-range;
/// [`AnalysisError::Kinematics`] for a singular home Jacobian or a zero-length strut.
pub fn stroke_study(
    hex: &Hexapod,
    mobility: &Vector6,
    about_p: &Point3<f64>,
) -> Result<StrokeStudy, AnalysisError> {
    check_mobility(mobility)?;
    let j = jacobian_about(hex, &hex.home_bp, about_p).map_err(kin)?;
    let home = inverse(hex, &hex.home_bp).map_err(kin)?;
    let mut per_axis = [[0.0; 6]; 6];
    let mut jb = StrutRange {
        min: [0.0; 6],
        max: [0.0; 6],
    };
    for i in 0..6 {
        let mut s = 0.0;
        for k in 0..6 {
            per_axis[k][i] = j[(i, k)].abs() * mobility[k];
            s += per_axis[k][i];
        }
        jb.min[i] = -s;
        jb.max[i] = s;
    }
    let cs = corners(mobility);
    let mut ik = StrutRange {
        min: [f64::INFINITY; 6],
        max: [f64::NEG_INFINITY; 6],
    };
    let mut ang = JointAngles {
        base: [0.0; 6],
        payload: [0.0; 6],
    };
    for chi in &cs {
        let x = pose_after(hex, about_p, chi);
        let st = inverse(hex, &x).map_err(kin)?;
        let r_rel = x.rotation * hex.home_bp.rotation.inverse();
        for i in 0..6 {
            let dl = st.lengths[i] - home.lengths[i];
            ik.min[i] = ik.min[i].min(dl);
            ik.max[i] = ik.max[i].max(dl);
            let u0 = home.units_b[i].into_inner();
            let u = st.units_b[i].into_inner();
            let base = angle(&u0, &u);
            let payload = angle(&u0, &(r_rel.inverse() * u));
            ang.base[i] = ang.base[i].max(base);
            ang.payload[i] = ang.payload[i].max(payload);
        }
    }
    Ok(StrokeStudy {
        mobility: *mobility,
        about_p: *about_p,
        jacobian: j,
        per_axis,
        jacobian_box: jb,
        ik_corners: ik,
        corners: cs.len(),
        joint_angles: ang,
    })
}

/// Angle between two unit vectors, robust near 0 (`atan2(|a x b|, a . b)`, rad).
fn angle(a: &Vector3<f64>, b: &Vector3<f64>) -> f64 {
    a.cross(b).norm().atan2(a.dot(b))
}

/// The mobility reachable with the stroke `+-stroke` (item c of the module doc).
#[derive(Debug, Clone, PartialEq)]
pub struct Reachable {
    /// Stroke half-range (m).
    pub stroke: f64,
    /// Per axis (chi order), first order: `stroke / max_i |J_o[i,k]|` (rad or m).
    pub per_axis_jacobian: Vector6,
    /// Per axis, exact IK (bisection): the largest `a` with both `+-a e_k` inside the stroke.
    pub per_axis_exact: Vector6,
    /// Largest scale of the box whose every corner is inside the stroke, first order.
    pub box_scale_jacobian: f64,
    /// Largest scale of the box, exact IK (bisection). The reachable box is `scale * mobility`.
    pub box_scale_exact: f64,
}

/// Largest `a` in `[0, hi]` with `inside(a)`, assuming `inside` holds on `[0, a*]` only;
/// `hi` is grown by doubling until it fails (at most 60 doublings).
fn bisect(
    mut hi: f64,
    inside: impl Fn(f64) -> Result<bool, AnalysisError>,
) -> Result<f64, AnalysisError> {
    let mut lo = 0.0;
    let mut n = 0;
    while inside(hi)? {
        lo = hi;
        hi *= 2.0;
        n += 1;
        if n > 60 {
            return Ok(f64::INFINITY);
        }
    }
    while hi - lo > 1e-12 * hi {
        let mid = 0.5 * (lo + hi);
        if inside(mid)? {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    Ok(lo)
}

/// The mobility reachable with stroke `+-stroke` (m), per axis and as a scale of the box
/// `mobility` (item c of the module doc). Axes with a zero Jacobian column (never the case for
/// a non-singular J) report infinity; a pose where a strut vanishes counts as outside.
///
/// # Errors
/// [`AnalysisError::Parameter`] for a non-positive stroke, a bad mobility or an all-zero box;
/// [`AnalysisError::Kinematics`] for a singular home Jacobian.
pub fn reachable(
    hex: &Hexapod,
    mobility: &Vector6,
    about_p: &Point3<f64>,
    stroke: f64,
) -> Result<Reachable, AnalysisError> {
    check_mobility(mobility)?;
    if !(stroke.is_finite() && stroke > 0.0) {
        return Err(AnalysisError::Parameter {
            name: "stroke",
            value: stroke,
            why: "must be positive and finite (m)",
        });
    }
    if mobility.amax() == 0.0 {
        return Err(AnalysisError::Parameter {
            name: "mobility",
            value: 0.0,
            why: "the box needs at least one non-zero half-range",
        });
    }
    let j = jacobian_about(hex, &hex.home_bp, about_p).map_err(kin)?;
    let inside = |chi: &Vector6| -> Result<bool, AnalysisError> {
        match extension(hex, about_p, chi) {
            Ok(dl) => Ok(dl.amax() <= stroke),
            Err(AnalysisError::Kinematics(_)) => Ok(false),
            Err(e) => Err(e),
        }
    };
    let mut pj = Vector6::zeros();
    let mut pe = Vector6::zeros();
    for k in 0..6 {
        let col = j.column(k).amax();
        pj[k] = if col > 0.0 {
            stroke / col
        } else {
            f64::INFINITY
        };
        pe[k] = if pj[k].is_finite() {
            bisect(pj[k], |a| {
                let mut chi = Vector6::zeros();
                chi[k] = a;
                let plus = inside(&chi)?;
                chi[k] = -a;
                Ok(plus && inside(&chi)?)
            })?
        } else {
            f64::INFINITY
        };
    }
    let rowsum = (0..6)
        .map(|i| (0..6).map(|k| j[(i, k)].abs() * mobility[k]).sum::<f64>())
        .fold(0.0, f64::max);
    let sj = stroke / rowsum;
    let cs = corners(mobility);
    let se = bisect(sj, |s| {
        for c in &cs {
            if !inside(&(c * s))? {
                return Ok(false);
            }
        }
        Ok(true)
    })?;
    Ok(Reachable {
        stroke,
        per_axis_jacobian: pj,
        per_axis_exact: pe,
        box_scale_jacobian: sj,
        box_scale_exact: se,
    })
}

/// Options of [`conditioning_map`].
#[derive(Debug, Clone, PartialEq)]
pub struct MapOptions {
    /// The two axes of the grid, indices in chi order (0..6: rx, ry, rz, x, y, z).
    pub axes: [usize; 2],
    /// Half-span of each axis (rad or m); the grid covers `[-span, span]`.
    pub span: [f64; 2],
    /// Points per axis (at least 2).
    pub n: usize,
    /// The other four coordinates of every grid pose (chi order; entries on the grid axes are
    /// ignored).
    pub offset: Vector6,
}

/// The conditioning map (item e of the module doc).
#[derive(Debug, Clone, PartialEq)]
pub struct ConditioningMap {
    /// The two axes (chi order).
    pub axes: [usize; 2],
    /// Grid values of the first axis (rad or m), length `n`.
    pub u: Vec<f64>,
    /// Grid values of the second axis, length `n`.
    pub v: Vec<f64>,
    /// `condition[a][b]` at `(u[a], v[b])`: 2-norm condition number of `J_n`; `None` where a
    /// strut vanishes.
    pub condition: Vec<Vec<Option<f64>>>,
    /// `sigma_min(J_n) / sigma_min(J_n(home))` at each grid pose; `None` where a strut vanishes.
    pub distance: Vec<Vec<Option<f64>>>,
    /// The length `L` scaling the rotation columns (m).
    pub length_scale: f64,
}

/// The conditioning map over a grid of two axes about `about_p` (item e of the module doc).
///
/// # Errors
/// [`AnalysisError::Parameter`] for an axis index above 5, equal axes, a non-positive span or
/// `n < 2`; [`AnalysisError::Kinematics`] for a singular home Jacobian.
pub fn conditioning_map(
    hex: &Hexapod,
    about_p: &Point3<f64>,
    opts: &MapOptions,
) -> Result<ConditioningMap, AnalysisError> {
    let [a0, a1] = opts.axes;
    if a0 > 5 || a1 > 5 || a0 == a1 {
        return Err(AnalysisError::Parameter {
            name: "map axes",
            value: (a0 * 10 + a1) as f64,
            why: "two different axes among rx, ry, rz, x, y, z",
        });
    }
    for s in opts.span {
        if !(s.is_finite() && s > 0.0) {
            return Err(AnalysisError::Parameter {
                name: "map span",
                value: s,
                why: "must be positive and finite",
            });
        }
    }
    if opts.n < 2 {
        return Err(AnalysisError::Parameter {
            name: "map n",
            value: opts.n as f64,
            why: "at least 2 points per axis",
        });
    }
    let o_b = hex.home_bp * about_p;
    let l2 = hex
        .payload_home_b()
        .iter()
        .map(|p| (p - o_b).norm_squared())
        .sum::<f64>()
        / 6.0;
    let length = l2.sqrt();
    let scale = Matrix6::from_diagonal(&Vector6::new(
        1.0 / length,
        1.0 / length,
        1.0 / length,
        1.0,
        1.0,
        1.0,
    ));
    let svd = |x: &Pose| -> Option<(f64, f64)> {
        let j = jacobian_at(hex, x, about_p)? * scale;
        let sv = j.singular_values();
        Some((sv.max(), sv.min()))
    };
    let (_, home_min) = svd(&hex.home_bp).ok_or(AnalysisError::Kinematics(
        crate::kinematics::KinematicsError::ZeroLength { strut: 0 },
    ))?;
    let grid = |s: f64| -> Vec<f64> {
        (0..opts.n)
            .map(|i| -s + 2.0 * s * i as f64 / (opts.n - 1) as f64)
            .collect()
    };
    let u = grid(opts.span[0]);
    let v = grid(opts.span[1]);
    let mut condition = vec![vec![None; opts.n]; opts.n];
    let mut distance = vec![vec![None; opts.n]; opts.n];
    for (a, ua) in u.iter().enumerate() {
        for (b, vb) in v.iter().enumerate() {
            let mut chi = opts.offset;
            chi[a0] = *ua;
            chi[a1] = *vb;
            if let Some((mx, mn)) = svd(&pose_after(hex, about_p, &chi)) {
                condition[a][b] = Some(if mn > 0.0 { mx / mn } else { f64::INFINITY });
                distance[a][b] = Some(mn / home_min);
            }
        }
    }
    Ok(ConditioningMap {
        axes: opts.axes,
        u,
        v,
        condition,
        distance,
        length_scale: length,
    })
}

/// The Jacobian about `about_p` at pose `x`, rows `[(r_i x u_i)^T, u_i^T]` with `r_i` the
/// payload joint relative to the reference point (no singularity check); `None` when a strut
/// has zero length.
fn jacobian_at(hex: &Hexapod, x: &Pose, about_p: &Point3<f64>) -> Option<Matrix6> {
    let st = inverse(hex, x).ok()?;
    let o_b = x * about_p;
    let mut j = Matrix6::zeros();
    for i in 0..6 {
        let r = st.payload_b[i] - o_b;
        let u = st.units_b[i].into_inner();
        let m = r.cross(&u);
        for k in 0..3 {
            j[(i, k)] = m[k];
            j[(i, k + 3)] = u[k];
        }
    }
    Some(j)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::reference;

    #[test]
    fn jacobian_at_home_matches_kinematics() {
        let hex = reference::uw();
        let o = Point3::new(0.01, -0.02, 0.05);
        let a = jacobian_at(&hex, &hex.home_bp, &o).unwrap();
        let b = jacobian_about(&hex, &hex.home_bp, &o).unwrap();
        assert!((a - b).amax() < 1e-12, "{}", (a - b).amax());
    }

    #[test]
    fn corners_count() {
        let m = Vector6::new(1.0, 1.0, 0.0, 1.0, 1.0, 1.0);
        assert_eq!(corners(&m).len(), 32);
        assert_eq!(corners(&Vector6::zeros()).len(), 1);
    }
}
