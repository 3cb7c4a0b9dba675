//! The one CSV front end of flexhex: numeric tables with a header row (datasets, excitations,
//! `mvs` profiles).
//!
//! Grammar, the same for every reader:
//! - an optional UTF-8 byte-order mark at the very start of the file;
//! - lines end in `\n` or `\r\n`; empty lines are skipped;
//! - lines whose first byte is `#` are comments. Before the header a comment
//!   `# rate_hz=5000` (also `rate_hz = 5000`, `rate_hz: 5000`) gives the sample rate; a
//!   `rate_hz` comment that cannot be parsed, a second one that disagrees, or one after the
//!   header is an error (never silently ignored);
//! - the first other line is the header: comma-separated column names, trimmed, optionally
//!   in double quotes;
//! - every data line has as many comma-separated fields as the header; a field is trimmed,
//!   may be in double quotes (`"1.5"`, no line break inside), and is parsed as Rust's
//!   `f64::from_str` does (correctly rounded, so the same bits as before; the fast path is
//!   `fast_float2`, which is also correctly rounded, and any field it does not take whole
//!   goes through `f64::from_str`).
//!
//! Lines are counted physically (1-based: comments, empty lines and the header count), so
//! "line 10" is the tenth line of the file in any editor; rows count data lines only.
//!
//! Reading streams in blocks of [`BLOCK`] bytes split at line ends: memory is constant in the
//! record length. With more than one thread (the `RAYON_NUM_THREADS` variable, else the
//! available parallelism, at most 4) blocks are read and parsed in parallel and handed to the
//! caller in file order, so the rows, their order and every error are those of a sequential
//! read. A regular file is read by position, each chunk its own byte range, by that many
//! threads in all, the calling thread one of them (it parses a chunk whenever the next one
//! in order is not ready, so no thread only waits); a pipe is read by the caller and parsed
//! by workers. The file is not memory-mapped: a map parsed in place saved about 4 % CPU on
//! 2 threads, but every page of it touched stays in the process's resident set (file pages
//! count), so peak RSS grew with the record (134 MB for a 1e6-row excitation), against the
//! constant-memory rule (`tests/cli/stream_simulate_excite.rs`).
//! Plain lines (numbers and commas) are parsed in one pass by a fast path that declines any
//! other line to the general path (see the `numcsv_fast.rs` module doc). A caller that works
//! on many rows at once takes each parsed block whole ([`Table::for_each_block`], row-major
//! values without a copy; the dataset reader does); [`Table::for_each_row`] is the same
//! stream a row at a time.

use crate::error::{Error, Result};
use std::fs::File;
use std::io::Read;
use std::path::Path;

#[path = "numcsv_fast.rs"]
mod fast;

/// Bytes per block read and parsed at once (blocks end at a line end, so a block holds
/// whole lines; a longer line grows its block).
pub const BLOCK: usize = 1 << 18;

const BOM: &[u8] = b"\xEF\xBB\xBF";

/// A CSV table opened past its header: metadata, column names, and the data to stream.
pub struct Table {
    /// Prefix of messages, e.g. `dataset FILE` or `--excitation FILE`.
    what: String,
    file: File,
    /// Bytes read but not yet consumed (start of the data).
    carry: Vec<u8>,
    eof: bool,
    /// Column names of the header row, trimmed and unquoted.
    pub names: Vec<String>,
    /// The `# rate_hz` metadata (Hz), if given before the header.
    pub rate_hz: Option<f64>,
    /// Physical line of the header (1-based).
    pub header_line: u64,
}

/// One data row as the caller sees it.
#[derive(Debug, Clone, Copy)]
pub struct Row<'a> {
    /// Values, one per column; columns not asked for are 0.0.
    pub values: &'a [f64],
    /// Data row (1-based; header, comments and empty lines not counted).
    pub row: u64,
    /// Physical line of the file (1-based).
    pub line: u64,
}

/// A run of consecutive data rows as the caller of [`Table::for_each_block`] sees it: the
/// values of a parsed block, row-major, without a copy.
#[derive(Debug, Clone, Copy)]
pub struct Block<'a> {
    /// Values, row-major, [`Block::ncols`] per row (shape rows x ncols); columns not asked
    /// for are 0.0.
    pub values: &'a [f64],
    /// Columns per row (the header's).
    pub ncols: usize,
    /// Data row of the first row (1-based; header, comments and empty lines not counted).
    pub first_row: u64,
    /// Physical line just before the block (its lines are offsets from the next one).
    base_line: u64,
    /// Line offset of each row from `base_line + 1`.
    offsets: &'a [u32],
}

impl<'a> Block<'a> {
    /// Rows in the block.
    pub fn rows(&self) -> usize {
        self.offsets.len()
    }

    /// Row `k` (0-based within the block) as the row path gives it, `None` past the end.
    pub fn row(&self, k: usize) -> Option<Row<'a>> {
        let l = *self.offsets.get(k)?;
        let n = self.ncols;
        Some(Row {
            values: self.values.get(k * n..(k + 1) * n)?,
            row: self.first_row + k as u64,
            line: self.base_line + 1 + u64::from(l),
        })
    }
}

fn read_more(file: &mut File, buf: &mut Vec<u8>, want: usize, what: &str) -> Result<bool> {
    // read_to_end fills the spare capacity without zeroing it first (a reused block buffer
    // was memset on every block before) and retries on `Interrupted`
    buf.reserve(want);
    let n = Read::take(&mut *file, want as u64)
        .read_to_end(buf)
        .map_err(|e| Error::input(format!("{what}: cannot read: {e}")))?;
    Ok(n < want)
}

/// Split a line into fields at commas outside double quotes (the raw bytes of each field).
fn split_fields(line: &[u8]) -> Vec<&[u8]> {
    let mut out = Vec::new();
    let mut start = 0;
    let mut quoted = false;
    for (i, &b) in line.iter().enumerate() {
        match b {
            b'"' => quoted = !quoted,
            b',' if !quoted => {
                out.push(line.get(start..i).unwrap_or(&[]));
                start = i + 1;
            }
            _ => {}
        }
    }
    out.push(line.get(start..).unwrap_or(&[]));
    out
}

