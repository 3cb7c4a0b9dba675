//! The MAT level-5 reader (see the module doc of [`crate::mat`]).

use super::{MAX_DEPTH, MatError, NumClass, Value, numel};
use std::io::Read;
use std::path::Path;

// Data types (miXXX) of the data element tags.
pub(super) const MI_INT8: u32 = 1;
pub(super) const MI_UINT8: u32 = 2;
pub(super) const MI_INT16: u32 = 3;
pub(super) const MI_UINT16: u32 = 4;
pub(super) const MI_INT32: u32 = 5;
pub(super) const MI_UINT32: u32 = 6;
pub(super) const MI_SINGLE: u32 = 7;
pub(super) const MI_DOUBLE: u32 = 9;
pub(super) const MI_INT64: u32 = 12;
pub(super) const MI_UINT64: u32 = 13;
pub(super) const MI_MATRIX: u32 = 14;
pub(super) const MI_COMPRESSED: u32 = 15;
pub(super) const MI_UTF8: u32 = 16;
pub(super) const MI_UTF16: u32 = 17;
pub(super) const MI_UTF32: u32 = 18;

/// Largest expansion of a deflate stream (RFC 1951: a 258-byte match per ~2 bits).
pub(super) const DEFLATE_MAX_RATIO: usize = 1032;

/// Read all variables of a MAT-file, in file order.
///
/// # Errors
/// [`MatError`] naming the byte offset and variable for anything malformed.
pub fn read_file(path: &Path) -> Result<Vec<(String, Value)>, MatError> {
    let bytes =
        std::fs::read(path).map_err(|e| MatError::new(format!("cannot read the file: {e}")))?;
    read_bytes(&bytes)
}

/// A cursor over one buffer: the file, or one decompressed element.
struct Cur<'a> {
    buf: &'a [u8],
    pos: usize,
    be: bool,
    /// File offset of `buf[0]` (for a decompressed buffer, the compressed element's offset).
    base: usize,
    /// Whether `buf` is a decompressed stream (offsets are then within it).
    inflated: bool,
}

/// One data element: its type, data bytes and the offset of its tag.
struct Elem<'a> {
    ty: u32,
    data: &'a [u8],
    at: usize,
    /// Whether it is in the small-element form (data in the tag's second word).
    small: bool,
}

impl<'a> Cur<'a> {
    fn offset(&self, at: usize) -> String {
        if self.inflated {
            format!(
                "byte {at} of the compressed element at file offset {}",
                self.base
            )
        } else {
            format!("file offset {}", self.base + at)
        }
    }

    fn u32_at(&self, at: usize) -> Option<u32> {
        let b: [u8; 4] = self.buf.get(at..at.checked_add(4)?)?.try_into().ok()?;
        Some(if self.be {
            u32::from_be_bytes(b)
        } else {
            u32::from_le_bytes(b)
        })
    }

    fn at_end(&self) -> bool {
        self.pos >= self.buf.len()
    }

