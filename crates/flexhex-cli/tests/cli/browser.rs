//! Every report opened in a real browser (headless Chromium, issue 16): the calibrate report,
//! the `model --report` and `mvs modes --report` 3-D pages and a `reproduce` index page. For each: no script error or
//! `console.error` (the pages record them into `data-errors` on `<html>`), every image and
//! link resolves to a file, every SVG (inline or an image file) has drawn content, the 3-D
//! canvas drew (`data-frames`), and the mode animation advances (`data-phase` differs
//! between two virtual-time budgets). A deliberately broken page must fail the check.
//! Without Chromium the test prints a notice and passes, except under CI (`CI=true`), where
//! `.ci/run` installs it.
use crate::common::{flexhex, tmpdir};
use std::path::{Path, PathBuf};
use std::process::Command;

fn chromium() -> Option<PathBuf> {
    for name in ["chromium", "chromium-browser", "google-chrome"] {
        if let Ok(o) = Command::new("which").arg(name).output()
            && o.status.success()
        {
            let p = String::from_utf8_lossy(&o.stdout).trim().to_string();
            if !p.is_empty() {
                return Some(PathBuf::from(p));
            }
        }
    }
    None
}

/// The DOM of `page` after `budget_ms` of virtual time.
fn dump_dom(chrome: &Path, page: &Path, budget_ms: u32) -> String {
    let profile = tempfile::tempdir().unwrap();
    let out = Command::new(chrome)
        .args([
            "--headless",
            "--no-sandbox",
            "--disable-gpu",
            "--no-first-run",
            "--disable-background-networking",
            &format!("--user-data-dir={}", profile.path().display()),
            &format!("--virtual-time-budget={budget_ms}"),
            "--dump-dom",
            &format!("file://{}", page.display()),
        ])
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "chromium failed on {}",
        page.display()
    );
    String::from_utf8_lossy(&out.stdout).into_owned()
}

fn attr_values<'a>(dom: &'a str, tag: &str, name: &str) -> Vec<&'a str> {
    let mut v = Vec::new();
    for (i, _) in dom.match_indices(&format!("<{tag} ")) {
        let end = dom[i..].find('>').map_or(dom.len(), |e| i + e);
        let t = &dom[i..end];
        let key = format!(" {name}=\"");
        if let Some(k) = t.find(&key) {
            let s = k + key.len();
            if let Some(e) = t[s..].find('"') {
                v.push(&t[s..s + e]);
            }
        }
    }
    v
}

fn svg_has_content(svg: &str) -> bool {
    ["<polyline", "<line", "<path", "<rect", "<circle"]
        .iter()
        .map(|t| svg.matches(t).count())
        .sum::<usize>()
        >= 10
}

