//! The Gram sums of `flexhex.identify` read straight from the numpy buffers.
//!
//! `identify(acc, fb)` gets two N x n arrays, each row-major (C-contiguous) or column-major
//! (Fortran-contiguous, e.g. `np.asfortranarray` or a slice of a MATLAB/pandas block): a
//! [`Layout`] names which, and both are read in place, without a copy. Feeding them row by
//! row through the library's streaming [`Gram::push`](flexhex::identify::Gram::push) costs a
//! length and finiteness check and a copy per sample; here the joint Gram
//! `G = sum_k z_k z_k^T`, `z_k = [a_k; b_k]` (Chen 2001 eq. 3.1: `P = A^T A`, `Q = B^T B`,
//! `A^T B` are its blocks) is accumulated directly from the borrowed buffers, in blocks of
//! 256 rows whose partial sums stay in registers (n = 6: 3 rows x 12 columns per pass, with
//! AVX2 + FMA when the CPU has them), on every core, then handed to the library with
//! [`Gram::from_grams`](flexhex::identify::Gram::from_grams). Each block is first gathered
//! into a cache-resident row buffer (from rows, or from the n column streams), so both
//! layouts run the same arithmetic in the same order and give bit-identical sums.
//! Finiteness is checked once on the result: a NaN or Inf input makes a diagonal entry
//! non-finite, and only then are the inputs scanned to name the first bad entry (as the
//! library's error does).

use flexhex::identify::{Gram, GramMatrices, IdentifyError};
use nalgebra::DMatrix;

/// Rows per block: two 256 x 6 blocks of f64 (24 KiB) stay in the L1 cache over the passes.
const BLOCK: usize = 256;

/// Where the N x n values of one array are: a borrowed numpy buffer in either order.
#[derive(Clone, Copy, Debug)]
pub enum Layout<'a> {
    /// Row-major (C order): row k is `data[k n .. (k + 1) n]`.
    Rows(&'a [f64]),
    /// Column-major (Fortran order) rows `start .. start + len` of columns of `ld` values:
    /// entry (k, j) is `data[j ld + start + k]`.
    Cols {
        /// The whole buffer, n columns of `ld` values.
        data: &'a [f64],
        /// Values per column (the array's N).
        ld: usize,
        /// First row of this view.
        start: usize,
        /// Rows of this view.
        len: usize,
    },
}

impl<'a> Layout<'a> {
    /// A column-major N x n buffer (`data.len() = N n`).
    pub fn cols(data: &'a [f64], n: usize) -> Self {
        let ld = data.len() / n.max(1);
        Layout::Cols {
            data,
            ld,
            start: 0,
            len: ld,
        }
    }

    /// Rows of the view (n columns).
    pub fn rows(&self, n: usize) -> usize {
        match self {
            Layout::Rows(d) => d.len() / n.max(1),
            Layout::Cols { len, .. } => *len,
        }
    }

    /// Entry (row k, column j) of the view.
    pub fn get(&self, n: usize, k: usize, j: usize) -> f64 {
        match self {
            Layout::Rows(d) => d[k * n + j],
            Layout::Cols {
                data, ld, start, ..
            } => data[j * ld + start + k],
        }
    }

    /// Rows `r0 .. r0 + k` of the view.
    fn sub(&self, n: usize, r0: usize, k: usize) -> Self {
        match *self {
            Layout::Rows(d) => Layout::Rows(&d[r0 * n..(r0 + k) * n]),
            Layout::Cols {
                data, ld, start, ..
            } => Layout::Cols {
                data,
                ld,
                start: start + r0,
                len: k,
            },
        }
    }

    /// Copy rows `r0 .. r0 + buf.len()` (n = 6) into `buf[.][off .. off + 6]`.
    #[inline(always)]
    fn fill6(&self, r0: usize, buf: &mut [[f64; 12]], off: usize) {
        match *self {
            Layout::Rows(d) => {
                for (z, r) in buf.iter_mut().zip(d[r0 * 6..].chunks_exact(6)) {
                    z[off..off + 6].copy_from_slice(r);
                }
            }
            Layout::Cols {
                data, ld, start, ..
            } => {
                // Row by row from the six column streams (contiguous stores; a column at a
                // time, strided stores, measured 1.5 x the C-order time, this 1.06 x).
                let k = buf.len();
                let c = |j: usize| &data[j * ld + start + r0..j * ld + start + r0 + k];
                let (c0, c1, c2, c3, c4, c5) = (c(0), c(1), c(2), c(3), c(4), c(5));
                for (r, z) in buf.iter_mut().enumerate() {
                    let z = &mut z[off..off + 6];
                    z[0] = c0[r];
                    z[1] = c1[r];
                    z[2] = c2[r];
                    z[3] = c3[r];
                    z[4] = c4[r];
                    z[5] = c5[r];
                }
            }
        }
    }
}

/// Add the joint Gram (2n x 2n, row-major) of the rows of `a`, `b` (n columns) to `g`.
fn accumulate_generic(g: &mut [f64], a: Layout<'_>, b: Layout<'_>, n: usize) {
    let m = 2 * n;
    let mut z = vec![0.0; m];
    for k in 0..a.rows(n).min(b.rows(n)) {
        for j in 0..n {
            z[j] = a.get(n, k, j);
            z[n + j] = b.get(n, k, j);
        }
        for (i, &zi) in z.iter().enumerate() {
            for (gj, &zj) in g[i * m..(i + 1) * m].iter_mut().zip(&z) {
                *gj += zi * zj;
            }
        }
    }
}