/// A field's text: trimmed, outer double quotes removed (`""` inside is one `"`), trimmed
/// again (as the csv crate's unquoting followed by a trim). `None` for an unterminated quote.
fn field_text(raw: &str) -> Option<std::borrow::Cow<'_, str>> {
    let t = raw.trim();
    if let Some(inner) = t.strip_prefix('"') {
        let inner = inner.strip_suffix('"')?;
        if inner.contains('"') {
            Some(std::borrow::Cow::Owned(
                inner.replace("\"\"", "\"").trim().to_string(),
            ))
        } else {
            Some(std::borrow::Cow::Borrowed(inner.trim()))
        }
    } else {
        Some(std::borrow::Cow::Borrowed(t))
    }
}

/// Parse the value of a `rate_hz` comment body (after `#`), if it is one.
fn rate_comment(body: &str) -> Option<std::result::Result<f64, String>> {
    let b = body.trim_start_matches('#').trim();
    let rest = b
        .get(..7)
        .filter(|p| p.eq_ignore_ascii_case("rate_hz"))
        .and_then(|_| b.get(7..))?;
    let rest = rest.trim_start();
    let value = rest
        .strip_prefix('=')
        .or_else(|| rest.strip_prefix(':'))
        .map(str::trim);
    Some(match value {
        Some(v) => v
            .parse::<f64>()
            .map_err(|_| format!("cannot parse rate_hz value \"{v}\" as a number")),
        None => Err(format!(
            "cannot read \"{}\": write the rate as `# rate_hz=5000`",
            b
        )),
    })
}

impl Table {
    /// Open `path` and read up to and including the header row. `what` prefixes every
    /// message (e.g. `"dataset FILE"`, `"--excitation FILE"`).
    ///
    /// # Errors
    /// [`Error::Input`]: unreadable file, no header row, a header that is not UTF-8 or has an
    /// unterminated quote, a bad or conflicting `rate_hz` comment (each naming the line).
    pub fn open(path: &Path, what: String) -> Result<Table> {
        let mut file =
            File::open(path).map_err(|e| Error::input(format!("{what}: cannot open: {e}")))?;
        let mut buf = Vec::new();
        let mut eof = read_more(&mut file, &mut buf, 1 << 16, &what)?;
        let mut pos = if buf.starts_with(BOM) { BOM.len() } else { 0 };
        let mut line_no = 0u64;
        let mut rate: Option<(f64, u64)> = None;
        loop {
            // one whole line in buf[pos..end]
            let nl = loop {
                if let Some(i) = memchr::memchr(b'\n', buf.get(pos..).unwrap_or(&[])) {
                    break Some(pos + i);
                }
                if eof {
                    break None;
                }
                eof = read_more(&mut file, &mut buf, 1 << 16, &what)?;
            };
            let end = nl.unwrap_or(buf.len());
            if pos >= buf.len() && nl.is_none() {
                return Err(Error::input(format!(
                    "{what}: no header row (expected column names{})",
                    if line_no == 0 {
                        ": the file is empty"
                    } else {
                        " after the comments"
                    }
                )));
            }
            line_no += 1;
            let raw = buf.get(pos..end).unwrap_or(&[]);
            let line = raw.strip_suffix(b"\r").unwrap_or(raw);
            let next = end + 1;
            if line.is_empty() {
                pos = next;
                continue;
            }
            if line.first() == Some(&b'#') {
                let body = String::from_utf8_lossy(line);
                match rate_comment(&body) {
                    Some(Ok(r)) => {
                        if let Some((prev, at)) = rate
                            && prev != r
                        {
                            return Err(Error::input(format!(
                                "{what}: line {line_no}: rate_hz={r} disagrees with rate_hz={prev} on line {at}"
                            )));
                        }
                        rate = Some((r, line_no));
                    }
                    Some(Err(m)) => {
                        return Err(Error::input(format!("{what}: line {line_no}: {m}")));
                    }
                    None => {}
                }
                pos = next;
                continue;
            }
            let text = std::str::from_utf8(line).map_err(|e| {
                Error::input(format!(
                    "{what}: line {line_no} (header): invalid UTF-8 at byte {}",
                    e.valid_up_to() + 1
                ))
            })?;
            let mut names = Vec::new();
            for (c, f) in split_fields(text.as_bytes()).into_iter().enumerate() {
                let s = std::str::from_utf8(f).unwrap_or_default();
                let t = field_text(s).ok_or_else(|| {
                    Error::input(format!(
                        "{what}: line {line_no} (header), column {}: unterminated quote in {s:?}",
                        c + 1
                    ))
                })?;
                names.push(t.into_owned());
            }
            if names.iter().all(String::is_empty) {
                return Err(Error::input(format!(
                    "{what}: line {line_no}: empty header row (expected column names)"
                )));
            }
            let carry = buf.split_off(next.min(buf.len()));
            return Ok(Table {
                what,
                file,
                carry,
                eof: eof || nl.is_none(),
                names,
                rate_hz: rate.map(|r| r.0),
                header_line: line_no,
            });
        }
    }

    /// Prefix of this table's messages (`what FILE`).
    pub fn what(&self) -> &str {
        &self.what
    }

    /// Stream the data rows through `f` in file order. `parse[c]` says whether column `c` is
    /// parsed (others are only split; their values are 0.0). `threads` parse workers (1: all
    /// on this thread). Returns the number of data rows.
    ///
    /// # Errors
    /// [`Error::Input`] naming row, physical line and column: a non-numeric cell, a ragged
    /// row, invalid UTF-8, an unterminated quote, a `rate_hz` comment after the header; IO
    /// errors; any error of `f`, unchanged (the rows before it were all passed to `f`).
    pub fn for_each_row(
        self,
        parse: &[bool],
        threads: usize,
        mut f: impl FnMut(&Row) -> Result<()>,
    ) -> Result<u64> {
        self.for_each_block(parse, threads, |b| {
            for k in 0..b.rows() {
                if let Some(r) = b.row(k) {
                    f(&r)?;
                }
            }
            Ok(())
        })
    }

