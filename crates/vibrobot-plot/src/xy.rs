//! Curves and markers against a parameter, e.g. mean speed against frequency, in one panel
//! or several stacked over a common x axis. Each panel's legend sits in a band above it.

use std::path::{Path, PathBuf};

use plotters::coord::ranged1d::{AsRangedCoord, ValueFormatter};
use plotters::coord::Shift;
use plotters::prelude::*;

use crate::{
    both, legend, msg, padded, tick, Entry, Figure, PlotError, COLOURS, GRID_MAJOR, GRID_MINOR, LEGEND_BAND,
    MINOR_LINES,
};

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

/// One panel of a [`stacked_xy`] figure: its y axis and the curves drawn against it.
pub struct Axes<'a> {
    pub y_label: &'a str,
    pub curves: &'a [Curve<'a>],
}

struct Xy<'a> {
    title: &'a str,
    x_label: &'a str,
    panels: &'a [Axes<'a>],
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

/// Tick labels: decades on a log axis, the decimals the spacing needs on a linear one.
fn labeller(log: bool, span: f64) -> impl Fn(&f64) -> String {
    // plotters prints a log axis's raw floats; label its decades as 1e-9, 1e-8, ...
    move |v: &f64| if log { format!("{v:.0e}") } else { tick(*v, span) }
}

impl Xy<'_> {
    /// Draws panel `axes` on `area`; its curves take colours from `first_colour` on.
    fn panel<DB: DrawingBackend, X, Y>(
        &self,
        area: &DrawingArea<DB, Shift>,
        axes: &Axes,
        first_colour: usize,
        x: X,
        y: Y,
    ) -> Result<(), String>
    where
        X: AsRangedCoord<Value = f64>,
        X::CoordDescType: ValueFormatter<f64>,
        Y: AsRangedCoord<Value = f64>,
        Y::CoordDescType: ValueFormatter<f64>,
    {
        // References are grey; the data series take the next colours, figure-wide. Curves with
        // the same label and style are pieces of one series: one colour, one legend entry.
        let mut next = first_colour;
        let mut colours: Vec<RGBAColor> = Vec::with_capacity(axes.curves.len());
        for (i, c) in axes.curves.iter().enumerate() {
            let earlier = axes.curves[..i].iter().position(|o| o.label == c.label && o.style == c.style);
            colours.push(match (earlier, c.style) {
                (Some(j), _) => colours[j],
                (None, Style::Reference) => BLACK.mix(0.7),
                (None, _) => {
                    next += 1;
                    COLOURS[(next - 1) % COLOURS.len()].to_rgba()
                }
            });
        }
        let colour = |i: usize| colours[i];
        let entries: Vec<Entry> = axes
            .curves
            .iter()
            .enumerate()
            .filter(|(i, c)| !axes.curves[..*i].iter().any(|o| o.label == c.label && o.style == c.style))
            .map(|(i, c)| Entry { label: &c.label, style: c.style, colour: colour(i) })
            .collect();
        let (band, area) = area.split_vertically(LEGEND_BAND);
        legend(&band, &entries)?;
        let mut chart = ChartBuilder::on(&area)
            .margin(16)
            .margin_top(6)
            .x_label_area_size(48)
            .y_label_area_size(84)
            .build_cartesian_2d(x, y)
            .map_err(msg)?;
        let (xr, yr) = (chart.x_range(), chart.y_range());
        let x_labels = labeller(self.scale.log_x, xr.end - xr.start);
        let y_labels = labeller(self.scale.log_y, yr.end - yr.start);
        chart
            .configure_mesh()
            .x_desc(self.x_label)
            .y_desc(axes.y_label)
            .x_label_formatter(&x_labels)
            .y_label_formatter(&y_labels)
            .label_style(("sans-serif", 16))
            .axis_desc_style(("sans-serif", 18))
            .light_line_style(GRID_MINOR)
            .x_max_light_lines(MINOR_LINES)
            .y_max_light_lines(MINOR_LINES)
            .bold_line_style(GRID_MAJOR)
            .draw()
            .map_err(msg)?;
        for (i, c) in axes.curves.iter().enumerate() {
            let pts: Vec<(f64, f64)> =
                c.x.iter()
                    .copied()
                    .zip(c.y.iter().copied())
                    .filter(|(x, y)| x.is_finite() && y.is_finite())
                    .collect();
            match c.style {
                Style::Line => chart.draw_series(LineSeries::new(pts, colour(i).stroke_width(2))),
                Style::Markers => {
                    chart.draw_series(pts.into_iter().map(|p| Circle::new(p, 4, colour(i).filled())))
                }
                Style::Reference => {
                    chart.draw_series(DashedLineSeries::new(pts, 8, 5, colour(i).stroke_width(1)))
                }
            }
            .map_err(msg)?;
        }
        Ok(())
    }
}

impl Figure for Xy<'_> {
    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> Result<(), String> {
        let root = root.titled(self.title, ("sans-serif", 24)).map_err(msg)?;
        let areas = root.split_evenly((self.panels.len().max(1), 1));
        let xs = || self.panels.iter().flat_map(|a| a.curves.iter().flat_map(|c| c.x.iter().copied()));
        let mut first_colour = 0;
        for (area, axes) in areas.iter().zip(self.panels) {
            let ys = || axes.curves.iter().flat_map(|c| c.y.iter().copied());
            match (self.scale.log_x, self.scale.log_y) {
                (false, false) => self.panel(area, axes, first_colour, padded(xs()), padded(ys())),
                (true, false) => {
                    self.panel(area, axes, first_colour, log_range(xs())?.log_scale(), padded(ys()))
                }
                (false, true) => {
                    self.panel(area, axes, first_colour, padded(xs()), log_range(ys())?.log_scale())
                }
                (true, true) => self.panel(
                    area,
                    axes,
                    first_colour,
                    log_range(xs())?.log_scale(),
                    log_range(ys())?.log_scale(),
                ),
            }?;
            first_colour += axes.curves.iter().filter(|c| c.style != Style::Reference).count();
        }
        Ok(())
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
    stacked_xy(stem, title, x_label, &[Axes { y_label, curves }], scale)
}

/// Writes `STEM.png` and `STEM.svg`: one panel per entry of `panels`, stacked over a common
/// x axis (quantities in different units each get their own y axis).
pub fn stacked_xy(
    stem: &Path,
    title: &str,
    x_label: &str,
    panels: &[Axes],
    scale: Scale,
) -> Result<Vec<PathBuf>, PlotError> {
    let height = 200 + 500 * panels.len().max(1) as u32;
    both(stem, (1100, height), &Xy { title, x_label, panels, scale })
}
