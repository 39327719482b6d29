//! SVG line charts (pure Rust, no system fonts): the paper's figure types.
//!
//! Functions take plain data — slices of `(x, y)` points — and return the SVG document as a
//! `String`; no file I/O here. Text (title, axis descriptions, tick labels, legend) is emitted as
//! SVG `<text>` elements in `sans-serif`, rendered by whatever reads the file, so nothing needs
//! fonts at build or run time. Output is deterministic: the same input gives the same bytes.
//! Non-finite points are skipped.

pub mod map;

use plotters::coord::types::RangedCoordf64;
use plotters::coord::Shift;
use plotters::element::DashedPathElement;
use plotters::prelude::*;
use plotters::style::full_palette::{GREEN_700, ORANGE_700, PURPLE};
use thiserror::Error;

/// The drawing backend refused something (reported as text; cannot happen for finite data into a
/// string, but is not assumed away).
#[derive(Debug, Clone, PartialEq, Error)]
#[error("plot failed: {0}")]
pub struct PlotError(String);

fn err<E: std::fmt::Display>(e: E) -> PlotError {
    PlotError(e.to_string())
}

/// One line of a chart.
#[derive(Debug, Clone, Copy)]
pub struct Series<'a> {
    /// Legend entry (empty: not in the legend).
    pub label: &'a str,
    /// The points, in drawing order.
    pub points: &'a [(f64, f64)],
    /// Dashed (e.g. a reference) instead of solid.
    pub dashed: bool,
    /// Index into the palette blue, red, green, black, orange, purple (wraps around).
    pub color: usize,
}

/// One chart: title, axis descriptions and lines.
#[derive(Debug, Clone)]
pub struct Chart<'a> {
    /// Caption above the plot.
    pub title: &'a str,
    /// Description of the x axis.
    pub x_label: &'a str,
    /// Description of the y axis.
    pub y_label: &'a str,
    /// The lines.
    pub series: Vec<Series<'a>>,
}

const PALETTE: [RGBColor; 6] = [BLUE, RED, GREEN_700, BLACK, ORANGE_700, PURPLE];

/// Width and height of a single chart in pixels.
pub const CHART_SIZE: (u32, u32) = (800, 500);

fn finite(p: &(f64, f64)) -> bool {
    p.0.is_finite() && p.1.is_finite()
}

/// A padded range covering `lo..hi`; a degenerate range is widened around its value.
fn padded(lo: f64, hi: f64) -> (f64, f64) {
    if !(lo.is_finite() && hi.is_finite()) {
        return (0.0, 1.0);
    }
    let span = hi - lo;
    let scale = lo.abs().max(hi.abs());
    if span <= 1e-12 * scale || span == 0.0 {
        let d = if scale > 0.0 { 0.1 * scale } else { 1.0 };
        return (lo - d, hi + d);
    }
    (lo - 0.05 * span, hi + 0.05 * span)
}

/// Tick label: plain decimals for moderate magnitudes, scientific otherwise.
fn tick(v: f64, span: f64) -> String {
    let mag = span.abs();
    if v == 0.0 || v.abs() < 1e-9 * mag {
        return "0".to_string();
    }
    if !(1e-3..1e5).contains(&mag) {
        return format!("{v:.2e}");
    }
    let decimals = (2.0 - mag.log10().floor()).clamp(0.0, 6.0) as usize;
    format!("{v:.decimals$}")
}

/// The chart type every figure draws on: `f64` axes.
type Frame<'a, 'b> = ChartContext<'a, SVGBackend<'b>, Cartesian2d<RangedCoordf64, RangedCoordf64>>;

/// Axes of every figure (line charts and maps): caption, axis descriptions, tick labels with
/// digits for the span, a light mesh. `text` is `[title, x label, y label]`.
fn framed<'a, 'b>(
    area: &'a DrawingArea<SVGBackend<'b>, Shift>,
    text: [&str; 3],
    (x0, x1): (f64, f64),
    (y0, y1): (f64, f64),
) -> Result<Frame<'a, 'b>, PlotError> {
    let (xs, ys) = (x1 - x0, y1 - y0);
    let mut chart = ChartBuilder::on(area)
        .caption(text[0], ("sans-serif", 20))
        .margin(12)
        .x_label_area_size(45)
        .y_label_area_size(80)
        .build_cartesian_2d(x0..x1, y0..y1)
        .map_err(err)?;
    chart
        .configure_mesh()
        .x_desc(text[1])
        .y_desc(text[2])
        .x_label_formatter(&|v| tick(*v, xs))
        .y_label_formatter(&|v| tick(*v, ys))
        .label_style(("sans-serif", 13))
        .axis_desc_style(("sans-serif", 15))
        .light_line_style(WHITE.mix(0.0))
        .bold_line_style(BLACK.mix(0.12))
        .draw()
        .map_err(err)?;
    Ok(chart)
}

