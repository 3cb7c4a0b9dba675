//! Eigenvalues of a general real square matrix.
//!
//! Balancing (Parlett-Reinsch, powers of two, so exact), orthogonal (Householder) reduction to
//! upper Hessenberg form, then the implicit double-shift (Francis) QR iteration without
//! accumulating the Schur vectors, with exceptional shifts after 10 and 20 stalled iterations
//! (the EISPACK `balanc`/`hqr` scheme). Unlike `nalgebra::Matrix::complex_eigenvalues`, which
//! iterates without limit, this returns [`EigError::NoConvergence`] after a bounded number of
//! iterations per eigenvalue.
#![allow(clippy::needless_range_loop)] // index loops mirror the published algorithms

use nalgebra::DMatrix;
use num_complex::Complex64;

/// Errors of the eigenvalue solver.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum EigError {
    /// The QR iteration did not converge.
    #[error(
        "eigenvalue QR iteration did not converge for eigenvalue {index} of a {n}x{n} matrix after {iterations} iterations"
    )]
    NoConvergence {
        /// Matrix size.
        n: usize,
        /// 1-based index of the eigenvalue being isolated.
        index: usize,
        /// Iterations spent on it.
        iterations: usize,
    },
    /// The matrix holds NaN or infinity.
    #[error("eigenvalue input has a non-finite entry at ({row}, {col})")]
    NonFinite {
        /// Row (0-based).
        row: usize,
        /// Column (0-based).
        col: usize,
    },
    /// The matrix is not square.
    #[error("eigenvalue input must be square, got {rows}x{cols}")]
    NotSquare {
        /// Rows.
        rows: usize,
        /// Columns.
        cols: usize,
    },
}

/// Maximum QR iterations spent isolating one eigenvalue (EISPACK uses 30).
const MAX_ITS: usize = 60;

/// Reusable buffers for [`EigenvalueWorkspace::compute`]: repeated eigenvalue problems of
/// the same size (the Hamiltonian test of the H-infinity norm) allocate only once.
#[derive(Debug, Clone)]
pub struct EigenvalueWorkspace {
    n: usize,
    /// Row-major copy, 1-based with a padding row/column (index 0 unused).
    h: Vec<f64>,
    wr: Vec<f64>,
    wi: Vec<f64>,
    v: Vec<f64>,
}

impl EigenvalueWorkspace {
    /// A workspace for n x n matrices.
    pub fn new(n: usize) -> Self {
        Self {
            n,
            h: vec![0.0; (n + 1) * (n + 1)],
            wr: vec![0.0; n + 1],
            wi: vec![0.0; n + 1],
            v: vec![0.0; n + 1],
        }
    }

    /// Eigenvalues of `a` (any order; complex pairs adjacent, positive imaginary part first),
    /// written into `out` (cleared first).
    ///
    /// # Errors
    /// [`EigError::NotSquare`], [`EigError::NonFinite`], [`EigError::NoConvergence`].
    pub fn compute(&mut self, a: &DMatrix<f64>, out: &mut Vec<Complex64>) -> Result<(), EigError> {
        if a.nrows() != a.ncols() {
            return Err(EigError::NotSquare {
                rows: a.nrows(),
                cols: a.ncols(),
            });
        }
        let n = a.nrows();
        if n != self.n {
            *self = Self::new(n);
        }
        out.clear();
        let w = n + 1;
        for i in 0..n {
            for j in 0..n {
                let x = a[(i, j)];
                if !x.is_finite() {
                    return Err(EigError::NonFinite { row: i, col: j });
                }
                self.h[(i + 1) * w + j + 1] = x;
            }
        }
        if n == 0 {
            return Ok(());
        }
        balance(&mut self.h, n);
        hessenberg(&mut self.h, n, &mut self.v, &mut self.wr);
        hqr(&mut self.h, n, &mut self.wr, &mut self.wi)?;
        for i in 1..=n {
            out.push(Complex64::new(self.wr[i], self.wi[i]));
        }
        Ok(())
    }
}

