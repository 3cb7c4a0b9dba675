//! Issue 12: docs/hexapod-toml.md documents every key, and every key it documents is
//! accepted by the parser: each ```toml block of the page parses (`flexhex model --config`),
//! and every key of the page's tables is set in one of them. `flexhex init` writes a template
//! that parses; a string where a number belongs is reported with the expected form; geometry
//! in millimetres draws a warning.

use crate::common;
use common::flexhex;
use std::path::Path;

fn page() -> String {
    std::fs::read_to_string(
        Path::new(env!("CARGO_MANIFEST_DIR")).join("../../docs/hexapod-toml.md"),
    )
    .unwrap()
}

fn toml_blocks(text: &str) -> Vec<String> {
    let mut out = Vec::new();
    let mut cur: Option<String> = None;
    for l in text.lines() {
        match (&mut cur, l.trim()) {
            (None, "```toml") => cur = Some(String::new()),
            (Some(_), "```") => out.push(cur.take().unwrap()),
            (Some(b), _) => {
                b.push_str(l);
                b.push('\n');
            }
            _ => {}
        }
    }
    out
}

/// `(table, key)` of every table row whose first cell is a backquoted key.
fn documented_keys(text: &str) -> Vec<(String, String)> {
    text.lines()
        .filter_map(|l| l.strip_prefix("| `"))
        .filter_map(|l| l.split('`').next())
        .map(|k| match k.rsplit_once('.') {
            Some((t, k)) => (t.to_string(), k.to_string()),
            None => (String::new(), k.to_string()),
        })
        .collect()
}

/// The keys set in a block, as `(table, key)`.
fn set_keys(block: &str) -> Vec<(String, String)> {
    let mut table = String::new();
    let mut out = Vec::new();
    for l in block.lines() {
        let l = l.trim();
        if let Some(t) = l.strip_prefix('[').and_then(|t| t.strip_suffix(']'))
            && !t.starts_with('[')
            && !t.contains(',')
        {
            table = t.to_string();
            continue;
        }
        if let Some((k, _)) = l.split_once('=') {
            let k = k.trim();
            if !k.is_empty() && k.chars().all(|c| c.is_ascii_alphanumeric() || c == '_') {
                out.push((table.clone(), k.to_string()));
            }
        }
    }
    out
}

#[test]
fn issue12_every_documented_key_is_accepted_by_the_parser() {
    let text = page();
    let blocks = toml_blocks(&text);
    assert!(
        blocks.len() >= 3,
        "the page has the UW, Dehaeze and cubic examples"
    );
    let d = tempfile::tempdir().unwrap();
    let mut set = Vec::new();
    for (i, b) in blocks.iter().enumerate() {
        let p = d.path().join(format!("block{i}.toml"));
        std::fs::write(&p, b).unwrap();
        let (c, _, e) = flexhex(&["model", "--config", &p.display().to_string(), "--json"]);
        assert_eq!(c, 0, "block {i} of docs/hexapod-toml.md: {e}\n{b}");
        set.extend(set_keys(b));
    }
    let keys = documented_keys(&text);
    assert!(keys.len() >= 30, "{keys:?}");
    for k in &keys {
        assert!(
            set.contains(k),
            "documented key {k:?} is set in no example block"
        );
    }
    // And the other way: every key set in an example is documented.
    for k in &set {
        assert!(keys.contains(k), "example key {k:?} is not documented");
    }
}

#[test]
fn issue12_init_writes_a_template_that_parses() {
    let d = tempfile::tempdir().unwrap();
    let p = d.path().join("h.toml");
    let ps = p.display().to_string();
    let (c, _, e) = flexhex(&["init", &ps]);
    assert_eq!(c, 0, "{e}");
    let (c, out, e) = flexhex(&["model", "--config", &ps, "--json"]);
    assert_eq!(c, 0, "{e}");
    assert!(out.contains("natural_frequencies_hz"));
    let (c, _, e) = flexhex(&["init", &ps]);
    assert_eq!(c, 2, "{e}");
    assert!(e.contains("exists"), "{e}");
}

#[test]
fn issue12_config_messages_say_what_was_expected() {
    let d = tempfile::tempdir().unwrap();
    let src = std::fs::read_to_string(
        Path::new(env!("CARGO_MANIFEST_DIR")).join("../../examples/dehaeze_general.toml"),
    )
    .unwrap();
    let p = d.path().join("s.toml");
    std::fs::write(&p, src.replace("stiffness = 20e6", "stiffness = \"20e6\"")).unwrap();
    let (c, _, e) = flexhex(&["model", "--config", &p.display().to_string()]);
    assert_eq!(c, 2, "{e}");
    assert!(!e.contains("untagged"), "{e}");
    assert!(e.contains("stiffness") && e.contains("a number"), "{e}");
    // Millimetres typed as metres: accepted, with a warning.
    let mm: String = src
        .lines()
        .map(|l| {
            if l.trim_start().starts_with("[0.") || l.trim_start().starts_with("[-0.") {
                let nums: Vec<String> = l
                    .trim()
                    .trim_end_matches(',')
                    .trim_matches(|c| c == '[' || c == ']')
                    .split(',')
                    .map(|x| format!("{}", 1000.0 * x.trim().parse::<f64>().unwrap()))
                    .collect();
                format!("  [{}],", nums.join(", "))
            } else {
                l.to_string()
            }
        })
        .collect::<Vec<_>>()
        .join("\n")
        .replace("],\n]", "]\n]")
        .replace("com = [0.0, 0.0, 0.135]", "com = [0.0, 0.0, 135.0]");
    let p = d.path().join("mm.toml");
    std::fs::write(&p, mm).unwrap();
    let (c, out, e) = flexhex(&["model", "--config", &p.display().to_string(), "--json"]);
    assert_eq!(c, 0, "{e}");
    assert!(format!("{out}{e}").contains("metres"), "{out}{e}");
}
