//! One module per verb of the command line.

pub mod lti;
pub mod model;
pub mod reproduce;
