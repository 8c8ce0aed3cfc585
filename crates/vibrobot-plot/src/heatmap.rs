//! A value over a 2-D grid with a colour bar: design maps.

use std::path::{Path, PathBuf};

use plotters::coord::Shift;
use plotters::prelude::*;

use crate::{both, legend, legend_height, msg, tick, Entry, Figure, Marker, PlotError, Style};

/// Viridis-like colour ramp (perceptually ordered, readable in grey), `u` in `[0, 1]`.
fn ramp(u: f64) -> RGBColor {
    const STOPS: [(f64, [f64; 3]); 5] = [
        (0.0, [68.0, 1.0, 84.0]),
        (0.25, [59.0, 82.0, 139.0]),
        (0.5, [33.0, 145.0, 140.0]),
        (0.75, [94.0, 201.0, 98.0]),
        (1.0, [253.0, 231.0, 37.0]),
    ];
    let u = u.clamp(0.0, 1.0);
    let i = STOPS.iter().position(|s| s.0 >= u).unwrap_or(4).max(1);
    let (a, b) = (STOPS[i - 1], STOPS[i]);
    let w = (u - a.0) / (b.0 - a.0);
    let c = |k: usize| (a.1[k] + w * (b.1[k] - a.1[k])).round() as u8;
    RGBColor(c(0), c(1), c(2))
}

/// A value over a 2-D grid: `values[iy * xs.len() + ix]` at `(xs[ix], ys[iy])`, `None`
/// where a point has no value (drawn grey, explained by `missing` in a legend above the map).
pub struct Map<'a> {
    /// Label of the x axis, with its unit.
    pub x_label: &'a str,
    /// Label of the y axis, with its unit.
    pub y_label: &'a str,
    /// Label of the colour bar.
    pub value_label: &'a str,
    /// What a grey cell means (`the run failed`, `a constraint fails`).
    pub missing: &'a str,
    /// The grid's x values (columns of cells).
    pub xs: &'a [f64],
    /// The grid's y values (rows of cells).
    pub ys: &'a [f64],
    /// `xs.len() * ys.len()` values, x fastest.
    pub values: &'a [Option<f64>],
}

/// A curve drawn over a map as a line, in its own colour, named in the legend.
pub struct Overlay<'a> {
    /// Its legend entry.
    pub label: &'a str,
    /// Its points `(x, y)`, in order along it.
    pub points: &'a [(f64, f64)],
}

struct Heatmap<'a> {
    title: &'a str,
    map: &'a Map<'a>,
    /// Points drawn as a line with markers over the map (an optimiser's path), last one ringed.
    path: &'a [(f64, f64)],
    /// Curves drawn over the map.
    curves: &'a [Overlay<'a>],
}

/// The colours of the curves over a map: clear of the ramp's blues, greens and yellow.
const OVERLAY_COLOURS: [RGBColor; 4] =
    [RGBColor(213, 94, 0), RGBColor(204, 121, 167), RGBColor(255, 255, 255), RGBColor(0, 0, 0)];

/// Cell edges around sorted centres (midpoints, extended at both ends).
fn edges(c: &[f64]) -> Vec<f64> {
    if c.len() == 1 {
        let h = if c[0] == 0.0 { 0.5 } else { 0.05 * c[0].abs() };
        return vec![c[0] - h, c[0] + h];
    }
    let mut e = vec![c[0] - 0.5 * (c[1] - c[0])];
    e.extend(c.windows(2).map(|w| 0.5 * (w[0] + w[1])));
    e.push(c[c.len() - 1] + 0.5 * (c[c.len() - 1] - c[c.len() - 2]));
    e
}

