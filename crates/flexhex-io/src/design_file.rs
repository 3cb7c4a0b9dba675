//! The controller design file read by `flexhex control --design` and by the `--loop FILE` of
//! `flexhex transmissibility` / `compliance` (format in the `control` verb's documentation and
//! `tests/data/control/design_example.toml`).

use crate::error::{Error, Result};
use flexhex::control::design::iff_max_damping;
use flexhex::control::{ChannelPlant, Compensator, LoopShape, PlantOutput};
use flexhex::{Matrix6, Vector6};
use serde::Deserialize;
use std::f64::consts::PI;

const TWO_PI: f64 = 2.0 * PI;

/// A design file whose top-level values are checked: sample rate, prewarp, channel count,
/// grid, transforms and limits (the channels' own keys are checked when they are built).
#[derive(Debug, Clone)]
pub struct Design {
    /// Controller sample rate (Hz) and its period `dt = 1 / sample_rate_hz` (s).
    pub sample_rate_hz: f64,
    /// Sample period (s).
    pub dt: f64,
    /// Tustin prewarp frequency (rad/s).
    pub prewarp_rad_s: Option<f64>,
    /// Analysis grid: lowest and highest frequency (Hz) and number of points (default
    /// 0.01 Hz to 0.999 Nyquist, 4000 points).
    pub f_min_hz: f64,
    /// Highest grid frequency (Hz).
    pub f_max_hz: f64,
    /// Number of grid points.
    pub points: usize,
    /// Input transform `T_u` (identity by default).
    pub t_u: Matrix6,
    /// Output transform `T_y` (identity by default).
    pub t_y: Matrix6,
    /// Per-strut command limit (N), if any.
    pub u_max: Option<Vector6>,
}

impl Design {
    /// Check the top-level values of a parsed design file.
    ///
    /// # Errors
    /// [`Error::Input`] naming the TOML key and value.
    pub fn check(cfg: &DesignFile) -> Result<Design> {
        let fs = cfg.sample_rate_hz;
        if !(fs.is_finite() && fs > 0.0) {
            return Err(Error::input(format!(
                "sample_rate_hz must be positive and finite, got {fs}"
            )));
        }
        let dt = 1.0 / fs;
        let prewarp_rad_s = cfg.prewarp_hz.map(|f| TWO_PI * f);
        if let Some(f) = cfg.prewarp_hz
            && !(f.is_finite() && f > 0.0 && f < fs / 2.0)
        {
            return Err(Error::input(format!(
                "prewarp_hz must lie in (0, sample_rate_hz/2 = {}), got {f}",
                fs / 2.0
            )));
        }
        if cfg.channel.is_empty() || cfg.channel.len() > 6 {
            return Err(Error::input(format!(
                "channel: give 1 to 6 [[channel]] tables, got {}",
                cfg.channel.len()
            )));
        }
        let g = cfg.grid.as_ref();
        let f_min = g.and_then(|g| g.f_min_hz).unwrap_or(0.01);
        let f_max = g.and_then(|g| g.f_max_hz).unwrap_or(0.999 * fs / 2.0);
        let points = g.and_then(|g| g.points).unwrap_or(4000);
        let t_u = matrix6(
            "transforms.input",
            &cfg.transforms.as_ref().and_then(|t| t.input.clone()),
        )?;
        let t_y = matrix6(
            "transforms.output",
            &cfg.transforms.as_ref().and_then(|t| t.output.clone()),
        )?;
        let u_max = match cfg.limits.as_ref().map(|l| &l.u_max) {
            None => None,
            Some(PerStrut::One(v)) => Some(Vector6::repeat(*v)),
            Some(PerStrut::Six(v)) => {
                if v.len() != 6 {
                    return Err(Error::input(format!(
                        "limits.u_max must be one number or a list of 6, got a list of {}",
                        v.len()
                    )));
                }
                Some(Vector6::from_column_slice(v))
            }
        };
        if let Some(u) = &u_max
            && let Some((i, v)) = u
                .iter()
                .enumerate()
                .find(|(_, v)| !(v.is_finite() && **v > 0.0))
        {
            return Err(Error::input(format!(
                "limits.u_max[{i}] (strut {}) must be positive and finite, got {v}",
                i + 1
            )));
        }
        Ok(Design {
            sample_rate_hz: fs,
            dt,
            prewarp_rad_s,
            f_min_hz: f_min,
            f_max_hz: f_max,
            points,
            t_u,
            t_y,
            u_max,
        })
    }

