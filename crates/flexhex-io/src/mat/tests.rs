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

// ---- the streaming reader (stream.rs, select::open) against the whole-file reader ----

/// All rows of `select::open` (with or without the temporary), as columns.
fn streamed(path: &std::path::Path, map: Option<&std::path::Path>, spill: bool) -> select::Columns {
    let mut rows = select::open_with(path, map, spill).unwrap();
    let mut data = vec![Vec::new(); rows.names.len()];
    let mut block = Vec::new();
    let mut blocks = 0;
    while rows.next_block(&mut block).unwrap() > 0 {
        for (d, b) in data.iter_mut().zip(&block) {
            d.extend_from_slice(b);
        }
        blocks += 1;
    }
    assert!(blocks >= usize::from(rows.rows > 0));
    select::Columns {
        names: rows.names.clone(),
        data,
        rate_hz: rows.rate_hz,
    }
}

/// Streamed and whole-file channels agree bit for bit.
fn assert_same(path: &std::path::Path, map: Option<&std::path::Path>) -> select::Columns {
    let whole = select::columns(path, map).unwrap();
    for spill in [true, false] {
        assert_same_as(path, &whole, &streamed(path, map, spill));
    }
    whole
}

fn assert_same_as(path: &std::path::Path, whole: &select::Columns, s: &select::Columns) {
    assert_eq!(s.names, whole.names);
    assert_eq!(s.rate_hz.map(f64::to_bits), whole.rate_hz.map(f64::to_bits));
    for ((n, a), b) in s.names.iter().zip(&s.data).zip(&whole.data) {
        let (a, b): (Vec<u64>, Vec<u64>) = (
            a.iter().map(|v| v.to_bits()).collect(),
            b.iter().map(|v| v.to_bits()).collect(),
        );
        assert_eq!(a, b, "{}: channel {n}", path.display());
    }
}

fn fixture(name: &str) -> std::path::PathBuf {
    std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../../tests/data/mat")
        .join(name)
}

#[test]
fn streamed_channels_equal_the_whole_file_on_the_scipy_and_octave_fixtures() {
    for f in [
        "scipy_vars_v6.mat",
        "scipy_vars_v7.mat",
        "scipy_matrix_columns.mat",
        "octave_vars_v7.mat",
    ] {
        let c = assert_same(&fixture(f), None);
        assert_eq!(c.data.len(), 19, "{f}");
        assert_eq!(c.data[0].len(), 256, "{f}");
    }
    for (f, m) in [
        ("scipy_dspace.mat", "dspace_map.toml"),
        ("octave_dspace.mat", "octave_dspace_map.toml"),
    ] {
        let c = assert_same(&fixture(f), Some(&fixture(m)));
        assert_eq!(c.data.len(), 19, "{f}");
    }
}

