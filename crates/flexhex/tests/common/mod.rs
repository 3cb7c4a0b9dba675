//! Helpers shared by the library's integration tests: reading the stored references of
//! `tests/data/` (JSON numbers, vectors, matrices), running on a pool of a given size, and
//! the nonlinear plant's configuration with gravity on or off.
#![allow(dead_code)] // each test module uses a subset

use flexhex::sim::NonlinearConfig;
use nalgebra::{DMatrix, Vector3};
use serde_json::Value;

/// The JSON file `tests/data/<rel>` of the repository.
pub fn data_json(rel: &str) -> Value {
    let path = format!("{}/../../tests/data/{rel}", env!("CARGO_MANIFEST_DIR"));
    serde_json::from_str(&std::fs::read_to_string(&path).unwrap()).unwrap()
}

/// A JSON array of numbers.
pub fn floats(v: &Value) -> Vec<f64> {
    v.as_array()
        .unwrap()
        .iter()
        .map(|x| x.as_f64().unwrap())
        .collect()
}

/// A JSON array of arrays of numbers, row by row.
pub fn rows(v: &Value) -> Vec<Vec<f64>> {
    v.as_array().unwrap().iter().map(floats).collect()
}

/// A JSON array of rows as a matrix (`[]` is 0 x 0).
pub fn dmatrix(v: &Value) -> DMatrix<f64> {
    let r = rows(v);
    let nc = r.first().map_or(0, Vec::len);
    DMatrix::from_fn(r.len(), nc, |i, j| r[i][j])
}

/// `f()` on a rayon pool of `threads` threads.
pub fn on_threads<T: Send>(threads: usize, f: impl FnOnce() -> T + Send) -> T {
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()
        .unwrap();
    pool.install(f)
}

/// The default nonlinear-plant configuration with standard gravity (`-9.80665` m/s^2 along
/// z of {U}) or none.
pub fn nonlinear_config(gravity: bool) -> NonlinearConfig {
    NonlinearConfig {
        gravity_u: if gravity {
            Vector3::new(0.0, 0.0, -9.80665)
        } else {
            Vector3::zeros()
        },
        ..NonlinearConfig::default()
    }
}
