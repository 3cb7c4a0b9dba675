//! Structural parameters (Yang 2016, Table 1) and mass properties (Yang 2016, Table 2) of the
//! 6-DOF micro-vibration simulator, the joint layout read from them, and parameter warnings.
//!
//! # Joint layout (our reading of Table 1 and Fig. 3)
//!
//! Frame {B} has its origin at the geometric centre of the three fixed mounts, `z` up; the
//! base joints `B_i` (the start of the actuator lines) lie in its `z = 0` plane at radius
//! `R_B`. Frame {P} has its origin at the geometric centre of the upper flexure joints `P_i`,
//! which lie in its `z = 0` plane at radius `R_P`; at home {P} is parallel to {B} and
//! translated by `[0, 0, H]`.
//!
//! * Base: three mounts spaced by `theta = 120 deg` ("the angle between `B_6` and `B_1`"), at
//!   azimuths `theta/2 + k theta` = 60, 180, 300 deg (k = 0, 1, 2). Mount `k` carries the two
//!   actuators of legs `2k+1` and `2k+2`, so `B_1 = B_2`, `B_3 = B_4`, `B_5 = B_6`.
//! * Platform: three close pairs `(P_6, P_1)`, `(P_2, P_3)`, `(P_4, P_5)` separated by
//!   `phi = 10.8 deg` ("the angle between `P_6` and `P_1`"), centred at azimuths 0, 120,
//!   240 deg: `P_1` at `+phi/2`, `P_2` at `120 - phi/2`, `P_3` at `120 + phi/2`, `P_4` at
//!   `240 - phi/2`, `P_5` at `240 + phi/2`, `P_6` at `360 - phi/2` (counter-clockwise
//!   numbering seen from above).
//! * Each leg runs from its platform point to the nearer mount: the azimuth difference
//!   between `P_i` and `B_i` is 54.6 deg for every leg.
//!
//! This is the only layout of the "three mounts, six legs" kind for which the straight leg
//! length `|P_i - B_i|` is close to `d_0 + s = 252.68 mm`: it gives 252.97 mm (pairs over the
//! mounts would give about 148 mm). The 0.29 mm mismatch is the slight inconsistency of
//! Table 1: [`LengthPolicy::KeepHeight`] (the default) keeps `H = 146 mm` and uses the
//! geometric actuator length `d_0 = |P_i - B_i| - s = 152.97 mm` as the membranes' rest
//! length; [`LengthPolicy::KeepActuatorLength`] keeps `d_0 = 152.68 mm` and lowers `H` to
//! 145.51 mm (a 0.49 mm change). Either way the legs are straight and unstressed at home.
//!
//! The flexure frames: `d3_i` is the unit vector from `B_i` to `P_i` at home (the fixed
//! sliding direction of the actuator), `d1_i = normalize(z_B x d3_i)` is horizontal and
//! `d2_i = d3_i x d1_i`; the lower (Hooke) flexure bends about `d1_i` then the moved `d2_i`
//! (eq. 39), the upper flexure's installation frame `s*_i` coincides with the `d^i` frame at
//! home, so every flexure angle is zero at home.

use super::MvsError;
use nalgebra::{Point3, Vector3};

/// Which of the two slightly inconsistent Table 1 values gives (see the module doc).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum LengthPolicy {
    /// Keep the height `H`; the actuator rest length is `d_0 = |P_i - B_i| - s`.
    #[default]
    KeepHeight,
    /// Keep `d_0` of Table 1; the height is solved from `|P_i - B_i| = d_0 + s`.
    KeepActuatorLength,
}

