//! One module per verb of the command line.

pub mod decouple;
pub mod model;
pub mod mvs;
pub mod reproduce;
