//! The streaming MAT reader: an index pass over the file's structure that keeps every value
//! but the numeric data (which it only locates), then one cursor per channel that reads the
//! data in blocks. Memory is independent of the length of the arrays.
//!
//! The index pass ([`index`]) mirrors the whole-file parser of [`super::read`] check for
//! check and message for message, so a file is accepted or refused the same way by both:
//!
//! * an uncompressed (`-v6`) file is walked with one buffered reader, skipping numeric data
//!   (`seek`); the bounds are the file's length and each element's own length, as there;
//! * an `miCOMPRESSED` element (`-v7`) is inflated once and walked as it inflates, the
//!   deflate ratio bound checked first; then the rest of the stream is drained (inflate and
//!   discard), and a corrupt zlib stream or one shorter than its tag claims is reported
//!   before anything the walk found, as the whole-file reader (which inflates first) orders
//!   them. Capacities never follow a claimed count beyond 1024 before the elements are read,
//!   so a stream that claims more than it holds allocates no more than it holds.
//!
//! Numeric arrays of more than [`LOAD_MAX`] values keep an empty `re` and a [`Loc`]: where
//! their data lies (the compressed element, the offset into its inflated stream or the file,
//! the storage type, the count, the byte order). The data of a compressed element, inflated
//! anyway by the walk, is copied as it passes into an anonymous temporary (removed from the
//! directory when opened; it holds the inflated numeric data of the file's large arrays, a
//! 64 kB buffer in memory), so the file is inflated once in all. A [`Cursor`] then reads one
//! channel (or, for a `k x N` matrix, all `k` channels sharing its rows) in blocks:
//! positional reads in the file or the temporary. Without a temporary (none can be made or
//! written) a cursor over compressed data runs its own `flate2` decoder from the element's
//! start, decompressing and discarding up to the data; the columns of one compressed
//! `N x k` matrix are then inflated once into a temporary of their own if possible
//! ([`inflate_to_temp`]), else once per column.

use super::read::{
    DEFLATE_MAX_RATIO, MI_COMPRESSED, MI_INT8, MI_INT32, MI_MATRIX, MI_UINT8, MI_UINT32, chars_of,
    check_numbers, class_name, decode, header, numbers_of, read_u32, small_matrix, value_size,
};
use super::{MAX_DEPTH, MatError, NumClass, Value, numel};
use std::collections::HashMap;
use std::fs::File;
use std::io::{self, BufReader, Read, Seek, SeekFrom};
use std::path::Path;
use std::sync::Arc;

/// Numeric arrays of at most this many values are read in the index pass.
pub(super) const LOAD_MAX: u64 = 64;

/// Where the data of one numeric array lies.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(super) struct Loc {
    /// The compressed element holding it: file offset of its zlib bytes and their count;
    /// `None` for an uncompressed element (then `offset` is a file offset).
    pub zlib: Option<(u64, u64)>,
    /// Byte offset of the first value (in the file, or in the inflated stream).
    pub offset: u64,
    /// Storage type (`miDOUBLE`, ...).
    pub ty: u32,
    /// Number of values.
    pub count: u64,
    /// Big-endian file.
    pub be: bool,
    /// Byte offset of a copy of the data in the index's temporary ([`Index::temp`]).
    pub temp: Option<u64>,
}

/// The index of a MAT-file: its variables (numeric data beyond [`LOAD_MAX`] values left
/// out) and where that data lies.
pub(super) struct Index {
    /// The variables in file order.
    pub vars: Vec<(String, Value)>,
    /// The location of each numeric array whose data was left out, by address in `vars`
    /// (compared, never dereferenced).
    locs: HashMap<*const Value, Loc>,
    /// The inflated data of the located arrays of compressed elements, copied during the
    /// index pass (an anonymous temporary), if it could be written.
    pub temp: Option<Arc<File>>,
}

impl Index {
    /// Where the data of `v` (a value inside [`Index::vars`]) lies; `None` if it was read.
    pub fn loc(&self, v: &Value) -> Option<Loc> {
        self.locs.get(&(v as *const Value)).copied()
    }
}

/// Why a walk stopped: a malformed file, or a read that failed.
enum Fail {
    Mat(MatError),
    Io(io::Error),
}

impl From<MatError> for Fail {
    fn from(e: MatError) -> Self {
        Fail::Mat(e)
    }
}

impl From<io::Error> for Fail {
    fn from(e: io::Error) -> Self {
        Fail::Io(e)
    }
}

