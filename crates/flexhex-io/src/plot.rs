//! SVG plots (plotters): line charts on linear or log axes, stacked panels (Bode magnitude
//! above coherence), used by every `reproduce` target and by `calibrate`.
//!
//! Text is rendered with the embedded DejaVu Sans font, so no system font setup is needed.

use crate::error::{Error, Result};
use plotters::coord::ranged1d::{AsRangedCoord, ValueFormatter};
use plotters::prelude::*;
use std::path::Path;
use std::sync::Once;

/// How a series is drawn.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Style {
    /// Solid line.
    Line,
    /// Dashed line.
    Dashed,
    /// Markers only (small crosses, like the papers' "+" signs).
    Markers,
    /// Thin light-grey line: data shown for context but not trusted (e.g. low coherence).
    Faint,
}

/// One curve: label for the legend, x and y samples.
#[derive(Debug, Clone)]
pub struct Series {
    /// Legend label.
    pub label: String,
    /// Abscissae.
    pub x: Vec<f64>,
    /// Ordinates (same length as `x`).
    pub y: Vec<f64>,
    /// Drawing style.
    pub style: Style,
}

impl Series {
    /// A solid line.
    pub fn line(label: impl Into<String>, x: Vec<f64>, y: Vec<f64>) -> Self {
        Self {
            label: label.into(),
            x,
            y,
            style: Style::Line,
        }
    }
}

/// One chart of a figure.
#[derive(Debug, Clone, Default)]
pub struct Panel {
    /// Title above the chart.
    pub title: String,
    /// X axis label.
    pub x_label: String,
    /// Y axis label.
    pub y_label: String,
    /// Logarithmic x axis.
    pub log_x: bool,
    /// Logarithmic y axis.
    pub log_y: bool,
    /// The curves.
    pub series: Vec<Series>,
    /// Shaded x bands drawn under the curves (metric band, masked regions).
    pub bands: Vec<Band>,
}

static FONT: Once = Once::new();

fn register_font() {
    FONT.call_once(|| {
        let bytes: &'static [u8] = include_bytes!("../assets/DejaVuSans.ttf");
        // A failure here would only mean text is not drawn; the plot is still valid.
        let _ = plotters::style::register_font("sans-serif", FontStyle::Normal, bytes);
    });
}

const PALETTE: [RGBColor; 8] = [
    RGBColor(31, 119, 180),
    RGBColor(214, 39, 40),
    RGBColor(44, 160, 44),
    RGBColor(255, 127, 14),
    RGBColor(148, 103, 189),
    RGBColor(140, 86, 75),
    RGBColor(227, 119, 194),
    RGBColor(23, 190, 207),
];

fn range(vals: impl Iterator<Item = f64>, log: bool) -> (f64, f64) {
    let mut lo = f64::INFINITY;
    let mut hi = f64::NEG_INFINITY;
    for v in vals {
        if v.is_finite() && (!log || v > 0.0) {
            lo = lo.min(v);
            hi = hi.max(v);
        }
    }
    if !lo.is_finite() {
        return if log { (1.0, 10.0) } else { (0.0, 1.0) };
    }
    if hi <= lo {
        if log {
            return (lo / 2.0, hi * 2.0);
        }
        let d = if lo == 0.0 { 1.0 } else { lo.abs() * 0.1 };
        return (lo - d, hi + d);
    }
    if log {
        // whole decades: plotters then puts its log ticks on powers of ten
        (
            10f64.powf(lo.log10().floor()),
            10f64.powf(hi.log10().ceil().max(lo.log10().floor() + 1.0)),
        )
    } else {
        let pad = 0.05 * (hi - lo);
        (lo - pad, hi + pad)
    }
}

/// A shaded vertical band of a panel (x from `x0` to `x1`, data units), drawn under the
/// curves: the metric band of a figure, or a region where the data are not trusted.
#[derive(Debug, Clone, PartialEq)]
pub struct Band {
    /// Left edge (x data units).
    pub x0: f64,
    /// Right edge (x data units).
    pub x1: f64,
    /// What the band means; shown in the legend (empty: no entry).
    pub label: String,
    /// `true`: grey hatch-like fill (data masked / not trusted); `false`: light blue
    /// (the band a metric is computed over).
    pub masked: bool,
}

/// Colours of the series, in order (hex `#RRGGBB` as written in the SVG), so that a reader of
/// the SVG can tell series from grid lines.
pub const SERIES_COLORS: [&str; 8] = [
    "#1F77B4", "#D62728", "#2CA02C", "#FF7F0E", "#9467BD", "#8C564B", "#E377C2", "#17BECF",
];

/// Colour of [`Style::Faint`] series.
pub const FAINT_COLOR: &str = "#B0B0B0";