    /// Stream the data rows through `f` a parsed block at a time, in file order: the same
    /// rows, values, lines and errors as [`Table::for_each_row`] (which is this with a loop
    /// over each block's rows), without the per-row call. Blocks hold up to [`BLOCK`] bytes
    /// of lines; a block with a bad line is passed up to the row before it, then the error
    /// is returned. Returns the number of data rows.
    ///
    /// # Errors
    /// As [`Table::for_each_row`].
    pub fn for_each_block(
        mut self,
        parse: &[bool],
        threads: usize,
        mut f: impl FnMut(&Block) -> Result<()>,
    ) -> Result<u64> {
        let ncols = self.names.len();
        let parse: Vec<bool> = (0..ncols)
            .map(|c| parse.get(c).copied().unwrap_or(false))
            .collect();
        let what = self.what.clone();
        let names = self.names.clone();
        let mut consumer = Consumer {
            rows: 0,
            line: self.header_line,
            what: &what,
            names: &names,
        };
        if threads <= 1 {
            let mut out = Parsed::default();
            let mut buf = Vec::new();
            while let Some(block) = self.next_block(buf)? {
                parse_block(&block, &parse, &mut out);
                consumer.consume(&out, ncols, &mut f)?;
                buf = block;
            }
            return Ok(consumer.rows);
        }
        let workers = threads.min(4);
        let parse = &parse;
        // a regular file is read by the parsing threads themselves, the caller one of them
        // (each chunk its own byte range, see `parse_chunks`); anything else (a pipe) is read
        // here and handed to `workers` threads in blocks
        if let Some(chunks) = self.chunks()? {
            let file = &self.file;
            parse_chunks(&chunks, file, workers, parse, |out| {
                consumer.consume(out, ncols, &mut f)
            })?;
            return Ok(consumer.rows);
        }
        std::thread::scope(|scope| {
            let mut to_w = Vec::new();
            let mut from_w = Vec::new();
            for _ in 0..workers {
                let (tx, rx) = std::sync::mpsc::sync_channel::<Job>(2);
                let (rtx, rrx) = std::sync::mpsc::sync_channel::<Job>(2);
                scope.spawn(move || {
                    while let Ok((block, mut out)) = rx.recv() {
                        parse_block(&block, parse, &mut out);
                        if rtx.send((block, out)).is_err() {
                            return;
                        }
                    }
                });
                to_w.push(tx);
                from_w.push(rrx);
            }
            let mut spare: Vec<(Vec<u8>, Parsed)> = Vec::new();
            let (mut sent, mut done) = (0usize, 0usize);
            let mut finished = false;
            let result = (|| {
                loop {
                    while !finished && sent - done < 2 * workers {
                        let (buf, out) = spare.pop().unwrap_or_default();
                        match self.next_block(buf)?.map(|b| (b, out)) {
                            Some(job) => {
                                let Some(tx) = to_w.get(sent % workers) else {
                                    break;
                                };
                                if tx.send(job).is_err() {
                                    return Err(Error::input(format!(
                                        "{what}: a parse worker stopped"
                                    )));
                                }
                                sent += 1;
                            }
                            None => finished = true,
                        }
                    }
                    if done == sent {
                        return Ok(());
                    }
                    let Some(rx) = from_w.get(done % workers) else {
                        break Ok(());
                    };
                    let Ok((block, out)) = rx.recv() else {
                        return Err(Error::input(format!("{what}: a parse worker stopped")));
                    };
                    done += 1;
                    consumer.consume(&out, ncols, &mut f)?;
                    spare.push((block, out));
                }
            })();
            drop(to_w);
            drop(from_w);
            result
        })?;
        Ok(consumer.rows)
    }

    /// The data of a regular file as [`Chunks`] for the workers to read by position; `None`
    /// for anything else (a pipe, a FIFO) or on a platform without positional reads.
    fn chunks(&mut self) -> Result<Option<Chunks>> {
        if !cfg!(unix) {
            return Ok(None);
        }
        let meta = self
            .file
            .metadata()
            .map_err(|e| Error::input(format!("{}: cannot read: {e}", self.what)))?;
        if !meta.is_file() {
            return Ok(None);
        }
        let at = std::io::Seek::stream_position(&mut self.file)
            .map_err(|e| Error::input(format!("{}: cannot read: {e}", self.what)))?;
        let start = at.saturating_sub(self.carry.len() as u64);
        let end = meta.len().max(at);
        let block = BLOCK as u64;
        Ok(Some(Chunks {
            start,
            end,
            count: (end - start).div_ceil(block),
        }))
    }

    /// The next block of whole lines (reusing `buf`), `None` at the end of the file.
    fn next_block(&mut self, mut buf: Vec<u8>) -> Result<Option<Vec<u8>>> {
        buf.clear();
        std::mem::swap(&mut buf, &mut self.carry);
        loop {
            if !self.eof && buf.len() < BLOCK {
                let want = BLOCK - buf.len();
                self.eof = read_more(&mut self.file, &mut buf, want, &self.what)?;
            }
            if self.eof {
                return Ok(if buf.is_empty() { None } else { Some(buf) });
            }
            if let Some(i) = memchr::memrchr(b'\n', &buf) {
                self.carry
                    .extend_from_slice(buf.get(i + 1..).unwrap_or(&[]));
                buf.truncate(i + 1);
                return Ok(Some(buf));
            }
            // a line longer than the block: read on
            let want = buf.len().max(BLOCK);
            self.eof = read_more(&mut self.file, &mut buf, want, &self.what)?;
            if self.eof {
                return Ok(Some(buf));
            }
        }
    }
}

/// What the threads of [`parse_chunks`] share: the next chunk to claim, the number handed to
/// the consumer, the parsed chunks waiting for it (chunk `k` in slot `k % slots.len()`),
/// buffers to reuse, and whether the read is over.
struct Pool {
    next: u64,
    done: u64,
    slots: Vec<Option<(Vec<u8>, Parsed)>>,
    spare: Vec<(Vec<u8>, Parsed)>,
    stop: bool,
}