    /// The logarithmic analysis grid (rad/s); call after checking `points` against the
    /// memory budget.
    ///
    /// # Errors
    /// [`Error::Input`] for an empty or reversed range.
    pub fn grid_rad_s(&self) -> Result<Vec<f64>> {
        let (f_min, f_max, points) = (self.f_min_hz, self.f_max_hz, self.points);
        flexhex::lti::log_grid_rad(TWO_PI * f_min, TWO_PI * f_max, points).map_err(|e| {
            Error::input(format!(
                "grid (f_min_hz = {f_min}, f_max_hz = {f_max}, points = {points}): {e}"
            ))
        })
    }
}

/// Read and parse a design file; `flag` names the option in error messages.
///
/// # Errors
/// [`Error::Input`] for an unreadable or malformed file.
pub fn read(flag: &str, path: &std::path::Path) -> Result<DesignFile> {
    let origin = path.display().to_string();
    let text = std::fs::read_to_string(path)
        .map_err(|e| Error::input(format!("{flag} {origin}: cannot read: {e}")))?;
    parse(flag, &text, &origin)
}

/// Parse the text of a design file; `flag` and `origin` (the file name) name it in errors.
///
/// # Errors
/// [`Error::Input`] for malformed TOML or an unknown key.
pub fn parse(flag: &str, text: &str, origin: &str) -> Result<DesignFile> {
    toml::from_str(text).map_err(|e| Error::input(format!("{flag} {origin}: {e}")))
}

#[derive(Deserialize, Debug)]
#[serde(deny_unknown_fields)]
/// A parsed design file (the keys of `flexhex control --help`).
pub struct DesignFile {
    /// Controller sample rate (Hz).
    pub sample_rate_hz: f64,
    /// Tustin pre-warping frequency (Hz); none: plain Tustin.
    pub prewarp_hz: Option<f64>,
    /// The frequency grid of the margins and plots.
    pub grid: Option<GridTable>,
    /// The decoupling transforms around the SISO channels (identity when absent).
    pub transforms: Option<Transforms>,
    /// Actuator limits.
    pub limits: Option<Limits>,
    /// The channels `[[channel]]` (one for all six, or six).
    pub channel: Vec<ChannelTable>,
}

/// `[grid]`: a logarithmic frequency grid.
#[derive(Deserialize, Debug)]
#[serde(deny_unknown_fields)]
pub struct GridTable {
    /// Lowest frequency (Hz).
    pub f_min_hz: Option<f64>,
    /// Highest frequency (Hz).
    pub f_max_hz: Option<f64>,
    /// Number of points.
    pub points: Option<usize>,
}

/// `[transforms]`: the 6x6 input and output decoupling transforms (rows).
#[derive(Deserialize, Debug)]
#[serde(deny_unknown_fields)]
pub struct Transforms {
    /// Input transform `T_u` (channel commands to strut forces).
    pub input: Option<Vec<Vec<f64>>>,
    /// Output transform `T_y` (sensor signals to channel outputs).
    pub output: Option<Vec<Vec<f64>>>,
}

/// A value for all six struts or one per strut.
#[derive(Deserialize, Debug)]
#[serde(untagged)]
pub enum PerStrut {
    /// The same value for every strut.
    One(f64),
    /// Six values, strut 1 first.
    Six(Vec<f64>),
}

/// `[limits]`.
#[derive(Deserialize, Debug)]
#[serde(deny_unknown_fields)]
pub struct Limits {
    /// Largest actuator command per strut (N).
    pub u_max: PerStrut,
}

/// `[[channel]]`: one SISO channel of the decoupled plant.
#[derive(Deserialize, Debug)]
#[serde(deny_unknown_fields)]
pub struct ChannelTable {
    /// Channel name in reports.
    pub name: Option<String>,
    /// The channel's plant.
    pub plant: PlantTable,
    #[serde(default)]
    /// Fixed compensator blocks, in series.
    pub compensator: Vec<CompSpec>,
    /// A designed part, in series with the fixed blocks.
    pub design: Option<DesignSpec>,
}

