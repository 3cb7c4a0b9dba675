//! The estimators of `A X ~ B` from Gram matrices: ordinary least squares, symmetric
//! Procrustes (Higham 1988) and SPDE (Chen 2001, Chapter 3), with their diagnostics.

use super::{Gram, GramMatrices, IdentifyError};
use nalgebra::{DMatrix, SVD, SymmetricEigen};

/// Iteration limit of every eigen / singular value decomposition in this module.
pub const MAX_ITER: usize = 10_000;

/// Diagnostics of an estimate `X` of `A X ~ B`, all computed from the Gram matrices.
#[derive(Debug, Clone, PartialEq)]
pub struct Diagnostics {
    /// Number of samples (rows of `A` and `B`).
    pub samples: u64,
    /// Condition number `lambda_max / lambda_min` of `A^T A` (infinite if singular).
    pub condition_a: f64,
    /// Condition number `lambda_max / lambda_min` of `B^T B` (infinite if singular).
    pub condition_b: f64,
    /// The least-squares residual `||A X - B||_F`, from
    /// `||A X - B||_F^2 = tr(X^T P X) - 2 tr(X^T A^T B) + tr(Q)` (clamped at 0; the
    /// cancellation limits its resolution to about `sqrt(eps) ||B||_F`).
    pub residual: f64,
    /// The area criterion of Chen 2001 Sec. 3.2,
    /// `Tr[(A X - B)^T (A - B X^+)] = Tr(X^T P) - Tr(X^T A^T B X^+) - Tr(A^T B) + Tr(Q X^+)`,
    /// with the pseudo-inverse `X^+` (= `X^-1` when X is invertible; Corollary 3.8 otherwise).
    /// For symmetric positive definite X it equals `f(Y) = ||A Y - B Y^-T||_F^2`, `X = Y Y^T`
    /// (eqs. (3.2), (3.5)).
    pub area_criterion: f64,
    /// Eigenvalues of the symmetric part `(X + X^T)/2` of the estimate (of X itself when it
    /// is symmetric), ascending.
    pub eigenvalues: Vec<f64>,
}

/// Ordinary least squares `X = (A^T A)^-1 A^T B`, minimizing `||A X - B||_F` over all n x n X.
#[derive(Debug, Clone, PartialEq)]
pub struct OlsEstimate {
    /// The unconstrained estimate (n x n, in general not symmetric).
    pub x: DMatrix<f64>,
    /// Diagnostics of `x`.
    pub diagnostics: Diagnostics,
    /// The symmetric part `(x + x^T)/2`.
    pub symmetric: DMatrix<f64>,
    /// Diagnostics of `symmetric`.
    pub symmetric_diagnostics: Diagnostics,
}

/// Symmetric Procrustes estimate (Higham 1988; Chen & McInroy Sec. IV): the symmetric X
/// minimizing `||A X - B||_F`. The dissertation (Chen 2001 Sec. 3.4) calls it "LS".
#[derive(Debug, Clone, PartialEq)]
pub struct ProcrustesEstimate {
    /// The estimate (n x n, symmetric; positive definite if `A^T B + B^T A` is).
    pub x: DMatrix<f64>,
    /// Diagnostics of `x`.
    pub diagnostics: Diagnostics,
}

/// Symmetric positive definite estimate (SPDE, Chen 2001 eq. (3.11), Chen & McInroy eq. (16)).
#[derive(Debug, Clone, PartialEq)]
pub struct SpdeEstimate {
    /// The estimate (n x n, symmetric positive definite; positive semidefinite of rank
    /// [`SpdeEstimate::rank`] for [`spde_rank_deficient`]).
    pub x: DMatrix<f64>,
    /// Rank of the estimate (n unless `B` is rank deficient).
    pub rank: usize,
    /// The diagonal of `Sigma_Q~` (eq. (3.13)): square roots of the eigenvalues of
    /// `Q~ = Sigma_P U_P^T Q U_P Sigma_P`, descending (those below the rank tolerance set to 0).
    pub sigma_q: Vec<f64>,
    /// The minimum of the area criterion over SPD X as stated by Chen 2001 Corollary 3.5
    /// (and Corollary 3.8 with `X^+`): `2 Tr(Sigma_Q~ - A^T B)`. Equals
    /// `diagnostics.area_criterion` up to rounding.
    pub area_minimum: f64,
    /// Diagnostics of `x`.
    pub diagnostics: Diagnostics,
}

/// A symmetric eigen decomposition with eigenvalues ascending and eigenvectors as the
/// matching columns.
struct Eig {
    values: Vec<f64>,
    vectors: DMatrix<f64>,
}