/// Read and parse the chunks of a regular file on `threads` threads, the calling thread one
/// of them, and hand each parsed chunk to `consume` on the calling thread in file order.
/// Chunks are claimed in order by whichever thread is free, at most `2 threads` ahead of the
/// one consumed (memory is constant); the caller parses a chunk itself whenever the next one
/// in order is not ready yet, so `threads` threads keep `threads` cores busy and the split
/// between parsing and consuming balances itself. Each chunk's rows and errors do not depend
/// on the thread that parsed it, so the result is that of a sequential read.
fn parse_chunks(
    chunks: &Chunks,
    file: &File,
    threads: usize,
    parse: &[bool],
    mut consume: impl FnMut(&Parsed) -> Result<()>,
) -> Result<()> {
    use std::sync::PoisonError;
    let window = 2 * threads.max(1) as u64;
    let pool = std::sync::Mutex::new(Pool {
        next: 0,
        done: 0,
        slots: (0..window).map(|_| None).collect(),
        spare: Vec::new(),
        stop: false,
    });
    let cv = std::sync::Condvar::new();
    let lock = || pool.lock().unwrap_or_else(PoisonError::into_inner);
    // the next chunk to parse, if any is left and the window has room: index and buffers
    let claim = |g: &mut Pool| -> Option<(u64, Vec<u8>, Parsed)> {
        if g.stop || g.next >= chunks.count || g.next >= g.done + window {
            return None;
        }
        let k = g.next;
        g.next += 1;
        let (block, out) = g.spare.pop().unwrap_or_default();
        Some((k, block, out))
    };
    let work = |k: u64, mut block: Vec<u8>, mut out: Parsed| -> (Vec<u8>, Parsed) {
        match chunks.read(file, k, &mut block) {
            Ok(r) => parse_block(block.get(r).unwrap_or(&[]), parse, &mut out),
            Err(e) => {
                parse_block(&[], parse, &mut out);
                out.stop = Some(Stop::Io(e.to_string()));
            }
        }
        (block, out)
    };
    let store = |g: &mut Pool, k: u64, job: (Vec<u8>, Parsed)| {
        if let Some(s) = usize::try_from(k % window)
            .ok()
            .and_then(|i| g.slots.get_mut(i))
        {
            *s = Some(job);
        }
    };
    std::thread::scope(|scope| {
        for _ in 1..threads {
            scope.spawn(|| {
                let mut g = lock();
                while !g.stop && g.next < chunks.count {
                    match claim(&mut g) {
                        Some((k, block, out)) => {
                            drop(g);
                            let job = work(k, block, out);
                            g = lock();
                            store(&mut g, k, job);
                            cv.notify_all();
                        }
                        None => g = cv.wait(g).unwrap_or_else(PoisonError::into_inner),
                    }
                }
            });
        }
        let result = (|| {
            let mut g = lock();
            while g.done < chunks.count {
                let ready = usize::try_from(g.done % window)
                    .ok()
                    .and_then(|i| g.slots.get_mut(i))
                    .and_then(Option::take);
                if let Some(job) = ready {
                    g.done += 1;
                    cv.notify_all();
                    drop(g);
                    let r = consume(&job.1);
                    g = lock();
                    g.spare.push(job);
                    r?;
                } else if let Some((k, block, out)) = claim(&mut g) {
                    drop(g);
                    let job = work(k, block, out);
                    g = lock();
                    store(&mut g, k, job);
                } else {
                    g = cv.wait(g).unwrap_or_else(PoisonError::into_inner);
                }
            }
            Ok(())
        })();
        lock().stop = true;
        cv.notify_all();
        result
    })
}

/// Why a block stopped early (offsets within the block).
#[derive(Debug, Clone, PartialEq)]
enum Stop {
    /// Line `line` has `got` fields.
    Ragged { line: u32, got: usize },
    /// Column `col` of line `line` is not a number (its trimmed text).
    Number { line: u32, col: usize, text: String },
    /// Line `line` is not UTF-8 (1-based byte of the line).
    Utf8 { line: u32, byte: usize },
    /// Column `col` of line `line` opens a quote it does not close.
    Quote { line: u32, col: usize },
    /// A `rate_hz` comment on line `line`, after the header.
    LateRate { line: u32 },
    /// Reading the block failed (the IO error's text).
    Io(String),
}

/// A worker's job on a stream that is not a regular file: the block read by the caller and
/// the [`Parsed`] to fill.
type Job = (Vec<u8>, Parsed);

/// The data bytes `start..end` of a regular file in chunks of [`BLOCK`] bytes. Chunk `k`
/// holds the lines that begin in `start + k BLOCK .. start + (k + 1) BLOCK` (a line begins
/// after a `\n` or at `start`), whole: the chunks are the file's lines, each once, in order,
/// so the rows, their lines and the errors are those of a sequential read.
#[derive(Debug, Clone, Copy)]
struct Chunks {
    start: u64,
    end: u64,
    count: u64,
}

impl Chunks {
    /// Read chunk `k` into `buf` (reused) by positional reads; returns the range of its lines
    /// in `buf` (empty when no line begins in it: a longer line from before covers it).
    #[cfg(unix)]
    fn read(
        &self,
        file: &File,
        k: u64,
        buf: &mut Vec<u8>,
    ) -> std::io::Result<std::ops::Range<usize>> {
        use std::os::unix::fs::FileExt;
        let block = BLOCK as u64;
        let lo = self.start + k * block;
        let hi = (lo + block).min(self.end);
        // from the byte before `lo`: whether a line begins at `lo`
        let from = if k == 0 { lo } else { lo - 1 };
        // `buf[..len]` holds the file bytes from `from`; the buffer keeps its length from
        // read to read (zeroed once when it grows, not on every block), bytes past `len`
        // are stale
        let mut len = 0usize;
        // bytes from + len .. from + len + want read into buf (fewer at the end)
        let more = |buf: &mut Vec<u8>, len: &mut usize, want: u64| -> std::io::Result<bool> {
            let at = from + *len as u64;
            let want = usize::try_from(want.min(self.end.saturating_sub(at))).unwrap_or(0);
            if want == 0 {
                return Ok(false);
            }
            let old = *len;
            if buf.len() < old + want {
                buf.resize(old + want, 0);
            }
            let mut got = 0;
            while got < want {
                match file.read_at(
                    buf.get_mut(old + got..old + want).unwrap_or(&mut []),
                    at + got as u64,
                ) {
                    Ok(0) => break,
                    Ok(n) => got += n,
                    Err(e) if e.kind() == std::io::ErrorKind::Interrupted => {}
                    Err(e) => return Err(e),
                }
            }
            *len = old + got;
            Ok(got > 0)
        };
        // the first `\n` at or after index `i` of buf[..len], reading on as needed
        let find =
            |buf: &mut Vec<u8>, len: &mut usize, i: usize| -> std::io::Result<Option<usize>> {
                let mut scanned = i;
                loop {
                    if let Some(p) = buf
                        .get(scanned..*len)
                        .and_then(|rest| memchr::memchr(b'\n', rest))
                    {
                        return Ok(Some(scanned + p));
                    }
                    scanned = scanned.max(*len);
                    if !more(buf, len, block)? {
                        return Ok(None);
                    }
                }
            };
        more(buf, &mut len, hi - from + 4096)?;
        let first = if k == 0 {
            0
        } else {
            find(buf, &mut len, 0)?.map_or(len, |p| p + 1)
        };
        let nominal = usize::try_from(hi - from).unwrap_or(usize::MAX);
        if first >= nominal {
            return Ok(0..0);
        }
        let last = find(buf, &mut len, nominal - 1)?.map_or(len, |p| p + 1);
        Ok(first..last)
    }

