//! Linear time-invariant systems in state-space form.
//!
//! Continuous and discrete time are distinct types ([`StateSpace<Continuous>`],
//! [`StateSpace<Discrete>`]), not a flag. Matrices are dynamically sized (`n` states,
//! `m` inputs, `p` outputs): `x' = A x + B u`, `y = C x + D u`.

use nalgebra::DMatrix;

/// Errors of the `lti` module.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum LtiError {
    /// The four matrices do not have consistent shapes.
    #[error("state-space shapes inconsistent: {what}")]
    Shape {
        /// Which shape relation failed, with the offending sizes.
        what: String,
    },
    /// A matrix holds NaN or infinity.
    #[error("state-space matrix {matrix} has a non-finite entry at ({row}, {col})")]
    NonFinite {
        /// Which matrix (`a`, `b`, `c`, `d`).
        matrix: &'static str,
        /// Row of the entry (0-based).
        row: usize,
        /// Column of the entry (0-based).
        col: usize,
    },
    /// The sample time of a discrete system is not positive and finite.
    #[error("sample time dt must be positive and finite, got {0}")]
    SampleTime(f64),
}

/// Marker: continuous time (`s` domain).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Continuous;

/// Marker: discrete time with sample period `dt` (s).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Discrete {
    /// Sample period (s).
    pub dt: f64,
}

/// A state-space system `(A, B, C, D)` in the time domain `T` ([`Continuous`] or [`Discrete`]).
#[derive(Debug, Clone, PartialEq)]
pub struct StateSpace<T> {
    /// State matrix, n x n.
    pub a: DMatrix<f64>,
    /// Input matrix, n x m.
    pub b: DMatrix<f64>,
    /// Output matrix, p x n.
    pub c: DMatrix<f64>,
    /// Feedthrough matrix, p x m.
    pub d: DMatrix<f64>,
    /// Time domain (and sample period for discrete systems).
    pub time: T,
}

fn check_finite(name: &'static str, m: &DMatrix<f64>) -> Result<(), LtiError> {
    for j in 0..m.ncols() {
        for i in 0..m.nrows() {
            if !m[(i, j)].is_finite() {
                return Err(LtiError::NonFinite {
                    matrix: name,
                    row: i,
                    col: j,
                });
            }
        }
    }
    Ok(())
}

fn check_shapes(
    a: &DMatrix<f64>,
    b: &DMatrix<f64>,
    c: &DMatrix<f64>,
    d: &DMatrix<f64>,
) -> Result<(), LtiError> {
    let n = a.nrows();
    let shape = |what: String| Err(LtiError::Shape { what });
    if a.ncols() != n {
        return shape(format!("a is {}x{}, must be square", n, a.ncols()));
    }
    if b.nrows() != n {
        return shape(format!("b has {} rows, a has {}", b.nrows(), n));
    }
    if c.ncols() != n {
        return shape(format!("c has {} columns, a has {} rows", c.ncols(), n));
    }
    if d.nrows() != c.nrows() || d.ncols() != b.ncols() {
        return shape(format!(
            "d is {}x{}, must be {}x{} (outputs x inputs)",
            d.nrows(),
            d.ncols(),
            c.nrows(),
            b.ncols()
        ));
    }
    for (name, m) in [("a", a), ("b", b), ("c", c), ("d", d)] {
        check_finite(name, m)?;
    }
    Ok(())
}

impl<T> StateSpace<T> {
    /// Number of states n.
    pub fn nstates(&self) -> usize {
        self.a.nrows()
    }
    /// Number of inputs m.
    pub fn ninputs(&self) -> usize {
        self.b.ncols()
    }
    /// Number of outputs p.
    pub fn noutputs(&self) -> usize {
        self.c.nrows()
    }
}

impl StateSpace<Continuous> {
    /// A continuous-time system `x' = A x + B u`, `y = C x + D u`.
    ///
    /// # Errors
    /// [`LtiError::Shape`] when the shapes disagree, [`LtiError::NonFinite`] on NaN/inf.
    pub fn new(
        a: DMatrix<f64>,
        b: DMatrix<f64>,
        c: DMatrix<f64>,
        d: DMatrix<f64>,
    ) -> Result<Self, LtiError> {
        check_shapes(&a, &b, &c, &d)?;
        Ok(Self {
            a,
            b,
            c,
            d,
            time: Continuous,
        })
    }
}

impl StateSpace<Discrete> {
    /// A discrete-time system `x[k+1] = A x[k] + B u[k]`, `y[k] = C x[k] + D u[k]`
    /// with sample period `dt` (s).
    ///
    /// # Errors
    /// As [`StateSpace::<Continuous>::new`], plus [`LtiError::SampleTime`] when `dt <= 0`.
    pub fn new(
        a: DMatrix<f64>,
        b: DMatrix<f64>,
        c: DMatrix<f64>,
        d: DMatrix<f64>,
        dt: f64,
    ) -> Result<Self, LtiError> {
        if !(dt.is_finite() && dt > 0.0) {
            return Err(LtiError::SampleTime(dt));
        }
        check_shapes(&a, &b, &c, &d)?;
        Ok(Self {
            a,
            b,
            c,
            d,
            time: Discrete { dt },
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn shape_error_names_matrix() {
        let e = StateSpace::<Continuous>::new(
            DMatrix::zeros(2, 2),
            DMatrix::zeros(3, 1),
            DMatrix::zeros(1, 2),
            DMatrix::zeros(1, 1),
        )
        .unwrap_err();
        assert!(e.to_string().contains("b has 3 rows"), "{e}");
    }

    #[test]
    fn nan_is_rejected() {
        let mut a = DMatrix::zeros(1, 1);
        a[(0, 0)] = f64::NAN;
        let e = StateSpace::<Discrete>::new(
            a,
            DMatrix::zeros(1, 1),
            DMatrix::zeros(1, 1),
            DMatrix::zeros(1, 1),
            0.001,
        )
        .unwrap_err();
        assert_eq!(
            e,
            LtiError::NonFinite {
                matrix: "a",
                row: 0,
                col: 0
            }
        );
    }
}
