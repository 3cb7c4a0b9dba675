//! Dataset channels out of a MAT-file: the three layouts the dataset reader accepts, and
//! the `--map` channel map with its paths into the file.
//!
//! 1. **Named variables**: `time`, `fb1..fb6`, `acc1..acc6`, `fm1..fm6` as numeric vectors
//!    (row or column) of equal length; other variables are ignored.
//! 2. **A matrix and its names**: a cell array (or char matrix) `columns` of k names and one
//!    N x k (or k x N) numeric matrix, `data` if several qualify.
//! 3. **A channel map** (`--map FILE.toml`): `column = "path"` lines, e.g.
//!    `acc1 = "exp.Y(3).Data"`, `time = "exp.X.Data"`; a path is a variable name followed
//!    by `.field`, `(k)` / `(i,j)` (1-based struct-array index), `{k}` (cell index) or
//!    `(Name="text")` (the element of a struct array whose field `Name` is `text`), as
//!    dSPACE ControlDesk writes its recordings. `rate_hz = 5000` (a number) or
//!    `rate_hz = "path"` gives the sample rate.
//!
//! In layouts 1 and 2 a scalar variable `rate_hz` gives the sample rate.

use super::stream::Cursor;
use super::{Value, numel, read_file};
use crate::error::{Error, Result};
use std::path::Path;

/// Channels read from a MAT-file, in the order the dataset reader consumes them.
#[derive(Debug, Clone, PartialEq)]
pub struct Columns {
    /// Column names (`time`, `fb1`, ...).
    pub names: Vec<String>,
    /// One vector per name, all of the same length.
    pub data: Vec<Vec<f64>>,
    /// Sample rate (Hz) found in the file or the map.
    pub rate_hz: Option<f64>,
}

/// The dataset channel names a MAT variable may carry (layout 1).
fn is_channel(name: &str) -> bool {
    name == crate::dataset::TIME
        || crate::dataset::FB.contains(&name)
        || crate::dataset::ACC.contains(&name)
        || crate::dataset::FM.contains(&name)
}

/// Read the dataset channels of `path`, through the channel map `map` if given, holding
/// the whole file (the reference form of [`open`], which streams).
///
/// # Errors
/// [`Error::Input`] naming the file, the variable or map entry and what was found.
pub fn columns(path: &Path, map: Option<&Path>) -> Result<Columns> {
    let file = path.display();
    let vars =
        read_file(path).map_err(|e| Error::input(format!("dataset {file}: MAT-file: {e}")))?;
    let plan = plan(path, &vars, map)?;
    Ok(Columns {
        data: plan.chans.iter().map(Chan::values).collect(),
        names: plan.names,
        rate_hz: plan.rate_hz,
    })
}

/// Rows read per block by [`Rows::next_block`] (fewer when the file has more than 128
/// channels: a block holds at most 2^20 values).
pub const BLOCK_ROWS: usize = 8192;

/// The dataset channels of a MAT-file, read in blocks of rows ([`open`]).
pub struct Rows {
    /// Column names (`time`, `fb1`, ...).
    pub names: Vec<String>,
    /// Sample rate (Hz) found in the file or the map.
    pub rate_hz: Option<f64>,
    /// Number of rows (every channel has this many values).
    pub rows: usize,
    /// Channels read in the index pass (short arrays): (channel, values).
    mem: Vec<(usize, Vec<f64>)>,
    cursors: Vec<Cursor>,
    done: usize,
    file: String,
}

impl Rows {
    /// The next block of at most [`BLOCK_ROWS`] rows (and 2^20 values): `out[c]` gets
    /// channel `c`'s values (cleared first); returns the number of rows, 0 at the end.
    ///
    /// # Errors
    /// [`Error::Input`] when the file cannot be read (it changed since it was indexed).
    pub fn next_block(&mut self, out: &mut Vec<Vec<f64>>) -> Result<usize> {
        out.resize_with(self.names.len(), Vec::new);
        out.iter_mut().for_each(Vec::clear);
        let per = ((1usize << 20) / self.names.len().max(1)).clamp(1, BLOCK_ROWS);
        let n = per.min(self.rows - self.done);
        if n == 0 {
            return Ok(0);
        }
        for (c, v) in &self.mem {
            if let (Some(o), Some(src)) = (out.get_mut(*c), v.get(self.done..self.done + n)) {
                o.extend_from_slice(src);
            }
        }
        for cur in &mut self.cursors {
            let got = cur
                .read(n, out)
                .map_err(|e| Error::input(format!("dataset {}: MAT-file: {e}", self.file)))?;
            if got != n {
                return Err(Error::input(format!(
                    "dataset {}: MAT-file: a channel ended after {} of {} rows",
                    self.file,
                    self.done + got,
                    self.rows
                )));
            }
        }
        self.done += n;
        Ok(n)
    }
}

