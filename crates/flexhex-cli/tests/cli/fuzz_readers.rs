//! Issue 13: a byte-mutation fuzzer over the readers (the fallback of cargo-fuzz, see
//! `fuzz/README.md`): hexapod TOML, dataset CSV and NPY (in process), the LTI JSON of
//! `lti norm` and the control design file (through the binary). Every input must be handled
//! without a panic, abort or hang; bounded by `FLEXHEX_FUZZ_SECS` per target.

use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};
use std::time::{Duration, Instant};

/// Tokens spliced into inputs: range extremes, non-finite spellings, huge counts, syntax.
const TOKENS: &[&[u8]] = &[
    b"1e308",
    b"-1e308",
    b"1e-324",
    b"5e-324",
    b"nan",
    b"inf",
    b"-0",
    b"18446744073709551615",
    b"9223372036854775807",
    b"1e160",
    b"\xEF\xBB\xBF",
    b"\"",
    b",",
    b"\n",
    b"\r\n",
    b"[[",
    b"]]",
    b"=",
    b"#",
    b"# rate_hz=",
    b"{",
    b"}",
    b"'fortran_order': True",
    b"(100000, 3)",
    b"\x00",
    b"\xff",
];

/// xorshift64*: a fixed, reproducible mutation stream.
struct Rng(u64);
impl Rng {
    fn next(&mut self) -> u64 {
        self.0 ^= self.0 >> 12;
        self.0 ^= self.0 << 25;
        self.0 ^= self.0 >> 27;
        self.0.wrapping_mul(0x2545_F491_4F6C_DD1D)
    }
    fn below(&mut self, n: usize) -> usize {
        if n == 0 {
            0
        } else {
            (self.next() % n as u64) as usize
        }
    }
}

fn mutate(rng: &mut Rng, seed: &[u8]) -> Vec<u8> {
    let mut v = seed.to_vec();
    for _ in 0..1 + rng.below(4) {
        let len = v.len();
        match rng.below(7) {
            0 if len > 0 => {
                let i = rng.below(len);
                v[i] ^= 1 << rng.below(8);
            }
            1 if len > 0 => {
                let i = rng.below(len);
                v[i] = [0u8, 0xff, b'"', b',', b'\n', b'-', b'e', b'9', b'.', b' '][rng.below(10)];
            }
            2 if len > 0 => {
                let i = rng.below(len);
                let n = 1 + rng.below((len - i).min(16));
                v.drain(i..i + n);
            }
            3 if len > 0 => {
                let i = rng.below(len);
                let n = 1 + rng.below((len - i).min(64));
                let piece = v[i..i + n].to_vec();
                let at = rng.below(len + 1);
                v.splice(at..at, piece);
            }
            4 => {
                let t = TOKENS[rng.below(TOKENS.len())];
                let at = rng.below(len + 1);
                v.splice(at..at, t.iter().copied());
            }
            5 if len > 0 => {
                // replace a number-like run with a token
                let t = TOKENS[rng.below(10)];
                let i = rng.below(len);
                let mut j = i;
                while j < len && (v[j].is_ascii_digit() || b".-e".contains(&v[j])) {
                    j += 1;
                }
                v.splice(i..j, t.iter().copied());
            }
            _ => v.truncate(rng.below(len + 1)),
        }
    }
    v
}

fn seeds(target: &str) -> Vec<Vec<u8>> {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../../fuzz/corpus")
        .join(target);
    let mut out: Vec<Vec<u8>> = std::fs::read_dir(&dir)
        .unwrap_or_else(|e| panic!("{}: {e}", dir.display()))
        .map(|e| std::fs::read(e.unwrap().path()).unwrap())
        .collect();
    out.sort();
    assert!(!out.is_empty(), "no seeds in {}", dir.display());
    out
}

fn budget() -> Duration {
    let secs = std::env::var("FLEXHEX_FUZZ_SECS")
        .ok()
        .and_then(|s| s.parse::<f64>().ok())
        .unwrap_or(1.0);
    Duration::from_secs_f64(secs.clamp(0.0, 3600.0))
}

fn crash_file(target: &str, n: u64, input: &[u8]) -> PathBuf {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../target/fuzz-crashes");
    let _ = std::fs::create_dir_all(&dir);
    let p = dir.join(format!("{target}-{n}"));
    let _ = std::fs::write(&p, input);
    p
}

