//! Tolerance study: Monte Carlo over manufacturing variances of a hexapod (joint positions,
//! strut stiffness, damping and moving mass, payload mass, centre of mass and inertia),
//! giving the percentiles of the natural frequencies, of the channel separation and RGA
//! number of each decoupler **designed on the nominal hexapod and applied to the perturbed
//! one**, and of the Cartesian stiffness diagonal; plus the first-order sensitivity of each
//! output to each parameter (central finite differences at the nominal).
//!
//! **Parameters** (61 scalars, in this order, [`Options::parameters`]):
//!
//! | index | parameter | perturbation | std from [`Spread`] |
//! | --- | --- | --- | --- |
//! | 0..18 | base joint `i` centre, x, y, z ({B}) | `q_i += d` (m) | `joint_position_m` |
//! | 18..36 | payload joint `i` centre, x, y, z ({P}) | `p_i += d` (m) | `joint_position_m` |
//! | 36..42 | strut `i` stiffness `k_i` | `k_i *= exp(d)` | `strut_stiffness_rel` |
//! | 42..48 | strut `i` damping `b_i` | `b_i *= exp(d)` | `strut_damping_rel` |
//! | 48..54 | strut `i` moving mass | `m_s,i *= exp(d)` | `strut_moving_mass_rel` |
//! | 54 | payload mass | `m *= exp(d)` | `payload_mass_rel` |
//! | 55..58 | payload centre of mass, x, y, z ({P}) | the body's mass centre moves by `d` (m) in {P}: {P} follows it, the joints stay | `payload_com_m` |
//! | 58..61 | payload inertia `I_xx, I_yy, I_zz` (about the CoM, {P} axes) | `I <- D I D`, `D = diag(exp(d/2))` | `payload_inertia_rel` |
//!
//! Every deviation is `d = std z` with `z ~ N(0, 1)`: a joint position is normal, a relative
//! parameter log-normal (`exp(d) > 0` always, `~ 1 + d` for a small std). `D I D` keeps the
//! inertia symmetric positive definite and scales `I_kk` by exactly `exp(d_k)` (products of
//! inertia scale by `exp((d_j + d_k) / 2)`).
//!
//! **Outputs** ([`Options::outputs`]): the six natural frequencies (Hz, ascending,
//! [`JointSpaceModel::modes`]); per decoupler of [`Options::decouplers`] the worst channel's
//! separation (dB, the smallest over channels of the mean over the band of
//! `20 log10(|G_ii| / max_{j != i} |G_ji|)`, capped at [`SEPARATION_CAP_DB`], the round-off
//! level of `f64`) and the mean RGA number over the band ([`crate::decouple::coupling`]); the
//! diagonal of the Cartesian stiffness about the nominal centre of mass
//! ([`cartesian_stiffness_about`], N m/rad, N/m; `[rx, ry, rz, x, y, z]`). The decouplers are
//! built from the nominal model ([`decouple`], Chen 2001 Ch. 2: J^T eqs. 2.34-2.35, similarity
//! eqs. 2.3-2.13, congruence eqs. 2.15-2.23) and applied to each perturbed plant `T_y G T_u`.
//!
//! **Sensitivities** `S_kj = d(output_k) / d(parameter_j)` by central differences,
//! `(y(d_j = +h_j) - y(d_j = -h_j)) / (2 h_j)`, with `h_j` = [`STEP_REL`] x the mean strut length
//! for a position and [`STEP_REL`] for a relative (log) parameter: per metre for positions,
//! per unit of relative change for the others. The first-order output standard deviation is
//! `sqrt(sum_j (S_kj std_j)^2)` (independent parameters). Caveats: at a repeated natural
//! frequency (a symmetric design) the sorted eigenvalues are not differentiable (the pair
//! splits as `+-|d|`; the central difference gives the pair's mean rate), and near-equal
//! modes couple at second order over their small gap. The separation (a minimum over
//! channels of a maximum over entries) and the RGA number (a sum of moduli, some of which
//! vanish at a symmetric nominal) are piecewise smooth; the RGA number of a decoupler exact at
//! the nominal is at its minimum. There a sensitivity is no first-order prediction and the
//! Monte Carlo percentiles are the measure. The separation of a decoupler exact at the
//! nominal has a cusp: its sensitivities are `None` ([`summarize`]).
//!
//! Experiment `i` draws its 61 standard normals (in the parameter order) from
//! [`experiment_rng`](crate::identify::monte_carlo::experiment_rng)`(seed, i)`, so the study
//! is independent of the thread count and splits into shards ([`super::shard`]).
//! Percentiles are of the successful experiments (an experiment fails when the perturbed
//! hexapod is invalid or singular; failures are counted), with linear interpolation between
//! order statistics (numpy's default): `q`-th percentile at position `q (n - 1) / 100`.

