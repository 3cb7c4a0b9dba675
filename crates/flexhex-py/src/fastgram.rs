//! The Gram sums of `flexhex.identify` read straight from the numpy buffers.
//!
//! `identify(acc, fb)` gets two N x n row-major (C-contiguous) arrays. Feeding them row by
//! row through the library's streaming [`Gram::push`](flexhex::identify::Gram::push) costs a
//! length and finiteness check and a copy per sample; here the joint Gram
//! `G = sum_k z_k z_k^T`, `z_k = [a_k; b_k]` (Chen 2001 eq. 3.1: `P = A^T A`, `Q = B^T B`,
//! `A^T B` are its blocks) is accumulated directly from the borrowed buffers, in blocks of
//! 256 rows whose partial sums stay in registers (n = 6: 3 rows x 12 columns per pass, with
//! AVX2 + FMA when the CPU has them), on every core, then handed to the library with
//! [`Gram::from_grams`](flexhex::identify::Gram::from_grams). Finiteness is checked once on
//! the result: a NaN or Inf input makes a diagonal entry non-finite, and only then are the
//! inputs scanned to name the first bad entry (as the library's error does).

use flexhex::identify::{Gram, GramMatrices, IdentifyError};
use nalgebra::DMatrix;

/// Rows per block: two 256 x 6 blocks of f64 (24 KiB) stay in the L1 cache over the passes.
const BLOCK: usize = 256;

/// Add the joint Gram (2n x 2n, row-major) of rows `a`, `b` (row-major, n columns) to `g`.
fn accumulate_generic(g: &mut [f64], a: &[f64], b: &[f64], n: usize) {
    let m = 2 * n;
    let mut z = vec![0.0; m];
    for (ra, rb) in a.chunks_exact(n).zip(b.chunks_exact(n)) {
        z[..n].copy_from_slice(ra);
        z[n..].copy_from_slice(rb);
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
fn kernel6<const FMA: bool>(g: &mut [[f64; 12]; 12], a: &[f64], b: &[f64]) {
    let mut buf = [[0.0f64; 12]; BLOCK];
    for (ca, cb) in a.chunks(6 * BLOCK).zip(b.chunks(6 * BLOCK)) {
        let k = ca.len() / 6;
        for ((z, ra), rb) in buf
            .iter_mut()
            .zip(ca.chunks_exact(6))
            .zip(cb.chunks_exact(6))
        {
            z[..6].copy_from_slice(ra);
            z[6..].copy_from_slice(rb);
        }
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
fn kernel6_avx2_fma(g: &mut [[f64; 12]; 12], a: &[f64], b: &[f64]) {
    kernel6::<true>(g, a, b);
}

/// The joint Gram (2n x 2n, row-major) of row-major rows `a`, `b` of `n` columns.
fn joint(a: &[f64], b: &[f64], n: usize) -> Vec<f64> {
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

/// The first NaN/Inf of `a` then `b` (row-major, n columns), as the library names it.
fn first_non_finite(a: &[f64], b: &[f64], n: usize) -> Option<IdentifyError> {
    for (matrix, x) in [("A", a), ("B", b)] {
        if let Some((k, &value)) = x.iter().enumerate().find(|(_, v)| !v.is_finite()) {
            return Some(IdentifyError::NonFinite {
                matrix,
                sample: (k / n) as u64,
                column: k % n,
                value,
            });
        }
    }
    None
}

/// The Gram of `A X ~ B` from row-major `a`, `b` (N x n each, same length, a multiple of
/// n), accumulated on up to `threads` threads in chunks of at least 16,384 rows.
///
/// # Errors
/// [`IdentifyError::NonFinite`] naming the first NaN/Inf input (or, for finite inputs whose
/// sums overflow, the Gram entry), [`IdentifyError::ZeroSize`] for n = 0.
pub fn gram_rows(a: &[f64], b: &[f64], n: usize, threads: usize) -> Result<Gram, IdentifyError> {
    if n == 0 {
        return Err(IdentifyError::ZeroSize { n });
    }
    let rows = a.len() / n;
    let m = 2 * n;
    let chunk_rows = rows.div_ceil(threads.max(1)).max(16_384);
    let mut g = vec![0.0; m * m];
    if rows <= chunk_rows {
        g = joint(a, b, n);
    } else {
        let parts: Vec<Vec<f64>> = std::thread::scope(|s| {
            let handles: Vec<_> = a
                .chunks(chunk_rows * n)
                .zip(b.chunks(chunk_rows * n))
                .map(|(ca, cb)| s.spawn(move || joint(ca, cb, n)))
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
    if (0..m).any(|i| !g[i * m + i].is_finite()) {
        if let Some(e) = first_non_finite(a, b, n) {
            return Err(e);
        }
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