fn sym_eig(m: &DMatrix<f64>, what: &'static str) -> Result<Eig, IdentifyError> {
    let s = (m + m.transpose()) * 0.5;
    let e =
        SymmetricEigen::try_new(s, f64::EPSILON, MAX_ITER).ok_or(IdentifyError::NoConvergence {
            what,
            max_iter: MAX_ITER,
        })?;
    let n = m.nrows();
    let mut idx: Vec<usize> = (0..n).collect();
    idx.sort_by(|&i, &j| e.eigenvalues[i].total_cmp(&e.eigenvalues[j]));
    let values = idx.iter().map(|&i| e.eigenvalues[i]).collect();
    let vectors = DMatrix::from_fn(n, n, |r, c| e.eigenvectors[(r, idx[c])]);
    Ok(Eig { values, vectors })
}

/// `lambda_max / lambda_min` of ascending eigenvalues (infinite if `lambda_min <= 0`).
fn condition(values: &[f64]) -> f64 {
    match (values.first(), values.last()) {
        (Some(&lo), Some(&hi)) if lo > 0.0 => hi / lo,
        _ => f64::INFINITY,
    }
}

/// Relative tolerance on singular values of the data matrices: a singular value below
/// `sqrt(n eps) * s_max` is indistinguishable from zero in a Gram matrix accumulated in
/// double precision (the Gram eigenvalues carry errors of about `n eps lambda_max`).
pub fn rank_tolerance(n: usize) -> f64 {
    (n as f64 * f64::EPSILON).sqrt()
}

/// Singular values (descending) of a data matrix from ascending Gram eigenvalues.
fn gram_singular_values(values: &[f64]) -> Vec<f64> {
    values.iter().rev().map(|&l| l.max(0.0).sqrt()).collect()
}

/// Numerical rank of a data matrix from its singular values (descending).
fn numerical_rank(sv: &[f64], tol: f64) -> usize {
    let smax = sv.first().copied().unwrap_or(0.0);
    sv.iter().filter(|&&s| s > tol * smax && s > 0.0).count()
}

fn rank_error(matrix: &'static str, sv: Vec<f64>, n: usize, hint: &'static str) -> IdentifyError {
    let tol = rank_tolerance(n);
    let smax = sv.first().copied().unwrap_or(0.0);
    let smin = sv.last().copied().unwrap_or(0.0);
    IdentifyError::RankDeficient {
        matrix,
        rank: numerical_rank(&sv, tol),
        n,
        ratio: if smax > 0.0 { smin / smax } else { 0.0 },
        tolerance: tol,
        singular_values: sv,
        hint,
    }
}

/// What every estimator needs: the Grams, the eigen decomposition of `P = A^T A` (A checked
/// to have full rank) and of `Q = B^T B`.
struct Prepared {
    n: usize,
    samples: u64,
    m: GramMatrices,
    eig_p: Eig,
    eig_q: Eig,
}

fn prepare(gram: &Gram) -> Result<Prepared, IdentifyError> {
    let n = gram.n();
    let samples = gram.samples();
    if samples < n as u64 {
        return Err(IdentifyError::TooFewSamples {
            samples,
            needed: n as u64,
        });
    }
    let m = gram.matrices();
    for (name, g) in [("A^T A", &m.ata), ("B^T B", &m.btb), ("A^T B", &m.atb)] {
        if let Some(k) = g.iter().position(|v| !v.is_finite()) {
            // column-major storage: entry k is (k % rows, k / rows)
            return Err(IdentifyError::GramOverflow {
                gram: name,
                row: k % g.nrows(),
                column: k / g.nrows(),
                value: g[k],
            });
        }
    }
    let eig_p = sym_eig(&m.ata, "A^T A")?;
    let eig_q = sym_eig(&m.btb, "B^T B")?;
    let sv = gram_singular_values(&eig_p.values);
    if numerical_rank(&sv, rank_tolerance(n)) < n {
        return Err(rank_error(
            "A",
            sv,
            n,
            "; the estimate does not exist (excite all n directions)",
        ));
    }
    Ok(Prepared {
        n,
        samples,
        m,
        eig_p,
        eig_q,
    })
}

