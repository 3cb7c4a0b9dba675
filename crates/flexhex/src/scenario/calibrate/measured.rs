//! Calibration from a measured recording in two streaming passes, in memory independent of
//! the record length:
//!
//! 1. the data-quality monitor ([`QualityMonitor`]), the Gram of the identification and its
//!    batch-means segments ([`Gram`], [`SegmentedGram`]) and the record length;
//! 2. with the Welch segment length from that length ([`quality::adaptive_nperseg`]) and the
//!    three decouplers from the identified `Mp`, one streaming H1 per decoupler
//!    ([`H1RecordAccumulator`]).
//!
//! Every accumulator takes the samples in the record's order, so the result equals that of
//! the whole record ([`super::run_measured`]) bit for bit.

use super::{
    CalibrateError, Calibration, MeasuredOptions, Validation, apply_worst, coherence_warnings,
    decouplers, inverse, metrics, studied_channel, to_matrix6,
};
use crate::data::quality::{self, QualityMonitor};
use crate::data::{DataError, Sample};
use crate::frf::{FrfError, H1RecordAccumulator, WelchConfig};
use crate::identify::{Gram, IdentifyError, SegmentedGram, spde, symmetric_procrustes};
use crate::model::JointSpaceModel;

/// The error of [`run_measured_streaming`]: the sample source's own (reading a file) or the
/// calibration's.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum MeasuredError<E> {
    /// The source failed (its error unchanged).
    #[error("{0}")]
    Source(E),
    /// A calibration step failed.
    #[error(transparent)]
    Calibrate(#[from] CalibrateError),
}

/// Calibrate from a measured recording streamed twice (module doc).
///
/// `pass` is called twice; each call must feed every sample of the recording, in order, to
/// the callback it is given and return the sample rate (Hz). The recording must be the
/// same both times (the second pass's rate is not used).
///
/// Memory: the quality and Gram accumulators (a few kB), one Welch segment of 12 channels
/// per decoupler and the spectral sums (`3 x (63 + 96) x (nperseg/2 + 1)` complex values,
/// about 16 MB at `nperseg = 8192`), and the result.
///
/// # Errors
/// [`MeasuredError::Source`] from `pass`; [`MeasuredError::Calibrate`] as
/// [`super::run_measured`]: the rate ([`DataError::Rate`]), the quality gates, too short a
/// record, identification, decoupling, a sample without motor forces
/// ([`FrfError::Record`]).
pub fn run_measured_streaming<E>(
    opts: &MeasuredOptions,
    mut pass: impl FnMut(&mut dyn FnMut(&Sample)) -> Result<f64, E>,
) -> Result<Calibration, MeasuredError<E>> {
    // Pass 1: quality, Grams, length.
    let mut monitor = QualityMonitor::new();
    let mut gram = Gram::new(6).map_err(CalibrateError::from)?;
    let mut seg = SegmentedGram::new(6).map_err(CalibrateError::from)?;
    let mut first_err: Option<IdentifyError> = None;
    let mut n = 0usize;
    let rate_hz = pass(&mut |s: &Sample| {
        monitor.push(s);
        n += 1;
        if first_err.is_none()
            && let Err(e) = gram.push_sample(s).and_then(|()| seg.push_sample(s))
        {
            first_err = Some(e);
        }
    })
    .map_err(MeasuredError::Source)?;
    let chans = studied_channel(opts.channel, opts.worst_channel, &opts.channels)?;
    let design_model = JointSpaceModel::new(&opts.design).map_err(CalibrateError::from)?;
    let design_modes_hz = design_model
        .modes()
        .map_err(CalibrateError::from)?
        .natural_frequencies_hz;
    if !(rate_hz.is_finite() && rate_hz > 0.0) {
        return Err(CalibrateError::Frf(FrfError::Record(DataError::Rate(rate_hz))).into());
    }
    let report = monitor.report();
    let mut warnings = report
        .gate(opts.allow_clipping)
        .map_err(CalibrateError::from)?;
    let welch = match opts.nperseg {
        Some(k) => WelchConfig::new(k),
        None => WelchConfig::new(quality::adaptive_nperseg(n, 8192).map_err(CalibrateError::from)?),
    };
    let welch_averages = quality::check_averages(n, welch.nperseg).map_err(CalibrateError::from)?;
    if let Some(e) = first_err {
        return Err(CalibrateError::from(e).into());
    }
    // As `identify_with_errors`: the estimate from the one Gram, the segments for the errors.
    let est = spde(&gram).map_err(CalibrateError::from)?;
    let sp = symmetric_procrustes(&gram).map_err(CalibrateError::from)?.x;
    let mp_standard_error = seg
        .standard_errors(crate::identify::uncertainty::DEFAULT_SEGMENTS, |g| {
            Ok(spde(g)?.x)
        })
        .map_err(CalibrateError::from)?;
    let mp_hat = to_matrix6(&est.x);
    let decs = decouplers(&design_model, &mp_hat)?;

    // Pass 2: one streaming H1 per decoupler.
    let mut accs = Vec::with_capacity(decs.len());
    for (_, tu, ty) in &decs {
        accs.push(
            H1RecordAccumulator::new(&inverse(tu)?, ty, &welch).map_err(CalibrateError::from)?,
        );
    }
    let mut push_err: Option<FrfError> = None;
    pass(&mut |s: &Sample| {
        if push_err.is_none() {
            for a in accs.iter_mut() {
                if let Err(e) = a.push_sample(s) {
                    push_err = Some(e);
                    break;
                }
            }
        }
    })
    .map_err(MeasuredError::Source)?;
    if let Some(e) = push_err {
        return Err(CalibrateError::from(e).into());
    }
    let mut validations = Vec::with_capacity(decs.len());
    for ((name, tu, ty), acc) in decs.into_iter().zip(accs) {
        let frf = acc.finish(rate_hz).map_err(CalibrateError::from)?;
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
            saturation: None,
        });
    }
    let channel = apply_worst(&mut validations, opts.channel, opts.worst_channel, &chans);
    warnings.extend(coherence_warnings(&validations, &chans));
    Ok(Calibration {
        welch_nperseg: welch.nperseg,
        welch_averages,
        quality: Some(report),
        warnings,
        mp_standard_error,
        mp_design: design_model.mp,
        mp_true: None,
        mp_relative_error: None,
        design_relative_error: None,
        spde: est,
        sp,
        samples: n,
        saturation: None,
        coriolis: None,
        validations,
        band_hz: opts.band_hz,
        channel,
        channels: chans,
        design_modes_hz,
    })
}