/// A forward-only byte source: `skip` moves on without returning the bytes.
trait Fwd: Read {
    fn skip(&mut self, n: u64) -> io::Result<()>;
}

impl Fwd for BufReader<File> {
    fn skip(&mut self, n: u64) -> io::Result<()> {
        let n = i64::try_from(n).map_err(|_| io::Error::other("skip beyond 2^63 bytes"))?;
        self.seek_relative(n)
    }
}

impl<R: Read> Fwd for flate2::read::ZlibDecoder<R> {
    fn skip(&mut self, n: u64) -> io::Result<()> {
        let got = io::copy(&mut self.by_ref().take(n), &mut io::sink())?;
        if got < n {
            return Err(io::ErrorKind::UnexpectedEof.into());
        }
        Ok(())
    }
}

/// What the index pass collects besides the values.
struct Out {
    /// One entry per numeric array, in file order.
    locs: Vec<Option<Loc>>,
    spool: Spool,
}

/// The temporary the located data of compressed elements is copied to.
struct Spool {
    w: Option<io::BufWriter<File>>,
    pos: u64,
    ok: bool,
}

impl Spool {
    fn write(&mut self, b: &[u8]) {
        use std::io::Write as _;
        if !self.ok {
            return;
        }
        if self.w.is_none() {
            self.w = anon_temp().map(|f| io::BufWriter::with_capacity(1 << 16, f));
        }
        self.ok = self.w.as_mut().is_some_and(|w| w.write_all(b).is_ok());
        self.pos += b.len() as u64;
    }

    fn finish(self) -> Option<Arc<File>> {
        if !self.ok {
            return None;
        }
        let f = self.w?.into_inner().ok()?;
        Some(Arc::new(f))
    }
}

/// An anonymous temporary file in [`std::env::temp_dir`] (removed from the directory as
/// soon as it is opened); `None` if it cannot be made or the platform cannot unlink an
/// open file.
fn anon_temp() -> Option<File> {
    use std::sync::atomic::{AtomicU64, Ordering};
    static COUNT: AtomicU64 = AtomicU64::new(0);
    let nanos = std::time::SystemTime::now()
        .duration_since(std::time::UNIX_EPOCH)
        .map_or(0, |d| d.subsec_nanos());
    let name = std::env::temp_dir().join(format!(
        ".flexhex-mat-{}-{nanos}-{}",
        std::process::id(),
        COUNT.fetch_add(1, Ordering::Relaxed)
    ));
    let f = std::fs::OpenOptions::new()
        .read(true)
        .write(true)
        .create_new(true)
        .open(&name)
        .ok()?;
    if std::fs::remove_file(&name).is_err() {
        drop(f);
        let _ = std::fs::remove_file(&name);
        return None;
    }
    Some(f)
}

/// One data element tag.
struct Tag {
    ty: u32,
    at: u64,
    len: u64,
    /// The data of a small element (in the tag's second word).
    small: Option<Vec<u8>>,
    /// Where the next element starts.
    next: u64,
}

/// A walk over one buffer: the file, or one inflated element (as `Cur` of the whole-file
/// reader, but reading forward from a stream).
struct Src<'l, R> {
    r: R,
    pos: u64,
    /// Bytes in the buffer.
    len: u64,
    be: bool,
    base: u64,
    inflated: bool,
    /// The compressed element this buffer is (for [`Loc::zlib`]).
    zlib: Option<(u64, u64)>,
    /// Whether large numeric data is located instead of read.
    defer: bool,
    out: &'l mut Out,
}

