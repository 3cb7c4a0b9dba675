//! Property tests of invariants (proptest).

mod foundation;
mod lti_norm_scaling;
mod prioritized;
mod spde;