/// Pseudo-inverse by SVD with relative tolerance `n eps`.
fn pinv(x: &DMatrix<f64>) -> Result<DMatrix<f64>, IdentifyError> {
    let n = x.nrows();
    let svd = SVD::try_new(x.clone(), true, true, f64::EPSILON, MAX_ITER).ok_or(
        IdentifyError::NoConvergence {
            what: "the estimate (SVD)",
            max_iter: MAX_ITER,
        },
    )?;
    let smax = svd.singular_values.max();
    let tol = (n as f64 * f64::EPSILON * smax).max(f64::MIN_POSITIVE);
    svd.pseudo_inverse(tol)
        .map_err(|_| IdentifyError::NoConvergence {
            what: "the estimate (pseudo-inverse)",
            max_iter: MAX_ITER,
        })
}

fn diagnostics(p: &Prepared, x: &DMatrix<f64>) -> Result<Diagnostics, IdentifyError> {
    let GramMatrices { ata, btb, atb } = &p.m;
    let xt = x.transpose();
    let r2 = (&xt * ata * x).trace() - 2.0 * (&xt * atb).trace() + btb.trace();
    let xp = pinv(x)?;
    let area = (&xt * ata).trace() - (&xt * atb * &xp).trace() - atb.trace() + (btb * &xp).trace();
    let sym = (x + &xt) * 0.5;
    let eig = sym_eig(&sym, "the estimate")?;
    Ok(Diagnostics {
        samples: p.samples,
        condition_a: condition(&p.eig_p.values),
        condition_b: condition(&p.eig_q.values),
        residual: r2.max(0.0).sqrt(),
        area_criterion: area,
        eigenvalues: eig.values,
    })
}

/// `U diag(f(lambda_i)) U^T` for the eigen decomposition `e`.
fn spectral(e: &Eig, f: impl Fn(f64) -> f64) -> DMatrix<f64> {
    let n = e.values.len();
    let mut scaled = e.vectors.clone();
    for (c, &l) in e.values.iter().enumerate() {
        let s = f(l);
        for r in 0..n {
            scaled[(r, c)] *= s;
        }
    }
    scaled * e.vectors.transpose()
}

/// Ordinary least squares: `X = (A^T A)^-1 A^T B` (the normal equations of
/// `min ||A X - B||_F`), solved on the eigenbasis of `A^T A`, plus its symmetric part.
///
/// # Errors
/// [`IdentifyError::TooFewSamples`] if fewer than n samples, [`IdentifyError::RankDeficient`]
/// (with the singular values of `A`) if `A` loses rank, [`IdentifyError::NoConvergence`].
pub fn ols(gram: &Gram) -> Result<OlsEstimate, IdentifyError> {
    let p = prepare(gram)?;
    let pinv_p = spectral(&p.eig_p, |l| 1.0 / l);
    let x = pinv_p * &p.m.atb;
    let symmetric = (&x + x.transpose()) * 0.5;
    Ok(OlsEstimate {
        diagnostics: diagnostics(&p, &x)?,
        symmetric_diagnostics: diagnostics(&p, &symmetric)?,
        x,
        symmetric,
    })
}

/// Symmetric Procrustes (Higham 1988; Chen & McInroy Sec. IV): the symmetric X minimizing
/// `||A X - B||_F`, the unique solution of the Lyapunov equation
///
/// `(A^T A) X + X (A^T A) = A^T B + B^T A`
///
/// (Chen & McInroy's `P P^T X + X P P^T = P F^T + F P^T` with `P = A^T`, `F = B^T`).
/// Solved by Bartels-Stewart on the eigenbasis of the SPD coefficient: with
/// `A^T A = U diag(l) U^T` and `C~ = U^T (A^T B + B^T A) U`, `X~_ij = C~_ij / (l_i + l_j)`
/// and `X = U X~ U^T` (O(n^3), no Kronecker product).
///
/// # Errors
/// As [`ols`].
pub fn symmetric_procrustes(gram: &Gram) -> Result<ProcrustesEstimate, IdentifyError> {
    let p = prepare(gram)?;
    let u = &p.eig_p.vectors;
    let l = &p.eig_p.values;
    let c = &p.m.atb + p.m.atb.transpose();
    let mut ct = u.transpose() * c * u;
    for i in 0..p.n {
        for j in 0..p.n {
            ct[(i, j)] /= l[i] + l[j];
        }
    }
    let x = u * ct * u.transpose();
    let x = (&x + x.transpose()) * 0.5;
    Ok(ProcrustesEstimate {
        diagnostics: diagnostics(&p, &x)?,
        x,
    })
}