impl<R: Fwd> Src<'_, R> {
    fn offset(&self, at: u64) -> String {
        if self.inflated {
            format!(
                "byte {at} of the compressed element at file offset {}",
                self.base
            )
        } else {
            format!("file offset {}", self.base + at)
        }
    }

    fn read(&mut self, buf: &mut [u8]) -> Result<(), Fail> {
        self.r.read_exact(buf)?;
        self.pos += buf.len() as u64;
        Ok(())
    }

    fn word(&mut self) -> Result<u32, Fail> {
        let mut b = [0u8; 4];
        self.read(&mut b)?;
        Ok(read_u32(&b, self.be))
    }

    /// `n` bytes (fewer than `n` is an error: the buffer holds them, by the checks).
    fn bytes(&mut self, n: u64) -> Result<Vec<u8>, Fail> {
        let mut v = Vec::new();
        (&mut self.r).take(n).read_to_end(&mut v)?;
        self.pos += v.len() as u64;
        if (v.len() as u64) < n {
            return Err(Fail::Io(io::ErrorKind::UnexpectedEof.into()));
        }
        Ok(v)
    }

    fn goto(&mut self, p: u64) -> Result<(), Fail> {
        if p > self.pos {
            self.r.skip(p - self.pos)?;
            self.pos = p;
        }
        Ok(())
    }

    /// The next element's tag within `end` (as `Cur::elem`); the data is not read yet.
    fn tag(&mut self, end: u64, path: &str, pad: bool) -> Result<Tag, Fail> {
        let at = self.pos;
        if end.saturating_sub(at) < 4 {
            return Err(MatError::new(format!(
                "{path}: truncated data element tag at {} ({} bytes left, a tag needs 8)",
                self.offset(at),
                end.saturating_sub(at)
            ))
            .into());
        }
        let first = self.word()?;
        self.tag_rest(end, path, pad, at, first)
    }

    fn tag_rest(
        &mut self,
        end: u64,
        path: &str,
        pad: bool,
        at: u64,
        first: u32,
    ) -> Result<Tag, Fail> {
        if first >> 16 != 0 {
            let len = u64::from(first >> 16);
            let ty = first & 0xffff;
            if len > 4 {
                return Err(MatError::new(format!(
                    "{path}: small data element at {} claims {len} bytes (at most 4)",
                    self.offset(at)
                ))
                .into());
            }
            if at + 4 + len > end {
                return Err(MatError::new(format!(
                    "{path}: truncated small data element at {}",
                    self.offset(at)
                ))
                .into());
            }
            let data = self.bytes(len)?;
            return Ok(Tag {
                ty,
                at,
                len,
                small: Some(data),
                next: (at + 8).min(end),
            });
        }
        if at + 8 > end {
            return Err(MatError::new(format!(
                "{path}: truncated data element tag at {}",
                self.offset(at)
            ))
            .into());
        }
        let len = u64::from(self.word()?);
        let start = at + 8;
        if start + len > end {
            return Err(MatError::new(format!(
                "{path}: data element at {} (type {first}) claims {len} bytes, only {} remain",
                self.offset(at),
                end.saturating_sub(start)
            ))
            .into());
        }
        let next = if pad {
            (start + len.div_ceil(8) * 8).min(end)
        } else {
            start + len
        };
        Ok(Tag {
            ty: first,
            at,
            len,
            small: None,
            next,
        })
    }

    /// The data of `t` (read whole), moving past the element.
    fn data(&mut self, t: &Tag) -> Result<Vec<u8>, Fail> {
        let d = match &t.small {
            Some(d) => d.clone(),
            None => self.bytes(t.len)?,
        };
        self.goto(t.next)?;
        Ok(d)
    }

    /// Numeric data (`part` of `path`): the values if read, their count, their location if
    /// not; moves past the element.
    fn numbers(
        &mut self,
        t: &Tag,
        path: &str,
        part: &str,
    ) -> Result<(Vec<f64>, u64, Option<Loc>), Fail> {
        let off = self.offset(t.at);
        let size = check_numbers(t.ty, t.len as usize, path, part, &|| off.clone())?;
        let count = t.len / size as u64;
        if !self.defer || count <= LOAD_MAX || t.small.is_some() {
            let d = self.data(t)?;
            let v = numbers_of(t.ty, &d, self.be, path, part, &|| off.clone())?;
            return Ok((v, count, None));
        }
        let mut loc = Loc {
            zlib: self.zlib,
            offset: t.at + 8,
            ty: t.ty,
            count,
            be: self.be,
            temp: None,
        };
        if self.zlib.is_some() && self.out.spool.ok {
            // copy the inflated data instead of discarding it
            loc.temp = Some(self.out.spool.pos);
            let mut buf = vec![0u8; 1 << 16];
            let mut left = t.len;
            while left > 0 {
                let k = usize::try_from(left.min(1 << 16)).unwrap_or(1 << 16);
                let b = &mut buf[..k];
                self.read(b)?;
                self.out.spool.write(b);
                left -= k as u64;
            }
        }
        self.goto(t.next)?;
        Ok((Vec::new(), count, Some(loc)))
    }

    /// The content of one `miMATRIX` element (as `read::matrix`); the caller moves past it.
    fn matrix(&mut self, e: &Tag, path: &str, depth: usize) -> Result<(String, Value), Fail> {
        if depth > MAX_DEPTH {
            return Err(MatError::new(format!(
                "{path}: nested deeper than {MAX_DEPTH} levels at {}",
                self.offset(e.at)
            ))
            .into());
        }
        if e.len == 0 {
            self.out.locs.push(None);
            return Ok((String::new(), Value::double(vec![0, 0], vec![])));
        }
        if e.small.is_some() {
            return Err(small_matrix(path, &self.offset(e.at), e.len as usize).into());
        }
        let end = e.at + 8 + e.len;
        let err = |s: &Self, at: u64, what: String| -> Fail {
            MatError::new(format!("{path}: {what} at {}", s.offset(at))).into()
        };
        let flags = self.tag(end, path, true)?;
        if flags.ty != MI_UINT32 || flags.len != 8 {
            return Err(err(
                self,
                flags.at,
                format!(
                    "array flags must be miUINT32 (6) of 8 bytes, found type {} of {} bytes",
                    flags.ty, flags.len
                ),
            ));
        }
        let fd = self.data(&flags)?;
        let fw = read_u32(&fd, self.be);
        let class = fw & 0xff;
        let complex = fw & 0x800 != 0;
        let logical = fw & 0x200 != 0;
        if matches!(class, 5 | 16 | 17) {
            return Ok((
                String::new(),
                Value::Unsupported {
                    class: class_name(class).into(),
                },
            ));
        }
        let de = self.tag(end, path, true)?;
        if de.ty != MI_INT32 || de.len % 4 != 0 || de.len < 8 {
            return Err(err(
                self,
                de.at,
                format!(
                    "dimensions must be miINT32 (5), at least 2 of them; found type {} of {} bytes",
                    de.ty, de.len
                ),
            ));
        }
        let dd = self.data(&de)?;
        let mut dims = Vec::with_capacity(dd.len() / 4);
        for c in dd.chunks_exact(4) {
            let d = read_u32(c, self.be) as i32;
            if d < 0 {
                return Err(err(self, de.at, format!("negative dimension {d}")));
            }
            dims.push(d as usize);
        }
        let n = numel(&dims).ok_or_else(|| {
            err(
                self,
                de.at,
                format!("dimensions {dims:?} overflow the address space"),
            )
        })?;
        let ne = self.tag(end, path, true)?;
        if ne.ty != MI_INT8 && ne.ty != MI_UINT8 {
            return Err(err(
                self,
                ne.at,
                format!("array name must be miINT8 (1), found type {}", ne.ty),
            ));
        }
        let nd = self.data(&ne)?;
        let name = String::from_utf8_lossy(&nd)
            .trim_end_matches('\0')
            .to_string();
        let path = if depth == 0 && !name.is_empty() {
            format!("variable `{name}`")
        } else {
            path.to_string()
        };
        // (`err` keeps the path before the rename, as the whole-file reader's does)
        let path = path.as_str();
        let value = match class {
            6..=15 => {
                let re_e = self.tag(end, path, true)?;
                let (re, re_n, loc) = self.numbers(&re_e, path, "real part")?;
                let im = if complex {
                    let im_e = self.tag(end, path, true)?;
                    Some(self.numbers(&im_e, path, "imaginary part")?)
                } else {
                    None
                };
                let counts = std::iter::once(re_n).chain(im.as_ref().map(|p| p.1));
                for (part, c) in counts.enumerate() {
                    if c != n as u64 {
                        return Err(err(
                            self,
                            re_e.at,
                            format!(
                                "{} has {c} values, dimensions {dims:?} need {n}",
                                if part == 0 {
                                    "real part"
                                } else {
                                    "imaginary part"
                                }
                            ),
                        ));
                    }
                }
                self.out.locs.push(loc);
                let class = NumClass::from_mx(class);
                Value::Num {
                    class,
                    logical,
                    dims,
                    re,
                    im: im.map(|p| p.0),
                }
            }
            4 => {
                let ce = if self.pos >= end {
                    None
                } else {
                    Some(self.tag(end, path, true)?)
                };
                let units = match &ce {
                    None => vec![],
                    Some(ce) => {
                        let d = self.data(ce)?;
                        let off = self.offset(ce.at);
                        chars_of(ce.ty, &d, self.be, path, &|| off.clone())?
                    }
                };
                if units.len() != n {
                    return Err(err(
                        self,
                        ce.as_ref().map_or(self.pos, |c| c.at),
                        format!(
                            "char data has {} characters, dimensions {dims:?} need {n}",
                            units.len()
                        ),
                    ));
                }
                Value::Char { dims, units }
            }
            1 => {
                let left = end - self.pos;
                if n as u64 > left / 8 {
                    return Err(err(
                        self,
                        de.at,
                        format!(
                            "cell dimensions {dims:?} need {n} elements, only {left} bytes remain"
                        ),
                    ));
                }
                let mut items = Vec::with_capacity(n.min(1024));
                for k in 0..n {
                    let sub = format!("{path}{{{}}}", k + 1);
                    let ie = self.tag(end, &sub, true)?;
                    if ie.ty != MI_MATRIX {
                        return Err(err(
                            self,
                            ie.at,
                            format!(
                                "cell element {} has type {}, expected miMATRIX (14)",
                                k + 1,
                                ie.ty
                            ),
                        ));
                    }
                    items.push(self.matrix(&ie, &sub, depth + 1)?.1);
                    self.goto(ie.next)?;
                }
                Value::Cell { dims, items }
            }
            2 | 3 => {
                if class == 3 {
                    let cn = self.tag(end, path, true)?;
                    self.goto(cn.next)?;
                }
                let le = self.tag(end, path, true)?;
                if le.ty != MI_INT32 || le.len != 4 {
                    return Err(err(
                        self,
                        le.at,
                        format!(
                            "struct field name length must be one miINT32 (5), found type {} of {} bytes",
                            le.ty, le.len
                        ),
                    ));
                }
                let ld = self.data(&le)?;
                let flen = read_u32(&ld, self.be) as usize;
                let fe = self.tag(end, path, true)?;
                if fe.ty != MI_INT8 && fe.ty != MI_UINT8 {
                    return Err(err(
                        self,
                        fe.at,
                        format!(
                            "struct field names must be miINT8 (1), found type {}",
                            fe.ty
                        ),
                    ));
                }
                let fdat = self.data(&fe)?;
                if !fdat.is_empty() && (flen == 0 || fdat.len() % flen != 0) {
                    return Err(err(
                        self,
                        fe.at,
                        format!(
                            "struct field names take {} bytes, not a multiple of the field name length {flen}",
                            fdat.len()
                        ),
                    ));
                }
                let fields: Vec<String> = if fdat.is_empty() {
                    vec![]
                } else {
                    fdat.chunks(flen)
                        .map(|c| {
                            let end = c.iter().position(|&b| b == 0).unwrap_or(c.len());
                            String::from_utf8_lossy(&c[..end]).into_owned()
                        })
                        .collect()
                };
                let nf = fields.len();
                let left = usize::try_from(end - self.pos).unwrap_or(usize::MAX);
                let total = n.checked_mul(nf).filter(|&t| t <= left / 8).ok_or_else(|| {
                    err(
                        self,
                        de.at,
                        format!(
                            "struct dimensions {dims:?} with {nf} fields need more elements than the {left} bytes left can hold"
                        ),
                    )
                })?;
                let mut elems = Vec::with_capacity(n.min(1024));
                let mut row = Vec::with_capacity(nf.min(1024));
                for k in 0..total {
                    let (el, f) = (k / nf.max(1), k % nf.max(1));
                    let sub = if n == 1 {
                        format!("{path}.{}", fields.get(f).map_or("?", String::as_str))
                    } else {
                        format!(
                            "{path}({}).{}",
                            el + 1,
                            fields.get(f).map_or("?", String::as_str)
                        )
                    };
                    let ie = self.tag(end, &sub, true)?;
                    if ie.ty != MI_MATRIX {
                        return Err(err(
                            self,
                            ie.at,
                            format!("{sub} has type {}, expected miMATRIX (14)", ie.ty),
                        ));
                    }
                    row.push(self.matrix(&ie, &sub, depth + 1)?.1);
                    self.goto(ie.next)?;
                    if row.len() == nf {
                        elems.push(std::mem::take(&mut row));
                    }
                }
                if nf == 0 {
                    elems = vec![Vec::new(); n.min(left)];
                    if elems.len() != n {
                        return Err(err(
                            self,
                            de.at,
                            format!("struct dimensions {dims:?} too large"),
                        ));
                    }
                }
                Value::Struct {
                    dims,
                    fields,
                    elems,
                }
            }
            other => {
                return Err(err(self, flags.at, format!("unknown array class {other}")));
            }
        };
        Ok((name, value))
    }
}

