//! The calibration pipeline, flexhex's main job: excite -> measure -> identify `Mp` by SPDE
//! -> decouple -> validate, as in the UW experiment (Chen & McInroy Sec. IV-V; Chen 2001
//! Sec. 2.4, Figs. 2.1-2.3).
//!
//! Two entry points share every step after the measurement:
//!
//! * [`run`]: the [`Options`] build a "true" plant from the design
//!   (a counterweight taken off, plus manufacturing variances), runs the identification
//!   experiment on it (band-limited noise on the six voice coils, the measurement chain of
//!   [`crate::sim::ChainConfig`]), identifies `Mp` from the base forces and strut-axis
//!   accelerations (eq. 15, SPDE eq. 16), builds three decouplers of the dirty box (J^T from the
//!   design, V from the design `Mp`, V from the identified `Mp`) and validates each in a
//!   separate experiment driving the decoupled inputs `u` with independent noise, estimating the
//!   6x6 frequency response from `u` to `y = T_y f_b` (H1, coherence).
//! * [`run_measured`]: the same from a measured [`Record`] (a real user's path), and
//!   [`run_measured_streaming`] from a recording of any length read in two passes in
//!   constant memory (the same numbers). Without
//!   separate validation experiments, the decoupled signals are formed from the one record:
//!   `u = T_u^-1 f_m`, `y = T_y f_b` (the transforms are static, so this is the experiment
//!   that would have been run with `u` as the excitation; only the excitation's spectrum
//!   differs).
//!
//! Channel separation and the RGA number are those of [`crate::decouple::Coupling`], taken
//! from the estimated FRF over the band (30-100 Hz, channel 5, as the paper, for `uw`).
//!
//! Any other hexapod: [`Spec::resolve`] derives the experiment from its modes (band, cutoff,
//! rate, record length, excitation level, design error; the rules are in [`spec`]) and each
//! part can be set. Every channel's separation is computed (`separation_all_db`); the
//! studied channel is then by default the reported channel the design-V decoupler separates
//! worst.
//!
//! Progress: [`run`] reports three stages to a [`Progress`] (`identification experiment`,
//! `SPDE estimate of Mp`, `validation experiments` of 3 units); [`run_measured`] is quick
//! and reports none.

use super::{Progress, ScenarioError};
use crate::Matrix6;
use crate::data::quality::{self, QualityError, QualityReport, QualityWarning};
use crate::data::{ClipCounts, Record, transform};
use crate::decouple::{DecoupleError, DecoupleOptions, Method, coupling, decouple};
use crate::frf::{FrfError, WelchConfig, h1_record};
use crate::geometry::Hexapod;
use crate::identify::{
    Gram, IdentifyError, SegmentedGram, SpdeEstimate, StandardErrors, spde, symmetric_procrustes,
};
use crate::lti::FreqResponse;
use crate::model::{JointSpaceModel, ModelError, Problem};
use crate::signal::SignalError;
use crate::signal::excitation::{Amplitude, NoiseConfig, band_limited_noise};
use crate::sim::{
    ChainConfig, CoriolisRatio, ManufacturingSpread, PlantKind, SimError, coriolis_energy_ratio,
    perturb, run_experiment, run_experiment_with_truth, with_point_mass,
};
use nalgebra::{DMatrix, Point3};

mod measured;
pub mod spec;
pub use measured::{MeasuredError, run_measured_streaming};
pub use spec::{Spec, derived_band_hz, is_paper_design};

