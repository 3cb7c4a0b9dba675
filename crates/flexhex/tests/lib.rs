//! The integration tests of `flexhex`, one binary: `cargo test -p flexhex --test lib`.
//! Test files are `<kind>/<area>_<what>.rs`; see each kind's mod.rs.
#![allow(clippy::needless_range_loop)]

mod behaviour;
mod common;
mod control_common;
mod identify_common;
mod paper;
mod prop;
mod xcheck;