/// Parameters of the micro-vibration simulator (SI units: m, rad, kg, N).
///
/// All fields are public: change any of them (for instance the platform inertia, which
/// violates the triangle inequality in Table 2, see [`MvsParams::warnings`]) and build the
/// model with [`super::Mechanism::new`].
#[derive(Debug, Clone, PartialEq)]
pub struct MvsParams {
    /// `R_P`: radius of the upper flexure joint circle (m). Table 1: 220 mm.
    pub platform_radius: f64,
    /// `R_B`: radius of the base joint circle (m). Table 1: 230 mm.
    pub base_radius: f64,
    /// `H`: height of the origin of {P} above {B} at home (m). Table 1: 146 mm.
    pub height: f64,
    /// `phi`: angle between the two platform joints of a pair (rad). Table 1: 10.8 deg.
    pub platform_angle: f64,
    /// `theta`: angle between adjacent base mounts (rad). Table 1: 120 deg.
    pub base_angle: f64,
    /// `s_i`: rod length (m). Table 1: 100 mm.
    pub rod_length: f64,
    /// `d_0`: initial actuator length of Table 1 (m): 152.68 mm. Used only with
    /// [`LengthPolicy::KeepActuatorLength`] and for the consistency check.
    pub actuator_length: f64,
    /// `Z_cm`: height of the platform centroid in {P} (m). Table 1: 1.72 mm.
    pub centroid_height: f64,
    /// `k_e`: axial stiffness of an actuator's membranes (N/m). Table 1: 2.16e4 N/m.
    pub membrane_stiffness: f64,
    /// `k_theta`: torsional stiffness of every flexure axis (N m/rad). Table 1: 48.67.
    pub flexure_stiffness: f64,
    /// `m`: platform mass (kg). Table 2: 19 kg.
    pub platform_mass: f64,
    /// `[I_xx, I_yy, I_zz]`: platform principal inertia about its centroid, axes of {P}
    /// (kg m^2). Table 2: 0.3314, 0.3125, 0.6571.
    pub platform_inertia: Vector3<f64>,
    /// `m_si`: rod mass (kg). Table 2: 0.068 kg.
    pub rod_mass: f64,
    /// `I_sixx = I_siyy`: rod inertia about its centroid, transverse axes (kg m^2).
    /// Table 2: 6.1e-5.
    pub rod_inertia_transverse: f64,
    /// `I_sizz`: rod inertia about its own axis (kg m^2). Table 2: 1.1e-5. It does not enter
    /// the dynamics: the rod does not spin about its axis (eq. 17).
    pub rod_inertia_axial: f64,
    /// `m_di`: moving mass of an actuator (voice coil) (kg). Table 2: 0.206 kg.
    pub actuator_mass: f64,
    /// Which Table 1 value gives way (module doc).
    pub length_policy: LengthPolicy,
}

/// A parameter set that is valid but suspicious; see [`MvsParams::warnings`].
#[derive(Debug, Clone, PartialEq)]
pub enum ParamWarning {
    /// The platform principal inertia violates a triangle inequality (for example
    /// `I_xx + I_yy >= I_zz`), which no real body does. Table 2 does: 0.3314 + 0.3125 =
    /// 0.6439 < 0.6571 (by 0.0132 kg m^2). Kept as published; override
    /// [`MvsParams::platform_inertia`] to change it.
    InertiaTriangle {
        /// Which inequality fails, for example `"Ixx + Iyy >= Izz"`.
        inequality: &'static str,
        /// By how much (kg m^2, positive).
        deficit: f64,
    },
    /// `|P_i - B_i|` at home differs from `d_0 + s` of Table 1.
    LegLengthMismatch {
        /// `|P_i - B_i|` from `R_P, R_B, H, phi, theta` (m).
        geometric: f64,
        /// `d_0 + s` (m).
        table: f64,
        /// Which value was kept (the policy in force).
        policy: LengthPolicy,
    },
}

impl std::fmt::Display for ParamWarning {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            ParamWarning::InertiaTriangle {
                inequality,
                deficit,
            } => write!(
                f,
                "platform inertia violates {inequality} by {deficit:.4} kg m^2 (kept as given)"
            ),
            ParamWarning::LegLengthMismatch {
                geometric,
                table,
                policy,
            } => write!(
                f,
                "|P_i - B_i| = {:.3} mm but d0 + s = {:.3} mm (differ by {:.3} mm); policy {:?}",
                geometric * 1e3,
                table * 1e3,
                (geometric - table) * 1e3,
                policy
            ),
        }
    }
}

/// The joint points at home, in metres: base joints `B_i` in {B}, platform joints `P_i` in
/// {P} and in {B}. Index 0..5 is leg 1..6.
#[derive(Debug, Clone, PartialEq)]
pub struct HomeGeometry {
    /// `^B b_i`: base joints (actuator line origins) in {B} (m).
    pub base_b: [Point3<f64>; 6],
    /// `^P p_i`: upper flexure joints in {P} (m).
    pub platform_p: [Point3<f64>; 6],
    /// The upper flexure joints in {B} at home, `^P p_i + [0, 0, H]` (m).
    pub platform_b: [Point3<f64>; 6],
    /// The height `H` in force (after the [`LengthPolicy`]) (m).
    pub height: f64,
    /// The actuator rest length `d_0` in force (m).
    pub actuator_rest_length: f64,
}

