//! Dense linear-algebra kernels that nalgebra does not provide in the form the `lti` module
//! needs: eigenvalues of a general real matrix with an iteration limit and balancing
//! ([`eig`]), and of a Hamiltonian matrix by Van Loan's square-reduced method
//! ([`hamiltonian`]).

pub mod eig;
pub mod hamiltonian;

pub use eig::{EigError, EigenvalueWorkspace, eigenvalues};
pub use hamiltonian::HamiltonianWorkspace;
