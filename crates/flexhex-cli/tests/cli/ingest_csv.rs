//! The one CSV front end (issue 13 item 4) through the binary: datasets and excitations accept
//! the same BOM, quotes, comments and `# rate_hz`; messages count physical lines; reading on
//! one or two threads gives the same bytes.

use crate::common::{XorShift, flexhex as run, flexhex_env};
use std::path::Path;

/// A dataset of `n` rows (no time column), values in shortest round-trip form, fb = 2 acc +
/// a small perturbation so that no channel is constant.
fn dataset(n: usize, quoted: bool) -> String {
    let mut s = String::from("fb1,fb2,fb3,fb4,fb5,fb6,acc1,acc2,acc3,acc4,acc5,acc6\n");
    let mut rng = XorShift::new(0x2545_F491_4F6C_DD1D);
    for _ in 0..n {
        let mut cells = Vec::with_capacity(12);
        let acc: Vec<f64> = (0..6).map(|_| rng.next_centered()).collect();
        for (i, a) in acc.iter().enumerate() {
            cells.push(2.0 * a + 0.1 * acc[(i + 1) % 6]);
        }
        cells.extend(acc);
        let text: Vec<String> = cells
            .iter()
            .map(|v| {
                if quoted {
                    format!("\"{v}\"")
                } else {
                    format!("{v}")
                }
            })
            .collect();
        s.push_str(&text.join(","));
        s.push('\n');
    }
    s
}

fn identify(p: &Path, threads: &str) -> (i32, String, String) {
    flexhex_env(
        &["identify", "--data", p.to_str().unwrap(), "--json"],
        &[("RAYON_NUM_THREADS", threads)],
    )
}

#[test]
fn dataset_bom_before_rate_comment_keeps_the_rate() {
    let dir = tempfile::tempdir().unwrap();
    let p = dir.path().join("d.csv");
    let text = format!("\u{feff}# rate_hz=2500\n{}", dataset(200, false));
    std::fs::write(&p, text).unwrap();
    let (code, out, err) = identify(&p, "1");
    assert_eq!(code, 0, "{err}");
    let v: serde_json::Value = serde_json::from_str(&out).unwrap();
    assert_eq!(v["rate_hz"], 2500.0, "{out}");
}

#[test]
fn quoted_crlf_and_plain_datasets_give_identical_results_on_one_and_two_threads() {
    // 30,000 rows are about 7 MB: several read blocks, so the parallel path is exercised
    let dir = tempfile::tempdir().unwrap();
    let plain = dir.path().join("plain.csv");
    let quoted = dir.path().join("quoted.csv");
    std::fs::write(&plain, dataset(30_000, false)).unwrap();
    std::fs::write(&quoted, dataset(30_000, true).replace('\n', "\r\n")).unwrap();
    let (c1, want, e1) = identify(&plain, "1");
    assert_eq!(c1, 0, "{e1}");
    for (p, threads) in [(&plain, "2"), (&quoted, "1"), (&quoted, "2")] {
        let (code, out, err) = identify(p, threads);
        assert_eq!(code, 0, "{err}");
        let a: serde_json::Value = serde_json::from_str(&want).unwrap();
        let mut b: serde_json::Value = serde_json::from_str(&out).unwrap();
        b["data"] = a["data"].clone();
        assert_eq!(a, b, "{} on {threads} threads", p.display());
    }
}

#[test]
fn non_utf8_on_line_10_says_line_10() {
    let dir = tempfile::tempdir().unwrap();
    let p = dir.path().join("d.csv");
    let mut lines: Vec<Vec<u8>> = format!("# rate_hz=5000\n# a comment\n{}", dataset(20, false))
        .lines()
        .map(|l| l.as_bytes().to_vec())
        .collect();
    lines[9].push(0xff); // line 10: header is line 3, so data row 7
    let mut bytes = lines.join(&b'\n');
    bytes.push(b'\n');
    std::fs::write(&p, bytes).unwrap();
    let (code, _, err) = identify(&p, "2");
    assert_eq!(code, 2, "{err}");
    assert!(
        err.contains("row 7 (line 10)") && err.contains("UTF-8"),
        "{err}"
    );
}

