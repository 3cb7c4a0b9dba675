//! Data-quality gates for measured records: clipping, dead channels, a noise estimate, and
//! the Welch segment length a record supports.
//!
//! A [`QualityMonitor`] takes the samples one at a time or in chunks of any size (constant
//! memory, so a streaming reader can feed it: `flexhex frf` and `calibrate --data` do) and
//! gives a [`QualityReport`] per channel, the same as [`assess`] of the whole record:
//!
//! * **clipping**: samples at the channel's extreme value (its maximum or its minimum) that
//!   lie in runs of at least two consecutive samples. A converter pinned at full scale
//!   repeats its extreme code; a continuous signal reaches its extreme once. The fraction is
//!   over the record's samples; above [`CLIP_FRACTION_LIMIT`] (0.1 %) the record is refused
//!   ([`QualityReport::gate`]) unless the caller allows clipping.
//! * **dead / constant**: every sample equal (including all zeros), or a non-finite sample.
//! * **SNR** (dB), a lower bound from first differences: for a signal band-limited well below
//!   Nyquist the difference `x[k+1] - x[k]` is dominated by white noise of variance
//!   `var(dx) / 2`, so `SNR >= 10 log10(var(x) / (var(dx) / 2))`.
//!
//! Saturation of a measured record is otherwise unknown: [`crate::data::Record::clips`] is
//! `None` for it, and faces say "unknown", never 0.

use super::Sample;

/// Clipped-sample fraction above which a record is refused (0.1 %).
pub const CLIP_FRACTION_LIMIT: f64 = 1e-3;

/// SNR (dB) below which a channel is warned about (the first-difference bound, 10 dB).
pub const SNR_WARNING_DB: f64 = 10.0;

/// Ordinary coherence below which a separation figure is marked unreliable (mean over the
/// band of the channel's own coherence).
pub const COHERENCE_LIMIT: f64 = 0.5;

/// Welch averages aimed at by [`adaptive_nperseg`] (with 50 % overlap); at least
/// [`MIN_AVERAGES`] are needed for a 6 x 6 H1 estimate (the input spectral matrix is a sum of
/// rank-one terms, singular with fewer than six).
pub const TARGET_AVERAGES: usize = 15;

/// Fewest Welch averages accepted for a 6 x 6 H1 estimate.
pub const MIN_AVERAGES: usize = 6;

/// Quality errors: a record that must not be used as it is.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum QualityError {
    /// Too many samples pinned at a channel's extreme value.
    #[error(
        "channel {channel} is clipped: {clipped} of {samples} samples ({:.2} %) sit at its extreme values {lo} / {hi} (limit {:.2} %; allow with --allow-clipping)",
        100.0 * fraction, 100.0 * limit
    )]
    Clipped {
        /// The channel (`acc3`, ...).
        channel: String,
        /// Clipped samples.
        clipped: usize,
        /// Samples of the record.
        samples: usize,
        /// `clipped / samples`.
        fraction: f64,
        /// The limit ([`CLIP_FRACTION_LIMIT`]).
        limit: f64,
        /// The channel's minimum.
        lo: f64,
        /// The channel's maximum.
        hi: f64,
    },
    /// A channel that never changes (or holds a non-finite sample).
    #[error("channel {channel} is dead: {detail}")]
    Dead {
        /// The channel.
        channel: String,
        /// What is wrong (`constant at 0`, `non-finite sample`).
        detail: String,
    },
    /// A record too short for the requested spectral estimate.
    #[error(
        "the record is too short: {samples} samples give {averages} Welch averages of nperseg {nperseg} (a 6x6 H1 needs at least {MIN_AVERAGES}; use a smaller --nperseg or a longer record)"
    )]
    TooShort {
        /// Samples of the record.
        samples: usize,
        /// The segment length.
        nperseg: usize,
        /// Averages it gives (50 % overlap).
        averages: usize,
    },
}

/// A warning about a usable record.
#[derive(Debug, Clone, PartialEq)]
pub enum QualityWarning {
    /// Some clipping, allowed (below the limit, or above it with clipping allowed).
    Clipped {
        /// The channel.
        channel: String,
        /// Clipped fraction.
        fraction: f64,
    },
    /// A low first-difference SNR bound.
    LowSnr {
        /// The channel.
        channel: String,
        /// The SNR bound (dB).
        snr_db: f64,
    },
    /// Low coherence over the band: a separation figure computed there is unreliable.
    LowCoherence {
        /// What (`identified_similarity channel 3`).
        what: String,
        /// Mean coherence over the band.
        coherence: f64,
    },
}

impl std::fmt::Display for QualityWarning {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            QualityWarning::Clipped { channel, fraction } => write!(
                f,
                "channel {channel}: {:.3} % of samples clipped at its extreme values",
                100.0 * fraction
            ),
            QualityWarning::LowSnr { channel, snr_db } => write!(
                f,
                "channel {channel}: SNR (first-difference bound) {snr_db:.1} dB below {SNR_WARNING_DB} dB"
            ),
            QualityWarning::LowCoherence { what, coherence } => write!(
                f,
                "{what}: mean coherence over the band {coherence:.2} below {COHERENCE_LIMIT}: its separation is unreliable"
            ),
        }
    }
}