fn io_err(e: io::Error) -> MatError {
    MatError::new(format!("cannot read the file: {e}"))
}

/// A reader of `len` bytes of `file` from `start`.
fn region(path: &Path, start: u64, len: u64) -> io::Result<BufReader<io::Take<File>>> {
    let mut f = File::open(path)?;
    f.seek(SeekFrom::Start(start))?;
    Ok(BufReader::with_capacity(1 << 16, f.take(len)))
}

/// Index the MAT-file at `path` (module doc). Numeric arrays of more than [`LOAD_MAX`]
/// values are located, not read, when `defer`; the located data of compressed elements is
/// copied to a temporary when `spill` (else cursors inflate again).
///
/// # Errors
/// [`MatError`] exactly as [`super::read_file`] gives it for a malformed file; a failed
/// read (`cannot read the file`).
pub(super) fn index(path: &Path, defer: bool, spill: bool) -> Result<Index, MatError> {
    let file = File::open(path).map_err(io_err)?;
    let flen = file.metadata().map_err(io_err)?.len();
    let mut r = BufReader::with_capacity(1 << 16, file);
    let mut head = Vec::with_capacity(128);
    (&mut r).take(128).read_to_end(&mut head).map_err(io_err)?;
    let be = header(&head)?;
    let mut out = Out {
        locs: Vec::new(),
        spool: Spool {
            w: None,
            pos: 0,
            ok: spill,
        },
    };
    let mut vars = Vec::new();
    {
        let mut src = Src {
            r,
            pos: 128,
            len: flen,
            be,
            base: 0,
            inflated: false,
            zlib: None,
            defer,
            out: &mut out,
        };
        while src.len.saturating_sub(src.pos) >= 8 {
            let where_ = format!("variable {}", vars.len() + 1);
            let at = src.pos;
            let first = src.word().map_err(fail_file)?;
            let e = src
                .tag_rest(src.len, &where_, first != MI_COMPRESSED, at, first)
                .map_err(fail_file)?;
            let (name, value) = match e.ty {
                MI_COMPRESSED => {
                    let v = inflated(path, &e, be, defer, &where_, &mut *src.out)?;
                    src.goto(e.next).map_err(fail_file)?;
                    v
                }
                MI_MATRIX => {
                    let v = src.matrix(&e, &where_, 0).map_err(fail_file)?;
                    src.goto(e.next).map_err(fail_file)?;
                    v
                }
                other => {
                    return Err(MatError::new(format!(
                        "{where_}: top-level data element at {} has type {other}, expected miMATRIX (14) or miCOMPRESSED (15)",
                        src.offset(e.at)
                    )));
                }
            };
            vars.push((name, value));
        }
    }
    // Pair the located arrays with their values: parse order is the depth-first order.
    let mut leaves = Vec::new();
    for (_, v) in &vars {
        num_leaves(v, &mut leaves);
    }
    let Out { locs, spool } = out;
    let temp = spool.finish();
    if leaves.len() != locs.len() {
        return Err(MatError::new(format!(
            "internal: {} numeric arrays indexed, {} located",
            leaves.len(),
            locs.len()
        )));
    }
    let locs = leaves
        .into_iter()
        .zip(locs)
        .filter_map(|(v, l)| l.map(|l| (v, l)))
        .collect();
    Ok(Index { vars, locs, temp })
}

