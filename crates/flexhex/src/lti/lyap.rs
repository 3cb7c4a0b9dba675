//! Sylvester and Lyapunov equations by the Bartels-Stewart method on the real Schur form,
//! and the Gramians of a state-space system.
//!
//! `A = U S U^T` with `S` upper quasi-triangular (1x1 and 2x2 diagonal blocks, nalgebra
//! `Schur`); the transformed equation is solved block by block (each block a 1..4 unknown
//! linear system, Gaussian elimination with partial pivoting), then transformed back.
//! Cost `O(n^3)`.
#![allow(clippy::needless_range_loop)] // index loops mirror the published algorithms

use super::{Continuous, Discrete, LtiError, StateSpace};
use nalgebra::{DMatrix, Schur};

/// Real Schur form `A = U S U^T` with the list of diagonal blocks `(start, size)`.
struct RealSchur {
    u: DMatrix<f64>,
    s: DMatrix<f64>,
    blocks: Vec<(usize, usize)>,
}

fn real_schur(a: &DMatrix<f64>, what: &'static str) -> Result<RealSchur, LtiError> {
    let n = a.nrows();
    let schur = Schur::try_new(a.clone(), f64::EPSILON, 100 * n + 100)
        .ok_or(LtiError::Schur { what, n })?;
    let (u, s) = schur.unpack();
    let mut blocks = Vec::with_capacity(n);
    let mut i = 0;
    while i < n {
        if i + 1 < n && s[(i + 1, i)] != 0.0 {
            if i + 2 < n && s[(i + 2, i + 1)] != 0.0 {
                return Err(LtiError::Schur { what, n });
            }
            blocks.push((i, 2));
            i += 2;
        } else {
            blocks.push((i, 1));
            i += 1;
        }
    }
    Ok(RealSchur { u, s, blocks })
}

/// Solve the k x k system `m z = r` (k <= 4) in place by Gaussian elimination with partial
/// pivoting. Returns `false` when a pivot is below `tiny`.
fn solve_small(m: &mut [[f64; 4]; 4], r: &mut [f64; 4], k: usize, tiny: f64) -> bool {
    for c in 0..k {
        let mut piv = c;
        for row in c + 1..k {
            if m[row][c].abs() > m[piv][c].abs() {
                piv = row;
            }
        }
        if m[piv][c].abs() <= tiny {
            return false;
        }
        m.swap(c, piv);
        r.swap(c, piv);
        for row in c + 1..k {
            let l = m[row][c] / m[c][c];
            if l != 0.0 {
                for cc in c..k {
                    m[row][cc] -= l * m[c][cc];
                }
                r[row] -= l * r[c];
            }
        }
    }
    for c in (0..k).rev() {
        let mut acc = r[c];
        for cc in c + 1..k {
            acc -= m[c][cc] * r[cc];
        }
        r[c] = acc / m[c][c];
    }
    true
}

