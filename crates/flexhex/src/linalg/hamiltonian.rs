//! Eigenvalues of a real Hamiltonian matrix `M = [[A, G], [Q, -A^T]]` (`G`, `Q` symmetric,
//! all blocks n x n) by Van Loan's square-reduced method: C. F. Van Loan, "A symplectic
//! method for approximating all the eigenvalues of a Hamiltonian matrix", *Linear Algebra
//! Appl.* 61 (1984) 233-251.
//!
//! `N = M^2 = [[A^2 + G Q, A G - G A^T], [Q A - A^T Q, (A^2 + G Q)^T]]` is skew-Hamiltonian.
//! A symplectic orthogonal similarity (per column `k`: a Householder reflector `diag(P, P)`
//! on the lower-left block, a symplectic Givens rotation in the plane `(k+1, n+k+1)`, and a
//! Householder `diag(P, P)` on the upper-left block; Van Loan 1984, Sec. 3, the "PVL"
//! reduction) brings it to `[[H, R], [0, H^T]]` with `H` upper Hessenberg. The
//! eigenvalues of `M` are then `+-sqrt(mu)` for the eigenvalues `mu` of the n x n matrix
//! `H` (Francis QR, [`super::eig`]): the QR iteration runs on an n x n instead of a 2n x 2n
//! matrix, and the spectrum comes out exactly symmetric about the imaginary axis (a real
//! negative `mu` gives an eigenvalue exactly on it).
//!
//! **Accuracy.** The eigenvalues `mu` of `N` carry an absolute error of order
//! `eps ||N||`, so an eigenvalue `lambda` of `M` has a relative error of order
//! `eps ||M||^2 / |lambda|^2` (Van Loan 1984, Sec. 4): fine for eigenvalues that are not
//! small compared with `||M||`, poor for the others. [`HamiltonianWorkspace::compute`]
//! therefore reports whether every eigenvalue passed the a-priori test
//! `eps ||N||_F / |mu| <= 1e-6` (after the exact symplectic scaling
//! `diag(d I, I / d)` that equalises the norms of `G` and `Q`); when one does not, the caller is expected to use the
//! unstructured 2n x 2n solver instead. The limit leaves room for a nearly double
//! eigenvalue (two imaginary-axis crossings about to coalesce near a peak of the H-infinity
//! iteration), whose error is of the order of the square root of that bound, `1e-3`
//! relative: inside the `1e-2` relative distance from the axis within which the H-infinity
//! iteration of `crate::lti` still treats an eigenvalue as a candidate crossing.
#![allow(clippy::needless_range_loop)] // index loops mirror the published algorithm

use super::eig::{EigError, hqr};
use nalgebra::DMatrix;
use num_complex::Complex64;

/// Largest accepted a-priori relative error `eps ||N||_F / |mu|` of an eigenvalue of
/// `N = M^2` (see the module doc).
const REL_ERR_LIMIT: f64 = 1e-6;

/// Reusable buffers for [`HamiltonianWorkspace::compute`] (the repeated Hamiltonian tests
/// of the H-infinity norm allocate their 2n x 2n buffer once).
#[derive(Debug, Clone)]
pub struct HamiltonianWorkspace {
    n: usize,
    /// `N`, row-major 2n x 2n.
    w: Vec<f64>,
    /// `H`, row-major 1-based with a padding row/column (the layout of `eig::hqr`).
    h: Vec<f64>,
    v: Vec<f64>,
    t: Vec<f64>,
    wr: Vec<f64>,
    wi: Vec<f64>,
    rel_err: f64,
}

impl HamiltonianWorkspace {
    /// A workspace for Hamiltonians with n x n blocks (2n x 2n matrices).
    pub fn new(n: usize) -> Self {
        Self {
            n,
            w: vec![0.0; 4 * n * n],
            h: vec![0.0; (n + 1) * (n + 1)],
            v: vec![0.0; n],
            t: vec![0.0; 2 * n],
            wr: vec![0.0; n + 1],
            wi: vec![0.0; n + 1],
            rel_err: 0.0,
        }
    }

