//! The Gram accumulator: `A^T A`, `B^T B`, `A^T B` of the problem `A X ~ B`, fed one sample
//! (row pair) at a time in constant memory.

use super::IdentifyError;
use nalgebra::DMatrix;

/// Samples buffered before they are folded into the Gram sums. The buffer is allocated at the
/// first sample (an accumulator that only merges others, e.g. a segment total, never needs
/// it); folding a full block keeps the accumulators in registers (for n = 6 with
/// AVX2/FMA when the CPU has them), several times faster than a rank-one update per sample.
const BLOCK: usize = 256;

/// Running Gram matrices of the data of `A X ~ B` (rows = samples; Chen 2001 eq. (3.1)).
///
/// With `z_k = [a_k; b_k]` the k-th sample (a row of `A` and the matching row of `B`, each of
/// length n), the accumulator holds the joint Gram `G = sum_k z_k z_k^T` (2n x 2n), whose
/// blocks are `P = A^T A`, `Q = B^T B` and `A^T B`. These and the sample count are all that
/// the estimators of this module need; even the residual `||A X - B||_F` follows from them:
/// `||A X - B||_F^2 = tr(X^T P X) - 2 tr(X^T A^T B) + tr(Q)`.
///
/// Feeding a sample ([`Gram::push`]) allocates only the first time, so a recording of any length is
/// identified in constant memory (O(n^2) plus a fixed buffer of 256 samples).
///
/// ```
/// use flexhex::identify::Gram;
/// let mut g = Gram::new(2).unwrap();
/// g.push(&[1.0, 0.0], &[3.0, 1.0]).unwrap();
/// g.push(&[0.0, 1.0], &[1.0, 1.0]).unwrap();
/// assert_eq!(g.samples(), 2);
/// assert_eq!(g.ata()[(0, 0)], 1.0);
/// assert_eq!(g.atb()[(0, 0)], 3.0);
/// ```
#[derive(Debug, Clone)]
pub struct Gram {
    n: usize,
    samples: u64,
    /// The joint Gram, row-major, (2n) x (2n), both triangles.
    g: Vec<f64>,
    /// Pending samples, sample-major: channel c of pending sample k at `buf[k * 2n + c]`.
    buf: Vec<f64>,
    pending: usize,
}

/// The three Gram matrices of `A X ~ B` (each n x n).
#[derive(Debug, Clone, PartialEq)]
pub struct GramMatrices {
    /// `P = A^T A` (symmetric positive semidefinite).
    pub ata: DMatrix<f64>,
    /// `Q = B^T B` (symmetric positive semidefinite).
    pub btb: DMatrix<f64>,
    /// `A^T B`.
    pub atb: DMatrix<f64>,
}

impl Gram {
    /// An empty accumulator for n x n unknowns `X` (samples of length n on each side).
    ///
    /// # Errors
    /// [`IdentifyError::ZeroSize`] if `n == 0`.
    pub fn new(n: usize) -> Result<Self, IdentifyError> {
        if n == 0 {
            return Err(IdentifyError::ZeroSize { n });
        }
        let m = 2 * n;
        Ok(Gram {
            n,
            samples: 0,
            g: vec![0.0; m * m],
            buf: Vec::new(),
            pending: 0,
        })
    }

    /// Allocate the pending-sample buffer if this accumulator has none yet (see [`BLOCK`]).
    #[inline]
    fn ensure_buf(&mut self) {
        if self.buf.is_empty() {
            self.buf = vec![0.0; 2 * self.n * BLOCK];
        }
    }

    /// Give this accumulator's buffer to `other` when it holds no pending sample (so a
    /// finished accumulator that is only kept for its sums does not keep one).
    pub(crate) fn hand_buffer_to(&mut self, other: &mut Gram) {
        if self.pending == 0 && other.buf.is_empty() && other.n == self.n {
            other.buf = std::mem::take(&mut self.buf);
        }
    }