/// A small level-5 encoder for the tests: either byte order, compressed or not, every
/// variable a struct, cell, char or numeric array.
mod enc {
    pub fn w32(out: &mut Vec<u8>, x: u32, be: bool) {
        out.extend_from_slice(&if be { x.to_be_bytes() } else { x.to_le_bytes() });
    }
    pub fn el(ty: u32, data: &[u8], be: bool) -> Vec<u8> {
        let mut o = Vec::new();
        w32(&mut o, ty, be);
        w32(&mut o, data.len() as u32, be);
        o.extend_from_slice(data);
        while o.len() % 8 != 0 {
            o.push(0);
        }
        o
    }
    pub fn mat(name: &str, class: u32, dims: &[usize], body: &[u8], be: bool) -> Vec<u8> {
        let mut f = Vec::new();
        w32(&mut f, class, be);
        w32(&mut f, 0, be);
        let mut d = Vec::new();
        for &x in dims {
            w32(&mut d, x as u32, be);
        }
        let mut c = el(6, &f, be);
        c.extend(el(5, &d, be));
        c.extend(el(1, name.as_bytes(), be));
        c.extend_from_slice(body);
        el(14, &c, be)
    }
    /// Values stored as `ty` (9 double, 7 single, 3 int16).
    pub fn num(name: &str, dims: &[usize], v: &[f64], ty: u32, be: bool) -> Vec<u8> {
        let mut b = Vec::new();
        for &x in v {
            match ty {
                7 => b.extend(if be {
                    (x as f32).to_be_bytes()
                } else {
                    (x as f32).to_le_bytes()
                }),
                3 => b.extend(if be {
                    (x as i16).to_be_bytes()
                } else {
                    (x as i16).to_le_bytes()
                }),
                _ => b.extend(if be { x.to_be_bytes() } else { x.to_le_bytes() }),
            }
        }
        let class = match ty {
            7 => 7,
            3 => 10,
            _ => 6,
        };
        mat(name, class, dims, &el(ty, &b, be), be)
    }
    pub fn chars(name: &str, s: &str, be: bool) -> Vec<u8> {
        let u: Vec<u16> = s.encode_utf16().collect();
        let mut b = Vec::new();
        for x in &u {
            b.extend(if be { x.to_be_bytes() } else { x.to_le_bytes() });
        }
        mat(name, 4, &[1, u.len()], &el(4, &b, be), be)
    }
    pub fn cell(name: &str, items: &[Vec<u8>], be: bool) -> Vec<u8> {
        mat(name, 1, &[1, items.len()], &items.concat(), be)
    }
    pub fn strukt(name: &str, n: usize, fields: &[&str], elems: &[Vec<u8>], be: bool) -> Vec<u8> {
        let mut len = Vec::new();
        w32(&mut len, 32, be);
        let mut names = Vec::new();
        for f in fields {
            let mut b = f.as_bytes().to_vec();
            b.resize(32, 0);
            names.extend(b);
        }
        let mut body = el(5, &len, be);
        body.extend(el(1, &names, be));
        body.extend(elems.concat());
        mat(name, 2, &[1, n], &body, be)
    }
    pub fn file(vars: &[Vec<u8>], be: bool, compress: bool) -> Vec<u8> {
        use std::io::Write as _;
        let mut o = b"MATLAB 5.0 MAT-file, test encoder".to_vec();
        o.resize(124, b' ');
        o[116..124].fill(0);
        o.extend_from_slice(&if be {
            0x0100u16.to_be_bytes()
        } else {
            0x0100u16.to_le_bytes()
        });
        o.extend_from_slice(if be { b"MI" } else { b"IM" });
        for v in vars {
            if compress {
                let mut z =
                    flate2::write::ZlibEncoder::new(Vec::new(), flate2::Compression::fast());
                z.write_all(v).unwrap();
                let p = z.finish().unwrap();
                w32(&mut o, 15, be);
                w32(&mut o, p.len() as u32, be);
                o.extend(p);
            } else {
                o.extend_from_slice(v);
            }
        }
        o
    }
}

/// A test signal: channel `c`, row `k` (distinct, non-constant, exactly representable in
/// int16 and single when `int` is set).
fn sig(c: usize, k: usize, int: bool) -> f64 {
    let x = ((k * 7919 + c * 104729) % 2003) as f64 - 1001.0;
    if int {
        x
    } else {
        x * 1.000_000_123 + c as f64 / 3.0
    }
}

const NAMES: [&str; 19] = [
    "time", "fb1", "fb2", "fb3", "fb4", "fb5", "fb6", "acc1", "acc2", "acc3", "acc4", "acc5",
    "acc6", "fm1", "fm2", "fm3", "fm4", "fm5", "fm6",
];