/// Eigenvalues of a general real square matrix (allocating convenience wrapper around
/// [`EigenvalueWorkspace`]).
///
/// # Errors
/// As [`EigenvalueWorkspace::compute`].
pub fn eigenvalues(a: &DMatrix<f64>) -> Result<Vec<Complex64>, EigError> {
    let mut ws = EigenvalueWorkspace::new(a.nrows());
    let mut out = Vec::with_capacity(a.nrows());
    ws.compute(a, &mut out)?;
    Ok(out)
}

/// Parlett-Reinsch balancing by powers of two (similarity transform, eigenvalues unchanged).
fn balance(a: &mut [f64], n: usize) {
    const RADIX: f64 = 2.0;
    let w = n + 1;
    let sqrdx = RADIX * RADIX;
    let mut done = false;
    let mut sweeps = 0;
    while !done && sweeps < 100 {
        sweeps += 1;
        done = true;
        for i in 1..=n {
            let mut r = 0.0;
            let mut c = 0.0;
            for j in 1..=n {
                if j != i {
                    c += a[j * w + i].abs();
                    r += a[i * w + j].abs();
                }
            }
            if c != 0.0 && r != 0.0 {
                let mut g = r / RADIX;
                let mut f = 1.0;
                let s = c + r;
                while c < g {
                    f *= RADIX;
                    c *= sqrdx;
                }
                g = r * RADIX;
                while c > g {
                    f /= RADIX;
                    c /= sqrdx;
                }
                if (c + r) / f < 0.95 * s {
                    done = false;
                    let g = 1.0 / f;
                    for j in 1..=n {
                        a[i * w + j] *= g;
                    }
                    for j in 1..=n {
                        a[j * w + i] *= f;
                    }
                }
            }
        }
    }
}

/// Householder reduction to upper Hessenberg form (entries below the subdiagonal set to 0).
fn hessenberg(a: &mut [f64], n: usize, v: &mut [f64], tmp: &mut [f64]) {
    let w = n + 1;
    for k in 1..n.saturating_sub(1) {
        // Reflector for column k, rows k+1..=n.
        let mut alpha = 0.0;
        for i in (k + 1)..=n {
            alpha += a[i * w + k] * a[i * w + k];
        }
        let norm = alpha.sqrt();
        if norm == 0.0 {
            continue;
        }
        let x0 = a[(k + 1) * w + k];
        let beta = if x0 >= 0.0 { -norm } else { norm };
        // v = x - beta e1, stored in v[k+1..=n]
        v[k + 1] = x0 - beta;
        for i in (k + 2)..=n {
            v[i] = a[i * w + k];
        }
        let mut vtv = 0.0;
        for i in (k + 1)..=n {
            vtv += v[i] * v[i];
        }
        if vtv == 0.0 {
            continue;
        }
        let tau = 2.0 / vtv;
        // A <- (I - tau v v^T) A  (rows k+1..n, columns k..n), row-wise: t = tau v^T A
        // accumulated over contiguous rows, then rank-one update row by row.
        let t = &mut tmp[k..=n];
        t.fill(0.0);
        for i in (k + 1)..=n {
            let vi = v[i];
            let row = &a[i * w + k..=i * w + n];
            for (tj, &aij) in t.iter_mut().zip(row) {
                *tj += vi * aij;
            }
        }
        for tj in t.iter_mut() {
            *tj *= tau;
        }
        for i in (k + 1)..=n {
            let vi = v[i];
            let row = &mut a[i * w + k..=i * w + n];
            for (aij, &tj) in row.iter_mut().zip(t.iter()) {
                *aij -= tj * vi;
            }
        }
        // A <- A (I - tau v v^T)  (all rows, columns k+1..n)
        let vk = &v[k + 1..=n];
        for i in 1..=n {
            let row = &mut a[i * w + k + 1..=i * w + n];
            let s = tau * row.iter().zip(vk).map(|(x, y)| x * y).sum::<f64>();
            for (aij, &vj) in row.iter_mut().zip(vk) {
                *aij -= s * vj;
            }
        }
        a[(k + 1) * w + k] = beta;
        for i in (k + 2)..=n {
            a[i * w + k] = 0.0;
        }
    }
}

