//! Hexapod configuration files (TOML) and the built-in presets by name.
//!
//! Two ways to give the geometry: explicit joints (`[base] joints`, `[payload] joints`, both
//! in {B} at the home pose, metres) or a `[cubic]` table (cube edge, strut length, azimuth,
//! centre of mass relative to the cube centre). The payload's mass, centre of mass (in {B} at
//! home; omitted with `[cubic]`) and inertia about the centre of mass ({B} axes, kg m^2) are
//! in `[payload]`; strut properties in `[struts]`, each a number (all six struts) or a list
//! of six. See `examples/uw.toml`. Optional flexure-joint keys in `[struts]`:
//! `joint_bending_stiffness` and `joint_torsion_stiffness` (N m/rad, the same at the base and
//! payload joint of each strut; default 0, ideal spherical joints).
//!
//! Every problem is reported with the key path (`payload.inertia[1][2]`) and the value, exit
//! status 2.
//!
//! **Range.** Every number must be finite and at most [`MAX_MAGNITUDE`] (1e30) in magnitude, in
//! SI units (m, kg, kg m^2, N/m, N s/m, N m/rad, s, degrees): the model multiplies them
//! (`J^T K J` ~ length^2 x stiffness, `Mp w^2`, a Gram of squares), and a value near the top of
//! the double range (1e308) would overflow there into NaN or infinity, reported far from its
//! cause. Values are printed in short form (`1e300`, not 301 digits).

use crate::error::{Error, Result};
use flexhex::geometry::{CubicDesign, Hexapod, RigidBody, Strut, cubic_hexapod};
use flexhex::scenario::calibrate::Spec;
use nalgebra::{Matrix3, Point3, Vector3};
use serde::Deserialize;
use std::path::Path;

/// A loaded hexapod with its validation warnings.
pub struct Loaded {
    /// The hexapod.
    pub hexapod: Hexapod,
    /// Warnings (e.g. principal moments violating the triangle inequality).
    pub warnings: Vec<String>,
    /// The `[calibrate]` table (every part unset when absent or for a preset).
    pub calibrate: Spec,
}

/// A built-in preset by name.
///
/// # Errors
/// [`Error::Input`] naming the unknown preset and the known ones.
pub fn preset(name: &str) -> Result<Loaded> {
    let hexapod = flexhex::reference::preset(name).ok_or_else(|| {
        Error::input(format!(
            "--preset: unknown hexapod {name:?}; known: {}",
            flexhex::reference::PRESETS.join(", ")
        ))
    })?;
    let warnings = flexhex::kinematics::validate(&hexapod)
        .map_err(|e| Error::input(format!("preset {name}: {e}")))?
        .warnings
        .iter()
        .map(ToString::to_string)
        .collect();
    Ok(Loaded {
        hexapod,
        warnings,
        calibrate: Spec::default(),
    })
}

#[derive(Deserialize, Debug)]
#[serde(deny_unknown_fields)]
struct ConfigFile {
    name: Option<String>,
    base: Option<Joints>,
    cubic: Option<CubicTable>,
    payload: PayloadTable,
    struts: StrutTable,
    calibrate: Option<CalibrateTable>,
}

/// The `[calibrate]` table: the calibration experiment's parts (docs/hexapod-toml.md).
#[derive(Deserialize, Debug, Default)]
#[serde(deny_unknown_fields)]
struct CalibrateTable {
    rate_hz: Option<f64>,
    excitation_rms: Option<f64>,
    cutoff_hz: Option<f64>,
    samples: Option<usize>,
    validation_samples: Option<usize>,
    nperseg: Option<usize>,
    counterweight_mass: Option<f64>,
    counterweight_position: Option<Vec<f64>>,
    spread: Option<f64>,
    stroke: Option<f64>,
    dac_range: Option<f64>,
    force_range: Option<f64>,
    acc_range: Option<f64>,
    force_noise: Option<f64>,
    acc_noise: Option<f64>,
    band_hz: Option<Vec<f64>>,
    channel: Option<usize>,
    channels: Option<Vec<usize>>,
}

/// A 1-based channel number (1..=6) as a 0-based index.
///
/// # Errors
/// [`Error::Input`] naming `key` and the value.
pub fn channel_index(key: &str, c: usize) -> Result<usize> {
    if (1..=6).contains(&c) {
        Ok(c - 1)
    } else {
        Err(Error::input(format!(
            "{key} must be a channel 1..=6, got {c}"
        )))
    }
}

