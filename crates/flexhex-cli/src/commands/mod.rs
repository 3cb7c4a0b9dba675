//! One module per verb of the command line.

pub mod calibrate;
pub mod cartesian;
pub mod control;
pub mod decouple;
pub mod excite;
pub mod fmu;
pub mod frf;
pub mod identify;
pub mod init;
pub mod lti;
pub mod merge;
pub mod model;
pub mod mvs;
pub mod prioritize;
pub mod psd;
pub mod reproduce;
pub mod simulate;
pub mod stroke;
pub mod tolerance;