use super::{Progress, ScenarioError};
use crate::decouple::{DecoupleOptions, Decoupler, Method, coupling, decouple};
use crate::geometry::{FlexureJoints, Hexapod, RigidBody, Strut};
use crate::identify::monte_carlo::run_range;
use crate::lti::FreqResponse;
use crate::model::{JointSpaceModel, Problem, cartesian_stiffness_about};
use crate::spatial::Pose;
use nalgebra::{Matrix3, Point3, Quaternion, Translation3, UnitQuaternion, Vector3};
use rand::RngExt;
use rand_distr::StandardNormal;
use serde::{Deserialize, Serialize};

/// What the study computes.
pub const SOURCE: &str = "tolerance study: Monte Carlo over manufacturing variances, nominal decouplers applied to the perturbed plant (Chen 2001 Ch. 2), first-order sensitivities by central differences";

/// Number of varied parameters (see the module doc's table).
pub const N_PARAMETERS: usize = 61;

/// Cap of the channel separation (dB): an exact decoupler leaves off-diagonal terms at the
/// round-off level of `f64` (about -300 dB relative), where the separation means "exact".
pub const SEPARATION_CAP_DB: f64 = 300.0;

/// Finite-difference step of the sensitivities, relative (see the module doc).
pub const STEP_REL: f64 = 1e-6;

/// The percentiles reported (%).
pub const PERCENTILES: [f64; 3] = [5.0, 50.0, 95.0];

/// Manufacturing spread: one standard deviation per kind of parameter. Lengths in metres,
/// relative spreads as fractions (0.05 = 5 %, the std of the log of the factor). Every field
/// defaults to 0 (not varied) when read from a file.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct Spread {
    /// Std of each coordinate of each joint centre, base and payload (m).
    pub joint_position_m: f64,
    /// Relative std of each strut's axial stiffness.
    pub strut_stiffness_rel: f64,
    /// Relative std of each strut's axial damping.
    pub strut_damping_rel: f64,
    /// Relative std of each strut's moving mass.
    pub strut_moving_mass_rel: f64,
    /// Relative std of the payload mass.
    pub payload_mass_rel: f64,
    /// Std of each coordinate of the payload centre of mass in {P} (m).
    pub payload_com_m: f64,
    /// Relative std of each principal-axis moment `I_xx, I_yy, I_zz` of the payload inertia.
    pub payload_inertia_rel: f64,
}

impl Spread {
    /// The `typical` spread of a precision hexapod built with machined joint seats and
    /// catalogue actuators (an engineering assumption, not a figure of the papers):
    /// joint positions 10 um, strut stiffness 5 %, damping 10 %, moving mass 2 %, payload
    /// mass 1 %, payload centre of mass 0.5 mm, payload inertia 5 %.
    pub fn typical() -> Self {
        Self {
            joint_position_m: 10e-6,
            strut_stiffness_rel: 0.05,
            strut_damping_rel: 0.10,
            strut_moving_mass_rel: 0.02,
            payload_mass_rel: 0.01,
            payload_com_m: 0.5e-3,
            payload_inertia_rel: 0.05,
        }
    }

    /// The fields as `(name, value)`, in declaration order.
    pub fn fields(&self) -> [(&'static str, f64); 7] {
        [
            ("joint_position_m", self.joint_position_m),
            ("strut_stiffness_rel", self.strut_stiffness_rel),
            ("strut_damping_rel", self.strut_damping_rel),
            ("strut_moving_mass_rel", self.strut_moving_mass_rel),
            ("payload_mass_rel", self.payload_mass_rel),
            ("payload_com_m", self.payload_com_m),
            ("payload_inertia_rel", self.payload_inertia_rel),
        ]
    }

    /// Check every std is finite and non-negative, and each relative std at most 1.
    ///
    /// # Errors
    /// [`ScenarioError::Option`] naming the field (`--spread <field>`) and its value.
    pub fn check(&self) -> Result<(), ScenarioError> {
        for (name, v) in self.fields() {
            if !(v.is_finite() && v >= 0.0) {
                return Err(ScenarioError::option(
                    format!("--spread {name}"),
                    format!("{v}: must be finite and non-negative"),
                ));
            }
            if name.ends_with("_rel") && v > 1.0 {
                return Err(ScenarioError::option(
                    format!("--spread {name}"),
                    format!("{v}: a relative std above 1 (100 %) is not a tolerance"),
                ));
            }
        }
        Ok(())
    }
}

/// One strut's data in [`HexapodData`] (the fields of [`Strut`] and its [`FlexureJoints`]).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct StrutData {
    /// Moving mass (kg).
    pub moving_mass: f64,
    /// Axial stiffness (N/m).
    pub stiffness: f64,
    /// Axial damping (N s/m).
    pub damping: f64,
    /// Base joint bending stiffness (N m/rad).
    pub bending_base: f64,
    /// Payload joint bending stiffness (N m/rad).
    pub bending_top: f64,
    /// Base joint torsion stiffness (N m/rad).
    pub torsion_base: f64,
    /// Payload joint torsion stiffness (N m/rad).
    pub torsion_top: f64,
}