fn draw_chart(area: &DrawingArea<SVGBackend<'_>, Shift>, c: &Chart<'_>) -> Result<(), PlotError> {
    let (mut x0, mut x1, mut y0, mut y1) = (
        f64::INFINITY,
        f64::NEG_INFINITY,
        f64::INFINITY,
        f64::NEG_INFINITY,
    );
    for s in &c.series {
        for p in s.points.iter().filter(|p| finite(p)) {
            x0 = x0.min(p.0);
            x1 = x1.max(p.0);
            y0 = y0.min(p.1);
            y1 = y1.max(p.1);
        }
    }
    let (x0, x1) = padded(x0, x1);
    let (y0, mut y1) = padded(y0, y1);
    // Headroom above the data for the legend box (upper right), 6% of the span per entry.
    let entries = c.series.iter().filter(|s| !s.label.is_empty()).count();
    y1 += (y1 - y0) * 0.06 * entries as f64;
    let mut chart = framed(area, [c.title, c.x_label, c.y_label], (x0, x1), (y0, y1))?;
    let mut any_label = false;
    for s in &c.series {
        let color = PALETTE[s.color % PALETTE.len()];
        let style = ShapeStyle {
            color: color.to_rgba(),
            filled: false,
            stroke_width: 2,
        };
        let pts = s.points.iter().copied().filter(finite);
        let anno = if s.dashed {
            chart
                .draw_series(DashedLineSeries::new(pts, 8, 5, style))
                .map_err(err)?
        } else {
            chart
                .draw_series(LineSeries::new(pts, style))
                .map_err(err)?
        };
        if !s.label.is_empty() {
            any_label = true;
            let dashed = s.dashed;
            anno.label(s.label).legend(move |(x, y)| {
                let pts = vec![(x, y), (x + 24, y)];
                if dashed {
                    DashedPathElement::new(pts, 6, 4, style).into_dyn()
                } else {
                    PathElement::new(pts, style).into_dyn()
                }
            });
        }
    }
    if any_label {
        chart
            .configure_series_labels()
            .label_font(("sans-serif", 14))
            .background_style(WHITE.mix(0.85))
            .border_style(BLACK.mix(0.5))
            .position(SeriesLabelPosition::UpperRight)
            .draw()
            .map_err(err)?;
    }
    Ok(())
}

/// Renders one chart ([`CHART_SIZE`]) to an SVG document.
pub fn render(chart: &Chart<'_>) -> Result<String, PlotError> {
    render_grid(std::slice::from_ref(chart), 1)
}

/// Renders several charts in a grid with `cols` columns (rows as needed), each
/// [`CHART_SIZE`], into one SVG document.
pub fn render_grid(charts: &[Chart<'_>], cols: usize) -> Result<String, PlotError> {
    let cols = cols.clamp(1, charts.len().max(1));
    let rows = charts.len().div_ceil(cols).max(1);
    let mut buf = String::new();
    {
        let size = (CHART_SIZE.0 * cols as u32, CHART_SIZE.1 * rows as u32);
        let root = SVGBackend::with_string(&mut buf, size).into_drawing_area();
        root.fill(&WHITE).map_err(err)?;
        let areas = root.split_evenly((rows, cols));
        for (area, c) in areas.iter().zip(charts) {
            draw_chart(area, c)?;
        }
        root.present().map_err(err)?;
    }
    Ok(buf)
}

/// The paper's x–y figure: robot path solid, reference path dashed, in one chart.
pub fn xy_paths(
    title: &str,
    robot: &[(f64, f64)],
    reference: &[(f64, f64)],
) -> Result<String, PlotError> {
    render(&xy_chart(title, robot, reference))
}

/// The chart of [`xy_paths`] (for [`render_grid`]).
pub fn xy_chart<'a>(
    title: &'a str,
    robot: &'a [(f64, f64)],
    reference: &'a [(f64, f64)],
) -> Chart<'a> {
    Chart {
        title,
        x_label: "x (m)",
        y_label: "y (m)",
        series: vec![
            Series {
                label: "reference",
                points: reference,
                dashed: true,
                color: 3,
            },
            Series {
                label: "robot",
                points: robot,
                dashed: false,
                color: 0,
            },
        ],
    }
}

