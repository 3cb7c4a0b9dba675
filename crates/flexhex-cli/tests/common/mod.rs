//! Helpers shared by the CLI integration tests: run the `flexhex` binary (plain, with an
//! environment, or measuring its peak memory), make a scratch directory, refuse an input
//! within a time bound, and write the test inputs several files use (a seeded uniform
//! stream, the UW Mp, an excitation CSV, a simulated record).
#![allow(dead_code)] // each test binary uses a subset

use std::path::{Path, PathBuf};
use std::process::Command;
use std::time::{Duration, Instant};

/// The `flexhex` binary under test.
pub const BIN: &str = env!("CARGO_BIN_EXE_flexhex");

/// Run `flexhex args...`: (exit code, stdout, stderr); -1 when killed by a signal.
pub fn flexhex(args: &[&str]) -> (i32, String, String) {
    flexhex_env(args, &[])
}

/// [`flexhex`] with extra environment variables `env` (name, value).
pub fn flexhex_env(args: &[&str], env: &[(&str, &str)]) -> (i32, String, String) {
    let out = Command::new(BIN)
        .args(args)
        .envs(env.iter().copied())
        .output()
        .unwrap();
    (
        out.status.code().unwrap_or(-1),
        String::from_utf8_lossy(&out.stdout).into_owned(),
        String::from_utf8_lossy(&out.stderr).into_owned(),
    )
}

/// A path as `&str` (test paths are UTF-8).
pub fn s(p: &Path) -> &str {
    p.to_str().unwrap()
}

