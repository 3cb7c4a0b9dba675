//! Linear time-invariant systems in state-space form.
//!
//! Continuous and discrete time are distinct types ([`StateSpace<Continuous>`],
//! [`StateSpace<Discrete>`]), not a flag. Matrices are dynamically sized (`n` states,
//! `m` inputs, `p` outputs): `x' = A x + B u`, `y = C x + D u`.
//!
//! Facets:
//!
//! | file | what |
//! | --- | --- |
//! | [`balance`] | exact diagonal (powers of two) state scaling of `[A B; C 0]`, applied by the frequency response and the norms to badly scaled systems |
//! | [`freqresp`] | `G(s)` on a frequency grid with a reusable Hessenberg workspace, singular values (sigma plot), poles, stability, DC gain |
//! | [`connect`] | series, parallel, feedback, append; the loop, sensitivity and complementary sensitivity matrices of Chen 2001 eqs. (4.1)-(4.6); internal stability |
//! | [`discretize`] | zero-order hold (matrix exponential), Tustin with optional prewarp |
//! | [`sim`] | `lsim`: discrete simulation without per-sample allocation; continuous by ZOH |
//! | [`lyap`](mod@lyap) | Sylvester, continuous and discrete Lyapunov equations (Bartels-Stewart), Gramians |
//! | [`norms`] | H2 and H-infinity (Bruinsma-Steinbuch two-step Hamiltonian method) norms, L-infinity |

use nalgebra::DMatrix;
use num_complex::Complex64;

pub mod balance;
pub mod connect;
pub mod discretize;
pub mod freqresp;
pub mod lyap;
pub mod norms;
pub mod sim;

pub use connect::LoopTransfers;
pub use freqresp::{
    Coherence, FreqRespWorkspace, FreqResponse, SigmaResponse, log_grid_hz, log_grid_rad,
    sigma_max, singular_values,
};
pub use lyap::{dlyap, lyap, solve_sylvester};
pub use norms::{HINF_DEFAULT_TOL, HinfNorm};
pub use sim::{DiscreteSimulator, LsimResult};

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
    /// Two discrete systems with different sample periods were combined.
    #[error("sample times differ: {left} s vs {right} s")]
    SampleTimeMismatch {
        /// Sample period of the first system (s).
        left: f64,
        /// Sample period of the second system (s).
        right: f64,
    },
    /// An eigenvalue computation failed.
    #[error(transparent)]
    Eigen(#[from] crate::linalg::EigError),
    /// The real Schur decomposition did not converge.
    #[error("real Schur decomposition of the {n}x{n} matrix {what} did not converge")]
    Schur {
        /// Which matrix.
        what: &'static str,
        /// Its size.
        n: usize,
    },
    /// A matrix that must be inverted is (numerically) singular.
    #[error("singular matrix: {what}")]
    Singular {
        /// Which matrix, and where (frequency, eigenvalue pair) it is singular.
        what: String,
    },
    /// The system is not stable where stability is required.
    #[error(
        "system is unstable: {measure} = {value:.6e} (must be < {bound}); use the L-infinity norm for unstable systems"
    )]
    Unstable {
        /// What was measured (`max Re(pole)` or `max |pole|`).
        measure: &'static str,
        /// Its value.
        value: f64,
        /// The stability bound (0 or 1).
        bound: f64,
    },
    /// A pole lies on the stability boundary (imaginary axis / unit circle): the norm is infinite.
    #[error(
        "pole {pole} lies on the stability boundary (distance {distance:.3e}): the norm is infinite"
    )]
    BoundaryPole {
        /// The pole.
        pole: Complex64,
        /// Its distance from the boundary.
        distance: f64,
    },
    /// The feedback interconnection is not well posed: `I + D1 D2` is singular.
    #[error("feedback not well posed: I + D1 D2 has smallest singular value {sigma_min:.3e}")]
    NotWellPosed {
        /// Smallest singular value of `I + D1 D2`.
        sigma_min: f64,
    },
    /// The continuous-time H2 norm needs `D = 0`.
    #[error("continuous-time H2 norm is infinite: D has norm {d_norm:.3e} (must be 0)")]
    NonzeroFeedthrough {
        /// Frobenius norm of `D`.
        d_norm: f64,
    },
    /// An argument is out of its range.
    #[error("invalid argument {name} = {value}: {why}")]
    InvalidArgument {
        /// Argument name.
        name: &'static str,
        /// Its value.
        value: f64,
        /// What it must satisfy.
        why: &'static str,
    },
    /// A NaN or infinite value where a finite one is needed.
    #[error("{what} is not finite ({value})")]
    NonFiniteValue {
        /// Which quantity.
        what: &'static str,
        /// The offending value.
        value: f64,
    },
    /// A logarithmic frequency grid cannot be built from its bounds and size.
    #[error("frequency grid: {why}")]
    Grid {
        /// The bounds and size given, and what they must satisfy.
        why: String,
    },
    /// An iteration did not converge.
    #[error("{what} did not converge after {iterations} iterations")]
    NoConvergence {
        /// Which iteration.
        what: &'static str,
        /// Iterations spent.
        iterations: usize,
    },
}