/// Errors of the calibration pipeline (each names the step that failed).
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum CalibrateError {
    /// Building the true plant or running an experiment failed.
    #[error("simulation: {0}")]
    Sim(#[from] SimError),
    /// The excitation could not be generated.
    #[error("excitation: {0}")]
    Signal(#[from] SignalError),
    /// Identification failed (e.g. a dead channel makes A^T A singular).
    #[error("identification: {0}")]
    Identify(#[from] IdentifyError),
    /// A decoupler could not be built.
    #[error("decoupling: {0}")]
    Decouple(#[from] DecoupleError),
    /// The model of the design or of the identified Mp is invalid.
    #[error("model: {0}")]
    Model(#[from] ModelError),
    /// The frequency-response estimate failed.
    #[error("frequency response: {0}")]
    Frf(#[from] FrfError),
    /// The measured record failed a data-quality gate (clipping, a dead channel, too short).
    #[error("data quality: {0}")]
    Quality(#[from] QualityError),
    /// A parameter of the scenario is out of range.
    #[error("{field} must be {requirement}, got {value}")]
    Parameter {
        /// The parameter.
        field: &'static str,
        /// The rule.
        requirement: &'static str,
        /// The value.
        value: f64,
    },
}

/// A point mass on the payload (a counterweight).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Counterweight {
    /// Mass (kg).
    pub mass: f64,
    /// Position in {P} relative to the design payload's centre of mass (m).
    pub position_p: Point3<f64>,
}

impl From<CalibrateError> for ScenarioError {
    fn from(e: CalibrateError) -> Self {
        let step = match &e {
            CalibrateError::Parameter { field, .. } => {
                return ScenarioError::option(*field, e.to_string());
            }
            CalibrateError::Sim(_) => "simulation",
            CalibrateError::Signal(_) => "excitation",
            CalibrateError::Identify(_) => "identification",
            CalibrateError::Decouple(_) => "decoupling",
            CalibrateError::Model(_) => "model",
            CalibrateError::Frf(_) => "frequency response",
            CalibrateError::Quality(_) => "data quality",
        };
        ScenarioError::step(step)(e)
    }
}

/// Everything that defines a simulated calibration (the scenario); [`Default`] is
/// [`Options::chen2002`] with seed 1.
#[derive(Debug, Clone, PartialEq)]
pub struct Options {
    /// The design model (what the engineer believes).
    pub design: Hexapod,
    /// A counterweight present in the design and taken off the true plant (`None`: none).
    pub counterweight_removed: Option<Counterweight>,
    /// Manufacturing and payload variances of the true plant.
    pub spread: ManufacturingSpread,
    /// Seed of the true plant's variances.
    pub plant_seed: u64,
    /// Identification excitation (motor forces; band-limited noise).
    pub excitation: NoiseConfig,
    /// Samples of each validation experiment.
    pub validation_samples: usize,
    /// RMS of the largest motor force channel in the validation experiments (N).
    pub validation_rms_n: f64,
    /// The measurement chain.
    pub chain: ChainConfig,
    /// Linear or nonlinear plant.
    pub plant: PlantKind,
    /// Welch segmenting of the FRF estimates.
    pub welch: WelchConfig,
    /// Band of the coupling metrics (Hz).
    pub band_hz: (f64, f64),
    /// The channel whose separation is reported (0-based; 4 is the paper's channel 5).
    pub channel: usize,
    /// When `true`, the studied channel is instead the reported channel (of `channels`) that
    /// the design-V decoupler separates worst (`channel` is then ignored).
    pub worst_channel: bool,
    /// The channels reported (0-based; every one of `separation_all_db` is computed, these
    /// are the ones a face shows and whose worst is studied). The paper's: all six.
    pub channels: Vec<usize>,
    /// Seed of the excitations and sensor noise.
    pub seed: u64,
}

/// The counterweight of the `chen2002-decoupling` scenario: 1.5 kg, 0.20 m below the design
/// payload's centre of mass. Taking it off moves the centre of mass 28.5 mm up, to 40.6 mm
/// above the cube centre (the papers only say the counterweight was removed; these figures are
/// our choice, "a few centimetres off the cube centre").
pub const CHEN2002_COUNTERWEIGHT: Counterweight = Counterweight {
    mass: 1.5,
    position_p: Point3::new(0.0, 0.0, -0.20),
};

impl Default for Options {
    fn default() -> Self {
        Self::chen2002(1)
    }
}

impl Options {
    /// The UW experiment of Chen & McInroy Figs. 2-4 / Chen 2001 Figs. 2.1-2.3: design `uw`,
    /// true plant `uw` with [`CHEN2002_COUNTERWEIGHT`] removed and
    /// [`ManufacturingSpread::typical`] variances, the nonlinear plant, 262,144 samples of
    /// 80 Hz band-limited noise at 5 kHz (4 N RMS per voice coil), validation experiments of
    /// 131,072 samples, `nperseg` 4096, channel 5 over 30-100 Hz.
    pub fn chen2002(seed: u64) -> Self {
        Self {
            design: crate::reference::uw(),
            counterweight_removed: Some(CHEN2002_COUNTERWEIGHT),
            spread: ManufacturingSpread::typical(),
            plant_seed: seed,
            excitation: NoiseConfig {
                amplitude: Amplitude::Rms(4.0),
                seed,
                ..NoiseConfig::default()
            },
            validation_samples: 131_072,
            validation_rms_n: 4.0,
            chain: crate::reference::uw_chain(),
            plant: PlantKind::Nonlinear,
            welch: WelchConfig::new(8192),
            band_hz: (30.0, 100.0),
            channel: 4,
            worst_channel: false,
            channels: (0..6).collect(),
            seed,
        }
    }

    /// The true plant: the design with the counterweight removed, then perturbed.
    ///
    /// # Errors
    /// [`CalibrateError::Sim`] if the removal or the variances make an invalid hexapod.
    pub fn true_plant(&self) -> Result<Hexapod, CalibrateError> {
        let base = match &self.counterweight_removed {
            Some(cw) => with_point_mass(&self.design, -cw.mass, &cw.position_p)?,
            None => self.design.clone(),
        };
        Ok(perturb(&base, &self.spread, self.plant_seed)?)
    }
}

/// What defines a calibration from a measured record ([`run_measured`]).
#[derive(Debug, Clone, PartialEq)]
pub struct MeasuredOptions {
    /// The design model (what the engineer believes): `J`, and the design `Mp` of the
    /// J^T and design-V decouplers.
    pub design: Hexapod,
    /// Welch segment length of the FRF estimates (50 % overlap, mean removed); `None`:
    /// [`quality::adaptive_nperseg`] of the record, capped at the paper's 8192.
    pub nperseg: Option<usize>,
    /// Accept a record clipped beyond [`quality::CLIP_FRACTION_LIMIT`] (a warning then).
    pub allow_clipping: bool,
    /// Band of the coupling metrics (Hz).
    pub band_hz: (f64, f64),
    /// The channel whose separation is reported (0-based; 4 is the paper's channel 5).
    pub channel: usize,
    /// As [`Options::worst_channel`].
    pub worst_channel: bool,
    /// As [`Options::channels`].
    pub channels: Vec<usize>,
}

impl MeasuredOptions {
    /// The paper's setting for `design`: channel 5 over 30-100 Hz, `nperseg` adapted to
    /// the record (8192, the paper's, for a record of 69,632 samples or more).
    pub fn new(design: Hexapod) -> Self {
        Self {
            design,
            nperseg: None,
            allow_clipping: false,
            band_hz: (30.0, 100.0),
            channel: 4,
            worst_channel: false,
            channels: (0..6).collect(),
        }
    }

    /// The setting derived from the hexapod ([`Spec::resolve`]'s rules): the paper's
    /// [`MeasuredOptions::new`] for the `uw` preset; otherwise the band of [`derived_band_hz`]
    /// and the worst reported channel.
    ///
    /// # Errors
    /// [`CalibrateError::Model`] if the design has no modes.
    pub fn for_hexapod(design: Hexapod) -> Result<Self, CalibrateError> {
        if is_paper_design(&design) {
            return Ok(Self::new(design));
        }
        let band_hz = derived_band_hz(&design)?;
        Ok(Self {
            band_hz,
            channel: 0,
            worst_channel: true,
            ..Self::new(design)
        })
    }
}

/// One decoupler and its validation.
#[derive(Debug, Clone, PartialEq)]
pub struct Validation {
    /// `jacobian_transpose`, `design_similarity` or `identified_similarity`.
    pub name: &'static str,
    /// `T_u` (`f_m = T_u u`).
    pub input_transform: Matrix6,
    /// `T_y` (`y = T_y f_b`).
    pub output_transform: Matrix6,
    /// The estimated decoupled FRF from `u` (6) to `y` (6). For J^T the Cartesian channels
    /// are normalized to newtons ([`crate::decouple::Decoupler::cartesian_normalized`]).
    pub frf: FreqResponse,
    /// Separation (dB) of the reported channel, mean over the band.
    pub separation_db: f64,
    /// Separation (dB) of every channel, mean over the band.
    pub separation_all_db: Vec<f64>,
    /// RGA number, mean over the band.
    pub rga_number: f64,
    /// Mean over the band of each output's multiple coherence with the six inputs (6); a
    /// channel below [`quality::COHERENCE_LIMIT`] has an unreliable separation.
    pub coherence_band_mean: Vec<f64>,
    /// Saturation counts of the validation experiment (`None` for measured data: no
    /// separate experiment was run).
    pub saturation: Option<ClipCounts>,
}

/// The result of a calibration.
#[derive(Debug, Clone, PartialEq)]
pub struct Calibration {
    /// Mp of the design model.
    pub mp_design: Matrix6,
    /// Mp of the true plant (`None` for measured data).
    pub mp_true: Option<Matrix6>,
    /// The SPDE estimate.
    pub spde: SpdeEstimate,
    /// The symmetric Procrustes estimate (for comparison).
    pub sp: DMatrix<f64>,
    /// Batch-means standard errors of the SPDE estimate per entry (kg;
    /// [`identify_with_errors`]).
    pub mp_standard_error: Option<StandardErrors>,
    /// `||Mp_hat - Mp_true||_F / ||Mp_true||_F` (`None` for measured data).
    pub mp_relative_error: Option<f64>,
    /// `||Mp_design - Mp_true||_F / ||Mp_true||_F` (`None` for measured data).
    pub design_relative_error: Option<f64>,
    /// Samples of the identification record.
    pub samples: usize,
    /// Saturation counts of the identification experiment (the record's `clips`: `None`
    /// when unknown, as for a measured file).
    pub saturation: Option<ClipCounts>,
    /// Measured Coriolis energy ratios of the identification experiment (simulated only).
    pub coriolis: Option<CoriolisRatio>,
    /// The three validations.
    pub validations: Vec<Validation>,
    /// The band (Hz) and reported channel (0-based).
    pub band_hz: (f64, f64),
    /// The reported channel (0-based).
    pub channel: usize,
    /// The channels reported (0-based, ascending).
    pub channels: Vec<usize>,
    /// Undamped natural frequencies of the design model (Hz, ascending).
    pub design_modes_hz: [f64; 6],
    /// Welch segment length of the validation FRFs and the averages it gave (of the
    /// identification record for measured data, of a validation experiment otherwise).
    pub welch_nperseg: usize,
    /// Welch averages (50 % overlap).
    pub welch_averages: usize,
    /// Quality of the measured record (`None` for a simulation).
    pub quality: Option<QualityReport>,
    /// Warnings: data quality and low coherence over the band (a separation computed there
    /// is unreliable).
    pub warnings: Vec<QualityWarning>,
}

impl Calibration {
    /// The separation (dB) of validation `v` on the reported channel it separates worst.
    pub fn worst_reported_db(&self, v: &Validation) -> f64 {
        self.channels
            .iter()
            .filter_map(|&c| v.separation_all_db.get(c).copied())
            .fold(f64::INFINITY, f64::min)
    }
}

/// `Mp` identified from a record by SPDE, and by symmetric Procrustes for comparison.
#[derive(Debug, Clone, PartialEq)]
pub struct Identified {
    /// The SPDE estimate (Chen 2001 eq. 3.11, Chen & McInroy eq. 16).
    pub spde: SpdeEstimate,
    /// The symmetric Procrustes estimate (6 x 6, kg).
    pub sp: DMatrix<f64>,
}

/// Mp by SPDE (and SP for comparison) from a record: `A` = strut-axis accelerations,
/// `B` = base forces (eq. 15: `f_b = Mp p_u''`), rows = samples
/// ([`Gram::from_record`]).
///
/// # Errors
/// [`CalibrateError::Identify`].
pub fn identify(rec: &Record) -> Result<Identified, CalibrateError> {
    let g = Gram::from_record(rec)?;
    let spde = spde(&g)?;
    let sp = symmetric_procrustes(&g)?.x;
    Ok(Identified { spde, sp })
}

/// [`identify`] plus the batch-means standard errors of the SPDE estimate
/// ([`crate::identify::uncertainty`], [`crate::identify::uncertainty::DEFAULT_SEGMENTS`]
/// segments; `None` for a record too short to split). The estimate itself is that of
/// [`identify`] (the whole record's Grams).
///
/// # Errors
/// [`CalibrateError::Identify`].
pub fn identify_with_errors(
    rec: &Record,
) -> Result<(Identified, Option<StandardErrors>), CalibrateError> {
    // The estimate from the one Gram of [`identify`] (bit-identical to it); the segments
    // only for the errors.
    let id = identify(rec)?;
    let seg = SegmentedGram::from_record(rec)?;
    let se = seg.standard_errors(crate::identify::uncertainty::DEFAULT_SEGMENTS, |g| {
        Ok(spde(g)?.x)
    })?;
    Ok((id, se))
}

fn to_matrix6(x: &DMatrix<f64>) -> Matrix6 {
    Matrix6::from_fn(|i, j| x[(i, j)])
}

fn decouplers(
    design: &JointSpaceModel,
    mp_hat: &Matrix6,
) -> Result<Vec<(&'static str, Matrix6, Matrix6)>, CalibrateError> {
    let opts = DecoupleOptions::default();
    // J^T with unit-consistent (newton) Cartesian channels, so that its channel separation
    // does not depend on the unit of length (see Decoupler::cartesian_normalized).
    let jt = decouple(design, Method::JacobianTranspose, Problem::Dirty, opts)?
        .cartesian_normalized(&design.jacobian);
    let vd = decouple(design, Method::Similarity, Problem::Dirty, opts)?;
    let mut identified = design.clone();
    identified.mp = *mp_hat;
    let vi = decouple(&identified, Method::Similarity, Problem::Dirty, opts)?;
    Ok(vec![
        (
            "jacobian_transpose",
            jt.input_transform,
            jt.output_transform,
        ),
        ("design_similarity", vd.input_transform, vd.output_transform),
        (
            "identified_similarity",
            vi.input_transform,
            vi.output_transform,
        ),
    ])
}

type Metrics = (f64, Vec<f64>, f64, Vec<f64>);

fn metrics(
    frf: &FreqResponse,
    band: (f64, f64),
    channel: usize,
) -> Result<Metrics, CalibrateError> {
    let bins: Vec<usize> = frf
        .freq_hz
        .iter()
        .enumerate()
        .filter(|(k, f)| {
            **f >= band.0
                && **f <= band.1
                && !frf
                    .coherence
                    .as_ref()
                    .is_some_and(|c| c.singular_bins.contains(k))
        })
        .map(|(k, _)| k)
        .collect();
    if bins.is_empty() {
        return Err(CalibrateError::Parameter {
            field: "band_hz",
            requirement: "wide enough to contain a frequency bin of the estimate",
            value: band.1 - band.0,
        });
    }
    let sel = frf.select(&bins);
    let c = coupling(&sel);
    let all = c.mean_separation_db();
    let sep = all.get(channel).copied().unwrap_or(f64::NAN);
    let coh = (0..6)
        .map(|i| {
            sel.coherence.as_ref().map_or(f64::NAN, |c| {
                c.multiple.iter().map(|m| m[i]).sum::<f64>() / c.multiple.len().max(1) as f64
            })
        })
        .collect();
    Ok((sep, all, c.mean_rga_number(), coh))
}

/// Low-coherence warnings of the reported channels.
fn coherence_warnings(validations: &[Validation], chans: &[usize]) -> Vec<QualityWarning> {
    let mut w = Vec::new();
    for v in validations {
        for &c in chans {
            let coh = v.coherence_band_mean.get(c).copied().unwrap_or(f64::NAN);
            if coh.is_nan() || coh < quality::COHERENCE_LIMIT {
                w.push(QualityWarning::LowCoherence {
                    what: format!("{} channel {}", v.name, c + 1),
                    coherence: coh,
                });
            }
        }
    }
    w
}

/// Check the reported channels and pick the studied channel: `channel`, or with `worst` the
/// reported channel the design-V decoupler (`validations[1]`) separates worst.
fn studied_channel(
    channel: usize,
    worst: bool,
    channels: &[usize],
) -> Result<Vec<usize>, CalibrateError> {
    if channel >= 6 {
        return Err(CalibrateError::Parameter {
            field: "channel",
            requirement: "0..=5",
            value: channel as f64,
        });
    }
    let mut chans = channels.to_vec();
    chans.sort_unstable();
    chans.dedup();
    if let Some(&c) = chans.iter().find(|&&c| c >= 6) {
        return Err(CalibrateError::Parameter {
            field: "channels",
            requirement: "channel indices in 0..=5",
            value: c as f64,
        });
    }
    if chans.is_empty() && worst {
        return Err(CalibrateError::Parameter {
            field: "channels",
            requirement: "a non-empty list (the worst of them is studied)",
            value: 0.0,
        });
    }
    Ok(chans)
}

/// Re-point every validation's `separation_db` to the worst reported channel of the design-V
/// decoupler (`worst`), returning the studied channel.
fn apply_worst(
    validations: &mut [Validation],
    channel: usize,
    worst: bool,
    chans: &[usize],
) -> usize {
    if !worst {
        return channel;
    }
    let Some(dv) = validations.iter().find(|v| v.name == "design_similarity") else {
        return channel;
    };
    let c = chans
        .iter()
        .copied()
        .min_by(|&a, &b| dv.separation_all_db[a].total_cmp(&dv.separation_all_db[b]))
        .unwrap_or(channel);
    for v in validations.iter_mut() {
        v.separation_db = v.separation_all_db.get(c).copied().unwrap_or(f64::NAN);
    }
    c
}

fn rms(x: &[f64]) -> f64 {
    (x.iter().map(|v| v * v).sum::<f64>() / x.len().max(1) as f64).sqrt()
}

/// Run the simulated calibration of `opts` (module doc), reporting its stages to `progress`.
///
/// # Errors
/// Any step's error, wrapped in [`CalibrateError`]; [`CalibrateError::Parameter`] for a
/// `channel` beyond 0..=5 or a non-positive `validation_rms_n`.
pub fn run(opts: &Options, progress: &dyn Progress) -> Result<Calibration, CalibrateError> {
    let chans = studied_channel(opts.channel, opts.worst_channel, &opts.channels)?;
    if !(opts.validation_rms_n.is_finite() && opts.validation_rms_n > 0.0) {
        return Err(CalibrateError::Parameter {
            field: "validation_rms_n",
            requirement: "positive and finite",
            value: opts.validation_rms_n,
        });
    }
    let rate = opts.excitation.rate_hz;
    let truth = opts.true_plant()?;
    let design_model = JointSpaceModel::new(&opts.design)?;
    let design_modes_hz = design_model.modes()?.natural_frequencies_hz;
    let true_model = JointSpaceModel::new(&truth)?;
    let mut plant = opts.plant.build(&truth, 1.0 / rate)?;
    let mut chain = opts.chain;
    chain.sample_rate_hz = rate;

    progress.start("identification experiment", 1);
    let exc = band_limited_noise(&opts.excitation)?;
    // The nonlinear plant also yields the measured Coriolis ratio, from the truth columns;
    // the record (and its noise) is the same either way.
    let (rec, coriolis) = if opts.plant == PlantKind::Nonlinear {
        let exp = run_experiment_with_truth(plant.as_mut(), &exc.channels, &chain, opts.seed)?;
        let c = coriolis_energy_ratio(&exp)?;
        (exp.record, Some(c))
    } else {
        let rec = run_experiment(plant.as_mut(), &exc.channels, &chain, opts.seed)?;
        (rec, None)
    };
    progress.advance(1);
    progress.finish();
    progress.start("SPDE estimate of Mp", 1);
    let (Identified { spde: est, sp }, mp_standard_error) = identify_with_errors(&rec)?;
    let mp_hat = to_matrix6(&est.x);
    let rel = |m: &Matrix6| (m - true_model.mp).norm() / true_model.mp.norm();
    progress.advance(1);
    progress.finish();

    let decs = decouplers(&design_model, &mp_hat)?;
    let n_val = decs.len();
    progress.start("validation experiments", n_val as u64);
    let mut validations = Vec::with_capacity(n_val);
    for (vi, (name, tu, ty)) in decs.into_iter().enumerate() {
        let cfg = NoiseConfig {
            samples: opts.validation_samples,
            seed: opts.seed.wrapping_add(1000 + vi as u64),
            amplitude: Amplitude::Rms(1.0),
            ..opts.excitation.clone()
        };
        let u = band_limited_noise(&cfg)?.channels;
        let fm = transform(&tu, &u);
        let peak_rms = fm.iter().map(|c| rms(c)).fold(0.0, f64::max);
        let scale = opts.validation_rms_n / peak_rms;
        let u: [Vec<f64>; 6] = u.map(|c| c.into_iter().map(|x| x * scale).collect());
        let fm: Vec<Vec<f64>> = transform(&tu, &u).into_iter().collect();
        let vrec = run_experiment(
            plant.as_mut(),
            &fm,
            &chain,
            opts.seed.wrapping_add(2000 + vi as u64),
        )?;
        // The DAC's output is the motor force actually applied; u seen by the plant is
        // T_u^-1 of it (equal to the command up to quantization).
        let frf = h1_record(&vrec, &inverse(&tu)?, &ty, &opts.welch)?;
        let (sep, all, rga, coh) = metrics(&frf, opts.band_hz, opts.channel)?;
        validations.push(Validation {
            name,
            input_transform: tu,
            output_transform: ty,
            frf,
            separation_db: sep,
            separation_all_db: all,
            rga_number: rga,
            coherence_band_mean: coh,
            saturation: vrec.clips,
        });
        progress.advance(1);
    }
    progress.finish();
    let channel = apply_worst(&mut validations, opts.channel, opts.worst_channel, &chans);
    let warnings = coherence_warnings(&validations, &chans);
    Ok(Calibration {
        welch_nperseg: opts.welch.nperseg,
        welch_averages: quality::averages(opts.validation_samples, opts.welch.nperseg),
        quality: None,
        warnings,
        mp_standard_error,
        mp_design: design_model.mp,
        mp_true: Some(true_model.mp),
        mp_relative_error: Some(rel(&mp_hat)),
        design_relative_error: Some(rel(&design_model.mp)),
        spde: est,
        sp,
        samples: rec.len(),
        saturation: rec.clips,
        coriolis,
        validations,
        band_hz: opts.band_hz,
        channel,
        channels: chans,
        design_modes_hz,
    })
}

fn inverse(tu: &Matrix6) -> Result<Matrix6, CalibrateError> {
    Ok(tu
        .try_inverse()
        .ok_or(DecoupleError::Model(ModelError::NotSpd {
            matrix: "T_u",
            detail: "singular".into(),
        }))?)
}

/// Calibrate from a measured record (module doc): SPDE on `(acc, fb)`, the three decouplers
/// from `opts.design`, and their validation from the same record (which needs the motor
/// forces). The record's samples go through [`run_measured_streaming`] (the same numbers,
/// bit for bit).
///
/// # Errors
/// Any step's error, wrapped in [`CalibrateError`]; a record without motor forces is
/// [`CalibrateError::Frf`] ([`FrfError::Record`]).
pub fn run_measured(opts: &MeasuredOptions, rec: &Record) -> Result<Calibration, CalibrateError> {
    studied_channel(opts.channel, opts.worst_channel, &opts.channels)?;
    JointSpaceModel::new(&opts.design)?.modes()?;
    rec.validate()
        .map_err(|e| CalibrateError::Frf(FrfError::Record(e)))?;
    let mut cal = run_measured_streaming(opts, |f| {
        let mut k = 0;
        while let Some(s) = rec.sample(k) {
            f(&s);
            k += 1;
        }
        Ok::<f64, std::convert::Infallible>(rec.rate_hz)
    })
    .map_err(|e| match e {
        MeasuredError::Calibrate(e) => e,
        MeasuredError::Source(never) => match never {},
    })?;
    cal.saturation = rec.clips;
    Ok(cal)
}
