//! Datasets: CSV and NPY files of measurement records ([`flexhex::data::Record`], the
//! library's one record type; a row is a [`flexhex::data::Sample`]).
//!
//! | channel | meaning | unit | required |
//! | --- | --- | --- | --- |
//! | `fb1..fb6` | base forces along the struts | N | yes |
//! | `acc1..acc6` | strut-axis payload accelerations | m/s^2 | yes |
//! | `fm1..fm6` | motor (actuator) forces | N | no (all six or none) |
//! | `time` | sample time | s | no |
//!
//! Other columns are ignored. Struts are numbered 1..6.
//!
//! **CSV**: comma separated, one header row naming the columns, one row per sample, read
//! through the one CSV front end [`crate::numcsv`] (shared with excitations and `mvs`
//! tables): optional UTF-8 BOM, `#` comment lines, quoted numbers, `\r\n` line ends; a
//! comment `# rate_hz=5000` before the header gives the sample rate. **NPY**: a 2-D little-endian float64 array (C or Fortran order), one row per sample;
//! the column names and rate come from a sidecar `FILE.npy.json`
//! (`{"columns": ["time", "fb1", ...], "rate_hz": 5000}`) or from the `--columns` flag.
//! **MAT** (`.mat`, or a file starting with `MATLAB`): level 5 / v7, streamed (an index
//! pass over the file's structure, then one cursor per channel: [`crate::mat::select::open`]);
//! the layouts (named variables, a matrix with `columns`, a `--map` channel map) are in
//! [`crate::mat::select`].
//!
//! **Sample rate**, first found of: the `--rate` flag, the `rate_hz` metadata (CSV comment or
//! NPY sidecar), the `time` column (`(rows - 1) / (t_last - t_first)`). When a `time` column
//! is present it must increase strictly and agree with a given rate to 0.1 %. Identification
//! does not need the rate; [`Summary::rate_hz`] is `None` when none is given.
//!
//! Reading streams ([`for_each_sample`]): one row (NPY), a few 1 MB blocks of lines (CSV,
//! parsed on up to 4 threads and handed over in file order) or a block of up to 8192 rows
//! (MAT; at most 2^20 values) in memory at a time, so a recording of any length is
//! processed in constant memory. What MAT still holds whole: the file's structure (names,
//! dimensions, struct fields), its char arrays and numeric arrays of at most 64 values (a
//! `rate_hz` scalar). Two-pass estimators read through [`TwoPass`], which parses a CSV once.
//! Every error names the file, the data row (1-based,
//! header and comments not counted), the physical file line for CSV (1-based, every line
//! counted), and the column: non-numeric cells,
//! NaN/Inf, ragged rows, missing channels, no rows, constant (dead) channels. Writing
//! ([`write_csv`], [`write_npy`]) is atomic.

use crate::error::{Error, Result};
use crate::output::{write_atomic, write_json};
use flexhex::data::{Record, Sample};
use std::fs::File;
use std::io::{BufReader, Read, Seek, SeekFrom};
use std::path::{Path, PathBuf};

/// Names of the base-force channels.
pub const FB: [&str; 6] = ["fb1", "fb2", "fb3", "fb4", "fb5", "fb6"];
/// Names of the strut-axis acceleration channels.
pub const ACC: [&str; 6] = ["acc1", "acc2", "acc3", "acc4", "acc5", "acc6"];
/// Names of the motor-force channels.
pub const FM: [&str; 6] = ["fm1", "fm2", "fm3", "fm4", "fm5", "fm6"];
/// Name of the time channel.
pub const TIME: &str = "time";

/// How to read a dataset.
#[derive(Debug, Clone, Default)]
pub struct ReadOptions {
    /// Sample rate (Hz), overriding the file's metadata.
    pub rate_hz: Option<f64>,
    /// Column names of an NPY file (overrides the sidecar).
    pub columns: Option<Vec<String>>,
    /// Channel map of a MAT-file (`--map FILE.toml`, see [`crate::mat::select`]).
    pub map: Option<PathBuf>,
}

/// What a pass over a dataset found.
#[derive(Debug, Clone, PartialEq)]
pub struct Summary {
    /// Number of samples (data rows).
    pub rows: u64,
    /// Sample rate (Hz), if given or derivable from `time`.
    pub rate_hz: Option<f64>,
    /// Whether motor forces are present.
    pub has_fm: bool,
    /// Whether a time column is present.
    pub has_time: bool,
}

/// Where a file column goes.
#[derive(Debug, Clone, Copy, PartialEq)]
enum Slot {
    Time,
    Fb(usize),
    Acc(usize),
    Fm(usize),
    Ignore,
}

/// The column layout of a file: slot of each column, plus checks.
#[derive(Debug, Clone)]
struct Layout {
    names: Vec<String>,
    slots: Vec<Slot>,
    has_fm: bool,
    has_time: bool,
    /// The file column of `time`, of `fb1..fb6`, `acc1..acc6` and `fm1..fm6` (the last
    /// meaningful only with `has_fm`): the block path gathers a sample by these.
    time_col: Option<usize>,
    fb_cols: [usize; 6],
    acc_cols: [usize; 6],
    fm_cols: [usize; 6],
}

impl Layout {
    fn new(file: &Path, names: Vec<String>) -> Result<Self> {
        let mut slots = Vec::with_capacity(names.len());
        // first column of each name: the duplicate check is linear (50,000 columns: was
        // quadratic, seconds of CPU)
        let mut first: std::collections::HashMap<&str, usize> =
            std::collections::HashMap::with_capacity(names.len());
        for (c, name) in names.iter().enumerate() {
            if let Some(&prev) = first.get(name.as_str()) {
                return Err(Error::input(format!(
                    "dataset {}: column {} \"{name}\" duplicates column {}",
                    file.display(),
                    c + 1,
                    prev + 1
                )));
            }
            first.insert(name.as_str(), c);
            let find = |set: &[&str; 6]| set.iter().position(|s| s == name);
            slots.push(if name == TIME {
                Slot::Time
            } else if let Some(i) = find(&FB) {
                Slot::Fb(i)
            } else if let Some(i) = find(&ACC) {
                Slot::Acc(i)
            } else if let Some(i) = find(&FM) {
                Slot::Fm(i)
            } else {
                Slot::Ignore
            });
        }
        let present = |s: Slot| slots.contains(&s);
        let missing: Vec<&str> = (0..6)
            .filter(|&i| !present(Slot::Fb(i)))
            .map(|i| FB[i])
            .chain((0..6).filter(|&i| !present(Slot::Acc(i))).map(|i| ACC[i]))
            .collect();
        if !missing.is_empty() {
            return Err(Error::input(format!(
                "dataset {}: missing channel(s) {} (columns found: {})",
                file.display(),
                missing.join(", "),
                names.join(", ")
            )));
        }
        let fm_count = (0..6).filter(|&i| present(Slot::Fm(i))).count();
        if fm_count != 0 && fm_count != 6 {
            let absent: Vec<&str> = (0..6)
                .filter(|&i| !present(Slot::Fm(i)))
                .map(|i| FM[i])
                .collect();
            return Err(Error::input(format!(
                "dataset {}: motor forces are all six or none: missing channel(s) {}",
                file.display(),
                absent.join(", ")
            )));
        }
        let col = |s: Slot| slots.iter().position(|&x| x == s).unwrap_or(0);
        Ok(Layout {
            has_fm: fm_count == 6,
            has_time: present(Slot::Time),
            time_col: slots.iter().position(|&x| x == Slot::Time),
            fb_cols: std::array::from_fn(|i| col(Slot::Fb(i))),
            acc_cols: std::array::from_fn(|i| col(Slot::Acc(i))),
            fm_cols: std::array::from_fn(|i| col(Slot::Fm(i))),
            names,
            slots,
        })
    }
}

/// Per-pass checks: time monotonicity and range, constant channels.
struct Tracker {
    file: PathBuf,
    rows: u64,
    t_first: f64,
    t_last: f64,
    min: Vec<f64>,
    max: Vec<f64>,
}

impl Tracker {
    fn new(file: &Path, cols: usize) -> Self {
        Tracker {
            file: file.to_path_buf(),
            rows: 0,
            t_first: f64::NAN,
            t_last: f64::NAN,
            min: vec![f64::INFINITY; cols],
            max: vec![f64::NEG_INFINITY; cols],
        }
    }

    /// Place the values of one row into a sample; `where_` names the row for errors.
    fn fill(
        &mut self,
        layout: &Layout,
        values: impl Iterator<Item = Result<f64>>,
        where_: &dyn Fn() -> String,
    ) -> Result<Sample> {
        let mut s = Sample::default();
        let mut fm = [0.0; 6];
        for (c, v) in values.enumerate() {
            let v = v?;
            let slot = layout.slots.get(c).copied().unwrap_or(Slot::Ignore);
            if slot == Slot::Ignore {
                continue;
            }
            if !v.is_finite() {
                return Err(Error::input(format!(
                    "dataset {}: {}, column {} ({}): value {v} is not finite",
                    self.file.display(),
                    where_(),
                    c + 1,
                    layout.names.get(c).map(String::as_str).unwrap_or("?")
                )));
            }
            if let (Some(lo), Some(hi)) = (self.min.get_mut(c), self.max.get_mut(c)) {
                *lo = lo.min(v);
                *hi = hi.max(v);
            }
            match slot {
                Slot::Time => {
                    if self.rows > 0 && v <= self.t_last {
                        return Err(Error::input(format!(
                            "dataset {}: {}, column {} (time): time {v} s does not increase (previous row {} s)",
                            self.file.display(),
                            where_(),
                            c + 1,
                            self.t_last
                        )));
                    }
                    if self.rows == 0 {
                        self.t_first = v;
                    }
                    self.t_last = v;
                    s.t = Some(v);
                }
                Slot::Fb(i) => s.fb[i] = v,
                Slot::Acc(i) => s.acc[i] = v,
                Slot::Fm(i) => fm[i] = v,
                Slot::Ignore => {}
            }
        }
        if layout.has_fm {
            s.fm = Some(fm);
        }
        self.rows += 1;
        Ok(s)
    }