    /// The Grams of whole data matrices `A`, `B` (m x n each, rows = samples).
    ///
    /// # Errors
    /// [`IdentifyError::ShapeMismatch`] if the shapes differ, [`IdentifyError::ZeroSize`] if
    /// n = 0, [`IdentifyError::NonFinite`] naming the first NaN/Inf entry.
    pub fn from_matrices(a: &DMatrix<f64>, b: &DMatrix<f64>) -> Result<Self, IdentifyError> {
        let n = a.ncols();
        if b.ncols() != n {
            return Err(IdentifyError::ShapeMismatch {
                what: "B",
                got: b.ncols(),
                expected: n,
            });
        }
        if b.nrows() != a.nrows() {
            return Err(IdentifyError::ShapeMismatch {
                what: "B (rows)",
                got: b.nrows(),
                expected: a.nrows(),
            });
        }
        let mut gram = Gram::new(n)?;
        gram.ensure_buf();
        // nalgebra is column-major: copy blocks of rows into the sample-major buffer,
        // checking finiteness on the way (the exact entry is located only on failure).
        let rows = a.nrows();
        let m = 2 * n;
        let (sa, sb) = (a.as_slice(), b.as_slice());
        let mut r0 = 0;
        while r0 < rows {
            let k = (rows - r0).min(BLOCK);
            let mut finite = true;
            for j in 0..n {
                let ca = &sa[j * rows + r0..j * rows + r0 + k];
                let cb = &sb[j * rows + r0..j * rows + r0 + k];
                for (dst, (&va, &vb)) in gram.buf.chunks_exact_mut(m).zip(ca.iter().zip(cb)) {
                    finite &= va.is_finite() & vb.is_finite();
                    if let [x, .., y] = &mut dst[j..=n + j] {
                        *x = va;
                        *y = vb;
                    }
                }
            }
            if !finite {
                return Err(first_non_finite(a, b));
            }
            accumulate(&mut gram.g, m, &gram.buf[..k * m]);
            r0 += k;
        }
        gram.samples = rows as u64;
        Ok(gram)
    }

    /// An accumulator from Gram matrices computed elsewhere (`P = A^T A`, `Q = B^T B`,
    /// `A^T B`, all n x n) and the sample count they summarize.
    ///
    /// # Errors
    /// [`IdentifyError::ShapeMismatch`] if a matrix is not n x n, [`IdentifyError::NonFinite`]
    /// (with `sample` 0 and `column` the flat column-major index) for NaN/Inf entries.
    pub fn from_grams(samples: u64, m: &GramMatrices) -> Result<Self, IdentifyError> {
        let n = m.ata.nrows();
        let mut gram = Gram::new(n)?;
        for (what, x) in [("A^T A", &m.ata), ("B^T B", &m.btb), ("A^T B", &m.atb)] {
            if x.nrows() != n || x.ncols() != n {
                return Err(IdentifyError::ShapeMismatch {
                    what: "Gram",
                    got: x.ncols().max(x.nrows()),
                    expected: n,
                });
            }
            if let Some((k, v)) = x.iter().enumerate().find(|(_, v)| !v.is_finite()) {
                let _ = what;
                return Err(IdentifyError::NonFinite {
                    matrix: what,
                    sample: 0,
                    column: k,
                    value: *v,
                });
            }
        }
        let s = 2 * n;
        for i in 0..n {
            for j in 0..n {
                gram.g[i * s + j] = 0.5 * (m.ata[(i, j)] + m.ata[(j, i)]);
                gram.g[(n + i) * s + n + j] = 0.5 * (m.btb[(i, j)] + m.btb[(j, i)]);
                gram.g[i * s + n + j] = m.atb[(i, j)];
                gram.g[(n + j) * s + i] = m.atb[(i, j)];
            }
        }
        gram.samples = samples;
        Ok(gram)
    }

    /// Add one measured sample of the joint-space identification (Chen & McInroy eq. 15,
    /// `f_b = Mp p_u''`): `A` row = the strut-axis accelerations, `B` row = the base forces.
    /// For a Gram of `n = 6`; allocates only as [`Gram::push`] does.
    ///
    /// # Errors
    /// As [`Gram::push`].
    #[inline]
    pub fn push_sample(&mut self, s: &crate::data::Sample) -> Result<(), IdentifyError> {
        self.push(&s.acc, &s.fb)
    }

    /// Add consecutive samples (`n = 6`): the same sums, bit for bit, as
    /// [`Gram::push_sample`] of each in order (the samples are copied into the same pending
    /// buffer and folded at the same sample counts), with one finiteness check over all of
    /// them instead of one call per sample. Does not allocate.
    ///
    /// # Errors
    /// As [`Gram::push`]: for a NaN/Inf the samples before it are added, then the error
    /// names it.
    pub fn push_samples(&mut self, samples: &[crate::data::Sample]) -> Result<(), IdentifyError> {
        let finite = samples.iter().fold(true, |ok, s| {
            ok & s
                .acc
                .iter()
                .chain(&s.fb)
                .fold(true, |o, v| o & v.is_finite())
        });
        if self.n != 6 || !finite {
            return samples.iter().try_for_each(|s| self.push_sample(s));
        }
        const M: usize = 12;
        self.ensure_buf();
        for s in samples {
            let base = self.pending * M;
            if let Some(slot) = self.buf.get_mut(base..base + M) {
                let (a, b) = slot.split_at_mut(6);
                a.copy_from_slice(&s.acc);
                b.copy_from_slice(&s.fb);
            }
            self.pending += 1;
            self.samples += 1;
            if self.pending == BLOCK {
                self.flush();
            }
        }
        Ok(())
    }