fn sign(a: f64, b: f64) -> f64 {
    if b >= 0.0 { a.abs() } else { -a.abs() }
}

/// Francis double-shift QR on an upper Hessenberg matrix (EISPACK `hqr`), eigenvalues only.
/// `a` is row-major 1-based with a padding row/column (`(n + 1)^2` entries, index 0
/// unused); the eigenvalues go to `wr[1..=n]`, `wi[1..=n]`.
#[allow(clippy::many_single_char_names)]
pub(crate) fn hqr(a: &mut [f64], n: usize, wr: &mut [f64], wi: &mut [f64]) -> Result<(), EigError> {
    let w = n + 1;
    let ix = |i: usize, j: usize| i * w + j;
    let mut anorm = 0.0;
    for i in 1..=n {
        for j in i.saturating_sub(1).max(1)..=n {
            anorm += a[ix(i, j)].abs();
        }
    }
    let mut nn = n;
    let mut t = 0.0;
    let (mut p, mut q, mut r, mut s, mut x, mut y, mut z, mut ww);
    while nn >= 1 {
        let mut its = 0;
        let mut l;
        loop {
            l = nn;
            while l >= 2 {
                s = a[ix(l - 1, l - 1)].abs() + a[ix(l, l)].abs();
                if s == 0.0 {
                    s = anorm;
                }
                if a[ix(l, l - 1)].abs() + s == s {
                    a[ix(l, l - 1)] = 0.0;
                    break;
                }
                l -= 1;
            }
            x = a[ix(nn, nn)];
            if l == nn {
                wr[nn] = x + t;
                wi[nn] = 0.0;
                nn -= 1;
                break;
            }
            y = a[ix(nn - 1, nn - 1)];
            ww = a[ix(nn, nn - 1)] * a[ix(nn - 1, nn)];
            if l == nn - 1 {
                p = 0.5 * (y - x);
                q = p * p + ww;
                z = q.abs().sqrt();
                x += t;
                if q >= 0.0 {
                    z = p + sign(z, p);
                    wr[nn - 1] = x + z;
                    wr[nn] = x + z;
                    if z != 0.0 {
                        wr[nn] = x - ww / z;
                    }
                    wi[nn - 1] = 0.0;
                    wi[nn] = 0.0;
                } else {
                    wr[nn - 1] = x + p;
                    wr[nn] = x + p;
                    wi[nn - 1] = z;
                    wi[nn] = -z;
                }
                nn = nn.saturating_sub(2);
                break;
            }
            if its == MAX_ITS {
                return Err(EigError::NoConvergence {
                    n,
                    index: nn,
                    iterations: its,
                });
            }
            if its == 10 || its == 20 || its == 40 {
                // Exceptional shift.
                t += x;
                for i in 1..=nn {
                    a[ix(i, i)] -= x;
                }
                s = a[ix(nn, nn - 1)].abs() + a[ix(nn - 1, nn - 2)].abs();
                x = 0.75 * s;
                y = x;
                ww = -0.4375 * s * s;
            }
            its += 1;
            let mut m = nn - 2;
            loop {
                z = a[ix(m, m)];
                r = x - z;
                s = y - z;
                p = (r * s - ww) / a[ix(m + 1, m)] + a[ix(m, m + 1)];
                q = a[ix(m + 1, m + 1)] - z - r - s;
                r = a[ix(m + 2, m + 1)];
                s = p.abs() + q.abs() + r.abs();
                p /= s;
                q /= s;
                r /= s;
                if m == l {
                    break;
                }
                let u = a[ix(m, m - 1)].abs() * (q.abs() + r.abs());
                let v = p.abs() * (a[ix(m - 1, m - 1)].abs() + z.abs() + a[ix(m + 1, m + 1)].abs());
                if u + v == v {
                    break;
                }
                m -= 1;
            }
            for i in (m + 2)..=nn {
                a[ix(i, i - 2)] = 0.0;
                if i != m + 2 {
                    a[ix(i, i - 3)] = 0.0;
                }
            }
            let mut k = m;
            while k < nn {
                if k != m {
                    p = a[ix(k, k - 1)];
                    q = a[ix(k + 1, k - 1)];
                    r = 0.0;
                    if k != nn - 1 {
                        r = a[ix(k + 2, k - 1)];
                    }
                    x = p.abs() + q.abs() + r.abs();
                    if x != 0.0 {
                        p /= x;
                        q /= x;
                        r /= x;
                    }
                }
                s = sign((p * p + q * q + r * r).sqrt(), p);
                if s != 0.0 {
                    if k == m {
                        if l != m {
                            a[ix(k, k - 1)] = -a[ix(k, k - 1)];
                        }
                    } else {
                        a[ix(k, k - 1)] = -s * x;
                    }
                    p += s;
                    x = p / s;
                    y = q / s;
                    z = r / s;
                    q /= p;
                    r /= p;
                    // Rows k, k+1 (and k+2) of the active block: contiguous slices.
                    let (rk, rest) = a[k * w..].split_at_mut(w);
                    let (rk1, rest) = rest.split_at_mut(w);
                    let mmin = if nn < k + 3 { nn } else { k + 3 };
                    if k != nn - 1 {
                        let rk2 = &mut rest[..w];
                        for j in k..=nn {
                            let pj = rk[j] + q * rk1[j] + r * rk2[j];
                            rk2[j] -= pj * z;
                            rk1[j] -= pj * y;
                            rk[j] -= pj * x;
                        }
                        for i in l..=mmin {
                            let row = &mut a[i * w + k..i * w + k + 3];
                            let pi = x * row[0] + y * row[1] + z * row[2];
                            row[2] -= pi * r;
                            row[1] -= pi * q;
                            row[0] -= pi;
                        }
                    } else {
                        for j in k..=nn {
                            let pj = rk[j] + q * rk1[j];
                            rk1[j] -= pj * y;
                            rk[j] -= pj * x;
                        }
                        for i in l..=mmin {
                            let row = &mut a[i * w + k..i * w + k + 2];
                            let pi = x * row[0] + y * row[1];
                            row[1] -= pi * q;
                            row[0] -= pi;
                        }
                    }
                }
                k += 1;
            }
            if l >= nn.saturating_sub(1) {
                break;
            }
        }
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    fn sorted(mut v: Vec<Complex64>) -> Vec<Complex64> {
        v.sort_by(|a, b| a.re.total_cmp(&b.re).then(a.im.total_cmp(&b.im)));
        v
    }

    #[test]
    fn companion_matrix_roots() {
        // (s+1)(s+2)(s^2+2s+5): roots -1, -2, -1+-2j
        // s^4 + 5 s^3 + 13 s^2 + 19 s + 10
        let a = DMatrix::from_row_slice(
            4,
            4,
            &[
                -5.0, -13.0, -19.0, -10.0, 1.0, 0.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 0.0, 1.0,
                0.0,
            ],
        );
        let e = sorted(eigenvalues(&a).unwrap());
        let want = sorted(vec![
            Complex64::new(-1.0, 0.0),
            Complex64::new(-2.0, 0.0),
            Complex64::new(-1.0, 2.0),
            Complex64::new(-1.0, -2.0),
        ]);
        for (g, w) in e.iter().zip(&want) {
            assert!((g - w).norm() < 1e-12, "{g} vs {w}");
        }
    }

    #[test]
    fn matches_symmetric_eigen() {
        let n = 17;
        let a0 = DMatrix::from_fn(n, n, |i, j| ((i * 7 + j * 3) % 11) as f64);
        let a = &a0 + a0.transpose();
        let mut e: Vec<f64> = eigenvalues(&a).unwrap().iter().map(|z| z.re).collect();
        e.sort_by(f64::total_cmp);
        let mut s: Vec<f64> = a.symmetric_eigen().eigenvalues.iter().copied().collect();
        s.sort_by(f64::total_cmp);
        for (g, w) in e.iter().zip(&s) {
            assert!((g - w).abs() < 1e-10 * 100.0, "{g} vs {w}");
        }
    }
}