/// Generated files of the three layouts in both byte orders, compressed or not, with
/// double, single and int16 storage and more rows than a block: streamed == whole file ==
/// the values written.
#[test]
fn streamed_channels_equal_the_whole_file_on_generated_files_of_every_layout() {
    let dir = tempfile::tempdir().unwrap();
    let n = select::BLOCK_ROWS * 2 + 77;
    let col = |c: usize, int: bool| -> Vec<f64> {
        (0..n)
            .map(|k| {
                if c == 0 {
                    k as f64 / 5000.0
                } else {
                    sig(c, k, int)
                }
            })
            .collect()
    };
    let mut case = 0;
    for be in [false, true] {
        for compress in [false, true] {
            for ty in [9u32, 7, 3] {
                let int = ty != 9;
                let stored = |c: usize| -> Vec<f64> {
                    let v = col(c, int);
                    if ty == 7 {
                        v.iter().map(|&x| x as f32 as f64).collect()
                    } else {
                        v
                    }
                };
                // time always double (int16 cannot hold it)
                let t_ty = 9;
                // layout 1: named variables (column and row vectors alternating)
                let mut vars: Vec<Vec<u8>> = (0..19)
                    .map(|c| {
                        let dims = if c % 2 == 0 { [n, 1] } else { [1, n] };
                        enc::num(
                            NAMES[c],
                            &dims,
                            &col(c, int),
                            if c == 0 { t_ty } else { ty },
                            be,
                        )
                    })
                    .collect();
                vars.push(enc::num("rate_hz", &[1, 1], &[5000.0], 9, be));
                let p = dir.path().join(format!("named{case}.mat"));
                std::fs::write(&p, enc::file(&vars, be, compress)).unwrap();
                let got = assert_same(&p, None);
                assert_eq!(got.rate_hz, Some(5000.0));
                for c in 1..19 {
                    assert_eq!(got.data[c], stored(c), "named, channel {c}");
                }
                // layout 2: `columns` + an N x k (then k x N) matrix, single storage aside
                for transpose in [false, true] {
                    let cols: Vec<Vec<f64>> = (0..19).map(|c| col(c, true)).collect();
                    let mut m = Vec::with_capacity(n * 19);
                    if transpose {
                        for k in 0..n {
                            for c in &cols {
                                m.push(c[k]);
                            }
                        }
                    } else {
                        for c in &cols {
                            m.extend(c);
                        }
                    }
                    let dims = if transpose { [19, n] } else { [n, 19] };
                    let names: Vec<Vec<u8>> = NAMES.iter().map(|s| enc::chars("", s, be)).collect();
                    let vars = vec![
                        enc::cell("columns", &names, be),
                        enc::num("data", &dims, &m, 9, be),
                    ];
                    let p = dir.path().join(format!("matrix{case}_{transpose}.mat"));
                    std::fs::write(&p, enc::file(&vars, be, compress)).unwrap();
                    let got = assert_same(&p, None);
                    assert_eq!(got.data, cols, "matrix {transpose}");
                }
                // layout 3: a dSPACE-like struct (exp.X.Data, exp.Y(k).Name/.Data), the
                // channels split across the elements of a struct array
                let ys: Vec<Vec<u8>> = (1..19)
                    .flat_map(|c| {
                        [
                            enc::chars("", &format!("Model Root/{}", NAMES[c]), be),
                            enc::num("", &[1, n], &col(c, int), ty, be),
                        ]
                    })
                    .collect();
                let x = enc::strukt(
                    "",
                    1,
                    &["Data"],
                    &[enc::num("", &[1, n], &col(0, int), 9, be)],
                    be,
                );
                let y = enc::strukt("", 18, &["Name", "Data"], &ys, be);
                let exp = enc::strukt("exp", 1, &["X", "Y"], &[x, y], be);
                let p = dir.path().join(format!("dspace{case}.mat"));
                std::fs::write(&p, enc::file(&[exp], be, compress)).unwrap();
                let mut map = String::from("time = \"exp.X.Data\"\nrate_hz = 5000\n");
                for (c, name) in NAMES.iter().enumerate().skip(1) {
                    if c % 3 == 0 {
                        map.push_str(&format!(
                            "{name} = \"exp.Y(Name=\\\"Model Root/{name}\\\").Data\"\n"
                        ));
                    } else {
                        map.push_str(&format!("{name} = \"exp.Y({c}).Data\"\n"));
                    }
                }
                let mp = dir.path().join(format!("map{case}.toml"));
                std::fs::write(&mp, map).unwrap();
                let got = assert_same(&p, Some(&mp));
                for (name, d) in got.names.iter().zip(&got.data) {
                    let c = NAMES.iter().position(|s| s == name).unwrap();
                    if c > 0 {
                        assert_eq!(d, &stored(c), "dspace, channel {name}");
                    }
                }
                case += 1;
            }
        }
    }
}