/// Open the dataset channels of `path` (through the channel map `map` if given) for
/// reading in blocks, in memory independent of the record length: an index pass over the
/// file's structure, then one cursor per channel (module `mat::stream`). The values, the
/// channels and every error are those of [`columns`].
///
/// # Errors
/// As [`columns`].
pub fn open(path: &Path, map: Option<&Path>) -> Result<Rows> {
    open_with(path, map, true)
}

/// [`open`], copying the located data of compressed elements to a temporary if `spill`
/// (else each cursor inflates its element again: the fallback when no temporary can be
/// made).
pub(super) fn open_with(path: &Path, map: Option<&Path>, spill: bool) -> Result<Rows> {
    let file = path.display();
    let idx = super::stream::index(path, true, spill)
        .map_err(|e| Error::input(format!("dataset {file}: MAT-file: {e}")))?;
    let plan = plan(path, &idx.vars, map)?;
    let rows = plan.chans.first().map_or(0, |c| c.count);
    let mut mem = Vec::new();
    let mut cursors: Vec<Cursor> = Vec::new();
    // strided channels (rows of a k x N matrix) share one cursor per matrix
    let mut shared: Vec<(*const Value, usize, usize)> = Vec::new(); // (matrix, stride, cursor)
    let mut pending: Vec<(usize, Chan, super::stream::Loc)> = Vec::new();
    // columns of one compressed matrix: inflated once into a temporary, read from there
    let mut temps: Vec<(*const Value, Option<std::sync::Arc<std::fs::File>>)> = Vec::new();
    let mut uses: std::collections::HashMap<*const Value, usize> = Default::default();
    for ch in plan.chans.iter().filter(|c| c.stride == 1) {
        *uses.entry(ch.v as *const Value).or_default() += 1;
    }
    for (c, ch) in plan.chans.iter().enumerate() {
        let what = || format!("channel {}", plan.names.get(c).map_or("?", String::as_str));
        let key = ch.v as *const Value;
        let shared = ch.stride == 1 && uses.get(&key).is_some_and(|&u| u > 1);
        match idx.loc(ch.v) {
            None => mem.push((c, ch.values())),
            Some(loc) if ch.stride > 1 => pending.push((c, *ch, loc)),
            Some(loc)
                if shared
                    && loc.zlib.is_some()
                    && idx.temp.is_none()
                    && temp_of(&mut temps, key, || {
                        super::stream::inflate_to_temp(path, &loc)
                    })
                    .is_some() =>
            {
                if let Some(f) = temp_of(&mut temps, key, || None) {
                    cursors.push(Cursor::open_temp(
                        &f,
                        &loc,
                        ch.start as u64,
                        ch.count as u64,
                        c,
                        what(),
                    ));
                }
            }
            Some(loc) => cursors.push(
                Cursor::open(
                    path,
                    &loc,
                    ch.start as u64,
                    1,
                    ch.count as u64,
                    vec![(c, 0)],
                    what(),
                    idx.temp.as_ref(),
                )
                .map_err(|e| Error::input(format!("dataset {file}: MAT-file: {e}")))?,
            ),
        }
    }
    type Group<'a> = (Chan<'a>, super::stream::Loc, Vec<(usize, usize)>);
    let mut groups: Vec<Group> = Vec::new();
    for (c, ch, loc) in pending {
        let key = ch.v as *const Value;
        match shared.iter().find(|(k, s, _)| *k == key && *s == ch.stride) {
            Some(&(_, _, g)) => {
                if let Some(gr) = groups.get_mut(g) {
                    gr.2.push((c, ch.start));
                }
            }
            None => {
                shared.push((key, ch.stride, groups.len()));
                groups.push((ch, loc, vec![(c, ch.start)]));
            }
        }
    }
    for (ch, loc, targets) in groups {
        cursors.push(
            Cursor::open(
                path,
                &loc,
                0,
                ch.stride,
                ch.count as u64,
                targets,
                "a k x N matrix".to_string(),
                idx.temp.as_ref(),
            )
            .map_err(|e| Error::input(format!("dataset {file}: MAT-file: {e}")))?,
        );
    }
    Ok(Rows {
        names: plan.names,
        rate_hz: plan.rate_hz,
        rows,
        mem,
        cursors,
        done: 0,
        file: file.to_string(),
    })
}