/// Where a panel's legend went.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Placement {
    /// Inside the plot area, in the first corner (upper right, upper left, lower right,
    /// lower left, upper centre, lower centre) that no data point or segment crosses.
    Inside,
    /// In a column to the right of the plot area (no inside corner was free).
    Outside,
}

/// One legend entry.
#[derive(Debug, Clone, PartialEq)]
pub struct LegendEntry {
    /// Label shown (for merged coincident curves: the labels joined and "(n coincide)").
    pub label: String,
    /// Style of its sample, the same as the series'.
    pub style: Style,
    /// Colour (`#RRGGBB`).
    pub color: String,
    /// How many input series this entry stands for (more than 1: coincident curves merged).
    pub members: usize,
}

/// The computed layout of one panel, in figure pixels (origin top left, y down) and data
/// coordinates; [`write_svg`] draws exactly this, and tests check it.
#[derive(Debug, Clone, PartialEq)]
pub struct PanelLayout {
    /// Plot area `[left, top, right, bottom]`, figure pixels.
    pub plot_px: [f64; 4],
    /// Axis range of x (data units; whole decades on a log axis).
    pub x_range: (f64, f64),
    /// Axis range of y.
    pub y_range: (f64, f64),
    /// Logarithmic x.
    pub log_x: bool,
    /// Logarithmic y.
    pub log_y: bool,
    /// Legend box `[left, top, right, bottom]`, figure pixels (`None`: no labels).
    pub legend_px: Option<[f64; 4]>,
    /// Where the legend is.
    pub placement: Placement,
    /// Legend entries, in drawing order.
    pub entries: Vec<LegendEntry>,
    /// The drawn points of each entry's curve (data coordinates, finite, positive on log
    /// axes), after coincident curves were merged; same order as `entries` followed by
    /// unlabelled series.
    pub points: Vec<Vec<(f64, f64)>>,
}

fn axis_t(v: f64, (lo, hi): (f64, f64), log: bool) -> f64 {
    if log {
        (v.log10() - lo.log10()) / (hi.log10() - lo.log10())
    } else {
        (v - lo) / (hi - lo)
    }
}

fn axis_v(t: f64, (lo, hi): (f64, f64), log: bool) -> f64 {
    if log {
        10f64.powf(lo.log10() + t * (hi.log10() - lo.log10()))
    } else {
        lo + t * (hi - lo)
    }
}

impl PanelLayout {
    /// Figure pixel of a data point (linear or log mapping of each axis onto the plot area).
    pub fn to_px(&self, x: f64, y: f64) -> (f64, f64) {
        let [l, t, r, b] = self.plot_px;
        (
            l + axis_t(x, self.x_range, self.log_x) * (r - l),
            b - axis_t(y, self.y_range, self.log_y) * (b - t),
        )
    }

    /// Data point of a figure pixel (the inverse of [`PanelLayout::to_px`]).
    pub fn to_data(&self, px: f64, py: f64) -> (f64, f64) {
        let [l, t, r, b] = self.plot_px;
        (
            axis_v((px - l) / (r - l), self.x_range, self.log_x),
            axis_v((b - py) / (b - t), self.y_range, self.log_y),
        )
    }

    /// The legend box in data coordinates `[x_min, x_max, y_min, y_max]` (outside the axis
    /// ranges for an outside legend).
    pub fn legend_data(&self) -> Option<[f64; 4]> {
        self.legend_px.map(|[l, t, r, b]| {
            let (x0, y0) = self.to_data(l, b);
            let (x1, y1) = self.to_data(r, t);
            [x0, x1, y0, y1]
        })
    }
}

/// Axis tick format, chosen once per axis from its range so that all labels of an axis look
/// alike (never `0.001` next to `8e-4`).
#[derive(Debug, Clone, Copy, PartialEq)]
enum TickFmt {
    Fixed,
    Sci,
}

fn axis_fmt((lo, hi): (f64, f64), log: bool) -> TickFmt {
    let m = lo.abs().max(hi.abs());
    if log {
        if lo < 0.999e-3 || hi > 1.001e5 {
            TickFmt::Sci
        } else {
            TickFmt::Fixed
        }
    } else if m >= 1e5 || (m > 0.0 && m < 1e-2) {
        TickFmt::Sci
    } else {
        TickFmt::Fixed
    }
}

fn fmt_tick(v: f64, f: TickFmt) -> String {
    if v == 0.0 {
        return "0".into();
    }
    match f {
        TickFmt::Sci => {
            let s = format!("{v:.3e}");
            match s.split_once('e') {
                Some((m, e)) => {
                    let m = m.trim_end_matches('0').trim_end_matches('.');
                    format!("{m}e{e}")
                }
                None => s,
            }
        }
        TickFmt::Fixed => {
            let digits = (3 - v.abs().log10().floor() as i32).clamp(0, 8) as usize;
            let s = format!("{v:.digits$}");
            let s = if s.contains('.') {
                s.trim_end_matches('0').trim_end_matches('.').to_string()
            } else {
                s
            };
            if s == "-0" { "0".into() } else { s }
        }
    }
}

