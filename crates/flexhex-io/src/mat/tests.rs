//! Reader/writer round trips, the scipy/Octave fixtures, and byte-mutation fuzzing.

use super::select::{by_layout, resolve};
use super::*;
use proptest::prelude::*;
use std::io::Read as _;

const SCIPY_V6: &[u8] = include_bytes!("../../../../tests/data/mat/scipy_vars_v6.mat");
const SCIPY_V7: &[u8] = include_bytes!("../../../../tests/data/mat/scipy_vars_v7.mat");
const SCIPY_COLS: &[u8] = include_bytes!("../../../../tests/data/mat/scipy_matrix_columns.mat");
const SCIPY_DSPACE: &[u8] = include_bytes!("../../../../tests/data/mat/scipy_dspace.mat");
const OCTAVE_V7: &[u8] = include_bytes!("../../../../tests/data/mat/octave_vars_v7.mat");
const OCTAVE_DSPACE: &[u8] = include_bytes!("../../../../tests/data/mat/octave_dspace.mat");

/// The same file with every compressed element inflated in place (a v6 file): mutations
/// then reach the element parser instead of stopping at the zlib checksum.
fn inflate_all(bytes: &[u8]) -> Vec<u8> {
    let mut out = bytes[..128].to_vec();
    let mut pos = 128;
    while pos + 8 <= bytes.len() {
        let ty = u32::from_le_bytes(bytes[pos..pos + 4].try_into().unwrap());
        let len = u32::from_le_bytes(bytes[pos + 4..pos + 8].try_into().unwrap()) as usize;
        let data = &bytes[pos + 8..pos + 8 + len];
        if ty == 15 {
            let mut raw = Vec::new();
            flate2::read::ZlibDecoder::new(data)
                .read_to_end(&mut raw)
                .unwrap();
            out.extend_from_slice(&raw);
            pos += 8 + len;
        } else {
            out.extend_from_slice(&bytes[pos..pos + 8 + len.div_ceil(8) * 8]);
            pos += 8 + len.div_ceil(8) * 8;
        }
    }
    out
}

fn var<'a>(vars: &'a [(String, Value)], name: &str) -> &'a Value {
    &vars.iter().find(|(n, _)| n == name).unwrap().1
}

#[test]
fn scipy_and_octave_named_vectors_read_identically() {
    let a = read_bytes(SCIPY_V6).unwrap();
    let b = read_bytes(SCIPY_V7).unwrap();
    let c = read_bytes(OCTAVE_V7).unwrap();
    for name in ["time", "fb1", "acc6", "fm3"] {
        let va = var(&a, name).as_vector().unwrap();
        assert_eq!(va.len(), 256);
        assert_eq!(va, var(&b, name).as_vector().unwrap(), "{name}");
        assert_eq!(va, var(&c, name).as_vector().unwrap(), "{name}");
    }
    // column vs row storage
    assert_eq!(var(&a, "fb1").dims(), [256, 1]);
    assert_eq!(var(&b, "fb1").dims(), [1, 256]);
    assert_eq!(var(&c, "rate_hz").as_vector(), Some(&[5000.0][..]));
}

#[test]
fn columns_cell_array_and_dspace_struct_paths() {
    let v = read_bytes(SCIPY_COLS).unwrap();
    let cols = by_layout(&v).unwrap();
    assert_eq!(cols.names.len(), 19);
    assert_eq!(cols.names[0], "time");
    assert_eq!(cols.names[18], "fm6");
    assert_eq!(cols.rate_hz, Some(5000.0));
    let named = read_bytes(SCIPY_V6).unwrap();
    assert_eq!(cols.data[7], var(&named, "acc1").as_vector().unwrap());

    for file in [SCIPY_DSPACE, OCTAVE_DSPACE] {
        let v = read_bytes(file).unwrap();
        let name = resolve(&v, "exp.Y(3).Name").unwrap().as_str().unwrap();
        assert!(name.starts_with("Model Root/sensors/"), "{name}");
        let t = resolve(&v, "exp.X.Data").unwrap().as_vector().unwrap();
        assert_eq!(t, var(&named, "time").as_vector().unwrap());
        let by_name = resolve(&v, "exp.Y(Name=\"Model Root/sensors/acc2\").Data").unwrap();
        assert_eq!(by_name.as_vector(), var(&named, "acc2").as_vector());
        // errors name the part of the path that is wrong
        let e = resolve(&v, "exp.Y.Data").unwrap_err();
        assert!(e.contains("struct array: index it first"), "{e}");
        let e = resolve(&v, "exp.Y(99).Data").unwrap_err();
        assert!(e.contains("out of range"), "{e}");
        let e = resolve(&v, "exp.Z").unwrap_err();
        assert!(e.contains("no field `Z`") && e.contains("fields: "), "{e}");
    }
}