/// The quality of one channel.
#[derive(Debug, Clone, PartialEq)]
pub struct ChannelQuality {
    /// The channel (`fm1..6`, `fb1..6`, `acc1..6`).
    pub channel: String,
    /// Samples.
    pub samples: usize,
    /// Minimum and maximum (channel units).
    pub min: f64,
    /// Maximum.
    pub max: f64,
    /// Samples at the extreme values in runs of at least two (module doc).
    pub clipped: usize,
    /// `clipped / samples`.
    pub clip_fraction: f64,
    /// Every sample equal, or a non-finite sample.
    pub dead: bool,
    /// The first-difference SNR bound (dB); `NaN` for a dead channel.
    pub snr_db: f64,
}

/// The quality of a record: one entry per channel, in the order `fm`, `fb`, `acc`.
#[derive(Debug, Clone, PartialEq)]
pub struct QualityReport {
    /// The channels.
    pub channels: Vec<ChannelQuality>,
}

impl QualityReport {
    /// Gate the record: [`QualityError::Dead`] for the first dead channel, then
    /// [`QualityError::Clipped`] for the most clipped channel above [`CLIP_FRACTION_LIMIT`]
    /// (unless `allow_clipping`); else the warnings (clipping, low SNR).
    ///
    /// # Errors
    /// As above.
    pub fn gate(&self, allow_clipping: bool) -> Result<Vec<QualityWarning>, QualityError> {
        if let Some(c) = self.channels.iter().find(|c| c.dead) {
            return Err(QualityError::Dead {
                channel: c.channel.clone(),
                detail: if c.min.is_finite() && c.max.is_finite() {
                    format!("constant at {} over {} samples", c.min, c.samples)
                } else {
                    "a non-finite sample".into()
                },
            });
        }
        let worst = self
            .channels
            .iter()
            // the first of the most clipped channels (`max_by` would name the last of a tie)
            .min_by(|a, b| b.clip_fraction.total_cmp(&a.clip_fraction));
        if let Some(c) = worst
            && c.clip_fraction > CLIP_FRACTION_LIMIT
            && !allow_clipping
        {
            return Err(QualityError::Clipped {
                channel: c.channel.clone(),
                clipped: c.clipped,
                samples: c.samples,
                fraction: c.clip_fraction,
                limit: CLIP_FRACTION_LIMIT,
                lo: c.min,
                hi: c.max,
            });
        }
        let mut w = Vec::new();
        for c in &self.channels {
            if c.clipped > 0 {
                w.push(QualityWarning::Clipped {
                    channel: c.channel.clone(),
                    fraction: c.clip_fraction,
                });
            }
            if c.snr_db < SNR_WARNING_DB {
                w.push(QualityWarning::LowSnr {
                    channel: c.channel.clone(),
                    snr_db: c.snr_db,
                });
            }
        }
        Ok(w)
    }
}

#[derive(Debug, Clone, Default)]
struct Channel {
    n: usize,
    first: f64,
    s1: f64,
    s2: f64,
    d1: f64,
    d2: f64,
    prev: f64,
    hi: f64,
    hi_run: usize,
    hi_clipped: usize,
    lo: f64,
    lo_run: usize,
    lo_clipped: usize,
    nonfinite: bool,
}

impl Channel {
    fn push(&mut self, x: f64) {
        if !x.is_finite() {
            self.nonfinite = true;
            return;
        }
        if self.n == 0 {
            self.first = x;
            self.hi = x;
            self.lo = x;
            self.hi_run = 1;
            self.lo_run = 1;
        } else {
            let d = x - self.prev;
            self.d1 += d;
            self.d2 += d * d;
            extreme(x, &mut self.hi, &mut self.hi_run, &mut self.hi_clipped, 1.0);
            extreme(
                x,
                &mut self.lo,
                &mut self.lo_run,
                &mut self.lo_clipped,
                -1.0,
            );
        }
        // Sums shifted by the first sample (no cancellation for a large offset).
        let y = x - self.first;
        self.s1 += y;
        self.s2 += y * y;
        self.prev = x;
        self.n += 1;
    }

    fn finish(&self, name: String) -> ChannelQuality {
        let n = self.n.max(1) as f64;
        let var = (self.s2 / n - (self.s1 / n).powi(2)).max(0.0);
        let m = (self.n.saturating_sub(1)).max(1) as f64;
        let var_d = (self.d2 / m - (self.d1 / m).powi(2)).max(0.0);
        let dead = self.nonfinite || self.n == 0 || self.hi == self.lo;
        let snr_db = if dead {
            f64::NAN
        } else if var_d == 0.0 {
            f64::INFINITY
        } else {
            10.0 * (var / (0.5 * var_d)).log10()
        };
        // A dead channel is not "clipped": its one value is both extremes.
        let clipped = if dead {
            0
        } else {
            self.hi_clipped + self.lo_clipped
        };
        ChannelQuality {
            channel: name,
            samples: self.n,
            min: if self.nonfinite { f64::NAN } else { self.lo },
            max: if self.nonfinite { f64::NAN } else { self.hi },
            clipped,
            clip_fraction: clipped as f64 / n,
            dead,
            snr_db,
        }
    }
}