/// The temporary of the matrix `key`, made by `make` the first time it is asked for.
fn temp_of(
    temps: &mut Vec<(*const Value, Option<std::sync::Arc<std::fs::File>>)>,
    key: *const Value,
    make: impl FnOnce() -> Option<std::sync::Arc<std::fs::File>>,
) -> Option<std::sync::Arc<std::fs::File>> {
    if let Some((_, f)) = temps.iter().find(|(k, _)| *k == key) {
        return f.clone();
    }
    let f = make();
    temps.push((key, f.clone()));
    f
}

/// One channel: the values `re[start + k stride]`, `k < count`, of the numeric array `v`.
#[derive(Clone, Copy)]
struct Chan<'a> {
    v: &'a Value,
    start: usize,
    stride: usize,
    count: usize,
}

impl Chan<'_> {
    fn values(&self) -> Vec<f64> {
        match self.v {
            Value::Num { re, .. } => (0..self.count)
                .filter_map(|k| re.get(self.start + k * self.stride).copied())
                .collect(),
            _ => Vec::new(),
        }
    }
}

/// Which arrays hold the channels, by layout or map.
struct Plan<'a> {
    names: Vec<String>,
    chans: Vec<Chan<'a>>,
    rate_hz: Option<f64>,
}

/// The channels of `vars` (the variables of `path`) and the check that their lengths agree.
fn plan<'a>(path: &Path, vars: &'a [(String, Value)], map: Option<&Path>) -> Result<Plan<'a>> {
    let file = path.display();
    let plan = match map {
        Some(m) => plan_map(vars, m)?,
        None => plan_layout(vars).map_err(|e| Error::input(format!("dataset {file}: {e}")))?,
    };
    let n = plan.chans.first().map_or(0, |c| c.count);
    for (name, c) in plan.names.iter().zip(&plan.chans) {
        if c.count != n {
            return Err(Error::input(format!(
                "dataset {file}: channel {name} has {} samples, {} has {n}",
                c.count,
                plan.names.first().map_or("?", String::as_str)
            )));
        }
    }
    Ok(plan)
}

fn rate_of(v: &Value, what: &str) -> Result<f64, String> {
    match v.as_vector() {
        Some([r]) => Ok(*r),
        _ => Err(format!(
            "{what} must be a numeric scalar, found {}",
            v.describe()
        )),
    }
}

fn vector<'a>(v: &'a Value, what: &str) -> Result<Chan<'a>, String> {
    match v {
        Value::Num { dims, im: None, .. } if dims.iter().filter(|&&d| d != 1).count() <= 1 => {
            Ok(Chan {
                v,
                start: 0,
                stride: 1,
                count: numel(dims).unwrap_or(0),
            })
        }
        _ => Err(format!(
            "{what} must be a real numeric vector (1 x N or N x 1), found {}",
            v.describe()
        )),
    }
}

/// The channels of `vars` by layout 1 or 2 (module doc), with their values.
#[cfg(test)]
pub(super) fn by_layout(vars: &[(String, Value)]) -> Result<Columns, String> {
    let p = plan_layout(vars)?;
    Ok(Columns {
        data: p.chans.iter().map(Chan::values).collect(),
        names: p.names,
        rate_hz: p.rate_hz,
    })
}

fn plan_layout(vars: &[(String, Value)]) -> Result<Plan<'_>, String> {
    let get = |n: &str| vars.iter().find(|(k, _)| k == n).map(|(_, v)| v);
    let rate_hz = get("rate_hz")
        .map(|v| rate_of(v, "variable `rate_hz`"))
        .transpose()?;
    if let Some(names_v) = get("columns") {
        let names = names_v.as_strings().ok_or_else(|| {
            format!(
                "variable `columns` must be a cell array of names (or a char matrix), found {}",
                names_v.describe()
            )
        })?;
        let k = names.len();
        let candidates: Vec<&(String, Value)> = vars
            .iter()
            .filter(|(n, v)| {
                n != "columns"
                    && n != "rate_hz"
                    && matches!(v, Value::Num { im: None, .. })
                    && v.dims().len() == 2
                    && v.dims().contains(&k)
            })
            .collect();
        let chosen = match candidates.as_slice() {
            [one] => *one,
            _ => candidates
                .iter()
                .find(|(n, _)| n == "data")
                .copied()
                .ok_or_else(|| {
                    let found: Vec<String> = vars
                        .iter()
                        .map(|(n, v)| format!("{n} ({})", v.describe()))
                        .collect();
                    format!(
                        "`columns` names {k} channels but {} numeric matrices have {k} columns (name the one to use `data`); variables: {}",
                        candidates.len(),
                        found.join(", ")
                    )
                })?,
        };
        let v = &chosen.1;
        let Value::Num { dims, .. } = v else {
            return Err(format!("variable `{}` is not numeric", chosen.0));
        };
        let (r, c) = (dims[0], dims[1]);
        let chans: Vec<Chan> = if c == k {
            (0..k)
                .map(|j| Chan {
                    v,
                    start: j * r,
                    stride: 1,
                    count: r,
                })
                .collect()
        } else {
            // k x N: one row per channel
            (0..k)
                .map(|i| Chan {
                    v,
                    start: i,
                    stride: r,
                    count: c,
                })
                .collect()
        };
        return Ok(Plan {
            names,
            chans,
            rate_hz,
        });
    }
    let mut names = Vec::new();
    let mut chans = Vec::new();
    for (n, v) in vars {
        if is_channel(n) {
            chans.push(vector(v, &format!("variable `{n}`"))?);
            names.push(n.clone());
        }
    }
    if names.is_empty() {
        let found: Vec<String> = vars
            .iter()
            .map(|(n, v)| format!("{n} ({})", v.describe()))
            .collect();
        return Err(format!(
            "no dataset channels: expected variables time, fb1..fb6, acc1..acc6, fm1..fm6, or a matrix with a `columns` cell array of names, or a channel map (--map FILE.toml); variables found: {}",
            if found.is_empty() {
                "none".to_string()
            } else {
                found.join(", ")
            }
        ));
    }
    Ok(Plan {
        names,
        chans,
        rate_hz,
    })
}