/// `[channel.plant]`: a mass-spring-damper channel `1 / (m s^2 + b s + k)`.
#[derive(Deserialize, Debug)]
#[serde(deny_unknown_fields)]
pub struct PlantTable {
    /// Modal mass (kg).
    pub mass: f64,
    /// Damping (N s/m).
    pub damping: f64,
    /// Stiffness (N/m).
    pub stiffness: f64,
    /// Measured output: `position`, `velocity`, `acceleration` or `force`.
    pub output: String,
}

/// One `[[channel.compensator]]` block, tagged by `type` (frequencies in Hz, as in
/// `flexhex control --help`).
#[derive(Deserialize, Debug, Clone)]
#[serde(tag = "type", rename_all = "snake_case", deny_unknown_fields)]
#[allow(missing_docs)] // the fields are the TOML keys, named in each variant's doc
pub enum CompSpec {
    /// Static gain `k`.
    Gain { k: f64 },
    /// PID with a derivative filter time constant `tf` (s).
    Pid { kp: f64, ki: f64, kd: f64, tf: f64 },
    /// Lead-lag with gain `k`, zero `fz_hz` and pole `fp_hz`.
    LeadLag { k: f64, fz_hz: f64, fp_hz: f64 },
    /// Unit-gain lead giving `phase_deg` at `fc_hz`.
    Lead { fc_hz: f64, phase_deg: f64 },
    /// Notch at `f0_hz` with zero and pole damping ratios.
    Notch {
        f0_hz: f64,
        zeta_z: f64,
        zeta_p: f64,
    },
    /// Integral force feedback `g / (s + 2 pi fi_hz)`.
    Iff { g: f64, fi_hz: f64 },
    /// Direct velocity feedback gain `g`.
    Dvf { g: f64 },
    /// Derivative `g s` filtered at `ff_hz`.
    FilteredDerivative { g: f64, ff_hz: f64 },
    /// Second-order low-pass at `f0_hz` with damping ratio `zeta`.
    Lowpass2 { f0_hz: f64, zeta: f64 },
    /// Integrator `k / s`.
    Integrator { k: f64 },
}

/// `[channel.design]`, tagged by `method`.
#[derive(Deserialize, Debug)]
#[serde(tag = "method", rename_all = "snake_case", deny_unknown_fields)]
#[allow(missing_docs)] // the fields are the TOML keys, named in each variant's doc
pub enum DesignSpec {
    /// Loop shaping to a crossover (Hz) and phase margin (deg), PI zero at `crossover / pi_ratio`.
    LoopShape {
        crossover_hz: f64,
        phase_margin_deg: f64,
        pi_ratio: Option<f64>,
    },
    /// IFF at the gain of maximum damping, integrator corner `fi_hz`.
    Iff { fi_hz: f64 },
}

/// The library compensator of one block; `key` names it in errors.
///
/// # Errors
/// [`Error::Input`] for a non-finite or out-of-range parameter.
pub fn build_comp(key: &str, c: &CompSpec) -> Result<Compensator> {
    let r = match c {
        CompSpec::Gain { k } => Compensator::gain(*k),
        CompSpec::Pid { kp, ki, kd, tf } => Compensator::pid(*kp, *ki, *kd, *tf),
        CompSpec::LeadLag { k, fz_hz, fp_hz } => {
            Compensator::lead_lag(*k, TWO_PI * fz_hz, TWO_PI * fp_hz)
        }
        CompSpec::Lead { fc_hz, phase_deg } => {
            Compensator::lead_at(TWO_PI * fc_hz, phase_deg.to_radians())
        }
        CompSpec::Notch {
            f0_hz,
            zeta_z,
            zeta_p,
        } => Compensator::notch(TWO_PI * f0_hz, *zeta_z, *zeta_p),
        CompSpec::Iff { g, fi_hz } => Compensator::iff(*g, TWO_PI * fi_hz),
        CompSpec::Dvf { g } => Compensator::dvf(*g),
        CompSpec::FilteredDerivative { g, ff_hz } => {
            Compensator::filtered_derivative(*g, TWO_PI * ff_hz)
        }
        CompSpec::Lowpass2 { f0_hz, zeta } => Compensator::lowpass2(TWO_PI * f0_hz, *zeta),
        CompSpec::Integrator { k } => Compensator::integrator(*k),
    };
    r.map_err(|e| {
        Error::input(format!(
            "{key}: {e} (frequencies in the library error are rad/s)"
        ))
    })
}

