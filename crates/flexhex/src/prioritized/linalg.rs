//! Dense linear-algebra helpers for Chapter 5: pseudo-inverse, orthonormal null-space basis
//! (the "tilde" annihilator of Chen 2001 Sec. 5.1), numerical rank and condition number.
//!
//! All of them accept empty matrices (zero rows or columns), which arise naturally: a
//! serial manipulator has no constraint rows, a task with no secondary DOF has an empty
//! `J_s`, a nonredundant `J_m` has an empty null space.

use super::error::{PrioritizedError, Result};
use nalgebra::{DMatrix, DVector};

/// Relative tolerance for numerical rank: a singular value counts as zero when it is at
/// most `RANK_RTOL` times the largest singular value of the same matrix.
pub const RANK_RTOL: f64 = 1e-10;

const SVD_MAX_ITER: usize = 10_000;

/// A full singular value decomposition `G = U diag(s) V^T` with `s` sorted descending,
/// `U` (`r x min(r, c)`) thin and `V` (`c x c`) complete.
#[derive(Debug, Clone)]
pub struct FullSvd {
    /// Left singular vectors, `r x min(r, c)`.
    pub u: DMatrix<f64>,
    /// Singular values, descending, length `min(r, c)`.
    pub s: DVector<f64>,
    /// Right singular vectors, `c x c` (all of them, including a null-space basis).
    pub v: DMatrix<f64>,
}

/// Check that every entry of `g` is finite.
///
/// # Errors
/// [`PrioritizedError::NonFinite`] naming `what` and the entry.
pub fn check_finite(what: &'static str, g: &DMatrix<f64>) -> Result<()> {
    for j in 0..g.ncols() {
        for i in 0..g.nrows() {
            let value = g[(i, j)];
            if !value.is_finite() {
                return Err(PrioritizedError::NonFinite {
                    what,
                    row: i,
                    col: j,
                    value,
                });
            }
        }
    }
    Ok(())
}

/// The full SVD of `g` (`r x c`); `v` is complete (`c x c`) even when `r < c` (computed
/// on `g` padded with zero rows).
///
/// # Errors
/// [`PrioritizedError::NonFinite`], [`PrioritizedError::SvdFailed`].
pub fn full_svd(what: &'static str, g: &DMatrix<f64>) -> Result<FullSvd> {
    check_finite(what, g)?;
    let (r, c) = g.shape();
    let k = r.min(c);
    if r == 0 || c == 0 {
        return Ok(FullSvd {
            u: DMatrix::zeros(r, 0),
            s: DVector::zeros(0),
            v: DMatrix::identity(c, c),
        });
    }
    let padded = if r < c {
        let mut p = DMatrix::zeros(c, c);
        p.view_mut((0, 0), (r, c)).copy_from(g);
        p
    } else {
        g.clone()
    };
    let svd = nalgebra::SVD::try_new(padded, true, true, f64::EPSILON, SVD_MAX_ITER).ok_or(
        PrioritizedError::SvdFailed {
            what,
            rows: r,
            cols: c,
        },
    )?;
    let (Some(u), Some(v_t)) = (svd.u, svd.v_t) else {
        return Err(PrioritizedError::SvdFailed {
            what,
            rows: r,
            cols: c,
        });
    };
    // For the padded case the leading r columns of U carry the nonzero rows.
    let u = u.view((0, 0), (r, k)).into_owned();
    let s = svd.singular_values.rows(0, k).into_owned();
    Ok(FullSvd {
        u,
        s,
        v: v_t.transpose(),
    })
}

fn rank_of(s: &DVector<f64>, rtol: f64) -> usize {
    let smax = s.iter().copied().fold(0.0_f64, f64::max);
    if smax == 0.0 {
        return 0;
    }
    s.iter().filter(|&&x| x > rtol * smax).count()
}