#[cfg(test)]
/// A short tick label in the format an axis over `[1e-3, 1e5)` would use (kept for callers
/// that label single values).
fn tick_label(v: &f64) -> String {
    let a = v.abs();
    let f = if a != 0.0 && !(1e-3..1e5).contains(&a) {
        TickFmt::Sci
    } else {
        TickFmt::Fixed
    };
    fmt_tick(*v, f)
}

fn draw_err<E: std::fmt::Debug>(path: &Path) -> impl FnOnce(E) -> Error + '_ {
    move |e| Error::runtime(format!("cannot draw {}: {e:?}", path.display()))
}

fn hex(c: RGBColor) -> String {
    format!("#{:02X}{:02X}{:02X}", c.0, c.1, c.2)
}

/// One curve as drawn: coincident input series merged into one.
struct Drawn {
    label: String,
    style: Style,
    color: RGBColor,
    members: usize,
    pts: Vec<(f64, f64)>,
    /// Runs of consecutive drawable points (a non-finite sample breaks a line).
    runs: Vec<Vec<(f64, f64)>>,
}

/// Runs of consecutive drawable points of a series (non-finite or, on log axes, non-positive
/// samples break the line).
fn runs_of(s: &Series, log_x: bool, log_y: bool) -> Vec<Vec<(f64, f64)>> {
    let mut runs = vec![Vec::new()];
    for (x, y) in s.x.iter().zip(&s.y) {
        let ok = x.is_finite() && y.is_finite() && (!log_x || *x > 0.0) && (!log_y || *y > 0.0);
        if ok {
            if let Some(r) = runs.last_mut() {
                r.push((*x, *y));
            }
        } else if runs.last().is_some_and(|r| !r.is_empty()) {
            runs.push(Vec::new());
        }
    }
    runs.retain(|r| !r.is_empty());
    runs
}

/// Finite points of a series (positive on log axes).
fn finite_points(s: &Series, log_x: bool, log_y: bool) -> Vec<(f64, f64)> {
    s.x.iter()
        .zip(&s.y)
        .filter(|(x, y)| {
            x.is_finite() && y.is_finite() && (!log_x || **x > 0.0) && (!log_y || **y > 0.0)
        })
        .map(|(x, y)| (*x, *y))
        .collect()
}

/// Two curves coincide when they have the same abscissae and their ordinates differ by at
/// most [`COINCIDE_REL`] of the panel's y span (of log10 y on a log axis) at every point:
/// far below a pixel, so drawn over each other they would be one line.
/// Relative tolerance (of the axis span) under which two curves are drawn as one.
pub const COINCIDE_REL: f64 = 1e-6;

fn coincide(a: &[(f64, f64)], b: &[(f64, f64)], y_span: f64, log_y: bool) -> bool {
    a.len() == b.len()
        && !a.is_empty()
        && a.iter().zip(b).all(|(p, q)| {
            p.0 == q.0
                && if log_y {
                    (p.1.log10() - q.1.log10()).abs() <= COINCIDE_REL * y_span
                } else {
                    (p.1 - q.1).abs() <= COINCIDE_REL * y_span
                }
        })
}

fn drawn_series(panel: &Panel, y_range: (f64, f64)) -> Vec<Drawn> {
    let y_span = if panel.log_y {
        (y_range.1.log10() - y_range.0.log10()).abs()
    } else {
        (y_range.1 - y_range.0).abs()
    };
    let pts: Vec<Vec<(f64, f64)>> = panel
        .series
        .iter()
        .map(|s| finite_points(s, panel.log_x, panel.log_y))
        .collect();
    let mut taken = vec![false; pts.len()];
    let mut out = Vec::new();
    let mut color_index = 0;
    for i in 0..pts.len() {
        if taken[i] {
            continue;
        }
        let s = &panel.series[i];
        let mut group = vec![i];
        for j in i + 1..pts.len() {
            if !taken[j]
                && (panel.series[j].style == Style::Faint) == (s.style == Style::Faint)
                && coincide(&pts[i], &pts[j], y_span, panel.log_y)
            {
                taken[j] = true;
                group.push(j);
            }
        }
        let label = if group.len() > 1 {
            let names: Vec<&str> = group
                .iter()
                .map(|&k| panel.series[k].label.as_str())
                .collect();
            format!("{} ({} coincide)", names.join(" = "), group.len())
        } else {
            s.label.clone()
        };
        let color = if s.style == Style::Faint {
            RGBColor(176, 176, 176)
        } else {
            let c = PALETTE[color_index % PALETTE.len()];
            color_index += 1;
            c
        };
        out.push(Drawn {
            label,
            style: s.style,
            color,
            members: group.len(),
            pts: pts[i].clone(),
            runs: runs_of(s, panel.log_x, panel.log_y),
        });
    }
    out
}