/// The numeric arrays in `v`, depth first.
fn num_leaves(v: &Value, out: &mut Vec<*const Value>) {
    match v {
        Value::Num { .. } => out.push(v as *const Value),
        Value::Cell { items, .. } => items.iter().for_each(|i| num_leaves(i, out)),
        Value::Struct { elems, .. } => elems.iter().flatten().for_each(|i| num_leaves(i, out)),
        Value::Char { .. } | Value::Unsupported { .. } => {}
    }
}

fn fail_file(f: Fail) -> MatError {
    match f {
        Fail::Mat(e) => e,
        Fail::Io(e) => io_err(e),
    }
}

/// A top-level `miCOMPRESSED` element (as `read::inflated`): checked by a first inflation,
/// then walked by a second.
fn inflated(
    path: &Path,
    e: &Tag,
    be: bool,
    defer: bool,
    where_: &str,
    out: &mut Out,
) -> Result<(String, Value), MatError> {
    let at = e.at;
    let bad = |what: String| {
        MatError::new(format!(
            "{where_}: compressed element at file offset {at}: {what}"
        ))
    };
    let open = || -> Result<Box<dyn Read>, MatError> {
        Ok(match &e.small {
            Some(d) => Box::new(io::Cursor::new(d.clone())),
            None => Box::new(region(path, at + 8, e.len).map_err(io_err)?),
        })
    };
    let clen = e.small.as_ref().map_or(e.len, |d| d.len() as u64);
    let mut z = Counted {
        r: flate2::read::ZlibDecoder::new(open()?),
        n: 0,
        err: None,
    };
    let mut tag = [0u8; 8];
    z.read_exact(&mut tag)
        .map_err(|err| bad(format!("cannot inflate the element tag: {err}")))?;
    let ty = read_u32(&tag[..4], be);
    let len = read_u32(&tag[4..], be) as usize;
    if ty != MI_MATRIX {
        return Err(bad(format!(
            "holds a data element of type {ty}, expected miMATRIX (14)"
        )));
    }
    let bound = (clen as usize).saturating_mul(DEFLATE_MAX_RATIO);
    if len > bound {
        return Err(bad(format!(
            "the inner element claims {len} bytes, more than {bound} ({DEFLATE_MAX_RATIO} x the {clen} compressed bytes)"
        )));
    }
    // The walk, over the stream as it inflates (the tag read again from a replay of its 8
    // bytes); then the rest drained. A corrupt or short stream is reported before anything
    // the walk found, as the whole-file reader (which inflates first) reports it.
    let total = 8 + len as u64;
    let mut src = Src {
        r: Replay {
            head: tag,
            at: 0,
            r: &mut z,
        },
        pos: 0,
        len: total,
        be,
        base: at,
        inflated: true,
        zlib: e.small.is_none().then_some((at + 8, e.len)),
        defer: defer && e.small.is_none(),
        out,
    };
    let walked = src
        .tag(total, where_, true)
        .and_then(|inner| src.matrix(&inner, where_, 0));
    if z.err.is_none() && z.n < total {
        let rest = total - z.n;
        let _ = io::copy(&mut (&mut z).take(rest), &mut io::sink());
    }
    if let Some(err) = &z.err {
        return Err(bad(format!("corrupt zlib stream: {err}")));
    }
    if z.n < total {
        return Err(bad(format!(
            "the inner element claims {len} bytes, the stream inflates to {}",
            z.n - 8
        )));
    }
    walked.map_err(|f| match f {
        Fail::Mat(m) => m,
        Fail::Io(err) => bad(format!("cannot inflate: {err}")),
    })
}