    /// The next element (small or normal form), advancing past it and its padding to 8
    /// bytes (`pad = false`: exactly past its data, as after a compressed element).
    fn elem(&mut self, path: &str, pad: bool) -> Result<Elem<'a>, MatError> {
        let at = self.pos;
        let first = self.u32_at(at).ok_or_else(|| {
            MatError::new(format!(
                "{path}: truncated data element tag at {} ({} bytes left, a tag needs 8)",
                self.offset(at),
                self.buf.len().saturating_sub(at)
            ))
        })?;
        if first >> 16 != 0 {
            // small element: 2 bytes length, 2 bytes type, up to 4 bytes of data
            let len = (first >> 16) as usize;
            let ty = first & 0xffff;
            if len > 4 {
                return Err(MatError::new(format!(
                    "{path}: small data element at {} claims {len} bytes (at most 4)",
                    self.offset(at)
                )));
            }
            let data = self.buf.get(at + 4..at + 4 + len).ok_or_else(|| {
                MatError::new(format!(
                    "{path}: truncated small data element at {}",
                    self.offset(at)
                ))
            })?;
            self.pos = (at + 8).min(self.buf.len());
            return Ok(Elem {
                ty,
                data,
                at,
                small: true,
            });
        }
        let len = self.u32_at(at + 4).ok_or_else(|| {
            MatError::new(format!(
                "{path}: truncated data element tag at {}",
                self.offset(at)
            ))
        })? as usize;
        let start = at + 8;
        let end = start.checked_add(len).filter(|&e| e <= self.buf.len());
        let Some(end) = end else {
            return Err(MatError::new(format!(
                "{path}: data element at {} (type {first}) claims {len} bytes, only {} remain",
                self.offset(at),
                self.buf.len().saturating_sub(start)
            )));
        };
        let data = &self.buf[start..end];
        self.pos = if pad {
            // padding to a multiple of 8 bytes, counted from this element's own tag
            start
                .saturating_add(len.div_ceil(8).saturating_mul(8))
                .min(self.buf.len())
        } else {
            end
        };
        Ok(Elem {
            ty: first,
            data,
            at,
            small: false,
        })
    }
}

/// Read all variables of a MAT-file held in memory.
///
/// # Errors
/// As [`read_file`].
pub fn read_bytes(bytes: &[u8]) -> Result<Vec<(String, Value)>, MatError> {
    let be = header(bytes)?;
    let mut cur = Cur {
        buf: bytes,
        pos: 128,
        be,
        base: 0,
        inflated: false,
    };
    let mut vars = Vec::new();
    while cur.buf.len().saturating_sub(cur.pos) >= 8 {
        let where_ = format!("variable {}", vars.len() + 1);
        let peek = cur.u32_at(cur.pos).unwrap_or(0);
        let pad = peek != MI_COMPRESSED;
        let e = cur.elem(&where_, pad)?;
        let (name, value) = match e.ty {
            MI_COMPRESSED => inflated(&e, be, &where_)?,
            MI_MATRIX => matrix(&cur, &e, &where_, 0)?,
            other => {
                return Err(MatError::new(format!(
                    "{where_}: top-level data element at {} has type {other}, expected miMATRIX (14) or miCOMPRESSED (15)",
                    cur.offset(e.at)
                )));
            }
        };
        vars.push((name, value));
    }
    Ok(vars)
}

/// Check the 128-byte level-5 header of a file of `bytes.len()` bytes (at least its first
/// 128 bytes given, or all of a shorter file): the byte order (`true`: big-endian).
pub(super) fn header(bytes: &[u8]) -> Result<bool, MatError> {
    if bytes.len() < 128 {
        return Err(MatError::new(format!(
            "not a MAT-file: {} bytes, the level-5 header alone is 128",
            bytes.len()
        )));
    }
    let text = String::from_utf8_lossy(&bytes[..116]);
    if bytes[..4].contains(&0) {
        return Err(MatError::new(
            "not a level-5 MAT-file (a MAT v4 file or another format): save it with `save -v7` in MATLAB or Octave, or scipy.io.savemat",
        ));
    }
    let be = match &bytes[126..128] {
        b"IM" => false,
        b"MI" => true,
        other => {
            return Err(MatError::new(format!(
                "not a level-5 MAT-file: header bytes 126..128 are {other:?}, expected \"IM\" or \"MI\" (header text: {:?})",
                text.trim_end()
            )));
        }
    };
    let version = if be {
        u16::from_be_bytes([bytes[124], bytes[125]])
    } else {
        u16::from_le_bytes([bytes[124], bytes[125]])
    };
    if version == 0x0200 || text.contains("MATLAB 7.3") {
        return Err(MatError::new(
            "MAT v7.3 (HDF5) files are not supported: save with `save -v7` (MATLAB, Octave) or scipy.io.savemat",
        ));
    }
    if version != 0x0100 {
        return Err(MatError::new(format!(
            "unsupported MAT-file version 0x{version:04x} at file offset 124 (expected 0x0100)"
        )));
    }
    Ok(be)
}

