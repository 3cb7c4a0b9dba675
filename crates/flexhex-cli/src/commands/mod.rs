//! One module per verb of the command line.

pub mod identify;
pub mod model;
pub mod reproduce;