/// A reader that counts the bytes it delivers and keeps the first error's message.
struct Counted<R> {
    r: R,
    n: u64,
    err: Option<String>,
}

impl<R: Read> Read for Counted<R> {
    fn read(&mut self, buf: &mut [u8]) -> io::Result<usize> {
        if let Some(e) = &self.err {
            return Err(io::Error::other(e.clone()));
        }
        match self.r.read(buf) {
            Ok(k) => {
                self.n += k as u64;
                Ok(k)
            }
            Err(e) if e.kind() == io::ErrorKind::Interrupted => Err(e),
            Err(e) => {
                self.err = Some(e.to_string());
                Err(e)
            }
        }
    }
}

/// The 8 bytes already read, then the rest of the stream.
struct Replay<'r, R> {
    head: [u8; 8],
    at: usize,
    r: &'r mut R,
}

impl<R: Read> Read for Replay<'_, R> {
    fn read(&mut self, buf: &mut [u8]) -> io::Result<usize> {
        if let Some(h) = self.head.get(self.at..).filter(|h| !h.is_empty()) {
            let k = h.len().min(buf.len());
            buf[..k].copy_from_slice(&h[..k]);
            self.at += k;
            return Ok(k);
        }
        self.r.read(buf)
    }
}

impl<R: Read> Fwd for Replay<'_, R> {
    fn skip(&mut self, n: u64) -> io::Result<()> {
        let got = io::copy(&mut self.by_ref().take(n), &mut io::sink())?;
        if got < n {
            return Err(io::ErrorKind::UnexpectedEof.into());
        }
        Ok(())
    }
}