    /// [`Gram::push_samples`] of finite samples into `self` and `twin` at once, for two
    /// accumulators (`n = 6`) holding the same pending samples (checked bit for bit; else
    /// each is fed on its own): each full block of [`BLOCK`] samples is folded once, its
    /// partial sums (the kernel's, added to `-0.0`, which leaves every value and sign as it
    /// is) added to both, so each ends bit for bit as after its own `push_samples`.
    pub(crate) fn push_samples_twin(
        &mut self,
        twin: &mut Gram,
        samples: &[crate::data::Sample],
    ) -> Result<(), IdentifyError> {
        const M: usize = 12;
        let same = self.n == 6
            && twin.n == 6
            && self.pending == twin.pending
            && self
                .buf
                .iter()
                .zip(&twin.buf)
                .take(self.pending * M)
                .all(|(a, b)| a.to_bits() == b.to_bits());
        if !same {
            self.push_samples(samples)?;
            return twin.push_samples(samples);
        }
        self.ensure_buf();
        twin.ensure_buf();
        for s in samples {
            let base = self.pending * M;
            if let Some(slot) = self.buf.get_mut(base..base + M) {
                let (a, b) = slot.split_at_mut(6);
                a.copy_from_slice(&s.acc);
                b.copy_from_slice(&s.fb);
            }
            self.pending += 1;
            self.samples += 1;
            if self.pending == BLOCK {
                let mut part = [-0.0f64; M * M];
                accumulate(&mut part, M, &self.buf[..BLOCK * M]);
                for ((x, y), p) in self.g.iter_mut().zip(twin.g.iter_mut()).zip(&part) {
                    *x += p;
                    *y += p;
                }
                self.pending = 0;
            }
        }
        let k = self.pending * M;
        if let (Some(dst), Some(src)) = (twin.buf.get_mut(..k), self.buf.get(..k)) {
            dst.copy_from_slice(src);
        }
        twin.pending = self.pending;
        twin.samples += samples.len() as u64;
        Ok(())
    }

