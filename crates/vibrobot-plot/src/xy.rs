//! Curves and markers against a parameter, e.g. mean speed against frequency, in one panel
//! or several stacked over a common x axis. Each panel's legend sits in a band above it.

use std::path::{Path, PathBuf};

use plotters::coord::ranged1d::{AsRangedCoord, ValueFormatter};
use plotters::coord::Shift;
use plotters::prelude::*;

use crate::marker::{self, Marker};
use crate::{
    both, legend, legend_height, msg, padded, tick, Entry, Figure, PlotError, COLOURS, GRID_MAJOR,
    GRID_MINOR, MINOR_LINES,
};

/// How a curve is drawn.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Style {
    /// A solid line in the series' colour.
    Line,
    /// A dashed line in the series' colour, over the solid lines (so that a curve that lies on
    /// another stays visible).
    Dashed,
    /// Filled circles.
    Markers,
    /// Markers of another shape (so that kinds of points differ without colour).
    Shape(Marker),
    /// Black markers of a shape, over everything: labelled points of the curves (a
    /// continuation's folds and doublings), told apart by shape, not by a series colour.
    Mark(Marker),
    /// A dashed dark line, for a reference (closed form), drawn over the data.
    Reference,
    /// Black open diamonds, over the data: values reported by a paper or measured, in every
    /// figure the same, so that no data colour means "the paper" in one figure and a
    /// frequency in another.
    Reported,
    /// Small grey dots under everything else: a brute-force computation the curves are drawn
    /// over (the attractors of a sweep under a continuation's branches).
    Underlay,
}

/// One curve of an [`xy`] plot.
pub struct Curve<'a> {
    /// Legend label; curves of one label share its colour, and the legend lists it once.
    pub label: String,
    /// The x values.
    pub x: &'a [f64],
    /// The y values, one per x value.
    pub y: &'a [f64],
    /// How it is drawn.
    pub style: Style,
}

/// Linear or logarithmic axes.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct Scale {
    /// A logarithmic x axis.
    pub log_x: bool,
    /// A logarithmic y axis.
    pub log_y: bool,
}

/// One panel of a [`stacked_xy`] figure: its y axis and the curves drawn against it.
pub struct Axes<'a> {
    /// Label of the panel's y axis, with its unit.
    pub y_label: &'a str,
    /// The panel's curves.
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

impl Style {
    /// Whether the style is one of the fixed, colourless ones (references and reported values).
    fn fixed_colour(self) -> Option<RGBAColor> {
        match self {
            Style::Reference => Some(BLACK.mix(0.75)),
            Style::Reported => Some(BLACK.to_rgba()),
            Style::Underlay => Some(RGBColor(150, 150, 150).to_rgba()),
            Style::Mark(_) => Some(BLACK.to_rgba()),
            _ => None,
        }
    }

    /// The drawing order: an underlay, lines, then data markers, then references over them (so
    /// that dense data never hides a closed form), then labelled points and reported values on
    /// top.
    fn layer(self) -> u8 {
        match self {
            Style::Underlay => 0,
            Style::Line => 1,
            Style::Dashed => 2,
            Style::Markers => 3,
            Style::Reference => 4,
            Style::Shape(_) | Style::Mark(_) => 5,
            Style::Reported => 6,
        }
    }
}

/// The colours of a figure's series, by label: a label keeps its colour in every panel.
#[derive(Default)]
struct Palette {
    labels: Vec<String>,
}

impl Palette {
    fn colour(&mut self, label: &str, style: Style) -> RGBAColor {
        if let Some(c) = style.fixed_colour() {
            return c;
        }
        let i = self.labels.iter().position(|l| l == label).unwrap_or_else(|| {
            self.labels.push(label.to_string());
            self.labels.len() - 1
        });
        COLOURS[i % COLOURS.len()].to_rgba()
    }
}