/// A [`Hexapod`] as plain serializable data (so the options travel in a shard's partial
/// file); [`HexapodData::from_hexapod`] and [`HexapodData::hexapod`] convert exactly.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct HexapodData {
    /// The hexapod's name.
    pub name: String,
    /// Base joint centres in {B} (m).
    pub base_b: [[f64; 3]; 6],
    /// Payload joint centres in {P} (m).
    pub payload_p: [[f64; 3]; 6],
    /// Home position of {P}'s origin in {B} (m).
    pub home_translation_b: [f64; 3],
    /// Home orientation of {P} in {B}, unit quaternion `[i, j, k, w]`.
    pub home_rotation_ijkw: [f64; 4],
    /// The six struts.
    pub struts: [StrutData; 6],
    /// Payload mass (kg).
    pub payload_mass: f64,
    /// Payload inertia about its centre of mass, {P} axes (kg m^2), rows.
    pub payload_inertia_c: [[f64; 3]; 3],
}

impl HexapodData {
    /// The data of `hex`.
    pub fn from_hexapod(hex: &Hexapod) -> Self {
        let q = hex.home_bp.rotation.coords;
        let t = hex.home_bp.translation.vector;
        Self {
            name: hex.name.clone(),
            base_b: hex.base_b.map(|p| [p.x, p.y, p.z]),
            payload_p: hex.payload_p.map(|p| [p.x, p.y, p.z]),
            home_translation_b: [t.x, t.y, t.z],
            home_rotation_ijkw: [q[0], q[1], q[2], q[3]],
            struts: hex.struts.map(|s| StrutData {
                moving_mass: s.moving_mass,
                stiffness: s.stiffness,
                damping: s.damping,
                bending_base: s.joints.bending_base,
                bending_top: s.joints.bending_top,
                torsion_base: s.joints.torsion_base,
                torsion_top: s.joints.torsion_top,
            }),
            payload_mass: hex.payload.mass,
            payload_inertia_c: std::array::from_fn(|i| {
                std::array::from_fn(|j| hex.payload.inertia_c[(i, j)])
            }),
        }
    }

    /// The hexapod (not validated; [`JointSpaceModel::new`] validates).
    pub fn hexapod(&self) -> Hexapod {
        let [i, j, k, w] = self.home_rotation_ijkw;
        let [tx, ty, tz] = self.home_translation_b;
        Hexapod {
            name: self.name.clone(),
            base_b: self.base_b.map(|p| Point3::new(p[0], p[1], p[2])),
            payload_p: self.payload_p.map(|p| Point3::new(p[0], p[1], p[2])),
            home_bp: Pose::from_parts(
                Translation3::new(tx, ty, tz),
                UnitQuaternion::new_unchecked(Quaternion::new(w, i, j, k)),
            ),
            struts: self.struts.map(|s| Strut {
                moving_mass: s.moving_mass,
                stiffness: s.stiffness,
                damping: s.damping,
                joints: FlexureJoints {
                    bending_base: s.bending_base,
                    bending_top: s.bending_top,
                    torsion_base: s.torsion_base,
                    torsion_top: s.torsion_top,
                },
            }),
            payload: RigidBody {
                mass: self.payload_mass,
                inertia_c: Matrix3::from_fn(|r, c| self.payload_inertia_c[r][c]),
            },
        }
    }
}

/// A decoupler of the study, designed on the nominal model.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum DecouplerKind {
    /// `J^T` (Chen 2001 eqs. 2.34-2.35).
    JacobianTranspose,
    /// Similarity `V` (eqs. 2.3-2.13; needs scaled-identity `B`, `K` at the nominal).
    Similarity,
    /// Congruence `C` (eqs. 2.15-2.23; needs `B = alpha K` at the nominal).
    Congruence,
}

