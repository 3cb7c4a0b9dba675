//! Standard errors of an identified matrix by batch means over independent segments of the
//! record.
//!
//! The record is cut into `K` consecutive segments of (nearly) equal length; each segment
//! gives its own estimate `X_g` (the same estimator, on that segment's Grams). For an
//! estimator whose error is a sum over samples (to first order), the estimate of the whole
//! record is close to the mean of the segment estimates, and its standard error per entry is
//! the batch-means standard error
//!
//! `se_ij = sqrt( sum_g (X_g,ij - mean_ij)^2 / (K (K - 1)) )`
//!
//! (Student t with `K - 1` degrees of freedom: with [`DEFAULT_SEGMENTS`] = 16, about 94 % of
//! entries lie within two standard errors of the truth when the estimator is unbiased).
//! Segments are independent when they are long against the plant's correlation time (many
//! periods of the lowest mode); a bias (e.g. from a systematic model error) is not covered.
//!
//! [`SegmentedGram`] accumulates the segments while streaming (constant memory: at most
//! `2 x` [`MAX_CHUNKS`] Grams, pairs merged as the record grows).

use super::{Gram, IdentifyError};
use nalgebra::DMatrix;

/// Segments of the batch-means standard error by default.
pub const DEFAULT_SEGMENTS: usize = 16;

/// Chunks kept while streaming (merged pairwise beyond twice this).
pub const MAX_CHUNKS: usize = 64;

/// A Gram accumulator that also keeps consecutive chunks of the record for
/// [`SegmentedGram::standard_errors`].
#[derive(Debug, Clone)]
pub struct SegmentedGram {
    n: usize,
    chunks: Vec<Gram>,
    chunk_len: u64,
    current: Gram,
}

/// The batch-means standard errors of an estimate.
#[derive(Debug, Clone, PartialEq)]
pub struct StandardErrors {
    /// Standard error per entry (same shape and units as the estimate).
    pub se: DMatrix<f64>,
    /// Segments used (`K`).
    pub segments: usize,
    /// Samples per segment (the smallest).
    pub segment_samples: u64,
}

impl SegmentedGram {
    /// An empty accumulator for an `n x n` unknown.
    ///
    /// # Errors
    /// As [`Gram::new`].
    pub fn new(n: usize) -> Result<Self, IdentifyError> {
        Ok(Self {
            n,
            chunks: Vec::new(),
            chunk_len: 256,
            current: Gram::new(n)?,
        })
    }

    /// Add one sample of the joint-space identification ([`Gram::push_sample`]).
    ///
    /// # Errors
    /// As [`Gram::push`].
    pub fn push_sample(&mut self, s: &crate::data::Sample) -> Result<(), IdentifyError> {
        self.current.push_sample(s)?;
        self.roll()
    }

    /// Add consecutive samples: the same chunks and sums, bit for bit, as
    /// [`SegmentedGram::push_sample`] of each in order ([`Gram::push_samples`] up to each
    /// chunk end).
    ///
    /// # Errors
    /// As [`Gram::push`].
    pub fn push_samples(&mut self, samples: &[crate::data::Sample]) -> Result<(), IdentifyError> {
        let mut rest = samples;
        while !rest.is_empty() {
            let room = self.chunk_len.saturating_sub(self.current.samples()).max(1);
            let k = usize::try_from(room).unwrap_or(usize::MAX).min(rest.len());
            let (now, later) = rest.split_at(k);
            self.current.push_samples(now)?;
            self.roll()?;
            rest = later;
        }
        Ok(())
    }

    /// [`SegmentedGram::push_samples`] then [`Gram::push_samples`] of `total` with the
    /// same samples, bit for bit, with each 256-sample block's partial sums computed once
    /// for both (the segments and the total fold the same blocks: chunks are multiples of
    /// 256 samples; `flexhex identify` keeps both).
    ///
    /// # Errors
    /// As [`Gram::push`] (a non-finite sample: as the two calls in turn).
    pub fn push_samples_and(
        &mut self,
        total: &mut Gram,
        samples: &[crate::data::Sample],
    ) -> Result<(), IdentifyError> {
        let finite = samples.iter().fold(true, |ok, s| {
            ok & s
                .acc
                .iter()
                .chain(&s.fb)
                .fold(true, |o, v| o & v.is_finite())
        });
        if !finite {
            self.push_samples(samples)?;
            return total.push_samples(samples);
        }
        let mut rest = samples;
        while !rest.is_empty() {
            let room = self.chunk_len.saturating_sub(self.current.samples()).max(1);
            let k = usize::try_from(room).unwrap_or(usize::MAX).min(rest.len());
            let (now, later) = rest.split_at(k);
            self.current.push_samples_twin(total, now)?;
            self.roll()?;
            rest = later;
        }
        Ok(())
    }

