//! The MAT level-5 writer: one zlib-compressed `miMATRIX` per variable (`save -v7`).

use super::{NumClass, Value};
use crate::error::{Error, Result};
use std::io::Write;
use std::path::Path;

/// Serialize variables as a MAT-file (little-endian, compressed elements).
///
/// # Errors
/// [`Error::Runtime`] if compression fails (not expected in memory) or a size exceeds
/// the format's 32-bit length fields.
pub fn to_bytes(vars: &[(String, Value)]) -> Result<Vec<u8>> {
    let mut out = Vec::with_capacity(4096);
    let mut text = b"MATLAB 5.0 MAT-file, Platform: flexhex, written by flexhex".to_vec();
    text.resize(116, b' ');
    out.extend_from_slice(&text);
    out.extend_from_slice(&[0u8; 8]); // no subsystem data
    out.extend_from_slice(&0x0100u16.to_le_bytes());
    out.extend_from_slice(b"IM");
    for (name, v) in vars {
        let mut raw = Vec::new();
        matrix(&mut raw, name, v)?;
        let mut z = flate2::write::ZlibEncoder::new(Vec::new(), flate2::Compression::default());
        z.write_all(&raw)
            .and_then(|_| z.flush())
            .map_err(|e| Error::runtime(format!("MAT variable {name}: compression: {e}")))?;
        let packed = z
            .finish()
            .map_err(|e| Error::runtime(format!("MAT variable {name}: compression: {e}")))?;
        tag(&mut out, 15, len32(packed.len(), name)?);
        out.extend_from_slice(&packed);
    }
    Ok(out)
}

/// Write variables to a MAT-file atomically (see [`crate::output::write_atomic`]).
///
/// # Errors
/// As [`to_bytes`] and [`crate::output::write_atomic`].
pub fn write_file(path: &Path, vars: &[(String, Value)]) -> Result<()> {
    crate::output::write_atomic(path, &to_bytes(vars)?)
}

fn len32(n: usize, name: &str) -> Result<u32> {
    u32::try_from(n).map_err(|_| {
        Error::runtime(format!(
            "MAT variable {name}: {n} bytes exceed the 4 GiB limit of a level-5 element"
        ))
    })
}

fn tag(out: &mut Vec<u8>, ty: u32, len: u32) {
    out.extend_from_slice(&ty.to_le_bytes());
    out.extend_from_slice(&len.to_le_bytes());
}

fn pad8(out: &mut Vec<u8>) {
    while !out.len().is_multiple_of(8) {
        out.push(0);
    }
}

/// A data element of `ty` with `data`, padded (always in the normal, 8-byte tag form).
fn element(out: &mut Vec<u8>, ty: u32, data: &[u8], name: &str) -> Result<()> {
    tag(out, ty, len32(data.len(), name)?);
    out.extend_from_slice(data);
    pad8(out);
    Ok(())
}

/// One `miMATRIX` element (tag and content) for `v` named `name` (empty inside cells and
/// structs).
fn matrix(out: &mut Vec<u8>, name: &str, v: &Value) -> Result<()> {
    let start = out.len();
    tag(out, 14, 0); // length patched below
    let (class, flags, dims): (u32, u32, &[usize]) = match v {
        Value::Num {
            class,
            logical,
            dims,
            im,
            ..
        } => {
            let c = match (logical, class) {
                (true, _) => 9,
                (false, NumClass::Double) => 6,
                // the writer stores every numeric array as double
                (false, _) => 6,
            };
            let mut f = 0;
            if *logical {
                f |= 0x200;
            }
            if im.is_some() && !logical {
                f |= 0x800;
            }
            (c, f, dims)
        }
        Value::Char { dims, .. } => (4, 0, dims),
        Value::Cell { dims, .. } => (1, 0, dims),
        Value::Struct { dims, .. } => (2, 0, dims),
        Value::Unsupported { class } => {
            return Err(Error::runtime(format!(
                "MAT variable {name}: cannot write a {class}"
            )));
        }
    };
    let mut fl = Vec::with_capacity(8);
    fl.extend_from_slice(&(class | flags).to_le_bytes());
    fl.extend_from_slice(&0u32.to_le_bytes());
    element(out, 6, &fl, name)?;
    let mut d = Vec::with_capacity(dims.len().max(2) * 4);
    let mut dd: Vec<usize> = dims.to_vec();
    while dd.len() < 2 {
        dd.push(1);
    }
    for &x in &dd {
        let x = i32::try_from(x)
            .map_err(|_| Error::runtime(format!("MAT variable {name}: dimension {x} too large")))?;
        d.extend_from_slice(&x.to_le_bytes());
    }
    element(out, 5, &d, name)?;
    element(out, 1, name.as_bytes(), name)?;
    match v {
        Value::Num {
            logical, re, im, ..
        } => {
            if *logical {
                let b: Vec<u8> = re.iter().map(|&x| u8::from(x != 0.0)).collect();
                element(out, 2, &b, name)?;
            } else {
                let mut b = Vec::with_capacity(re.len() * 8);
                for x in re {
                    b.extend_from_slice(&x.to_le_bytes());
                }
                element(out, 9, &b, name)?;
                if let Some(im) = im {
                    let mut b = Vec::with_capacity(im.len() * 8);
                    for x in im {
                        b.extend_from_slice(&x.to_le_bytes());
                    }
                    element(out, 9, &b, name)?;
                }
            }
        }
        Value::Char { units, .. } => {
            let b: Vec<u8> = units.iter().flat_map(|u| u.to_le_bytes()).collect();
            element(out, 4, &b, name)?;
        }
        Value::Cell { items, .. } => {
            for it in items {
                matrix(out, "", it)?;
            }
        }
        Value::Struct { fields, elems, .. } => {
            let flen = fields.iter().map(String::len).max().unwrap_or(0) + 1;
            element(out, 5, &(flen as u32).to_le_bytes(), name)?;
            let mut names = vec![0u8; flen * fields.len()];
            for (k, f) in fields.iter().enumerate() {
                names[k * flen..k * flen + f.len()].copy_from_slice(f.as_bytes());
            }
            element(out, 1, &names, name)?;
            for el in elems {
                for it in el {
                    matrix(out, "", it)?;
                }
            }
        }
        Value::Unsupported { .. } => {}
    }
    let len = len32(out.len() - start - 8, name)?;
    out[start + 4..start + 8].copy_from_slice(&len.to_le_bytes());
    Ok(())
}