const LEGEND_FONT: f64 = 11.0;
const LEGEND_ROW: f64 = 15.0;
const LEGEND_SAMPLE: f64 = 22.0;
const LEGEND_PAD: f64 = 6.0;

fn text_width(s: &str) -> f64 {
    // DejaVu Sans averages about 0.6 em per character; measuring with the registered
    // font when possible (plotters renders at 25/31 of the requested size).
    match ("sans-serif", LEGEND_FONT * 31.0 / 25.0)
        .into_font()
        .box_size(s)
    {
        Ok((w, _)) if w > 0 => f64::from(w),
        _ => 0.62 * LEGEND_FONT * s.chars().count() as f64,
    }
}

/// Legend entries (labelled curves and bands) and the box size they need with `columns`.
fn legend_size(entries: &[LegendEntry], rows_max: usize) -> (f64, f64, usize) {
    let n = entries.len();
    let rows = n.min(rows_max.max(1));
    let cols = n.div_ceil(rows.max(1)).max(1);
    let mut col_w = vec![0.0f64; cols];
    for (k, e) in entries.iter().enumerate() {
        let c = k / rows.max(1);
        col_w[c] = col_w[c].max(LEGEND_SAMPLE + 6.0 + text_width(&e.label));
    }
    let w = col_w.iter().sum::<f64>() + LEGEND_PAD * (cols as f64 + 1.0);
    let h = rows as f64 * LEGEND_ROW + 2.0 * LEGEND_PAD;
    (w, h, rows)
}

/// Does segment p-q cross (or touch) the rectangle [l, t, r, b]? (Liang-Barsky clipping.)
fn segment_hits(p: (f64, f64), q: (f64, f64), [l, t, r, b]: [f64; 4]) -> bool {
    let (dx, dy) = (q.0 - p.0, q.1 - p.1);
    let mut t0 = 0.0f64;
    let mut t1 = 1.0f64;
    for (pp, qq) in [(-dx, p.0 - l), (dx, r - p.0), (-dy, p.1 - t), (dy, b - p.1)] {
        if pp == 0.0 {
            if qq < 0.0 {
                return false;
            }
        } else {
            let u = qq / pp;
            if pp < 0.0 {
                t0 = t0.max(u);
            } else {
                t1 = t1.min(u);
            }
            if t0 > t1 {
                return false;
            }
        }
    }
    true
}

/// Does any drawn point (or, for lines, segment) fall under the box (pixels, 3 px slack)?
fn box_hits(lay: &PanelLayout, drawn: &[Drawn], bx: [f64; 4]) -> bool {
    let g = [bx[0] - 3.0, bx[1] - 3.0, bx[2] + 3.0, bx[3] + 3.0];
    drawn.iter().any(|d| {
        let px: Vec<(f64, f64)> = d.pts.iter().map(|&(x, y)| lay.to_px(x, y)).collect();
        let marks = px
            .iter()
            .any(|&(x, y)| x >= g[0] && x <= g[2] && y >= g[1] && y <= g[3]);
        marks || (d.style != Style::Markers && px.windows(2).any(|w| segment_hits(w[0], w[1], g)))
    })
}

const CAPTION_FONT: u32 = 18;
const X_LABEL_AREA: u32 = 40;
const Y_LABEL_AREA: u32 = 70;
const MARGIN: u32 = 10;

/// The plot area of a chart built on a `(w, h)` area (figure pixels relative to the area),
/// found by building it once on a scratch backend.
fn plot_area(w: u32, h: u32, title: &str) -> Result<[f64; 4]> {
    let mut scratch = String::new();
    let root = SVGBackend::with_string(&mut scratch, (w.max(1), h.max(1))).into_drawing_area();
    let chart = ChartBuilder::on(&root)
        .caption(title, ("sans-serif", CAPTION_FONT))
        .margin(MARGIN)
        .x_label_area_size(X_LABEL_AREA)
        .y_label_area_size(Y_LABEL_AREA)
        .build_cartesian_2d(0f64..1f64, 0f64..1f64)
        .map_err(|e| Error::runtime(format!("cannot lay out plot {title:?}: {e:?}")))?;
    let (xr, yr) = chart.plotting_area().get_pixel_range();
    Ok([
        f64::from(xr.start),
        f64::from(yr.start),
        f64::from(xr.end - 1),
        f64::from(yr.end - 1),
    ])
}