fn plan_map<'a>(vars: &'a [(String, Value)], map: &Path) -> Result<Plan<'a>> {
    let m = map.display();
    let text = std::fs::read_to_string(map)
        .map_err(|e| Error::input(format!("--map {m}: cannot read: {e}")))?;
    let table: toml::Table = toml::from_str(&text)
        .map_err(|e| Error::input(format!("--map {m}: malformed TOML: {e}")))?;
    let mut out = Plan {
        names: vec![],
        chans: vec![],
        rate_hz: None,
    };
    for (key, val) in &table {
        let entry = |e: String| Error::input(format!("--map {m}: {key}: {e}"));
        match (key.as_str(), val) {
            ("rate_hz", toml::Value::Float(r)) => out.rate_hz = Some(*r),
            ("rate_hz", toml::Value::Integer(r)) => out.rate_hz = Some(*r as f64),
            (_, toml::Value::String(p)) => {
                let v = resolve(vars, p).map_err(entry)?;
                if key == "rate_hz" {
                    out.rate_hz = Some(rate_of(v, &format!("\"{p}\"")).map_err(entry)?);
                } else {
                    out.chans
                        .push(vector(v, &format!("\"{p}\"")).map_err(entry)?);
                    out.names.push(key.clone());
                }
            }
            (_, other) => {
                return Err(entry(format!(
                    "expected a path string like \"exp.Y(3).Data\", found {other}"
                )));
            }
        }
    }
    if out.names.is_empty() {
        return Err(Error::input(format!(
            "--map {m}: no channels (lines like `acc1 = \"exp.Y(3).Data\"`)"
        )));
    }
    Ok(out)
}

/// Where a path walk stands: a value, or one element of a struct array.
#[derive(Clone, Copy)]
enum At<'a> {
    Val(&'a Value),
    Elem(&'a [String], &'a [Value]),
}