/// The index pass accepts and refuses exactly what the whole-file reader does, with the
/// same message, and (reading everything) the same values.
fn assert_same_verdict(dir: &std::path::Path, bytes: &[u8]) {
    let p = dir.join("m.mat");
    std::fs::write(&p, bytes).unwrap();
    let whole = read_bytes(bytes);
    let full = stream::index(&p, false, true).map(|i| i.vars);
    let deferred = stream::index(&p, true, true).map(|i| i.vars.len());
    match (&whole, &full) {
        (Ok(a), Ok(b)) => {
            // NaN-safe comparison: the debug form prints the same NaN
            assert_eq!(format!("{a:?}"), format!("{b:?}"));
            assert_eq!(deferred, Ok(a.len()));
        }
        (Err(a), Err(b)) => {
            assert_eq!(a, b);
            assert_eq!(deferred.unwrap_err(), *a);
        }
        _ => panic!(
            "whole {:?} vs streamed {:?}",
            whole.map(|v| v.len()),
            full.map(|v| v.len())
        ),
    }
}

#[test]
fn index_pass_refuses_the_malformed_examples_with_the_whole_file_message() {
    let dir = tempfile::tempdir().unwrap();
    for b in [
        SCIPY_V6.to_vec(),
        SCIPY_V7.to_vec(),
        OCTAVE_DSPACE.to_vec(),
        b"time,fb1\n1,2\n".to_vec(),
        SCIPY_V6[..SCIPY_V6.len() - 100].to_vec(),
    ] {
        assert_same_verdict(dir.path(), &b);
    }
    let mut z = SCIPY_V7.to_vec();
    z[200] ^= 0xff;
    assert_same_verdict(dir.path(), &z);
    let mut big = SCIPY_V6.to_vec();
    big[132..136].copy_from_slice(&u32::MAX.to_le_bytes());
    assert_same_verdict(dir.path(), &big);
    let mut small = SCIPY_V6[..128].to_vec();
    small.extend_from_slice(&0x0001_000Eu32.to_le_bytes());
    small.extend_from_slice(&[1, 0, 0, 0]);
    assert_same_verdict(dir.path(), &small);
}

proptest! {
    // 256 cases, or PROPTEST_CASES
    #![proptest_config(ProptestConfig {
        cases: std::env::var("PROPTEST_CASES").ok().and_then(|s| s.parse().ok()).unwrap_or(256),
        ..ProptestConfig::default()
    })]

    /// Byte mutations (as `mutated_fixtures_never_panic`): the index pass gives the
    /// whole-file reader's verdict, message for message.
    #[test]
    fn mutated_fixtures_get_the_same_verdict_streamed(
        which in 0usize..6,
        edits in proptest::collection::vec((any::<prop::sample::Index>(), any::<u8>()), 1..4),
        cut in proptest::option::of(any::<prop::sample::Index>()),
    ) {
        let mut b: Vec<u8> = match which {
            0 => SCIPY_V6.to_vec(),
            1 => SCIPY_V7.to_vec(),
            2 => SCIPY_COLS.to_vec(),
            3 => OCTAVE_V7.to_vec(),
            4 => inflate_all(OCTAVE_DSPACE),
            _ => inflate_all(SCIPY_DSPACE),
        };
        for (i, x) in &edits {
            let k = i.index(b.len());
            b[k] = *x;
        }
        if let Some(c) = cut {
            b.truncate(c.index(b.len() + 1));
        }
        let dir = tempfile::tempdir().unwrap();
        assert_same_verdict(dir.path(), &b);
    }
}

