//! Chen 2001 Figs. 2.4-2.5: pointing decoupling. The pointing outputs
//! `chi_a = [theta_x, theta_y]` of the UW hexapod with its counterweight removed, driven
//! (a) through the first two columns of `J` (eq. 2.24, McInroy et al.) and (b) through the
//! decoupler of eqs. (2.31)-(2.32) built from the SPDE-identified `Mp`; H1 from `u` to `y`
//! on the nonlinear plant, separation of channel 1 (`|G_11| / |G_21|`, dB) over 1-20 Hz.
//! The dissertation reports about 20 dB for the new method.
//!
//! `Mp` is identified as [`super::calibrate::run`] does, on the true plant of
//! [`super::calibrate::Options::chen2002`] (nonlinear, 2 RK4 substeps per sample).
//! Progress: `identification experiment` (1 unit), then `pointing validations` (2 units).

use super::Progress;
use super::calibrate::{CalibrateError, Identified, identify};
use crate::Matrix6;
use crate::decouple::{DecoupleOptions, PointingDecoupler, pointing, pointing_jacobian};
use crate::frf::{WelchConfig, h1};
use crate::lti::FreqResponse;
use crate::model::JointSpaceModel;
use crate::signal::excitation::{Amplitude, NoiseConfig, band_limited_noise};
use crate::sim::{NonlinearConfig, NonlinearPlant, Plant, PlantInput, PlantOutput, run_experiment};
use nalgebra::Vector2;

/// Options of the reproduction; [`Default`] is the dissertation's setting.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Options {
    /// Seed of the true plant, the identification experiment (excitation, noise) and the
    /// validation excitations (`seed + 50 + i` for decoupler `i`).
    pub seed: u64,
    /// Samples of each validation experiment (at 5 kHz). Default 131,072.
    pub validation_samples: usize,
    /// Cut-off of the validation excitation `u` (Hz). Default 40.
    pub cutoff_hz: f64,
    /// RMS of the largest motor-force channel in the validation experiments (N). Default 4.
    pub motor_rms_n: f64,
    /// Band of the reported separation (Hz). Default 1-20.
    pub band_hz: (f64, f64),
    /// Welch segmenting of the validation FRFs. Default `nperseg` 8192.
    pub welch: WelchConfig,
}

impl Default for Options {
    fn default() -> Self {
        Self {
            seed: 1,
            validation_samples: 131_072,
            cutoff_hz: 40.0,
            motor_rms_n: 4.0,
            band_hz: (1.0, 20.0),
            welch: WelchConfig::new(8192),
        }
    }
}

/// One pointing decoupler and its validation.
#[derive(Debug, Clone, PartialEq)]
pub struct Validation {
    /// `jacobian_columns` (eq. 2.24) or `new_method` (eqs. 2.31-2.32).
    pub name: &'static str,
    /// The decoupler (`f_m = T_u u`, `y = T_y chi_a`).
    pub decoupler: PointingDecoupler,
    /// H1 from `u` (2) to `y` (2), with coherence.
    pub frf: FreqResponse,
    /// Mean over the band of `20 log10(|G_11| / |G_21|)` (dB).
    pub separation_db: f64,
}

/// The result of the reproduction.
#[derive(Debug, Clone, PartialEq)]
pub struct Pointing {
    /// `Mp` identified by SPDE (kg), from which the new method's decoupler is built.
    pub mp_identified: Matrix6,
    /// Samples of the identification experiment.
    pub identification_samples: usize,
    /// The two validations: `jacobian_columns`, then `new_method`.
    pub validations: Vec<Validation>,
}

/// Run the reproduction (module doc).
///
/// # Errors
/// Any step's error, wrapped in [`CalibrateError`].
pub fn run(opts: &Options, progress: &dyn Progress) -> Result<Pointing, CalibrateError> {
    let sc = super::calibrate::Options::chen2002(opts.seed);
    let truth = sc.true_plant()?;
    let cfg = NonlinearConfig {
        substeps: 2,
        ..NonlinearConfig::default()
    };
    let mut plant = NonlinearPlant::new(&truth, cfg)?;
    progress.start("identification experiment", 1);
    let exc = band_limited_noise(&sc.excitation)?;
    let rec = run_experiment(&mut plant, &exc.channels, &sc.chain, opts.seed)?;
    let Identified { spde: est, .. } = identify(&rec)?;
    progress.advance(1);
    progress.finish();
    let mut model = JointSpaceModel::new(&sc.design)?;
    model.mp = Matrix6::from_fn(|i, j| est.x[(i, j)]);
    let decs = [
        ("jacobian_columns", pointing_jacobian(&model)?),
        ("new_method", pointing(&model, DecoupleOptions::default())?),
    ];
    let n = opts.validation_samples;
    let rate = sc.excitation.rate_hz;
    progress.start("pointing validations", decs.len() as u64);
    let mut validations = Vec::with_capacity(decs.len());
    for (vi, (name, d)) in decs.into_iter().enumerate() {
        let u = band_limited_noise(&NoiseConfig {
            samples: n,
            seed: opts.seed.wrapping_add(50 + vi as u64),
            amplitude: Amplitude::Rms(1.0),
            cutoff_hz: opts.cutoff_hz,
            ..sc.excitation.clone()
        })?;
        let u_at = |k: usize| {
            Vector2::new(
                u.channels[0].get(k).copied().unwrap_or(0.0),
                u.channels[1].get(k).copied().unwrap_or(0.0),
            )
        };
        // Scale so the largest motor-force channel has `motor_rms_n` RMS.
        let mut fm_rms = [0.0f64; 6];
        for k in 0..n {
            let f = d.input_transform * u_at(k);
            for (acc, fi) in fm_rms.iter_mut().zip(f.iter()) {
                *acc += fi * fi;
            }
        }
        let scale =
            opts.motor_rms_n / (fm_rms.iter().copied().fold(0.0, f64::max) / n as f64).sqrt();
        plant.reset();
        let mut input = PlantInput {
            base: plant.rest_base(),
            ..PlantInput::default()
        };
        let mut out = PlantOutput::default();
        let mut u_s = [Vec::with_capacity(n), Vec::with_capacity(n)];
        let mut y = [Vec::with_capacity(n), Vec::with_capacity(n)];
        for k in 0..n {
            let uk = u_at(k) * scale;
            input.f_m = d.input_transform * uk;
            plant.step(&input, &mut out)?;
            let yk = d.output_transform * Vector2::new(out.chi[0], out.chi[1]);
            u_s[0].push(uk[0]);
            u_s[1].push(uk[1]);
            y[0].push(yk[0]);
            y[1].push(yk[1]);
        }
        let frf = h1(&[&u_s[0], &u_s[1]], &[&y[0], &y[1]], rate, &opts.welch)?;
        let bins: Vec<usize> = (0..frf.freq_hz.len())
            .filter(|&k| frf.freq_hz[k] >= opts.band_hz.0 && frf.freq_hz[k] <= opts.band_hz.1)
            .collect();
        let separation_db = bins
            .iter()
            .map(|&k| 20.0 * (frf.h[k][(0, 0)].norm() / frf.h[k][(1, 0)].norm()).log10())
            .sum::<f64>()
            / bins.len().max(1) as f64;
        validations.push(Validation {
            name,
            decoupler: d,
            frf,
            separation_db,
        });
        progress.advance(1);
    }
    progress.finish();
    Ok(Pointing {
        mp_identified: model.mp,
        identification_samples: rec.len(),
        validations,
    })
}