/// Numerical rank of `g` with the relative tolerance [`RANK_RTOL`].
///
/// # Errors
/// As [`full_svd`].
pub fn rank(what: &'static str, g: &DMatrix<f64>) -> Result<usize> {
    Ok(rank_of(&full_svd(what, g)?.s, RANK_RTOL))
}

/// Singular values of `g`, descending (length `min(r, c)`), from [`full_svd`] (crate-private:
/// the public one is [`crate::lti::singular_values`]).
///
/// # Errors
/// As [`full_svd`].
pub(crate) fn singular_values(what: &'static str, g: &DMatrix<f64>) -> Result<DVector<f64>> {
    Ok(full_svd(what, g)?.s)
}

/// Moore-Penrose pseudo-inverse `G^+` (`c x r`), singular values below
/// `RANK_RTOL * sigma_max` treated as zero.
///
/// # Errors
/// As [`full_svd`].
pub fn pinv(what: &'static str, g: &DMatrix<f64>) -> Result<DMatrix<f64>> {
    let (r, c) = g.shape();
    let svd = full_svd(what, g)?;
    let rk = rank_of(&svd.s, RANK_RTOL);
    let mut out = DMatrix::zeros(c, r);
    for i in 0..rk {
        let vi = svd.v.column(i);
        let ui = svd.u.column(i);
        out += (vi * ui.transpose()) / svd.s[i];
    }
    Ok(out)
}

/// An orthonormal basis of `null(G)` (`c x (c - rank)`): the annihilator written
/// `G~` in Chen 2001 Sec. 5.1 (`G G~ = 0`). A matrix with no rows has the identity as
/// null-space basis; a full-column-rank matrix has an empty (`c x 0`) one.
///
/// # Errors
/// As [`full_svd`].
pub fn null_space(what: &'static str, g: &DMatrix<f64>) -> Result<DMatrix<f64>> {
    let c = g.ncols();
    let svd = full_svd(what, g)?;
    let rk = rank_of(&svd.s, RANK_RTOL);
    Ok(svd.v.columns(rk, c - rk).into_owned())
}

/// 2-norm condition number `sigma_max / sigma_min` over the `min(r, c)` singular values
/// (infinite when the matrix is rank deficient, 1 for an empty matrix).
///
/// # Errors
/// As [`full_svd`].
pub fn condition_number(what: &'static str, g: &DMatrix<f64>) -> Result<f64> {
    let s = singular_values(what, g)?;
    if s.is_empty() {
        return Ok(1.0);
    }
    let smax = s[0];
    let smin = s[s.len() - 1];
    if smin <= RANK_RTOL * smax || smin == 0.0 {
        Ok(f64::INFINITY)
    } else {
        Ok(smax / smin)
    }
}

/// Stack `a` over `b` (equal column counts).
pub(crate) fn vstack(a: &DMatrix<f64>, b: &DMatrix<f64>) -> DMatrix<f64> {
    let c = a.ncols().max(b.ncols());
    let mut out = DMatrix::zeros(a.nrows() + b.nrows(), c);
    out.view_mut((0, 0), a.shape()).copy_from(a);
    out.view_mut((a.nrows(), 0), b.shape()).copy_from(b);
    out
}

/// Block-diagonal `diag(a, b)`.
pub(crate) fn block_diag(a: &DMatrix<f64>, b: &DMatrix<f64>) -> DMatrix<f64> {
    let mut out = DMatrix::zeros(a.nrows() + b.nrows(), a.ncols() + b.ncols());
    out.view_mut((0, 0), a.shape()).copy_from(a);
    out.view_mut((a.nrows(), a.ncols()), b.shape()).copy_from(b);
    out
}

/// The columns `cols` of `g`, in that order.
pub(crate) fn select_columns(g: &DMatrix<f64>, cols: &[usize]) -> DMatrix<f64> {
    DMatrix::from_fn(g.nrows(), cols.len(), |i, j| g[(i, cols[j])])
}
