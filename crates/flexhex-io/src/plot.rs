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

/// A short tick label: up to 4 significant digits, scientific notation outside
/// `[1e-3, 1e5)`, no trailing zeros.
fn tick_label(v: &f64) -> String {
    let a = v.abs();
    if a == 0.0 {
        return "0".into();
    }
    if !(1e-3..1e5).contains(&a) {
        let s = format!("{v:.3e}");
        return match s.split_once('e') {
            Some((m, e)) => {
                let m = m.trim_end_matches('0').trim_end_matches('.');
                format!("{m}e{e}")
            }
            None => s,
        };
    }
    let digits = (3 - a.log10().floor() as i32).clamp(0, 6) as usize;
    let s = format!("{v:.digits$}");
    if s.contains('.') {
        s.trim_end_matches('0').trim_end_matches('.').to_string()
    } else {
        s
    }
}

fn draw_err<E: std::fmt::Debug>(path: &Path) -> impl FnOnce(E) -> Error + '_ {
    move |e| Error::runtime(format!("cannot draw {}: {e:?}", path.display()))
}

/// Write a figure of `panels` stacked vertically to an SVG file at `path` (atomically).
///
/// # Errors
/// [`Error::Input`] when a series has x and y of different lengths; [`Error::Runtime`]
/// when drawing or writing fails.
pub fn write_svg(path: &Path, panels: &[Panel], width: u32, panel_height: u32) -> Result<()> {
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
    register_font();
    let height = panel_height.max(100) * (panels.len().max(1) as u32);
    let mut svg = String::new();
    {
        let root = SVGBackend::with_string(&mut svg, (width.max(200), height)).into_drawing_area();
        root.fill(&WHITE).map_err(draw_err(path))?;
        let areas = root.split_evenly((panels.len().max(1), 1));
        for (panel, area) in panels.iter().zip(areas.iter()) {
            let (x0, x1) = range(
                panel.series.iter().flat_map(|s| s.x.iter().copied()),
                panel.log_x,
            );
            let (y0, y1) = range(
                panel.series.iter().flat_map(|s| s.y.iter().copied()),
                panel.log_y,
            );
            match (panel.log_x, panel.log_y) {
                (false, false) => draw_panel(area, panel, x0..x1, y0..y1, path)?,
                (true, false) => draw_panel(area, panel, (x0..x1).log_scale(), y0..y1, path)?,
                (false, true) => draw_panel(area, panel, x0..x1, (y0..y1).log_scale(), path)?,
                (true, true) => draw_panel(
                    area,
                    panel,
                    (x0..x1).log_scale(),
                    (y0..y1).log_scale(),
                    path,
                )?,
            }
        }
        root.present().map_err(draw_err(path))?;
    }
    crate::output::write_atomic(path, svg.as_bytes())
}

fn draw_panel<X, Y>(
    area: &DrawingArea<SVGBackend<'_>, plotters::coord::Shift>,
    panel: &Panel,
    xr: X,
    yr: Y,
    path: &Path,
) -> Result<()>
where
    X: AsRangedCoord<Value = f64>,
    Y: AsRangedCoord<Value = f64>,
    X::CoordDescType: ValueFormatter<f64> + Ranged<ValueType = f64>,
    Y::CoordDescType: ValueFormatter<f64> + Ranged<ValueType = f64>,
{
    let mut chart = ChartBuilder::on(area)
        .caption(&panel.title, ("sans-serif", 18))
        .margin(10)
        .x_label_area_size(40)
        .y_label_area_size(70)
        .build_cartesian_2d(xr, yr)
        .map_err(draw_err(path))?;
    chart
        .configure_mesh()
        .x_desc(panel.x_label.as_str())
        .y_desc(panel.y_label.as_str())
        .label_style(("sans-serif", 12))
        .axis_desc_style(("sans-serif", 14))
        .x_label_formatter(&tick_label)
        .y_label_formatter(&tick_label)
        .draw()
        .map_err(draw_err(path))?;
    let finite = |s: &Series| -> Vec<(f64, f64)> {
        s.x.iter()
            .zip(&s.y)
            .filter(|(x, y)| {
                x.is_finite()
                    && y.is_finite()
                    && (!panel.log_x || **x > 0.0)
                    && (!panel.log_y || **y > 0.0)
            })
            .map(|(x, y)| (*x, *y))
            .collect()
    };
    for (i, s) in panel.series.iter().enumerate() {
        let color = PALETTE[i % PALETTE.len()];
        let pts = finite(s);
        let legend_color = color;
        match s.style {
            Style::Line => chart
                .draw_series(LineSeries::new(pts, color.stroke_width(2)))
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
        }
        .label(s.label.as_str())
        .legend(move |(x, y)| {
            PathElement::new(vec![(x, y), (x + 16, y)], legend_color.stroke_width(2))
        });
    }
    if panel.series.iter().any(|s| !s.label.is_empty()) {
        chart
            .configure_series_labels()
            .background_style(WHITE.mix(0.85))
            .border_style(BLACK)
            .label_font(("sans-serif", 12))
            .position(SeriesLabelPosition::UpperRight)
            .draw()
            .map_err(draw_err(path))?;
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