    /// Place the rows of a parsed CSV block into `out` (cleared first): the samples and
    /// tracker state of [`Tracker::fill`] of each row in order. When every value of the
    /// block is finite and its times increase (the common case, checked first over the
    /// whole block) the checks and the min/max run in column loops; otherwise the block goes
    /// row by row through [`Tracker::fill`], and the first failing row's error is returned
    /// with the samples before it in `out` (the caller passes them on first, so the
    /// callback sees what the row path would show it).
    fn fill_block(
        &mut self,
        layout: &Layout,
        b: &crate::numcsv::Block,
        out: &mut Vec<Sample>,
    ) -> Option<Error> {
        out.clear();
        let n = b.ncols;
        let rows = b.rows();
        let values = b.values.get(..rows * n).unwrap_or(&[]);
        // columns not parsed are 0.0, so a check of every value is one of the parsed ones
        let finite = values.iter().fold(true, |ok, v| ok & v.is_finite());
        let increasing = match layout.time_col {
            None => true,
            Some(tc) => {
                let mut prev = if self.rows > 0 {
                    self.t_last
                } else {
                    f64::NEG_INFINITY
                };
                let mut ok = true;
                for row in values.chunks_exact(n) {
                    let t = row.get(tc).copied().unwrap_or(f64::NAN);
                    ok &= t > prev;
                    prev = t;
                }
                ok
            }
        };
        if !(finite && increasing && self.min.len() == n && self.max.len() == n) {
            for k in 0..rows {
                let Some(r) = b.row(k) else { break };
                let where_ = || format!("row {} (line {})", r.row, r.line);
                match self.fill(layout, r.values.iter().map(|&v| Ok(v)), &where_) {
                    Ok(s) => out.push(s),
                    Err(e) => return Some(e),
                }
            }
            return None;
        }
        out.reserve(rows);
        let get = |row: &[f64], c: usize| row.get(c).copied().unwrap_or(f64::NAN);
        // min and max are read only for the constant-channel check (`min == max`), so a
        // channel that has shown two distinct values (min != max, which stays so) needs
        // no more updates; once every channel has, the block skips them
        let varied = self.rows > 0
            && layout.slots.iter().enumerate().all(|(c, s)| {
                matches!(s, Slot::Ignore | Slot::Time) || self.min.get(c) != self.max.get(c)
            });
        for row in values.chunks_exact(n) {
            // every column: the min/max of columns not parsed (0.0) are never read
            if !varied {
                for ((lo, hi), &v) in self.min.iter_mut().zip(self.max.iter_mut()).zip(row) {
                    *lo = lo.min(v);
                    *hi = hi.max(v);
                }
            }
            out.push(Sample {
                t: layout.time_col.map(|c| get(row, c)),
                fm: layout
                    .has_fm
                    .then(|| std::array::from_fn(|i| get(row, layout.fm_cols[i]))),
                fb: std::array::from_fn(|i| get(row, layout.fb_cols[i])),
                acc: std::array::from_fn(|i| get(row, layout.acc_cols[i])),
            });
        }
        if let (Some(tc), Some(first), Some(last)) = (
            layout.time_col,
            values.chunks_exact(n).next(),
            values.chunks_exact(n).last(),
        ) {
            if self.rows == 0 {
                self.t_first = get(first, tc);
            }
            self.t_last = get(last, tc);
        }
        self.rows += rows as u64;
        None
    }

    /// End-of-pass checks and the summary.
    fn finish(self, layout: &Layout, meta_rate: Option<f64>) -> Result<Summary> {
        let file = self.file.display();
        if self.rows == 0 {
            return Err(Error::input(format!(
                "dataset {file}: too few samples: the file has no data rows"
            )));
        }
        if self.rows >= 2 {
            for (c, slot) in layout.slots.iter().enumerate() {
                if matches!(slot, Slot::Ignore | Slot::Time) {
                    continue;
                }
                if let (Some(lo), Some(hi)) = (self.min.get(c), self.max.get(c))
                    && lo == hi
                {
                    return Err(Error::input(format!(
                        "dataset {file}: channel {} (column {}) is constant ({}) over all {} rows: dead sensor or disconnected channel",
                        layout.names.get(c).map(String::as_str).unwrap_or("?"),
                        c + 1,
                        crate::config::short(*lo),
                        self.rows
                    )));
                }
            }
        }
        let time_rate = if layout.has_time && self.rows >= 2 {
            Some((self.rows - 1) as f64 / (self.t_last - self.t_first))
        } else {
            None
        };
        if let Some(t) = time_rate
            && !(t.is_finite() && t > 0.0)
        {
            return Err(Error::input(format!(
                "dataset {file}: the time column spans {:e} s over {} rows: its step is too small (or not positive) for a finite sample rate",
                self.t_last - self.t_first,
                self.rows
            )));
        }
        if let Some(r) = meta_rate
            && !(r.is_finite() && r > 0.0)
        {
            return Err(Error::input(format!(
                "dataset {file}: sample rate {r} Hz must be positive and finite"
            )));
        }
        if let (Some(r), Some(t)) = (meta_rate, time_rate)
            && ((r - t) / r).abs() > 1e-3
        {
            return Err(Error::input(format!(
                "dataset {file}: sample rate {r} Hz disagrees with the time column ({t} Hz from {} rows over {} s)",
                self.rows,
                self.t_last - self.t_first
            )));
        }
        Ok(Summary {
            rows: self.rows,
            rate_hz: meta_rate.or(time_rate),
            has_fm: layout.has_fm,
            has_time: layout.has_time,
        })
    }
}

fn is_npy(path: &Path) -> bool {
    path.extension()
        .and_then(|e| e.to_str())
        .is_some_and(|e| e.eq_ignore_ascii_case("npy"))
}

fn open(path: &Path) -> Result<File> {
    File::open(path)
        .map_err(|e| Error::input(format!("dataset {}: cannot open: {e}", path.display())))
}

/// Stream the samples of a CSV or NPY dataset (by extension: `.npy` is NPY, anything else
/// CSV) through `f`, in file order, in constant memory (see the module doc).
///
/// # Errors
/// [`Error::Input`] naming file, row, column and value for bad data (see the module
/// doc); any error `f` returns, unchanged.
pub fn for_each_sample(
    path: &Path,
    opts: &ReadOptions,
    f: impl FnMut(&Sample) -> Result<()>,
) -> Result<Summary> {
    if is_npy(path) {
        read_npy(path, opts, f)
    } else if crate::mat::is_mat(path) {
        let rows = crate::mat::select::open(path, opts.map.as_deref())?;
        read_columns(path, rows, opts.rate_hz, f)
    } else {
        read_csv(path, opts, f)
    }
}

/// Read a whole dataset into a [`Record`]. The rate must be known (flag, metadata or time).
/// Without a `time` column the times are `k / rate_hz`; without `fm1..fm6` the record's
/// `fm` is `None`; the clip counts of a file are unknown (`clips: None`).
///
/// # Errors
/// As [`for_each_sample`]; [`Error::Input`] if no sample rate is given.
pub fn read(path: &Path, opts: &ReadOptions) -> Result<Record> {
    let mut d = Record::default();
    let mut fm: [Vec<f64>; 6] = Default::default();
    let summary = for_each_sample(path, opts, |s| {
        if let Some(t) = s.t {
            d.t.push(t);
        }
        for i in 0..6 {
            d.fb[i].push(s.fb[i]);
            d.acc[i].push(s.acc[i]);
        }
        if let Some(m) = s.fm {
            for (v, x) in fm.iter_mut().zip(m) {
                v.push(x);
            }
        }
        Ok(())
    })?;
    d.rate_hz = required_rate(path, &summary)?;
    if !summary.has_time {
        let rate = d.rate_hz;
        d.t = (0..d.len()).map(|k| k as f64 / rate).collect();
    }
    d.fm = summary.has_fm.then_some(fm);
    Ok(d)
}

/// The sample rate a pass over `path` found, required (as [`read`] requires it).
///
/// # Errors
/// [`Error::Input`] if no sample rate is given.
pub fn required_rate(path: &Path, summary: &Summary) -> Result<f64> {
    summary.rate_hz.ok_or_else(|| {
        Error::input(format!(
            "dataset {}: no sample rate: give --rate, a `# rate_hz=...` comment (CSV), \"rate_hz\" in the sidecar (NPY), or a time column",
            path.display()
        ))
    })
}

/// One pass of a streaming estimator over a dataset: every sample to `f` in file order
/// ([`for_each_sample`], constant memory for CSV, NPY and MAT), then
/// the summary and the required sample rate ([`required_rate`]).
///
/// # Errors
/// As [`for_each_sample`] and [`required_rate`].
pub fn pass(path: &Path, opts: &ReadOptions, f: &mut dyn FnMut(&Sample)) -> Result<(Summary, f64)> {
    let summary = for_each_sample(path, opts, |s| {
        f(s);
        Ok(())
    })?;
    let rate = required_rate(path, &summary)?;
    Ok((summary, rate))
}

/// A dataset read by a two-pass estimator (`frf`, `calibrate --data`): call
/// [`TwoPass::pass`] once per pass, each feeding every sample in file order.
///
/// A CSV file is parsed once: the first pass writes the parsed samples (8 bytes per value,
/// only the channels present) to an anonymous temporary in [`std::env::temp_dir`] (removed
/// from the directory as soon as it is opened, so nothing is left behind even on a kill),
/// and later passes read them back, the same `f64` bits in the same order. The temporary is
/// never larger than the CSV itself: a spill that would outgrow it, or that cannot be
/// created or written, is dropped and the next pass parses the file again. NPY and
/// MAT-files, whose second read is a binary read, are read again. Memory stays independent
/// of the record length (a 256 kB write buffer, one block of rows on reading back).
#[derive(Debug)]
pub struct TwoPass {
    path: PathBuf,
    opts: ReadOptions,
    spill: Option<Spill>,
    first: Option<(Summary, f64)>,
}

/// The parsed samples of a first pass, on disk.
#[derive(Debug)]
struct Spill {
    w: Option<std::io::BufWriter<File>>,
    file: Option<File>,
    /// The directory entry, if it could not be removed when opened (removed on drop).
    name: Option<PathBuf>,
    /// (time, motor forces) present: fixed by the first sample.
    shape: Option<(bool, bool)>,
    bytes: u64,
    cap: u64,
}

impl Spill {
    fn create(cap: u64) -> Option<Spill> {
        use std::sync::atomic::{AtomicU64, Ordering};
        static COUNT: AtomicU64 = AtomicU64::new(0);
        let nanos = std::time::SystemTime::now()
            .duration_since(std::time::UNIX_EPOCH)
            .map_or(0, |d| d.subsec_nanos());
        let name = std::env::temp_dir().join(format!(
            ".flexhex-pass-{}-{nanos}-{}",
            std::process::id(),
            COUNT.fetch_add(1, Ordering::Relaxed)
        ));
        let f = std::fs::OpenOptions::new()
            .read(true)
            .write(true)
            .create_new(true)
            .open(&name)
            .ok()?;
        let name = std::fs::remove_file(&name).err().map(|_| name);
        Some(Spill {
            w: Some(std::io::BufWriter::with_capacity(1 << 18, f)),
            file: None,
            name,
            shape: None,
            bytes: 0,
            cap,
        })
    }