/// Track the running extreme `ext` (max for `sign = 1`, min for `-1`): the length of the
/// current run at it and the samples in runs of at least two; a new extreme resets both.
fn extreme(x: f64, ext: &mut f64, run: &mut usize, clipped: &mut usize, sign: f64) {
    if sign * x > sign * *ext {
        *ext = x;
        *run = 1;
        *clipped = 0;
    } else if x == *ext {
        *run += 1;
        match *run {
            2 => *clipped += 2,
            r if r > 2 => *clipped += 1,
            _ => {}
        }
    } else {
        *run = 0;
    }
}

/// Whether every channel value of a sample is finite.
fn finite(s: &Sample) -> bool {
    let fm = s.fm.unwrap_or_default();
    s.fb.iter()
        .chain(&s.acc)
        .chain(&fm)
        .fold(true, |ok, x| ok & x.is_finite())
}

/// `W` channels' [`Channel`] state held in registers (struct of arrays, the counts as exact
/// integers in `f64`, below 2^53), updated in lockstep over a run of samples: the fast path
/// of [`QualityMonitor::push_all`]. Each lane does, per sample, exactly the operations of
/// [`Channel::push`] on a finite sample after the channel's first (the same subtractions,
/// products and sums in the same order, the run bookkeeping of `extreme` as selects instead
/// of branches), so the state and every report are bit-identical; the lanes run in vector
/// registers (the loop is over samples with the state of `W` channels live, so nothing is
/// stored per sample).
#[derive(Clone, Copy)]
struct Lanes<const W: usize> {
    n: [f64; W],
    first: [f64; W],
    s1: [f64; W],
    s2: [f64; W],
    d1: [f64; W],
    d2: [f64; W],
    prev: [f64; W],
    hi: [f64; W],
    hi_run: [f64; W],
    hi_clipped: [f64; W],
    lo: [f64; W],
    lo_run: [f64; W],
    lo_clipped: [f64; W],
}

impl<const W: usize> Lanes<W> {
    /// The state of `chans` (exactly `W`).
    #[inline(always)]
    fn load(chans: &[Channel]) -> Self {
        let f = |g: fn(&Channel) -> f64| -> [f64; W] {
            std::array::from_fn(|c| chans.get(c).map_or(0.0, g))
        };
        Lanes {
            n: f(|c| c.n as f64),
            first: f(|c| c.first),
            s1: f(|c| c.s1),
            s2: f(|c| c.s2),
            d1: f(|c| c.d1),
            d2: f(|c| c.d2),
            prev: f(|c| c.prev),
            hi: f(|c| c.hi),
            hi_run: f(|c| c.hi_run as f64),
            hi_clipped: f(|c| c.hi_clipped as f64),
            lo: f(|c| c.lo),
            lo_run: f(|c| c.lo_run as f64),
            lo_clipped: f(|c| c.lo_clipped as f64),
        }
    }

    /// Write the state back into `chans` (their `nonfinite` flags are unchanged).
    #[inline(always)]
    fn store(&self, chans: &mut [Channel]) {
        for (c, ch) in chans.iter_mut().take(W).enumerate() {
            ch.n = self.n[c] as usize;
            ch.first = self.first[c];
            ch.s1 = self.s1[c];
            ch.s2 = self.s2[c];
            ch.d1 = self.d1[c];
            ch.d2 = self.d2[c];
            ch.prev = self.prev[c];
            ch.hi = self.hi[c];
            ch.hi_run = self.hi_run[c] as usize;
            ch.hi_clipped = self.hi_clipped[c] as usize;
            ch.lo = self.lo[c];
            ch.lo_run = self.lo_run[c] as usize;
            ch.lo_clipped = self.lo_clipped[c] as usize;
        }
    }