/// A band `[low, high]` (Hz).
///
/// # Errors
/// [`Error::Input`] naming `key` unless two finite values `0 <= low < high`.
pub fn band(key: &str, v: &[f64]) -> Result<(f64, f64)> {
    match v {
        [lo, hi] if lo.is_finite() && hi.is_finite() && *lo >= 0.0 && hi > lo => Ok((*lo, *hi)),
        _ => Err(Error::input(format!(
            "{key} must be [low, high] in Hz with 0 <= low < high, got {v:?}"
        ))),
    }
}

impl CalibrateTable {
    fn spec(&self) -> Result<Spec> {
        let f = |key: &str, v: Option<f64>| v.map(|x| finite(key, x)).transpose();
        Ok(Spec {
            rate_hz: f("calibrate.rate_hz", self.rate_hz)?,
            excitation_rms_n: f("calibrate.excitation_rms", self.excitation_rms)?,
            cutoff_hz: f("calibrate.cutoff_hz", self.cutoff_hz)?,
            samples: self.samples,
            validation_samples: self.validation_samples,
            nperseg: self.nperseg,
            counterweight_mass: f("calibrate.counterweight_mass", self.counterweight_mass)?,
            counterweight_position_p: self
                .counterweight_position
                .as_ref()
                .map(|v| vec3("calibrate.counterweight_position", v).map(|p| [p.x, p.y, p.z]))
                .transpose()?,
            spread_scale: f("calibrate.spread", self.spread)?,
            stroke_m: f("calibrate.stroke", self.stroke)?,
            dac_range_n: f("calibrate.dac_range", self.dac_range)?,
            force_range_n: f("calibrate.force_range", self.force_range)?,
            acc_range: f("calibrate.acc_range", self.acc_range)?,
            force_noise_rms_n: f("calibrate.force_noise", self.force_noise)?,
            acc_noise_rms: f("calibrate.acc_noise", self.acc_noise)?,
            band_hz: self
                .band_hz
                .as_ref()
                .map(|v| band("calibrate.band_hz", v))
                .transpose()?,
            channel: self
                .channel
                .map(|c| channel_index("calibrate.channel", c))
                .transpose()?,
            channels: self
                .channels
                .as_ref()
                .map(|cs| {
                    cs.iter()
                        .map(|&c| channel_index("calibrate.channels", c))
                        .collect::<Result<Vec<_>>>()
                })
                .transpose()?,
        })
    }
}

#[derive(Deserialize, Debug)]
#[serde(deny_unknown_fields)]
struct Joints {
    joints: Vec<Vec<f64>>,
}

#[derive(Deserialize, Debug)]
#[serde(deny_unknown_fields)]
struct CubicTable {
    edge: f64,
    strut_length: Option<f64>,
    phi0_deg: Option<f64>,
    com_from_centre: Option<Vec<f64>>,
}

#[derive(Deserialize, Debug)]
#[serde(deny_unknown_fields)]
struct PayloadTable {
    joints: Option<Vec<Vec<f64>>>,
    mass: f64,
    com: Option<Vec<f64>>,
    inertia: Vec<Vec<f64>>,
}

/// A strut property: one number (all six struts) or a list of six.
#[derive(Debug)]
enum PerStrut {
    One(f64),
    Six(Vec<f64>),
}

impl<'de> Deserialize<'de> for PerStrut {
    fn deserialize<D: serde::Deserializer<'de>>(d: D) -> std::result::Result<Self, D::Error> {
        struct V;
        impl<'de> serde::de::Visitor<'de> for V {
            type Value = PerStrut;
            fn expecting(&self, f: &mut std::fmt::Formatter) -> std::fmt::Result {
                f.write_str("a number (all six struts) or a list of six numbers, e.g. 20e6 or [1e5, 1e5, 1e5, 1e5, 1e5, 1e5]")
            }
            fn visit_f64<E>(self, v: f64) -> std::result::Result<PerStrut, E> {
                Ok(PerStrut::One(v))
            }
            fn visit_i64<E>(self, v: i64) -> std::result::Result<PerStrut, E> {
                Ok(PerStrut::One(v as f64))
            }
            fn visit_u64<E>(self, v: u64) -> std::result::Result<PerStrut, E> {
                Ok(PerStrut::One(v as f64))
            }
            fn visit_seq<A: serde::de::SeqAccess<'de>>(
                self,
                mut a: A,
            ) -> std::result::Result<PerStrut, A::Error> {
                let mut v = Vec::new();
                while let Some(x) = a.next_element::<Number>()? {
                    v.push(x.0);
                }
                Ok(PerStrut::Six(v))
            }
        }
        d.deserialize_any(V)
    }
}