/// A 6x6 matrix from TOML rows (identity when absent); `key` names it in errors.
///
/// # Errors
/// [`Error::Input`] for a wrong shape or a non-finite entry.
pub fn matrix6(key: &str, v: &Option<Vec<Vec<f64>>>) -> Result<Matrix6> {
    let Some(rows) = v else {
        return Ok(Matrix6::identity());
    };
    if rows.len() != 6 {
        return Err(Error::input(format!(
            "{key} must have 6 rows, got {}",
            rows.len()
        )));
    }
    let mut m = Matrix6::zeros();
    for (i, r) in rows.iter().enumerate() {
        if r.len() != 6 {
            return Err(Error::input(format!(
                "{key}[{i}] must have 6 entries, got {}",
                r.len()
            )));
        }
        for (j, x) in r.iter().enumerate() {
            if !x.is_finite() {
                return Err(Error::input(format!(
                    "{key}[{i}][{j}] must be finite, got {x}"
                )));
            }
            m[(i, j)] = *x;
        }
    }
    Ok(m)
}

/// The library channel plant of a `[channel.plant]` table.
///
/// # Errors
/// [`Error::Input`] for a negative or non-finite parameter or an unknown output.
pub fn plant_of(key: &str, p: &PlantTable) -> Result<ChannelPlant> {
    let output = match p.output.as_str() {
        "position" => PlantOutput::Position,
        "velocity" => PlantOutput::Velocity,
        "acceleration" => PlantOutput::Acceleration,
        "force" => PlantOutput::Force,
        o => {
            return Err(Error::input(format!(
                "{key}.output: unknown {o:?}; one of position, velocity, acceleration, force"
            )));
        }
    };
    ChannelPlant::new(p.mass, p.damping, p.stiffness, output)
        .map_err(|e| Error::input(format!("{key}: {e}")))
}

/// The plant, the full compensator (fixed parts and the optional design) and a note on the
/// design of channel `i` (0-based) of a design file.
///
/// # Errors
/// [`Error::Input`] naming the TOML key.
pub fn channel_compensator(
    i: usize,
    ch: &ChannelTable,
) -> Result<(ChannelPlant, Compensator, Option<String>)> {
    let key = format!("channel[{i}]");
    let plant = plant_of(&format!("{key}.plant"), &ch.plant)?;
    let parts = ch
        .compensator
        .iter()
        .enumerate()
        .map(|(j, c)| build_comp(&format!("{key}.compensator[{j}]"), c))
        .collect::<Result<Vec<_>>>()?;
    let fixed = Compensator::product(parts.iter());
    let (k, designed) = match &ch.design {
        None => (fixed, None),
        Some(DesignSpec::LoopShape {
            crossover_hz,
            phase_margin_deg,
            pi_ratio,
        }) => {
            let d = LoopShape::design(
                |w| plant.freq(w),
                TWO_PI * crossover_hz,
                *phase_margin_deg,
                *pi_ratio,
                &fixed,
            )
            .map_err(|e| Error::input(format!("{key}.design (loop_shape): {e}")))?;
            (
                d.compensator,
                Some(format!(
                    "loop_shape: crossover {crossover_hz} Hz, phase margin {phase_margin_deg} deg, lead {:.2} deg",
                    d.lead_phase_deg
                )),
            )
        }
        Some(DesignSpec::Iff { fi_hz }) => {
            let d = iff_max_damping(&plant, TWO_PI * fi_hz)
                .map_err(|e| Error::input(format!("{key}.design (iff): {e}")))?;
            (
                d.compensator.then(&fixed),
                Some(format!(
                    "iff: gain {:.6e}, max damping ratio {:.4}",
                    d.gain, d.damping
                )),
            )
        }
    };
    Ok((plant, k, designed))
}