    /// Push lanes `o..o + W` of `get(sample)` of every sample into `chans[o..o + W]`:
    /// [`Channel::push`] of each value, for finite values on channels with `n > 0` (the
    /// caller's precondition). The state lives in local arrays (registers) over the loop,
    /// every update an unconditional select.
    #[cfg(any(test, not(target_arch = "x86_64")))]
    #[inline(always)]
    fn run(
        chans: &mut [Channel; 6],
        o: usize,
        samples: &[Sample],
        get: impl Fn(&Sample) -> &[f64; 6],
    ) {
        let Some(ch) = chans.get_mut(o..o + W) else {
            return;
        };
        let Lanes {
            mut n,
            first,
            mut s1,
            mut s2,
            mut d1,
            mut d2,
            mut prev,
            mut hi,
            mut hi_run,
            mut hi_clipped,
            mut lo,
            mut lo_run,
            mut lo_clipped,
        } = Self::load(ch);
        for s in samples {
            let g = get(s);
            let x: [f64; W] = std::array::from_fn(|c| g.get(o + c).copied().unwrap_or(0.0));
            for c in 0..W {
                let x = x[c];
                let d = x - prev[c];
                d1[c] += d;
                d2[c] += d * d;
                // extreme(x, hi, .., 1.0): 1.0 * x > 1.0 * hi is x > hi exactly
                let gt = x > hi[c];
                let run = if x == hi[c] { hi_run[c] + 1.0 } else { 0.0 };
                let add = if run == 2.0 {
                    2.0
                } else if run > 2.0 {
                    1.0
                } else {
                    0.0
                };
                hi_clipped[c] = if gt { 0.0 } else { hi_clipped[c] + add };
                hi_run[c] = if gt { 1.0 } else { run };
                hi[c] = if gt { x } else { hi[c] };
                // extreme(x, lo, .., -1.0): -x > -lo is x < lo exactly
                let lt = x < lo[c];
                let run = if x == lo[c] { lo_run[c] + 1.0 } else { 0.0 };
                let add = if run == 2.0 {
                    2.0
                } else if run > 2.0 {
                    1.0
                } else {
                    0.0
                };
                lo_clipped[c] = if lt { 0.0 } else { lo_clipped[c] + add };
                lo_run[c] = if lt { 1.0 } else { run };
                lo[c] = if lt { x } else { lo[c] };
                let y = x - first[c];
                s1[c] += y;
                s2[c] += y * y;
                prev[c] = x;
                n[c] += 1.0;
            }
        }
        Lanes {
            n,
            first,
            s1,
            s2,
            d1,
            d2,
            prev,
            hi,
            hi_run,
            hi_clipped,
            lo,
            lo_run,
            lo_clipped,
        }
        .store(ch);
    }
}

/// Samples per block of the interior test of [`lanes_group`].
const INTERIOR_BLOCK: usize = 256;

/// Channels `0..6` of `get(sample)` over `samples`, two lanes at a time, in blocks of
/// [`INTERIOR_BLOCK`] samples. A block whose values all lie strictly inside their channel's
/// current range ([`interior_pair`], the common case once a record has shown its range)
/// changes no extreme and ends every run at the extremes (`extreme` takes its last branch
/// for each of its samples), so only the sums move ([`sums_pair`]); any other block goes
/// through every step of [`Channel::push`] ([`full_pair`]). Either way each lane gets the
/// same IEEE operations in the same order, so the state is bit-identical.
fn lanes_group(
    chans: &mut [Channel; 6],
    samples: &[Sample],
    get: impl Fn(&Sample) -> &[f64; 6] + Copy,
) {
    for o in [0, 2, 4] {
        for block in samples.chunks(INTERIOR_BLOCK) {
            if interior_pair(chans, o, block, get) {
                sums_pair(chans, o, block, get);
            } else {
                full_pair(chans, o, block, get);
            }
        }
    }
}

/// Whether every value of lanes `o, o + 1` of `samples` is strictly between its channel's
/// current minimum and maximum (false for a NaN).
#[inline(always)]
fn interior_pair(
    chans: &[Channel; 6],
    o: usize,
    samples: &[Sample],
    get: impl Fn(&Sample) -> &[f64; 6],
) -> bool {
    let (Some(a), Some(b)) = (chans.get(o), chans.get(o + 1)) else {
        return false;
    };
    let (lo0, hi0, lo1, hi1) = (a.lo, a.hi, b.lo, b.hi);
    samples.iter().fold(true, |ok, s| {
        let g = get(s);
        let x0 = g.get(o).copied().unwrap_or(f64::NAN);
        let x1 = g.get(o + 1).copied().unwrap_or(f64::NAN);
        ok & (x0 > lo0) & (x0 < hi0) & (x1 > lo1) & (x1 < hi1)
    })
}

/// [`Channel::push`] of lanes `o, o + 1` of `samples` that are all interior
/// ([`interior_pair`]): the sums and the previous value as there ([`Lanes::sums`]), the
/// extremes and clip counts unchanged, the runs at the extremes ended.
#[inline(always)]
fn sums_pair(
    chans: &mut [Channel; 6],
    o: usize,
    samples: &[Sample],
    get: impl Fn(&Sample) -> &[f64; 6],
) {
    let Some(ch) = chans.get_mut(o..o + 2) else {
        return;
    };
    let mut l = Lanes::<2>::load(ch);
    let lanes = |s: &Sample| match get(s).get(o..o + 2) {
        Some(&[a, b]) => [a, b],
        _ => [0.0; 2],
    };
    #[cfg(target_arch = "x86_64")]
    // SAFETY: SSE2 is part of the x86_64 baseline, the only precondition of calling a
    // `#[target_feature(enable = "sse2")]` function.
    unsafe {
        l.sums_sse2(samples, lanes)
    };
    #[cfg(not(target_arch = "x86_64"))]
    l.sums(samples, lanes);
    if !samples.is_empty() {
        // exact: the counts are integers below 2^53
        l.n = l.n.map(|n| n + samples.len() as f64);
        l.hi_run = [0.0; 2];
        l.lo_run = [0.0; 2];
    }
    l.store(ch);
}