    /// Eigenvalues of `M = [[a, g], [q, -a^T]]` (`a`, `g`, `q` n x n; `g` and `q` are used
    /// through their symmetric parts `(g + g^T)/2`, `(q + q^T)/2`), written into `out`
    /// (cleared first) as the pairs `lambda, -lambda`, 2n values in all.
    ///
    /// Returns `Ok(true)` when every eigenvalue passed the accuracy test of the module doc,
    /// `Ok(false)` when one did not (`out` then holds the inaccurate values; use
    /// [`super::EigenvalueWorkspace`] on the assembled `M` instead).
    ///
    /// # Errors
    /// [`EigError::NotSquare`] when the blocks are not all n x n, [`EigError::NonFinite`]
    /// (row and column in `M`), [`EigError::NoConvergence`] from the QR iteration on `H`.
    pub fn compute(
        &mut self,
        a: &DMatrix<f64>,
        g: &DMatrix<f64>,
        q: &DMatrix<f64>,
        out: &mut Vec<Complex64>,
    ) -> Result<bool, EigError> {
        let n = a.nrows();
        for m in [a, g, q] {
            if m.nrows() != n || m.ncols() != n {
                return Err(EigError::NotSquare {
                    rows: m.nrows(),
                    cols: m.ncols(),
                });
            }
        }
        for (blk, m) in [a, g, q].into_iter().enumerate() {
            if let Some(k) = m.iter().position(|x| !x.is_finite()) {
                let (off_r, off_c) = [(0, 0), (0, n), (n, 0)][blk];
                return Err(EigError::NonFinite {
                    row: off_r + k % n,
                    col: off_c + k / n,
                });
            }
        }
        if n != self.n {
            *self = Self::new(n);
        }
        out.clear();
        if n == 0 {
            return Ok(true);
        }
        // Symplectic scaling diag(d I, I / d) (a power of two, so exact) with
        // d^2 ~ sqrt(||G|| / ||Q||): G / d^2 and Q d^2 get equal norms, which keeps ||N||
        // (and so the error of the method) small when gamma makes G tiny and Q large.
        let (gn, qn) = (g.norm(), q.norm());
        let d2 = if gn > 0.0 && qn > 0.0 {
            2f64.powi((0.5 * (gn / qn).log2()).round() as i32)
        } else {
            1.0
        };
        let gs = (g + g.transpose()) * (0.5 / d2);
        let qs = (q + q.transpose()) * (0.5 * d2);
        let ag = a * &gs;
        let qa = &qs * a;
        let n11 = a * a + &gs * &qs;
        let n12 = &ag - ag.transpose();
        let n21 = &qa - qa.transpose();
        let nn = 2 * n;
        let w = &mut self.w;
        for i in 0..n {
            for j in 0..n {
                w[i * nn + j] = n11[(i, j)];
                w[i * nn + n + j] = n12[(i, j)];
                w[(n + i) * nn + j] = n21[(i, j)];
                w[(n + i) * nn + n + j] = n11[(j, i)];
            }
        }
        let fro = w.iter().map(|x| x * x).sum::<f64>().sqrt();
        if !fro.is_finite() {
            return Err(EigError::NonFinite { row: 0, col: 0 });
        }
        for k in 0..n.saturating_sub(1) {
            // (1) diag(P, P) zeroing N21(k+2.., k)
            self.reflect(n + k + 1, k);
            // (2) symplectic Givens in the plane (k+1, n+k+1) zeroing N21(k+1, k)
            let j = k + 1;
            let (x, y) = (self.w[j * nn + k], self.w[(n + j) * nn + k]);
            let r = x.hypot(y);
            if r > 0.0 {
                let (c, s) = (x / r, -y / r);
                let w = &mut self.w;
                for col in 0..nn {
                    let (u, v) = (w[j * nn + col], w[(n + j) * nn + col]);
                    w[j * nn + col] = c * u - s * v;
                    w[(n + j) * nn + col] = s * u + c * v;
                }
                for row in 0..nn {
                    let (u, v) = (w[row * nn + j], w[row * nn + n + j]);
                    w[row * nn + j] = c * u - s * v;
                    w[row * nn + n + j] = s * u + c * v;
                }
                w[(n + j) * nn + k] = 0.0;
            }
            // (3) diag(P, P) zeroing N11(k+2.., k)
            self.reflect(k + 1, k);
        }
        let hw = n + 1;
        self.h.fill(0.0);
        for i in 0..n {
            for j in i.saturating_sub(1)..n {
                self.h[(i + 1) * hw + j + 1] = self.w[i * nn + j];
            }
        }
        hqr(&mut self.h, n, &mut self.wr, &mut self.wi)?;
        let bound = f64::EPSILON * fro;
        self.rel_err = 0.0;
        for i in 1..=n {
            let mu = Complex64::new(self.wr[i], self.wi[i]);
            self.rel_err = self.rel_err.max(bound / mu.norm());
            let l = mu.sqrt();
            out.push(l);
            out.push(-l);
        }
        Ok(self.rel_err <= REL_ERR_LIMIT)
    }