/// Decompress a top-level `miCOMPRESSED` element and read the `miMATRIX` inside.
fn inflated(e: &Elem, be: bool, where_: &str) -> Result<(String, Value), MatError> {
    let at = e.at;
    let bad = |what: String| {
        MatError::new(format!(
            "{where_}: compressed element at file offset {at}: {what}"
        ))
    };
    let mut z = flate2::read::ZlibDecoder::new(e.data);
    let mut tag = [0u8; 8];
    z.read_exact(&mut tag)
        .map_err(|err| bad(format!("cannot inflate the element tag: {err}")))?;
    let word = |b: &[u8]| -> u32 {
        let b = [b[0], b[1], b[2], b[3]];
        if be {
            u32::from_be_bytes(b)
        } else {
            u32::from_le_bytes(b)
        }
    };
    let ty = word(&tag[..4]);
    let len = word(&tag[4..]) as usize;
    if ty != MI_MATRIX {
        return Err(bad(format!(
            "holds a data element of type {ty}, expected miMATRIX (14)"
        )));
    }
    let bound = e.data.len().saturating_mul(DEFLATE_MAX_RATIO);
    if len > bound {
        return Err(bad(format!(
            "the inner element claims {len} bytes, more than {bound} ({DEFLATE_MAX_RATIO} x the {} compressed bytes)",
            e.data.len()
        )));
    }
    let mut buf = tag.to_vec();
    (&mut z)
        .take(len as u64)
        .read_to_end(&mut buf)
        .map_err(|err| bad(format!("corrupt zlib stream: {err}")))?;
    if buf.len() != 8 + len {
        return Err(bad(format!(
            "the inner element claims {len} bytes, the stream inflates to {}",
            buf.len() - 8
        )));
    }
    let mut cur = Cur {
        buf: &buf,
        pos: 0,
        be,
        base: at,
        inflated: true,
    };
    let inner = cur.elem(where_, true)?;
    matrix(&cur, &inner, where_, 0)
}

/// The error for an `miMATRIX` in the small-element form (at most 4 bytes: no array fits).
pub(super) fn small_matrix(path: &str, offset: &str, len: usize) -> MatError {
    MatError::new(format!(
        "{path}: miMATRIX element at {offset} is in the small form ({len} bytes): too short for an array"
    ))
}

pub(super) fn class_name(c: u32) -> &'static str {
    match c {
        5 => "sparse",
        16 => "function handle",
        17 => "opaque object (MATLAB string, table, ...)",
        _ => "unknown class",
    }
}

