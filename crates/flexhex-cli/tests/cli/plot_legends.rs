//! No legend covers a data point, in any SVG the CLI writes (issue 16): each command below
//! writes its figures into a scratch directory; every SVG is read back, its panels'
//! mappings (`flexhex-panel` elements: plot area and axis ranges) and legend boxes
//! (`flexhex-legend` groups) taken from the file, every plotted vertex (polylines and the
//! crosses' lines in a series colour, outside the legend groups) mapped back to data
//! coordinates, and none may lie inside its panel's legend box in data coordinates.
use crate::common::{flexhex, tmpdir};
use flexhex_io::plot::{FAINT_COLOR, PanelLayout, Placement, SERIES_COLORS};
use std::path::Path;

fn attr<'a>(tag: &'a str, name: &str) -> Option<&'a str> {
    let key = format!(" {name}=\"");
    let i = tag.find(&key)? + key.len();
    let j = tag[i..].find('"')? + i;
    Some(&tag[i..j])
}

fn nums(s: &str) -> Vec<f64> {
    s.split([',', ' '])
        .filter(|t| !t.is_empty())
        .filter_map(|t| t.parse().ok())
        .collect()
}

/// The panels of an SVG written by flexhex_io::plot: (layout, legend data box).
fn panels(svg: &str) -> Vec<(PanelLayout, Option<[f64; 4]>)> {
    let mut out = Vec::new();
    for (k, _) in svg.match_indices("<g class=\"flexhex-panel\"") {
        let tag = &svg[k..k + svg[k..].find('>').unwrap()];
        let p = nums(attr(tag, "data-plot").unwrap());
        let xs: Vec<&str> = attr(tag, "data-x").unwrap().split(',').collect();
        let ys: Vec<&str> = attr(tag, "data-y").unwrap().split(',').collect();
        let i = attr(tag, "data-panel").unwrap();
        let legend_px = svg
            .match_indices("<g class=\"flexhex-legend\"")
            .map(|(m, _)| &svg[m..m + svg[m..].find('>').unwrap()])
            .find(|t| attr(t, "data-panel") == Some(i))
            .map(|t| {
                let b = nums(attr(t, "data-box").unwrap());
                [b[0], b[1], b[2], b[3]]
            });
        let lay = PanelLayout {
            plot_px: [p[0], p[1], p[2], p[3]],
            x_range: (xs[0].parse().unwrap(), xs[1].parse().unwrap()),
            y_range: (ys[0].parse().unwrap(), ys[1].parse().unwrap()),
            log_x: xs[2] == "log",
            log_y: ys[2] == "log",
            legend_px,
            placement: Placement::Inside,
            entries: Vec::new(),
            points: Vec::new(),
        };
        let data_box = lay.legend_data();
        out.push((lay, data_box));
    }
    out
}

/// Every vertex drawn in a series colour outside the legend groups (figure pixels).
fn plotted_vertices(svg: &str) -> Vec<(f64, f64)> {
    let mut body = String::new();
    let mut rest = svg;
    while let Some(i) = rest.find("<g class=\"flexhex-legend\"") {
        body.push_str(&rest[..i]);
        let j = rest[i..].find("</g>").unwrap() + i + 4;
        rest = &rest[j..];
    }
    body.push_str(rest);
    let mut v = Vec::new();
    for piece in body.split('<').skip(1) {
        let Some(stroke) = attr(piece, "stroke") else {
            continue;
        };
        if !(SERIES_COLORS.contains(&stroke) || stroke == FAINT_COLOR) {
            continue;
        }
        if piece.starts_with("polyline") {
            let p = nums(attr(piece, "points").unwrap_or(""));
            v.extend(p.chunks_exact(2).map(|c| (c[0], c[1])));
        } else if piece.starts_with("line") {
            for (a, b) in [("x1", "y1"), ("x2", "y2")] {
                if let (Some(x), Some(y)) = (attr(piece, a), attr(piece, b)) {
                    v.push((x.parse().unwrap(), y.parse().unwrap()));
                }
            }
        }
    }
    v
}

/// Check one SVG; returns (panels, vertices checked).
pub fn check_svg(path: &Path) -> Result<(usize, usize), String> {
    let svg = std::fs::read_to_string(path).unwrap();
    let ps = panels(&svg);
    if ps.is_empty() {
        return Err(format!("{}: no flexhex-panel element", path.display()));
    }
    let verts = plotted_vertices(&svg);
    let mut n = 0;
    for (px, py) in &verts {
        // the panel whose plot area holds the vertex (1 px slack for rounding)
        let Some((lay, data_box)) = ps.iter().find(|(l, _)| {
            let [a, b, c, d] = l.plot_px;
            *px >= a - 1.0 && *px <= c + 1.0 && *py >= b - 1.0 && *py <= d + 1.0
        }) else {
            continue;
        };
        n += 1;
        let Some([x0, x1, y0, y1]) = data_box else {
            continue;
        };
        let (x, y) = lay.to_data(*px, *py);
        if x >= *x0 && x <= *x1 && y >= *y0 && y <= *y1 {
            return Err(format!(
                "{}: point ({x:e}, {y:e}) (pixel {px}, {py}) under the legend [{x0:e}, {x1:e}] x [{y0:e}, {y1:e}]",
                path.display()
            ));
        }
    }
    if n == 0 {
        return Err(format!("{}: no plotted point found", path.display()));
    }
    Ok((ps.len(), n))
}