impl DecouplerKind {
    /// The name as in `flexhex decouple --method` and the JSON.
    pub fn name(self) -> &'static str {
        self.method().name()
    }

    fn method(self) -> Method {
        match self {
            DecouplerKind::JacobianTranspose => Method::JacobianTranspose,
            DecouplerKind::Similarity => Method::Similarity,
            DecouplerKind::Congruence => Method::Congruence,
        }
    }
}

/// The six-channel problem the decouplers are measured on.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum ProblemKind {
    /// Quiet box: motor forces to payload strut-axis motion `p_s`.
    Quiet,
    /// Dirty box: motor forces to base forces `f_b` (the default, as `flexhex decouple`).
    Dirty,
}

impl ProblemKind {
    fn problem(self) -> Problem {
        match self {
            ProblemKind::Quiet => Problem::Quiet,
            ProblemKind::Dirty => Problem::Dirty,
        }
    }
}

/// Options of the study.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Options {
    /// The nominal hexapod.
    pub hexapod: HexapodData,
    /// The manufacturing spread.
    pub spread: Spread,
    /// Monte Carlo experiments, at least 2. Default 1000.
    pub experiments: usize,
    /// Seed of every random draw. Default 1.
    pub seed: u64,
    /// The problem of the decouplers. Default dirty.
    pub problem: ProblemKind,
    /// Band of the coupling metrics `[lo, hi]` (Hz); `None` (default): from half the lowest
    /// to twice the highest nominal natural frequency.
    pub band_hz: Option<[f64; 2]>,
    /// Log-spaced frequencies in the band, at least 2. Default 50.
    pub band_points: usize,
    /// The decouplers, each designed on the nominal model. Default J^T, similarity,
    /// congruence. One whose precondition the nominal model does not meet is skipped and
    /// reported ([`Outcome::skipped_decouplers`]).
    pub decouplers: Vec<DecouplerKind>,
}

impl Options {
    /// The default options for the nominal hexapod `hex` and spread `spread`.
    pub fn new(hex: &Hexapod, spread: Spread) -> Self {
        Self {
            hexapod: HexapodData::from_hexapod(hex),
            spread,
            experiments: 1000,
            seed: 1,
            problem: ProblemKind::Dirty,
            band_hz: None,
            band_points: 50,
            decouplers: vec![
                DecouplerKind::JacobianTranspose,
                DecouplerKind::Similarity,
                DecouplerKind::Congruence,
            ],
        }
    }

    /// The 61 parameters (name, unit, std), in the order of the module doc's table.
    pub fn parameters(&self) -> Vec<Parameter> {
        let s = &self.spread;
        let mut v = Vec::with_capacity(N_PARAMETERS);
        for (which, what) in [("base", "q"), ("payload", "p")] {
            for i in 1..=6 {
                for axis in ["x", "y", "z"] {
                    v.push(Parameter {
                        name: format!("{which}_joint{i}_{axis}"),
                        unit: "m",
                        std: s.joint_position_m,
                        description: format!("{which} joint {i} centre {what}_{i}, {axis}"),
                    });
                }
            }
        }
        for (field, std, what) in [
            ("stiffness", s.strut_stiffness_rel, "axial stiffness"),
            ("damping", s.strut_damping_rel, "axial damping"),
            ("moving_mass", s.strut_moving_mass_rel, "moving mass"),
        ] {
            for i in 1..=6 {
                v.push(Parameter {
                    name: format!("strut{i}_{field}"),
                    unit: "relative",
                    std,
                    description: format!("strut {i} {what}, log of the factor"),
                });
            }
        }
        v.push(Parameter {
            name: "payload_mass".into(),
            unit: "relative",
            std: s.payload_mass_rel,
            description: "payload mass, log of the factor".into(),
        });
        for axis in ["x", "y", "z"] {
            v.push(Parameter {
                name: format!("payload_com_{axis}"),
                unit: "m",
                std: s.payload_com_m,
                description: format!("payload centre of mass shift in {{P}}, {axis}"),
            });
        }
        for axis in ["xx", "yy", "zz"] {
            v.push(Parameter {
                name: format!("payload_inertia_{axis}"),
                unit: "relative",
                std: s.payload_inertia_rel,
                description: format!("payload inertia I_{axis}, log of the factor"),
            });
        }
        v
    }