/// Parse the content of one `miMATRIX` element: (name, value).
fn matrix(outer: &Cur, e: &Elem, path: &str, depth: usize) -> Result<(String, Value), MatError> {
    if depth > MAX_DEPTH {
        return Err(MatError::new(format!(
            "{path}: nested deeper than {MAX_DEPTH} levels at {}",
            outer.offset(e.at)
        )));
    }
    if e.data.is_empty() {
        // an empty miMATRIX: scipy writes this for an empty placeholder
        return Ok((String::new(), Value::double(vec![0, 0], vec![])));
    }
    if e.small {
        return Err(small_matrix(path, &outer.offset(e.at), e.data.len()));
    }
    let start = e.at + 8;
    let mut cur = Cur {
        buf: &outer.buf[..start + e.data.len()],
        pos: start,
        be: outer.be,
        base: outer.base,
        inflated: outer.inflated,
    };
    let err = |cur: &Cur, at: usize, what: String| {
        MatError::new(format!("{path}: {what} at {}", cur.offset(at)))
    };
    // array flags
    let flags = cur.elem(path, true)?;
    if flags.ty != MI_UINT32 || flags.data.len() != 8 {
        return Err(err(
            &cur,
            flags.at,
            format!(
                "array flags must be miUINT32 (6) of 8 bytes, found type {} of {} bytes",
                flags.ty,
                flags.data.len()
            ),
        ));
    }
    let fw = read_u32(flags.data, cur.be);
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
    // dimensions
    let de = cur.elem(path, true)?;
    if de.ty != MI_INT32 || de.data.len() % 4 != 0 || de.data.len() < 8 {
        return Err(err(
            &cur,
            de.at,
            format!(
                "dimensions must be miINT32 (5), at least 2 of them; found type {} of {} bytes",
                de.ty,
                de.data.len()
            ),
        ));
    }
    let mut dims = Vec::with_capacity(de.data.len() / 4);
    for c in de.data.chunks_exact(4) {
        let d = read_u32(c, cur.be) as i32;
        if d < 0 {
            return Err(err(&cur, de.at, format!("negative dimension {d}")));
        }
        dims.push(d as usize);
    }
    let n = numel(&dims).ok_or_else(|| {
        err(
            &cur,
            de.at,
            format!("dimensions {dims:?} overflow the address space"),
        )
    })?;
    // name
    let ne = cur.elem(path, true)?;
    if ne.ty != MI_INT8 && ne.ty != MI_UINT8 {
        return Err(err(
            &cur,
            ne.at,
            format!("array name must be miINT8 (1), found type {}", ne.ty),
        ));
    }
    let name = String::from_utf8_lossy(ne.data)
        .trim_end_matches('\0')
        .to_string();
    let path = if depth == 0 && !name.is_empty() {
        format!("variable `{name}`")
    } else {
        path.to_string()
    };
    let path = path.as_str();
    let value = match class {
        6..=15 => {
            let re_e = cur.elem(path, true)?;
            let re = numbers(&cur, &re_e, path, "real part")?;
            let im = if complex {
                let im_e = cur.elem(path, true)?;
                Some(numbers(&cur, &im_e, path, "imaginary part")?)
            } else {
                None
            };
            for (part, v) in std::iter::once(&re).chain(im.iter()).enumerate() {
                if v.len() != n {
                    return Err(err(
                        &cur,
                        re_e.at,
                        format!(
                            "{} has {} values, dimensions {dims:?} need {n}",
                            if part == 0 {
                                "real part"
                            } else {
                                "imaginary part"
                            },
                            v.len()
                        ),
                    ));
                }
            }
            let class = NumClass::from_mx(class);
            Value::Num {
                class,
                logical,
                dims,
                re,
                im,
            }
        }
        4 => {
            let ce = if cur.at_end() {
                None
            } else {
                Some(cur.elem(path, true)?)
            };
            let units = match &ce {
                None => vec![],
                Some(ce) => chars(&cur, ce, path)?,
            };
            if units.len() != n {
                return Err(err(
                    &cur,
                    ce.map_or(cur.pos, |c| c.at),
                    format!(
                        "char data has {} characters, dimensions {dims:?} need {n}",
                        units.len()
                    ),
                ));
            }
            Value::Char { dims, units }
        }
        1 => {
            let left = cur.buf.len() - cur.pos;
            if n > left / 8 {
                return Err(err(
                    &cur,
                    de.at,
                    format!("cell dimensions {dims:?} need {n} elements, only {left} bytes remain"),
                ));
            }
            let mut items = Vec::with_capacity(n);
            for k in 0..n {
                let sub = format!("{path}{{{}}}", k + 1);
                let ie = cur.elem(&sub, true)?;
                if ie.ty != MI_MATRIX {
                    return Err(err(
                        &cur,
                        ie.at,
                        format!(
                            "cell element {} has type {}, expected miMATRIX (14)",
                            k + 1,
                            ie.ty
                        ),
                    ));
                }
                items.push(matrix(&cur, &ie, &sub, depth + 1)?.1);
            }
            Value::Cell { dims, items }
        }
        2 | 3 => {
            if class == 3 {
                // object: class name, then as a struct
                cur.elem(path, true)?;
            }
            let le = cur.elem(path, true)?;
            if le.ty != MI_INT32 || le.data.len() != 4 {
                return Err(err(
                    &cur,
                    le.at,
                    format!(
                        "struct field name length must be one miINT32 (5), found type {} of {} bytes",
                        le.ty,
                        le.data.len()
                    ),
                ));
            }
            let flen = read_u32(le.data, cur.be) as usize;
            let fe = cur.elem(path, true)?;
            if fe.ty != MI_INT8 && fe.ty != MI_UINT8 {
                return Err(err(
                    &cur,
                    fe.at,
                    format!(
                        "struct field names must be miINT8 (1), found type {}",
                        fe.ty
                    ),
                ));
            }
            if !fe.data.is_empty() && (flen == 0 || fe.data.len() % flen != 0) {
                return Err(err(
                    &cur,
                    fe.at,
                    format!(
                        "struct field names take {} bytes, not a multiple of the field name length {flen}",
                        fe.data.len()
                    ),
                ));
            }
            let fields: Vec<String> = if fe.data.is_empty() {
                vec![]
            } else {
                fe.data
                    .chunks(flen)
                    .map(|c| {
                        let end = c.iter().position(|&b| b == 0).unwrap_or(c.len());
                        String::from_utf8_lossy(&c[..end]).into_owned()
                    })
                    .collect()
            };
            let nf = fields.len();
            let left = cur.buf.len() - cur.pos;
            let total = n.checked_mul(nf).filter(|&t| t <= left / 8).ok_or_else(|| {
                err(
                    &cur,
                    de.at,
                    format!(
                        "struct dimensions {dims:?} with {nf} fields need more elements than the {left} bytes left can hold"
                    ),
                )
            })?;
            let mut elems = Vec::with_capacity(n);
            let mut row = Vec::with_capacity(nf);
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
                let ie = cur.elem(&sub, true)?;
                if ie.ty != MI_MATRIX {
                    return Err(err(
                        &cur,
                        ie.at,
                        format!("{sub} has type {}, expected miMATRIX (14)", ie.ty),
                    ));
                }
                row.push(matrix(&cur, &ie, &sub, depth + 1)?.1);
                if row.len() == nf {
                    elems.push(std::mem::take(&mut row));
                }
            }
            if nf == 0 {
                elems = vec![Vec::new(); n.min(left)];
                if elems.len() != n {
                    return Err(err(
                        &cur,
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
            return Err(err(&cur, flags.at, format!("unknown array class {other}")));
        }
    };
    Ok((name, value))
}

pub(super) fn read_u32(b: &[u8], be: bool) -> u32 {
    let a = [
        b.first().copied().unwrap_or(0),
        b.get(1).copied().unwrap_or(0),
        b.get(2).copied().unwrap_or(0),
        b.get(3).copied().unwrap_or(0),
    ];
    if be {
        u32::from_be_bytes(a)
    } else {
        u32::from_le_bytes(a)
    }
}

/// Bytes of one value of the numeric data type `ty` (`miINT8` .. `miUINT64`), `None` for a
/// type that is not numeric.
pub(super) fn value_size(ty: u32) -> Option<usize> {
    match ty {
        MI_INT8 | MI_UINT8 => Some(1),
        MI_INT16 | MI_UINT16 => Some(2),
        MI_INT32 | MI_UINT32 | MI_SINGLE => Some(4),
        MI_DOUBLE | MI_INT64 | MI_UINT64 => Some(8),
        _ => None,
    }
}

/// Append the values of `data` (whole values of the numeric type `ty`, byte order `be`) to
/// `out` as `f64`.
pub(super) fn decode(ty: u32, be: bool, data: &[u8], out: &mut Vec<f64>) {
    let size = value_size(ty).unwrap_or(8);
    out.reserve(data.len() / size);
    for c in data.chunks_exact(size) {
        let mut b = [0u8; 8];
        b[..size].copy_from_slice(c);
        if be {
            b[..size].reverse();
        }
        let v = match ty {
            MI_INT8 => b[0] as i8 as f64,
            MI_UINT8 => b[0] as f64,
            MI_INT16 => i16::from_le_bytes([b[0], b[1]]) as f64,
            MI_UINT16 => u16::from_le_bytes([b[0], b[1]]) as f64,
            MI_INT32 => i32::from_le_bytes([b[0], b[1], b[2], b[3]]) as f64,
            MI_UINT32 => u32::from_le_bytes([b[0], b[1], b[2], b[3]]) as f64,
            MI_SINGLE => f32::from_le_bytes([b[0], b[1], b[2], b[3]]) as f64,
            MI_INT64 => i64::from_le_bytes(b) as f64,
            MI_UINT64 => u64::from_le_bytes(b) as f64,
            _ => f64::from_le_bytes(b),
        };
        out.push(v);
    }
}

/// Check the type and length of numeric data (`part` of `path`, at the place `offset`
/// names): the size of one value.
pub(super) fn check_numbers(
    ty: u32,
    len: usize,
    path: &str,
    part: &str,
    offset: &dyn Fn() -> String,
) -> Result<usize, MatError> {
    let Some(size) = value_size(ty) else {
        return Err(MatError::new(format!(
            "{path}: {part} at {} has data type {ty}, not a numeric type",
            offset()
        )));
    };
    if !len.is_multiple_of(size) {
        return Err(MatError::new(format!(
            "{path}: {part} at {} has {len} bytes, not a multiple of {size}",
            offset()
        )));
    }
    Ok(size)
}

/// Decode numeric data of type `ty` as `f64` values, after [`check_numbers`].
pub(super) fn numbers_of(
    ty: u32,
    data: &[u8],
    be: bool,
    path: &str,
    part: &str,
    offset: &dyn Fn() -> String,
) -> Result<Vec<f64>, MatError> {
    check_numbers(ty, data.len(), path, part, offset)?;
    let mut out = Vec::new();
    decode(ty, be, data, &mut out);
    Ok(out)
}

/// Decode a numeric data element as `f64` values (any storage type).
fn numbers(cur: &Cur, e: &Elem, path: &str, part: &str) -> Result<Vec<f64>, MatError> {
    numbers_of(e.ty, e.data, cur.be, path, part, &|| cur.offset(e.at))
}

/// Decode char data of type `ty` as UTF-16 code units.
pub(super) fn chars_of(
    ty: u32,
    data: &[u8],
    be: bool,
    path: &str,
    offset: &dyn Fn() -> String,
) -> Result<Vec<u16>, MatError> {
    match ty {
        MI_UINT16 | MI_UTF16 | MI_INT16 => Ok(data
            .chunks_exact(2)
            .map(|c| {
                if be {
                    u16::from_be_bytes([c[0], c[1]])
                } else {
                    u16::from_le_bytes([c[0], c[1]])
                }
            })
            .collect()),
        MI_UTF8 | MI_UINT8 | MI_INT8 => Ok(String::from_utf8_lossy(data).encode_utf16().collect()),
        MI_UTF32 | MI_UINT32 | MI_INT32 => Ok(data
            .chunks_exact(4)
            .map(|c| char::from_u32(read_u32(c, be)).unwrap_or('\u{fffd}'))
            .collect::<String>()
            .encode_utf16()
            .collect()),
        _ => numbers_of(ty, data, be, path, "char data", offset).map(|v| {
            v.into_iter()
                .map(|x| {
                    if (0.0..65536.0).contains(&x) {
                        x as u16
                    } else {
                        0xfffd
                    }
                })
                .collect()
        }),
    }
}

/// Decode char data as UTF-16 code units.
fn chars(cur: &Cur, e: &Elem, path: &str) -> Result<Vec<u16>, MatError> {
    chars_of(e.ty, e.data, cur.be, path, &|| cur.offset(e.at))
}
