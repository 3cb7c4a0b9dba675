//! Yang 2016 Fig. 6: the linearized body modes of the 6-MVS about home against the FEM
//! modes, and which parameters set them (log-sensitivities `d ln f / d ln p` by central
//! differences, and two limiting variants: membranes only, massless legs).

use super::{Progress, ScenarioError};
use crate::mvs::modes::{Modes, linear_modes};
use crate::mvs::{Mechanism, MvsParams, ParamWarning};
use crate::reference::yang2016;

/// Settings of the modes study.
#[derive(Debug, Clone, PartialEq)]
pub struct Options {
    /// The parameters (default: Yang 2016 Tables 1-2).
    pub params: MvsParams,
    /// The factor `s` of the central difference: each parameter is scaled by `s` and `1/s`
    /// and `d ln f / d ln p = ln(f(s p) / f(p / s)) / ln(s^2)` (default 1.01).
    pub sensitivity_factor: f64,
}

impl Default for Options {
    fn default() -> Self {
        Options {
            params: yang2016::params(),
            sensitivity_factor: 1.01,
        }
    }
}

/// The linearized modes of one parameter set, compared with Fig. 6.
#[derive(Debug, Clone, PartialEq)]
pub struct ModesComparison {
    /// The modes (frequencies ascending, mass-normalized shapes in Yang's order).
    pub modes: Modes,
    /// The height `H` in force (m).
    pub height: f64,
    /// The actuator rest length `d_0` in force (m).
    pub actuator_rest_length: f64,
    /// The parameter warnings (Table 2's inertia violates `Ixx + Iyy >= Izz`).
    pub warnings: Vec<ParamWarning>,
    /// `100 (f_k - f_FEM,k) / f_FEM,k` against [`yang2016::FEM_FIG6_HZ`] (%).
    pub deviation_percent: [f64; 6],
}

/// The log-sensitivity of the six frequencies to one parameter.
#[derive(Debug, Clone, PartialEq)]
pub struct Sensitivity {
    /// The parameter (field name and the paper's symbol, e.g. `membrane_stiffness k_e`).
    pub parameter: &'static str,
    /// `d ln f_k / d ln p` for modes 1..6.
    pub d_ln_f_d_ln_p: [f64; 6],
}

/// The result of the modes study.
#[derive(Debug, Clone, PartialEq)]
pub struct ModesStudy {
    /// The modes of [`Options::params`] against Fig. 6.
    pub comparison: ModesComparison,
    /// The log-sensitivities, one per scaled parameter.
    pub log_sensitivity: Vec<Sensitivity>,
    /// The frequencies with the flexures' stiffness removed (`k_theta = 1e-9`) (Hz).
    pub membranes_only_hz: [f64; 6],
    /// The frequencies with massless legs (actuator and rod mass 1e-9 kg, no rod inertia) (Hz).
    pub massless_legs_hz: [f64; 6],
    /// Whether every frequency is within 7 % of its FEM value.
    pub within_7_percent_of_fem: bool,
}

/// The linearized modes of `params` against the FEM modes of Fig. 6.
///
/// # Errors
/// [`ScenarioError::Step`] if the mechanism cannot be built or the eigenproblem fails.
pub fn compare(params: &MvsParams) -> Result<ModesComparison, ScenarioError> {
    let m = Mechanism::new(params).map_err(ScenarioError::step("mvs"))?;
    let modes = linear_modes(&m).map_err(ScenarioError::step("mvs modes"))?;
    let fem = yang2016::FEM_FIG6_HZ;
    let deviation_percent =
        std::array::from_fn(|k| (modes.natural_frequencies_hz[k] - fem[k]) / fem[k] * 100.0);
    Ok(ModesComparison {
        modes,
        height: m.height,
        actuator_rest_length: m.d0,
        warnings: params.warnings(),
        deviation_percent,
    })
}

fn freqs(p: &MvsParams) -> Result<[f64; 6], ScenarioError> {
    let m = Mechanism::new(p).map_err(ScenarioError::step("mvs"))?;
    Ok(linear_modes(&m)
        .map_err(ScenarioError::step("mvs modes"))?
        .natural_frequencies_hz)
}

type Scale = fn(&mut MvsParams, f64);

/// Run the modes study.
///
/// # Errors
/// [`ScenarioError::Option`] for a sensitivity factor not above 1; as [`compare`].
pub fn run(o: &Options, progress: &dyn Progress) -> Result<ModesStudy, ScenarioError> {
    let s = o.sensitivity_factor;
    if !(s.is_finite() && s > 1.0) {
        return Err(ScenarioError::option(
            "sensitivity_factor",
            format!("{s} must exceed 1"),
        ));
    }
    let p0 = &o.params;
    let comparison = compare(p0)?;
    let f0 = freqs(p0)?;
    let params: [(&'static str, Scale); 7] = [
        ("membrane_stiffness k_e", |p, s| p.membrane_stiffness *= s),
        ("flexure_stiffness k_theta", |p, s| p.flexure_stiffness *= s),
        ("platform_mass m", |p, s| p.platform_mass *= s),
        ("platform_inertia I", |p, s| p.platform_inertia *= s),
        ("actuator_mass m_di", |p, s| p.actuator_mass *= s),
        ("rod_mass m_si", |p, s| p.rod_mass *= s),
        ("rod_inertia I_si", |p, s| p.rod_inertia_transverse *= s),
    ];
    progress.start("sensitivities", params.len() as u64);
    let mut log_sensitivity = Vec::with_capacity(params.len());
    for (parameter, f) in params {
        let (mut pp, mut pm) = (p0.clone(), p0.clone());
        f(&mut pp, s);
        f(&mut pm, 1.0 / s);
        let (fp, fm) = (freqs(&pp)?, freqs(&pm)?);
        let d_ln_f_d_ln_p = std::array::from_fn(|k| (fp[k] / fm[k]).ln() / (s * s).ln());
        log_sensitivity.push(Sensitivity {
            parameter,
            d_ln_f_d_ln_p,
        });
        progress.advance(1);
    }
    progress.finish();
    let mut no_flex = p0.clone();
    no_flex.flexure_stiffness = 1e-9;
    let mut light_legs = p0.clone();
    light_legs.actuator_mass = 1e-9;
    light_legs.rod_mass = 1e-9;
    light_legs.rod_inertia_transverse = 0.0;
    light_legs.rod_inertia_axial = 0.0;
    let fem = yang2016::FEM_FIG6_HZ;
    Ok(ModesStudy {
        comparison,
        log_sensitivity,
        membranes_only_hz: freqs(&no_flex)?,
        massless_legs_hz: freqs(&light_legs)?,
        within_7_percent_of_fem: (0..6).all(|k| ((f0[k] - fem[k]) / fem[k]).abs() < 0.07),
    })
}
