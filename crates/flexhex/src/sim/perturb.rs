//! "Design model vs true plant": manufacturing and payload errors, counterweights.

use super::SimError;
use crate::geometry::Hexapod;
use crate::spatial::skew;
use nalgebra::{Matrix3, Point3, Vector3};
use rand::RngExt;
use rand::SeedableRng;
use rand::rngs::ChaCha8Rng;
use rand_distr::StandardNormal;

/// Standard deviations of the differences between a hexapod as designed and as built
/// (Chen & McInroy Sec. IV: "manufacturing variances, payload changes"). Relative figures
/// are fractions (0.02 = 2 %). All draws are independent, normal, from one seeded stream.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct ManufacturingSpread {
    /// Payload mass: `m' = m (1 + s n)`.
    pub payload_mass_rel: f64,
    /// Payload centre of mass, per axis of {P} (m): `c' = c + s n`.
    pub com_m: f64,
    /// Payload inertia: `I' = G I G^T` with `G = I_3 + (s / 2) N`, `N` a 3 x 3 matrix of
    /// independent standard normals (entries change by about `s` relative; stays SPD).
    pub inertia_rel: f64,
    /// Strut moving mass, each strut: `m_s' = m_s (1 + s n)`.
    pub strut_mass_rel: f64,
    /// Strut stiffness, each strut: `k' = k (1 + s n)`.
    pub stiffness_rel: f64,
    /// Strut damping beyond the stiffness change, each strut: `b' = b (k'/k) (1 + s n)`.
    /// Zero keeps `B = alpha K` when the design has it.
    pub damping_rel: f64,
    /// Joint centres (base and payload), per axis (m): `q' = q + s n`, `p' = p + s n`.
    pub joint_position_m: f64,
}

impl ManufacturingSpread {
    /// A plausible machining / assembly spread for a laboratory hexapod, our choice (the
    /// papers give no figures): payload mass 1 %, centre of mass 2 mm, inertia 3 %, strut mass
    /// 3 %, stiffness 3 %, damping 0, joint positions 0.2 mm.
    pub fn typical() -> Self {
        Self {
            payload_mass_rel: 0.01,
            com_m: 2e-3,
            inertia_rel: 0.03,
            strut_mass_rel: 0.03,
            stiffness_rel: 0.03,
            damping_rel: 0.0,
            joint_position_m: 2e-4,
        }
    }

    fn check(&self) -> Result<(), SimError> {
        for (field, v) in [
            ("payload_mass_rel", self.payload_mass_rel),
            ("com_m", self.com_m),
            ("inertia_rel", self.inertia_rel),
            ("strut_mass_rel", self.strut_mass_rel),
            ("stiffness_rel", self.stiffness_rel),
            ("damping_rel", self.damping_rel),
            ("joint_position_m", self.joint_position_m),
        ] {
            if !(v.is_finite() && v >= 0.0) {
                return Err(SimError::BadConfig {
                    field: format!("manufacturing spread {field}"),
                    requirement: "non-negative and finite",
                    value: v,
                });
            }
        }
        Ok(())
    }
}

fn normal(rng: &mut ChaCha8Rng) -> f64 {
    rng.sample::<f64, _>(StandardNormal)
}

fn normal3(rng: &mut ChaCha8Rng) -> Vector3<f64> {
    let x = normal(rng);
    let y = normal(rng);
    let z = normal(rng);
    Vector3::new(x, y, z)
}