impl Figure for Heatmap<'_> {
    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> Result<(), String> {
        let m = self.map;
        let root = crate::titled(root, self.title)?;
        let grey = RGBColor(200, 200, 200);
        let ink = RGBColor(213, 94, 0);
        let mut entries = Vec::new();
        if m.values.iter().any(|v| !v.is_some_and(f64::is_finite)) {
            entries.push(Entry {
                label: m.missing,
                style: Style::Shape(Marker::Square),
                colour: grey.to_rgba(),
            });
        }
        if !self.path.is_empty() {
            entries.push(Entry {
                label: "the optimiser's improvements",
                style: Style::Line,
                colour: ink.to_rgba(),
            });
            entries.push(Entry { label: "best (ringed)", style: Style::Markers, colour: ink.to_rgba() });
        }
        for (c, colour) in self.curves.iter().zip(OVERLAY_COLOURS.iter().cycle()) {
            entries.push(Entry { label: c.label, style: Style::Line, colour: colour.to_rgba() });
        }
        let root = if entries.is_empty() {
            root
        } else {
            let (band, rest) = root.split_vertically(legend_height(&root, &entries)?);
            legend(&band, &entries)?;
            rest
        };
        let (main, bar) = root.split_horizontally(root.dim_in_pixel().0 - 150);
        let finite = m.values.iter().flatten().copied().filter(|v| v.is_finite());
        let (lo, hi) = finite.fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), v| (a.min(v), b.max(v)));
        let (lo, hi) = if lo.is_finite() { (lo, if hi > lo { hi } else { lo + 1.0 }) } else { (0.0, 1.0) };
        // Counts (a period multiple) label the colour bar at whole numbers only.
        let integers = m.values.iter().flatten().all(|v| v.fract() == 0.0);
        let (ex, ey) = (edges(m.xs), edges(m.ys));
        let (x_span, y_span) = (ex[ex.len() - 1] - ex[0], ey[ey.len() - 1] - ey[0]);
        let mut chart = ChartBuilder::on(&main)
            .margin(12)
            .x_label_area_size(48)
            .y_label_area_size(84)
            .build_cartesian_2d(ex[0]..ex[ex.len() - 1], ey[0]..ey[ey.len() - 1])
            .map_err(msg)?;
        chart
            .configure_mesh()
            .disable_mesh()
            .x_desc(m.x_label)
            .y_desc(m.y_label)
            .x_label_formatter(&|v| tick(*v, x_span))
            .y_label_formatter(&|v| tick(*v, y_span))
            .label_style(("sans-serif", 16))
            .axis_desc_style(("sans-serif", 18))
            .draw()
            .map_err(msg)?;
        let nx = m.xs.len();
        let cells = m.values.iter().enumerate().map(|(k, v)| {
            let (iy, ix) = (k / nx, k % nx);
            let colour = match v {
                Some(v) if v.is_finite() => ramp((v - lo) / (hi - lo)).filled(),
                _ => grey.filled(),
            };
            Rectangle::new([(ex[ix], ey[iy]), (ex[ix + 1], ey[iy + 1])], colour)
        });
        chart.draw_series(cells).map_err(msg)?;
        if let Some(&last) = self.path.last() {
            chart
                .draw_series(LineSeries::new(self.path.iter().copied(), WHITE.stroke_width(4)))
                .map_err(msg)?;
            chart
                .draw_series(LineSeries::new(self.path.iter().copied(), ink.stroke_width(2)))
                .map_err(msg)?;
            chart.draw_series(self.path.iter().map(|&p| Circle::new(p, 4, ink.filled()))).map_err(msg)?;
            chart
                .draw_series([
                    Circle::new(last, 9, WHITE.stroke_width(3)),
                    Circle::new(last, 9, ink.stroke_width(1)),
                ])
                .map_err(msg)?;
        }
        for (c, colour) in self.curves.iter().zip(OVERLAY_COLOURS.iter().cycle()) {
            // A dark or light casing, so that the line stands out on every colour of the ramp.
            let casing = if *colour == WHITE { BLACK } else { WHITE };
            chart
                .draw_series(LineSeries::new(c.points.iter().copied(), casing.stroke_width(6)))
                .map_err(msg)?;
            chart
                .draw_series(LineSeries::new(c.points.iter().copied(), colour.stroke_width(3)))
                .map_err(msg)?;
        }

        let mut cb = ChartBuilder::on(&bar)
            .margin_top(12)
            .margin_bottom(60)
            .margin_right(70)
            .y_label_area_size(0)
            .right_y_label_area_size(60)
            .build_cartesian_2d(0.0..1.0, lo..hi)
            .map_err(msg)?;
        // plotters sizes tick marks by the plotting area (1 px on a bar 20 px wide) and sets
        // labels two tick lengths out: ticks as long as the map's leave a gap of 5 px, so a
        // tick does not read as a minus sign.
        cb.configure_mesh()
            .disable_mesh()
            .disable_x_axis()
            .set_tick_mark_size(LabelAreaPosition::Right, 5)
            .y_desc(m.value_label)
            .y_label_formatter(&|v| {
                if integers && v.fract() != 0.0 {
                    String::new()
                } else {
                    tick(*v, hi - lo)
                }
            })
            .label_style(("sans-serif", 14))
            .axis_desc_style(("sans-serif", 16))
            .draw()
            .map_err(msg)?;
        let steps = 200;
        cb.draw_series((0..steps).map(|i| {
            let a = lo + (hi - lo) * i as f64 / steps as f64;
            let b = lo + (hi - lo) * (i + 1) as f64 / steps as f64;
            Rectangle::new([(0.0, a), (1.0, b)], ramp((i as f64 + 0.5) / steps as f64).filled())
        }))
        .map_err(msg)?;
        Ok(())
    }
}