    /// The a-priori relative error bound `eps ||N||_F / min |mu|` of the last
    /// [`Self::compute`] (see the module doc; the accuracy test is `<= 1e-6`).
    pub fn relative_error_bound(&self) -> f64 {
        self.rel_err
    }

    /// Householder reflector `P` on the indices `k+1..n` of each half, built from the
    /// column `col` of `N` at rows `row0..row0 + n - k - 1` (so that those entries below
    /// the first become zero), applied as the similarity `diag(P, P) N diag(P, P)`.
    fn reflect(&mut self, row0: usize, col: usize) {
        let n = self.n;
        let nn = 2 * n;
        let k1 = col + 1; // first index of the reflector within a half
        let len = n - k1;
        if len < 2 {
            return;
        }
        let w = &mut self.w;
        let x0 = w[row0 * nn + col];
        let mut alpha = 0.0;
        for i in 0..len {
            let x = w[(row0 + i) * nn + col];
            alpha += x * x;
        }
        let norm = alpha.sqrt();
        if norm == 0.0 {
            return;
        }
        let beta = if x0 >= 0.0 { -norm } else { norm };
        let v = &mut self.v[..len];
        v[0] = x0 - beta;
        for i in 1..len {
            v[i] = w[(row0 + i) * nn + col];
        }
        let vtv: f64 = v.iter().map(|x| x * x).sum();
        if vtv == 0.0 {
            return;
        }
        let tau = 2.0 / vtv;
        // Left: rows k1.. of each half, t = tau v^T N(rows, :), N(rows, :) -= v t.
        let t = &mut self.t[..nn];
        for off in [0, n] {
            t.fill(0.0);
            for i in 0..len {
                let vi = v[i];
                let row = &w[(off + k1 + i) * nn..(off + k1 + i + 1) * nn];
                for (tj, &x) in t.iter_mut().zip(row) {
                    *tj += vi * x;
                }
            }
            for tj in t.iter_mut() {
                *tj *= tau;
            }
            for i in 0..len {
                let vi = v[i];
                let row = &mut w[(off + k1 + i) * nn..(off + k1 + i + 1) * nn];
                for (x, &tj) in row.iter_mut().zip(t.iter()) {
                    *x -= vi * tj;
                }
            }
        }
        // Right: columns k1.. of each half, every row.
        for r in 0..nn {
            let row = &mut w[r * nn..(r + 1) * nn];
            for off in [0, n] {
                let seg = &mut row[off + k1..off + k1 + len];
                let s = tau * seg.iter().zip(v.iter()).map(|(x, y)| x * y).sum::<f64>();
                for (x, &vi) in seg.iter_mut().zip(v.iter()) {
                    *x -= s * vi;
                }
            }
        }
        w[row0 * nn + col] = beta;
        for i in 1..len {
            w[(row0 + i) * nn + col] = 0.0;
        }
    }
}