/// `v6` (an uncompressed file) with its top-level elements (spans of the unmutated file
/// `shape`) compressed one by one: valid zlib around whatever the bytes now say.
fn deflate_spans(shape: &[u8], v6: &[u8]) -> Vec<u8> {
    use std::io::Write as _;
    let mut out = v6[..128].to_vec();
    let mut pos = 128;
    while pos + 8 <= shape.len() {
        let len = u32::from_le_bytes(shape[pos + 4..pos + 8].try_into().unwrap()) as usize;
        let end = (pos + 8 + len.div_ceil(8) * 8).min(v6.len());
        let mut z = flate2::write::ZlibEncoder::new(Vec::new(), flate2::Compression::fast());
        z.write_all(&v6[pos..end]).unwrap();
        let p = z.finish().unwrap();
        out.extend_from_slice(&15u32.to_le_bytes());
        out.extend_from_slice(&(p.len() as u32).to_le_bytes());
        out.extend(p);
        pos = end;
    }
    out
}

proptest! {
    #![proptest_config(ProptestConfig {
        cases: std::env::var("PROPTEST_CASES").ok().and_then(|s| s.parse().ok()).unwrap_or(256),
        ..ProptestConfig::default()
    })]

    /// Tag words of the inflated fixtures set to extreme values, then each variable
    /// recompressed (and, half the time, left uncompressed): the index pass gives the
    /// whole-file reader's verdict and message.
    #[test]
    fn mutated_tags_inside_compressed_elements_get_the_same_verdict_streamed(
        which in 0usize..3,
        at in any::<prop::sample::Index>(),
        word in prop_oneof![Just(0u32), Just(u32::MAX), Just(0x7fff_ffff), Just(14), Just(15), Just(0x0004_0005), Just(0x0001_000e), any::<u32>()],
        compress in any::<bool>(),
    ) {
        let shape = match which {
            0 => inflate_all(SCIPY_COLS),
            1 => inflate_all(SCIPY_DSPACE),
            _ => inflate_all(OCTAVE_DSPACE),
        };
        let mut b = shape.clone();
        let k = 128 + (at.index(b.len() - 132) & !3);
        b[k..k + 4].copy_from_slice(&word.to_le_bytes());
        let b = if compress { deflate_spans(&shape, &b) } else { b };
        let dir = tempfile::tempdir().unwrap();
        assert_same_verdict(dir.path(), &b);
    }
}

/// A wide `columns` + `data` file (300 channels: blocks of 3495 rows, not 8192), both
/// orientations, compressed or not: streamed == whole file == the values written.
#[test]
fn streamed_wide_matrix_in_smaller_blocks_equals_the_whole_file() {
    let dir = tempfile::tempdir().unwrap();
    let (n, k) = (9000usize, 300usize);
    let names: Vec<String> = NAMES
        .iter()
        .map(|s| s.to_string())
        .chain((NAMES.len()..k).map(|c| format!("extra{c}")))
        .collect();
    let cols: Vec<Vec<f64>> = (0..k)
        .map(|c| (0..n).map(|r| sig(c, r, false)).collect())
        .collect();
    for transpose in [false, true] {
        for compress in [false, true] {
            let mut m = Vec::with_capacity(n * k);
            if transpose {
                for r in 0..n {
                    m.extend(cols.iter().map(|c| c[r]));
                }
            } else {
                cols.iter().for_each(|c| m.extend(c));
            }
            let dims = if transpose { [k, n] } else { [n, k] };
            let cells: Vec<Vec<u8>> = names.iter().map(|s| enc::chars("", s, false)).collect();
            let vars = vec![
                enc::cell("columns", &cells, false),
                enc::num("data", &dims, &m, 9, false),
            ];
            let p = dir.path().join(format!("wide_{transpose}_{compress}.mat"));
            std::fs::write(&p, enc::file(&vars, false, compress)).unwrap();
            let got = assert_same(&p, None);
            assert_eq!(got.names, names);
            assert_eq!(got.data, cols, "transpose {transpose}, compress {compress}");
        }
    }
}