/// Reads the values of one located array in blocks, for one channel or for the `stride`
/// channels that share its rows (a `k x N` matrix).
pub(super) struct Cursor {
    r: Box<dyn Read>,
    ty: u32,
    be: bool,
    size: usize,
    stride: usize,
    /// (channel, offset within a row of `stride` values).
    targets: Vec<(usize, usize)>,
    /// Rows of `stride` values left.
    left: u64,
    buf: Vec<u8>,
    vals: Vec<f64>,
    what: String,
}

impl Cursor {
    /// A cursor over the values `first + k stride + o` (k = 0, 1, ...; o one of the
    /// targets' offsets) of the array at `loc` in the file at `path`, `rows` rows: read
    /// from the index's temporary `temp` when the data was copied there.
    ///
    /// # Errors
    /// [`MatError`] when the file cannot be read to the data (`what` names the channel).
    #[allow(clippy::too_many_arguments)]
    pub fn open(
        path: &Path,
        loc: &Loc,
        first: u64,
        stride: usize,
        rows: u64,
        targets: Vec<(usize, usize)>,
        what: String,
        temp: Option<&Arc<File>>,
    ) -> Result<Cursor, MatError> {
        let size = value_size(loc.ty).unwrap_or(8);
        let start = loc.offset + first * size as u64;
        let fail = |e: io::Error| MatError::new(format!("{what}: cannot read the data: {e}"));
        let r: Box<dyn Read> = match (loc.zlib, temp.zip(loc.temp)) {
            (Some(_), Some((f, at))) => Box::new(BufReader::with_capacity(
                1 << 16,
                At {
                    f: Arc::clone(f),
                    pos: at + first * size as u64,
                },
            )),
            (None, _) => Box::new(region(path, start, u64::MAX).map_err(fail)?),
            (Some((zs, zl)), None) => {
                let mut z = flate2::read::ZlibDecoder::new(region(path, zs, zl).map_err(fail)?);
                z.skip(start).map_err(fail)?;
                Box::new(z)
            }
        };
        Ok(Cursor {
            r,
            ty: loc.ty,
            be: loc.be,
            size,
            stride,
            targets,
            left: rows,
            buf: Vec::new(),
            vals: Vec::new(),
            what,
        })
    }