/// A chart of several labelled time series `(t, value)`, solid, in palette order.
pub fn time_chart<'a>(
    title: &'a str,
    y_label: &'a str,
    series: &[(&'a str, &'a [(f64, f64)])],
) -> Chart<'a> {
    Chart {
        title,
        x_label: "t (s)",
        y_label,
        series: series
            .iter()
            .enumerate()
            .map(|(i, (label, points))| Series {
                label,
                points,
                dashed: false,
                color: i,
            })
            .collect(),
    }
}

/// [`time_chart`] rendered.
pub fn time_series(
    title: &str,
    y_label: &str,
    series: &[(&str, &[(f64, f64)])],
) -> Result<String, PlotError> {
    render(&time_chart(title, y_label, series))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn circle(n: usize) -> Vec<(f64, f64)> {
        (0..n)
            .map(|i| {
                let a = i as f64 / n as f64 * std::f64::consts::TAU;
                (a.cos(), a.sin())
            })
            .collect()
    }

    fn polyline_point_counts(svg: &str) -> Vec<usize> {
        svg.split("<polyline")
            .skip(1)
            .map(|p| {
                let start = p.find("points=\"").unwrap() + 8;
                let end = start + p[start..].find('"').unwrap();
                p[start..end].split_whitespace().count()
            })
            .collect()
    }

    fn text_elements(svg: &str) -> Vec<String> {
        svg.split("<text")
            .skip(1)
            .map(|p| {
                let start = p.find('>').unwrap() + 1;
                let end = p.find("</text>").unwrap();
                p[start..end].trim().to_string()
            })
            .collect()
    }

    #[test]
    fn deterministic_with_text_labels_and_legend() {
        let robot = circle(100);
        let reference: Vec<(f64, f64)> = robot.iter().map(|p| (1.1 * p.0, 1.1 * p.1)).collect();
        let a = xy_paths("Simulation II: x, y", &robot, &reference).unwrap();
        let b = xy_paths("Simulation II: x, y", &robot, &reference).unwrap();
        assert_eq!(a, b);
        assert!(a.starts_with("<svg"));
        let texts = text_elements(&a);
        for text in [
            "Simulation II: x, y",
            "x (m)",
            "y (m)",
            "robot",
            "reference",
        ] {
            assert!(
                texts.iter().any(|t| t == text),
                "missing <text>{text}</text> in {texts:?}"
            );
        }
        assert!(texts.len() >= 10, "tick labels are <text> elements too");
    }

    #[test]
    fn polyline_has_every_point() {
        let pts: Vec<(f64, f64)> = (0..257)
            .map(|i| (i as f64, (i as f64 * 0.1).sin()))
            .collect();
        let mut with_nan = pts.clone();
        with_nan.push((300.0, f64::NAN));
        let svg = time_series("e1", "e1 (m)", &[("I", &with_nan)]).unwrap();
        // The data line is the polyline with 257 points (NaN skipped); the legend line has 2.
        let counts = polyline_point_counts(&svg);
        assert!(counts.contains(&257), "{counts:?}");
        assert!(!counts.iter().any(|&c| c > 257));
    }

    #[test]
    fn grid_and_tiny_values() {
        let tiny: Vec<(f64, f64)> = (0..50).map(|i| (i as f64, 1e-22 * i as f64)).collect();
        let flat: Vec<(f64, f64)> = (0..50).map(|i| (i as f64, -3e-3)).collect();
        let c1 = time_chart("tiny", "e1 (m)", &[("I", &tiny)]);
        let c2 = time_chart("flat", "e1 (m)", &[("II", &flat)]);
        let svg = render_grid(&[c1, c2], 2).unwrap();
        assert!(svg.contains("width=\"1600\"") && svg.contains("height=\"500\""));
        assert!(
            svg.contains("e-2"),
            "scientific tick labels for tiny ranges"
        );
        assert_eq!(tick(0.25, 1.0), "0.25");
        assert_eq!(tick(123.0, 800.0), "123");
        assert_eq!(tick(-0.0884, 0.09), "-0.0884");
    }

    #[test]
    fn dashed_reference_is_drawn_in_pieces() {
        let line: Vec<(f64, f64)> = (0..10).map(|i| (i as f64, i as f64)).collect();
        let svg = xy_paths("t", &line, &line).unwrap();
        // Solid robot: one polyline of 10 points; dashed reference: many short pieces.
        let counts = polyline_point_counts(&svg);
        assert!(counts.contains(&10));
        assert!(
            counts.iter().filter(|&&c| c == 2).count() > 20,
            "{counts:?}"
        );
    }
}