/// Run `exec` on mutants of the seeds of `target` until the budget is spent; the number of
/// executions. `exec` returns `Err(why)` for a failure (panic, bad exit, hang).
fn fuzz(target: &str, exec: &mut dyn FnMut(&[u8]) -> Result<(), String>) -> u64 {
    let seeds = seeds(target);
    let mix = std::env::var("FLEXHEX_FUZZ_SEED")
        .ok()
        .and_then(|s| s.parse::<u64>().ok())
        .unwrap_or(0x13);
    let mut rng = Rng(0x9E37_79B9_7F4A_7C15 ^ mix ^ target.len() as u64);
    let t0 = Instant::now();
    let mut n = 0u64;
    // every seed as is first, then mutants, until the budget is spent (at least one mutant)
    for s in &seeds {
        if let Err(why) = exec(s) {
            panic!("{target}: seed failed: {why}");
        }
        n += 1;
    }
    let mut last = seeds[0].clone();
    loop {
        let base = if rng.below(4) == 0 {
            &last
        } else {
            &seeds[rng.below(seeds.len())]
        };
        let input = mutate(&mut rng, base);
        if let Err(why) = exec(&input) {
            let p = crash_file(target, n, &input);
            panic!(
                "{target}: execution {n} failed: {why}; input saved to {} ({:?})",
                p.display(),
                String::from_utf8_lossy(&input)
            );
        }
        last = input;
        n += 1;
        if t0.elapsed() >= budget() {
            break;
        }
    }
    eprintln!(
        "fuzz {target}: {n} executions in {:.1} s",
        t0.elapsed().as_secs_f64()
    );
    n
}

/// In process: `f` must neither panic nor take over 20 s.
fn in_process(f: impl FnOnce() + std::panic::UnwindSafe) -> Result<(), String> {
    let t0 = Instant::now();
    std::panic::catch_unwind(f).map_err(|p| {
        p.downcast_ref::<String>()
            .cloned()
            .or_else(|| p.downcast_ref::<&str>().map(|s| s.to_string()))
            .unwrap_or_else(|| "panic".into())
    })?;
    if t0.elapsed() > Duration::from_secs(20) {
        return Err(format!("took {:?}", t0.elapsed()));
    }
    Ok(())
}

/// Through the binary: exit 0, 1 or 2 within 20 s (not 101, not a signal).
fn binary(args: &[&str], file: &Path) -> Result<(), String> {
    let mut child = Command::new(env!("CARGO_BIN_EXE_flexhex"))
        .args(args)
        .arg(file)
        .stdin(Stdio::null())
        .stdout(Stdio::null())
        .stderr(Stdio::null())
        .spawn()
        .map_err(|e| e.to_string())?;
    let t0 = Instant::now();
    loop {
        if let Some(st) = child.try_wait().map_err(|e| e.to_string())? {
            return match st.code() {
                Some(0..=2) => Ok(()),
                other => Err(format!(
                    "exit status {other:?} (101 = panic, None = signal)"
                )),
            };
        }
        if t0.elapsed() > Duration::from_secs(20) {
            let _ = child.kill();
            let _ = child.wait();
            return Err("hang: over 20 s".into());
        }
        std::thread::sleep(Duration::from_millis(2));
    }
}

#[test]
fn fuzz_config_toml() {
    let n = fuzz("config", &mut |b| {
        let text = String::from_utf8_lossy(b).into_owned();
        in_process(move || {
            let _ = flexhex_io::config::parse(&text, "fuzz.toml");
        })
    });
    assert!(n > 1);
}

#[test]
fn fuzz_dataset_csv() {
    let d = tempfile::tempdir().unwrap();
    let p = d.path().join("x.csv");
    let n = fuzz("csv", &mut |b| {
        std::fs::write(&p, b).unwrap();
        let p = p.clone();
        in_process(move || {
            let _ = flexhex_io::dataset::read(&p, &Default::default());
        })
    });
    assert!(n > 1);
}

#[test]
fn fuzz_dataset_npy() {
    let d = tempfile::tempdir().unwrap();
    let p = d.path().join("x.npy");
    let cols: Vec<String> = (1..=6)
        .map(|i| format!("fb{i}"))
        .chain((1..=6).map(|i| format!("acc{i}")))
        .collect();
    let n = fuzz("npy", &mut |b| {
        std::fs::write(&p, b).unwrap();
        let (p, cols) = (p.clone(), cols.clone());
        in_process(move || {
            let opts = flexhex_io::dataset::ReadOptions {
                columns: Some(cols),
                ..Default::default()
            };
            let _ = flexhex_io::dataset::read(&p, &opts);
        })
    });
    assert!(n > 1);
}

#[test]
fn fuzz_lti_json() {
    let d = tempfile::tempdir().unwrap();
    let p = d.path().join("sys.json");
    let n = fuzz("lti_json", &mut |b| {
        std::fs::write(&p, b).unwrap();
        binary(&["lti", "norm", "--json", "--system"], &p)
    });
    assert!(n > 1);
}

#[test]
fn fuzz_control_design() {
    let d = tempfile::tempdir().unwrap();
    let p = d.path().join("design.toml");
    let n = fuzz("design", &mut |b| {
        std::fs::write(&p, b).unwrap();
        binary(&["control", "--design"], &p)
    });
    assert!(n > 1);
}