/// SPDE, the symmetric positive definite estimate of Chen 2001 eq. (3.11) (Chen & McInroy
/// eq. (16)): the unique minimizer over SPD X of the area criterion
/// `f(Y) = ||A Y - B Y^-T||_F^2`, `X = Y Y^T` (eq. (3.2)),
///
/// `X = U_P Sigma_P^-1 U_Q~ Sigma_Q~ U_Q~^T Sigma_P^-1 U_P^T`
///
/// with `P = A^T A = U_P Sigma_P^2 U_P^T` (3.12) and
/// `Q~ = Sigma_P U_P^T Q U_P Sigma_P = U_Q~ Sigma_Q~^2 U_Q~^T`, `Q = B^T B` (3.13). It is the
/// unique SPD solution of `X P X = Q` (3.10), i.e. the matrix geometric mean `P^-1 # Q`. The
/// minimum of the area criterion is `2 Tr(Sigma_Q~ - A^T B)` (Corollary 3.5), reported as
/// [`SpdeEstimate::area_minimum`].
///
/// ```
/// use flexhex::identify::{spde, Gram};
/// use nalgebra::DMatrix;
/// // Chen 2001 Sec. 3.4: X = [[3, 1], [1, 1]], noise-free A and B = A X.
/// let a = DMatrix::from_row_slice(4, 2, &[5.0, 2.0, -3.0, 1.0, 1.0, -2.0, -1.0, 1.0]);
/// let x = DMatrix::from_row_slice(2, 2, &[3.0, 1.0, 1.0, 1.0]);
/// let est = spde(&Gram::from_matrices(&a, &(&a * &x)).unwrap()).unwrap();
/// assert!((est.x - x).norm() < 1e-12);
/// ```
///
/// # Errors
/// [`IdentifyError::TooFewSamples`]; [`IdentifyError::RankDeficient`] if `A` loses rank
/// (no estimate exists) or `B` does (use [`spde_rank_deficient`]); [`IdentifyError::NoConvergence`].
pub fn spde(gram: &Gram) -> Result<SpdeEstimate, IdentifyError> {
    let p = prepare(gram)?;
    let sv_b = gram_singular_values(&p.eig_q.values);
    if numerical_rank(&sv_b, rank_tolerance(p.n)) < p.n {
        return Err(rank_error(
            "B",
            sv_b,
            p.n,
            "; the SPD estimate does not exist: use the rank-deficient SPDE (Chen 2001 Corollary 3.8)",
        ));
    }
    spde_core(&p)
}

/// SPDE for rank-deficient `B` (Chen 2001 Corollary 3.8): with `P` SPD and `Q = B^T B`
/// positive semidefinite of rank r, eq. (3.11) with the singular values of `Q~` below the rank
/// tolerance set to zero gives a rank-r positive semidefinite X with `X P X = Q` and
/// `Tr(P X + X^+ Q) = 2 Tr(Sigma_Q~)`, so the area criterion (with `X^+`) is
/// `2 Tr(Sigma_Q~ - A^T B)`. With full-rank B it equals [`spde`].
///
/// **Deviation from the dissertation.** Corollary 3.8 states that X minimizes
/// `Tr(P X + X^+ Q)` over *all* rank-r PSD matrices. That is false: a rank-r X whose range
/// avoids `range(Q)` has `X^+ Q = 0`, so the criterion tends to 0 as X -> 0
/// (tests/paper_chen2001_corollary3_8.rs). What holds, and is tested, is the minimum over
/// rank-r PSD X with `range(X) = range(Q) = range(B^T)`, which is the range of this X.
///
/// # Errors
/// As [`spde`] for `A`; [`IdentifyError::RankDeficient`] for `B` only when `B` has rank 0.
pub fn spde_rank_deficient(gram: &Gram) -> Result<SpdeEstimate, IdentifyError> {
    let p = prepare(gram)?;
    let sv_b = gram_singular_values(&p.eig_q.values);
    if numerical_rank(&sv_b, rank_tolerance(p.n)) == 0 {
        return Err(rank_error("B", sv_b, p.n, "; B carries no signal"));
    }
    spde_core(&p)
}