/// All SVG files under `dir`, recursively.
pub fn svgs(dir: &Path) -> Vec<std::path::PathBuf> {
    let mut out = Vec::new();
    for e in std::fs::read_dir(dir).unwrap() {
        let p = e.unwrap().path();
        if p.is_dir() {
            out.extend(svgs(&p));
        } else if p.extension().is_some_and(|x| x == "svg") {
            out.push(p);
        }
    }
    out.sort();
    out
}

#[test]
fn no_legend_covers_a_data_point_in_any_cli_svg() {
    let d = tmpdir("plot-legends");
    let o = |s: &str| d.join(s).to_str().unwrap().to_string();
    let control = Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../../tests/data/control/design_example.toml")
        .to_str()
        .unwrap()
        .to_string();
    let runs: Vec<Vec<String>> = vec![
        vec!["calibrate".into(), "--out".into(), o("calibrate")],
        vec![
            "reproduce".into(),
            "chen2001-fig3.2".into(),
            "--experiments".into(),
            "3".into(),
            "--out".into(),
            o("fig3.2"),
        ],
        vec![
            "reproduce".into(),
            "chen2001-fig3.3".into(),
            "--experiments".into(),
            "6".into(),
            "--out".into(),
            o("fig3.3"),
        ],
        vec![
            "reproduce".into(),
            "yang2016-modes".into(),
            "--out".into(),
            o("modes"),
        ],
        vec![
            "reproduce".into(),
            "chen2001-ch4".into(),
            "--out".into(),
            o("ch4"),
        ],
        vec![
            "reproduce".into(),
            "chen2001-pointing".into(),
            "--out".into(),
            o("pointing"),
        ],
        vec![
            "reproduce".into(),
            "isolation".into(),
            "--out".into(),
            o("isolation"),
        ],
        vec![
            "reproduce".into(),
            "yang2016-gains".into(),
            "--out".into(),
            o("gains"),
        ],
        vec![
            "control".into(),
            "--design".into(),
            control,
            "--plot".into(),
            o("control.svg"),
        ],
        vec![
            "transmissibility".into(),
            "--preset".into(),
            "uw".into(),
            "--loop".into(),
            "iff".into(),
            "--out".into(),
            o("transmissibility"),
        ],
        vec![
            "compliance".into(),
            "--preset".into(),
            "uw".into(),
            "--out".into(),
            o("compliance"),
        ],
    ];
    for r in &runs {
        let args: Vec<&str> = r.iter().map(String::as_str).collect();
        let (code, _, err) = flexhex(&[&args[..], &["--json"]].concat());
        assert_eq!(code, 0, "{args:?}: {err}");
    }
    let files = svgs(&d);
    let names: Vec<String> = files
        .iter()
        .map(|p| p.strip_prefix(&d).unwrap().display().to_string())
        .collect();
    for want in [
        "calibrate/design_similarity.svg",
        "fig3.2/fig3_2.svg",
        "fig3.3/chen2001_fig3_3.svg",
        "modes/yang2016_modes.svg",
        "ch4/ch4_loops.svg",
        "control.svg",
        "transmissibility/transmissibility.svg",
    ] {
        assert!(
            names.iter().any(|n| n == want),
            "{want} not written: {names:?}"
        );
    }
    let mut failures = Vec::new();
    for f in &files {
        match check_svg(f) {
            Ok((p, n)) => eprintln!(
                "{}: {p} panels, {n} points clear of the legend",
                f.display()
            ),
            Err(e) => failures.push(e),
        }
    }
    assert!(failures.is_empty(), "{}", failures.join("\n"));
    std::fs::remove_dir_all(&d).unwrap();
}

/// The check can fail: a legend box moved onto the curves of a real figure is caught.
#[test]
fn legend_check_catches_a_legend_over_the_data() {
    let d = tmpdir("plot-legends-broken");
    let (code, _, err) = flexhex(&[
        "reproduce",
        "yang2016-modes",
        "--out",
        d.to_str().unwrap(),
        "--json",
    ]);
    assert_eq!(code, 0, "{err}");
    let f = d.join("yang2016_modes.svg");
    let svg = std::fs::read_to_string(&f).unwrap();
    assert!(check_svg(&f).is_ok());
    // claim the legend covers the whole plot area
    let k = svg.find("data-plot=\"").unwrap() + 11;
    let plot = &svg[k..k + svg[k..].find('"').unwrap()];
    let b = svg.find("data-box=\"").unwrap() + 10;
    let old = &svg[b..b + svg[b..].find('"').unwrap()];
    let broken = svg.replacen(
        &format!("data-box=\"{old}\""),
        &format!("data-box=\"{plot}\""),
        1,
    );
    std::fs::write(&f, broken).unwrap();
    let e = check_svg(&f).unwrap_err();
    assert!(e.contains("under the legend"), "{e}");
    std::fs::remove_dir_all(&d).unwrap();
}