/// The hexapod "as built": `design` with errors drawn from `spread`, seeded (the same seed
/// gives the same plant). A changed centre of mass moves the origin of {P}: the payload joints
/// are re-expressed relative to the new centre of mass and the home pose follows it, so the
/// payload joints stay where they were built. Named `<design name>+err<seed>`.
///
/// Draw order (fixed): payload mass, centre of mass (x, y, z), inertia `N` (row-major), then
/// per strut 1..6: moving mass, stiffness, damping, base joint (x, y, z), payload joint (x, y, z).
///
/// # Errors
/// [`SimError::BadConfig`] for a negative or non-finite spread; the perturbed hexapod's
/// validation errors (e.g. a spread so large a stiffness turns negative).
pub fn perturb(
    design: &Hexapod,
    spread: &ManufacturingSpread,
    seed: u64,
) -> Result<Hexapod, SimError> {
    spread.check()?;
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let mut hex = design.clone();
    hex.name = format!("{}+err{seed}", design.name);
    hex.payload.mass *= 1.0 + spread.payload_mass_rel * normal(&mut rng);
    let dc = normal3(&mut rng) * spread.com_m;
    let n = Matrix3::from_fn(|_, _| normal(&mut rng));
    let g = Matrix3::identity() + n * (0.5 * spread.inertia_rel);
    hex.payload.inertia_c = g * hex.payload.inertia_c * g.transpose();
    hex.payload.inertia_c = (hex.payload.inertia_c + hex.payload.inertia_c.transpose()) * 0.5;
    for i in 0..6 {
        let s = &mut hex.struts[i];
        s.moving_mass *= 1.0 + spread.strut_mass_rel * normal(&mut rng);
        let kf = 1.0 + spread.stiffness_rel * normal(&mut rng);
        s.stiffness *= kf;
        s.damping *= kf * (1.0 + spread.damping_rel * normal(&mut rng));
        hex.base_b[i] += normal3(&mut rng) * spread.joint_position_m;
        hex.payload_p[i] += normal3(&mut rng) * spread.joint_position_m;
    }
    let hex = move_com(hex, &dc);
    crate::kinematics::validate(&hex)?;
    Ok(hex)
}

/// Move the centre of mass by `dc` (in {P}) without moving the body: joints re-expressed
/// relative to the new centre of mass, home pose translated by `R_bp dc`.
fn move_com(mut hex: Hexapod, dc: &Vector3<f64>) -> Hexapod {
    for p in hex.payload_p.iter_mut() {
        *p -= dc;
    }
    let shift = hex.home_bp.rotation * dc;
    hex.home_bp.translation.vector += shift;
    hex
}

/// Add a point mass `mass` (kg) at `pos_p` (in {P}, relative to the current centre of mass)
/// to the payload, or remove one with a negative `mass` (a counterweight taken off). The
/// result has mass `M = m + dm`, centre of mass `c = dm pos / M` (in the old {P}), and the
/// inertia about the new centre of mass by the parallel-axis theorem,
/// `I' = I + m (|c|^2 I - c c^T) + dm (|r|^2 I - r r^T)` with `r = pos - c`
/// (`= I - m [c]x^2 - dm [r]x^2`). {P} moves to the new centre of mass (same orientation):
/// the payload joints are re-expressed relative to it and the home pose follows, so the joints
/// stay where they are. The name gets `+cw` or `-cw`.
///
/// # Errors
/// [`SimError::BadConfig`] for a non-finite mass or position, or a removal that leaves no
/// positive mass; the result's validation errors (e.g. an inertia no longer positive
/// definite because the removed mass carried more inertia than the payload has).
pub fn with_point_mass(hex: &Hexapod, mass: f64, pos_p: &Point3<f64>) -> Result<Hexapod, SimError> {
    if !mass.is_finite() {
        return Err(SimError::BadConfig {
            field: "point mass".into(),
            requirement: "finite",
            value: mass,
        });
    }
    for k in 0..3 {
        if !pos_p[k].is_finite() {
            return Err(SimError::BadConfig {
                field: format!("point mass position[{k}]"),
                requirement: "finite",
                value: pos_p[k],
            });
        }
    }
    let m = hex.payload.mass;
    let total = m + mass;
    if !(total > 0.0) {
        return Err(SimError::BadConfig {
            field: "payload mass after the point mass".into(),
            requirement: "positive",
            value: total,
        });
    }
    let c = pos_p.coords * (mass / total);
    let r = pos_p.coords - c;
    let sc = skew(&c);
    let sr = skew(&r);
    let inertia = hex.payload.inertia_c - sc * sc * m - sr * sr * mass;
    let mut out = hex.clone();
    out.name = format!("{}{}cw", hex.name, if mass >= 0.0 { "+" } else { "-" });
    out.payload.mass = total;
    out.payload.inertia_c = (inertia + inertia.transpose()) * 0.5;
    let out = move_com(out, &c);
    crate::kinematics::validate(&out)?;
    Ok(out)
}
