//! Maps: a plane coloured by class (cells on a grid), curves over it and labelled points —
//! the stability map over `(v_ref, σ)` and the admissibility frontiers over `(M_v, M_σ)`.
//! Same conventions as the line charts of the parent module: plain data in, an SVG string
//! out, deterministic bytes, text as `<text>` elements, non-finite points skipped.

use plotters::element::DashedPathElement;
use plotters::prelude::*;

use super::{err, framed, padded, PlotError, Series, CHART_SIZE, PALETTE};

/// A grid of cells, each of one class; cell `(i, j)` is centred at `(xs[i], ys[j])` and reaches
/// half-way to its neighbours.
#[derive(Debug, Clone, Copy)]
pub struct Cells<'a> {
    /// Column centres, increasing.
    pub xs: &'a [f64],
    /// Row centres, increasing.
    pub ys: &'a [f64],
    /// Class of cell `(i, j)` at index `i·ys.len() + j` (x slowest); an index past the end of
    /// `classes` leaves the cell blank.
    pub class: &'a [usize],
    /// Legend text and fill colour (RGB) of each class.
    pub classes: &'a [(&'a str, (u8, u8, u8))],
}

/// A labelled point.
#[derive(Debug, Clone, Copy)]
pub struct Marker<'a> {
    /// Position.
    pub x: f64,
    /// Position.
    pub y: f64,
    /// Text next to it.
    pub label: &'a str,
}

/// One map.
#[derive(Debug, Clone)]
pub struct MapChart<'a> {
    /// Caption.
    pub title: &'a str,
    /// Description of the x axis.
    pub x_label: &'a str,
    /// Description of the y axis.
    pub y_label: &'a str,
    /// The coloured cells, if any.
    pub cells: Option<Cells<'a>>,
    /// Curves over them.
    pub series: Vec<Series<'a>>,
    /// Labelled points (drawn as black circles).
    pub markers: Vec<Marker<'a>>,
}

/// The edges of cells centred at `c` (midpoints, the ends extended by half a spacing).
fn edges(c: &[f64]) -> Vec<f64> {
    let n = c.len();
    if n == 0 {
        return Vec::new();
    }
    if n == 1 {
        return vec![c[0] - 0.5, c[0] + 0.5];
    }
    let mut e = Vec::with_capacity(n + 1);
    e.push(c[0] - 0.5 * (c[1] - c[0]));
    for w in c.windows(2) {
        e.push(0.5 * (w[0] + w[1]));
    }
    e.push(c[n - 1] + 0.5 * (c[n - 1] - c[n - 2]));
    e
}