    /// Positional reads are Unix-only; [`Table::chunks`] gives no chunks elsewhere.
    #[cfg(not(unix))]
    fn read(
        &self,
        _file: &File,
        _k: u64,
        _buf: &mut Vec<u8>,
    ) -> std::io::Result<std::ops::Range<usize>> {
        Err(std::io::Error::other(
            "no positional reads on this platform",
        ))
    }
}

/// What a block parsed to: the rows' values (row-major), the line offset of each row, the
/// number of lines of the block, and why it stopped early.
#[derive(Debug, Default)]
struct Parsed {
    values: Vec<f64>,
    lines: Vec<u32>,
    nlines: u32,
    stop: Option<Stop>,
}

/// Parse the whole lines of `block` into `out` (cleared first), stopping at the first bad
/// line.
fn parse_block(block: &[u8], parse: &[bool], out: &mut Parsed) {
    out.values.clear();
    out.lines.clear();
    out.nlines = 0;
    out.stop = None;
    let ncols = parse.len();
    let mut pos = 0usize;
    let mut line_idx = 0u32;
    let kernel = fast::Kernel::detect();
    while pos < block.len() {
        let base = out.values.len();
        if let Some(next) = fast::line(block, pos, parse, &mut out.values, kernel) {
            out.lines.push(line_idx);
            line_idx += 1;
            pos = next;
            continue;
        }
        out.values.truncate(base);
        let rest = block.get(pos..).unwrap_or(&[]);
        let len = memchr::memchr(b'\n', rest).unwrap_or(rest.len());
        let raw = rest.get(..len).unwrap_or(&[]);
        pos += len + 1;
        let this = line_idx;
        line_idx += 1;
        let line = raw.strip_suffix(b"\r").unwrap_or(raw);
        if line.is_empty() {
            continue;
        }
        if line.first() == Some(&b'#') {
            if rate_comment(&String::from_utf8_lossy(line)).is_some() {
                out.stop = Some(Stop::LateRate { line: this });
                break;
            }
            continue;
        }
        if !line.is_ascii()
            && let Err(e) = std::str::from_utf8(line)
        {
            out.stop = Some(Stop::Utf8 {
                line: this,
                byte: e.valid_up_to() + 1,
            });
            break;
        }
        let base = out.values.len();
        match parse_line(line, parse, &mut out.values) {
            Ok(()) => out.lines.push(this),
            Err(stop) => {
                out.values.truncate(base);
                out.stop = Some(stop(this));
                break;
            }
        }
        debug_assert_eq!(out.values.len(), base + ncols);
    }
    out.nlines = line_idx;
}

/// Exact powers of ten, 1e0..=1e22 (each exactly representable in binary64).
const POW10: [f64; 23] = [
    1e0, 1e1, 1e2, 1e3, 1e4, 1e5, 1e6, 1e7, 1e8, 1e9, 1e10, 1e11, 1e12, 1e13, 1e14, 1e15, 1e16,
    1e17, 1e18, 1e19, 1e20, 1e21, 1e22,
];

/// Clinger's fast path (W. D. Clinger, "How to read floating point numbers accurately",
/// PLDI 1990): a decimal `[sign] digits [. digits] [(e|E) [sign] digits]` at the start of `b`
/// with at most 19 digits, a mantissa `w <= 2^53` and a decimal exponent `|q| <= 22` is
/// `w * 10^q` (or `w / 10^-q`) in one correctly rounded IEEE operation on two exact operands,
/// so the result is the correctly rounded value, the bits `f64::from_str` gives. Returns the
/// value and the bytes consumed, or `None` when the number is not of this kind (the caller
/// then uses a general correctly rounded parser).
#[inline]
fn parse_clinger(b: &[u8]) -> Option<(f64, usize)> {
    let mut i = 0usize;
    let neg = match b.first() {
        Some(b'-') => {
            i = 1;
            true
        }
        Some(b'+') => {
            i = 1;
            false
        }
        _ => false,
    };
    let mut w: u64 = 0;
    let int_start = i;
    while let Some(d) = b.get(i).map(|c| c.wrapping_sub(b'0')).filter(|d| *d <= 9) {
        w = w.wrapping_mul(10).wrapping_add(u64::from(d));
        i += 1;
    }
    let mut digits = i - int_start;
    let mut frac = 0usize;
    if b.get(i) == Some(&b'.') {
        i += 1;
        let frac_start = i;
        while let Some(d) = b.get(i).map(|c| c.wrapping_sub(b'0')).filter(|d| *d <= 9) {
            w = w.wrapping_mul(10).wrapping_add(u64::from(d));
            i += 1;
        }
        frac = i - frac_start;
        digits += frac;
    }
    // 19 digits cannot overflow u64 (10^19 - 1 < 2^64)
    if digits == 0 || digits > 19 || w > 1 << 53 {
        return None;
    }
    let mut q = -(frac as i64);
    if matches!(b.get(i), Some(b'e' | b'E')) {
        let mut j = i + 1;
        let eneg = match b.get(j) {
            Some(b'-') => {
                j += 1;
                true
            }
            Some(b'+') => {
                j += 1;
                false
            }
            _ => false,
        };
        let exp_start = j;
        let mut e: i64 = 0;
        while let Some(d) = b.get(j).map(|c| c.wrapping_sub(b'0')).filter(|d| *d <= 9) {
            if j - exp_start >= 4 {
                return None;
            }
            e = e * 10 + i64::from(d);
            j += 1;
        }
        if j == exp_start {
            return None;
        }
        q += if eneg { -e } else { e };
        i = j;
    }
    let v = w as f64;
    let v = if q >= 0 {
        v * *POW10.get(usize::try_from(q).ok()?)?
    } else {
        v / *POW10.get(usize::try_from(-q).ok()?)?
    };
    Some((if neg { -v } else { v }, i))
}

type LineErr = Box<dyn FnOnce(u32) -> Stop>;