    /// The outputs (name, unit) for the decouplers `decouplers`, in the order of
    /// [`ExperimentResult::outputs`].
    pub fn outputs(decouplers: &[DecouplerKind]) -> Vec<(String, &'static str)> {
        let mut v: Vec<(String, &'static str)> =
            (1..=6).map(|i| (format!("mode{i}_hz"), "Hz")).collect();
        for d in decouplers {
            v.push((format!("separation_db.{}", d.name()), "dB"));
        }
        for d in decouplers {
            v.push((format!("rga_number.{}", d.name()), "1"));
        }
        for (axis, unit) in [
            ("rx", "N m/rad"),
            ("ry", "N m/rad"),
            ("rz", "N m/rad"),
            ("x", "N/m"),
            ("y", "N/m"),
            ("z", "N/m"),
        ] {
            v.push((format!("stiffness_{axis}"), unit));
        }
        v
    }
}

/// One varied parameter.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Parameter {
    /// Its name, e.g. `base_joint3_y`, `strut2_stiffness`.
    pub name: String,
    /// `m` (a position) or `relative` (the log of a factor).
    pub unit: &'static str,
    /// Its standard deviation under the spread (unit as `unit`).
    pub std: f64,
    /// In words.
    pub description: String,
}

/// The raw result of one experiment: the outputs in [`Options::outputs`] order, `None` when
/// the perturbed hexapod is invalid or its model fails.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ExperimentResult {
    /// The outputs, or `None` for a failed experiment.
    pub outputs: Option<Vec<f64>>,
}

/// Statistics of one output over the experiments.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct OutputStats {
    /// Its name (see [`Options::outputs`]).
    pub name: String,
    /// Its unit.
    pub unit: &'static str,
    /// The nominal hexapod's value.
    pub nominal: f64,
    /// 5th, 50th and 95th percentiles ([`PERCENTILES`]).
    pub percentiles: [f64; 3],
    /// Mean.
    pub mean: f64,
    /// Sample standard deviation (denominator `n - 1`).
    pub std: f64,
    /// First-order prediction of the std, `sqrt(sum_j (S_kj std_j)^2)`; `None` if a
    /// sensitivity is undefined.
    pub first_order_std: Option<f64>,
}

/// A decoupler left out because the nominal model does not meet its precondition.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Skipped {
    /// The decoupler's name.
    pub decoupler: &'static str,
    /// Why (the precondition's error).
    pub reason: String,
}

/// The result of the study (serialized as `tolerance.json` of `flexhex tolerance`).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Outcome {
    /// [`SOURCE`].
    pub source: &'static str,
    /// The nominal hexapod's name.
    pub hexapod: String,
    /// The seed.
    pub seed: u64,
    /// Experiments run.
    pub experiments: usize,
    /// Experiments whose perturbed hexapod failed (excluded from the statistics).
    pub failures: usize,
    /// The spread.
    pub spread: Spread,
    /// The decouplers' problem (`quiet` or `dirty`).
    pub problem: ProblemKind,
    /// Band of the coupling metrics (Hz).
    pub band_hz: [f64; 2],
    /// Frequencies in the band.
    pub band_points: usize,
    /// The decouplers measured (names), in output order.
    pub decouplers: Vec<&'static str>,
    /// The decouplers skipped, with the reason.
    pub skipped_decouplers: Vec<Skipped>,
    /// The percentiles reported (%).
    pub percentile_levels: [f64; 3],
    /// Statistics per output.
    pub outputs: Vec<OutputStats>,
    /// The parameters, in sensitivity column order.
    pub parameters: Vec<Parameter>,
    /// Finite-difference steps `h_j` (parameter units).
    pub steps: Vec<f64>,
    /// `S[k][j] = d(output_k) / d(parameter_j)` (output unit per parameter unit); `None`
    /// where a perturbed evaluation failed.
    pub sensitivities: Vec<Vec<Option<f64>>>,
}

/// The nominal design: the decouplers, the band grid and the reference point, shared by
/// every evaluation.
struct Design {
    decouplers: Vec<(DecouplerKind, Decoupler)>,
    skipped: Vec<Skipped>,
    grid: Vec<f64>,
    band: [f64; 2],
    nominal: Hexapod,
    /// Mean strut length at home (m), the scale of the position steps.
    mean_length: f64,
}

fn check(o: &Options) -> Result<usize, ScenarioError> {
    if o.experiments < 2 {
        return Err(ScenarioError::option(
            "--experiments",
            format!(
                "{}: at least 2 are needed for a standard deviation",
                o.experiments
            ),
        ));
    }
    if o.band_points < 2 {
        return Err(ScenarioError::option(
            "band_points",
            format!("{}: at least 2 are needed", o.band_points),
        ));
    }
    if let Some([lo, hi]) = o.band_hz
        && !(lo.is_finite() && hi.is_finite() && lo > 0.0 && hi > lo)
    {
        return Err(ScenarioError::option(
            "--band",
            format!("{lo} {hi}: need 0 < LO < HI"),
        ));
    }
    o.spread.check()?;
    Ok(o.experiments)
}