    /// The Gram (`n = 6`) of a whole record, sample by sample as [`Gram::push_sample`].
    ///
    /// # Errors
    /// As [`Gram::push`].
    pub fn from_record(rec: &crate::data::Record) -> Result<Self, IdentifyError> {
        let mut g = Gram::new(6)?;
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

    /// Add one sample: row `a` of `A` and row `b` of `B` (length n each). Does not allocate.
    ///
    /// # Errors
    /// [`IdentifyError::ShapeMismatch`] for a wrong length, [`IdentifyError::NonFinite`]
    /// (with this sample's 0-based index) for NaN/Inf; the accumulator is then unchanged.
    #[inline]
    pub fn push(&mut self, a: &[f64], b: &[f64]) -> Result<(), IdentifyError> {
        let n = self.n;
        if a.len() != n {
            return Err(IdentifyError::ShapeMismatch {
                what: "A row",
                got: a.len(),
                expected: n,
            });
        }
        if b.len() != n {
            return Err(IdentifyError::ShapeMismatch {
                what: "B row",
                got: b.len(),
                expected: n,
            });
        }
        for (matrix, row) in [("A", a), ("B", b)] {
            if let Some((column, &value)) = row.iter().enumerate().find(|(_, v)| !v.is_finite()) {
                return Err(IdentifyError::NonFinite {
                    matrix,
                    sample: self.samples,
                    column,
                    value,
                });
            }
        }
        let m = 2 * n;
        let base = self.pending * m;
        self.ensure_buf();
        if let Some(slot) = self.buf.get_mut(base..base + n) {
            slot.copy_from_slice(a);
        }
        if let Some(slot) = self.buf.get_mut(base + n..base + m) {
            slot.copy_from_slice(b);
        }
        self.pending += 1;
        self.samples += 1;
        if self.pending == BLOCK {
            self.flush();
        }
        Ok(())
    }

    /// Add the sums of another accumulator of the same n (for parallel accumulation).
    ///
    /// # Errors
    /// [`IdentifyError::ShapeMismatch`] if the sizes differ.
    pub fn merge(&mut self, other: &Gram) -> Result<(), IdentifyError> {
        if other.n != self.n {
            return Err(IdentifyError::ShapeMismatch {
                what: "Gram",
                got: other.n,
                expected: self.n,
            });
        }
        for (x, y) in self.g.iter_mut().zip(&other.g) {
            *x += y;
        }
        let m = 2 * self.n;
        accumulate(&mut self.g, m, &other.buf[..other.pending * m]);
        self.samples += other.samples;
        Ok(())
    }

    /// Fold the pending samples into the sums.
    fn flush(&mut self) {
        let m = 2 * self.n;
        accumulate(&mut self.g, m, &self.buf[..self.pending * m]);
        self.pending = 0;
    }

    /// The size n of the unknown `X` (n x n).
    pub fn n(&self) -> usize {
        self.n
    }

    /// The number of samples (rows of `A` and `B`) accumulated.
    pub fn samples(&self) -> u64 {
        self.samples
    }

    /// The three Gram matrices `A^T A`, `B^T B`, `A^T B` (n x n each), including pending
    /// samples.
    pub fn matrices(&self) -> GramMatrices {
        let n = self.n;
        let s = 2 * n;
        let mut g = self.g.clone();
        accumulate(&mut g, s, &self.buf[..self.pending * s]);
        let at = |i: usize, j: usize| g[i * s + j];
        GramMatrices {
            ata: DMatrix::from_fn(n, n, at),
            btb: DMatrix::from_fn(n, n, |i, j| at(n + i, n + j)),
            atb: DMatrix::from_fn(n, n, |i, j| at(i, n + j)),
        }
    }

    /// `P = A^T A` (n x n).
    pub fn ata(&self) -> DMatrix<f64> {
        self.matrices().ata
    }

    /// `Q = B^T B` (n x n).
    pub fn btb(&self) -> DMatrix<f64> {
        self.matrices().btb
    }

    /// `A^T B` (n x n).
    pub fn atb(&self) -> DMatrix<f64> {
        self.matrices().atb
    }
}

/// The first (row-major order) NaN/Inf entry of `A`, then of `B`.
fn first_non_finite(a: &DMatrix<f64>, b: &DMatrix<f64>) -> IdentifyError {
    for (matrix, mat) in [("A", a), ("B", b)] {
        for i in 0..mat.nrows() {
            for j in 0..mat.ncols() {
                let value = mat[(i, j)];
                if !value.is_finite() {
                    return IdentifyError::NonFinite {
                        matrix,
                        sample: i as u64,
                        column: j,
                        value,
                    };
                }
            }
        }
    }
    IdentifyError::NonFinite {
        matrix: "A",
        sample: 0,
        column: 0,
        value: f64::NAN,
    }
}

/// `g += sum_k z_k z_k^T` for the samples `z_k` (rows of length `m`) of the sample-major
/// `block`; `g` is the full row-major `m x m` Gram.
fn accumulate(g: &mut [f64], m: usize, block: &[f64]) {
    if block.is_empty() {
        return;
    }
    if m == 12 {
        #[cfg(target_arch = "x86_64")]
        if std::arch::is_x86_feature_detected!("avx2") && std::arch::is_x86_feature_detected!("fma")
        {
            // SAFETY: the CPU supports AVX2 and FMA (checked just above), the only
            // precondition of calling a `#[target_feature(enable = "avx2,fma")]` function.
            unsafe { accumulate12_avx2_fma(g, block) };
            return;
        }
        fixed_kernel::<12, 2, false>(g, block);
        return;
    }
    for z in block.chunks_exact(m) {
        for (i, &zi) in z.iter().enumerate() {
            if let Some(row) = g.get_mut(i * m..(i + 1) * m) {
                for (gj, &zj) in row.iter_mut().zip(z) {
                    *gj += zi * zj;
                }
            }
        }
    }
}

/// The n = 6 kernel compiled for AVX2 + FMA (3 rows of accumulators = 9 ymm registers, leaving room for the sample and broadcasts).
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2,fma")]
fn accumulate12_avx2_fma(g: &mut [f64], block: &[f64]) {
    fixed_kernel::<12, 3, true>(g, block);
}

/// Fixed-size kernel: rows `i0..i0+R` of the Gram accumulate in local arrays (registers)
/// over the whole block, then are added to `g`. `R` must divide `M`.
#[inline(always)]
fn fixed_kernel<const M: usize, const R: usize, const FMA: bool>(g: &mut [f64], block: &[f64]) {
    let mut i0 = 0;
    while i0 + R <= M {
        let mut acc = [[0.0f64; M]; R];
        for z in block.chunks_exact(M) {
            let Ok(z) = <&[f64; M]>::try_from(z) else {
                continue;
            };
            for (r, row) in acc.iter_mut().enumerate() {
                let zi = z[i0 + r];
                for (a, &zj) in row.iter_mut().zip(z) {
                    *a = if FMA {
                        zi.mul_add(zj, *a)
                    } else {
                        *a + zi * zj
                    };
                }
            }
        }
        for (r, row) in acc.iter().enumerate() {
            if let Some(grow) = g.get_mut((i0 + r) * M..(i0 + r + 1) * M) {
                for (x, y) in grow.iter_mut().zip(row) {
                    *x += y;
                }
            }
        }
        i0 += R;
    }
}