/// Parse one line (UTF-8 checked, no line end) of `parse.len()` fields, pushing one value per
/// column.
#[inline]
fn parse_line(
    line: &[u8],
    parse: &[bool],
    values: &mut Vec<f64>,
) -> std::result::Result<(), LineErr> {
    let ncols = parse.len();
    let mut p = 0usize;
    for (c, &want) in parse.iter().enumerate() {
        let last = c + 1 == ncols;
        // fast path: optional spaces, a number fast_float2 takes, optional spaces, delimiter
        if want && let Some(rest) = line.get(p..) {
            let mut s = 0;
            while matches!(rest.get(s), Some(b' ' | b'\t')) {
                s += 1;
            }
            if let Some(num) = rest.get(s..)
                && let Some((v, n)) =
                    parse_clinger(num).or_else(|| fast_float2::parse_partial::<f64, _>(num).ok())
                && v.is_finite()
            {
                let mut e = s + n;
                while matches!(rest.get(e), Some(b' ' | b'\t')) {
                    e += 1;
                }
                match rest.get(e) {
                    Some(b',') if !last => {
                        values.push(v);
                        p += e + 1;
                        continue;
                    }
                    None if last => {
                        values.push(v);
                        p += e;
                        continue;
                    }
                    _ => {}
                }
            }
        }
        // general path: the field up to the next comma outside quotes
        let rest = line.get(p..).unwrap_or(&[]);
        let mut quoted = false;
        let mut end = rest.len();
        for (i, &b) in rest.iter().enumerate() {
            match b {
                b'"' => quoted = !quoted,
                b',' if !quoted => {
                    end = i;
                    break;
                }
                _ => {}
            }
        }
        if quoted {
            return Err(Box::new(move |l| Stop::Quote { line: l, col: c }));
        }
        let at_end = end == rest.len();
        if at_end != last {
            let got = split_fields(line).len();
            return Err(Box::new(move |l| Stop::Ragged { line: l, got }));
        }
        let raw = rest.get(..end).unwrap_or(&[]);
        p += end + 1;
        if !want {
            values.push(0.0);
            continue;
        }
        // the line is UTF-8 and commas are ASCII, so the field is UTF-8
        let s = std::str::from_utf8(raw).unwrap_or_default();
        let text = field_text(s).unwrap_or_default();
        match text.parse::<f64>() {
            Ok(v) => values.push(v),
            Err(_) => {
                let t = text.into_owned();
                return Err(Box::new(move |l| Stop::Number {
                    line: l,
                    col: c,
                    text: t,
                }));
            }
        }
    }
    Ok(())
}

/// Hands parsed blocks to the caller in order, keeping the row and line counts.
struct Consumer<'a> {
    rows: u64,
    /// Physical line of the last line consumed.
    line: u64,
    what: &'a str,
    names: &'a [String],
}

impl Consumer<'_> {
    fn consume(
        &mut self,
        out: &Parsed,
        ncols: usize,
        f: &mut impl FnMut(&Block) -> Result<()>,
    ) -> Result<()> {
        let first = self.line + 1;
        if !out.lines.is_empty() {
            let block = Block {
                values: out.values.get(..out.lines.len() * ncols).unwrap_or(&[]),
                ncols,
                first_row: self.rows + 1,
                base_line: self.line,
                offsets: &out.lines,
            };
            self.rows += out.lines.len() as u64;
            f(&block)?;
        }
        if let Some(stop) = &out.stop {
            let what = self.what;
            let row = self.rows + 1;
            let name = |c: usize| self.names.get(c).map(String::as_str).unwrap_or("?");
            let at = |l: u32| first + u64::from(l);
            return Err(Error::input(match stop {
                Stop::Ragged { line, got } => format!(
                    "{what}: row {row} (line {}) has {got} fields, the header has {ncols} (ragged row)",
                    at(*line)
                ),
                Stop::Number { line, col, text } => format!(
                    "{what}: row {row} (line {}), column {} ({}): cannot parse \"{text}\" as a number",
                    at(*line),
                    col + 1,
                    name(*col)
                ),
                Stop::Utf8 { line, byte } => format!(
                    "{what}: row {row} (line {}): invalid UTF-8 at byte {byte} of the line",
                    at(*line)
                ),
                Stop::Quote { line, col } => format!(
                    "{what}: row {row} (line {}), column {} ({}): unterminated quote (a quoted field must end on its line)",
                    at(*line),
                    col + 1,
                    name(*col)
                ),
                Stop::Io(e) => format!("{what}: cannot read: {e}"),
                Stop::LateRate { line } => format!(
                    "{what}: line {}: a rate_hz comment after the header row is not read: put it before the header",
                    at(*line)
                ),
            }));
        }
        self.line += u64::from(out.nlines);
        Ok(())
    }
}