/// Check one page; `Err` lists every problem found.
fn check_page(chrome: &Path, page: &Path) -> Result<String, String> {
    let dir = page.parent().unwrap();
    let dom = dump_dom(chrome, page, 3000);
    let mut bad = Vec::new();
    let html_tag = &dom[dom.find("<html").unwrap_or(0)..];
    let html_tag = &html_tag[..html_tag.find('>').unwrap_or(0)];
    if let Some(i) = html_tag.find("data-errors=\"") {
        let s = &html_tag[i + 13..];
        bad.push(format!(
            "script errors: {}",
            &s[..s.find('"').unwrap_or(s.len())]
        ));
    }
    let mut refs: Vec<&str> = attr_values(&dom, "img", "src");
    refs.extend(attr_values(&dom, "a", "href"));
    for r in &refs {
        if r.starts_with('#') || r.starts_with("http") {
            continue;
        }
        let p = dir.join(r.trim_start_matches("file://"));
        if !p.is_file() {
            bad.push(format!("unresolved {r}"));
        } else if r.ends_with(".svg")
            && !svg_has_content(&std::fs::read_to_string(&p).unwrap_or_default())
        {
            bad.push(format!("blank SVG {r}"));
        }
    }
    let mut n_svg = 0;
    for (i, _) in dom.match_indices("<svg") {
        let end = dom[i..].find("</svg>").map_or(dom.len(), |e| i + e);
        n_svg += 1;
        if !svg_has_content(&dom[i..end]) {
            bad.push(format!("blank inline SVG #{n_svg}"));
        }
    }
    let frames = attr_values(&dom, "canvas", "data-frames");
    for f in &frames {
        if f.parse::<u64>().unwrap_or(0) < 2 {
            bad.push(format!("3-D canvas drew {f} frames"));
        }
    }
    if !frames.is_empty() {
        // Two budgets: the phase must differ. Under a loaded machine the compositor may
        // skip animation frames, so a page whose phases agree gets one more pair of longer
        // budgets before it fails (a page that never animates fails both).
        let phases = |short: u32, long: u32| {
            let a = dump_dom(chrome, page, short);
            let b = dump_dom(chrome, page, long);
            let pa: Vec<String> = attr_values(&a, "canvas", "data-phase")
                .iter()
                .map(|s| s.to_string())
                .collect();
            let pb: Vec<String> = attr_values(&b, "canvas", "data-phase")
                .iter()
                .map(|s| s.to_string())
                .collect();
            (pa, pb)
        };
        let advances = |(pa, pb): &(Vec<String>, Vec<String>)| !pa.is_empty() && pa != pb;
        let mut seen = phases(1100, 3000);
        if !advances(&seen) {
            seen = phases(2000, 6000);
        }
        let (pa, pb) = seen;
        if pa.is_empty() || pa == pb {
            bad.push(format!(
                "mode animation does not advance (phase {pa:?} then {pb:?})"
            ));
        }
    }
    if bad.is_empty() {
        Ok(format!(
            "{}: {} links/images, {n_svg} inline SVGs, canvas frames {frames:?}",
            page.display(),
            refs.len()
        ))
    } else {
        Err(format!("{}: {}", page.display(), bad.join("; ")))
    }
}

#[test]
fn reports_render_in_headless_chromium() {
    let Some(chrome) = chromium() else {
        assert!(
            std::env::var("CI").ok().as_deref() != Some("true"),
            "chromium missing under CI: .ci/run should have installed it"
        );
        eprintln!("NOTICE: chromium not found; browser test skipped (apt-get install chromium)");
        return;
    };
    let d = tmpdir("browser");
    let p = |s: &str| d.join(s).to_str().unwrap().to_string();
    for args in [
        vec![
            "calibrate".to_string(),
            "--out".into(),
            p("cal"),
            "--json".into(),
        ],
        vec![
            "model".into(),
            "--preset".into(),
            "uw".into(),
            "--report".into(),
            p("model"),
            "--json".into(),
        ],
        vec![
            "mvs".into(),
            "modes".into(),
            "--report".into(),
            p("mvs"),
            "--json".into(),
        ],
        vec![
            "reproduce".into(),
            "chen2001-fig3.3".into(),
            "--experiments".into(),
            "4".into(),
            "--out".into(),
            p("fig33"),
            "--json".into(),
        ],
    ] {
        let a: Vec<&str> = args.iter().map(String::as_str).collect();
        let (code, _, err) = flexhex(&a);
        assert_eq!(code, 0, "{a:?}: {err}");
    }
    let pages = [
        d.join("cal/report.html"),
        d.join("model/index.html"),
        d.join("mvs/index.html"),
        d.join("fig33/index.html"),
    ];
    let mut failures = Vec::new();
    for page in &pages {
        match check_page(&chrome, page) {
            Ok(s) => eprintln!("{s}"),
            Err(e) => failures.push(e),
        }
    }
    assert!(failures.is_empty(), "{}", failures.join("\n"));

    // A deliberately broken report: a script error, a missing image, a blank figure and a
    // 3-D script that never runs. The check must fail on each.
    let good = std::fs::read_to_string(d.join("model/index.html")).unwrap();
    let broken = good
        .replace("draw(performance.now());\n})();", "})();")
        .replace(
            "</body>",
            "<script>undefinedFunction();</script><img src=\"missing.svg\"><svg width=\"10\" height=\"10\"></svg></body>",
        );
    std::fs::write(d.join("model/broken.html"), broken).unwrap();
    let e = check_page(&chrome, &d.join("model/broken.html")).unwrap_err();
    eprintln!("broken page, as expected: {e}");
    for want in [
        "script errors",
        "unresolved missing.svg",
        "blank inline SVG",
        "3-D canvas drew 0 frames",
    ] {
        assert!(e.contains(want), "{want} not detected: {e}");
    }
    std::fs::remove_dir_all(&d).unwrap();
}