/// Solve the Sylvester equation `A X + X B = C` (A n x n, B m x m, C n x m), the convention
/// of `scipy.linalg.solve_sylvester`.
///
/// Bartels-Stewart: `A = U S U^T`, `B = V T V^T`, `Y = U^T X V` solves `S Y + Y T = U^T C V`,
/// block column by block column (left to right) and block row by block row (bottom up).
///
/// # Errors
/// [`LtiError::Shape`], [`LtiError::NonFinite`], [`LtiError::Schur`], and
/// [`LtiError::Singular`] when `A` and `-B` have a common eigenvalue (no unique solution).
pub fn solve_sylvester(
    a: &DMatrix<f64>,
    b: &DMatrix<f64>,
    c: &DMatrix<f64>,
) -> Result<DMatrix<f64>, LtiError> {
    let (n, m) = (a.nrows(), b.nrows());
    if a.ncols() != n || b.ncols() != m || c.shape() != (n, m) {
        return Err(LtiError::Shape {
            what: format!(
                "sylvester: A {}x{}, B {}x{}, C {}x{} (need n x n, m x m, n x m)",
                a.nrows(),
                a.ncols(),
                b.nrows(),
                b.ncols(),
                c.nrows(),
                c.ncols()
            ),
        });
    }
    for (name, mat) in [("a", a), ("b", b), ("c", c)] {
        super::check_finite(name, mat)?;
    }
    if n == 0 || m == 0 {
        return Ok(DMatrix::zeros(n, m));
    }
    let sa = real_schur(a, "A")?;
    let sb = real_schur(b, "B")?;
    let (s, t) = (&sa.s, &sb.s);
    let f = sa.u.transpose() * c * &sb.u;
    let mut y = DMatrix::<f64>::zeros(n, m);
    let scale = s.amax() + t.amax();
    let tiny = f64::EPSILON * scale.max(f64::MIN_POSITIVE) * 1e-2;
    let mut g = DMatrix::<f64>::zeros(n, 2);
    for &(j0, q) in &sb.blocks {
        // g = F[:, j] - Y[:, <j] T[<j, j]
        for jj in 0..q {
            for i in 0..n {
                let mut acc = f[(i, j0 + jj)];
                for l in 0..j0 {
                    acc -= y[(i, l)] * t[(l, j0 + jj)];
                }
                g[(i, jj)] = acc;
            }
        }
        for &(i0, p) in sa.blocks.iter().rev() {
            let mut rhs = [0.0; 4];
            for jj in 0..q {
                for ii in 0..p {
                    let row = i0 + ii;
                    let mut acc = g[(row, jj)];
                    for k in (i0 + p)..n {
                        acc -= s[(row, k)] * y[(k, j0 + jj)];
                    }
                    rhs[jj * p + ii] = acc;
                }
            }
            // (I_q kron S_ii + T_jj^T kron I_p) vec(Y) = vec(rhs), vec column-major.
            let k = p * q;
            let mut mat = [[0.0; 4]; 4];
            for jj in 0..q {
                for ii in 0..p {
                    let r = jj * p + ii;
                    for kk in 0..p {
                        mat[r][jj * p + kk] += s[(i0 + ii, i0 + kk)];
                    }
                    for ll in 0..q {
                        mat[r][ll * p + ii] += t[(j0 + ll, j0 + jj)];
                    }
                }
            }
            if !solve_small(&mut mat, &mut rhs, k, tiny) {
                return Err(LtiError::Singular {
                    what: format!(
                        "Sylvester operator: A (block at {i0}) and -B (block at {j0}) share an eigenvalue"
                    ),
                });
            }
            for jj in 0..q {
                for ii in 0..p {
                    y[(i0 + ii, j0 + jj)] = rhs[jj * p + ii];
                }
            }
        }
    }
    Ok(&sa.u * y * sb.u.transpose())
}

/// Solve the continuous Lyapunov equation `A X + X A^T + Q = 0` (Bartels-Stewart through
/// [`solve_sylvester`] with `B = A^T`, `C = -Q`). For symmetric `Q` the result is
/// symmetrized. Equals `scipy.linalg.solve_continuous_lyapunov(A, -Q)`.
///
/// # Errors
/// As [`solve_sylvester`]; [`LtiError::Singular`] when `lambda_i + lambda_j = 0` for two
/// eigenvalues of `A`.
pub fn lyap(a: &DMatrix<f64>, q: &DMatrix<f64>) -> Result<DMatrix<f64>, LtiError> {
    let x = solve_sylvester(a, &a.transpose(), &(-q))?;
    Ok(symmetrize_if(q, x))
}

fn symmetrize_if(q: &DMatrix<f64>, x: DMatrix<f64>) -> DMatrix<f64> {
    let asym = (q - q.transpose()).amax();
    if asym <= 1e-14 * q.amax() {
        (&x + x.transpose()) * 0.5
    } else {
        x
    }
}