/// Renders `map` ([`CHART_SIZE`]) to an SVG document.
pub fn render_map(map: &MapChart<'_>) -> Result<String, PlotError> {
    let (mut x0, mut x1, mut y0, mut y1) = (
        f64::INFINITY,
        f64::NEG_INFINITY,
        f64::INFINITY,
        f64::NEG_INFINITY,
    );
    let mut grow = |x: f64, y: f64| {
        if x.is_finite() && y.is_finite() {
            x0 = x0.min(x);
            x1 = x1.max(x);
            y0 = y0.min(y);
            y1 = y1.max(y);
        }
    };
    let (xe, ye) = match &map.cells {
        Some(c) => (edges(c.xs), edges(c.ys)),
        None => (Vec::new(), Vec::new()),
    };
    for (x, y) in xe.iter().zip(ye.iter()) {
        grow(*x, *y);
    }
    if let (Some(a), Some(b)) = (xe.last(), ye.last()) {
        grow(*a, *b);
    }
    for s in &map.series {
        for p in s.points {
            grow(p.0, p.1);
        }
    }
    for m in &map.markers {
        grow(m.x, m.y);
    }
    let (x0, x1) = if map.cells.is_some() {
        (x0, x1)
    } else {
        padded(x0, x1)
    };
    let (y0, y1) = if map.cells.is_some() {
        (y0, y1)
    } else {
        padded(y0, y1)
    };
    let (x0, x1) = if x1 > x0 { (x0, x1) } else { padded(x0, x1) };
    let (y0, y1) = if y1 > y0 { (y0, y1) } else { padded(y0, y1) };
    let mut buf = String::new();
    {
        let root = SVGBackend::with_string(&mut buf, CHART_SIZE).into_drawing_area();
        root.fill(&WHITE).map_err(err)?;
        let mut chart = framed(
            &root,
            [map.title, map.x_label, map.y_label],
            (x0, x1),
            (y0, y1),
        )?;
        let mut any_label = false;
        if let Some(c) = &map.cells {
            // one rectangle per run of equal class along a column
            let ny = c.ys.len();
            for (k, (name, rgb)) in c.classes.iter().enumerate() {
                let color = RGBColor(rgb.0, rgb.1, rgb.2);
                let mut rects = Vec::new();
                for i in 0..c.xs.len() {
                    let mut j = 0;
                    while j < ny {
                        if c.class.get(i * ny + j) != Some(&k) {
                            j += 1;
                            continue;
                        }
                        let start = j;
                        while j < ny && c.class.get(i * ny + j) == Some(&k) {
                            j += 1;
                        }
                        rects.push(Rectangle::new(
                            [(xe[i], ye[start]), (xe[i + 1], ye[j])],
                            color.filled(),
                        ));
                    }
                }
                if rects.is_empty() {
                    continue;
                }
                let anno = chart.draw_series(rects).map_err(err)?;
                if !name.is_empty() {
                    any_label = true;
                    anno.label(*name).legend(move |(x, y)| {
                        Rectangle::new([(x, y - 5), (x + 14, y + 5)], color.filled())
                    });
                }
            }
        }
        for s in &map.series {
            let color = PALETTE[s.color % PALETTE.len()];
            let style = ShapeStyle {
                color: color.to_rgba(),
                filled: false,
                stroke_width: 2,
            };
            let pts = s
                .points
                .iter()
                .copied()
                .filter(|p| p.0.is_finite() && p.1.is_finite());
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
        for m in map
            .markers
            .iter()
            .filter(|m| m.x.is_finite() && m.y.is_finite())
        {
            let dot = EmptyElement::at((m.x, m.y))
                + Circle::new((0, 0), 4, BLACK.filled())
                + Text::new(
                    m.label.to_string(),
                    (6, -16),
                    ("sans-serif", 14).into_font().color(&BLACK),
                );
            chart.draw_series(std::iter::once(dot)).map_err(err)?;
        }
        if any_label {
            chart
                .configure_series_labels()
                .label_font(("sans-serif", 14))
                .background_style(WHITE.mix(0.85))
                .border_style(BLACK.mix(0.5))
                .position(SeriesLabelPosition::UpperLeft)
                .draw()
                .map_err(err)?;
        }
        root.present().map_err(err)?;
    }
    Ok(buf)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn texts(svg: &str) -> Vec<String> {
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
    fn cells_merge_into_runs_and_markers_are_labelled() {
        let xs = [0.0, 1.0, 2.0];
        let ys = [0.0, 0.5, 1.0, 1.5];
        // column 0: a a b b, column 1: a b b b, column 2: blank a a a
        let class = [0, 0, 1, 1, 0, 1, 1, 1, 9, 0, 0, 0];
        let classes = [("stable", (200, 230, 200)), ("unstable", (240, 200, 200))];
        let curve = [(0.0, 0.7), (2.0, 0.2)];
        let map = MapChart {
            title: "map",
            x_label: "v_ref (m/s)",
            y_label: "sigma",
            cells: Some(Cells {
                xs: &xs,
                ys: &ys,
                class: &class,
                classes: &classes,
            }),
            series: vec![Series {
                label: "Hopf",
                points: &curve,
                dashed: false,
                color: 3,
            }],
            markers: vec![Marker {
                x: 1.0,
                y: 0.5,
                label: "III",
            }],
        };
        let a = render_map(&map).unwrap();
        assert_eq!(a, render_map(&map).unwrap());
        // runs: col 0 two, col 1 two, col 2 one, plus two legend swatches
        let filled = a.matches("<rect").count();
        assert_eq!(
            filled,
            1 + 5 + 2 + 2,
            "background, runs, swatches, legend fill and border"
        );
        let t = texts(&a);
        for want in [
            "map",
            "v_ref (m/s)",
            "sigma",
            "stable",
            "unstable",
            "Hopf",
            "III",
        ] {
            assert!(t.iter().any(|x| x == want), "missing {want} in {t:?}");
        }
        assert_eq!(edges(&[0.0, 1.0, 3.0]), vec![-0.5, 0.5, 2.0, 4.0]);
    }
}
