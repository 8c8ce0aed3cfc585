//! Acceleration, speed and displacement against time, in three stacked panels. Several runs
//! share one legend, in a band under the title (never over the start-up transient).

use std::path::{Path, PathBuf};

use plotters::coord::Shift;
use plotters::prelude::*;

use crate::{
    both, envelope, legend, legend_height, msg, padded, tick, Entry, Figure, PlotError, Style, COLOURS,
    GRID_MAJOR, GRID_MINOR, MINOR_LINES,
};

/// One run to draw: its samples and the legend label.
pub struct Series<'a> {
    /// The legend label.
    pub label: String,
    /// Sample times, s.
    pub t: &'a [f64],
    /// Body acceleration, m/s².
    pub a: &'a [f64],
    /// Body speed, m/s.
    pub v: &'a [f64],
    /// Body displacement, m.
    pub x: &'a [f64],
}

struct Kinematics<'a> {
    title: &'a str,
    series: &'a [Series<'a>],
}

impl Figure for Kinematics<'_> {
    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> Result<(), String> {
        let (title, series) = (self.title, self.series);
        let err = msg;
        let root = crate::titled(root, title)?;
        // A single run's label is a legend too where it says more than the title.
        let root = if series.len() > 1 || series.first().is_some_and(|s| s.label != title) {
            let entries: Vec<Entry> = series
                .iter()
                .enumerate()
                .map(|(i, s)| Entry {
                    label: &s.label,
                    style: Style::Line,
                    colour: COLOURS[i % COLOURS.len()].to_rgba(),
                })
                .collect();
            let (band, rest) = root.split_vertically(legend_height(&root, &entries)?);
            legend(&band, &entries)?;
            rest
        } else {
            root
        };
        let panels = root.split_evenly((3, 1));
        let t_range = padded(series.iter().flat_map(|s| s.t.iter().copied()));
        let t_range = t_range.start.max(0.0)..t_range.end;
        let t_span = t_range.end - t_range.start;
        type Pick = for<'s> fn(&Series<'s>) -> &'s [f64];
        let rows: [(&str, Pick); 3] =
            [("acceleration a₁, m/s²", |s| s.a), ("speed v₁, m/s", |s| s.v), ("displacement x₁, m", |s| s.x)];
        for (panel, (y_desc, pick)) in panels.iter().zip(rows) {
            let y_range = padded(series.iter().flat_map(|s| pick(s).iter().copied()));
            let y_span = y_range.end - y_range.start;
            let mut chart = ChartBuilder::on(panel)
                .margin(12)
                .x_label_area_size(42)
                .y_label_area_size(78)
                .build_cartesian_2d(t_range.clone(), y_range)
                .map_err(err)?;
            chart
                .configure_mesh()
                .x_desc("time t, s")
                .y_desc(y_desc)
                .x_label_formatter(&|v| tick(*v, t_span))
                .y_label_formatter(&|v| tick(*v, y_span))
                .label_style(("sans-serif", 15))
                .axis_desc_style(("sans-serif", 17))
                .light_line_style(GRID_MINOR)
                .x_max_light_lines(MINOR_LINES)
                .y_max_light_lines(MINOR_LINES)
                .bold_line_style(GRID_MAJOR)
                .draw()
                .map_err(err)?;
            for (i, s) in series.iter().enumerate() {
                let colour = COLOURS[i % COLOURS.len()];
                let points = s.t.iter().copied().zip(pick(s).iter().copied());
                envelope::curve(&mut chart, points, colour, 2)?;
            }
        }
        Ok(())
    }
}

/// Writes `STEM.png` and `STEM.svg`: acceleration, speed and displacement against time.
pub fn kinematics(stem: &Path, title: &str, series: &[Series]) -> Result<Vec<PathBuf>, PlotError> {
    both(stem, (1100, 1000), &Kinematics { title, series })
}