fn check(panels: &[Panel]) -> Result<()> {
    for p in panels {
        for s in &p.series {
            if s.x.len() != s.y.len() {
                return Err(Error::input(format!(
                    "plot {:?}: series {:?} has {} x values and {} y values",
                    p.title,
                    s.label,
                    s.x.len(),
                    s.y.len()
                )));
            }
        }
    }
    Ok(())
}

/// Lay out one panel on an area of `(w, h)` pixels whose top left is `(ox, oy)` in the
/// figure; returns the layout, the drawn curves and the width given to the chart.
fn layout_panel(
    panel: &Panel,
    (ox, oy): (f64, f64),
    (w, h): (u32, u32),
) -> Result<(PanelLayout, Vec<Drawn>, u32)> {
    let x_range = range(
        panel
            .series
            .iter()
            .flat_map(|s| s.x.iter().copied())
            .chain(panel.bands.iter().flat_map(|b| [b.x0, b.x1])),
        panel.log_x,
    );
    let y_range = range(
        panel.series.iter().flat_map(|s| s.y.iter().copied()),
        panel.log_y,
    );
    let drawn = drawn_series(panel, y_range);
    let mut entries: Vec<LegendEntry> = drawn
        .iter()
        .filter(|d| !d.label.is_empty())
        .map(|d| LegendEntry {
            label: d.label.clone(),
            style: d.style,
            color: hex(d.color),
            members: d.members,
        })
        .collect();
    for b in panel.bands.iter().filter(|b| !b.label.is_empty()) {
        entries.push(LegendEntry {
            label: b.label.clone(),
            style: if b.masked { Style::Faint } else { Style::Line },
            color: if b.masked {
                BAND_MASKED.into()
            } else {
                BAND_METRIC.into()
            },
            members: 0,
        });
    }
    let offset = |a: [f64; 4]| [a[0] + ox, a[1] + oy, a[2] + ox, a[3] + oy];
    let inner = offset(plot_area(w, h, &panel.title)?);
    let mut lay = PanelLayout {
        plot_px: inner,
        x_range,
        y_range,
        log_x: panel.log_x,
        log_y: panel.log_y,
        legend_px: None,
        placement: Placement::Inside,
        entries,
        points: drawn.iter().map(|d| d.pts.clone()).collect(),
    };
    if lay.entries.is_empty() {
        return Ok((lay, drawn, w));
    }
    let [l, t, r, b] = inner;
    let rows_in = (((b - t) - 2.0 * LEGEND_PAD - 8.0) / LEGEND_ROW)
        .floor()
        .max(1.0) as usize;
    let (lw, lh, _) = legend_size(&lay.entries, rows_in);
    let m = 8.0;
    let cx = (l + r - lw) / 2.0;
    let candidates = [
        [r - m - lw, t + m],
        [l + m, t + m],
        [r - m - lw, b - m - lh],
        [l + m, b - m - lh],
        [cx, t + m],
        [cx, b - m - lh],
    ];
    if lw + 2.0 * m <= r - l && lh + 2.0 * m <= b - t {
        for [x, y] in candidates {
            let bx = [x, y, x + lw, y + lh];
            if !box_hits(&lay, &drawn, bx) {
                lay.legend_px = Some(bx);
                return Ok((lay, drawn, w));
            }
        }
    }
    // No free corner: a column right of the plot area, as many rows as the area is tall.
    let rows_out = ((f64::from(h) - 2.0 * LEGEND_PAD - 20.0) / LEGEND_ROW)
        .floor()
        .max(1.0) as usize;
    let (lw, lh, _) = legend_size(&lay.entries, rows_out);
    let chart_w = (f64::from(w) - lw - 12.0).max(f64::from(w) * 0.4) as u32;
    let inner = offset(plot_area(chart_w, h, &panel.title)?);
    lay.plot_px = inner;
    let x = ox + f64::from(chart_w) + 4.0;
    let y = inner[1];
    lay.legend_px = Some([x, y, x + lw, y + lh]);
    lay.placement = Placement::Outside;
    Ok((lay, drawn, chart_w))
}

const BAND_METRIC: &str = "#DCE9F7";
const BAND_MASKED: &str = "#E4E4E4";

/// The layout [`write_svg`] draws for `panels` stacked vertically in a `width` wide figure
/// with `panel_height` pixels per panel: plot areas, axis ranges, legend boxes and the
/// plotted points. Tests use it to prove that no legend covers a data point.
///
/// # Errors
/// [`Error::Input`] when a series has x and y of different lengths.
pub fn layout(panels: &[Panel], width: u32, panel_height: u32) -> Result<Vec<PanelLayout>> {
    check(panels)?;
    register_font();
    let (w, ph) = (width.max(200), panel_height.max(100));
    panels
        .iter()
        .enumerate()
        .map(|(i, p)| layout_panel(p, (0.0, f64::from(ph) * i as f64), (w, ph)).map(|l| l.0))
        .collect()
}