/// The n = 6 kernel: each block of 256 rows is interleaved once into a cache-resident
/// buffer of `z_k = [a_k; b_k]` (12 values per row), then four passes of three Gram rows
/// (3 x 12 accumulators, in registers) run over the buffer.
#[inline(always)]
fn kernel6<const FMA: bool>(g: &mut [[f64; 12]; 12], a: Layout<'_>, b: Layout<'_>) {
    let mut buf = [[0.0f64; 12]; BLOCK];
    let rows = a.rows(6).min(b.rows(6));
    for r0 in (0..rows).step_by(BLOCK) {
        let k = BLOCK.min(rows - r0);
        a.fill6(r0, &mut buf[..k], 0);
        b.fill6(r0, &mut buf[..k], 6);
        let block = &buf[..k];
        for i0 in [0usize, 3, 6, 9] {
            let mut acc = [[0.0f64; 12]; 3];
            for z in block {
                for (r, row) in acc.iter_mut().enumerate() {
                    let zi = z[i0 + r];
                    for (x, &zj) in row.iter_mut().zip(z) {
                        *x = if FMA {
                            zi.mul_add(zj, *x)
                        } else {
                            *x + zi * zj
                        };
                    }
                }
            }
            for (r, row) in acc.iter().enumerate() {
                for (x, y) in g[i0 + r].iter_mut().zip(row) {
                    *x += y;
                }
            }
        }
    }
}

#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2,fma")]
fn kernel6_avx2_fma(g: &mut [[f64; 12]; 12], a: Layout<'_>, b: Layout<'_>) {
    kernel6::<true>(g, a, b);
}

/// The joint Gram (2n x 2n, row-major) of the rows of `a`, `b` (`n` columns).
fn joint(a: Layout<'_>, b: Layout<'_>, n: usize) -> Vec<f64> {
    let m = 2 * n;
    if n != 6 {
        let mut g = vec![0.0; m * m];
        accumulate_generic(&mut g, a, b, n);
        return g;
    }
    let mut g = [[0.0f64; 12]; 12];
    #[cfg(target_arch = "x86_64")]
    {
        if std::arch::is_x86_feature_detected!("avx2") && std::arch::is_x86_feature_detected!("fma")
        {
            // SAFETY: the CPU supports AVX2 and FMA (checked just above), the only
            // precondition of calling a `#[target_feature(enable = "avx2,fma")]` function.
            unsafe { kernel6_avx2_fma(&mut g, a, b) };
            return g.iter().flatten().copied().collect();
        }
    }
    kernel6::<false>(&mut g, a, b);
    g.iter().flatten().copied().collect()
}

/// The first NaN/Inf of `a` then `b` (n columns, in row order), as the library names it.
fn first_non_finite(a: Layout<'_>, b: Layout<'_>, n: usize) -> Option<IdentifyError> {
    for (matrix, x) in [("A", a), ("B", b)] {
        for k in 0..x.rows(n) {
            if let Some((column, value)) = (0..n)
                .map(|j| (j, x.get(n, k, j)))
                .find(|(_, v)| !v.is_finite())
            {
                return Some(IdentifyError::NonFinite {
                    matrix,
                    sample: k as u64,
                    column,
                    value,
                });
            }
        }
    }
    None
}

/// The Gram of `A X ~ B` from `a`, `b` (N x n each, either layout, the same N),
/// accumulated on up to `threads` threads in chunks of at least 16,384 rows.
///
/// # Errors
/// [`IdentifyError::NonFinite`] naming the first NaN/Inf input (or, for finite inputs whose
/// sums overflow, the Gram entry), [`IdentifyError::ZeroSize`] for n = 0.
pub fn gram(a: Layout<'_>, b: Layout<'_>, n: usize, threads: usize) -> Result<Gram, IdentifyError> {
    if n == 0 {
        return Err(IdentifyError::ZeroSize { n });
    }
    let rows = a.rows(n).min(b.rows(n));
    let m = 2 * n;
    let chunk_rows = rows.div_ceil(threads.max(1)).max(16_384);
    let mut g = vec![0.0; m * m];
    if rows <= chunk_rows {
        g = joint(a, b, n);
    } else {
        let parts: Vec<Vec<f64>> = std::thread::scope(|s| {
            let handles: Vec<_> = (0..rows)
                .step_by(chunk_rows)
                .map(|r0| {
                    let k = chunk_rows.min(rows - r0);
                    let (ca, cb) = (a.sub(n, r0, k), b.sub(n, r0, k));
                    s.spawn(move || joint(ca, cb, n))
                })
                .collect();
            // A worker only does arithmetic on slices; should it panic anyway, its part
            // is NaN and the finiteness check below reports it.
            handles
                .into_iter()
                .map(|h| h.join().unwrap_or_else(|_| vec![f64::NAN; m * m]))
                .collect()
        });
        for p in parts {
            for (x, y) in g.iter_mut().zip(&p) {
                *x += y;
            }
        }
    }
    if (0..m).any(|i| !g[i * m + i].is_finite())
        && let Some(e) = first_non_finite(a, b, n)
    {
        return Err(e);
    }
    let block = |r0: usize, c0: usize| DMatrix::from_fn(n, n, |i, j| g[(r0 + i) * m + c0 + j]);
    Gram::from_grams(
        rows as u64,
        &GramMatrices {
            ata: block(0, 0),
            btb: block(n, n),
            atb: block(0, n),
        },
    )
}
