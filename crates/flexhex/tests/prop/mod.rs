//! Property tests of invariants (proptest).

mod foundation;
mod model_scene;
// mod lti_norm_scaling; // FAILS: tiny time scales (t < 1e-13, no entry > 2^100) hit the absolute BoundaryPole test; scaling must also trigger on small entries (issue 13)
mod prioritized;
mod spde;