/// Resolve a path such as `exp.Y(3).Data` (grammar in the module doc).
///
/// # Errors
/// A message naming the part of the path that does not exist or does not fit.
pub fn resolve<'a>(vars: &'a [(String, Value)], path: &str) -> Result<&'a Value, String> {
    let s = path.trim();
    let ident_end = |s: &str| {
        s.find(|c: char| !(c.is_alphanumeric() || c == '_'))
            .unwrap_or(s.len())
    };
    let n = ident_end(s);
    let (name, mut rest) = s.split_at(n);
    if name.is_empty() {
        return Err(format!("path \"{path}\" must start with a variable name"));
    }
    let mut at = At::Val(
        vars.iter()
            .find(|(k, _)| k == name)
            .map(|(_, v)| v)
            .ok_or_else(|| {
                let names: Vec<&str> = vars.iter().map(|(k, _)| k.as_str()).collect();
                format!(
                    "no variable `{name}` in the file (variables: {})",
                    names.join(", ")
                )
            })?,
    );
    let mut done = name.to_string();
    while !rest.is_empty() {
        let Some(c) = rest.chars().next() else { break };
        let tail = &rest[c.len_utf8()..];
        match c {
            '.' => {
                let n = ident_end(tail);
                let (field, t) = tail.split_at(n);
                if field.is_empty() {
                    return Err(format!(
                        "path \"{path}\": a field name must follow `{done}.`"
                    ));
                }
                let (fields, vals) = match at {
                    At::Elem(f, v) => (f, v),
                    At::Val(Value::Struct {
                        fields,
                        elems,
                        dims,
                        ..
                    }) => match elems.as_slice() {
                        [one] => (fields.as_slice(), one.as_slice()),
                        _ => {
                            return Err(format!(
                                "`{done}` is a {} struct array: index it first, e.g. `{done}(1).{field}`",
                                dims.iter()
                                    .map(usize::to_string)
                                    .collect::<Vec<_>>()
                                    .join("x")
                            ));
                        }
                    },
                    At::Val(v) => {
                        return Err(format!("`{done}` is a {}, not a struct", v.describe()));
                    }
                };
                let k = fields.iter().position(|f| f == field).ok_or_else(|| {
                    format!(
                        "`{done}` has no field `{field}` (fields: {})",
                        fields.join(", ")
                    )
                })?;
                at = At::Val(
                    vals.get(k)
                        .ok_or_else(|| format!("`{done}.{field}` missing"))?,
                );
                done = format!("{done}.{field}");
                rest = t;
            }
            '(' | '{' => {
                let close = if c == '(' { ')' } else { '}' };
                let end = tail
                    .find(close)
                    .ok_or_else(|| format!("path \"{path}\": unclosed `{c}` after `{done}`"))?;
                let inside = tail[..end].trim();
                rest = &tail[end + 1..];
                let here = format!("{done}{c}{inside}{close}");
                let v = match at {
                    At::Val(v) => v,
                    At::Elem(..) => {
                        return Err(format!(
                            "`{done}` is one struct element: it cannot be indexed"
                        ));
                    }
                };
                if let Some((field, want)) = inside.split_once('=') {
                    let (field, want) = (field.trim(), want.trim().trim_matches(['"', '\'']));
                    let Value::Struct { fields, elems, .. } = v else {
                        return Err(format!(
                            "`{done}` is a {}, not a struct array",
                            v.describe()
                        ));
                    };
                    let k = fields.iter().position(|f| f == field).ok_or_else(|| {
                        format!(
                            "`{done}` has no field `{field}` (fields: {})",
                            fields.join(", ")
                        )
                    })?;
                    let hit = elems
                        .iter()
                        .find(|e| e.get(k).and_then(Value::as_str).as_deref() == Some(want));
                    let Some(e) = hit else {
                        let have: Vec<String> = elems
                            .iter()
                            .filter_map(|e| e.get(k).and_then(Value::as_str))
                            .collect();
                        return Err(format!(
                            "no element of `{done}` has {field} = \"{want}\" (values: {})",
                            have.join(", ")
                        ));
                    };
                    at = At::Elem(fields, e);
                    done = here;
                    continue;
                }
                let idx: Vec<usize> = inside
                    .split(',')
                    .map(|t| t.trim().parse::<usize>().ok().filter(|&i| i >= 1))
                    .collect::<Option<_>>()
                    .ok_or_else(|| {
                        format!("path \"{path}\": index `{c}{inside}{close}` must be 1-based whole numbers")
                    })?;
                let dims = v.dims();
                let lin = match idx.as_slice() {
                    [i] => i - 1,
                    [i, j] => (i - 1) + (j - 1) * dims.first().copied().unwrap_or(0),
                    _ => return Err(format!("path \"{path}\": `{here}`: one or two indices")),
                };
                let count = super::numel(dims).unwrap_or(0);
                if lin >= count {
                    return Err(format!(
                        "`{here}` is out of range: `{done}` has {count} elements ({})",
                        v.describe()
                    ));
                }
                at = match (v, c) {
                    (Value::Struct { fields, elems, .. }, '(') => {
                        let e = elems.get(lin).ok_or_else(|| format!("`{here}` missing"))?;
                        At::Elem(fields, e)
                    }
                    (Value::Cell { items, .. }, _) => {
                        At::Val(items.get(lin).ok_or_else(|| format!("`{here}` missing"))?)
                    }
                    _ => {
                        return Err(format!(
                            "`{done}` is a {}: `{c}..{close}` indexes a struct array with () or a cell with {{}}",
                            v.describe()
                        ));
                    }
                };
                done = here;
            }
            _ => {
                return Err(format!(
                    "path \"{path}\": unexpected `{c}` after `{done}` (use .field, (k) or {{k}})"
                ));
            }
        }
    }
    match at {
        At::Val(v) => Ok(v),
        At::Elem(..) => Err(format!("`{done}` is a struct, not an array of numbers")),
    }
}
