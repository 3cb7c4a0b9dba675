//! Small input tables of single verbs: the priority weights of `flexhex prioritize
//! --weights` (TOML), the manufacturing spread of `flexhex tolerance --spread` (TOML) and the
//! numeric CSV profiles of `flexhex mvs` (`--spectrum-csv`, trajectories).

use crate::error::{Error, Result};
use flexhex::scenario::prioritize::Weights;
use flexhex::scenario::tolerance::Spread;
use nalgebra::DMatrix;
use std::path::Path;

#[derive(serde::Deserialize)]
#[serde(deny_unknown_fields)]
struct WeightsFile {
    w1: Option<Vec<Vec<f64>>>,
    w2: Option<Vec<Vec<f64>>>,
}

fn matrix_from_rows(field: &str, rows: &[Vec<f64>], path: &str) -> Result<DMatrix<f64>> {
    let n = rows.len();
    for (i, r) in rows.iter().enumerate() {
        if r.len() != n {
            return Err(Error::input(format!(
                "{path}: {field} row {} has {} entries, the matrix must be square {n}x{n}",
                i + 1,
                r.len()
            )));
        }
        for (j, v) in r.iter().enumerate() {
            if !v.is_finite() {
                return Err(Error::input(format!(
                    "{path}: {field} row {} column {} is {v}, must be finite",
                    i + 1,
                    j + 1
                )));
            }
        }
    }
    Ok(DMatrix::from_fn(n, n, |i, j| rows[i][j]))
}

/// The `--spread` of `flexhex tolerance`: `typical` ([`Spread::typical`]) or a TOML file of
/// the [`Spread`] fields (standard deviations; every key optional, default 0; unknown keys
/// refused), checked ([`Spread::check`]).
///
/// # Errors
/// [`Error::Input`] naming the unreadable file, the unknown or malformed key, or the field
/// and its bad value.
pub fn load_spread(spec: &str) -> Result<Spread> {
    if spec == "typical" {
        return Ok(Spread::typical());
    }
    let text = std::fs::read_to_string(spec).map_err(|e| {
        Error::input(format!(
            "--spread {spec}: {e} (give `typical` or a TOML file)"
        ))
    })?;
    let s: Spread = toml::from_str(&text)
        .map_err(|e| Error::input(format!("--spread {spec}: {}", e.message())))?;
    s.check()
        .map_err(|e| Error::input(format!("{spec}: {e}")))?;
    Ok(s)
}

/// Read the `--weights` TOML of `flexhex prioritize`: optional square matrices `w1`, `w2`
/// (rows; every entry finite).
///
/// # Errors
/// [`Error::Input`] for an unreadable file, an unknown key, a non-square or non-finite matrix.
pub fn load_weights(path: &std::path::Path) -> Result<Weights> {
    let shown = path.display().to_string();
    let text = std::fs::read_to_string(path)
        .map_err(|e| Error::input(format!("--weights {shown}: cannot read: {e}")))?;
    let file: WeightsFile =
        toml::from_str(&text).map_err(|e| Error::input(format!("--weights {shown}: {e}")))?;
    Ok(Weights {
        w1: file
            .w1
            .map(|r| matrix_from_rows("w1", &r, &shown))
            .transpose()?,
        w2: file
            .w2
            .map(|r| matrix_from_rows("w2", &r, &shown))
            .transpose()?,
    })
}

fn parse_f(s: &str, what: &str, row: usize, col: usize) -> Result<f64> {
    let v: f64 = s.trim().parse().map_err(|_| {
        Error::input(format!(
            "{what}: row {row}, column {col}: {s:?} is not a number"
        ))
    })?;
    if !v.is_finite() {
        return Err(Error::input(format!(
            "{what}: row {row}, column {col}: {v} is not finite"
        )));
    }
    Ok(v)
}

/// Read a numeric CSV with a header and exactly `ncols` columns, the first (time) strictly
/// increasing.
///
/// # Errors
/// [`Error::Input`] naming the row and column of a malformed or non-finite cell.
pub fn read_numeric_csv(path: &Path, ncols: usize) -> Result<Vec<Vec<f64>>> {
    let what = path.display().to_string();
    let mut rdr = csv::ReaderBuilder::new()
        .has_headers(true)
        .flexible(true)
        .from_path(path)
        .map_err(|e| Error::input(format!("{what}: {e}")))?;
    let mut out = Vec::new();
    for (i, rec) in rdr.records().enumerate() {
        let rec = rec.map_err(|e| Error::input(format!("{what}: row {}: {e}", i + 1)))?;
        if rec.len() != ncols {
            return Err(Error::input(format!(
                "{what}: row {}: expected {ncols} columns, got {}",
                i + 1,
                rec.len()
            )));
        }
        let row = rec
            .iter()
            .enumerate()
            .map(|(c, s)| parse_f(s, &what, i + 1, c + 1))
            .collect::<Result<Vec<f64>>>()?;
        if let Some(prev) = out.last().map(|r: &Vec<f64>| r[0])
            && row[0] <= prev
        {
            return Err(Error::input(format!(
                "{what}: row {}: time {} does not increase (previous {prev})",
                i + 1,
                row[0]
            )));
        }
        out.push(row);
    }
    if out.is_empty() {
        return Err(Error::input(format!("{what}: no data rows")));
    }
    Ok(out)
}
