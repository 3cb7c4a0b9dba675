//! The error type of the identification module.

/// Why an identification failed: the data cannot determine the estimate.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum IdentifyError {
    /// The matrix size n must be at least 1.
    #[error("identify: matrix size n must be at least 1, got {n}")]
    ZeroSize {
        /// The size given.
        n: usize,
    },
    /// A sample row or a data matrix does not have the expected number of columns.
    #[error("identify: {what} has {got} columns, expected {expected}")]
    ShapeMismatch {
        /// Which quantity (`A row`, `B row`, `A`, `B`, `Gram`).
        what: &'static str,
        /// Its number of columns (or rows, for row counts).
        got: usize,
        /// The expected number.
        expected: usize,
    },
    /// A data value is NaN or infinite.
    #[error(
        "identify: non-finite value {value} in {matrix} at sample {sample} (0-based), column {column} (0-based)"
    )]
    NonFinite {
        /// `A` or `B`.
        matrix: &'static str,
        /// The 0-based sample (row) index.
        sample: u64,
        /// The 0-based column index.
        column: usize,
        /// The offending value.
        value: f64,
    },
    /// Fewer samples than unknowns per column: A^T A (or B^T B) cannot have full rank.
    #[error("identify: too few samples: {samples}, at least {needed} (= n) are needed")]
    TooFewSamples {
        /// Samples accumulated.
        samples: u64,
        /// The minimum (n).
        needed: u64,
    },
    /// A data matrix lost rank: the estimate does not exist (A) or is not positive definite (B).
    #[error(
        "identify: {matrix} is rank deficient (numerical rank {rank} of {n}): singular values {singular_values:?}, smallest/largest {ratio:.3e} <= tolerance {tolerance:.3e}{hint}"
    )]
    RankDeficient {
        /// `A` or `B`.
        matrix: &'static str,
        /// Numerical rank.
        rank: usize,
        /// Full rank n.
        n: usize,
        /// Singular values of the data matrix (square roots of the Gram eigenvalues), descending.
        singular_values: Vec<f64>,
        /// Smallest over largest singular value.
        ratio: f64,
        /// The relative threshold below which a singular value counts as zero.
        tolerance: f64,
        /// A suggestion (may be empty).
        hint: &'static str,
    },
    /// A Gram sum overflowed: every sample is finite, but the products or their sum exceed
    /// the double range (data of magnitude above about 1e154, or fewer with many samples).
    /// Not a rank loss: the data are too large to square, rescale them (other units).
    #[error(
        "identify: the Gram {gram} overflows the double range (entry [{row}][{column}] = {value}): the data are too large in magnitude to square (products of values above about 1e154 overflow); rescale them (e.g. other units)"
    )]
    GramOverflow {
        /// `A^T A`, `B^T B` or `A^T B`.
        gram: &'static str,
        /// 0-based row of the first non-finite entry.
        row: usize,
        /// 0-based column of that entry.
        column: usize,
        /// Its value (inf or NaN).
        value: f64,
    },
    /// A symmetric eigen decomposition did not converge in the iteration limit.
    #[error("identify: eigen decomposition of {what} did not converge in {max_iter} iterations")]
    NoConvergence {
        /// Which matrix.
        what: &'static str,
        /// The iteration limit.
        max_iter: usize,
    },
}
