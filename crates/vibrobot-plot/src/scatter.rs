//! Stroboscopic samples against a parameter, in stacked panels: bifurcation diagrams.

use std::path::{Path, PathBuf};

use plotters::coord::Shift;
use plotters::prelude::*;

use crate::{both, msg, padded, tick, Figure, PlotError, COLOURS, GRID_MAJOR, GRID_MINOR, MINOR_LINES};

/// One panel: a y label and the `(parameter, value)` points.
pub struct Panel {
    /// Label of the panel's y axis, with its unit.
    pub y_label: String,
    /// The points, `(parameter, value)`, in any order.
    pub points: Vec<(f64, f64)>,
}

struct Scatter<'a> {
    title: &'a str,
    x_label: &'a str,
    panels: &'a [Panel],
}

impl Figure for Scatter<'_> {
    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> Result<(), String> {
        let root = crate::titled(root, self.title)?;
        let areas = root.split_evenly((self.panels.len().max(1), 1));
        let x = padded(self.panels.iter().flat_map(|p| p.points.iter().map(|q| q.0)));
        for (i, (area, panel)) in areas.iter().zip(self.panels).enumerate() {
            let y = padded(panel.points.iter().map(|q| q.1));
            let (x_span, y_span) = (x.end - x.start, y.end - y.start);
            let mut chart = ChartBuilder::on(area)
                .margin(12)
                .x_label_area_size(44)
                .y_label_area_size(84)
                .build_cartesian_2d(x.clone(), y)
                .map_err(msg)?;
            chart
                .configure_mesh()
                .x_desc(self.x_label)
                .y_desc(panel.y_label.as_str())
                .x_label_formatter(&|v| tick(*v, x_span))
                .y_label_formatter(&|v| tick(*v, y_span))
                .label_style(("sans-serif", 15))
                .axis_desc_style(("sans-serif", 17))
                .light_line_style(GRID_MINOR)
                .x_max_light_lines(MINOR_LINES)
                .y_max_light_lines(MINOR_LINES)
                .bold_line_style(GRID_MAJOR)
                .draw()
                .map_err(msg)?;
            let colour = COLOURS[i % COLOURS.len()];
            chart
                .draw_series(
                    panel
                        .points
                        .iter()
                        .filter(|p| p.0.is_finite() && p.1.is_finite())
                        .map(|&p| Circle::new(p, 1, colour.filled())),
                )
                .map_err(msg)?;
        }
        Ok(())
    }
}

/// Writes `STEM.png` and `STEM.svg`: one scatter panel per entry of `panels`.
pub fn scatter(stem: &Path, title: &str, x_label: &str, panels: &[Panel]) -> Result<Vec<PathBuf>, PlotError> {
    let height = 150 + 330 * panels.len().max(1) as u32;
    both(stem, (1100, height), &Scatter { title, x_label, panels })
}