/// A number that may be written as a TOML integer or float.
struct Number(f64);

impl<'de> Deserialize<'de> for Number {
    fn deserialize<D: serde::Deserializer<'de>>(d: D) -> std::result::Result<Self, D::Error> {
        struct V;
        impl serde::de::Visitor<'_> for V {
            type Value = Number;
            fn expecting(&self, f: &mut std::fmt::Formatter) -> std::fmt::Result {
                f.write_str("a number")
            }
            fn visit_f64<E>(self, v: f64) -> std::result::Result<Number, E> {
                Ok(Number(v))
            }
            fn visit_i64<E>(self, v: i64) -> std::result::Result<Number, E> {
                Ok(Number(v as f64))
            }
            fn visit_u64<E>(self, v: u64) -> std::result::Result<Number, E> {
                Ok(Number(v as f64))
            }
        }
        d.deserialize_any(V)
    }
}

/// Plausibility warnings of a parsed hexapod (never errors): strut lengths outside
/// 1 mm..10 m, coordinates that look like millimetres, a payload density implausible for
/// the size of its joint circle.
pub fn plausibility(hex: &Hexapod) -> Vec<String> {
    let mut w = Vec::new();
    for (i, l) in hex.home_lengths().iter().enumerate() {
        if !(1e-3..=10.0).contains(l) {
            w.push(format!(
                "strut {} is {l} m long (outside 1 mm..10 m): is the geometry in metres?",
                i + 1
            ));
            break;
        }
    }
    let pts: Vec<Point3<f64>> = hex
        .base_b
        .iter()
        .copied()
        .chain(hex.payload_home_b())
        .collect();
    let radius = pts
        .iter()
        .map(|p| (p.x * p.x + p.y * p.y).sqrt())
        .fold(0.0, f64::max);
    if pts.iter().all(|p| p.coords.amax() > 1.0) {
        w.push(format!(
            "every joint coordinate exceeds 1 m in magnitude (joint circle radius {radius} m): millimetres typed as metres?"
        ));
    }
    let lengths = hex.home_lengths();
    let height = lengths.iter().sum::<f64>() / 6.0;
    let volume = std::f64::consts::PI * radius * radius * height.max(radius * 0.1);
    if volume > 0.0 {
        let density = hex.payload.mass / volume;
        if !(10.0..=30_000.0).contains(&density) {
            w.push(format!(
                "payload mass {} kg is implausible for a joint circle of radius {radius:.4} m (density {density:.3e} kg/m^3 of that cylinder, outside 10..30000)",
                hex.payload.mass
            ));
        }
    }
    w
}

#[derive(Deserialize, Debug)]
#[serde(deny_unknown_fields)]
struct StrutTable {
    moving_mass: PerStrut,
    stiffness: PerStrut,
    damping: Option<PerStrut>,
    alpha: Option<f64>,
    /// Flexure joint bending stiffness at both ends (N m/rad), default 0.
    joint_bending_stiffness: Option<PerStrut>,
    /// Flexure joint torsion stiffness at both ends (N m/rad), default 0.
    joint_torsion_stiffness: Option<PerStrut>,
}

/// The largest magnitude a hexapod parameter may have (SI units; see the module doc).
pub const MAX_MAGNITUDE: f64 = 1e30;

/// A number in short form: plain when moderate (`-5`, `0.4706`), else scientific (`1e300`),
/// never the 300-digit decimal `{}` gives for a huge float.
pub fn short(v: f64) -> String {
    let a = v.abs();
    if v == 0.0 || !v.is_finite() || (1e-4..1e15).contains(&a) {
        format!("{v}")
    } else {
        format!("{v:e}")
    }
}

