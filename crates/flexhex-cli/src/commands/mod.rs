//! One module per verb of the command line.

pub mod model;
pub mod prioritize;
pub mod reproduce;
