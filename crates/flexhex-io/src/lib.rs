//! `flexhex-io`: everything flexhex reads and writes, shared by the command line
//! (`flexhex-cli`) and the Python package (`flexhex-py`).
//!
//! The library `flexhex` computes and never touches a file; this crate turns its inputs and
//! results into files and back:
//!
//! | module | reads | writes |
//! |---|---|---|
//! | [`config`] | hexapod TOML, presets | hexapod TOML |
//! | [`dataset`] | recordings: CSV, NPY (+ sidecar), MAT | CSV, NPY |
//! | [`design_file`] | the controller design file (TOML) | |
//! | [`mat`] | MAT v5/v6/v7 (numeric, char, cell, struct, zlib) | MAT v7 |
//! | [`output`], [`finite`] | | atomic files, JSON (every number checked finite) |
//! | [`fmu`], [`csource`] | | FMI 2.0 source FMUs, the reference C99 controller step |
//! | [`calibrate_report`] | | the calibration's `summary.json` and HTML report |
//! | [`present`] | | the reproductions' JSON/CSV/SVG, index pages, mvs and tolerance tables |
//! | [`plot`], [`report`] | | SVG figures, self-contained HTML reports |
//! | [`tables`] | prioritize weights (TOML), tolerance spread (TOML), mvs profiles (CSV) | |
//! | [`view3d`] | | the 3-D hexapod view with animated mode shapes (HTML) |
//!
//! Every error is an [`error::Error`]: `Input` (the user's file or value is wrong; the
//! message names the field, the row or key, and the value; exit status 2 in the CLI) or
//! `Runtime` (the run failed writing; exit 1). Writers are atomic: a failed write leaves
//! the previous file untouched.
#![deny(missing_docs)]
#![warn(clippy::unwrap_used, clippy::expect_used)]
#![cfg_attr(test, allow(clippy::unwrap_used, clippy::expect_used))]
// `!(x > 0.0)` is used on purpose: it also rejects NaN.
#![allow(clippy::neg_cmp_op_on_partial_ord)]

pub mod calibrate_report;
pub mod config;
pub mod csource;
pub mod dataset;
pub mod design_file;
pub mod error;
pub mod finite;
pub mod fmu;
pub mod mat;
pub mod numcsv;
pub mod output;
pub mod plot;
pub mod present;
pub mod report;
pub mod tables;
pub mod view3d;