/// Solve the discrete Lyapunov (Stein) equation `A X A^T - X + Q = 0`.
///
/// Bartels-Stewart on `A = U S U^T`: `Y = U^T X U` solves `S Y S^T - Y = -U^T Q U`, block
/// column by block column from the right and block row by block row from the bottom, each
/// block `(S_jj kron S_ii - I) vec(Y_ij) = vec(R_ij)`. Equals
/// `scipy.linalg.solve_discrete_lyapunov(A, Q)`.
///
/// # Errors
/// [`LtiError::Shape`], [`LtiError::NonFinite`], [`LtiError::Schur`], and
/// [`LtiError::Singular`] when `lambda_i lambda_j = 1` for two eigenvalues of `A`.
pub fn dlyap(a: &DMatrix<f64>, q: &DMatrix<f64>) -> Result<DMatrix<f64>, LtiError> {
    let n = a.nrows();
    if a.ncols() != n || q.shape() != (n, n) {
        return Err(LtiError::Shape {
            what: format!(
                "dlyap: A {}x{}, Q {}x{} (need both n x n)",
                a.nrows(),
                a.ncols(),
                q.nrows(),
                q.ncols()
            ),
        });
    }
    super::check_finite("a", a)?;
    super::check_finite("q", q)?;
    if n == 0 {
        return Ok(DMatrix::zeros(0, 0));
    }
    let sa = real_schur(a, "A")?;
    let s = &sa.s;
    let f = sa.u.transpose() * q * &sa.u;
    let mut y = DMatrix::<f64>::zeros(n, n);
    let mut g = DMatrix::<f64>::zeros(n, 2); // sum_{l>j} Y[:, l] S[j, l]^T
    let mut z = DMatrix::<f64>::zeros(n, 2); // (Y S^T)[:, j] for rows already solved
    let tiny = f64::EPSILON * (s.amax() * s.amax()).max(1.0) * 1e-2;
    for &(j0, q_) in sa.blocks.iter().rev() {
        for jj in 0..q_ {
            for i in 0..n {
                let mut acc = 0.0;
                for l in (j0 + q_)..n {
                    acc += y[(i, l)] * s[(j0 + jj, l)];
                }
                g[(i, jj)] = acc;
            }
        }
        for &(i0, p) in sa.blocks.iter().rev() {
            // rhs = -F_ij - S_ii G_ij - sum_{k > i} S_ik Z_kj
            let mut rhs = [0.0; 4];
            for jj in 0..q_ {
                for ii in 0..p {
                    let row = i0 + ii;
                    let mut acc = -f[(row, j0 + jj)];
                    for kk in 0..p {
                        acc -= s[(row, i0 + kk)] * g[(i0 + kk, jj)];
                    }
                    for k in (i0 + p)..n {
                        acc -= s[(row, k)] * z[(k, jj)];
                    }
                    rhs[jj * p + ii] = acc;
                }
            }
            // (S_jj kron S_ii - I) vec(Y_ij) = vec(rhs)
            let k = p * q_;
            let mut mat = [[0.0; 4]; 4];
            for jj in 0..q_ {
                for ii in 0..p {
                    let r = jj * p + ii;
                    for ll in 0..q_ {
                        for kk in 0..p {
                            mat[r][ll * p + kk] = s[(j0 + jj, j0 + ll)] * s[(i0 + ii, i0 + kk)];
                        }
                    }
                    mat[r][r] -= 1.0;
                }
            }
            if !solve_small(&mut mat, &mut rhs, k, tiny) {
                return Err(LtiError::Singular {
                    what: format!(
                        "Stein operator: eigenvalues of A (blocks at {i0} and {j0}) have product 1"
                    ),
                });
            }
            for jj in 0..q_ {
                for ii in 0..p {
                    y[(i0 + ii, j0 + jj)] = rhs[jj * p + ii];
                }
            }
            // z rows of this block: Y_ij S_jj^T + G_ij
            for ii in 0..p {
                for jj in 0..q_ {
                    let mut acc = g[(i0 + ii, jj)];
                    for ll in 0..q_ {
                        acc += y[(i0 + ii, j0 + ll)] * s[(j0 + jj, j0 + ll)];
                    }
                    z[(i0 + ii, jj)] = acc;
                }
            }
        }
    }
    let x = &sa.u * y * sa.u.transpose();
    Ok(symmetrize_if(q, x))
}