fn xml_escape(s: &str) -> String {
    s.replace('&', "&amp;")
        .replace('<', "&lt;")
        .replace('>', "&gt;")
        .replace('"', "&quot;")
}

/// The legend as SVG elements, in a group that carries its box and panel index, so that a
/// reader (or a test) can tell it from the data.
fn legend_svg(i: usize, lay: &PanelLayout) -> String {
    let Some([l, t, r, b]) = lay.legend_px else {
        return String::new();
    };
    let rows = (((b - t) - 2.0 * LEGEND_PAD) / LEGEND_ROW).round().max(1.0) as usize;
    let mut s = format!(
        "<g class=\"flexhex-legend\" data-panel=\"{i}\" data-box=\"{l:.1},{t:.1},{r:.1},{b:.1}\" data-placement=\"{}\">\n<rect x=\"{l:.1}\" y=\"{t:.1}\" width=\"{:.1}\" height=\"{:.1}\" fill=\"#FFFFFF\" fill-opacity=\"0.9\" stroke=\"#444444\" stroke-width=\"1\"/>\n",
        if lay.placement == Placement::Inside {
            "inside"
        } else {
            "outside"
        },
        r - l,
        b - t
    );
    let mut col_x = l + LEGEND_PAD;
    let mut col_w = 0.0f64;
    for (k, e) in lay.entries.iter().enumerate() {
        if k > 0 && k % rows == 0 {
            col_x += col_w + LEGEND_PAD;
            col_w = 0.0;
        }
        col_w = col_w.max(LEGEND_SAMPLE + 6.0 + text_width(&e.label));
        let y = t + LEGEND_PAD + LEGEND_ROW * ((k % rows) as f64 + 0.5);
        let (x0, x1) = (col_x, col_x + LEGEND_SAMPLE);
        let c = &e.color;
        match (e.style, e.members) {
            (_, 0) => s.push_str(&format!(
                "<rect x=\"{x0:.1}\" y=\"{:.1}\" width=\"{LEGEND_SAMPLE}\" height=\"10\" fill=\"{c}\" stroke=\"#999999\" stroke-width=\"0.5\"/>\n",
                y - 5.0
            )),
            (Style::Line, _) => s.push_str(&format!(
                "<line x1=\"{x0:.1}\" y1=\"{y:.1}\" x2=\"{x1:.1}\" y2=\"{y:.1}\" stroke=\"{c}\" stroke-width=\"2\"/>\n"
            )),
            (Style::Dashed, _) => s.push_str(&format!(
                "<line x1=\"{x0:.1}\" y1=\"{y:.1}\" x2=\"{x1:.1}\" y2=\"{y:.1}\" stroke=\"{c}\" stroke-width=\"2\" stroke-dasharray=\"6 4\"/>\n"
            )),
            (Style::Faint, _) => s.push_str(&format!(
                "<line x1=\"{x0:.1}\" y1=\"{y:.1}\" x2=\"{x1:.1}\" y2=\"{y:.1}\" stroke=\"{c}\" stroke-width=\"1\"/>\n"
            )),
            (Style::Markers, _) => {
                let xm = (x0 + x1) / 2.0;
                for xc in [xm - 6.0, xm + 6.0] {
                    s.push_str(&format!(
                        "<line x1=\"{:.1}\" y1=\"{:.1}\" x2=\"{:.1}\" y2=\"{:.1}\" stroke=\"{c}\" stroke-width=\"1\"/>\n<line x1=\"{:.1}\" y1=\"{:.1}\" x2=\"{:.1}\" y2=\"{:.1}\" stroke=\"{c}\" stroke-width=\"1\"/>\n",
                        xc - 3.0, y - 3.0, xc + 3.0, y + 3.0, xc - 3.0, y + 3.0, xc + 3.0, y - 3.0
                    ));
                }
            }
        }
        s.push_str(&format!(
            "<text x=\"{:.1}\" y=\"{y:.1}\" dominant-baseline=\"middle\" font-family=\"sans-serif\" font-size=\"{LEGEND_FONT}\" fill=\"#000000\">{}</text>\n",
            x1 + 6.0,
            xml_escape(&e.label)
        ));
    }
    s.push_str("</g>\n");
    s
}

