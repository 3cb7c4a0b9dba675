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

/// Read a numeric CSV with a header and exactly `ncols` columns, the first (time) strictly
/// increasing, through the one CSV front end ([`crate::numcsv`]: BOM, quotes, comments,
/// physical line numbers). A `# rate_hz` comment is refused: the time column gives the times.
///
/// # Errors
/// [`Error::Input`] naming the row, line and column of a malformed or non-finite cell.
pub fn read_numeric_csv(path: &Path, ncols: usize) -> Result<Vec<Vec<f64>>> {
    let what = path.display().to_string();
    let table = crate::numcsv::Table::open(path, what.clone())?;
    if table.rate_hz.is_some() {
        return Err(Error::input(format!(
            "{what}: a rate_hz comment is not used here (the first column is the time): remove it"
        )));
    }
    if table.names.len() != ncols {
        return Err(Error::input(format!(
            "{what}: line {} (header): expected {ncols} columns, got {}",
            table.header_line,
            table.names.len()
        )));
    }
    let mut out: Vec<Vec<f64>> = Vec::new();
    table.for_each_row(&vec![true; ncols], 1, |r| {
        if let Some((c, v)) = r.values.iter().enumerate().find(|(_, v)| !v.is_finite()) {
            return Err(Error::input(format!(
                "{what}: row {} (line {}), column {}: {v} is not finite",
                r.row,
                r.line,
                c + 1
            )));
        }
        let t = r.values.first().copied().unwrap_or(f64::NAN);
        if let Some(prev) = out.last().and_then(|p| p.first()).copied()
            && t <= prev
        {
            return Err(Error::input(format!(
                "{what}: row {} (line {}): time {t} does not increase (previous {prev})",
                r.row, r.line
            )));
        }
        out.push(r.values.to_vec());
        Ok(())
    })?;
    if out.is_empty() {
        return Err(Error::input(format!("{what}: no data rows")));
    }
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn numeric_csv_takes_bom_quotes_comments_and_refuses_a_rate_comment() {
        let dir = tempfile::tempdir().unwrap();
        let p = dir.path().join("t.csv");
        std::fs::write(&p, "\u{feff}# profile\nt,x\n0,\"1.5\"\n# mid\n0.5, 2\n").unwrap();
        assert_eq!(
            read_numeric_csv(&p, 2).unwrap(),
            vec![vec![0.0, 1.5], vec![0.5, 2.0]]
        );
        std::fs::write(&p, "t,x\n0,1\n0,2\n").unwrap();
        let e = read_numeric_csv(&p, 2).unwrap_err().to_string();
        assert!(
            e.contains("row 2 (line 3)") && e.contains("does not increase"),
            "{e}"
        );
        std::fs::write(&p, "# rate_hz=10\nt,x\n0,1\n").unwrap();
        let e = read_numeric_csv(&p, 2).unwrap_err().to_string();
        assert!(e.contains("rate_hz"), "{e}");
    }
}
