//! MAT-files (MATLAB level 5, the `-v6`/`-v7` format; `-v7` is MATLAB's default and
//! compresses each variable with zlib): a small reader and writer of our own.
//!
//! **Reading** ([`read_file`]): the 128-byte header (either byte order), data element tags
//! including the small-element form (Mathworks, *MAT-File Format*, R2024a, ch. 1
//! "Data Element Format"), `miCOMPRESSED` elements (zlib, via `flate2`), and `miMATRIX`
//! arrays of class double, single, int8..int64, uint8..uint64 (values converted to `f64`;
//! 64-bit integers beyond 2^53 lose precision), logical, char, cell, struct and struct arrays
//! (and objects, read as their struct). Sparse arrays, function handles and MATLAB's opaque
//! classes (`string`, `table`) are kept as [`Value::Unsupported`]: the rest of the file still
//! reads, and using such a variable is an error naming it. MAT v4 and v7.3 (HDF5) files are
//! refused with a message saying how to save a v7 file.
//!
//! No length field is trusted: every element must fit in the bytes that hold it (the file,
//! or the decompressed stream, whose size is itself bounded by the deflate limit of 1032:1
//! over the compressed bytes), dimension products are checked for overflow and against the
//! data actually present before anything is allocated, and nesting is limited to
//! [`MAX_DEPTH`] levels. No input panics; every error names the byte offset and the variable
//! path (`exp.Y(3).Data`) where the file went wrong.
//!
//! **Streaming** ([`select::open`], used for datasets): an index pass with the same checks
//! and messages walks the structure and only locates numeric arrays of more than 64 values
//! (an uncompressed file is read with seeks past the data; a compressed element is inflated
//! once, walked as it inflates, its large numeric data copied to an anonymous temporary,
//! then drained), and one cursor per channel then reads the data in blocks by position:
//! memory independent of the array lengths, values bit-identical to [`read_file`]'s.
//!
//! **Writing** ([`write_file`], [`from_json`]): one compressed `miMATRIX` per variable, as
//! MATLAB's `save -v7` does. [`from_json`] converts a JSON result document: numbers ->
//! 1x1 double, `null` -> NaN (serde_json writes non-finite numbers as `null`), booleans ->
//! logical, strings -> char row, rectangular nested arrays of numbers -> a double array of
//! that shape (a JSON array of rows is an r x c matrix, `[o][i][k]` an o x i x k array),
//! arrays of strings -> 1 x n cell, arrays of objects with the same keys -> 1 x n struct
//! array, other arrays -> 1 x n cell, objects -> struct. Names that are not MATLAB
//! identifiers are made into ones (`[^A-Za-z0-9_]` -> `_`, an `x` prefix if the first
//! character is not a letter, at most 63 characters).
//!
//! # Dependency decision (2026-12, this machine)
//!
//! | crate | what it lacks here |
//! | --- | --- |
//! | matfile 0.5 | reads numeric arrays only: no char, cell or struct (the `columns` names and the dSPACE struct) and no writer |
//! | mat5 0.1 | no struct, no char |
//! | matrw 0.1.4 | writes files scipy reads, but its reader rejects scipy's headers (expects a comma after "MAT-file") and panics (`unwrap`) on a struct nested in a struct: the dSPACE shape |
//! | matio-rs 1.6 | bindings to the C library libmatio: a system library to build and ship |
//!
//! So this is our own: about 900 lines, a single dependency (`flate2`, already in the lock
//! file through `png`), checked against files written by scipy 1.x `savemat` and GNU Octave
//! `save -v7` (`tests/data/mat/`), and fuzzed by byte mutation (a property test).

mod json;
mod read;
pub mod select;
mod stream;
mod write;

pub use json::from_json;
#[allow(unused_imports)] // read_bytes and to_bytes serve the tests
pub use read::{read_bytes, read_file};
#[allow(unused_imports)]
pub use write::{to_bytes, write_file};

/// Deepest nesting of cells and structs the reader follows.
pub const MAX_DEPTH: usize = 32;

/// The numeric class of a MATLAB array (its `mxCLASS`).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum NumClass {
    /// `double`
    Double,
    /// `single`
    Single,
    /// `int8`
    Int8,
    /// `uint8`
    Uint8,
    /// `int16`
    Int16,
    /// `uint16`
    Uint16,
    /// `int32`
    Int32,
    /// `uint32`
    Uint32,
    /// `int64`
    Int64,
    /// `uint64`
    Uint64,
}

impl NumClass {
    /// The class of a numeric `mxCLASS` code (6 double .. 15 uint64; the caller has checked
    /// that the code is numeric, so any other code reads as `uint64`).
    pub(crate) fn from_mx(code: u32) -> NumClass {
        match code {
            6 => NumClass::Double,
            7 => NumClass::Single,
            8 => NumClass::Int8,
            9 => NumClass::Uint8,
            10 => NumClass::Int16,
            11 => NumClass::Uint16,
            12 => NumClass::Int32,
            13 => NumClass::Uint32,
            14 => NumClass::Int64,
            _ => NumClass::Uint64,
        }
    }
}