/// Parse workers for a read: `RAYON_NUM_THREADS` if set to a positive number, else the
/// available parallelism; at most 4.
pub fn threads() -> usize {
    std::env::var("RAYON_NUM_THREADS")
        .ok()
        .and_then(|v| v.trim().parse::<usize>().ok())
        .filter(|&n| n > 0)
        .unwrap_or_else(|| std::thread::available_parallelism().map_or(1, usize::from))
        .min(4)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Names, rate, and (values, row, line) of each row.
    type TableRead = (Vec<String>, Option<f64>, Vec<(Vec<f64>, u64, u64)>);

    fn rows_of(text: &[u8], parse: &[bool], threads: usize) -> Result<TableRead> {
        let dir = tempfile::tempdir().map_err(|e| Error::input(e.to_string()))?;
        let p = dir.path().join("t.csv");
        std::fs::write(&p, text).map_err(|e| Error::input(e.to_string()))?;
        let t = Table::open(&p, "t".to_string())?;
        let names = t.names.clone();
        let rate = t.rate_hz;
        let mut out = Vec::new();
        t.for_each_row(parse, threads, |r| {
            out.push((r.values.to_vec(), r.row, r.line));
            Ok(())
        })?;
        Ok((names, rate, out))
    }

    #[test]
    fn bom_comments_quotes_and_physical_lines() {
        let text =
            b"\xEF\xBB\xBF# rate_hz=5000\n# note\n\"a\", b\r\n1,\"2.5\"\n\n# mid\n 3 , 4e-1 \n";
        let (names, rate, rows) = rows_of(text, &[true, true], 1).unwrap();
        assert_eq!(names, ["a", "b"]);
        assert_eq!(rate, Some(5000.0));
        assert_eq!(rows, vec![(vec![1.0, 2.5], 1, 4), (vec![3.0, 0.4], 2, 7)]);
    }

    #[test]
    fn errors_name_physical_line() {
        let mut text = b"# c\na,b\n1,2\n# c\n3,4\n".to_vec();
        text.extend_from_slice(b"5,\xff\n");
        let e = rows_of(&text, &[true, true], 1).unwrap_err().to_string();
        assert!(e.contains("row 3 (line 6)") && e.contains("UTF-8"), "{e}");
        let e = rows_of(b"a,b\n1,2\n1,2,3\n", &[true, true], 1)
            .unwrap_err()
            .to_string();
        assert!(e.contains("row 2 (line 3) has 3 fields"), "{e}");
        let e = rows_of(b"a,b\n1,x2\n", &[true, true], 1)
            .unwrap_err()
            .to_string();
        assert!(e.contains("column 2 (b): cannot parse \"x2\""), "{e}");
        let e = rows_of(b"a,b\n1,2\n# rate_hz=3\n", &[true, true], 1)
            .unwrap_err()
            .to_string();
        assert!(
            e.contains("line 3") && e.contains("after the header"),
            "{e}"
        );
        let e = rows_of(b"# rate_hz=fast\na,b\n", &[true, true], 1)
            .unwrap_err()
            .to_string();
        assert!(e.contains("line 1") && e.contains("\"fast\""), "{e}");
    }

    #[test]
    fn parsed_bits_equal_from_str_across_formats() {
        let mut text = String::from("a\n");
        let mut want = Vec::new();
        let mut x = 0x9E37_79B9_7F4A_7C15u64;
        for k in 0..20_000 {
            x ^= x << 13;
            x ^= x >> 7;
            x ^= x << 17;
            let v = f64::from_bits(x);
            let v = if v.is_finite() { v } else { k as f64 * 1.1e-7 };
            let s = match k % 7 {
                0 => format!("{v:e}"),
                1 => format!("{:.6e}", v),
                2 => format!("{:.9e}", v),
                3 => format!("{:.16e}", v),
                4 => format!("{}", (v.fract() * 1e6).trunc() / 1e3),
                6 if k % 2 == 0 => format!("{:.10}", v.fract()),
                5 => format!("\"{:.16E}\"", v),
                _ => format!("{:.3}", (k as f64).sqrt()),
            };
            let inner = s.trim_matches('"');
            want.push(inner.parse::<f64>().unwrap());
            text.push_str(&s);
            text.push('\n');
        }
        for threads in [1, 2] {
            let (_, _, rows) = rows_of(text.as_bytes(), &[true], threads).unwrap();
            assert_eq!(rows.len(), want.len());
            for ((v, _, _), w) in rows.iter().zip(&want) {
                assert_eq!(v[0].to_bits(), w.to_bits(), "{w}");
            }
        }
    }

    /// An error of the callback many chunks into a parallel read (the calling thread parses
    /// chunks too) is returned unchanged, after exactly the rows before it, on every thread
    /// count, and the read stops (no thread is left waiting: the test would hang).
    #[test]
    fn callback_error_stops_a_parallel_read_at_its_row() {
        let mut text = b"a,b\n".to_vec();
        let mut k = 0u64;
        while text.len() < 12 * BLOCK {
            k += 1;
            text.extend_from_slice(format!("{k},{}.25\n", k % 97).as_bytes());
        }
        let dir = tempfile::tempdir().unwrap();
        let p = dir.path().join("t.csv");
        std::fs::write(&p, &text).unwrap();
        let stop_at = k * 2 / 3;
        for threads in [1, 2, 3, 4] {
            let t = Table::open(&p, "t".to_string()).unwrap();
            let mut seen = 0u64;
            let e = t
                .for_each_row(&[true, true], threads, |r| {
                    assert_eq!(r.values[0], r.row as f64);
                    if r.row == stop_at {
                        return Err(Error::input(format!("stop at {}", r.row)));
                    }
                    seen += 1;
                    Ok(())
                })
                .unwrap_err();
            assert_eq!(
                e.to_string(),
                format!("stop at {stop_at}"),
                "{threads} threads"
            );
            assert_eq!(seen, stop_at - 1, "{threads} threads");
        }
    }

    /// Workers reading their own byte ranges (two threads, a regular file) give the rows,
    /// values, physical lines and errors of the sequential read (one thread), whatever falls
    /// on a chunk boundary: CRLF split across it, comments, empty lines, lines longer than
    /// two blocks, no newline at the end, an error many chunks in.
    #[test]
    fn chunked_reads_equal_the_sequential_read() {
        let mut text = b"# rate_hz=10\na,b,c\n".to_vec();
        let mut x = 0x0123_4567_89AB_CDEFu64;
        let (mut k, mut long) = (0u64, 0);
        while text.len() < 9 * BLOCK {
            x ^= x << 13;
            x ^= x >> 7;
            x ^= x << 17;
            k += 1;
            match x % 50 {
                0 => text.extend_from_slice(b"# a comment\n"),
                1 => text.extend_from_slice(b"\r\n"),
                2 => text.extend_from_slice(b"\n"),
                3 if long < 2 && k > 20_000 * (long + 1) => {
                    // a line longer than two blocks, in the column not parsed
                    long += 1;
                    text.extend_from_slice(b"1.5,");
                    text.extend(std::iter::repeat_n(b'x', 2 * BLOCK + 17));
                    text.extend_from_slice(b",2\r\n");
                }
                4 => text.extend_from_slice(format!("\"{k}\", zz ,  -{k}e-3\n").as_bytes()),
                _ => text.extend_from_slice(
                    format!("{:.9},q{},{}e-5\r\n", (k as f64).sqrt(), x % 97, x % 1000).as_bytes(),
                ),
            }
        }
        text.extend_from_slice(b"7,8,9");
        assert_eq!(long, 2);
        let parse = [true, false, true];
        let one = rows_of(&text, &parse, 1).unwrap();
        assert!(one.2.len() > 30_000);
        for threads in [2, 3, 4] {
            let many = rows_of(&text, &parse, threads).unwrap();
            assert_eq!(one.2.len(), many.2.len());
            for (a, b) in one.2.iter().zip(&many.2) {
                assert_eq!((a.1, a.2), (b.1, b.2));
                let bits = |v: &[f64]| v.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
                assert_eq!(bits(&a.0), bits(&b.0), "row {}", a.1);
            }
        }
        // an error near the end names the same row and line on every thread count
        let at = text.len() - 5 * BLOCK / 2;
        let nl = at
            + text
                .get(at..)
                .and_then(|r| r.iter().position(|&b| b == b'\n'))
                .unwrap();
        let mut bad = text.clone();
        bad.splice(nl + 1..nl + 1, b"1,2,oops\n".iter().copied());
        let e1 = rows_of(&bad, &parse, 1).unwrap_err().to_string();
        assert!(e1.contains("cannot parse \"oops\""), "{e1}");
        for threads in [2, 4] {
            assert_eq!(rows_of(&bad, &parse, threads).unwrap_err().to_string(), e1);
        }
    }

    /// Clinger's fast path gives the bits of `f64::from_str` wherever it answers, and
    /// declines (None) outside its exact range.
    #[test]
    fn clinger_fast_path_matches_from_str() {
        let fixed = [
            "-0",
            "0",
            "+0.0",
            "0e22",
            "1e22",
            "-1e-22",
            "9007199254740992",
            "123456789e-22",
            "+.5",
            "5.",
            "0.1",
            "0.3",
            "2.2250738585072014e-308",
            "1.7976931348623157e308",
            "4.9e-324",
            "1e23",
            "9007199254740993",
            "00000000000000000001",
            "1e",
            "1e+",
            ".",
            "-",
            "",
            "e5",
            "1.5E+03",
            "7.000000000e-05",
            "-3.141592654",
        ];
        let mut x = 0x1234_5678_9ABC_DEF1u64;
        let mut cases: Vec<String> = fixed.iter().map(|s| s.to_string()).collect();
        for _ in 0..50_000 {
            x ^= x << 13;
            x ^= x >> 7;
            x ^= x << 17;
            let w = x >> (11 + (x % 40) as u32);
            let q = (x >> 3) % 49;
            cases.push(format!("{w}e{}", q as i64 - 24));
            let digits = w.to_string();
            let cut = (x % (digits.len() as u64 + 1)) as usize;
            cases.push(format!("-{}.{}", &digits[..cut], &digits[cut..]));
        }
        let mut answered = 0;
        for c in &cases {
            if let Some((v, n)) = parse_clinger(c.as_bytes())
                && n == c.len()
            {
                answered += 1;
                let want: f64 = c.parse().unwrap();
                assert_eq!(v.to_bits(), want.to_bits(), "{c}");
            }
        }
        assert!(
            answered > cases.len() / 3,
            "fast path answered only {answered}"
        );
        for declined in ["1e23", "9007199254740993", "00000000000000000001", "", "."] {
            assert!(parse_clinger(declined.as_bytes()).is_none(), "{declined}");
        }
    }
    /// A random table of about `bytes` bytes (comments, empty lines, CRLF, quoted and
    /// spaced fields) with, unless `clean`, one bad line at a random place: a word, a
    /// ragged row, an unterminated quote or a late `rate_hz` comment.
    fn random_table(seed: u64, bytes: usize, clean: bool) -> Vec<u8> {
        let mut x = seed | 1;
        let mut next = move || {
            x ^= x << 13;
            x ^= x >> 7;
            x ^= x << 17;
            x
        };
        let mut text = b"# rate_hz=100\na,b,c\n".to_vec();
        let bad_at = bytes / 4 + (next() as usize) % (bytes / 2);
        let mut bad_done = clean;
        while text.len() < bytes {
            if !bad_done && text.len() >= bad_at {
                bad_done = true;
                let bad: &[u8] = match next() % 4 {
                    0 => b"1,zz,3\n",
                    1 => b"1,2\n",
                    2 => b"1,\"2,3\n",
                    _ => b"# rate_hz=7\n",
                };
                text.extend_from_slice(bad);
                continue;
            }
            let r = next();
            match r % 40 {
                0 => text.extend_from_slice(b"# note\n"),
                1 => text.extend_from_slice(b"\n"),
                2 => text.extend_from_slice(
                    format!("\"{}\", {} ,-{}e-3\r\n", r % 97, r % 13, r % 1000).as_bytes(),
                ),
                _ => text.extend_from_slice(
                    format!(
                        "{:.10},{},{:e}\n",
                        (r % 10_000) as f64 / 7.0,
                        r % 1000,
                        (r >> 40) as f64 * 1e-9
                    )
                    .as_bytes(),
                ),
            }
        }
        text
    }

    /// The block path gives the rows, values (bits), row numbers, physical lines and error
    /// of the row path, on 1 and 2 threads, whatever the block boundaries and wherever the
    /// bad line falls.
    #[test]
    fn block_path_equals_row_path_on_random_tables() {
        for seed in 1..=6u64 {
            let text = random_table(
                seed * 0x9E37_79B9,
                3 * BLOCK + 1000 * seed as usize,
                seed == 6,
            );
            let dir = tempfile::tempdir().unwrap();
            let p = dir.path().join("t.csv");
            std::fs::write(&p, &text).unwrap();
            let parse = [true, seed % 2 == 0, true];
            for threads in [1, 2] {
                let mut by_row = Vec::new();
                let r1 = Table::open(&p, "t".into()).and_then(|t| {
                    t.for_each_row(&parse, threads, |r| {
                        by_row.push((
                            r.values.iter().map(|v| v.to_bits()).collect::<Vec<_>>(),
                            r.row,
                            r.line,
                        ));
                        Ok(())
                    })
                });
                let mut by_block = Vec::new();
                let mut blocks = 0;
                let r2 = Table::open(&p, "t".into()).and_then(|t| {
                    t.for_each_block(&parse, threads, |b| {
                        blocks += 1;
                        assert_eq!(b.values.len(), b.rows() * b.ncols);
                        for k in 0..b.rows() {
                            let r = b.row(k).unwrap();
                            by_block.push((
                                r.values.iter().map(|v| v.to_bits()).collect::<Vec<_>>(),
                                r.row,
                                r.line,
                            ));
                        }
                        assert!(b.row(b.rows()).is_none());
                        Ok(())
                    })
                });
                assert!(
                    blocks > if seed == 6 { 2 } else { 0 },
                    "seed {seed}: {blocks} blocks"
                );
                assert_eq!(by_row, by_block, "seed {seed}, {threads} threads");
                match (r1, r2) {
                    (Ok(a), Ok(b)) => {
                        assert_eq!(a, b);
                        assert_eq!(seed, 6, "seed {seed}: the bad line was not reported");
                    }
                    (Err(a), Err(b)) => assert_eq!(a.to_string(), b.to_string()),
                    (a, b) => panic!("seed {seed}: row path {a:?}, block path {b:?}"),
                }
            }
        }
    }
}