    /// Append one sample; `false` when the spill is given up.
    fn push(&mut self, s: &Sample) -> bool {
        use std::io::Write as _;
        let shape = (s.t.is_some(), s.fm.is_some());
        if *self.shape.get_or_insert(shape) != shape {
            return false;
        }
        let Some(w) = self.w.as_mut() else {
            return false;
        };
        let n = 12 + usize::from(shape.0) + 6 * usize::from(shape.1);
        self.bytes += 8 * n as u64;
        if self.bytes > self.cap {
            return false;
        }
        let mut buf = [0u8; 8 * 19];
        let vals =
            s.t.iter()
                .chain(&s.fb)
                .chain(&s.acc)
                .chain(s.fm.iter().flatten());
        for (c, v) in buf.chunks_exact_mut(8).zip(vals) {
            c.copy_from_slice(&v.to_le_bytes());
        }
        w.write_all(&buf[..8 * n]).is_ok()
    }

    /// Flush and rewind for reading; `false` if that fails.
    fn finish(&mut self) -> bool {
        let Some(w) = self.w.take() else {
            return false;
        };
        match w.into_inner() {
            Ok(mut f) => {
                let ok = f.seek(SeekFrom::Start(0)).is_ok();
                self.file = Some(f);
                ok
            }
            Err(_) => false,
        }
    }

    /// Feed every spilled sample to `f`.
    fn replay(&mut self, path: &Path, f: &mut dyn FnMut(&Sample)) -> Result<()> {
        let fail = |e: std::io::Error| {
            Error::runtime(format!(
                "dataset {}: reading back the parsed samples (temporary file): {e}",
                path.display()
            ))
        };
        let (Some(file), Some((has_t, has_fm))) = (self.file.as_mut(), self.shape) else {
            return Ok(());
        };
        file.seek(SeekFrom::Start(0)).map_err(fail)?;
        let n = 12 + usize::from(has_t) + 6 * usize::from(has_fm);
        let rows = usize::try_from(self.bytes / (8 * n as u64)).unwrap_or(usize::MAX);
        let mut r = BufReader::with_capacity(1 << 18, &*file);
        let mut buf = vec![0u8; 8 * n * 4096];
        let mut left = rows;
        while left > 0 {
            let k = left.min(4096);
            let b = &mut buf[..8 * n * k];
            r.read_exact(b).map_err(fail)?;
            for row in b.chunks_exact(8 * n) {
                let v = |i: usize| {
                    let mut x = [0u8; 8];
                    x.copy_from_slice(&row[8 * i..8 * i + 8]);
                    f64::from_le_bytes(x)
                };
                let o = usize::from(has_t);
                let s = Sample {
                    t: has_t.then(|| v(0)),
                    fb: std::array::from_fn(|i| v(o + i)),
                    acc: std::array::from_fn(|i| v(o + 6 + i)),
                    fm: has_fm.then(|| std::array::from_fn(|i| v(o + 12 + i))),
                };
                f(&s);
            }
            left -= k;
        }
        Ok(())
    }
}

impl Drop for Spill {
    fn drop(&mut self) {
        if let Some(n) = &self.name {
            let _ = std::fs::remove_file(n);
        }
    }
}

impl TwoPass {
    /// The dataset at `path`, read with `opts`.
    pub fn new(path: &Path, opts: &ReadOptions) -> Self {
        TwoPass {
            path: path.to_path_buf(),
            opts: opts.clone(),
            spill: None,
            first: None,
        }
    }

    /// One pass: every sample to `f` in file order, then the summary and the required
    /// sample rate (as [`pass`]). The first pass parses the file; later ones replay the
    /// spill when there is one (type doc).
    ///
    /// # Errors
    /// As [`pass`]; [`Error::Runtime`] if the temporary cannot be read back.
    pub fn pass(&mut self, f: &mut dyn FnMut(&Sample)) -> Result<(Summary, f64)> {
        if let (Some(first), Some(sp)) = (&self.first, self.spill.as_mut()) {
            sp.replay(&self.path, f)?;
            return Ok(first.clone());
        }
        let is_csv = !is_npy(&self.path) && !crate::mat::is_mat(&self.path);
        let cap = std::fs::metadata(&self.path).map_or(0, |m| m.len());
        let mut spill = if is_csv && self.first.is_none() {
            Spill::create(cap)
        } else {
            None
        };
        let got = pass(&self.path, &self.opts, &mut |s| {
            f(s);
            if let Some(sp) = spill.as_mut()
                && !sp.push(s)
            {
                spill = None;
            }
        })?;
        self.spill = spill.and_then(|mut sp| sp.finish().then_some(sp));
        self.first = Some(got.clone());
        Ok(got)
    }
}

/// Feed the blocks of rows of a MAT-file ([`crate::mat::select::open`]) through the same
/// checks as a file's rows; `rate_flag` (`--rate`) overrides the file's rate.
fn read_columns(
    path: &Path,
    mut rows: crate::mat::select::Rows,
    rate_flag: Option<f64>,
    mut f: impl FnMut(&Sample) -> Result<()>,
) -> Result<Summary> {
    let meta_rate = rate_flag.or(rows.rate_hz);
    let layout = Layout::new(path, rows.names.clone())?;
    let mut tracker = Tracker::new(path, rows.names.len());
    let mut block = Vec::new();
    let mut row = 0u64;
    loop {
        let n = rows.next_block(&mut block)?;
        if n == 0 {
            break;
        }
        for r in 0..n {
            let values = block
                .iter()
                .map(|c| Ok(c.get(r).copied().unwrap_or(f64::NAN)));
            row += 1;
            let s = tracker.fill(&layout, values, &|| format!("row {row}"))?;
            f(&s)?;
        }
    }
    tracker.finish(&layout, meta_rate)
}

fn read_csv(
    path: &Path,
    opts: &ReadOptions,
    mut f: impl FnMut(&Sample) -> Result<()>,
) -> Result<Summary> {
    read_csv_blocks(path, opts, crate::numcsv::threads(), |samples| {
        samples.iter().try_for_each(&mut f)
    })
}

/// The CSV reader, a parsed block at a time ([`crate::numcsv::Table::for_each_block`],
/// checks in column loops by [`Tracker::fill_block`]).
fn read_csv_blocks(
    path: &Path,
    opts: &ReadOptions,
    threads: usize,
    mut f: impl FnMut(&[Sample]) -> Result<()>,
) -> Result<Summary> {
    let table = crate::numcsv::Table::open(path, format!("dataset {}", path.display()))?;
    let meta_rate = table.rate_hz;
    let layout = Layout::new(path, table.names.clone())?;
    let parse: Vec<bool> = layout.slots.iter().map(|s| *s != Slot::Ignore).collect();
    let mut tracker = Tracker::new(path, layout.names.len());
    let mut samples = Vec::new();
    table.for_each_block(&parse, threads, |b| {
        let err = tracker.fill_block(&layout, b, &mut samples);
        if !samples.is_empty() {
            f(&samples)?;
        }
        err.map_or(Ok(()), Err)
    })?;
    tracker.finish(&layout, opts.rate_hz.or(meta_rate))
}

/// Samples handed over at once by [`for_each_sample_block`] for NPY and MAT-files (a CSV
/// file hands over its parsed blocks).
const SAMPLE_CHUNK: usize = 1024;

/// Stream the samples of a dataset through `f` in consecutive runs (any length >= 1), in
/// file order: the samples, checks and errors of [`for_each_sample`] (which is this with
/// a loop over each run), so a consumer can work on many samples at once (a CSV file hands
/// over each parsed block, a few thousand rows; NPY and MAT-files runs of 1024).
///
/// # Errors
/// As [`for_each_sample`].
pub fn for_each_sample_block(
    path: &Path,
    opts: &ReadOptions,
    mut f: impl FnMut(&[Sample]) -> Result<()>,
) -> Result<Summary> {
    if !is_npy(path) && !crate::mat::is_mat(path) {
        return read_csv_blocks(path, opts, crate::numcsv::threads(), f);
    }
    let mut buf: Vec<Sample> = Vec::with_capacity(SAMPLE_CHUNK);
    let mut f_failed = false;
    let summary = for_each_sample(path, opts, |s| {
        buf.push(*s);
        if buf.len() == SAMPLE_CHUNK {
            let r = f(&buf);
            buf.clear();
            f_failed = r.is_err();
            r?;
        }
        Ok(())
    });
    // the samples before a bad row (or the end) reach `f` as on the row path
    if !f_failed && !buf.is_empty() {
        f(&buf)?;
    }
    summary
}

/// A six-channel excitation: the sample rate and the motor force commands `fm1..fm6`.
#[derive(Debug, Clone, PartialEq)]
pub struct Excitation {
    /// Sample rate (Hz): from the `time` column, `(rows - 1) / (t_last - t_first)`, or the
    /// `# rate_hz` comment when there is no time column.
    pub rate_hz: f64,
    /// Motor force commands, six channels of equal length (N).
    pub fm: Vec<Vec<f64>>,
}

/// Read an excitation CSV (columns `fm1..fm6` and `time`, or `fm1..fm6` and a
/// `# rate_hz=...` comment; other columns ignored) through the one CSV front end
/// ([`crate::numcsv`]). With both a time column and a `rate_hz` comment they must agree
/// to 0.1 %; the rate is then the time column's.
///
/// # Errors
/// [`Error::Input`] naming the file, row, line and column: missing columns, non-numeric or
/// non-finite cells, ragged rows, fewer than 2 rows, a time that does not increase, no rate.
pub fn read_excitation(path: &Path) -> Result<Excitation> {
    let mut fm = vec![Vec::new(); 6];
    let info = for_each_excitation(path, |row| {
        for (ch, &v) in fm.iter_mut().zip(row) {
            ch.push(v);
        }
        Ok(())
    })?;
    Ok(Excitation {
        rate_hz: info.rate_hz,
        fm,
    })
}

/// What a pass over an excitation file found ([`for_each_excitation`]).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ExcitationInfo {
    /// Sample rate (Hz), as [`Excitation::rate_hz`].
    pub rate_hz: f64,
    /// Number of rows (samples).
    pub rows: u64,
}

