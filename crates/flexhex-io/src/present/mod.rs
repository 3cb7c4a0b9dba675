//! Presentation of the library's results: JSON documents, CSV tables, SVG figures and
//! readable tables of the paper reproductions, the micro-vibration simulator and the
//! tolerance study (shared by the CLI verbs, `flexhex merge` and the Python package).
//! Nothing here computes physics.

pub mod calibrate_sweep;
pub mod chen2001_fig3_2;
pub mod chen2001_fig3_3;
pub mod frf_csv;
pub mod index;
pub mod mvs;
pub mod targets;
pub mod tolerance;