impl Lanes<2> {
    /// The sums' steps of [`Channel::push`] for the two lanes of each interior sample
    /// (portable; the count, extremes and runs are the caller's).
    #[cfg(any(test, not(target_arch = "x86_64")))]
    fn sums(&mut self, samples: &[Sample], lanes: impl Fn(&Sample) -> [f64; 2]) {
        for s in samples {
            for (c, x) in lanes(s).into_iter().enumerate() {
                let d = x - self.prev[c];
                self.d1[c] += d;
                self.d2[c] += d * d;
                let y = x - self.first[c];
                self.s1[c] += y;
                self.s2[c] += y * y;
                self.prev[c] = x;
            }
        }
    }

    /// [`Lanes::sums`] with both lanes in one SSE2 register (the same IEEE operations in
    /// the same order; the compiler kept them scalar).
    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "sse2")]
    fn sums_sse2(&mut self, samples: &[Sample], lanes: impl Fn(&Sample) -> [f64; 2]) {
        use std::arch::x86_64::*;
        let v = |a: [f64; 2]| _mm_set_pd(a[1], a[0]);
        let first = v(self.first);
        let (mut s1, mut s2) = (v(self.s1), v(self.s2));
        let (mut d1, mut d2, mut prev) = (v(self.d1), v(self.d2), v(self.prev));
        for s in samples {
            let x = v(lanes(s));
            let d = _mm_sub_pd(x, prev);
            d1 = _mm_add_pd(d1, d);
            d2 = _mm_add_pd(d2, _mm_mul_pd(d, d));
            let y = _mm_sub_pd(x, first);
            s1 = _mm_add_pd(s1, y);
            s2 = _mm_add_pd(s2, _mm_mul_pd(y, y));
            prev = x;
        }
        let a = |m: __m128d| -> [f64; 2] {
            let mut out = [0.0; 2];
            // SAFETY: `out` holds two f64, the 16 bytes `_mm_storeu_pd` writes (unaligned).
            unsafe { _mm_storeu_pd(out.as_mut_ptr(), m) };
            out
        };
        self.s1 = a(s1);
        self.s2 = a(s2);
        self.d1 = a(d1);
        self.d2 = a(d2);
        self.prev = a(prev);
    }
}

/// Every step of [`Channel::push`] for lanes `o, o + 1` of `samples` ([`Lanes::run`]).
#[cfg(not(target_arch = "x86_64"))]
#[inline(always)]
fn full_pair(
    chans: &mut [Channel; 6],
    o: usize,
    samples: &[Sample],
    get: impl Fn(&Sample) -> &[f64; 6],
) {
    Lanes::<2>::run(chans, o, samples, get);
}

/// Every step of [`Channel::push`] for lanes `o, o + 1` of `samples`, two lanes per SSE2
/// register (x86_64's baseline): the operations of [`Lanes::run`] written as intrinsics
/// (the compiler turned the portable selects into masked stores), the same IEEE operations
/// in the same order.
#[cfg(target_arch = "x86_64")]
#[inline(always)]
fn full_pair(
    chans: &mut [Channel; 6],
    o: usize,
    samples: &[Sample],
    get: impl Fn(&Sample) -> &[f64; 6],
) {
    // SAFETY: SSE2 is part of the x86_64 baseline (every x86_64 CPU has it), the only
    // precondition of calling a `#[target_feature(enable = "sse2")]` function.
    unsafe { pair_sse2(chans, o, samples, get) };
}