impl Xy<'_> {
    /// Draws panel `axes` on `area`; a label already coloured in an earlier panel keeps its
    /// colour (`palette`), a new one takes the next.
    fn panel<DB: DrawingBackend, X, Y>(
        &self,
        area: &DrawingArea<DB, Shift>,
        axes: &Axes,
        palette: &mut Palette,
        x: X,
        y: Y,
    ) -> Result<(), String>
    where
        X: AsRangedCoord<Value = f64>,
        X::CoordDescType: ValueFormatter<f64>,
        Y: AsRangedCoord<Value = f64>,
        Y::CoordDescType: ValueFormatter<f64>,
    {
        // References and reported values are black; the data series take colours by label,
        // figure-wide. Curves with the same label and style are pieces of one series: one
        // colour, one legend entry; so is a dashed curve with the label of a solid one (the
        // series' unstable or uncertain stretches, whose meaning a legend-only curve states).
        let colours: Vec<RGBAColor> = axes.curves.iter().map(|c| palette.colour(&c.label, c.style)).collect();
        let colour = |i: usize| colours[i];
        let entries: Vec<Entry> = axes
            .curves
            .iter()
            .enumerate()
            .filter(|(i, c)| !axes.curves[..*i].iter().any(|o| o.label == c.label && o.style == c.style))
            .filter(|(_, c)| {
                c.style != Style::Dashed
                    || !axes.curves.iter().any(|o| o.label == c.label && o.style == Style::Line)
            })
            .map(|(i, c)| Entry { label: &c.label, style: c.style, colour: colour(i) })
            .collect();
        let (band, area) = area.split_vertically(legend_height(area, &entries)?);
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
        let mut order: Vec<usize> = (0..axes.curves.len()).collect();
        order.sort_by_key(|&i| axes.curves[i].style.layer());
        let base = area.get_base_pixel();
        for i in order {
            let c = &axes.curves[i];
            let pts: Vec<(f64, f64)> =
                c.x.iter()
                    .copied()
                    .zip(c.y.iter().copied())
                    .filter(|(x, y)| x.is_finite() && y.is_finite())
                    .collect();
            let shape = match c.style {
                Style::Line => {
                    chart.draw_series(LineSeries::new(pts, colour(i).stroke_width(2))).map_err(msg)?;
                    continue;
                }
                Style::Reference | Style::Dashed => {
                    chart
                        .draw_series(DashedLineSeries::new(pts, 10, 6, colour(i).stroke_width(2)))
                        .map_err(msg)?;
                    continue;
                }
                Style::Underlay => {
                    let dots = pts.into_iter().map(|p| Circle::new(p, 2, colour(i).filled()));
                    chart.draw_series(dots).map_err(msg)?;
                    continue;
                }
                Style::Markers => Marker::Circle,
                Style::Shape(m) | Style::Mark(m) => m,
                Style::Reported => Marker::OpenDiamond,
            };
            for p in pts {
                let (px, py) = chart.backend_coord(&p);
                marker::draw(&area, shape, (px - base.0, py - base.1), colour(i))?;
            }
        }
        Ok(())
    }
}

impl Figure for Xy<'_> {
    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> Result<(), String> {
        let root = crate::titled(root, self.title)?;
        let areas = root.split_evenly((self.panels.len().max(1), 1));
        let xs = || self.panels.iter().flat_map(|a| a.curves.iter().flat_map(|c| c.x.iter().copied()));
        let mut palette = Palette::default();
        for (area, axes) in areas.iter().zip(self.panels) {
            let ys = || axes.curves.iter().flat_map(|c| c.y.iter().copied());
            match (self.scale.log_x, self.scale.log_y) {
                (false, false) => self.panel(area, axes, &mut palette, padded(xs()), padded(ys())),
                (true, false) => {
                    self.panel(area, axes, &mut palette, log_range(xs())?.log_scale(), padded(ys()))
                }
                (false, true) => {
                    self.panel(area, axes, &mut palette, padded(xs()), log_range(ys())?.log_scale())
                }
                (true, true) => self.panel(
                    area,
                    axes,
                    &mut palette,
                    log_range(xs())?.log_scale(),
                    log_range(ys())?.log_scale(),
                ),
            }?;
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
