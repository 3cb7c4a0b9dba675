//! Property tests of invariants (proptest).

mod foundation;
mod frf_streaming;
mod linalg_hamiltonian_vs_eig;
mod lti_norm_scaling;
mod model_scene;
mod prioritized;
mod spde;
