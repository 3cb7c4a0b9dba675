//! Yang 2016 Table 4 (Figs. 12-13): track the Table 3 spectrum on all six axes with the
//! final gains of Sec. 6.3 (`K_i = K_P = diag(6672)`, `Lambda = diag(20)`, `K_r = diag(15)`)
//! under the default reading of [`super::yang2016_gains`]: gains through the model inertia,
//! `K_r sat(r/phi)` with the balance condition `phi = K_r / (Lambda M^_ii)`, controller model
//! offset +25 %, 100 kHz controller, 2 s (last second analysed). This is
//! [`super::mvs_tracking`] with its default options.

pub use super::mvs_tracking::{Options, TrackResult, run};
