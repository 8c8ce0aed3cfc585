//! Curves and markers against a parameter, e.g. mean speed against frequency.

use std::path::{Path, PathBuf};

use plotters::coord::ranged1d::{AsRangedCoord, ValueFormatter};
use plotters::coord::Shift;
use plotters::prelude::*;

use crate::{both, msg, padded, Figure, PlotError, COLOURS};

/// How a curve is drawn.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Style {
    Line,
    Markers,
    /// A thin dashed line, for a reference (closed form) under the data.
    Reference,
}

/// One curve of an [`xy`] plot.
pub struct Curve<'a> {
    pub label: String,
    pub x: &'a [f64],
    pub y: &'a [f64],
    pub style: Style,
}

/// Linear or logarithmic axes.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct Scale {
    pub log_x: bool,
    pub log_y: bool,
}

struct Xy<'a> {
    title: &'a str,
    x_label: &'a str,
    y_label: &'a str,
    curves: &'a [Curve<'a>],
    scale: Scale,
}

/// Range of the positive values, widened by 5 % on a log scale.
fn log_range(values: impl Iterator<Item = f64>) -> Result<std::ops::Range<f64>, String> {
    let (lo, hi) = values
        .filter(|v| *v > 0.0 && v.is_finite())
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), v| (a.min(v), b.max(v)));
    if !(lo.is_finite() && hi > lo) {
        return Err("a log axis needs positive, distinct values".into());
    }
    Ok(lo / 1.2..hi * 1.2)
}

impl Xy<'_> {
    fn chart<DB: DrawingBackend, X, Y>(&self, root: &DrawingArea<DB, Shift>, x: X, y: Y) -> Result<(), String>
    where
        X: AsRangedCoord<Value = f64>,
        X::CoordDescType: ValueFormatter<f64>,
        Y: AsRangedCoord<Value = f64>,
        Y::CoordDescType: ValueFormatter<f64>,
    {
        let mut chart = ChartBuilder::on(root)
            .caption(self.title, ("sans-serif", 24))
            .margin(16)
            .x_label_area_size(48)
            .y_label_area_size(84)
            .build_cartesian_2d(x, y)
            .map_err(msg)?;
        // Log axes label their decades as 1e-9, 1e-8, ... (plotters prints the raw float).
        let decade = |v: &f64| format!("{v:.0e}");
        let mut mesh = chart.configure_mesh();
        if self.scale.log_x {
            mesh.x_label_formatter(&decade);
        }
        if self.scale.log_y {
            mesh.y_label_formatter(&decade);
        }
        mesh.x_desc(self.x_label)
            .y_desc(self.y_label)
            .label_style(("sans-serif", 16))
            .axis_desc_style(("sans-serif", 18))
            .light_line_style(RGBColor(240, 240, 240))
            .bold_line_style(RGBColor(210, 210, 210))
            .draw()
            .map_err(msg)?;
        for (i, c) in self.curves.iter().enumerate() {
            let colour = COLOURS[i % COLOURS.len()];
            let pts: Vec<(f64, f64)> =
                c.x.iter()
                    .copied()
                    .zip(c.y.iter().copied())
                    .filter(|(x, y)| x.is_finite() && y.is_finite())
                    .collect();
            let anno = match c.style {
                Style::Line => {
                    chart.draw_series(LineSeries::new(pts, colour.stroke_width(2))).map_err(msg)?
                }
                Style::Markers => chart
                    .draw_series(pts.into_iter().map(|p| Circle::new(p, 3, colour.filled())))
                    .map_err(msg)?,
                Style::Reference => chart
                    .draw_series(DashedLineSeries::new(pts, 8, 5, BLACK.mix(0.7).stroke_width(1)))
                    .map_err(msg)?,
            };
            let legend_colour = if c.style == Style::Reference { BLACK.mix(0.7) } else { colour.to_rgba() };
            anno.label(c.label.clone()).legend(move |(x, y)| {
                PathElement::new(vec![(x, y), (x + 22, y)], legend_colour.stroke_width(2))
            });
        }
        chart
            .configure_series_labels()
            .position(SeriesLabelPosition::UpperLeft)
            .label_font(("sans-serif", 16))
            .background_style(WHITE.mix(0.85))
            .border_style(RGBColor(150, 150, 150))
            .draw()
            .map_err(msg)
    }
}

impl Figure for Xy<'_> {
    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> Result<(), String> {
        let xs = || self.curves.iter().flat_map(|c| c.x.iter().copied());
        let ys = || self.curves.iter().flat_map(|c| c.y.iter().copied());
        match (self.scale.log_x, self.scale.log_y) {
            (false, false) => self.chart(root, padded(xs()), padded(ys())),
            (true, false) => self.chart(root, log_range(xs())?.log_scale(), padded(ys())),
            (false, true) => self.chart(root, padded(xs()), log_range(ys())?.log_scale()),
            (true, true) => self.chart(root, log_range(xs())?.log_scale(), log_range(ys())?.log_scale()),
        }
    }
}

/// Writes `STEM.png` and `STEM.svg`: `curves` against a common x axis.
pub fn xy(
    stem: &Path,
    title: &str,
    x_label: &str,
    y_label: &str,
    curves: &[Curve],
    scale: Scale,
) -> Result<Vec<PathBuf>, PlotError> {
    both(stem, (1100, 700), &Xy { title, x_label, y_label, curves, scale })
}