fn finite(key: &str, v: f64) -> Result<f64> {
    if !v.is_finite() {
        Err(Error::input(format!("{key} must be finite, got {v}")))
    } else if v.abs() > MAX_MAGNITUDE {
        Err(Error::input(format!(
            "{key} = {} is out of range: |value| must be at most {MAX_MAGNITUDE:e} (SI units; \
             larger values overflow the model's products)",
            short(v)
        )))
    } else {
        Ok(v)
    }
}

fn vec3(key: &str, v: &[f64]) -> Result<Vector3<f64>> {
    if v.len() != 3 {
        return Err(Error::input(format!(
            "{key} must have 3 entries [x, y, z], got {}",
            v.len()
        )));
    }
    for (i, x) in v.iter().enumerate() {
        finite(&format!("{key}[{i}]"), *x)?;
    }
    Ok(Vector3::new(v[0], v[1], v[2]))
}

fn six_points(key: &str, v: &[Vec<f64>]) -> Result<[Point3<f64>; 6]> {
    if v.len() != 6 {
        return Err(Error::input(format!(
            "{key} must list 6 joints, got {}",
            v.len()
        )));
    }
    let mut out = [Point3::origin(); 6];
    for (i, p) in v.iter().enumerate() {
        out[i] = Point3::from(vec3(&format!("{key}[{i}]"), p)?);
    }
    Ok(out)
}

fn per_strut(key: &str, v: &PerStrut) -> Result<[f64; 6]> {
    let vals = match v {
        PerStrut::One(x) => [*x; 6],
        PerStrut::Six(xs) => {
            if xs.len() != 6 {
                return Err(Error::input(format!(
                    "{key} must be one number or a list of 6, got a list of {}",
                    xs.len()
                )));
            }
            [xs[0], xs[1], xs[2], xs[3], xs[4], xs[5]]
        }
    };
    for (i, x) in vals.iter().enumerate() {
        finite(&format!("{key}[{i}]"), *x)?;
    }
    Ok(vals)
}

fn nonneg(key: &str, vals: &[f64; 6], strict: bool) -> Result<()> {
    for (i, &x) in vals.iter().enumerate() {
        if (strict && x <= 0.0) || x < 0.0 {
            return Err(Error::input(format!(
                "{key}[{i}] (strut {}) must be {}, got {}",
                i + 1,
                if strict { "positive" } else { "non-negative" },
                short(x)
            )));
        }
    }
    Ok(())
}

