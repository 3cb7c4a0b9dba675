//! Outputs of `flexhex calibrate --experiments N` (and of `flexhex merge` of its shards):
//! the library's [`flexhex::scenario::calibrate_sweep::Outcome`] as `sweep.json` (the
//! document the Python package's `flexhex.calibrate(..., experiments=N)` returns too), the
//! per-experiment figures as `sweep.csv`, and a readable table on standard output.

use crate::error::{Error, Result};
use crate::output::{to_json, write_atomic, write_json};
use flexhex::scenario::calibrate_sweep::{Distribution, Outcome, TARGET};
use std::path::Path;

/// The JSON document: `{"target": "calibrate", ...the library's result}` (fields in the
/// result's order).
#[derive(Debug, serde::Serialize)]
pub struct SweepDoc<'a> {
    /// [`TARGET`].
    pub target: &'static str,
    /// The sweep's statistics and per-experiment figures.
    #[serde(flatten)]
    pub outcome: &'a Outcome,
}

/// The document of `r` ([`SweepDoc`]).
pub fn sweep_doc(r: &Outcome) -> SweepDoc<'_> {
    SweepDoc {
        target: TARGET,
        outcome: r,
    }
}

fn cell(v: Option<f64>) -> String {
    v.map(|x| format!("{x:e}")).unwrap_or_default()
}

/// `sweep.csv`: one row per experiment: `experiment` (1-based), `seed`, the separation (dB)
/// of each decoupler, `mp_relative_error`, `design_relative_error` (empty where undefined).
pub fn sweep_csv(r: &Outcome) -> String {
    let mut s = String::from("experiment,seed");
    for d in &r.separation_db {
        s.push_str(&format!(",separation_db_{}", d.decoupler));
    }
    s.push_str(",mp_relative_error,design_relative_error\n");
    for e in &r.per_experiment {
        s.push_str(&format!("{},{}", e.index + 1, e.seed));
        for v in &e.separation_db {
            s.push_str(&format!(",{v:e}"));
        }
        s.push_str(&format!(
            ",{},{}\n",
            cell(e.mp_relative_error),
            cell(e.design_relative_error)
        ));
    }
    s
}

fn row(name: &str, d: &Distribution, scale: f64) -> String {
    format!(
        "  {name:<34} {:>9.3} {:>9.3} {:>9.3} {:>9.3} {:>9.3} {:>9.3} {:>9.3}",
        scale * d.mean,
        scale * d.std,
        scale * d.min,
        scale * d.p5,
        scale * d.p50,
        scale * d.p95,
        scale * d.max
    )
}

/// Write `sweep.json` and `sweep.csv` into `out`; print the JSON (`json`) or a table.
///
/// # Errors
/// A result that cannot be serialized, or IO ([`Error::Runtime`]).
pub fn write_outputs(out: &Path, json: bool, r: &Outcome) -> Result<()> {
    let doc = sweep_doc(r);
    let text = to_json(&doc)?;
    std::fs::create_dir_all(out)
        .map_err(|e| Error::runtime(format!("--out {}: {e}", out.display())))?;
    write_json(&out.join("sweep.json"), &doc)?;
    write_atomic(&out.join("sweep.csv"), sweep_csv(r).as_bytes())?;
    if json {
        println!("{text}");
        return Ok(());
    }
    println!(
        "calibration sweep of {}: {} experiments (seed {})",
        r.hexapod, r.experiments, r.seed
    );
    println!(
        "  {:<34} {:>9} {:>9} {:>9} {:>9} {:>9} {:>9} {:>9}",
        "", "mean", "std", "min", "p5", "p50", "p95", "max"
    );
    for d in &r.separation_db {
        println!(
            "{}",
            row(&format!("{} (dB)", d.decoupler), &d.separation_db, 1.0)
        );
    }
    if let Some(d) = &r.mp_relative_error {
        println!("{}", row("Mp relative error, identified (%)", d, 100.0));
    }
    if let Some(d) = &r.design_relative_error {
        println!("{}", row("Mp relative error, design (%)", d, 100.0));
    }
    println!("wrote {}", out.join("sweep.json").display());
    Ok(())
}
