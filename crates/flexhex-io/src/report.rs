//! Self-contained HTML reports: a title, summary tables and SVG figures inlined, in one file
//! that opens anywhere without network access.

/// One block of a report.
pub enum Block {
    /// A heading.
    Heading(String),
    /// A paragraph of plain text.
    Text(String),
    /// A table: header cells, then rows.
    Table {
        /// Column headings.
        header: Vec<String>,
        /// Rows of cells.
        rows: Vec<Vec<String>>,
    },
    /// An SVG figure (the file's text) with a caption.
    Figure {
        /// The SVG document.
        svg: String,
        /// Caption below the figure.
        caption: String,
    },
    /// Raw HTML written as is (the caller escapes it), e.g. a [`crate::view3d::fragment`].
    Html(String),
    /// A note in a grey box (plain text).
    Note(String),
}

fn escape(s: &str) -> String {
    s.replace('&', "&amp;")
        .replace('<', "&lt;")
        .replace('>', "&gt;")
}

/// Render a report as one HTML page.
pub fn render(title: &str, blocks: &[Block]) -> String {
    let mut h = format!(
        "<!DOCTYPE html>\n<html lang=\"en\"><head><meta charset=\"utf-8\"><title>{t}</title>{hook}\n<style>\
         body{{font-family:sans-serif;max-width:1100px;margin:2em auto;color:#222}}\
         table{{border-collapse:collapse;margin:1em 0}}td,th{{border:1px solid #bbb;padding:4px 10px;text-align:right}}\
         th{{background:#eee}}td:first-child{{text-align:left}}figure{{margin:1em 0}}figcaption{{color:#555;font-size:90%}}\
         svg{{max-width:100%;height:auto}}.note{{background:#f4f4f4;border-left:4px solid #999;padding:6px 12px}}.verdict{{font-weight:bold}}</style></head><body>\n<h1>{t}</h1>\n",
        t = escape(title),
        hook = crate::view3d::ERROR_HOOK
    );
    for b in blocks {
        match b {
            Block::Heading(s) => h.push_str(&format!("<h2>{}</h2>\n", escape(s))),
            Block::Text(s) => h.push_str(&format!("<p>{}</p>\n", escape(s))),
            Block::Html(s) => h.push_str(s),
            Block::Note(s) => h.push_str(&format!("<p class=\"note\">{}</p>\n", escape(s))),
            Block::Table { header, rows } => {
                h.push_str("<table><tr>");
                for c in header {
                    h.push_str(&format!("<th>{}</th>", escape(c)));
                }
                h.push_str("</tr>\n");
                for r in rows {
                    h.push_str("<tr>");
                    for c in r {
                        h.push_str(&format!("<td>{}</td>", escape(c)));
                    }
                    h.push_str("</tr>\n");
                }
                h.push_str("</table>\n");
            }
            Block::Figure { svg, caption } => {
                let body = match svg.find("<svg") {
                    Some(i) => &svg[i..],
                    None => svg.as_str(),
                };
                h.push_str(&format!(
                    "<figure>{body}<figcaption>{}</figcaption></figure>\n",
                    escape(caption)
                ));
            }
        }
    }
    h.push_str("</body></html>\n");
    h
}

/// One file of a run, for [`index_page`].
#[derive(Debug, Clone)]
pub struct IndexEntry {
    /// File name relative to the index page.
    pub file: String,
    /// `figure`, `table` or `page`.
    pub kind: String,
    /// The paper's claim this file bears on.
    pub claim: String,
    /// Our verdict (what the numbers say about the claim).
    pub verdict: String,
}

/// An index page of a run's outputs: each figure (shown as an image) or table (linked) with
/// the paper's claim and our verdict beside it.
pub fn index_page(title: &str, about: &str, entries: &[IndexEntry]) -> String {
    let mut h = format!(
        "<!DOCTYPE html>\n<html lang=\"en\"><head><meta charset=\"utf-8\"><title>{t}</title>{hook}\n<style>body{{font-family:sans-serif;max-width:1200px;margin:2em auto;color:#222}}table{{border-collapse:collapse}}td,th{{border:1px solid #bbb;padding:6px 10px;vertical-align:top;text-align:left}}th{{background:#eee}}img{{max-width:420px;height:auto;border:1px solid #ddd}}</style></head><body>\n<h1>{t}</h1>\n<p>{a}</p>\n<table><tr><th>output</th><th>the paper's claim</th><th>our verdict</th></tr>\n",
        t = escape(title),
        a = escape(about),
        hook = crate::view3d::ERROR_HOOK
    );
    for e in entries {
        let f = escape(&e.file);
        let cell = if e.kind == "figure" {
            format!("<a href=\"{f}\"><img src=\"{f}\" alt=\"{f}\"></a><br>{f}")
        } else {
            format!("<a href=\"{f}\">{f}</a> ({})", escape(&e.kind))
        };
        h.push_str(&format!(
            "<tr><td>{cell}</td><td>{}</td><td>{}</td></tr>\n",
            escape(&e.claim),
            escape(&e.verdict)
        ));
    }
    h.push_str("</table>\n</body></html>\n");
    h
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn renders_escaped_tables_and_inline_svg() {
        let html = render(
            "a < b",
            &[
                Block::Table {
                    header: vec!["k".into(), "v".into()],
                    rows: vec![vec!["x&y".into(), "1".into()]],
                },
                Block::Figure {
                    svg: "<?xml version=\"1.0\"?><svg width=\"1\"></svg>".into(),
                    caption: "fig".into(),
                },
            ],
        );
        assert!(html.contains("<title>a &lt; b</title>"));
        assert!(html.contains("<td>x&amp;y</td>"));
        assert!(html.contains("<figure><svg width=\"1\"></svg>"));
        assert!(!html.contains("<?xml"));
    }
}