impl MvsParams {
    /// The azimuth (rad) of base joint `i` (0-based) in {B}: `theta/2 + theta * floor(i/2)`.
    pub fn base_azimuth(&self, i: usize) -> f64 {
        self.base_angle / 2.0 + self.base_angle * (i / 2) as f64
    }

    /// The azimuth (rad) of platform joint `i` (0-based) in {P}:
    /// `120 deg * floor((i+1)/2) +- phi/2` (`+` for even `i`).
    pub fn platform_azimuth(&self, i: usize) -> f64 {
        let centre = (2.0 * std::f64::consts::PI / 3.0) * i.div_ceil(2) as f64;
        let sign = if i.is_multiple_of(2) { 1.0 } else { -1.0 };
        centre + sign * self.platform_angle / 2.0
    }

    fn points_unscaled(&self) -> ([Point3<f64>; 6], [Point3<f64>; 6]) {
        let b = std::array::from_fn(|i| {
            let a = self.base_azimuth(i);
            Point3::new(self.base_radius * a.cos(), self.base_radius * a.sin(), 0.0)
        });
        let p = std::array::from_fn(|i| {
            let a = self.platform_azimuth(i);
            Point3::new(
                self.platform_radius * a.cos(),
                self.platform_radius * a.sin(),
                0.0,
            )
        });
        (b, p)
    }

    /// The straight leg length `|P_i - B_i|` at home with the height `H` of Table 1 (m).
    pub fn geometric_leg_length(&self) -> f64 {
        let (b, p) = self.points_unscaled();
        let dx = p[0] - b[0];
        (dx + Vector3::new(0.0, 0.0, self.height)).norm()
    }

    /// The home geometry after the [`LengthPolicy`]: joint points in metres (leg 1 first).
    ///
    /// # Errors
    /// [`MvsError::Parameter`] if the parameters are not positive and finite, or if
    /// `d_0 + s` is shorter than the horizontal leg span (no height solves it).
    pub fn joint_points_home(&self) -> Result<HomeGeometry, MvsError> {
        self.validate()?;
        let (base_b, platform_p) = self.points_unscaled();
        let horizontal = (platform_p[0] - base_b[0]).norm();
        let (height, d0) = match self.length_policy {
            LengthPolicy::KeepHeight => {
                let l = (horizontal * horizontal + self.height * self.height).sqrt();
                (self.height, l - self.rod_length)
            }
            LengthPolicy::KeepActuatorLength => {
                let l = self.actuator_length + self.rod_length;
                let h2 = l * l - horizontal * horizontal;
                if h2 <= 0.0 {
                    return Err(MvsError::Parameter {
                        name: "actuator_length",
                        value: self.actuator_length,
                        reason: "d0 + s is shorter than the horizontal leg span",
                    });
                }
                (h2.sqrt(), self.actuator_length)
            }
        };
        let platform_b = std::array::from_fn(|i| platform_p[i] + Vector3::new(0.0, 0.0, height));
        Ok(HomeGeometry {
            base_b,
            platform_p,
            platform_b,
            height,
            actuator_rest_length: d0,
        })
    }