    /// Add one row pair ([`Gram::push`]).
    ///
    /// # Errors
    /// As [`Gram::push`].
    pub fn push(&mut self, a: &[f64], b: &[f64]) -> Result<(), IdentifyError> {
        self.current.push(a, b)?;
        self.roll()
    }

    fn roll(&mut self) -> Result<(), IdentifyError> {
        if self.current.samples() >= self.chunk_len {
            let mut full = std::mem::replace(&mut self.current, Gram::new(self.n)?);
            full.hand_buffer_to(&mut self.current);
            self.chunks.push(full);
            if self.chunks.len() >= 2 * MAX_CHUNKS {
                let old = std::mem::take(&mut self.chunks);
                for pair in old.chunks(2) {
                    let mut g = pair[0].clone();
                    if let Some(h) = pair.get(1) {
                        g.merge(h)?;
                    }
                    self.chunks.push(g);
                }
                self.chunk_len *= 2;
            }
        }
        Ok(())
    }

    /// The segments of a whole record.
    ///
    /// # Errors
    /// As [`Gram::push`].
    pub fn from_record(rec: &crate::data::Record) -> Result<Self, IdentifyError> {
        let mut g = Self::new(6)?;
        let mut a = [0.0; 6];
        let mut b = [0.0; 6];
        for k in 0..rec.len() {
            for i in 0..6 {
                a[i] = rec.acc[i].get(k).copied().unwrap_or(f64::NAN);
                b[i] = rec.fb[i].get(k).copied().unwrap_or(f64::NAN);
            }
            g.push(&a, &b)?;
        }
        Ok(g)
    }

    /// The Gram of the whole record (every chunk merged).
    ///
    /// # Errors
    /// As [`Gram::merge`].
    pub fn total(&self) -> Result<Gram, IdentifyError> {
        let mut g = Gram::new(self.n)?;
        for c in &self.chunks {
            g.merge(c)?;
        }
        g.merge(&self.current)?;
        Ok(g)
    }

    /// Batch-means standard errors (module doc) of `estimator` over `segments` consecutive
    /// segments (fewer if the record has fewer chunks; `None` below two).
    ///
    /// # Errors
    /// The estimator's error on a segment.
    pub fn standard_errors(
        &self,
        segments: usize,
        estimator: impl Fn(&Gram) -> Result<DMatrix<f64>, IdentifyError>,
    ) -> Result<Option<StandardErrors>, IdentifyError> {
        let mut chunks: Vec<&Gram> = self.chunks.iter().collect();
        if self.current.samples() > 0 {
            chunks.push(&self.current);
        }
        let k = segments.min(chunks.len());
        if k < 2 {
            return Ok(None);
        }
        // Consecutive groups of chunks: group g holds chunks [g c / k, (g + 1) c / k).
        let c = chunks.len();
        let mut est = Vec::with_capacity(k);
        let mut smallest = u64::MAX;
        for g in 0..k {
            let mut acc = Gram::new(self.n)?;
            for ch in &chunks[g * c / k..(g + 1) * c / k] {
                acc.merge(ch)?;
            }
            smallest = smallest.min(acc.samples());
            est.push(estimator(&acc)?);
        }
        let kf = k as f64;
        let mean = est
            .iter()
            .fold(DMatrix::zeros(self.n, self.n), |m, x| m + x)
            / kf;
        let se = DMatrix::from_fn(self.n, self.n, |i, j| {
            let ss: f64 = est.iter().map(|x| (x[(i, j)] - mean[(i, j)]).powi(2)).sum();
            (ss / (kf * (kf - 1.0))).sqrt()
        });
        Ok(Some(StandardErrors {
            se,
            segments: k,
            segment_samples: smallest,
        }))
    }
}