/// Lanes `o, o + 1` of [`full_pair`] (SSE2 is part of x86_64, so the attribute only lets
/// the intrinsics be called safely).
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "sse2")]
fn pair_sse2(
    chans: &mut [Channel; 6],
    o: usize,
    samples: &[Sample],
    get: impl Fn(&Sample) -> &[f64; 6],
) {
    use std::arch::x86_64::*;
    let Some(ch) = chans.get_mut(o..o + 2) else {
        return;
    };
    let l = Lanes::<2>::load(ch);
    // lane 0 in the low half
    let v = |a: [f64; 2]| _mm_set_pd(a[1], a[0]);
    let (mut n, first, mut s1, mut s2) = (v(l.n), v(l.first), v(l.s1), v(l.s2));
    let (mut d1, mut d2, mut prev) = (v(l.d1), v(l.d2), v(l.prev));
    let (mut hi, mut hi_run, mut hi_clipped) = (v(l.hi), v(l.hi_run), v(l.hi_clipped));
    let (mut lo, mut lo_run, mut lo_clipped) = (v(l.lo), v(l.lo_run), v(l.lo_clipped));
    let one = _mm_set1_pd(1.0);
    let two = _mm_set1_pd(2.0);
    // m ? a : b
    let sel = |m: __m128d, a: __m128d, b: __m128d| _mm_or_pd(_mm_and_pd(m, a), _mm_andnot_pd(m, b));
    // the clip count increment of a run of length `run`: 2 at 2, 1 above, else 0
    let inc = |run: __m128d| {
        _mm_or_pd(
            _mm_and_pd(_mm_cmpeq_pd(run, two), two),
            _mm_and_pd(_mm_cmpgt_pd(run, two), one),
        )
    };
    for s in samples {
        let g = get(s);
        let x = _mm_set_pd(
            g.get(o + 1).copied().unwrap_or(0.0),
            g.get(o).copied().unwrap_or(0.0),
        );
        let d = _mm_sub_pd(x, prev);
        d1 = _mm_add_pd(d1, d);
        d2 = _mm_add_pd(d2, _mm_mul_pd(d, d));
        // extreme(x, hi, .., 1.0)
        let gt = _mm_cmpgt_pd(x, hi);
        let run = _mm_and_pd(_mm_cmpeq_pd(x, hi), _mm_add_pd(hi_run, one));
        hi_clipped = _mm_andnot_pd(gt, _mm_add_pd(hi_clipped, inc(run)));
        hi_run = sel(gt, one, run);
        hi = sel(gt, x, hi);
        // extreme(x, lo, .., -1.0)
        let lt = _mm_cmplt_pd(x, lo);
        let run = _mm_and_pd(_mm_cmpeq_pd(x, lo), _mm_add_pd(lo_run, one));
        lo_clipped = _mm_andnot_pd(lt, _mm_add_pd(lo_clipped, inc(run)));
        lo_run = sel(lt, one, run);
        lo = sel(lt, x, lo);
        let y = _mm_sub_pd(x, first);
        s1 = _mm_add_pd(s1, y);
        s2 = _mm_add_pd(s2, _mm_mul_pd(y, y));
        prev = x;
        n = _mm_add_pd(n, one);
    }
    let a = |m: __m128d| -> [f64; 2] {
        let mut out = [0.0; 2];
        // SAFETY: `out` holds two f64, the 16 bytes `_mm_storeu_pd` writes (unaligned).
        unsafe { _mm_storeu_pd(out.as_mut_ptr(), m) };
        out
    };
    Lanes::<2> {
        n: a(n),
        first: a(first),
        s1: a(s1),
        s2: a(s2),
        d1: a(d1),
        d2: a(d2),
        prev: a(prev),
        hi: a(hi),
        hi_run: a(hi_run),
        hi_clipped: a(hi_clipped),
        lo: a(lo),
        lo_run: a(lo_run),
        lo_clipped: a(lo_clipped),
    }
    .store(ch);
}

/// Streaming quality accumulator over the samples of a record or a file.
#[derive(Debug, Clone, Default)]
pub struct QualityMonitor {
    fm: [Channel; 6],
    fb: [Channel; 6],
    acc: [Channel; 6],
    has_fm: bool,
    rows: usize,
}

impl QualityMonitor {
    /// An empty monitor.
    pub fn new() -> Self {
        Self::default()
    }

    /// Add one sample (motor forces only if present).
    pub fn push(&mut self, s: &Sample) {
        self.rows += 1;
        if let Some(fm) = &s.fm {
            self.has_fm = true;
            for (c, x) in self.fm.iter_mut().zip(fm) {
                c.push(*x);
            }
        }
        for (c, x) in self.fb.iter_mut().zip(&s.fb) {
            c.push(*x);
        }
        for (c, x) in self.acc.iter_mut().zip(&s.acc) {
            c.push(*x);
        }
    }

    /// Add a chunk of consecutive samples (any length; the same as [`QualityMonitor::push`]
    /// of each in order, bit for bit: runs of finite samples update the channels in vector
    /// lanes with the same operations in the same order).
    pub fn push_all(&mut self, samples: &[Sample]) {
        let mut rest = samples;
        while let Some((s, tail)) = rest.split_first() {
            // runs of samples that are finite, after each channel's first sample, with the
            // motor forces present or absent as before go through the lanes
            let fm = s.fm.is_some();
            let seen = |g: &[Channel; 6]| g.iter().all(|c| c.n > 0);
            let ready = seen(&self.fb) && seen(&self.acc) && (!fm || seen(&self.fm));
            let run = if ready {
                rest.iter()
                    .position(|x| x.fm.is_some() != fm || !finite(x))
                    .unwrap_or(rest.len())
            } else {
                0
            };
            if run == 0 {
                self.push(s);
                rest = tail;
                continue;
            }
            let (chunk, after) = rest.split_at(run);
            if fm {
                lanes_group(&mut self.fm, chunk, |x| x.fm.as_ref().unwrap_or(&[0.0; 6]));
            }
            lanes_group(&mut self.fb, chunk, |x| &x.fb);
            lanes_group(&mut self.acc, chunk, |x| &x.acc);
            self.rows += run;
            rest = after;
        }
    }