/// Parse a TOML hexapod description (`origin` names it in messages).
///
/// # Errors
/// [`Error::Input`] with the key path and the problem.
pub fn parse(text: &str, origin: &str) -> Result<Loaded> {
    let cfg: ConfigFile = toml::from_str(text)
        .map_err(|e| Error::input(format!("{origin}: {}", e.to_string().trim_end())))?;
    let p = &cfg.payload;
    let mass = finite("payload.mass", p.mass)?;
    if mass <= 0.0 {
        return Err(Error::input(format!(
            "payload.mass must be positive, got {}",
            short(mass)
        )));
    }
    if p.inertia.len() != 3 || p.inertia.iter().any(|r| r.len() != 3) {
        return Err(Error::input(
            "payload.inertia must be a 3x3 array of rows [[Ixx, Ixy, Ixz], [..], [..]]",
        ));
    }
    let mut inertia = Matrix3::zeros();
    for r in 0..3 {
        for c in 0..3 {
            inertia[(r, c)] = finite(&format!("payload.inertia[{r}][{c}]"), p.inertia[r][c])?;
        }
    }
    let s = &cfg.struts;
    let ms = per_strut("struts.moving_mass", &s.moving_mass)?;
    nonneg("struts.moving_mass", &ms, false)?;
    let k = per_strut("struts.stiffness", &s.stiffness)?;
    nonneg("struts.stiffness", &k, true)?;
    let b = match (&s.damping, s.alpha) {
        (Some(_), Some(_)) => {
            return Err(Error::input(
                "struts: give either damping or alpha (B = alpha K), not both",
            ));
        }
        (Some(d), None) => per_strut("struts.damping", d)?,
        (None, Some(a)) => {
            let a = finite("struts.alpha", a)?;
            k.map(|ki| a * ki)
        }
        (None, None) => {
            return Err(Error::input(
                "struts: missing damping (N s/m) or alpha (s, B = alpha K)",
            ));
        }
    };
    nonneg("struts.damping", &b, false)?;
    let joint = |key: &str, v: &Option<PerStrut>| -> Result<[f64; 6]> {
        match v {
            None => Ok([0.0; 6]),
            Some(v) => {
                let x = per_strut(key, v)?;
                nonneg(key, &x, false)?;
                Ok(x)
            }
        }
    };
    let kb = joint("struts.joint_bending_stiffness", &s.joint_bending_stiffness)?;
    let kt = joint("struts.joint_torsion_stiffness", &s.joint_torsion_stiffness)?;
    let struts: [Strut; 6] = std::array::from_fn(|i| Strut {
        moving_mass: ms[i],
        stiffness: k[i],
        damping: b[i],
        joints: flexhex::geometry::FlexureJoints::symmetric(kb[i], kt[i]),
    });
    let payload = RigidBody {
        mass,
        inertia_c: inertia,
    };
    let name = cfg.name.clone().unwrap_or_else(|| origin.to_string());
    let geometry_err =
        |e: flexhex::geometry::GeometryError| Error::input(format!("{origin}: geometry: {e}"));
    let (hexapod, validation) = match (&cfg.cubic, &cfg.base, &p.joints) {
        (Some(c), None, None) => {
            if p.com.is_some() {
                return Err(Error::input(
                    "payload.com: with [cubic] give the centre of mass as cubic.com_from_centre",
                ));
            }
            let edge = finite("cubic.edge", c.edge)?;
            let design = CubicDesign {
                name,
                edge,
                strut_length: finite("cubic.strut_length", c.strut_length.unwrap_or(edge))?,
                phi0: finite("cubic.phi0_deg", c.phi0_deg.unwrap_or(0.0))?.to_radians(),
                com_from_centre: match &c.com_from_centre {
                    Some(v) => vec3("cubic.com_from_centre", v)?,
                    None => Vector3::zeros(),
                },
                payload,
                struts,
            };
            cubic_hexapod(&design).map_err(geometry_err)?
        }
        (None, Some(base), Some(pj)) => {
            let base_b = six_points("base.joints", &base.joints)?;
            let top = six_points("payload.joints", pj)?;
            let com = match &p.com {
                Some(v) => vec3("payload.com", v)?,
                None => {
                    return Err(Error::input(
                        "payload.com: missing (centre of mass in {B} at home, m)",
                    ));
                }
            };
            Hexapod::from_home_points(name, base_b, top, Point3::from(com), payload, struts)
                .map_err(geometry_err)?
        }
        (Some(_), _, _) => {
            return Err(Error::input(
                "config: give the geometry either as [cubic] or as base.joints + payload.joints, not both",
            ));
        }
        _ => {
            return Err(Error::input(
                "config: missing geometry: a [cubic] table, or base.joints and payload.joints",
            ));
        }
    };
    flexhex::kinematics::check_home(&hexapod).map_err(geometry_err)?;
    let calibrate = match &cfg.calibrate {
        Some(t) => t.spec()?,
        None => Spec::default(),
    };
    let mut warnings: Vec<String> = validation
        .warnings
        .iter()
        .map(ToString::to_string)
        .collect();
    warnings.extend(plausibility(&hexapod));
    Ok(Loaded {
        hexapod,
        calibrate,
        warnings,
    })
}

/// Read and parse a TOML hexapod file.
///
/// # Errors
/// Unreadable file or [`parse`] errors.
pub fn load_file(path: &Path) -> Result<Loaded> {
    let text = std::fs::read_to_string(path)
        .map_err(|e| Error::input(format!("--config {}: {e}", path.display())))?;
    parse(&text, &path.display().to_string())
}