#[test]
fn rate_comment_after_the_header_is_an_error_naming_its_line() {
    let dir = tempfile::tempdir().unwrap();
    let p = dir.path().join("d.csv");
    let mut lines: Vec<String> = dataset(20, false).lines().map(str::to_string).collect();
    lines.insert(2, "# rate_hz=5000".to_string()); // line 3: header, one row, then this
    let text = lines.join("\n") + "\n";
    std::fs::write(&p, text).unwrap();
    let (code, _, err) = identify(&p, "1");
    assert_eq!(code, 2, "{err}");
    assert!(err.contains("line 3") && err.contains("rate_hz"), "{err}");
}

#[test]
fn unparsable_rate_comment_is_an_error() {
    let dir = tempfile::tempdir().unwrap();
    let p = dir.path().join("d.csv");
    std::fs::write(&p, format!("# rate_hz: 5 kHz\n{}", dataset(20, false))).unwrap();
    let (code, _, err) = identify(&p, "1");
    assert_eq!(code, 2, "{err}");
    assert!(err.contains("line 1") && err.contains("5 kHz"), "{err}");
}

fn excite(dir: &Path) -> String {
    let ex = dir.join("ex.csv");
    let (code, _, err) = run(&[
        "excite",
        "--samples",
        "400",
        "--seed",
        "5",
        "--out",
        ex.to_str().unwrap(),
    ]);
    assert_eq!(code, 0, "{err}");
    std::fs::read_to_string(ex).unwrap()
}

fn simulate(dir: &Path, name: &str, text: &[u8]) -> (i32, Vec<u8>, String) {
    let ex = dir.join(name);
    std::fs::write(&ex, text).unwrap();
    let out = dir.join(format!("{name}.out.csv"));
    let (code, _, err) = run(&[
        "simulate",
        "--preset",
        "uw",
        "--plant",
        "linear",
        "--excitation",
        ex.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
    ]);
    (code, std::fs::read(&out).unwrap_or_default(), err)
}

#[test]
fn excitation_accepts_bom_quotes_and_an_agreeing_rate_comment_with_identical_output() {
    let dir = tempfile::tempdir().unwrap();
    let text = excite(dir.path());
    let (code, want, err) = simulate(dir.path(), "plain.csv", text.as_bytes());
    assert_eq!(code, 0, "{err}");
    let quoted: String = text
        .lines()
        .enumerate()
        .map(|(i, l)| {
            if i == 0 {
                format!("{l}\n")
            } else {
                let cells: Vec<String> = l.split(',').map(|c| format!("\"{c}\"")).collect();
                cells.join(",") + "\n"
            }
        })
        .collect();
    let rate = "# rate_hz=5000\n";
    let variants = [
        format!("\u{feff}{text}"),
        format!("\u{feff}{rate}{quoted}"),
        format!("{rate}{}", text.replace('\n', "\r\n")),
    ];
    for (k, v) in variants.iter().enumerate() {
        let (code, got, err) = simulate(dir.path(), &format!("v{k}.csv"), v.as_bytes());
        assert_eq!(code, 0, "variant {k}: {err}");
        assert!(got == want, "variant {k}: output differs");
    }
}

#[test]
fn excitation_rate_comment_that_disagrees_with_time_is_an_error() {
    let dir = tempfile::tempdir().unwrap();
    let text = format!("# rate_hz=1000\n{}", excite(dir.path()));
    let (code, _, err) = simulate(dir.path(), "bad.csv", text.as_bytes());
    assert_eq!(code, 2, "{err}");
    assert!(
        err.contains("--excitation") && err.contains("disagrees with the time column"),
        "{err}"
    );
}

#[test]
fn excitation_errors_count_physical_lines() {
    let dir = tempfile::tempdir().unwrap();
    let text = excite(dir.path());
    let mut lines: Vec<String> = text.lines().map(str::to_string).collect();
    lines[4] = lines[4].replacen(',', ",x", 1); // line 6 after the comment below
    let text = format!("# made by a test\n{}\n", lines.join("\n"));
    let (code, _, err) = simulate(dir.path(), "bad.csv", text.as_bytes());
    assert_eq!(code, 2, "{err}");
    assert!(
        err.contains("row 4 (line 6), column 2 (fm1)") && err.contains("cannot parse"),
        "{err}"
    );
}