/// A fresh scratch directory `$TMP/flexhex-<name>-<pid>` (emptied if it exists).
pub fn tmpdir(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("flexhex-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

/// Run `flexhex args`, check it exits 2 within 20 s with every `needles` and none of `absent`
/// in stderr; returns stderr.
pub fn refused_within_20s(args: &[&str], needles: &[&str], absent: &[&str]) -> String {
    let t0 = Instant::now();
    let (code, out, err) = flexhex(args);
    assert!(
        t0.elapsed() < Duration::from_secs(20),
        "{args:?} took {:?}",
        t0.elapsed()
    );
    assert_eq!(code, 2, "{args:?}: stdout {out} stderr {err}");
    for n in needles {
        assert!(err.contains(n), "{args:?}: stderr lacks {n:?}: {err}");
    }
    for n in absent {
        assert!(!err.contains(n), "{args:?}: stderr names {n:?}: {err}");
    }
    err
}

/// Run `flexhex args` in `cwd` and return its peak resident set (kB): GNU `/usr/bin/time -f
/// %M` (written to a file of its own, apart from the child's stderr) when present, else the
/// child's `VmHWM` polled from `/proc` (Linux). Panics when the run fails.
pub fn peak_rss_kb(cwd: &Path, args: &[&str]) -> u64 {
    let time = Path::new("/usr/bin/time");
    if time.exists() {
        let report = tempfile::NamedTempFile::new().unwrap();
        let o = Command::new(time)
            .arg("-f")
            .arg("%M")
            .arg("-o")
            .arg(report.path())
            .arg(BIN)
            .args(args)
            .current_dir(cwd)
            .output()
            .unwrap();
        assert!(
            o.status.success(),
            "{args:?}: {}",
            String::from_utf8_lossy(&o.stderr)
        );
        let text = std::fs::read_to_string(report.path()).unwrap();
        return text.trim().lines().last().unwrap().trim().parse().unwrap();
    }
    let mut child = Command::new(BIN)
        .args(args)
        .current_dir(cwd)
        .stdout(std::process::Stdio::null())
        .spawn()
        .unwrap();
    let status = format!("/proc/{}/status", child.id());
    let mut hwm = 0;
    loop {
        if let Ok(s) = std::fs::read_to_string(&status)
            && let Some(l) = s.lines().find(|l| l.starts_with("VmHWM:"))
        {
            hwm = hwm.max(l.split_whitespace().nth(1).unwrap().parse().unwrap());
        }
        if let Some(st) = child.try_wait().unwrap() {
            assert!(st.success(), "{args:?}");
            return hwm;
        }
        std::thread::sleep(Duration::from_millis(5));
    }
}

/// The UW Mp of Chen 2001 Sec. 3.4 (kg).
pub const UW_MP: [[f64; 6]; 6] = [
    [4.688, 0.198, -0.404, 1.798, -0.405, 0.611],
    [0.198, 4.688, 0.611, -0.405, 1.798, -0.404],
    [-0.404, 0.611, 4.688, 0.198, -0.404, 1.798],
    [1.798, -0.405, 0.198, 4.688, 0.611, -0.404],
    [-0.405, 1.798, -0.404, 0.611, 4.688, 0.198],
    [0.611, -0.404, 1.798, -0.404, 0.198, 4.688],
];

/// `Mp a`: row `i` is `sum_j UW_MP[i][j] a[j]` (summed in `j` order).
pub fn uw_mp_times(a: &[f64; 6]) -> [f64; 6] {
    std::array::from_fn(|i| (0..6).map(|j| UW_MP[i][j] * a[j]).sum())
}

/// A seeded xorshift64 stream of uniform numbers on `[-0.5, 0.5)` (53-bit mantissa): test
/// data that does not depend on an RNG crate's version.
pub struct XorShift(u64);

impl XorShift {
    /// The stream from a nonzero `seed`.
    pub fn new(seed: u64) -> Self {
        Self(seed)
    }
    /// The next number, uniform on `[-0.5, 0.5)`.
    pub fn next_centered(&mut self) -> f64 {
        self.0 ^= self.0 << 13;
        self.0 ^= self.0 >> 7;
        self.0 ^= self.0 << 17;
        (self.0 >> 11) as f64 / (1u64 << 53) as f64 - 0.5
    }
}

/// Write an excitation CSV (`time,fm1..fm6`) of `rows` rows at 5 kHz (time `k / 5000`) whose
/// cell of row `k`, channel `i` (0..5) is `cell(k, i)`.
pub fn write_excitation(path: &Path, rows: usize, cell: impl Fn(usize, usize) -> String) {
    let mut t = String::from("time,fm1,fm2,fm3,fm4,fm5,fm6\n");
    for k in 0..rows {
        t.push_str(&format!("{}", k as f64 / 5000.0));
        for i in 0..6 {
            t.push(',');
            t.push_str(&cell(k, i));
        }
        t.push('\n');
    }
    std::fs::write(path, t).unwrap();
}

/// `flexhex excite EXCITE... --out dir/ex.csv`, then `flexhex simulate --excitation
/// dir/ex.csv SIMULATE... --out dir/data.csv`, both of which must succeed; returns the
/// record's path and the stdout of `simulate`.
pub fn excite_and_simulate(dir: &Path, excite: &[&str], simulate: &[&str]) -> (PathBuf, String) {
    let (ex, data) = (dir.join("ex.csv"), dir.join("data.csv"));
    let mut args = vec!["excite"];
    args.extend_from_slice(excite);
    args.extend(["--out", s(&ex)]);
    let (c, _, e) = flexhex(&args);
    assert_eq!(c, 0, "{args:?}: {e}");
    let mut args = vec!["simulate", "--excitation", s(&ex)];
    args.extend_from_slice(simulate);
    args.extend(["--out", s(&data)]);
    let (c, out, e) = flexhex(&args);
    assert_eq!(c, 0, "{args:?}: {e}");
    (data, out)
}

/// A simulated record `dir/data.csv` of hexapod `preset` (linear plant) driven by
/// `flexhex excite --samples samples --rms 4 --seed seed` (`dir/ex.csv`); returns its path
/// and the stdout of `simulate`.
pub fn simulated_record(dir: &Path, preset: &str, samples: usize, seed: u64) -> (PathBuf, String) {
    let (n, seed) = (samples.to_string(), seed.to_string());
    excite_and_simulate(
        dir,
        &["--samples", &n, "--rms", "4", "--seed", &seed],
        &["--preset", preset, "--plant", "linear"],
    )
}

/// The header of a 2-D little-endian float64 NPY (v1.0) of `rows x cols`, `fortran` order
/// or C order: magic, version, length and the dict padded with spaces to a multiple of 64
/// bytes and ended by a newline. The data follow it.
pub fn npy_header(rows: usize, cols: usize, fortran: bool) -> Vec<u8> {
    let mut h = format!(
        "{{'descr': '<f8', 'fortran_order': {}, 'shape': ({rows}, {cols}), }}",
        if fortran { "True" } else { "False" }
    );
    while (10 + h.len() + 1) % 64 != 0 {
        h.push(' ');
    }
    h.push('\n');
    let mut b = b"\x93NUMPY\x01\x00".to_vec();
    b.extend_from_slice(&(h.len() as u16).to_le_bytes());
    b.extend_from_slice(h.as_bytes());
    b
}

/// `flexhex reproduce TARGET --experiments 1` is an input error (exit 2) saying at least two
/// experiments are needed for a standard deviation, and writes nothing.
pub fn assert_one_experiment_rejected(target: &str) {
    let d = tempfile::tempdir().unwrap();
    let out = d.path().join("out");
    let (code, _, err) = flexhex(&[
        "reproduce",
        target,
        "--experiments",
        "1",
        "--out",
        out.to_str().unwrap(),
    ]);
    assert_eq!(code, 2, "{err}");
    assert!(err.contains("--experiments 1: at least 2"), "{err}");
    assert!(!out.exists() || std::fs::read_dir(&out).unwrap().next().is_none());
}
