//! The controller design file read by `flexhex control --design` and by the `--loop FILE` of
//! `flexhex transmissibility` / `compliance` (format in the `control` verb's documentation and
//! `tests/data/control/design_example.toml`).

use crate::error::{CliError, CliResult};
use flexhex::Matrix6;
use flexhex::control::design::iff_max_damping;
use flexhex::control::{ChannelPlant, Compensator, LoopShape, PlantOutput};
use serde::Deserialize;
use std::f64::consts::PI;

const TWO_PI: f64 = 2.0 * PI;

/// Read and parse a design file; `flag` names the option in error messages.
///
/// # Errors
/// [`CliError::Input`] for an unreadable or malformed file.
pub fn read(flag: &str, path: &std::path::Path) -> CliResult<DesignFile> {
    let origin = path.display().to_string();
    let text = std::fs::read_to_string(path)
        .map_err(|e| CliError::input(format!("{flag} {origin}: cannot read: {e}")))?;
    toml::from_str(&text).map_err(|e| CliError::input(format!("{flag} {origin}: {e}")))
}

#[derive(Deserialize, Debug)]
#[serde(deny_unknown_fields)]
/// A parsed design file (the keys of `flexhex control --help`).
pub struct DesignFile {
    pub sample_rate_hz: f64,
    pub prewarp_hz: Option<f64>,
    pub grid: Option<GridTable>,
    pub transforms: Option<Transforms>,
    pub limits: Option<Limits>,
    pub channel: Vec<ChannelTable>,
}

#[derive(Deserialize, Debug)]
#[serde(deny_unknown_fields)]
pub struct GridTable {
    pub f_min_hz: Option<f64>,
    pub f_max_hz: Option<f64>,
    pub points: Option<usize>,
}

#[derive(Deserialize, Debug)]
#[serde(deny_unknown_fields)]
pub struct Transforms {
    pub input: Option<Vec<Vec<f64>>>,
    pub output: Option<Vec<Vec<f64>>>,
}

#[derive(Deserialize, Debug)]
#[serde(untagged)]
pub enum PerStrut {
    One(f64),
    Six(Vec<f64>),
}

#[derive(Deserialize, Debug)]
#[serde(deny_unknown_fields)]
pub struct Limits {
    pub u_max: PerStrut,
}

#[derive(Deserialize, Debug)]
#[serde(deny_unknown_fields)]
pub struct ChannelTable {
    pub name: Option<String>,
    pub plant: PlantTable,
    #[serde(default)]
    pub compensator: Vec<CompSpec>,
    pub design: Option<DesignSpec>,
}

#[derive(Deserialize, Debug)]
#[serde(deny_unknown_fields)]
pub struct PlantTable {
    pub mass: f64,
    pub damping: f64,
    pub stiffness: f64,
    pub output: String,
}

#[derive(Deserialize, Debug, Clone)]
#[serde(tag = "type", rename_all = "snake_case", deny_unknown_fields)]
pub enum CompSpec {
    Gain {
        k: f64,
    },
    Pid {
        kp: f64,
        ki: f64,
        kd: f64,
        tf: f64,
    },
    LeadLag {
        k: f64,
        fz_hz: f64,
        fp_hz: f64,
    },
    Lead {
        fc_hz: f64,
        phase_deg: f64,
    },
    Notch {
        f0_hz: f64,
        zeta_z: f64,
        zeta_p: f64,
    },
    Iff {
        g: f64,
        fi_hz: f64,
    },
    Dvf {
        g: f64,
    },
    FilteredDerivative {
        g: f64,
        ff_hz: f64,
    },
    Lowpass2 {
        f0_hz: f64,
        zeta: f64,
    },
    Integrator {
        k: f64,
    },
}

#[derive(Deserialize, Debug)]
#[serde(tag = "method", rename_all = "snake_case", deny_unknown_fields)]
pub enum DesignSpec {
    LoopShape {
        crossover_hz: f64,
        phase_margin_deg: f64,
        pi_ratio: Option<f64>,
    },
    Iff {
        fi_hz: f64,
    },
}

pub fn build_comp(key: &str, c: &CompSpec) -> CliResult<Compensator> {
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
        CliError::input(format!(
            "{key}: {e} (frequencies in the library error are rad/s)"
        ))
    })
}

pub fn matrix6(key: &str, v: &Option<Vec<Vec<f64>>>) -> CliResult<Matrix6> {
    let Some(rows) = v else {
        return Ok(Matrix6::identity());
    };
    if rows.len() != 6 {
        return Err(CliError::input(format!(
            "{key} must have 6 rows, got {}",
            rows.len()
        )));
    }
    let mut m = Matrix6::zeros();
    for (i, r) in rows.iter().enumerate() {
        if r.len() != 6 {
            return Err(CliError::input(format!(
                "{key}[{i}] must have 6 entries, got {}",
                r.len()
            )));
        }
        for (j, x) in r.iter().enumerate() {
            if !x.is_finite() {
                return Err(CliError::input(format!(
                    "{key}[{i}][{j}] must be finite, got {x}"
                )));
            }
            m[(i, j)] = *x;
        }
    }
    Ok(m)
}

pub fn plant_of(key: &str, p: &PlantTable) -> CliResult<ChannelPlant> {
    let output = match p.output.as_str() {
        "position" => PlantOutput::Position,
        "velocity" => PlantOutput::Velocity,
        "acceleration" => PlantOutput::Acceleration,
        "force" => PlantOutput::Force,
        o => {
            return Err(CliError::input(format!(
                "{key}.output: unknown {o:?}; one of position, velocity, acceleration, force"
            )));
        }
    };
    ChannelPlant::new(p.mass, p.damping, p.stiffness, output)
        .map_err(|e| CliError::input(format!("{key}: {e}")))
}

/// The plant, the full compensator (fixed parts and the optional design) and a note on the
/// design of channel `i` (0-based) of a design file.
///
/// # Errors
/// [`CliError::Input`] naming the TOML key.
pub fn channel_compensator(
    i: usize,
    ch: &ChannelTable,
) -> CliResult<(ChannelPlant, Compensator, Option<String>)> {
    let key = format!("channel[{i}]");
    let plant = plant_of(&format!("{key}.plant"), &ch.plant)?;
    let parts = ch
        .compensator
        .iter()
        .enumerate()
        .map(|(j, c)| build_comp(&format!("{key}.compensator[{j}]"), c))
        .collect::<CliResult<Vec<_>>>()?;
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
            .map_err(|e| CliError::input(format!("{key}.design (loop_shape): {e}")))?;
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
                .map_err(|e| CliError::input(format!("{key}.design (iff): {e}")))?;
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
