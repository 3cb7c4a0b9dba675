//! Property tests of invariants (proptest).

mod foundation;
mod prioritized;
mod spde;