fn design(o: &Options) -> Result<Design, ScenarioError> {
    let nominal = o.hexapod.hexapod();
    let model = JointSpaceModel::new(&nominal).map_err(|e| {
        ScenarioError::option(
            "hexapod",
            format!("{}: the nominal model: {e}", nominal.name),
        )
    })?;
    let band = match o.band_hz {
        Some(b) => b,
        None => {
            let f = model
                .modes()
                .map_err(ScenarioError::step("nominal modes"))?
                .natural_frequencies_hz;
            if !(f[0] > 0.0 && f[5].is_finite()) {
                return Err(ScenarioError::option(
                    "--band",
                    format!(
                        "the nominal modes {} .. {} Hz give no default band: give --band LO HI",
                        f[0], f[5]
                    ),
                ));
            }
            [0.5 * f[0], 2.0 * f[5]]
        }
    };
    let grid = crate::lti::log_grid_hz(band[0], band[1], o.band_points)
        .map_err(|e| ScenarioError::option("--band", e.to_string()))?;
    let mut decouplers = Vec::new();
    let mut skipped = Vec::new();
    for &d in &o.decouplers {
        match decouple(
            &model,
            d.method(),
            o.problem.problem(),
            DecoupleOptions::default(),
        ) {
            Ok(dec) => decouplers.push((d, dec)),
            Err(e) => skipped.push(Skipped {
                decoupler: d.name(),
                reason: e.to_string(),
            }),
        }
    }
    let mean_length = nominal.home_lengths().iter().sum::<f64>() / 6.0;
    Ok(Design {
        decouplers,
        skipped,
        grid,
        band,
        nominal,
        mean_length,
    })
}

/// The hexapod with parameter deviations `d` (61, module doc's table) applied to `nominal`.
/// A zero deviation leaves its parameter bit-identical.
fn perturbed(nominal: &Hexapod, d: &[f64; N_PARAMETERS]) -> Hexapod {
    let mut h = nominal.clone();
    let add = |x: &mut f64, v: f64| {
        if v != 0.0 {
            *x += v;
        }
    };
    let scale = |x: &mut f64, v: f64| {
        if v != 0.0 {
            *x *= v.exp();
        }
    };
    for i in 0..6 {
        for a in 0..3 {
            add(&mut h.base_b[i][a], d[3 * i + a]);
            add(&mut h.payload_p[i][a], d[18 + 3 * i + a]);
        }
        scale(&mut h.struts[i].stiffness, d[36 + i]);
        scale(&mut h.struts[i].damping, d[42 + i]);
        scale(&mut h.struts[i].moving_mass, d[48 + i]);
    }
    scale(&mut h.payload.mass, d[54]);
    let com = Vector3::new(d[55], d[56], d[57]);
    if com != Vector3::zeros() {
        // {P} follows the mass centre: the joints keep their place in the body.
        for p in h.payload_p.iter_mut() {
            *p -= com;
        }
        let shift = h.home_bp.rotation * com;
        h.home_bp.translation.vector += shift;
    }
    if d[58..61].iter().any(|&v| v != 0.0) {
        let dm = Matrix3::from_diagonal(&Vector3::new(
            (0.5 * d[58]).exp(),
            (0.5 * d[59]).exp(),
            (0.5 * d[60]).exp(),
        ));
        h.payload.inertia_c = dm * h.payload.inertia_c * dm;
    }
    h
}

/// The outputs of the hexapod with deviations `d`, `None` when it is invalid or its model
/// fails.
fn evaluate(des: &Design, o: &Options, d: &[f64; N_PARAMETERS]) -> Option<Vec<f64>> {
    let hex = perturbed(&des.nominal, d);
    let model = JointSpaceModel::new(&hex).ok()?;
    let modes = model.modes().ok()?.natural_frequencies_hz;
    let mut out: Vec<f64> = modes.to_vec();
    let g = model
        .frequency_response(o.problem.problem(), &des.grid)
        .ok()?;
    let mut rga = Vec::with_capacity(des.decouplers.len());
    for (_, dec) in &des.decouplers {
        let gd: Vec<nalgebra::DMatrix<nalgebra::Complex<f64>>> = dec
            .apply(&g)
            .iter()
            .map(|m| nalgebra::DMatrix::from_iterator(6, 6, m.iter().copied()))
            .collect();
        let c = coupling(&FreqResponse::new(des.grid.clone(), gd));
        let worst = c
            .mean_separation_db()
            .iter()
            .fold(f64::INFINITY, |a, &s| a.min(s.min(SEPARATION_CAP_DB)));
        out.push(worst);
        rga.push(c.mean_rga_number());
    }
    out.extend(rga);
    // The nominal centre of mass in the perturbed {P}: -shift.
    let o_p = Point3::new(-d[55], -d[56], -d[57]);
    let k = cartesian_stiffness_about(&hex, &o_p).ok()?;
    out.extend((0..6).map(|i| k[(i, i)]));
    out.iter().all(|v| v.is_finite()).then_some(out)
}