    /// Check that every parameter is finite and positive (the centroid height may be any
    /// finite value, the inertias must be positive).
    ///
    /// # Errors
    /// [`MvsError::Parameter`] naming the first offending field and its value.
    pub fn validate(&self) -> Result<(), MvsError> {
        let positive: [(&'static str, f64); 15] = [
            ("platform_radius", self.platform_radius),
            ("base_radius", self.base_radius),
            ("height", self.height),
            ("platform_angle", self.platform_angle),
            ("base_angle", self.base_angle),
            ("rod_length", self.rod_length),
            ("actuator_length", self.actuator_length),
            ("membrane_stiffness", self.membrane_stiffness),
            ("flexure_stiffness", self.flexure_stiffness),
            ("platform_mass", self.platform_mass),
            ("platform_inertia[0]", self.platform_inertia.x),
            ("platform_inertia[1]", self.platform_inertia.y),
            ("platform_inertia[2]", self.platform_inertia.z),
            ("rod_mass", self.rod_mass),
            ("actuator_mass", self.actuator_mass),
        ];
        for (name, value) in positive {
            if !(value.is_finite() && value > 0.0) {
                return Err(MvsError::Parameter {
                    name,
                    value,
                    reason: "must be positive and finite",
                });
            }
        }
        for (name, value) in [
            ("rod_inertia_transverse", self.rod_inertia_transverse),
            ("rod_inertia_axial", self.rod_inertia_axial),
        ] {
            if !(value.is_finite() && value >= 0.0) {
                return Err(MvsError::Parameter {
                    name,
                    value,
                    reason: "must be non-negative and finite",
                });
            }
        }
        if !self.centroid_height.is_finite() {
            return Err(MvsError::Parameter {
                name: "centroid_height",
                value: self.centroid_height,
                reason: "must be finite",
            });
        }
        Ok(())
    }

    /// Suspicious but accepted values: the triangle inequalities of the platform inertia
    /// (Table 2 violates `Ixx + Iyy >= Izz`) and the Table 1 leg-length mismatch (reported
    /// when above 0.01 mm).
    pub fn warnings(&self) -> Vec<ParamWarning> {
        let mut out = Vec::new();
        let i = self.platform_inertia;
        for (ineq, a, b, c) in [
            ("Ixx + Iyy >= Izz", i.x, i.y, i.z),
            ("Iyy + Izz >= Ixx", i.y, i.z, i.x),
            ("Izz + Ixx >= Iyy", i.z, i.x, i.y),
        ] {
            if a + b < c {
                out.push(ParamWarning::InertiaTriangle {
                    inequality: ineq,
                    deficit: c - a - b,
                });
            }
        }
        let geometric = self.geometric_leg_length();
        let table = self.actuator_length + self.rod_length;
        if (geometric - table).abs() > 1e-5 {
            out.push(ParamWarning::LegLengthMismatch {
                geometric,
                table,
                policy: self.length_policy,
            });
        }
        out
    }

    /// A copy with the mass properties (masses and inertias) scaled by `mass_factor` and the
    /// stiffness coefficients (`k_e`, `k_theta`) by `stiffness_factor`: the controller's model
    /// of Sec. 6.3 uses 1.25 for both ("offset by 25 % from the real values").
    pub fn offset(&self, mass_factor: f64, stiffness_factor: f64) -> Self {
        let mut p = self.clone();
        p.platform_mass *= mass_factor;
        p.platform_inertia *= mass_factor;
        p.rod_mass *= mass_factor;
        p.rod_inertia_transverse *= mass_factor;
        p.rod_inertia_axial *= mass_factor;
        p.actuator_mass *= mass_factor;
        p.membrane_stiffness *= stiffness_factor;
        p.flexure_stiffness *= stiffness_factor;
        p
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn layout_angles() {
        let p = crate::reference::yang2016::params();
        let deg = |x: f64| x.to_degrees();
        assert!((deg(p.base_azimuth(0)) - 60.0).abs() < 1e-12);
        assert!((deg(p.base_azimuth(5)) - 300.0).abs() < 1e-12);
        assert!((deg(p.platform_azimuth(0)) - 5.4).abs() < 1e-12);
        assert!((deg(p.platform_azimuth(5)) - 354.6).abs() < 1e-12);
        for i in 0..6 {
            let d = deg(p.platform_azimuth(i) - p.base_azimuth(i)).abs();
            assert!((d - 54.6).abs() < 1e-9, "leg {i}: {d}");
        }
    }

    #[test]
    fn leg_length_within_half_mm_of_table1() {
        let p = crate::reference::yang2016::params();
        let l = p.geometric_leg_length();
        assert!((l - 0.25268).abs() < 0.5e-3, "{l}");
        assert!((l - 0.25268).abs() > 0.2e-3, "{l}");
    }

    #[test]
    fn table2_inertia_warns() {
        let w = crate::reference::yang2016::params().warnings();
        assert!(w.iter().any(|w| matches!(
            w,
            ParamWarning::InertiaTriangle { deficit, .. } if (deficit - 0.0132).abs() < 1e-9
        )));
        let mut p = crate::reference::yang2016::params();
        p.platform_inertia.z = 0.6;
        p.actuator_length = p.geometric_leg_length() - p.rod_length;
        assert!(p.warnings().is_empty());
    }

    #[test]
    fn policies_give_straight_legs() {
        for policy in [LengthPolicy::KeepHeight, LengthPolicy::KeepActuatorLength] {
            let mut p = crate::reference::yang2016::params();
            p.length_policy = policy;
            let g = p.joint_points_home().unwrap();
            for i in 0..6 {
                let l = (g.platform_b[i] - g.base_b[i]).norm();
                assert!((l - g.actuator_rest_length - p.rod_length).abs() < 1e-12);
            }
        }
    }
}