    /// A cursor over the values `first + k` (k < `rows`) of an array inflated into the
    /// temporary `file` by [`inflate_to_temp`] (its values from byte 0).
    pub fn open_temp(
        file: &Arc<File>,
        loc: &Loc,
        first: u64,
        rows: u64,
        target: usize,
        what: String,
    ) -> Cursor {
        let size = value_size(loc.ty).unwrap_or(8);
        Cursor {
            r: Box::new(BufReader::with_capacity(
                1 << 16,
                At {
                    f: Arc::clone(file),
                    pos: first * size as u64,
                },
            )),
            ty: loc.ty,
            be: loc.be,
            size,
            stride: 1,
            targets: vec![(target, 0)],
            left: rows,
            buf: Vec::new(),
            vals: Vec::new(),
            what,
        }
    }

    /// Append the next `rows` rows (fewer at the end) to the target channels of `out`;
    /// returns the rows read.
    ///
    /// # Errors
    /// [`MatError`] when the read fails (the file changed since the index).
    pub fn read(&mut self, rows: usize, out: &mut [Vec<f64>]) -> Result<usize, MatError> {
        let rows = rows.min(usize::try_from(self.left).unwrap_or(usize::MAX));
        if rows == 0 {
            return Ok(0);
        }
        let width = self.stride;
        self.buf.resize(rows * width * self.size, 0);
        self.r
            .read_exact(&mut self.buf)
            .map_err(|e| MatError::new(format!("{}: cannot read the data: {e}", self.what)))?;
        self.vals.clear();
        decode(self.ty, self.be, &self.buf, &mut self.vals);
        for &(c, o) in &self.targets {
            if let Some(ch) = out.get_mut(c) {
                ch.extend((0..rows).filter_map(|k| self.vals.get(k * width + o)));
            }
        }
        self.left -= rows as u64;
        Ok(rows)
    }
}

/// Positional reads of a shared file: each reader seeks to its own offset before reading
/// (the readers take turns on one thread).
struct At {
    f: Arc<File>,
    pos: u64,
}

impl Read for At {
    fn read(&mut self, buf: &mut [u8]) -> io::Result<usize> {
        let mut f: &File = &self.f;
        f.seek(SeekFrom::Start(self.pos))?;
        let k = f.read(buf)?;
        self.pos += k as u64;
        Ok(k)
    }
}

/// Inflate the data of the compressed array at `loc` once into an anonymous temporary (in
/// [`std::env::temp_dir`], removed from the directory as soon as it is opened), for the
/// columns of an `N x k` matrix to be read from there by position instead of each
/// inflating the element again. `None` when `loc` is not compressed or the temporary
/// cannot be made or written (the caller then inflates per column).
pub(super) fn inflate_to_temp(path: &Path, loc: &Loc) -> Option<Arc<File>> {
    let (zs, zl) = loc.zlib?;
    let size = value_size(loc.ty)? as u64;
    let f = anon_temp()?;
    let mut z = flate2::read::ZlibDecoder::new(region(path, zs, zl).ok()?);
    z.skip(loc.offset).ok()?;
    let bytes = loc.count.checked_mul(size)?;
    let mut w = io::BufWriter::with_capacity(1 << 16, &f);
    let got = io::copy(&mut (&mut z).take(bytes), &mut w).ok()?;
    w.into_inner().ok()?;
    (got == bytes).then(|| Arc::new(f))
}