/// The standard deviations of the 61 parameters (module doc's table).
fn stds(s: &Spread) -> [f64; N_PARAMETERS] {
    std::array::from_fn(|j| match j {
        0..36 => s.joint_position_m,
        36..42 => s.strut_stiffness_rel,
        42..48 => s.strut_damping_rel,
        48..54 => s.strut_moving_mass_rel,
        54 => s.payload_mass_rel,
        55..58 => s.payload_com_m,
        _ => s.payload_inertia_rel,
    })
}

/// Run the experiments `range` (0-based, within `0..o.experiments`) in parallel, reported to
/// `progress` as one stage of `range.len()` units. Indices past the study are not run.
///
/// # Errors
/// [`ScenarioError::Option`] for bad options or an invalid nominal hexapod.
pub fn run_experiments(
    o: &Options,
    range: std::ops::Range<usize>,
    progress: &dyn Progress,
) -> Result<Vec<ExperimentResult>, ScenarioError> {
    let total = check(o)?;
    let des = design(o)?;
    let range = range.start.min(total)..range.end.min(total);
    let sigma = stds(&o.spread);
    progress.start("tolerance experiments", range.len() as u64);
    let results = run_range(
        o.seed,
        range,
        |_, rng| {
            let d: [f64; N_PARAMETERS] =
                std::array::from_fn(|j| sigma[j] * rng.sample::<f64, _>(StandardNormal));
            ExperimentResult {
                outputs: evaluate(&des, o, &d),
            }
        },
        || progress.advance(1),
    );
    progress.finish();
    Ok(results)
}

/// Run the study: [`summarize`]`(`[`run_experiments`]`(all))`.
///
/// # Errors
/// As [`run_experiments`] and [`summarize`].
pub fn run(o: &Options, progress: &dyn Progress) -> Result<Outcome, ScenarioError> {
    let total = check(o)?;
    summarize(o, run_experiments(o, 0..total, progress)?)
}

/// Linear-interpolation percentile `q` (%) of ascending `sorted` (non-empty).
pub(crate) fn percentile(sorted: &[f64], q: f64) -> f64 {
    let pos = q / 100.0 * (sorted.len() - 1) as f64;
    let lo = pos.floor() as usize;
    let hi = (lo + 1).min(sorted.len() - 1);
    let frac = pos - lo as f64;
    if frac == 0.0 {
        sorted[lo]
    } else {
        sorted[lo] + frac * (sorted[hi] - sorted[lo])
    }
}

/// First-order sensitivities at the nominal ([`sensitivities`]).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Sensitivities {
    /// `S[k][j] = d(output_k) / d(parameter_j)` (output unit per parameter unit), `None`
    /// where a perturbed evaluation failed.
    pub matrix: Vec<Vec<Option<f64>>>,
    /// The finite-difference steps `h_j` (parameter units).
    pub steps: Vec<f64>,
}

/// The first-order sensitivities `S[k][j]` of the outputs to the parameters at the nominal
/// (central differences, module doc) and the steps `h_j`.
///
/// # Errors
/// [`ScenarioError`] as [`run_experiments`].
pub fn sensitivities(o: &Options) -> Result<Sensitivities, ScenarioError> {
    check(o)?;
    let des = design(o)?;
    let n_out = Options::outputs(&des.decouplers.iter().map(|(k, _)| *k).collect::<Vec<_>>()).len();
    let steps: Vec<f64> = (0..N_PARAMETERS)
        .map(|j| match j {
            0..36 | 55..58 => STEP_REL * des.mean_length,
            _ => STEP_REL,
        })
        .collect();
    let cols: Vec<Option<Vec<f64>>> = {
        use rayon::prelude::*;
        (0..N_PARAMETERS)
            .into_par_iter()
            .map(|j| {
                let mut d = [0.0; N_PARAMETERS];
                d[j] = steps[j];
                let plus = evaluate(&des, o, &d)?;
                d[j] = -steps[j];
                let minus = evaluate(&des, o, &d)?;
                Some(
                    plus.iter()
                        .zip(&minus)
                        .map(|(p, m)| (p - m) / (2.0 * steps[j]))
                        .collect(),
                )
            })
            .collect()
    };
    let s = (0..n_out)
        .map(|k| {
            cols.iter()
                .map(|c| c.as_ref().and_then(|c| c.get(k).copied()))
                .collect()
        })
        .collect();
    Ok(Sensitivities { matrix: s, steps })
}