/// The panel's mapping as an empty element, for readers that check the figure.
fn layout_svg(i: usize, lay: &PanelLayout) -> String {
    let [l, t, r, b] = lay.plot_px;
    format!(
        "<g class=\"flexhex-panel\" data-panel=\"{i}\" data-plot=\"{l:.1},{t:.1},{r:.1},{b:.1}\" data-x=\"{:e},{:e},{}\" data-y=\"{:e},{:e},{}\"/>\n",
        lay.x_range.0,
        lay.x_range.1,
        if lay.log_x { "log" } else { "lin" },
        lay.y_range.0,
        lay.y_range.1,
        if lay.log_y { "log" } else { "lin" },
    )
}

/// Write a figure of `panels` stacked vertically to an SVG file at `path` (atomically).
///
/// Every panel follows one style: log axes span whole decades, each axis has one tick
/// format, curves that coincide are drawn once with a label saying so, legend samples match
/// the series (line, dashed, crosses), and the legend sits in the first plot-area corner no
/// data crosses, or else right of the plot area ([`layout`] computes where).
///
/// # Errors
/// [`Error::Input`] when a series has x and y of different lengths; [`Error::Runtime`]
/// when drawing or writing fails.
pub fn write_svg(path: &Path, panels: &[Panel], width: u32, panel_height: u32) -> Result<()> {
    let svg = render_svg(path, panels, width, panel_height)?;
    crate::output::write_atomic(path, svg.as_bytes())
}

/// The SVG text [`write_svg`] writes (`path` names the figure in errors only).
///
/// # Errors
/// As [`write_svg`], without the writing.
pub fn render_svg(path: &Path, panels: &[Panel], width: u32, panel_height: u32) -> Result<String> {
    check(panels)?;
    register_font();
    let (w, ph) = (width.max(200), panel_height.max(100));
    let height = ph * (panels.len().max(1) as u32);
    let mut svg = String::new();
    let mut extra = String::new();
    {
        let root = SVGBackend::with_string(&mut svg, (w, height)).into_drawing_area();
        root.fill(&WHITE).map_err(draw_err(path))?;
        let areas = root.split_evenly((panels.len().max(1), 1));
        for (i, (panel, area)) in panels.iter().zip(areas.iter()).enumerate() {
            let (bx, by) = area.get_base_pixel();
            let (lay, drawn, chart_w) =
                layout_panel(panel, (f64::from(bx), f64::from(by)), area.dim_in_pixel())?;
            let (chart_area, _) = area.split_horizontally(chart_w);
            let (x0, x1) = lay.x_range;
            let (y0, y1) = lay.y_range;
            let fx = axis_fmt(lay.x_range, lay.log_x);
            let fy = axis_fmt(lay.y_range, lay.log_y);
            let a = &chart_area;
            match (panel.log_x, panel.log_y) {
                (false, false) => draw_panel(a, panel, &drawn, x0..x1, y0..y1, (fx, fy), path)?,
                (true, false) => draw_panel(
                    a,
                    panel,
                    &drawn,
                    (x0..x1).log_scale(),
                    y0..y1,
                    (fx, fy),
                    path,
                )?,
                (false, true) => draw_panel(
                    a,
                    panel,
                    &drawn,
                    x0..x1,
                    (y0..y1).log_scale(),
                    (fx, fy),
                    path,
                )?,
                (true, true) => draw_panel(
                    a,
                    panel,
                    &drawn,
                    (x0..x1).log_scale(),
                    (y0..y1).log_scale(),
                    (fx, fy),
                    path,
                )?,
            }
            extra.push_str(&layout_svg(i, &lay));
            extra.push_str(&legend_svg(i, &lay));
        }
        root.present().map_err(draw_err(path))?;
    }
    match svg.rfind("</svg>") {
        Some(k) => svg.insert_str(k, &extra),
        None => svg.push_str(&extra),
    }
    Ok(svg)
}

