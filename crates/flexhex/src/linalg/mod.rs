//! Dense linear-algebra kernels that nalgebra does not provide in the form the `lti` module
//! needs: eigenvalues of a general real matrix with an iteration limit and balancing
//! ([`eig`]).

pub mod eig;

pub use eig::{EigError, EigenvalueWorkspace, eigenvalues};
