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

struct Xy<'a> {
    title: &'a str,
    x_label: &'a str,
    y_label: &'a str,
    curves: &'a [Curve<'a>],
    log_x: bool,
}

impl Xy<'_> {
    fn chart<DB: DrawingBackend, X>(&self, root: &DrawingArea<DB, Shift>, x: X) -> Result<(), String>
    where
        X: AsRangedCoord<Value = f64>,
        X::CoordDescType: ValueFormatter<f64>,
    {
        let y = padded(self.curves.iter().flat_map(|c| c.y.iter().copied()));
        let mut chart = ChartBuilder::on(root)
            .caption(self.title, ("sans-serif", 24))
            .margin(16)
            .x_label_area_size(48)
            .y_label_area_size(84)
            .build_cartesian_2d(x, y)
            .map_err(msg)?;
        chart
            .configure_mesh()
            .x_desc(self.x_label)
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
        if self.log_x {
            let lo = xs().filter(|v| *v > 0.0).fold(f64::INFINITY, f64::min);
            let hi = xs().fold(f64::NEG_INFINITY, f64::max);
            if !(lo.is_finite() && hi > lo) {
                return Err("log axis needs positive, distinct x values".into());
            }
            self.chart(root, (lo / 1.05..hi * 1.05).log_scale())
        } else {
            self.chart(root, padded(xs()))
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
    log_x: bool,
) -> Result<Vec<PathBuf>, PlotError> {
    both(stem, (1100, 700), &Xy { title, x_label, y_label, curves, log_x })
}
