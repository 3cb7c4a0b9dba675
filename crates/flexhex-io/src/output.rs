//! Output helpers: atomic file writes (temp file then rename) and JSON printing.
//!
//! Nothing is ever left half-written: every file goes to `NAME.tmp-PID` first and is renamed
//! into place only when complete. A multi-file output is all or nothing: a directory is
//! built whole in a sibling and swapped in ([`write_dir_atomic`]), a set of files is staged
//! and renamed together ([`Staged`]). Stale temporaries of dead processes are cleaned by the
//! next write of the same output ([`clean_stale`]); an output naming an input is refused
//! ([`refuse_same_path`]).

use crate::error::{Error, Result};
use std::io::Write;
use std::path::{Path, PathBuf};

/// Create the missing directories above `path` and say so on standard error (a typo in a
/// directory name does not pass unnoticed).
fn create_parent(path: &Path) -> Result<()> {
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
    Ok(())
}

/// Write `bytes` to `path` atomically (temp file in the same directory, then rename).
///
/// **Missing directories** (`--out no/such/dir/f`) are created, so that `--out
/// results/run1/x.json` works, and said so: a note `flexhex: note: created directory D for
/// P` goes to standard error, so a typo in a directory name does not pass unnoticed.
///
/// # Errors
/// [`Error::Runtime`] naming the path when the directory or file cannot be written.
pub fn write_atomic(path: &Path, bytes: &[u8]) -> Result<()> {
    create_parent(path)?;
    clean_stale(path);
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

/// Whether process `pid` is alive (Linux: `/proc/PID` exists). Elsewhere every process is
/// taken as alive, so nothing is ever cleaned by mistake.
fn alive(pid: u32) -> bool {
    if cfg!(target_os = "linux") {
        Path::new("/proc").join(pid.to_string()).exists()
    } else {
        true
    }
}

/// The pid of a temporary of `name`: `NAME.tmp-PID`, `NAME.old-PID` or `NAME.tmp-PID.EXT`,
/// with the kind (`"tmp"` or `"old"`).
fn temp_owner(entry: &str, name: &str) -> Option<(&'static str, u32)> {
    let rest = entry.strip_prefix(name)?.strip_prefix('.')?;
    let (kind, rest) = if let Some(r) = rest.strip_prefix("tmp-") {
        ("tmp", r)
    } else {
        ("old", rest.strip_prefix("old-")?)
    };
    let digits = rest.split('.').next()?;
    if digits.is_empty() || !digits.bytes().all(|b| b.is_ascii_digit()) {
        return None;
    }
    Some((kind, digits.parse().ok()?))
}

/// Remove the stale temporaries of `path` left by dead processes (a run killed while
/// writing): `NAME.tmp-PID` files or directories, and `NAME.old-PID`, the previous set of a
/// directory output killed between its two renames; that one is put back when `path` is
/// missing, so the old set comes back whole. Temporaries of live processes are left alone.
/// Best effort: a temporary that cannot be removed stays.
pub fn clean_stale(path: &Path) {
    let Some(name) = path.file_name().and_then(|n| n.to_str()) else {
        return;
    };
    let dir = match path.parent() {
        Some(d) if !d.as_os_str().is_empty() => d,
        _ => Path::new("."),
    };
    let Ok(entries) = std::fs::read_dir(dir) else {
        return;
    };
    let me = std::process::id();
    for e in entries.flatten() {
        let entry = e.file_name();
        let Some(entry) = entry.to_str() else {
            continue;
        };
        let Some((kind, pid)) = temp_owner(entry, name) else {
            continue;
        };
        if pid == me || alive(pid) {
            continue;
        }
        let p = dir.join(entry);
        if kind == "old" && !path.exists() && std::fs::rename(&p, path).is_ok() {
            continue;
        }
        let _ = if p.is_dir() {
            std::fs::remove_dir_all(&p)
        } else {
            std::fs::remove_file(&p)
        };
    }
}

/// Build the output directory `dir` as a whole: `build` fills a fresh temporary sibling
/// `DIR.tmp-PID`, which then replaces `dir` (`dir` -> `DIR.old-PID`, temporary -> `dir`, old
/// removed). A failed `build` removes the temporary and leaves the old set untouched; a run
/// killed at any point leaves either the complete old set or the complete new one in `dir`
/// (or, killed between the two renames, no `dir` and the old set in `DIR.old-PID`, which the
/// next run puts back before writing, see [`clean_stale`]), never a mix.
///
/// An existing `dir` must hold only files `owned` says belong to this output (a report
/// directory is replaced whole, and must not take a user's other files with it).
///
/// # Errors
/// [`Error::Input`] when `dir` is a file or holds a foreign entry (named); [`Error::Runtime`]
/// when a directory cannot be created or renamed; `build`'s errors.
pub fn write_dir_atomic<T>(
    dir: &Path,
    owned: &dyn Fn(&str) -> bool,
    build: impl FnOnce(&Path) -> Result<T>,
) -> Result<T> {
    clean_stale(dir);
    if dir.exists() {
        if !dir.is_dir() {
            return Err(Error::input(format!(
                "{} exists and is not a directory",
                dir.display()
            )));
        }
        let entries = std::fs::read_dir(dir)
            .map_err(|e| Error::runtime(format!("cannot read {}: {e}", dir.display())))?;
        for e in entries.flatten() {
            let n = e.file_name().to_string_lossy().into_owned();
            if !owned(&n) {
                return Err(Error::input(format!(
                    "{} holds {n}, which is not part of this output; the directory is replaced as a whole, so choose a new or an output-only directory",
                    dir.display()
                )));
            }
        }
    }
    let tmp = temp_path(dir);
    if tmp.exists() {
        let _ = std::fs::remove_dir_all(&tmp);
    }
    create_parent(dir)?;
    std::fs::create_dir(&tmp)
        .map_err(|e| Error::runtime(format!("cannot create {}: {e}", tmp.display())))?;
    let value = match build(&tmp) {
        Ok(v) => v,
        Err(e) => {
            let _ = std::fs::remove_dir_all(&tmp);
            return Err(e);
        }
    };
    let fail = |e: std::io::Error| Error::runtime(format!("cannot replace {}: {e}", dir.display()));
    if dir.exists() {
        let mut old = dir.as_os_str().to_os_string();
        old.push(format!(".old-{}", std::process::id()));
        let old = PathBuf::from(old);
        if let Err(e) = std::fs::rename(dir, &old) {
            let _ = std::fs::remove_dir_all(&tmp);
            return Err(fail(e));
        }
        if let Err(e) = std::fs::rename(&tmp, dir) {
            let _ = std::fs::rename(&old, dir);
            let _ = std::fs::remove_dir_all(&tmp);
            return Err(fail(e));
        }
        let _ = std::fs::remove_dir_all(&old);
    } else if let Err(e) = std::fs::rename(&tmp, dir) {
        let _ = std::fs::remove_dir_all(&tmp);
        return Err(fail(e));
    }
    Ok(value)
}

/// A set of output files written all or nothing: each file goes to a temporary sibling
/// (`NAME.tmp-PID.EXT`, the extension kept so format-by-extension writers still work), and
/// [`Staged::commit`] renames them all into place only when every one is complete. Dropped
/// without a commit (an error on the way), it removes its temporaries: a failed run leaves
/// none of the set (no `.npy` without its sidecar, no JSON without its plot).
#[derive(Debug, Default)]
pub struct Staged {
    files: Vec<(PathBuf, PathBuf)>,
}

impl Staged {
    /// An empty set.
    pub fn new() -> Self {
        Self::default()
    }

    /// The temporary path to write `path`'s content to (registered for the commit; missing
    /// directories are created as [`write_atomic`] does).
    ///
    /// # Errors
    /// [`Error::Runtime`] when the directory cannot be created.
    pub fn path(&mut self, path: &Path) -> Result<PathBuf> {
        create_parent(path)?;
        clean_stale(path);
        let mut tmp = temp_path(path).into_os_string();
        if let Some(ext) = path.extension() {
            tmp.push(".");
            tmp.push(ext);
        }
        let tmp = PathBuf::from(tmp);
        self.files.push((tmp.clone(), path.to_path_buf()));
        Ok(tmp)
    }

    /// Rename every staged file into place.
    ///
    /// # Errors
    /// [`Error::Runtime`] naming the file that could not be renamed (the files not yet
    /// renamed are removed).
    pub fn commit(mut self) -> Result<()> {
        let files = std::mem::take(&mut self.files);
        for (i, (tmp, path)) in files.iter().enumerate() {
            if let Err(e) = std::fs::rename(tmp, path) {
                for (t, _) in &files[i..] {
                    let _ = std::fs::remove_file(t);
                }
                return Err(Error::runtime(format!(
                    "cannot write {}: {e}",
                    path.display()
                )));
            }
        }
        Ok(())
    }
}

impl Drop for Staged {
    fn drop(&mut self) {
        for (tmp, _) in &self.files {
            let _ = std::fs::remove_file(tmp);
        }
    }
}

/// Refuse an output path that names an input file (`identify --data X.csv --out X.csv`
/// would overwrite the dataset): compared after resolving both (symlinks, `./`).
///
/// # Errors
/// [`Error::Input`] naming both flags and the path.
pub fn refuse_same_path(inputs: &[(&str, &Path)], outputs: &[(&str, &Path)]) -> Result<()> {
    let resolve = |p: &Path| -> Option<PathBuf> {
        if let Ok(c) = std::fs::canonicalize(p) {
            return Some(c);
        }
        let name = p.file_name()?;
        let dir = match p.parent() {
            Some(d) if !d.as_os_str().is_empty() => d,
            _ => Path::new("."),
        };
        Some(std::fs::canonicalize(dir).ok()?.join(name))
    };
    for (iflag, ip) in inputs {
        let Some(i) = resolve(ip) else { continue };
        for (oflag, op) in outputs {
            if resolve(op).is_some_and(|o| o == i) {
                return Err(Error::input(format!(
                    "{oflag} {} is the same file as {iflag} {}: refusing to overwrite an input",
                    op.display(),
                    ip.display()
                )));
            }
        }
    }
    Ok(())
}