/// Render a hexapod as TOML in the explicit-joints form (the inverse of [`parse`]).
pub fn to_toml(hex: &Hexapod) -> String {
    let pts = |ps: &[Point3<f64>; 6]| {
        ps.iter()
            .map(|p| format!("  [{:?}, {:?}, {:?}]", p.x, p.y, p.z))
            .collect::<Vec<_>>()
            .join(",\n")
    };
    let com = hex.com_home_b();
    let i = &hex.payload.inertia_c;
    let list = |f: fn(&Strut) -> f64| {
        hex.struts
            .iter()
            .map(|s| format!("{:?}", f(s)))
            .collect::<Vec<_>>()
            .join(", ")
    };
    format!(
        "# flexhex hexapod: joints in {{B}} at the home pose (m), inertia about the centre of mass ({{B}} axes)\n\
         name = {:?}\n\n[base]\njoints = [\n{}\n]\n\n[payload]\njoints = [\n{}\n]\nmass = {:?}\ncom = [{:?}, {:?}, {:?}]\n\
         inertia = [[{:?}, {:?}, {:?}], [{:?}, {:?}, {:?}], [{:?}, {:?}, {:?}]]\n\n[struts]\nmoving_mass = [{}]\nstiffness = [{}]\ndamping = [{}]\n",
        hex.name,
        pts(&hex.base_b),
        pts(&hex.payload_home_b()),
        hex.payload.mass,
        com.x,
        com.y,
        com.z,
        i[(0, 0)],
        i[(0, 1)],
        i[(0, 2)],
        i[(1, 0)],
        i[(1, 1)],
        i[(1, 2)],
        i[(2, 0)],
        i[(2, 1)],
        i[(2, 2)],
        list(|s| s.moving_mass),
        list(|s| s.stiffness),
        list(|s| s.damping),
    ) + &joint_lines(hex)
}

/// The `[struts]` joint-stiffness lines of [`to_toml`]: empty for ideal
/// joints (so existing files are unchanged), else both keys (base-joint values; a hexapod with
/// different base and top joints is written with the base values).
fn joint_lines(hex: &Hexapod) -> String {
    if hex.struts.iter().all(|s| s.joints.is_zero()) {
        return String::new();
    }
    let list = |f: fn(&Strut) -> f64| {
        hex.struts
            .iter()
            .map(|s| format!("{:?}", f(s)))
            .collect::<Vec<_>>()
            .join(", ")
    };
    format!(
        "joint_bending_stiffness = [{}]\njoint_torsion_stiffness = [{}]\n",
        list(|s| s.joints.bending_base),
        list(|s| s.joints.torsion_base)
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn uw_round_trips_through_toml() {
        let uw = flexhex::reference::uw();
        let back = parse(&to_toml(&uw), "uw.toml").unwrap().hexapod;
        for i in 0..6 {
            assert!((back.base_b[i] - uw.base_b[i]).norm() < 1e-15);
            assert!((back.payload_p[i] - uw.payload_p[i]).norm() < 1e-15);
        }
        assert_eq!(back.struts, uw.struts);
    }

    #[test]
    fn errors_name_the_key() {
        let good = to_toml(&flexhex::reference::uw());
        let cases = [
            (
                good.replace("mass = 12.031", "mass = -1.0"),
                "payload.mass must be positive, got -1",
            ),
            (
                good.replace("mass = 12.031", "mass = nan"),
                "payload.mass must be finite, got NaN",
            ),
            (
                good.replace("moving_mass = [0.4706, ", "moving_mass = ["),
                "struts.moving_mass must be one number or a list of 6, got a list of 5",
            ),
            (
                good.replace("stiffness = [100000.0, ", "stiffness = [-5.0, "),
                "struts.stiffness[0] (strut 1) must be positive, got -5",
            ),
            (
                good.replace("[base]", "[base]\ncolour = 1"),
                "unknown field `colour`",
            ),
            (
                good.replace(
                    "stiffness = [100000.0, 100000.0, 100000.0, 100000.0, 100000.0, 100000.0]",
                    "stiffness = \"20e6\"",
                ),
                "a number (all six struts) or a list of six numbers",
            ),
            (
                good.replace(
                    "inertia = [[0.26484, 0.0, 0.0]",
                    "inertia = [[0.26484, 0.0, inf]",
                ),
                "payload.inertia[0][2] must be finite, got inf",
            ),
            (
                good.replace("moving_mass = [0.4706, ", "moving_mass = [1e300, "),
                "struts.moving_mass[0] = 1e300 is out of range",
            ),
            (
                good.replace("stiffness = [100000.0, ", "stiffness = [-1e300, "),
                "struts.stiffness[0] = -1e300 is out of range",
            ),
        ];
        for (text, want) in cases {
            let e = match parse(&text, "bad.toml") {
                Err(e) => e,
                Ok(_) => panic!("accepted: {want}"),
            };
            assert_eq!(e.exit_code(), 2);
            assert!(e.to_string().contains(want), "{e} does not contain {want}");
        }
    }
}