impl StateSpace<Continuous> {
    /// Controllability Gramian `Wc`: `A Wc + Wc A^T + B B^T = 0` (n x n). Requires a stable
    /// `A` to be meaningful (then `Wc = int_0^inf e^{At} B B^T e^{A^T t} dt`).
    ///
    /// # Errors
    /// As [`lyap`].
    pub fn controllability_gramian(&self) -> Result<DMatrix<f64>, LtiError> {
        lyap(&self.a, &(&self.b * self.b.transpose()))
    }
    /// Observability Gramian `Wo`: `A^T Wo + Wo A + C^T C = 0` (n x n).
    ///
    /// # Errors
    /// As [`lyap`].
    pub fn observability_gramian(&self) -> Result<DMatrix<f64>, LtiError> {
        lyap(&self.a.transpose(), &(self.c.transpose() * &self.c))
    }
}

impl StateSpace<Discrete> {
    /// Controllability Gramian `Wc`: `A Wc A^T - Wc + B B^T = 0` (n x n).
    ///
    /// # Errors
    /// As [`dlyap`].
    pub fn controllability_gramian(&self) -> Result<DMatrix<f64>, LtiError> {
        dlyap(&self.a, &(&self.b * self.b.transpose()))
    }
    /// Observability Gramian `Wo`: `A^T Wo A - Wo + C^T C = 0` (n x n).
    ///
    /// # Errors
    /// As [`dlyap`].
    pub fn observability_gramian(&self) -> Result<DMatrix<f64>, LtiError> {
        dlyap(&self.a.transpose(), &(self.c.transpose() * &self.c))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn test_matrix(n: usize, shift: f64) -> DMatrix<f64> {
        DMatrix::from_fn(n, n, |i, j| {
            let v = (((i * 31 + j * 17) % 23) as f64) / 23.0 - 0.5;
            if i == j { v - shift } else { v }
        })
    }

    #[test]
    fn sylvester_residual_small() {
        let a = test_matrix(9, 2.0);
        let b = test_matrix(5, 1.0).transpose() * 0.7;
        let c = DMatrix::from_fn(9, 5, |i, j| (i as f64 - j as f64) * 0.3);
        let x = solve_sylvester(&a, &b, &c).unwrap();
        let r = &a * &x + &x * &b - &c;
        assert!(r.amax() < 1e-12 * c.amax(), "{}", r.amax());
    }

    #[test]
    fn lyap_and_dlyap_residuals() {
        let a = test_matrix(11, 3.0);
        let q = DMatrix::from_fn(11, 11, |i, j| 1.0 / (1.0 + i as f64 + j as f64));
        let x = lyap(&a, &q).unwrap();
        assert!((&a * &x + &x * a.transpose() + &q).amax() < 1e-12);
        let ad = &a * 0.1 + DMatrix::identity(11, 11) * 0.3;
        let xd = dlyap(&ad, &q).unwrap();
        assert!((&ad * &xd * ad.transpose() - &xd + &q).amax() < 1e-12);
    }

    #[test]
    fn singular_sylvester_is_an_error() {
        let a = DMatrix::from_element(1, 1, 1.0);
        let b = DMatrix::from_element(1, 1, -1.0);
        let c = DMatrix::from_element(1, 1, 1.0);
        assert!(matches!(
            solve_sylvester(&a, &b, &c),
            Err(LtiError::Singular { .. })
        ));
    }
}