/// Stream the rows `[fm1, ..., fm6]` (N) of an excitation CSV through `f`, in file order and
/// constant memory (the blocks of [`crate::numcsv::Table::for_each_row`]), with every check
/// of [`read_excitation`]; the rate is known only at the end (it comes from the time column),
/// so a caller that needs it first makes two passes, or streams on the guess of
/// [`excitation_hint`] and redoes the run when the returned [`ExcitationInfo`] differs.
///
/// # Errors
/// As [`read_excitation`]; any error `f` returns, unchanged.
pub fn for_each_excitation(
    path: &Path,
    mut f: impl FnMut(&[f64; 6]) -> Result<()>,
) -> Result<ExcitationInfo> {
    let name = format!("--excitation {}", path.display());
    let table = crate::numcsv::Table::open(path, name.clone())?;
    let names = table.names.clone();
    let find = |c: &str| names.iter().position(|h| h == c);
    let ti = find(TIME);
    let fi: Vec<usize> = FM
        .iter()
        .map(|c| {
            find(c).ok_or_else(|| {
                Error::input(format!(
                    "{name}: missing column {c:?} (header: {})",
                    names.join(",")
                ))
            })
        })
        .collect::<Result<_>>()?;
    let meta_rate = table.rate_hz;
    if ti.is_none() && meta_rate.is_none() {
        return Err(Error::input(format!(
            "{name}: missing column \"time\" (or a `# rate_hz=...` comment before the header; header: {})",
            names.join(",")
        )));
    }
    let mut parse = vec![false; names.len()];
    for &c in fi.iter().chain(ti.iter()) {
        if let Some(p) = parse.get_mut(c) {
            *p = true;
        }
    }
    let (mut t_first, mut t_last) = (f64::NAN, f64::NAN);
    let rows = table.for_each_row(&parse, crate::numcsv::threads(), |r| {
        for &c in fi.iter().chain(ti.iter()) {
            let v = r.values.get(c).copied().unwrap_or(f64::NAN);
            if !v.is_finite() {
                return Err(Error::input(format!(
                    "{name}: row {} (line {}), column {} ({}): {v} is not finite",
                    r.row,
                    r.line,
                    c + 1,
                    names.get(c).map(String::as_str).unwrap_or("?")
                )));
            }
        }
        if let Some(c) = ti {
            let t = r.values.get(c).copied().unwrap_or(f64::NAN);
            if r.row > 1 && t <= t_last {
                return Err(Error::input(format!(
                    "{name}: row {} (line {}): time {t} s does not increase (previous row {t_last} s)",
                    r.row, r.line
                )));
            }
            if r.row == 1 {
                t_first = t;
            }
            t_last = t;
        }
        let row: [f64; 6] = std::array::from_fn(|k| {
            fi.get(k)
                .and_then(|&c| r.values.get(c).copied())
                .unwrap_or(f64::NAN)
        });
        f(&row)
    })?;
    if rows < 2 {
        return Err(Error::input(format!(
            "{name}: needs at least 2 rows, got {rows}"
        )));
    }
    let time_rate = ti.map(|_| (rows - 1) as f64 / (t_last - t_first));
    if let Some(r) = meta_rate {
        if !(r.is_finite() && r > 0.0) {
            return Err(Error::input(format!(
                "{name}: rate_hz {r} Hz must be positive and finite"
            )));
        }
        if let Some(t) = time_rate
            && ((r - t) / r).abs() > 1e-3
        {
            return Err(Error::input(format!(
                "{name}: rate_hz {r} Hz disagrees with the time column ({t} Hz from {rows} rows over {} s)",
                t_last - t_first
            )));
        }
    }
    let rate_hz = time_rate.or(meta_rate).unwrap_or(f64::NAN);
    Ok(ExcitationInfo { rate_hz, rows })
}

/// The NPY header: shape and order.
struct NpyHeader {
    rows: u64,
    cols: usize,
    fortran: bool,
    data_offset: u64,
}

fn parse_npy_header(path: &Path, r: &mut impl Read) -> Result<NpyHeader> {
    let file = path.display();
    let bad = |what: &str| {
        Error::input(format!(
            "dataset {file}: not a 2-D float64 NPY file: {what}"
        ))
    };
    let mut magic = [0u8; 8];
    r.read_exact(&mut magic).map_err(|_| bad("too short"))?;
    if &magic[..6] != b"\x93NUMPY" {
        return Err(bad("bad magic"));
    }
    let (len, pre) = match magic[6] {
        1 => {
            let mut b = [0u8; 2];
            r.read_exact(&mut b).map_err(|_| bad("too short"))?;
            (u16::from_le_bytes(b) as usize, 10)
        }
        2 | 3 => {
            let mut b = [0u8; 4];
            r.read_exact(&mut b).map_err(|_| bad("too short"))?;
            (u32::from_le_bytes(b) as usize, 12)
        }
        v => return Err(bad(&format!("unsupported version {v}"))),
    };
    if len > 1 << 20 {
        return Err(bad("header too long"));
    }
    let mut h = vec![0u8; len];
    r.read_exact(&mut h).map_err(|_| bad("truncated header"))?;
    let h = String::from_utf8_lossy(&h);
    let descr_ok = h.contains("'descr': '<f8'") || h.contains("'descr': '=f8'");
    if !descr_ok {
        return Err(bad(&format!(
            "dtype is not little-endian float64 (header {})",
            h.trim()
        )));
    }
    let fortran = h.contains("'fortran_order': True");
    let shape = h
        .split("'shape':")
        .nth(1)
        .and_then(|s| s.split(')').next())
        .map(|s| s.trim().trim_start_matches('('))
        .ok_or_else(|| bad("no shape"))?;
    let dims: Vec<u64> = shape
        .split(',')
        .map(str::trim)
        .filter(|s| !s.is_empty())
        .map(|s| s.parse::<u64>())
        .collect::<Result<_, _>>()
        .map_err(|_| bad(&format!("bad shape ({shape})")))?;
    let [rows, cols] = dims[..] else {
        return Err(bad(&format!("shape ({shape}) is not 2-D")));
    };
    Ok(NpyHeader {
        rows,
        cols: cols as usize,
        fortran,
        data_offset: (pre + len) as u64,
    })
}

/// The sidecar of an NPY file: `FILE.npy.json`.
pub fn sidecar_path(path: &Path) -> PathBuf {
    let mut s = path.as_os_str().to_os_string();
    s.push(".json");
    PathBuf::from(s)
}

#[derive(serde::Deserialize, serde::Serialize)]
struct Sidecar {
    columns: Vec<String>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    rate_hz: Option<f64>,
}

fn read_npy(
    path: &Path,
    opts: &ReadOptions,
    mut f: impl FnMut(&Sample) -> Result<()>,
) -> Result<Summary> {
    let file = path.display().to_string();
    let mut first = BufReader::with_capacity(1 << 16, open(path)?);
    let hdr = parse_npy_header(path, &mut first)?;
    let side = sidecar_path(path);
    let sidecar: Option<Sidecar> = if side.exists() {
        let text = std::fs::read_to_string(&side)
            .map_err(|e| Error::input(format!("dataset {}: cannot read: {e}", side.display())))?;
        Some(serde_json::from_str(&text).map_err(|e| {
            Error::input(format!(
                "dataset {}: bad sidecar (expected {{\"columns\": [...], \"rate_hz\": ...}}): {e}",
                side.display()
            ))
        })?)
    } else {
        None
    };
    let names = match (&opts.columns, &sidecar) {
        (Some(c), _) => c.clone(),
        (None, Some(s)) => s.columns.clone(),
        (None, None) => {
            return Err(Error::input(format!(
                "dataset {file}: NPY column names unknown: write {} ({{\"columns\": [\"fb1\", ...]}}) or pass --columns",
                side.display()
            )));
        }
    };
    if names.len() != hdr.cols {
        return Err(Error::input(format!(
            "dataset {file}: {} column names given, the array has {} columns",
            names.len(),
            hdr.cols
        )));
    }
    let len = std::fs::metadata(path).map(|m| m.len()).unwrap_or(0);
    let need = hdr
        .rows
        .checked_mul(hdr.cols as u64)
        .and_then(|n| n.checked_mul(8))
        .and_then(|n| n.checked_add(hdr.data_offset));
    let Some(need) = need else {
        return Err(Error::input(format!(
            "dataset {file}: NPY shape ({}, {}) overflows a 64-bit byte count",
            hdr.rows, hdr.cols
        )));
    };
    if len < need {
        return Err(Error::input(format!(
            "dataset {file}: truncated NPY: {len} bytes, the header promises {need}"
        )));
    }
    let layout = Layout::new(path, names)?;
    let mut tracker = Tracker::new(path, hdr.cols);
    let mut row_buf = vec![0.0f64; hdr.cols];
    let io = |e: std::io::Error| Error::input(format!("dataset {file}: read error: {e}"));
    // C order: rows are contiguous. Fortran order: blocks of rows, each column's part of a
    // block read through one file handle (a handle per column ran out of file descriptors
    // at 100,000 columns); a block holds at most 2^17 values (1 MiB).
    let block_rows = if hdr.fortran {
        ((1usize << 17) / hdr.cols.max(1)).max(1) as u64
    } else {
        1
    };
    let mut block: Vec<f64> = Vec::new();
    let (mut block_start, mut block_len) = (0u64, 0u64);
    let mut b = [0u8; 8];
    for row in 1..=hdr.rows {
        if hdr.fortran {
            let r0 = row - 1;
            if r0 >= block_start + block_len {
                block_start = r0;
                block_len = block_rows.min(hdr.rows - r0);
                let n = block_len as usize;
                block.clear();
                block.resize(n * hdr.cols, 0.0);
                let fh = first.get_mut();
                let mut bytes = vec![0u8; n * 8];
                for c in 0..hdr.cols {
                    fh.seek(SeekFrom::Start(
                        hdr.data_offset + (c as u64 * hdr.rows + r0) * 8,
                    ))
                    .map_err(io)?;
                    fh.read_exact(&mut bytes).map_err(io)?;
                    for (k, v) in bytes.chunks_exact(8).enumerate() {
                        let mut a = [0u8; 8];
                        a.copy_from_slice(v);
                        block[c * n + k] = f64::from_le_bytes(a);
                    }
                }
            }
            let (n, k) = (block_len as usize, (r0 - block_start) as usize);
            for (c, slot) in row_buf.iter_mut().enumerate() {
                *slot = block[c * n + k];
            }
        } else {
            for slot in row_buf.iter_mut() {
                first.read_exact(&mut b).map_err(io)?;
                *slot = f64::from_le_bytes(b);
            }
        }
        let where_ = || format!("row {row}");
        let s = tracker.fill(&layout, row_buf.iter().map(|&v| Ok(v)), &where_)?;
        f(&s)?;
    }
    let meta = opts.rate_hz.or(sidecar.and_then(|s| s.rate_hz));
    tracker.finish(&layout, meta)
}

