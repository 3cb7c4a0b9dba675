//! Identification of a symmetric positive definite matrix from imperfect measurements:
//! the general problem `A X ~ B` (Chen 2001 eq. (3.1)) with rows = samples, and its use for
//! the joint-space mass-inertia matrix (Chen & McInroy Sec. IV: `A` = strut-axis payload
//! accelerations (m/s^2), `B` = base forces (N), `X = Mp` (kg); the paper's `F = Mp P` is
//! the same with `P = A^T`, `F = B^T`).
//!
//! Data enter through a [`Gram`] accumulator (one sample at a time, constant memory, or
//! whole matrices); every estimator works on the Grams alone:
//!
//! | estimator | criterion | source |
//! | --- | --- | --- |
//! | [`ols`] | `min ||A X - B||_F`, X unconstrained (+ symmetric part) | normal equations |
//! | [`symmetric_procrustes`] | `min ||A X - B||_F`, X symmetric ("LS" in Chen 2001 Sec. 3.4) | Higham 1988; Chen & McInroy Sec. IV |
//! | [`spde`] | area criterion `min ||A Y - B Y^-T||_F^2`, `X = Y Y^T` SPD | Chen 2001 eq. (3.11); Chen & McInroy eq. (16) |
//! | [`spde_rank_deficient`] | the same with `X^+`, `B` of rank r | Chen 2001 Corollary 3.8 |
//!
//! Each returns a named struct with the estimate and [`Diagnostics`] (samples, condition
//! numbers of `A^T A` and `B^T B`, residual `||A X - B||_F`, area criterion, eigenvalues).
//! [`uncertainty`] gives batch-means standard errors per entry from independent segments of
//! the record. [`monte_carlo`] runs seeded, thread-count-independent experiments for comparing them.
//!
//! The Gram formulation squares the conditioning: `cond(A^T A) = cond(A)^2`. Data matrices
//! whose singular values fall below `sqrt(n eps)` of the largest ([`rank_tolerance`]) are
//! rank deficient here.

mod error;
mod estimate;
mod gram;
pub mod monte_carlo;
pub mod uncertainty;

pub use error::IdentifyError;
pub use estimate::{
    Diagnostics, MAX_ITER, OlsEstimate, ProcrustesEstimate, SpdeEstimate, ols, rank_tolerance,
    spde, spde_rank_deficient, symmetric_procrustes,
};
pub use gram::{Gram, GramMatrices};
pub use uncertainty::{SegmentedGram, StandardErrors};
