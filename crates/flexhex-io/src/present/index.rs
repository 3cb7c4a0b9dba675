//! The index page of a `flexhex reproduce` run: every file it wrote with the claim and the
//! verdict its JSON table states.

use crate::error::Result;

/// Files under `dir` (relative paths, sorted), without the index itself.
fn outputs(dir: &std::path::Path, rel: &str, out: &mut Vec<String>) {
    let Ok(rd) = std::fs::read_dir(dir) else {
        return;
    };
    for e in rd.flatten() {
        let name = e.file_name().to_string_lossy().into_owned();
        let r = if rel.is_empty() {
            name.clone()
        } else {
            format!("{rel}/{name}")
        };
        if e.path().is_dir() {
            outputs(&e.path(), &r, out);
        } else if r != "index.html" && !name.starts_with('.') {
            out.push(r);
        }
    }
    out.sort();
}

/// The claim and verdict a JSON table states about itself: a `claim` object with
/// `statement` and `holds`, or (chen2002-decoupling) `paper` claims per decoupler beside
/// the measured `separation_db`.
fn claims_of(v: &serde_json::Value) -> Option<(String, String)> {
    if let Some(c) = v.get("claim") {
        let st = c
            .get("statement")
            .and_then(|s| s.as_str())
            .unwrap_or("")
            .to_string();
        let verdict = match c.get("holds").and_then(|h| h.as_bool()) {
            Some(true) => "holds",
            Some(false) => "does not hold (see the JSON for by how much)",
            None => "not assessed",
        };
        return Some((st, verdict.to_string()));
    }
    let paper = v.get("paper")?.as_object()?;
    let sep = v.get("separation_db")?;
    let mut claim = Vec::new();
    let mut got = Vec::new();
    for (k, c) in paper {
        claim.push(format!("{k}: {}", c.as_str().unwrap_or("")));
        if let Some(x) = sep.get(k).and_then(|x| x.as_f64()) {
            got.push(format!("{k}: {x:.1} dB"));
        }
    }
    Some((
        claim.join("; "),
        format!("measured channel separation {}", got.join(", ")),
    ))
}

/// Write `OUT/index.html`: every figure and table the target `name` wrote, with the
/// paper's claim and our verdict beside each.
///
/// # Errors
/// IO writing the page ([`crate::error::Error::Runtime`]).
pub fn write_index(name: &str, about: &str, out: &std::path::Path) -> Result<()> {
    let mut files = Vec::new();
    outputs(out, "", &mut files);
    let mut claim = (
        about.to_string(),
        "not assessed automatically: compare the numbers of the JSON table with the paper"
            .to_string(),
    );
    for f in files
        .iter()
        .filter(|f| f.ends_with(".json") && !f.contains('/'))
    {
        if let Some(v) = std::fs::read_to_string(out.join(f))
            .ok()
            .and_then(|s| serde_json::from_str::<serde_json::Value>(&s).ok())
            && let Some(c) = claims_of(&v)
        {
            claim = c;
        }
    }
    let entries: Vec<crate::report::IndexEntry> = files
        .iter()
        .filter(|f| !f.starts_with("partial-"))
        .map(|f| {
            let kind = if f.ends_with(".svg") {
                "figure"
            } else if f.ends_with(".html") {
                "page"
            } else {
                "table"
            };
            crate::report::IndexEntry {
                file: f.clone(),
                kind: kind.into(),
                claim: claim.0.clone(),
                verdict: claim.1.clone(),
            }
        })
        .collect();
    let page = crate::report::index_page(&format!("flexhex reproduce {}", name), about, &entries);
    crate::output::write_atomic(&out.join("index.html"), page.as_bytes())?;
    Ok(())
}