/// Writes `STEM.png` and `STEM.svg`: the map with a colour bar.
pub fn heatmap(stem: &Path, title: &str, map: &Map) -> Result<Vec<PathBuf>, PlotError> {
    heatmap_with_path(stem, title, map, &[])
}

/// Writes `STEM.png` and `STEM.svg`: the map with a colour bar, and `path` drawn over it as a
/// line with markers, its last point ringed.
pub fn heatmap_with_path(
    stem: &Path,
    title: &str,
    map: &Map,
    path: &[(f64, f64)],
) -> Result<Vec<PathBuf>, PlotError> {
    draw(stem, &Heatmap { title, map, path, curves: &[] })
}

/// Writes `STEM.png` and `STEM.svg`: the map with a colour bar, and `curves` drawn over it, each
/// in its own colour and named in the legend.
pub fn heatmap_with_curves(
    stem: &Path,
    title: &str,
    map: &Map,
    curves: &[Overlay],
) -> Result<Vec<PathBuf>, PlotError> {
    draw(stem, &Heatmap { title, map, path: &[], curves })
}

fn draw(stem: &Path, figure: &Heatmap) -> Result<Vec<PathBuf>, PlotError> {
    let map = figure.map;
    if map.xs.is_empty() || map.ys.is_empty() || map.values.len() != map.xs.len() * map.ys.len() {
        return Err(PlotError { path: stem.to_path_buf(), message: "grid and values do not match".into() });
    }
    both(stem, (1200, 900), figure)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The colour bar's tick marks stand clear of their labels ("0.18" must not read as
    /// "-0.18"): in every row right of the bar's axis, a tick is followed by blank columns
    /// before any ink of a label.
    #[test]
    fn colour_bar_ticks_keep_clear_of_their_labels() {
        let dir = tempfile::tempdir().unwrap();
        let (xs, ys) = ([2.0, 7.0, 12.0], [0.002, 0.02]);
        let values: Vec<Option<f64>> = [0.05, 0.47, 0.2, 0.1, 0.3, 0.18].map(Some).to_vec();
        let map = Map {
            x_label: "f",
            y_label: "gap",
            value_label: "speed, m/s",
            missing: "failed",
            xs: &xs,
            ys: &ys,
            values: &values,
        };
        let files = heatmap(&dir.path().join("map"), "Map", &map).unwrap();
        let img = image::open(&files[0]).unwrap().to_luma8();
        let ink = |x: u32, y: u32| img.get_pixel(x, y)[0] < 200;
        // The bar's axis: the column right of the map with the longest run of ink.
        let axis = (img.width() - 150..img.width())
            .max_by_key(|&x| (0..img.height()).filter(|&y| ink(x, y)).count())
            .unwrap();
        let mut ticks = 0;
        for y in 0..img.height() {
            let tick = (axis + 1..img.width()).take_while(|&x| ink(x, y)).count() as u32;
            if tick == 0 {
                continue;
            }
            ticks += 1;
            let end = axis + tick;
            let gap = (end + 1..img.width()).take_while(|&x| !ink(x, y)).count();
            assert!(gap >= 3, "row {y}: a {tick}-px tick, then {gap} blank px before the label");
        }
        assert!(ticks >= 4, "{ticks} tick marks found on the colour bar");
    }
}