    /// Samples seen (the record length so far).
    pub fn samples(&self) -> usize {
        self.rows
    }

    /// The report of every channel seen.
    pub fn report(&self) -> QualityReport {
        let mut channels = Vec::with_capacity(18);
        if self.has_fm {
            for (i, c) in self.fm.iter().enumerate() {
                channels.push(c.finish(format!("fm{}", i + 1)));
            }
        }
        for (i, c) in self.fb.iter().enumerate() {
            channels.push(c.finish(format!("fb{}", i + 1)));
        }
        for (i, c) in self.acc.iter().enumerate() {
            channels.push(c.finish(format!("acc{}", i + 1)));
        }
        QualityReport { channels }
    }
}

/// The quality of a whole record ([`QualityMonitor`] over its samples).
pub fn assess(rec: &super::Record) -> QualityReport {
    let mut m = QualityMonitor::new();
    let mut k = 0;
    while let Some(s) = rec.sample(k) {
        m.push(&s);
        k += 1;
    }
    m.report()
}

/// Welch averages of `n` samples in segments of `nperseg` with 50 % overlap.
pub fn averages(n: usize, nperseg: usize) -> usize {
    let step = (nperseg - nperseg / 2).max(1);
    if n < nperseg {
        0
    } else {
        (n - nperseg / 2) / step
    }
}

/// The default Welch segment length for a record of `n` samples: the largest power of two
/// (at most `cap`, at least 64) giving [`TARGET_AVERAGES`] averages with 50 % overlap, so a
/// 6 x 6 H1 has enough averages.
///
/// # Errors
/// [`QualityError::TooShort`] when even 64 gives fewer than [`MIN_AVERAGES`].
pub fn adaptive_nperseg(n: usize, cap: usize) -> Result<usize, QualityError> {
    let mut p = cap.max(64).next_power_of_two();
    if p > cap.max(64) {
        p /= 2;
    }
    while p > 64 && averages(n, p) < TARGET_AVERAGES {
        p /= 2;
    }
    check_averages(n, p)?;
    Ok(p)
}

