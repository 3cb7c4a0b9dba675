//! The integration tests of `flexhex-cli`, one binary: `cargo test -p flexhex-cli --test lib`.
//! Test files are `<kind>/<area>_<what>.rs`; see each kind's mod.rs.
#![allow(clippy::needless_range_loop)]

mod cli;
mod common;