fn draw_panel<X, Y>(
    area: &DrawingArea<SVGBackend<'_>, plotters::coord::Shift>,
    panel: &Panel,
    drawn: &[Drawn],
    xr: X,
    yr: Y,
    (fx, fy): (TickFmt, TickFmt),
    path: &Path,
) -> Result<()>
where
    X: AsRangedCoord<Value = f64>,
    Y: AsRangedCoord<Value = f64>,
    X::CoordDescType: ValueFormatter<f64> + Ranged<ValueType = f64>,
    Y::CoordDescType: ValueFormatter<f64> + Ranged<ValueType = f64>,
{
    let mut chart = ChartBuilder::on(area)
        .caption(&panel.title, ("sans-serif", CAPTION_FONT))
        .margin(MARGIN)
        .x_label_area_size(X_LABEL_AREA)
        .y_label_area_size(Y_LABEL_AREA)
        .build_cartesian_2d(xr, yr)
        .map_err(draw_err(path))?;
    let xf = move |v: &f64| fmt_tick(*v, fx);
    let yf = move |v: &f64| fmt_tick(*v, fy);
    // Bands first, under the grid and the curves.
    {
        let (ylo, yhi) = {
            let r = chart.y_range();
            (r.start, r.end)
        };
        let (xlo, xhi) = {
            let r = chart.x_range();
            (r.start, r.end)
        };
        for b in &panel.bands {
            let (a0, a1) = (b.x0.max(xlo), b.x1.min(xhi));
            if !(a1 > a0) {
                continue;
            }
            let c = if b.masked {
                RGBColor(228, 228, 228)
            } else {
                RGBColor(220, 233, 247)
            };
            chart
                .draw_series(std::iter::once(Rectangle::new(
                    [(a0, ylo), (a1, yhi)],
                    c.filled(),
                )))
                .map_err(draw_err(path))?;
        }
    }
    chart
        .configure_mesh()
        .x_desc(panel.x_label.as_str())
        .y_desc(panel.y_label.as_str())
        .label_style(("sans-serif", 12))
        .axis_desc_style(("sans-serif", 14))
        .x_label_formatter(&xf)
        .y_label_formatter(&yf)
        .draw()
        .map_err(draw_err(path))?;
    for d in drawn {
        let color = d.color;
        for pts in d.runs.iter().cloned() {
            match d.style {
                Style::Line => chart
                    .draw_series(LineSeries::new(pts, color.stroke_width(2)))
                    .map_err(draw_err(path))?,
                Style::Faint => chart
                    .draw_series(LineSeries::new(pts, color.stroke_width(1)))
                    .map_err(draw_err(path))?,
                Style::Dashed => chart
                    .draw_series(DashedLineSeries::new(pts, 6, 4, color.stroke_width(2)))
                    .map_err(draw_err(path))?,
                Style::Markers => chart
                    .draw_series(
                        pts.into_iter()
                            .map(|p| Cross::new(p, 3, color.stroke_width(1))),
                    )
                    .map_err(draw_err(path))?,
            };
        }
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn tick_labels_are_short() {
        assert_eq!(tick_label(&0.0), "0");
        assert_eq!(tick_label(&0.0001), "1e-4");
        assert_eq!(tick_label(&2.5e-7), "2.5e-7");
        assert_eq!(tick_label(&0.002), "0.002");
        assert_eq!(tick_label(&17.5), "17.5");
        assert_eq!(tick_label(&20.0), "20");
        assert_eq!(tick_label(&1000.0), "1000");
        assert_eq!(tick_label(&-0.25), "-0.25");
        assert_eq!(tick_label(&1e6), "1e6");
    }

    #[test]
    fn log_ranges_are_whole_decades() {
        assert_eq!(range([2e-4, 3e-3].into_iter(), true), (1e-4, 1e-2));
        let (lo, hi) = range([2e-4, 3e-4].into_iter(), true);
        assert!((lo - 1e-4).abs() < 1e-18 && (hi - 1e-3).abs() < 1e-17);
    }

    #[test]
    fn writes_log_panels_with_text() {
        let dir = std::env::temp_dir().join(format!("flexhex-plot-{}", std::process::id()));
        let path = dir.join("bode.svg");
        let f: Vec<f64> = (1..200).map(|i| i as f64).collect();
        let mag: Vec<f64> = f
            .iter()
            .map(|x| -20.0 * (1.0 + x * x / 100.0).log10())
            .collect();
        let coh: Vec<f64> = f.iter().map(|_| 0.99).collect();
        let panels = [
            Panel {
                title: "magnitude".into(),
                x_label: "frequency (Hz)".into(),
                y_label: "dB".into(),
                log_x: true,
                series: vec![Series::line("y1", f.clone(), mag)],
                ..Default::default()
            },
            Panel {
                title: "coherence".into(),
                log_x: true,
                series: vec![Series {
                    label: "y1".into(),
                    x: f,
                    y: coh,
                    style: Style::Markers,
                }],
                ..Default::default()
            },
        ];
        write_svg(&path, &panels, 800, 300).unwrap();
        let s = std::fs::read_to_string(&path).unwrap();
        assert!(s.contains("<svg") && s.contains("frequency (Hz)"));
        std::fs::remove_dir_all(dir).unwrap();
    }

    #[test]
    fn mismatched_series_is_input_error() {
        let p = Panel {
            series: vec![Series::line("bad", vec![1.0, 2.0], vec![1.0])],
            ..Default::default()
        };
        let e = write_svg(Path::new("/nonexistent/x.svg"), &[p], 400, 300).unwrap_err();
        assert_eq!(e.exit_code(), 2);
        assert!(e.to_string().contains("2 x values and 1 y values"), "{e}");
    }
}