/// A MATLAB value. Arrays are column-major (MATLAB order): element `(i, j)` of an `m x n`
/// array is at `i + j m`.
#[derive(Debug, Clone, PartialEq)]
pub enum Value {
    /// A numeric or logical array, values as `f64`.
    Num {
        /// Storage class in the file.
        class: NumClass,
        /// Whether the array is `logical`.
        logical: bool,
        /// Dimensions (at least two).
        dims: Vec<usize>,
        /// Real parts, `prod(dims)` values.
        re: Vec<f64>,
        /// Imaginary parts of a complex array.
        im: Option<Vec<f64>>,
    },
    /// A char array: UTF-16 code units, `prod(dims)` of them.
    Char {
        /// Dimensions.
        dims: Vec<usize>,
        /// Code units, column-major.
        units: Vec<u16>,
    },
    /// A cell array.
    Cell {
        /// Dimensions.
        dims: Vec<usize>,
        /// `prod(dims)` values, column-major.
        items: Vec<Value>,
    },
    /// A struct (array): every element has every field.
    Struct {
        /// Dimensions.
        dims: Vec<usize>,
        /// Field names.
        fields: Vec<String>,
        /// `prod(dims)` elements, column-major, each `fields.len()` values.
        elems: Vec<Vec<Value>>,
    },
    /// A class this reader does not decode (sparse, function handle, opaque).
    Unsupported {
        /// What it is.
        class: String,
    },
}

/// Product of dimensions, `None` on overflow.
pub fn numel(dims: &[usize]) -> Option<usize> {
    dims.iter().try_fold(1usize, |a, &d| a.checked_mul(d))
}

impl Value {
    /// A real double array of the given dimensions (column-major data).
    pub fn double(dims: Vec<usize>, re: Vec<f64>) -> Value {
        Value::Num {
            class: NumClass::Double,
            logical: false,
            dims,
            re,
            im: None,
        }
    }

    /// A 1 x n char row.
    pub fn string(s: &str) -> Value {
        let units: Vec<u16> = s.encode_utf16().collect();
        Value::Char {
            dims: vec![1, units.len()],
            units,
        }
    }

    /// The dimensions.
    pub fn dims(&self) -> &[usize] {
        match self {
            Value::Num { dims, .. }
            | Value::Char { dims, .. }
            | Value::Cell { dims, .. }
            | Value::Struct { dims, .. } => dims,
            Value::Unsupported { .. } => &[],
        }
    }

    /// A short description for messages: `double 1x5000`, `struct 1x3`.
    pub fn describe(&self) -> String {
        let d: Vec<String> = self.dims().iter().map(usize::to_string).collect();
        let kind = match self {
            Value::Num { logical: true, .. } => "logical".to_string(),
            Value::Num { class, im, .. } => format!(
                "{}{}",
                if im.is_some() { "complex " } else { "" },
                format!("{class:?}").to_lowercase()
            ),
            Value::Char { .. } => "char".into(),
            Value::Cell { .. } => "cell".into(),
            Value::Struct { .. } => "struct".into(),
            Value::Unsupported { class } => return format!("{class} (not supported)"),
        };
        format!("{kind} {}", d.join("x"))
    }

    /// The values of a real numeric vector (`1 x n`, `n x 1`, or a scalar), else `None`.
    pub fn as_vector(&self) -> Option<&[f64]> {
        match self {
            Value::Num {
                dims, re, im: None, ..
            } if dims.iter().filter(|&&d| d != 1).count() <= 1 => Some(re),
            _ => None,
        }
    }

    /// The rows of a char array as strings (trailing blanks removed), or the strings of a
    /// cell array of char rows; `None` for anything else.
    pub fn as_strings(&self) -> Option<Vec<String>> {
        match self {
            Value::Char { dims, units } => {
                let m = *dims.first()?;
                if m == 0 {
                    return Some(vec![]);
                }
                let n = units.len() / m;
                Some(
                    (0..m)
                        .map(|i| {
                            let row: Vec<u16> = (0..n)
                                .filter_map(|j| units.get(i + j * m).copied())
                                .collect();
                            String::from_utf16_lossy(&row).trim_end().to_string()
                        })
                        .collect(),
                )
            }
            Value::Cell { items, .. } => items
                .iter()
                .map(|v| match v.as_strings()?.as_slice() {
                    [s] => Some(s.clone()),
                    [] => Some(String::new()),
                    _ => None,
                })
                .collect(),
            _ => None,
        }
    }

    /// The single string of a char row (`None` for anything else).
    pub fn as_str(&self) -> Option<String> {
        match self {
            Value::Char { .. } => match self.as_strings()?.as_slice() {
                [s] => Some(s.clone()),
                [] => Some(String::new()),
                _ => None,
            },
            _ => None,
        }
    }
}

/// What went wrong reading a MAT-file, and where.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("{msg}")]
pub struct MatError {
    /// The message, naming the byte offset and variable path.
    pub msg: String,
}

impl MatError {
    pub(crate) fn new(msg: impl Into<String>) -> Self {
        MatError { msg: msg.into() }
    }
}

/// Whether `path` is a MAT-file: extension `.mat`, or a file starting with `MATLAB`.
pub fn is_mat(path: &std::path::Path) -> bool {
    if path
        .extension()
        .and_then(|e| e.to_str())
        .is_some_and(|e| e.eq_ignore_ascii_case("mat"))
    {
        return true;
    }
    let mut head = [0u8; 6];
    std::fs::File::open(path)
        .and_then(|mut f| std::io::Read::read_exact(&mut f, &mut head))
        .is_ok()
        && &head == b"MATLAB"
}

#[cfg(test)]
mod tests;