#[test]
fn writer_round_trips_every_class() {
    let doc = serde_json::json!({
        "m": [[1.5, -2.0, 3.0], [4.0, 5.0, 6.25]],
        "cube": [[[1, 2], [3, 4]], [[5, 6], [7, 8]]],
        "name": "uw hexapod é",
        "flag": true,
        "missing": null,
        "empty": [],
        "names": ["a", "bc"],
        "ragged": [[1], [2, 3]],
        "nested": {"inner": {"x": 1, "v": [1, 2]}},
        "decouplers": [{"name": "a", "t": [[1, 0], [0, 1]]}, {"name": "b", "t": [[2, 0], [0, 2]]}],
    });
    let vars = from_json(&doc);
    let back = read_bytes(&to_bytes(&vars).unwrap()).unwrap();
    assert_eq!(back.len(), vars.len());
    for ((n1, v1), (n2, v2)) in vars.iter().zip(&back) {
        assert_eq!(n1, n2);
        match (v1, v2) {
            // NaN != NaN: compare the bits
            (Value::Num { re: a, .. }, Value::Num { re: b, .. }) if n1 == "missing" => {
                assert!(a[0].is_nan() && b[0].is_nan());
            }
            _ => assert_eq!(v1, v2, "{n1}"),
        }
    }
    assert_eq!(var(&back, "name").as_str().unwrap(), "uw hexapod é");
    assert_eq!(resolve(&back, "decouplers(2).t").unwrap().dims(), [2, 2]);
    assert_eq!(
        resolve(&back, "nested.inner.v").unwrap().as_vector(),
        Some(&[1.0, 2.0][..])
    );
}

#[test]
fn malformed_headers_and_elements_name_the_problem() {
    let e = read_bytes(b"time,fb1\n1,2\n").unwrap_err();
    assert!(e.msg.contains("not a MAT-file"), "{e}");
    let mut v73 = SCIPY_V6[..128].to_vec();
    v73[124] = 0;
    v73[125] = 2;
    assert!(read_bytes(&v73).unwrap_err().msg.contains("v7.3"));
    // a truncated variable names its offset
    let e = read_bytes(&SCIPY_V6[..SCIPY_V6.len() - 100]).unwrap_err();
    assert!(
        e.msg.contains("file offset") && e.msg.contains("claims"),
        "{e}"
    );
    // a corrupt zlib stream names the compressed element
    let mut z = SCIPY_V7.to_vec();
    z[200] ^= 0xff;
    let e = read_bytes(&z).unwrap_err();
    assert!(
        e.msg.contains("compressed element at file offset 128"),
        "{e}"
    );
    // a length field far beyond the file is refused before allocating
    let mut big = SCIPY_V6.to_vec();
    big[132..136].copy_from_slice(&u32::MAX.to_le_bytes());
    assert!(
        read_bytes(&big)
            .unwrap_err()
            .msg
            .contains("claims 4294967295 bytes")
    );
}

fn check_no_panic(bytes: &[u8]) {
    if let Ok(vars) = read_bytes(bytes) {
        let _ = by_layout(&vars);
        for p in [
            "exp.Y(3).Data",
            "exp.X.Data",
            "exp.Y(Name=\"x\").Data",
            "data",
            "columns",
        ] {
            let _ = resolve(&vars, p);
        }
        for (_, v) in &vars {
            let _ = (v.as_strings(), v.as_vector(), v.describe());
        }
    }
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 384, ..ProptestConfig::default() })]

    /// Byte mutations of the fixtures (compressed, and inflated so that the element parser
    /// is reached): the reader returns Ok or an error, never panics or over-allocates.
    #[test]
    fn mutated_fixtures_never_panic(
        which in 0usize..8,
        edits in proptest::collection::vec((any::<prop::sample::Index>(), any::<u8>()), 1..6),
        cut in proptest::option::of(any::<prop::sample::Index>()),
    ) {
        let base: Vec<u8> = match which {
            0 => SCIPY_V6.to_vec(),
            1 => SCIPY_V7.to_vec(),
            2 => SCIPY_COLS.to_vec(),
            3 => SCIPY_DSPACE.to_vec(),
            4 => OCTAVE_V7.to_vec(),
            5 => inflate_all(OCTAVE_DSPACE),
            6 => inflate_all(SCIPY_DSPACE),
            _ => inflate_all(SCIPY_COLS),
        };
        let mut b = base;
        for (i, x) in &edits {
            let k = i.index(b.len());
            b[k] = *x;
        }
        if let Some(c) = cut {
            b.truncate(c.index(b.len() + 1));
        }
        check_no_panic(&b);
    }

    /// Mutations of the element structure itself: tag words set to extreme values.
    #[test]
    fn mutated_tags_never_panic(
        which in 0usize..3,
        at in any::<prop::sample::Index>(),
        word in prop_oneof![Just(0u32), Just(u32::MAX), Just(0x7fff_ffff), Just(14), Just(15), Just(0x0004_0005), any::<u32>()],
    ) {
        let mut b = match which {
            0 => SCIPY_V6.to_vec(),
            1 => inflate_all(SCIPY_DSPACE),
            _ => inflate_all(OCTAVE_DSPACE),
        };
        let k = 128 + (at.index(b.len() - 132) & !3);
        b[k..k + 4].copy_from_slice(&word.to_le_bytes());
        check_no_panic(&b);
    }
}

#[test]
fn small_form_matrix_at_the_end_of_the_file_is_an_error() {
    let mut b = SCIPY_V6[..128].to_vec();
    b.extend_from_slice(&0x0001_000Eu32.to_le_bytes());
    b.extend_from_slice(&[1, 0, 0, 0]);
    let e = read_bytes(&b).unwrap_err();
    assert!(e.msg.contains("small"), "{e}");
}