mod sealed {
    pub trait Sealed {}
    impl Sealed for super::Continuous {}
    impl Sealed for super::Discrete {}
}

/// A time domain: [`Continuous`] or [`Discrete`]. Sealed.
pub trait TimeDomain: sealed::Sealed + Copy + PartialEq + std::fmt::Debug {
    /// The point of the complex plane where the frequency response at `f_hz` is evaluated:
    /// `s = j 2 pi f` (continuous) or `z = exp(j 2 pi f dt)` (discrete).
    fn eval_point(&self, f_hz: f64) -> Complex64;
    /// Distance of a pole inside the stable region: `-Re(p)` (continuous) or `1 - |p|`
    /// (discrete). Positive means stable.
    fn stability_margin(&self, pole: Complex64) -> f64;
    /// `Ok` when two systems of this domain can be interconnected (same sample period).
    ///
    /// # Errors
    /// [`LtiError::SampleTimeMismatch`].
    fn check_compatible(&self, other: &Self) -> Result<(), LtiError>;
    /// Name of the stability measure for error messages.
    fn stability_measure() -> &'static str;
    /// The stability bound of that measure.
    fn stability_bound() -> f64;
    /// Convert a stability margin back to the measure (`max Re` or `max |p|`).
    fn measure_of_margin(margin: f64) -> f64;
}

impl TimeDomain for Continuous {
    fn eval_point(&self, f_hz: f64) -> Complex64 {
        Complex64::new(0.0, 2.0 * std::f64::consts::PI * f_hz)
    }
    fn stability_margin(&self, pole: Complex64) -> f64 {
        -pole.re
    }
    fn check_compatible(&self, _other: &Self) -> Result<(), LtiError> {
        Ok(())
    }
    fn stability_measure() -> &'static str {
        "max Re(pole)"
    }
    fn stability_bound() -> f64 {
        0.0
    }
    fn measure_of_margin(margin: f64) -> f64 {
        -margin
    }
}

impl TimeDomain for Discrete {
    fn eval_point(&self, f_hz: f64) -> Complex64 {
        Complex64::from_polar(1.0, 2.0 * std::f64::consts::PI * f_hz * self.dt)
    }
    fn stability_margin(&self, pole: Complex64) -> f64 {
        1.0 - pole.norm()
    }
    fn check_compatible(&self, other: &Self) -> Result<(), LtiError> {
        let tol = 1e-12 * self.dt.abs().max(other.dt.abs());
        if (self.dt - other.dt).abs() > tol {
            return Err(LtiError::SampleTimeMismatch {
                left: self.dt,
                right: other.dt,
            });
        }
        Ok(())
    }
    fn stability_measure() -> &'static str {
        "max |pole|"
    }
    fn stability_bound() -> f64 {
        1.0
    }
    fn measure_of_margin(margin: f64) -> f64 {
        1.0 - margin
    }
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

impl<T: TimeDomain> StateSpace<T> {
    /// A system in the time domain `time` from its four matrices (generic form of the
    /// `new` constructors).
    ///
    /// # Errors
    /// [`LtiError::Shape`], [`LtiError::NonFinite`].
    pub fn from_parts(
        a: DMatrix<f64>,
        b: DMatrix<f64>,
        c: DMatrix<f64>,
        d: DMatrix<f64>,
        time: T,
    ) -> Result<Self, LtiError> {
        check_shapes(&a, &b, &c, &d)?;
        Ok(Self { a, b, c, d, time })
    }

    /// A static gain `y = D u` (no states) in the time domain `time`.
    ///
    /// # Errors
    /// [`LtiError::NonFinite`] on NaN/inf in `d`.
    pub fn gain(d: DMatrix<f64>, time: T) -> Result<Self, LtiError> {
        let (p, m) = d.shape();
        Self::from_parts(
            DMatrix::zeros(0, 0),
            DMatrix::zeros(0, m),
            DMatrix::zeros(p, 0),
            d,
            time,
        )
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