/// Column names and data in file order: time, fb1..fb6, acc1..acc6, fm1..fm6 (time when
/// the record has times, fm when it has motor forces).
fn columns(d: &Record) -> Result<Vec<(&'static str, &[f64])>> {
    let mut cols: Vec<(&'static str, &[f64])> = Vec::new();
    if !d.t.is_empty() {
        cols.push((TIME, &d.t));
    }
    for (name, c) in FB.iter().zip(&d.fb) {
        cols.push((name, c));
    }
    for (name, c) in ACC.iter().zip(&d.acc) {
        cols.push((name, c));
    }
    if let Some(fm) = &d.fm {
        for (name, c) in FM.iter().zip(fm) {
            cols.push((name, c));
        }
    }
    let n = d.len();
    if let Some((name, c)) = cols.iter().find(|(_, c)| c.len() != n) {
        return Err(Error::input(format!(
            "dataset: channel {name} has {} samples, fb1 has {n}",
            c.len()
        )));
    }
    Ok(cols)
}

/// Write a dataset as CSV (`# rate_hz=...` comment, header row, one row per sample; values
/// in shortest round-trip form), atomically.
///
/// # Errors
/// [`Error::Input`] if channel lengths differ; [`Error::Runtime`] on IO failure.
pub fn write_csv(path: &Path, d: &Record) -> Result<()> {
    use std::fmt::Write as _;
    let cols = columns(d)?;
    let mut s = String::with_capacity(d.len() * cols.len() * 20 + 200);
    let _ = writeln!(s, "# rate_hz={}", d.rate_hz);
    let names: Vec<&str> = cols.iter().map(|(n, _)| *n).collect();
    s.push_str(&names.join(","));
    s.push('\n');
    for k in 0..d.len() {
        for (c, (_, col)) in cols.iter().enumerate() {
            if c > 0 {
                s.push(',');
            }
            let _ = write!(s, "{}", col.get(k).copied().unwrap_or(f64::NAN));
        }
        s.push('\n');
    }
    write_atomic(path, s.as_bytes())
}

/// Write a dataset as a C-order float64 NPY file plus its sidecar `FILE.npy.json`
/// (column names, rate), both atomically.
///
/// # Errors
/// As [`write_csv`].
pub fn write_npy(path: &Path, d: &Record) -> Result<()> {
    let cols = columns(d)?;
    let n = d.len();
    let mut header = format!(
        "{{'descr': '<f8', 'fortran_order': False, 'shape': ({n}, {}), }}",
        cols.len()
    );
    // Pad so that magic (6) + version (2) + length (2) + header + '\n' is a multiple of 64.
    while (10 + header.len() + 1) % 64 != 0 {
        header.push(' ');
    }
    header.push('\n');
    let mut bytes = Vec::with_capacity(10 + header.len() + n * cols.len() * 8);
    bytes.extend_from_slice(b"\x93NUMPY\x01\x00");
    bytes.extend_from_slice(&(header.len() as u16).to_le_bytes());
    bytes.extend_from_slice(header.as_bytes());
    for k in 0..n {
        for (_, col) in &cols {
            bytes.extend_from_slice(&col.get(k).copied().unwrap_or(f64::NAN).to_le_bytes());
        }
    }
    write_atomic(path, &bytes)?;
    write_json(
        &sidecar_path(path),
        &Sidecar {
            columns: cols.iter().map(|(n, _)| n.to_string()).collect(),
            rate_hz: Some(d.rate_hz),
        },
    )
}

/// Append the finite `v` to `out` exactly as Rust's `{}` (`Display`) prints it: the shortest
/// digit string that reads back to the same `f64` (the closest such string to the exact
/// value), in positional notation with no exponent, no trailing `.0` (`1`, `-0`, `0.00025`,
/// `1000000000000000000000`). The digits come from `ryu` (the same shortest, closest digits
/// as the standard library's Grisu/Dragon, and several times faster); only the notation is
/// rewritten here. Checked against `format!("{v}")` on random bit patterns, random short
/// decimals and the binade edges (tests below).
fn push_display(v: f64, out: &mut Vec<u8>, buf: &mut ryu::Buffer) {
    let s = buf.format_finite(v).as_bytes();
    if !tie_possible(v) && memchr::memchr(b'e', s).is_none() {
        // `0.000DDD` and `DDD.DDD` are Display's own spelling; `DDD000.0` and `0.0` lose `.0`
        out.extend_from_slice(s.strip_suffix(b".0").unwrap_or(s));
        return;
    }
    let (neg, s) = match s.split_first() {
        Some((b'-', rest)) => (true, rest),
        _ => (false, s),
    };
    // ryu prints `D.DDDeX`, `DDD.DDD`, `0.000DDD` or `DDD.0`: split off the exponent
    let (mant, exp) = match memchr::memchr(b'e', s) {
        Some(i) => {
            let e = s.get(i + 1..).unwrap_or(&[]);
            let (sign, e) = match e.split_first() {
                Some((b'-', rest)) => (-1i32, rest),
                _ => (1, e),
            };
            let mag = e
                .iter()
                .fold(0i32, |a, &d| a * 10 + i32::from(d.wrapping_sub(b'0')));
            (s.get(..i).unwrap_or(&[]), sign * mag)
        }
        None => (s, 0),
    };
    // digits without the point, leading and trailing zeros; `point`: the value is
    // 0.DIGITS * 10^point
    let mut digits = [0u8; 24];
    let mut n = 0usize;
    let mut point = exp;
    let mut seen_point = false;
    for &c in mant {
        if c == b'.' {
            seen_point = true;
            continue;
        }
        if n == 0 && c == b'0' {
            if seen_point {
                point -= 1;
            }
            continue;
        }
        if !seen_point {
            point += 1;
        }
        if let Some(d) = digits.get_mut(n) {
            *d = c;
            n += 1;
        }
    }
    while n > 0 && digits.get(n - 1) == Some(&b'0') {
        n -= 1;
    }
    // ryu breaks an exact tie between two shortest candidates to even, the standard
    // library up (dragon.rs, format_shortest): d + 1/2 exactly -> d + 1
    if n >= 16
        && digits
            .get(n - 1)
            .is_some_and(|c| (c - b'0').is_multiple_of(2))
        && tie_above(v, digits.get(..n).unwrap_or(&[]), point)
        && let Some(last) = digits.get_mut(n - 1)
    {
        *last += 1;
    }
    if neg {
        out.push(b'-');
    }
    let digits = digits.get(..n).unwrap_or(&[]);
    if digits.is_empty() {
        out.push(b'0');
    } else if point <= 0 {
        out.extend_from_slice(b"0.");
        out.resize(out.len() + point.unsigned_abs() as usize, b'0');
        out.extend_from_slice(digits);
    } else if (point as usize) < n {
        let (int, frac) = digits.split_at(point as usize);
        out.extend_from_slice(int);
        out.push(b'.');
        out.extend_from_slice(frac);
    } else {
        out.extend_from_slice(digits);
        out.resize(out.len() + (point as usize - n), b'0');
    }
}

/// `|v| = m 2^e` with `m` odd (exact integers), `None` for zero; the decomposition that
/// [`tie_possible`] and [`tie_above`] work on.
fn odd_mantissa(v: f64) -> Option<(u128, i32)> {
    let bits = v.to_bits();
    let (frac, exp) = (bits & ((1 << 52) - 1), ((bits >> 52) & 0x7ff) as i32);
    let (m, e) = if exp == 0 {
        (frac, -1074)
    } else {
        (frac | (1 << 52), exp - 1075)
    };
    if m == 0 {
        return None;
    }
    let tz = m.trailing_zeros();
    Some((u128::from(m >> tz), e + tz as i32))
}

/// Whether `v` can be a tie between two shortest strings at all (a cheap necessary condition
/// for [`tie_above`]): a tie's exact value is `D * 10^q` with `D` of `n + 1` digits ending in
/// 5, where `n` (16 or 17) is the shortest length. With `|v| = m 2^e`, `m` odd: for `e >= 0`
/// the exact value is an integer, `m = D 5^q < 2^53` has at most 16 digits, no tie; for
/// `e = -k < 0` it is `m 5^k / 10^k` with `m 5^k` not divisible by 10, so it has as many
/// significant digits as `m 5^k`, which must be 17 or 18: `10^16 <= m 5^k < 10^18` (`k <= 25`).
fn tie_possible(v: f64) -> bool {
    let Some((m, e)) = odd_mantissa(v) else {
        return false;
    };
    if !(-25..0).contains(&e) {
        return false;
    }
    let exact = m * 5u128.pow(e.unsigned_abs());
    (10u128.pow(16)..10u128.pow(18)).contains(&exact)
}

/// Whether `|v|` is exactly `(DIGITS + 1/2) * 10^(point - len)`, i.e. `DIGITS5 * 10^q` with
/// `q = point - len - 1`. With `|v| = m 2^e` (`m` odd) and `D = DIGITS5` (odd): equal iff
/// `e == q` and `m * 5^-q == D` (`q < 0`) or `m == D * 5^q` (`q >= 0`), in exact integers.
fn tie_above(v: f64, digits: &[u8], point: i32) -> bool {
    let Some((m, e)) = odd_mantissa(v) else {
        return false;
    };
    let d = digits
        .iter()
        .fold(0u128, |a, &c| a * 10 + u128::from(c - b'0'))
        * 10
        + 5;
    let q = point - digits.len() as i32 - 1;
    if e != q {
        return false;
    }
    let pow5 = |k: u32| 5u128.checked_pow(k);
    if q < 0 {
        pow5(q.unsigned_abs()).and_then(|p| m.checked_mul(p)) == Some(d)
    } else {
        pow5(q.unsigned_abs()).and_then(|p| d.checked_mul(p)) == Some(m)
    }
}

/// A table written row by row, in constant memory, into a staged temporary of
/// [`crate::output::Staged`] (renamed into place by the set's commit, removed if the run
/// fails): the streaming form of [`write_csv`] and [`write_npy`], byte for byte the same file
/// for the same columns and values.
///
/// * CSV ([`RowWriter::csv`]): an optional `# rate_hz=R` comment, the header, one line per
///   row, values in shortest round-trip form (`{}`), comma separated.
/// * NPY ([`RowWriter::npy`]): a C-order float64 array whose row count is given up front (a
///   run that writes another count fails at [`RowWriter::finish`]), and its sidecar
///   `FILE.npy.json` staged in the same set.
///
/// Every value is checked: a non-finite one is refused (naming the file, row and column),
/// so no `NaN`/`inf` ever reaches a dataset.
#[derive(Debug)]
pub struct RowWriter {
    w: std::io::BufWriter<File>,
    path: PathBuf,
    names: Vec<String>,
    npy_rows: Option<u64>,
    rows: u64,
    line: Vec<u8>,
}

impl RowWriter {
    fn create(staged: &mut crate::output::Staged, path: &Path, names: &[String]) -> Result<Self> {
        let tmp = staged.path(path)?;
        let f = File::create(&tmp)
            .map_err(|e| Error::runtime(format!("cannot write {}: {e}", path.display())))?;
        Ok(Self {
            w: std::io::BufWriter::with_capacity(1 << 16, f),
            path: path.to_path_buf(),
            names: names.to_vec(),
            npy_rows: None,
            rows: 0,
            line: Vec::new(),
        })
    }

    fn io(&self, e: std::io::Error) -> Error {
        Error::runtime(format!("cannot write {}: {e}", self.path.display()))
    }

    /// A CSV table with columns `names` at `path` (staged in `staged`), starting with the
    /// comment `# rate_hz=R` when `rate_hz` is given (as [`write_csv`] does).
    ///
    /// # Errors
    /// [`Error::Runtime`] when the temporary cannot be created or written.
    pub fn csv(
        staged: &mut crate::output::Staged,
        path: &Path,
        rate_hz: Option<f64>,
        names: &[String],
    ) -> Result<Self> {
        use std::io::Write as _;
        let mut me = Self::create(staged, path, names)?;
        let mut head = String::new();
        if let Some(r) = rate_hz {
            head.push_str(&format!("# rate_hz={r}\n"));
        }
        head.push_str(&names.join(","));
        head.push('\n');
        me.w.write_all(head.as_bytes()).map_err(|e| me.io(e))?;
        Ok(me)
    }

    /// A C-order float64 NPY array of `rows` rows and the columns `names` at `path`, with its
    /// sidecar `{"columns": names, "rate_hz": rate_hz}` (pretty JSON, ending in a newline when
    /// `sidecar_newline`, as [`write_npy`] writes it), both staged in `staged`.
    ///
    /// # Errors
    /// [`Error::Input`] for a non-finite rate; [`Error::Runtime`] when a temporary cannot
    /// be created or written.
    pub fn npy(
        staged: &mut crate::output::Staged,
        path: &Path,
        rows: u64,
        names: &[String],
        rate_hz: f64,
        sidecar_newline: bool,
    ) -> Result<Self> {
        use std::io::Write as _;
        let mut text = crate::output::to_json(&Sidecar {
            columns: names.to_vec(),
            rate_hz: Some(rate_hz),
        })?;
        if sidecar_newline {
            text.push('\n');
        }
        let side = sidecar_path(path);
        let side_tmp = staged.path(&side)?;
        std::fs::write(&side_tmp, text)
            .map_err(|e| Error::runtime(format!("cannot write {}: {e}", side.display())))?;
        let mut me = Self::create(staged, path, names)?;
        let mut header = format!(
            "{{'descr': '<f8', 'fortran_order': False, 'shape': ({rows}, {}), }}",
            names.len()
        );
        while (10 + header.len() + 1) % 64 != 0 {
            header.push(' ');
        }
        header.push('\n');
        let len = u16::try_from(header.len()).map_err(|_| {
            Error::input(format!(
                "{}: {} columns make an NPY header over 65535 bytes",
                path.display(),
                names.len()
            ))
        })?;
        let mut b = b"\x93NUMPY\x01\x00".to_vec();
        b.extend_from_slice(&len.to_le_bytes());
        b.extend_from_slice(header.as_bytes());
        me.w.write_all(&b).map_err(|e| me.io(e))?;
        me.npy_rows = Some(rows);
        Ok(me)
    }

    /// Append one row (one value per column).
    ///
    /// # Errors
    /// [`Error::Input`] naming the file, row (1-based) and column when a value is not finite;
    /// [`Error::Runtime`] for a row of the wrong width or an IO failure.
    pub fn row(&mut self, values: &[f64]) -> Result<()> {
        use std::io::Write as _;
        if values.len() != self.names.len() {
            return Err(Error::runtime(format!(
                "{}: row {} has {} values for {} columns",
                self.path.display(),
                self.rows + 1,
                values.len(),
                self.names.len()
            )));
        }
        if let Some((c, v)) = values.iter().enumerate().find(|(_, v)| !v.is_finite()) {
            return Err(Error::input(format!(
                "{}: row {}, column {} ({}): the result {v} is not finite; the inputs are out of the range this computation can represent (nothing written)",
                self.path.display(),
                self.rows + 1,
                c + 1,
                self.names.get(c).map_or("?", String::as_str)
            )));
        }
        self.rows += 1;
        let res = if self.npy_rows.is_some() {
            values
                .iter()
                .try_for_each(|v| self.w.write_all(&v.to_le_bytes()))
        } else {
            self.line.clear();
            let mut fmt = ryu::Buffer::new();
            for (j, &v) in values.iter().enumerate() {
                if j > 0 {
                    self.line.push(b',');
                }
                push_display(v, &mut self.line, &mut fmt);
            }
            self.line.push(b'\n');
            self.w.write_all(&self.line)
        };
        res.map_err(|e| self.io(e))
    }

    /// Flush the buffer and sync the data written so far to disk (what [`RowWriter::finish`]
    /// then has left to sync is only what came after).
    fn sync_so_far(&mut self) -> Result<()> {
        use std::io::Write as _;
        self.w.flush().map_err(|e| self.io(e))?;
        self.w.get_ref().sync_data().map_err(|e| self.io(e))
    }

    /// Rows written so far.
    pub fn rows(&self) -> u64 {
        self.rows
    }

    /// Flush and sync the temporary (the staged set still has to be committed); returns the
    /// number of rows.
    ///
    /// # Errors
    /// [`Error::Runtime`] on IO failure, or when an NPY array got another number of rows
    /// than its header states.
    pub fn finish(self) -> Result<u64> {
        use std::io::Write as _;
        if let Some(n) = self.npy_rows
            && n != self.rows
        {
            return Err(Error::runtime(format!(
                "{}: the NPY header states {n} rows, {} were written",
                self.path.display(),
                self.rows
            )));
        }
        let (path, rows) = (self.path.clone(), self.rows);
        let f = self
            .w
            .into_inner()
            .map_err(|e| Error::runtime(format!("cannot write {}: {e}", path.display())))?;
        f.sync_all()
            .map_err(|e| Error::runtime(format!("cannot write {}: {e}", path.display())))?;
        let _ = (&f).flush();
        Ok(rows)
    }
}

/// Rows per block handed from [`PipedRows::row`] to the writer thread.
const PIPE_ROWS: usize = 512;

/// Blocks in flight between [`PipedRows`] and its thread (memory: `PIPE_BLOCKS` blocks of
/// [`PIPE_ROWS`] rows, whatever the table's length; room for the caller to go on while the
/// thread waits for a sync).
const PIPE_BLOCKS: usize = 16;

/// Blocks between two syncs of the data written so far on the writer thread.
const PIPE_SYNC_BLOCKS: usize = 8;

/// A block of rows: `rows` rows of the writer's width, flattened.
type PipeBlock = (Vec<f64>, usize);

/// The writer thread's result: the writer, or the 1-based row that failed and its error.
type PipeResult = std::result::Result<RowWriter, (u64, Error)>;

/// A [`RowWriter`] on a thread of its own ([`RowWriter::piped`]): [`PipedRows::row`] only
/// copies the values into a block, and full blocks go through a bounded channel to the
/// thread that checks, formats and writes them with [`RowWriter::row`], in order. The file
/// is byte for byte the one the writer would write on the calling thread, and memory stays
/// constant (a few blocks in flight). The writer's errors (a non-finite value, IO) surface
/// at [`PipedRows::finish`] or [`PipedRows::first_error`] with the row they refer to.
#[derive(Debug)]
pub struct PipedRows {
    tx: Option<std::sync::mpsc::SyncSender<PipeBlock>>,
    spare: std::sync::mpsc::Receiver<Vec<f64>>,
    thread: Option<std::thread::JoinHandle<PipeResult>>,
    block: Vec<f64>,
    in_block: usize,
    width: usize,
    rows: u64,
    path: PathBuf,
}

impl RowWriter {
    /// Move this writer to a thread of its own (see [`PipedRows`]).
    ///
    /// # Errors
    /// [`Error::Runtime`] when the thread cannot be started.
    pub fn piped(self) -> Result<PipedRows> {
        let (tx, rx) = std::sync::mpsc::sync_channel::<PipeBlock>(PIPE_BLOCKS);
        let (back, spare) = std::sync::mpsc::sync_channel::<Vec<f64>>(PIPE_BLOCKS + 2);
        let (width, path) = (self.names.len(), self.path.clone());
        let mut w = self;
        let thread = std::thread::Builder::new()
            .name("rows".into())
            .spawn(move || -> PipeResult {
                let mut since_sync = 0usize;
                while let Ok((block, rows)) = rx.recv() {
                    for k in 0..rows {
                        let row = block.get(k * width..(k + 1) * width).unwrap_or(&[]);
                        w.row(row).map_err(|e| (w.rows + 1, e))?;
                    }
                    let _ = back.try_send(block);
                    // start the disk writes on this thread while the caller computes, so
                    // that the final sync of `finish` finds little left to write
                    since_sync += 1;
                    if since_sync == PIPE_SYNC_BLOCKS {
                        since_sync = 0;
                        w.sync_so_far().map_err(|e| (w.rows, e))?;
                    }
                }
                Ok(w)
            })
            .map_err(|e| Error::runtime(format!("cannot write {}: {e}", path.display())))?;
        Ok(PipedRows {
            tx: Some(tx),
            spare,
            thread: Some(thread),
            block: Vec::with_capacity(PIPE_ROWS * width),
            in_block: 0,
            width,
            rows: 0,
            path,
        })
    }
}

impl PipedRows {
    /// Append one row (one value per column), as [`RowWriter::row`]; the values are checked
    /// and written on the writer's thread.
    ///
    /// # Errors
    /// [`Error::Runtime`] for a row of the wrong width, or when the writer's thread has
    /// stopped (its own error, with its row, is returned by [`PipedRows::finish`] and
    /// [`PipedRows::first_error`]).
    pub fn row(&mut self, values: &[f64]) -> Result<()> {
        if values.len() != self.width {
            return Err(Error::runtime(format!(
                "{}: row {} has {} values for {} columns",
                self.path.display(),
                self.rows + 1,
                values.len(),
                self.width
            )));
        }
        self.block.extend_from_slice(values);
        self.in_block += 1;
        self.rows += 1;
        if self.in_block == PIPE_ROWS {
            self.send()?;
        }
        Ok(())
    }

    /// Hand the current block to the thread.
    fn send(&mut self) -> Result<()> {
        let next = self
            .spare
            .try_recv()
            .map(|mut b| {
                b.clear();
                b
            })
            .unwrap_or_else(|_| Vec::with_capacity(PIPE_ROWS * self.width));
        let block = (std::mem::replace(&mut self.block, next), self.in_block);
        self.in_block = 0;
        match self.tx.as_ref().map(|tx| tx.send(block)) {
            Some(Ok(())) => Ok(()),
            _ => Err(Error::runtime(format!(
                "cannot write {}: the writer stopped",
                self.path.display()
            ))),
        }
    }

    /// Send what is left, close the channel and wait for the thread.
    fn join(&mut self) -> PipeResult {
        let stopped = |path: &Path| {
            Error::runtime(format!(
                "cannot write {}: the writer stopped",
                path.display()
            ))
        };
        if self.in_block > 0 {
            let _ = self.send();
        }
        self.tx = None;
        match self.thread.take().map(std::thread::JoinHandle::join) {
            Some(Ok(r)) => r,
            _ => Err((self.rows, stopped(&self.path))),
        }
    }

    /// Write the rows still in flight, then [`RowWriter::finish`].
    ///
    /// # Errors
    /// The writer's first error, else those of [`RowWriter::finish`].
    pub fn finish(mut self) -> Result<u64> {
        self.join().map_err(|(_, e)| e)?.finish()
    }

    /// Write the rows still in flight and stop, without finishing the file (a run that
    /// failed elsewhere): the writer's first error and its 1-based row, if any.
    pub fn first_error(mut self) -> Option<(u64, Error)> {
        self.join().err()
    }
}

impl Drop for PipedRows {
    fn drop(&mut self) {
        if self.thread.is_some() {
            let _ = self.join();
        }
    }
}

/// A cheap guess of what [`for_each_excitation`] will find, without parsing the numbers: the
/// data lines counted (non-empty, not `#`), the `time` fields of the first and the last one
/// parsed, the rate computed as [`for_each_excitation`] computes it (else the `rate_hz`
/// comment). `None` when the file is not a regular file or the guess cannot be made. Only a
/// guess: a caller that streams on it compares it with the pass's [`ExcitationInfo`] and
/// falls back on a disagreement (a file the guess misreads costs a second pass, never a
/// different result). Constant memory (blocks of [`crate::numcsv::BLOCK`] bytes).
pub fn excitation_hint(path: &Path) -> Option<ExcitationInfo> {
    let table = crate::numcsv::Table::open(path, String::new()).ok()?;
    let ti = table.names.iter().position(|h| h == TIME);
    let (header_line, meta_rate) = (table.header_line, table.rate_hz);
    drop(table);
    let mut file = File::open(path).ok()?;
    if !file.metadata().ok()?.is_file() {
        return None;
    }
    let mut buf = vec![0u8; crate::numcsv::BLOCK];
    let (mut carry, mut line_no, mut rows) = (Vec::new(), 0u64, 0u64);
    let (mut first, mut last): (Option<Vec<u8>>, Vec<u8>) = (None, Vec::new());
    let mut on_line = |line: &[u8]| {
        line_no += 1;
        let line = line.strip_suffix(b"\r").unwrap_or(line);
        if line_no <= header_line || line.is_empty() || line.first() == Some(&b'#') {
            return;
        }
        rows += 1;
        if first.is_none() {
            first = Some(line.to_vec());
        }
        last.clear();
        last.extend_from_slice(line);
    };
    loop {
        let n = file.read(&mut buf).ok()?;
        let chunk = buf.get(..n)?;
        if n == 0 {
            if !carry.is_empty() {
                on_line(&carry);
            }
            break;
        }
        let mut start = 0;
        for nl in memchr::memchr_iter(b'\n', chunk) {
            let piece = chunk.get(start..nl)?;
            if carry.is_empty() {
                on_line(piece);
            } else {
                carry.extend_from_slice(piece);
                on_line(&carry);
                carry.clear();
            }
            start = nl + 1;
        }
        carry.extend_from_slice(chunk.get(start..)?);
    }
    let time = |line: &[u8]| -> Option<f64> {
        let field = line.split(|&b| b == b',').nth(ti?)?;
        let field = std::str::from_utf8(field).ok()?.trim();
        let field = field
            .strip_prefix('"')
            .and_then(|f| f.strip_suffix('"'))
            .unwrap_or(field);
        field.trim().parse().ok()
    };
    let rate_hz = match ti {
        Some(_) if rows >= 2 => (rows - 1) as f64 / (time(&last)? - time(first.as_deref()?)?),
        Some(_) => return None,
        None => meta_rate?,
    };
    Some(ExcitationInfo { rate_hz, rows })
}

#[cfg(test)]
mod tests {
    use super::*;

    fn sample_dataset(n: usize, with_fm: bool) -> Record {
        let ch = |k: usize| {
            (0..n)
                .map(|i| ((i * 7 + k * 3) % 11) as f64 * 0.25 - 1.0 + k as f64)
                .collect::<Vec<_>>()
        };
        Record {
            rate_hz: 5000.0,
            t: (0..n).map(|i| i as f64 / 5000.0).collect(),
            fb: std::array::from_fn(ch),
            acc: std::array::from_fn(|k| ch(k + 6)),
            fm: with_fm.then(|| std::array::from_fn(|k| ch(k + 12))),
            clips: None,
        }
    }

    #[test]
    fn row_writer_is_byte_identical_to_write_csv_and_write_npy() {
        let dir = tempfile::tempdir().unwrap();
        let d = sample_dataset(257, true);
        let cols = columns(&d).unwrap();
        let names: Vec<String> = cols.iter().map(|(n, _)| n.to_string()).collect();
        let (a, b) = (dir.path().join("a.csv"), dir.path().join("b.csv"));
        let (c, e) = (dir.path().join("a.npy"), dir.path().join("b.npy"));
        write_csv(&a, &d).unwrap();
        write_npy(&c, &d).unwrap();
        let mut staged = crate::output::Staged::new();
        let mut wc = RowWriter::csv(&mut staged, &b, Some(d.rate_hz), &names).unwrap();
        let mut wn =
            RowWriter::npy(&mut staged, &e, d.len() as u64, &names, d.rate_hz, true).unwrap();
        for k in 0..d.len() {
            let row: Vec<f64> = cols.iter().map(|(_, c)| c[k]).collect();
            wc.row(&row).unwrap();
            wn.row(&row).unwrap();
        }
        assert!(!b.exists(), "staged output visible before the commit");
        assert_eq!(wc.finish().unwrap(), 257);
        assert_eq!(wn.finish().unwrap(), 257);
        staged.commit().unwrap();
        assert_eq!(std::fs::read(&a).unwrap(), std::fs::read(&b).unwrap());
        assert_eq!(std::fs::read(&c).unwrap(), std::fs::read(&e).unwrap());
        assert_eq!(
            std::fs::read(sidecar_path(&c)).unwrap(),
            std::fs::read(sidecar_path(&e)).unwrap()
        );
    }

    #[test]
    fn row_writer_refuses_non_finite_and_a_short_npy_and_leaves_nothing() {
        let dir = tempfile::tempdir().unwrap();
        let names = vec!["time".to_string(), "fb1".to_string()];
        let p = dir.path().join("x.csv");
        {
            let mut staged = crate::output::Staged::new();
            let mut w = RowWriter::csv(&mut staged, &p, None, &names).unwrap();
            w.row(&[0.0, 1.0]).unwrap();
            let err = w.row(&[1.0, f64::INFINITY]).unwrap_err().to_string();
            assert!(err.contains("row 2, column 2 (fb1)"), "{err}");
        }
        let q = dir.path().join("x.npy");
        {
            let mut staged = crate::output::Staged::new();
            let mut w = RowWriter::npy(&mut staged, &q, 3, &names, 10.0, true).unwrap();
            w.row(&[0.0, 1.0]).unwrap();
            assert!(w.finish().unwrap_err().to_string().contains("3 rows"));
        }
        let left: Vec<_> = std::fs::read_dir(dir.path()).unwrap().collect();
        assert!(left.is_empty(), "left {left:?}");
    }

    #[test]
    fn csv_and_npy_round_trip() {
        let dir = tempfile::tempdir().unwrap();
        for fm in [false, true] {
            let d = sample_dataset(300, fm);
            let p = dir.path().join("d.csv");
            write_csv(&p, &d).unwrap();
            assert_eq!(read(&p, &ReadOptions::default()).unwrap(), d);
            let q = dir.path().join("d.npy");
            write_npy(&q, &d).unwrap();
            assert_eq!(read(&q, &ReadOptions::default()).unwrap(), d);
        }
    }

    #[test]
    fn npy_fortran_order_and_columns_flag() {
        let dir = tempfile::tempdir().unwrap();
        let d = sample_dataset(50, false);
        let cols = columns(&d).unwrap();
        let names: Vec<String> = cols.iter().map(|(n, _)| n.to_string()).collect();
        let mut header = format!(
            "{{'descr': '<f8', 'fortran_order': True, 'shape': ({}, {}), }}",
            d.len(),
            cols.len()
        );
        while (10 + header.len() + 1) % 64 != 0 {
            header.push(' ');
        }
        header.push('\n');
        let mut bytes = b"\x93NUMPY\x01\x00".to_vec();
        bytes.extend_from_slice(&(header.len() as u16).to_le_bytes());
        bytes.extend_from_slice(header.as_bytes());
        for (_, c) in &cols {
            for v in c.iter() {
                bytes.extend_from_slice(&v.to_le_bytes());
            }
        }
        let p = dir.path().join("f.npy");
        std::fs::write(&p, bytes).unwrap();
        let opts = ReadOptions {
            rate_hz: None,
            columns: Some(names),
            map: None,
        };
        let back = read(&p, &opts).unwrap();
        assert_eq!(back, d);
    }

    /// `push_display` prints every value byte for byte as `format!("{v}")` does: random bit
    /// patterns (every binade, subnormals), random short decimals (the values CSV files
    /// hold), both neighbours of every power of two and of ten, small odd multiples of powers
    /// of two (where the exact value can be a tie between two shortest strings), and the
    /// extremes.
    #[test]
    fn push_display_is_byte_identical_to_display() {
        let mut x = 0x9E37_79B9_7F4A_7C15u64;
        let mut next = move || {
            x ^= x << 13;
            x ^= x >> 7;
            x ^= x << 17;
            x
        };
        let mut vals: Vec<f64> = vec![0.0, -0.0, f64::MIN_POSITIVE, f64::MAX, f64::MIN];
        vals.extend([
            1.0,
            -1.0,
            0.1,
            0.2,
            0.3,
            1e21,
            1e22,
            1e-7,
            5e-324,
            123456789012345680.0,
        ]);
        for e in -1074..=1023 {
            let p = 2f64.powi(e);
            vals.extend([
                p,
                f64::from_bits(p.to_bits() + 1),
                f64::from_bits(p.to_bits() - 1),
            ]);
        }
        for e in -323..=308 {
            let p: f64 = format!("1e{e}").parse().unwrap();
            vals.extend([
                p,
                f64::from_bits(p.to_bits() + 1),
                f64::from_bits(p.to_bits() - 1),
            ]);
        }
        // exact ties (17 digits + a final 5) are small odd multiples of powers of two
        for m in (1..1u64 << 14).step_by(2) {
            for e in -64..=80 {
                vals.push(m as f64 * 2f64.powi(e));
            }
        }
        for _ in 0..300_000 {
            let v = f64::from_bits(next());
            if v.is_finite() {
                vals.push(v);
            }
            let digits = next() % 10_000_000;
            let e = (next() % 40) as i32 - 25;
            vals.push(format!("{digits}e{e}").parse().unwrap());
            vals.push(-((next() % 100_000) as f64) * 1e-4);
        }
        let (mut out, mut buf) = (Vec::new(), ryu::Buffer::new());
        for v in vals.into_iter().filter(|v| v.is_finite()) {
            out.clear();
            push_display(v, &mut out, &mut buf);
            assert_eq!(
                String::from_utf8_lossy(&out),
                format!("{v}"),
                "{:#x}",
                v.to_bits()
            );
        }
    }

    /// A piped writer writes the bytes of the writer on the calling thread (CSV and NPY, a
    /// row count that is not a multiple of the block), and a non-finite value comes back
    /// with its row and the writer's own message.
    #[test]
    fn piped_rows_write_the_row_writers_bytes_and_name_the_failing_row() {
        let dir = tempfile::tempdir().unwrap();
        let names: Vec<String> = ["time", "a", "b"].map(String::from).to_vec();
        let rows = 3 * PIPE_ROWS + 17;
        let value = |k: usize, c: usize| (k as f64 * 0.37 + c as f64).sin() * 1e-3;
        for npy in [false, true] {
            let mut bytes = Vec::new();
            for piped in [false, true] {
                let p = dir
                    .path()
                    .join(format!("t{piped}.{}", if npy { "npy" } else { "csv" }));
                let mut staged = crate::output::Staged::new();
                let w = if npy {
                    RowWriter::npy(&mut staged, &p, rows as u64, &names, 10.0, true).unwrap()
                } else {
                    RowWriter::csv(&mut staged, &p, Some(10.0), &names).unwrap()
                };
                if piped {
                    let mut w = w.piped().unwrap();
                    for k in 0..rows {
                        w.row(&[k as f64, value(k, 0), value(k, 1)]).unwrap();
                    }
                    assert_eq!(w.finish().unwrap(), rows as u64);
                } else {
                    let mut w = w;
                    for k in 0..rows {
                        w.row(&[k as f64, value(k, 0), value(k, 1)]).unwrap();
                    }
                    assert_eq!(w.finish().unwrap(), rows as u64);
                }
                staged.commit().unwrap();
                bytes.push(std::fs::read(&p).unwrap());
            }
            assert!(bytes[0] == bytes[1], "npy {npy}: piped bytes differ");
        }
        let p = dir.path().join("bad.csv");
        let mut staged = crate::output::Staged::new();
        let mut direct = RowWriter::csv(&mut staged, &p, None, &names).unwrap();
        let q = dir.path().join("bad2.csv");
        let mut piped = RowWriter::csv(&mut staged, &q, None, &names)
            .unwrap()
            .piped()
            .unwrap();
        let mut want = None;
        for k in 0..rows {
            let v = if k == 1000 { f64::NAN } else { 1.0 };
            if want.is_none()
                && let Err(e) = direct.row(&[0.0, v, 1.0])
            {
                want = Some(e.to_string());
            }
            if piped.row(&[0.0, v, 1.0]).is_err() {
                break;
            }
        }
        let (row, e) = piped.first_error().unwrap();
        assert_eq!(row, 1001);
        assert_eq!(Some(e.to_string().replace("bad2.csv", "bad.csv")), want);
        assert!(want.unwrap().contains("row 1001, column 2"));
    }

    /// The hint of a one-pass read is what the pass finds, for plain files and for BOM,
    /// CRLF, comments, empty lines, quoted times and no final line end; no hint without a
    /// rate.
    #[test]
    fn excitation_hint_is_what_the_pass_finds() {
        let dir = tempfile::tempdir().unwrap();
        let body = |nl: &str, quote: bool| {
            let mut t = String::new();
            for k in 0..2500 {
                let time = format!("{}", k as f64 / 4800.0);
                let time = if quote { format!("\"{time}\"") } else { time };
                t.push_str(&format!("{time},1,2,3,4,5,{k}{nl}"));
                if k % 700 == 3 {
                    t.push_str(&format!("# c{nl}{nl}"));
                }
            }
            t
        };
        let head = "time,fm1,fm2,fm3,fm4,fm5,fm6";
        let files = [
            format!("{head}\n{}", body("\n", false)),
            format!(
                "\u{feff}# x\n\n# rate_hz=4800\n{head}\r\n{}",
                body("\r\n", true)
            ),
            format!("{head}\n{}", body("\n", false).trim_end()),
            format!("{head}\n{}\n\n# end\n", body("\n", false)),
            format!(
                "# rate_hz=4800\nfm1,fm2,fm3,fm4,fm5,fm6\n{}",
                "1,2,3,4,5,6\n".repeat(99)
            ),
        ];
        for (i, text) in files.iter().enumerate() {
            let p = dir.path().join(format!("e{i}.csv"));
            std::fs::write(&p, text).unwrap();
            let info = for_each_excitation(&p, |_| Ok(())).unwrap();
            assert_eq!(excitation_hint(&p), Some(info), "file {i}");
        }
        let p = dir.path().join("no_rate.csv");
        std::fs::write(&p, "fm1,fm2,fm3,fm4,fm5,fm6\n1,2,3,4,5,6\n1,2,3,4,5,6\n").unwrap();
        assert_eq!(excitation_hint(&p), None);
        assert_eq!(excitation_hint(&dir.path().join("missing.csv")), None);
    }

    /// Every pass of [`TwoPass`] gives the samples of a fresh parse, bit for bit, whether
    /// the second pass replays the spill or (the spill outgrowing the CSV: short cells)
    /// parses again.
    #[test]
    fn two_pass_replays_the_parsed_samples_bit_for_bit_or_parses_again() {
        let dir = tempfile::tempdir().unwrap();
        let bits = |s: &Sample| -> Vec<u64> {
            s.t.iter()
                .chain(&s.fb)
                .chain(&s.acc)
                .chain(s.fm.iter().flatten())
                .map(|v| v.to_bits())
                .collect()
        };
        let long = dir.path().join("long.csv");
        let mut d = sample_dataset(10_000, true);
        for (c, ch) in d.fb.iter_mut().chain(&mut d.acc).enumerate() {
            for (k, v) in ch.iter_mut().enumerate() {
                *v = (k as f64 * 0.37 + c as f64).sin(); // 17 significant digits
            }
        }
        write_csv(&long, &d).unwrap();
        let mut short =
            String::from("# rate_hz=100\nfb1,fb2,fb3,fb4,fb5,fb6,acc1,acc2,acc3,acc4,acc5,acc6\n");
        for k in 0..3000 {
            let row: Vec<String> = (0..12)
                .map(|c| ((k * 7 + c * 3) % 10).to_string())
                .collect();
            short.push_str(&row.join(","));
            short.push('\n');
        }
        let short_p = dir.path().join("short.csv");
        std::fs::write(&short_p, short).unwrap();
        for (p, spills) in [(&long, true), (&short_p, false)] {
            let mut want = Vec::new();
            let sum = for_each_sample(p, &ReadOptions::default(), |s| {
                want.push(bits(s));
                Ok(())
            })
            .unwrap();
            let mut tp = TwoPass::new(p, &ReadOptions::default());
            for k in 0..3 {
                let mut got = Vec::new();
                let (s, _) = tp.pass(&mut |s| got.push(bits(s))).unwrap();
                assert_eq!(s, sum);
                assert_eq!(got, want, "{}: pass {}", p.display(), k + 1);
            }
            assert_eq!(tp.spill.is_some(), spills, "{}", p.display());
        }
    }

    /// The reader before the block path: each row through [`Tracker::fill`] (the oracle of
    /// [`Tracker::fill_block`]).
    fn read_csv_rows(
        path: &Path,
        threads: usize,
        mut f: impl FnMut(&Sample) -> Result<()>,
    ) -> Result<Summary> {
        let table = crate::numcsv::Table::open(path, format!("dataset {}", path.display()))?;
        let meta_rate = table.rate_hz;
        let layout = Layout::new(path, table.names.clone())?;
        let parse: Vec<bool> = layout.slots.iter().map(|s| *s != Slot::Ignore).collect();
        let mut tracker = Tracker::new(path, layout.names.len());
        table.for_each_row(&parse, threads, |r| {
            let where_ = || format!("row {} (line {})", r.row, r.line);
            let s = tracker.fill(&layout, r.values.iter().map(|&v| Ok(v)), &where_)?;
            f(&s)
        })?;
        tracker.finish(&layout, meta_rate)
    }

    /// The block path (samples, summary, errors) equals the row path on random datasets
    /// with a bad value at a random place (not finite, time not increasing, not a number,
    /// ragged, a constant channel), on 1 and 2 threads.
    #[test]
    fn block_reader_equals_row_reader_on_random_files() {
        let dir = tempfile::tempdir().unwrap();
        for seed in 1..=7u64 {
            let mut x = seed.wrapping_mul(0x2545_F491_4F6C_DD1D) | 1;
            let mut next = move || {
                x ^= x << 13;
                x ^= x >> 7;
                x ^= x << 17;
                x
            };
            let fm = seed % 2 == 0;
            let mut text = String::from("# rate_hz=1000\ntime,extra,");
            text.push_str(&FB.join(","));
            text.push(',');
            text.push_str(&ACC.join(","));
            if fm {
                text.push(',');
                text.push_str(&FM.join(","));
            }
            text.push('\n');
            let rows = 30_000 + (next() % 5000) as usize;
            let bad = 1000 + (next() as usize) % (rows - 2000);
            let ncols = if fm { 18 } else { 12 };
            for k in 0..rows {
                let mut t = k as f64 / 1000.0;
                let mut cells: Vec<String> = (0..ncols)
                    .map(|c| {
                        if seed == 5 && c == 3 {
                            // constant at zero of both signs: the message names the minimum
                            if (k + c) % 3 == 0 { "-0" } else { "0" }.to_string()
                        } else {
                            format!(
                                "{:.10}",
                                ((next() >> 11) as f64 / (1u64 << 53) as f64 - 0.5) * 10.0
                            )
                        }
                    })
                    .collect();
                if k == bad {
                    match seed {
                        1 => cells[4] = "inf".into(),
                        2 => t = (k as f64 - 1.5) / 1000.0,
                        3 => cells[7] = "x".into(),
                        4 => cells.push("1".into()),
                        6 => cells[2] = "NaN".into(),
                        _ => {}
                    }
                }
                text.push_str(&format!("{t},q,{}\n", cells.join(",")));
            }
            let p = dir.path().join(format!("d{seed}.csv"));
            std::fs::write(&p, &text).unwrap();
            for threads in [1, 2] {
                let mut a = Vec::new();
                let ra = read_csv_rows(&p, threads, |s| {
                    a.push(*s);
                    Ok(())
                });
                let mut b = Vec::new();
                let mut runs = 0;
                let rb = read_csv_blocks(&p, &ReadOptions::default(), threads, |ss| {
                    runs += 1;
                    b.extend_from_slice(ss);
                    Ok(())
                });
                assert!(runs > 1, "seed {seed}");
                let bits = |v: &[Sample]| format!("{v:?}");
                assert_eq!(a.len(), b.len(), "seed {seed}, {threads} threads");
                assert!(bits(&a) == bits(&b), "seed {seed}, {threads} threads");
                match (ra, rb) {
                    (Ok(x), Ok(y)) => {
                        assert_eq!(x, y);
                        assert_eq!(seed, 7, "seed {seed}: no error");
                    }
                    (Err(x), Err(y)) => assert_eq!(x.to_string(), y.to_string()),
                    (x, y) => panic!("seed {seed}: rows {x:?}, blocks {y:?}"),
                }
            }
        }
    }
}