/// Check that `nperseg` gives at least [`MIN_AVERAGES`] averages of `n` samples.
///
/// # Errors
/// [`QualityError::TooShort`].
pub fn check_averages(n: usize, nperseg: usize) -> Result<usize, QualityError> {
    let a = averages(n, nperseg);
    if a < MIN_AVERAGES {
        return Err(QualityError::TooShort {
            samples: n,
            nperseg,
            averages: a,
        });
    }
    Ok(a)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn sample(x: f64) -> Sample {
        Sample {
            t: None,
            fm: None,
            fb: [x, 1.0 + x, -x, x * 0.5, x + 3.0, x],
            acc: [x, x, x, x, x, x],
        }
    }

    #[test]
    fn a_sine_is_not_clipped_and_a_pinned_one_is() {
        let mut m = QualityMonitor::new();
        for k in 0..10_000 {
            m.push(&sample((0.01 * k as f64).sin()));
        }
        let r = m.report();
        assert!(r.channels.iter().all(|c| c.clip_fraction < 1e-3), "{r:?}");
        let mut m = QualityMonitor::new();
        for k in 0..10_000 {
            m.push(&sample((0.01 * k as f64).sin().clamp(-0.5, 0.5)));
        }
        let r = m.report();
        let c = &r.channels[0];
        assert!(c.clip_fraction > 0.5, "{c:?}");
        match r.gate(false) {
            Err(QualityError::Clipped { channel, .. }) => assert!(channel.starts_with("fb")),
            other => panic!("{other:?}"),
        }
        assert!(r.gate(true).is_ok());
    }

    /// Samples with clipped runs at both extremes, repeated values, a channel whose first
    /// value is non-finite, a NaN and an infinity later, and motor forces that come and go.
    fn awkward_samples(n: usize) -> Vec<Sample> {
        let mut st = 0x9E37_79B9_7F4A_7C15u64;
        let mut next = move || {
            st ^= st << 13;
            st ^= st >> 7;
            st ^= st << 17;
            st
        };
        (0..n)
            .map(|k| {
                let mut v = [0.0; 18];
                for (c, x) in v.iter_mut().enumerate() {
                    let r = next();
                    let u = (r >> 11) as f64 / (1u64 << 53) as f64 - 0.5;
                    *x = match c % 6 {
                        0 => (3.0 * u).clamp(-1.0, 1.0),
                        1 => (r % 3) as f64 - 1.0,
                        2 => u.clamp(-0.2, 0.45),
                        3 if k == 0 && c == 9 => f64::NAN,
                        4 if k == 300 => f64::INFINITY,
                        4 if k == 301 => f64::NAN,
                        _ => u * 1e3 + 7.0,
                    };
                }
                Sample {
                    t: None,
                    fm: (k / 97 % 3 != 1).then(|| std::array::from_fn(|i| v[i])),
                    fb: std::array::from_fn(|i| v[6 + i]),
                    acc: std::array::from_fn(|i| v[12 + i]),
                }
            })
            .collect()
    }

    /// `push_all` (the lanes) gives the state of `push` of each sample, bit for bit, for
    /// any chunking, across non-finite values and motor forces coming and going.
    #[test]
    fn push_all_equals_push_bit_for_bit() {
        let samples = awkward_samples(2000);
        let mut one = QualityMonitor::new();
        for s in &samples {
            one.push(s);
        }
        let want = format!("{:?}", (&one.fm, &one.fb, &one.acc, one.rows, one.has_fm));
        for size in [1, 2, 5, 64, 333, 2000] {
            let mut m = QualityMonitor::new();
            for chunk in samples.chunks(size) {
                m.push_all(chunk);
            }
            let got = format!("{:?}", (&m.fm, &m.fb, &m.acc, m.rows, m.has_fm));
            assert_eq!(got, want, "chunk {size}");
        }
        let r = one.report();
        assert!(r.channels.iter().any(|c| c.clipped > 0), "{r:?}");
        assert!(r.channels.iter().any(|c| c.dead), "{r:?}");
    }

    /// The portable lanes and the SSE2 kernel agree bit for bit.
    #[test]
    fn portable_lanes_equal_the_platform_kernel() {
        let samples: Vec<Sample> = awkward_samples(3000)
            .into_iter()
            .filter(|s| s.fb.iter().all(|x| x.is_finite()))
            .collect();
        let mut a = QualityMonitor::new();
        a.push_all(&samples[..1]);
        let mut b = a.clone();
        lanes_group(&mut a.fb, &samples[1..], |x| &x.fb);
        Lanes::<4>::run(&mut b.fb, 0, &samples[1..], |x| &x.fb);
        Lanes::<2>::run(&mut b.fb, 4, &samples[1..], |x| &x.fb);
        assert_eq!(format!("{:?}", a.fb), format!("{:?}", b.fb));
        assert!(a.fb.iter().all(|c| c.n == samples.len()));
    }

    /// A long record of values inside a settled range: its blocks take the sums-only path
    /// (`interior_pair` holds), and `push_all` still gives `push`'s state bit for bit; the
    /// SSE2 sums equal the portable ones.
    #[test]
    fn interior_blocks_take_the_sums_path_bit_for_bit() {
        let samples: Vec<Sample> = awkward_samples(20_000)
            .into_iter()
            .map(|s| Sample {
                fm: None,
                // the uniform channel (c % 6 == 5) in every lane: no clipping, a settled
                // range after the first few hundred samples
                fb: [
                    s.fb[5],
                    -s.fb[5],
                    s.fb[5] * 0.5,
                    s.acc[5],
                    s.fb[5] + 1.0,
                    s.acc[5],
                ],
                acc: [s.acc[5]; 6],
                ..s
            })
            .collect();
        let mut one = QualityMonitor::new();
        for s in &samples {
            one.push(s);
        }
        let mut m = QualityMonitor::new();
        m.push_all(&samples[..10_000]);
        assert!(
            (0..3).all(|p| interior_pair(&m.fb, 2 * p, &samples[10_000..10_256], |x| &x.fb)),
            "the sums path is not taken"
        );
        m.push_all(&samples[10_000..]);
        let state = |q: &QualityMonitor| format!("{:?}", (&q.fb, &q.acc, q.rows));
        assert_eq!(state(&m), state(&one));
        #[cfg(target_arch = "x86_64")]
        {
            let (mut a, mut b) = (Lanes::<2>::load(&m.fb[1..3]), Lanes::<2>::load(&m.fb[1..3]));
            let lanes = |x: &Sample| [x.fb[0], x.fb[3]];
            a.sums(&samples, lanes);
            // SAFETY: SSE2 is part of x86_64.
            unsafe { b.sums_sse2(&samples, lanes) };
            let bits = |l: &Lanes<2>| [l.s1, l.s2, l.d1, l.d2, l.prev].map(|v| v.map(f64::to_bits));
            assert_eq!(bits(&a), bits(&b));
        }
    }

    #[test]
    fn averages_and_adaptive_nperseg() {
        assert_eq!(averages(10_001, 8192), 1);
        let p = adaptive_nperseg(10_001, 8192).unwrap();
        assert!(averages(10_001, p) >= TARGET_AVERAGES, "{p}");
        assert_eq!(adaptive_nperseg(262_144, 8192).unwrap(), 8192);
        // 64-sample segments (the floor) give 8 averages of 300 samples (enough) but only 5
        // of 200 (fewer than MIN_AVERAGES = 6).
        assert!(adaptive_nperseg(300, 8192).is_ok());
        assert!(adaptive_nperseg(200, 8192).is_err());
    }
}
