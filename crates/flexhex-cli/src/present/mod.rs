//! Presentation that needs the command line itself (the progress bar): running and writing
//! one shard of a Monte Carlo study. The writers of the results are in
//! `flexhex_io::present`.

pub mod shard;