/// The statistics from the results of all `o.experiments` experiments, in experiment order,
/// with the nominal values and the sensitivities ([`sensitivities`]; those of the separation
/// of a decoupler exact at the nominal, at [`SEPARATION_CAP_DB`], are `None`: a cusp).
///
/// # Errors
/// [`ScenarioError::Option`] for bad options or an invalid nominal; [`ScenarioError::Step`]
/// (`merge`) if `results` does not hold one result per experiment, (`statistics`) if every
/// experiment failed, (`nominal`) if the nominal evaluation fails.
pub fn summarize(o: &Options, results: Vec<ExperimentResult>) -> Result<Outcome, ScenarioError> {
    let total = check(o)?;
    if results.len() != total {
        return Err(ScenarioError::Step {
            step: "merge".into(),
            message: format!(
                "{} experiment results, the study has {total}",
                results.len()
            ),
        });
    }
    let des = design(o)?;
    let kinds: Vec<DecouplerKind> = des.decouplers.iter().map(|(k, _)| *k).collect();
    let names = Options::outputs(&kinds);
    let nominal = evaluate(&des, o, &[0.0; N_PARAMETERS]).ok_or_else(|| ScenarioError::Step {
        step: "nominal".into(),
        message: "the nominal hexapod's outputs are not finite".into(),
    })?;
    let ok: Vec<&Vec<f64>> = results
        .iter()
        .filter_map(|r| r.outputs.as_ref())
        .filter(|v| v.len() == names.len())
        .collect();
    if ok.len() < 2 {
        return Err(ScenarioError::Step {
            step: "statistics".into(),
            message: format!(
                "{} of {total} experiments succeeded; at least 2 are needed (the spread makes the hexapod invalid)",
                ok.len()
            ),
        });
    }
    let Sensitivities {
        matrix: mut sens,
        steps,
    } = sensitivities(o)?;
    // A decoupler exact at the nominal (separation at the cap) has a cusp there: no
    // first-order sensitivity of its separation.
    for (k, (name, _)) in names.iter().enumerate() {
        if name.starts_with("separation_db.") && nominal[k] >= SEPARATION_CAP_DB {
            sens[k].iter_mut().for_each(|v| *v = None);
        }
    }
    let sigma = stds(&o.spread);
    let n = ok.len() as f64;
    let outputs = names
        .iter()
        .enumerate()
        .map(|(k, (name, unit))| {
            let mut v: Vec<f64> = ok.iter().map(|r| r[k]).collect();
            // Deviations from the first value: the mean of equal values is that value.
            let mean = v[0] + v.iter().map(|x| x - v[0]).sum::<f64>() / n;
            let var = v.iter().map(|x| (x - mean) * (x - mean)).sum::<f64>() / (n - 1.0);
            v.sort_by(f64::total_cmp);
            let first_order_std = sens[k]
                .iter()
                .zip(&sigma)
                .map(|(s, sd)| s.map(|s| (s * sd) * (s * sd)))
                .sum::<Option<f64>>()
                .map(f64::sqrt);
            OutputStats {
                name: name.clone(),
                unit,
                nominal: nominal[k],
                percentiles: PERCENTILES.map(|q| percentile(&v, q)),
                mean,
                std: var.sqrt(),
                first_order_std,
            }
        })
        .collect();
    Ok(Outcome {
        source: SOURCE,
        hexapod: o.hexapod.name.clone(),
        seed: o.seed,
        experiments: total,
        failures: total - ok.len(),
        spread: o.spread,
        problem: o.problem,
        band_hz: des.band,
        band_points: o.band_points,
        decouplers: kinds.iter().map(|k| k.name()).collect(),
        skipped_decouplers: des.skipped,
        percentile_levels: PERCENTILES,
        outputs,
        parameters: o.parameters(),
        steps,
        sensitivities: sens,
    })
}

/// The outputs of the hexapod with parameter deviations `d` (61, in the module doc's order;
/// positions in m, relative parameters as the log of the factor), as the experiments
/// compute them: to check a sensitivity against a direct rerun. `None` when the perturbed
/// hexapod fails.
///
/// # Errors
/// [`ScenarioError`] for bad options or an invalid nominal.
pub fn outputs_at(o: &Options, d: &[f64; N_PARAMETERS]) -> Result<Option<Vec<f64>>, ScenarioError> {
    check(o)?;
    let des = design(o)?;
    Ok(evaluate(&des, o, d))
}

crate::scenario::shard::impl_monte_carlo!("tolerance");
