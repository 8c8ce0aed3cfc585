//! Acceleration, speed and displacement against time, in three stacked panels.

use std::path::{Path, PathBuf};

use plotters::coord::Shift;
use plotters::prelude::*;

use crate::{both, msg, padded, Figure, PlotError, COLOURS};

/// One run to draw: its samples and the legend label.
pub struct Series<'a> {
    pub label: String,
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
        let root = root.titled(title, ("sans-serif", 24)).map_err(err)?;
        let panels = root.split_evenly((3, 1));
        let t_range = padded(series.iter().flat_map(|s| s.t.iter().copied()));
        let t_range = t_range.start.max(0.0)..t_range.end;
        type Pick = for<'s> fn(&Series<'s>) -> &'s [f64];
        let rows: [(&str, Pick); 3] =
            [("acceleration a₁, m/s²", |s| s.a), ("speed v₁, m/s", |s| s.v), ("displacement x₁, m", |s| s.x)];
        for (panel, (y_desc, pick)) in panels.iter().zip(rows) {
            let y_range = padded(series.iter().flat_map(|s| pick(s).iter().copied()));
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
                .label_style(("sans-serif", 15))
                .axis_desc_style(("sans-serif", 17))
                .light_line_style(RGBColor(235, 235, 235))
                .bold_line_style(RGBColor(205, 205, 205))
                .draw()
                .map_err(err)?;
            for (i, s) in series.iter().enumerate() {
                let colour = COLOURS[i % COLOURS.len()];
                let points = s.t.iter().copied().zip(pick(s).iter().copied());
                chart
                    .draw_series(LineSeries::new(points, colour.stroke_width(2)))
                    .map_err(err)?
                    .label(s.label.clone())
                    .legend(move |(x, y)| {
                        PathElement::new(vec![(x, y), (x + 22, y)], colour.stroke_width(3))
                    });
            }
            if series.len() > 1 {
                chart
                    .configure_series_labels()
                    .position(SeriesLabelPosition::UpperLeft)
                    .label_font(("sans-serif", 15))
                    .background_style(WHITE.mix(0.85))
                    .border_style(RGBColor(150, 150, 150))
                    .draw()
                    .map_err(err)?;
            }
        }
        Ok(())
    }
}

/// Writes `STEM.png` and `STEM.svg`: acceleration, speed and displacement against time.
pub fn kinematics(stem: &Path, title: &str, series: &[Series]) -> Result<Vec<PathBuf>, PlotError> {
    both(stem, (1100, 1000), &Kinematics { title, series })
}
