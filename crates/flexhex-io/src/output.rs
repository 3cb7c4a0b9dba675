//! Output helpers: atomic file writes (temp file then rename) and JSON printing.
//!
//! Nothing is ever left half-written: every file goes to `NAME.tmp-PID` first and is renamed
//! into place only when complete.

use crate::error::{Error, Result};
use std::io::Write;
use std::path::{Path, PathBuf};

/// Write `bytes` to `path` atomically (temp file in the same directory, then rename).
///
/// **Missing directories** (`--out no/such/dir/f`) are created, so that `--out
/// results/run1/x.json` works, and said so: a note `flexhex: note: created directory D for
/// P` goes to standard error, so a typo in a directory name does not pass unnoticed.
///
/// # Errors
/// [`Error::Runtime`] naming the path when the directory or file cannot be written.
pub fn write_atomic(path: &Path, bytes: &[u8]) -> Result<()> {
    if let Some(dir) = path.parent()
        && !dir.as_os_str().is_empty()
        && !dir.is_dir()
    {
        std::fs::create_dir_all(dir)
            .map_err(|e| Error::runtime(format!("cannot create {}: {e}", dir.display())))?;
        let _ = writeln!(
            std::io::stderr(),
            "flexhex: note: created directory {} for {}",
            dir.display(),
            path.display()
        );
    }
    let tmp = temp_path(path);
    let res = (|| -> std::io::Result<()> {
        let mut f = std::fs::File::create(&tmp)?;
        f.write_all(bytes)?;
        f.sync_all()?;
        std::fs::rename(&tmp, path)
    })();
    if let Err(e) = res {
        let _ = std::fs::remove_file(&tmp);
        return Err(Error::runtime(format!(
            "cannot write {}: {e}",
            path.display()
        )));
    }
    Ok(())
}

/// The temporary sibling path used by [`write_atomic`].
pub fn temp_path(path: &Path) -> PathBuf {
    let mut name = path
        .file_name()
        .map(|s| s.to_os_string())
        .unwrap_or_default();
    name.push(format!(".tmp-{}", std::process::id()));
    path.with_file_name(name)
}

/// Serialize `value` as pretty JSON.
///
/// # Errors
/// [`Error::Input`] naming the key path when a number is not finite (see
/// [`check_finite`]); [`Error::Runtime`] if serialization fails.
pub fn to_json<T: serde::Serialize>(value: &T) -> Result<String> {
    check_finite(value)?;
    serde_json::to_string_pretty(value)
        .map_err(|e| Error::runtime(format!("cannot serialize JSON: {e}")))
}

/// Write `value` as pretty JSON to `path`, atomically.
///
/// # Errors
/// As [`write_atomic`] and [`to_json`].
pub fn write_json<T: serde::Serialize>(path: &Path, value: &T) -> Result<()> {
    let mut s = to_json(value)?;
    s.push('\n');
    write_atomic(path, s.as_bytes())
}

/// A 6x6 (or any) nalgebra matrix as nested rows for JSON.
pub fn rows<R: nalgebra::Dim, C: nalgebra::Dim, S: nalgebra::RawStorage<f64, R, C>>(
    m: &nalgebra::Matrix<f64, R, C, S>,
) -> Vec<Vec<f64>> {
    (0..m.nrows())
        .map(|i| (0..m.ncols()).map(|j| m[(i, j)]).collect())
        .collect()
}

/// Whether `path` names a MAT-file output (extension `.mat`).
pub fn is_mat_path(path: &Path) -> bool {
    path.extension()
        .and_then(|e| e.to_str())
        .is_some_and(|e| e.eq_ignore_ascii_case("mat"))
}

/// Write a result document to `path`: a MAT-file (v7, compressed; the JSON keys become
/// variables, see [`crate::mat::from_json`]) when the extension is `.mat`, else pretty
/// JSON. Atomic either way.
///
/// # Errors
/// As [`write_json`] and [`crate::mat::write_file`].
pub fn write_doc<T: serde::Serialize>(path: &Path, value: &T) -> Result<()> {
    if is_mat_path(path) {
        check_finite(value)?;
        let v = serde_json::to_value(value)
            .map_err(|e| Error::runtime(format!("cannot serialize the result: {e}")))?;
        crate::mat::write_file(path, &crate::mat::from_json(&v))
    } else {
        write_json(path, value)
    }
}

/// The central finite check: refuse to write a result holding NaN or infinity (serde_json
/// would print `null`), naming its key path. The inputs drove the computation out of range,
/// so this is an input error (exit 2).
///
/// # Errors
/// [`Error::Input`] naming the key path and the value.
pub fn check_finite<T: serde::Serialize + ?Sized>(value: &T) -> Result<()> {
    crate::finite::check(value).map_err(|nf| {
        Error::input(format!(
            "result {} = {}: not finite; the inputs are out of the range this computation can represent",
            nf.path, nf.value
        ))
    })
}