fn spde_core(p: &Prepared) -> Result<SpdeEstimate, IdentifyError> {
    let n = p.n;
    let u = &p.eig_p.vectors;
    let sigma_p: Vec<f64> = p.eig_p.values.iter().map(|l| l.sqrt()).collect();
    // Q~ = Sigma_P U_P^T Q U_P Sigma_P (3.13) = M^T M with M = Lq^T U_P Sigma_P and
    // Q = Lq Lq^T (Lq = U_Q Lambda_Q^1/2). The SVD M = Y S V^T gives U_Q~ = V and
    // Sigma_Q~ = S without forming Q~, whose condition number is cond(P) cond(Q): forming it
    // would square the conditioning and lose the small part of Sigma_Q~.
    let mut w = u.clone();
    for (c, s) in sigma_p.iter().enumerate() {
        for r in 0..n {
            w[(r, c)] *= s;
        }
    }
    let mut lq = p.eig_q.vectors.clone();
    for (c, l) in p.eig_q.values.iter().enumerate() {
        let s = l.max(0.0).sqrt();
        for r in 0..n {
            lq[(r, c)] *= s;
        }
    }
    let mm = lq.transpose() * w;
    let (sv, vmat) = jacobi_svd(mm)?;
    // Singular values descending; keep the `rank` largest (rank of Q = rank of Q~).
    let rank = numerical_rank(&gram_singular_values(&p.eig_q.values), rank_tolerance(n));
    let mut order: Vec<usize> = (0..n).collect();
    order.sort_by(|&i, &j| sv[j].total_cmp(&sv[i]));
    let sigma_q: Vec<f64> = order
        .iter()
        .enumerate()
        .map(|(k, &i)| if k < rank { sv[i] } else { 0.0 })
        .collect();
    // X = Z diag(Sigma_Q~) Z^T with Z = U_P Sigma_P^-1 U_Q~ (3.11).
    let mut zp = u.clone();
    for (c, s) in sigma_p.iter().enumerate() {
        for r in 0..n {
            zp[(r, c)] /= s;
        }
    }
    let vq = DMatrix::from_fn(n, n, |r, k| vmat[(r, order[k])]);
    let z = zp * vq;
    let mut zs = z.clone();
    for (c, s) in sigma_q.iter().enumerate() {
        for r in 0..n {
            zs[(r, c)] *= s;
        }
    }
    let x = zs * z.transpose();
    let x = (&x + x.transpose()) * 0.5;
    let sum_sq: f64 = sigma_q.iter().sum();
    Ok(SpdeEstimate {
        diagnostics: diagnostics(p, &x)?,
        area_minimum: 2.0 * (sum_sq - p.m.atb.trace()),
        rank,
        sigma_q,
        x,
    })
}

/// Singular values and right singular vectors (columns of `V`) of a square matrix by one-sided
/// (Hestenes) Jacobi rotations: `M V = U diag(s)`. Jacobi computes small singular values to
/// high relative accuracy when `M` is a scaled well-conditioned matrix, which the
/// bidiagonalizing SVD does not (it lost 30% of the small singular values of a graded
/// `M = Lq^T U_P Sigma_P` with condition 1e9 in testing).
fn jacobi_svd(mut g: DMatrix<f64>) -> Result<(Vec<f64>, DMatrix<f64>), IdentifyError> {
    let n = g.ncols();
    let rows = g.nrows();
    let mut v = DMatrix::<f64>::identity(n, n);
    const MAX_SWEEPS: usize = 100;
    let tol = f64::EPSILON * (rows as f64);
    // Columns below this squared norm are numerically zero (rank-deficient M): leave them.
    let negligible = (f64::EPSILON * g.norm()).powi(2);
    for _ in 0..MAX_SWEEPS {
        let mut rotated = false;
        for pcol in 0..n {
            for qcol in pcol + 1..n {
                let alpha = g.column(pcol).norm_squared();
                let beta = g.column(qcol).norm_squared();
                let gamma = g.column(pcol).dot(&g.column(qcol));
                if gamma == 0.0
                    || alpha.min(beta) <= negligible
                    || gamma.abs() <= tol * (alpha * beta).sqrt()
                {
                    continue;
                }
                rotated = true;
                let zeta = (beta - alpha) / (2.0 * gamma);
                let t = zeta.signum() / (zeta.abs() + (1.0 + zeta * zeta).sqrt());
                let c = 1.0 / (1.0 + t * t).sqrt();
                let s = c * t;
                for r in 0..rows {
                    let (gp, gq) = (g[(r, pcol)], g[(r, qcol)]);
                    g[(r, pcol)] = c * gp - s * gq;
                    g[(r, qcol)] = s * gp + c * gq;
                }
                for r in 0..n {
                    let (vp, vq) = (v[(r, pcol)], v[(r, qcol)]);
                    v[(r, pcol)] = c * vp - s * vq;
                    v[(r, qcol)] = s * vp + c * vq;
                }
            }
        }
        if !rotated {
            let sv = (0..n).map(|c| g.column(c).norm()).collect();
            return Ok((sv, v));
        }
    }
    Err(IdentifyError::NoConvergence {
        what: "M = Lq^T U_P Sigma_P (Jacobi SVD)",
        max_iter: MAX_SWEEPS,
    })
}
