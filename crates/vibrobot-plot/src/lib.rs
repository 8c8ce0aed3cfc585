//! # vibrobot-plot
//!
//! Figures in the style of the paper's Figs. 5–8: body acceleration, speed and displacement
//! against time in three stacked panels, SI units, several runs overlaid (Fig. 6), as PNG and
//! SVG. Text is drawn with DejaVu Sans, bundled in `assets/` (its licence beside it), so
//! figures come out the same on a machine with no fonts.

use std::ops::Range;
use std::path::{Path, PathBuf};
use std::sync::OnceLock;

use plotters::coord::Shift;
use plotters::prelude::*;
use plotters::style::{register_font, FontStyle};
use thiserror::Error;

static FONT: &[u8] = include_bytes!("../assets/DejaVuSans.ttf");
static REGISTERED: OnceLock<Result<(), String>> = OnceLock::new();

/// A figure could not be drawn or written.
#[derive(Debug, Error)]
#[error("cannot draw figure {path}: {message}")]
pub struct PlotError {
    pub path: PathBuf,
    pub message: String,
}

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

/// Line colours, chosen to stay apart in print and for colour-blind readers (Okabe–Ito).
const COLOURS: [RGBColor; 6] = [
    RGBColor(0, 114, 178),
    RGBColor(213, 94, 0),
    RGBColor(0, 158, 115),
    RGBColor(204, 121, 167),
    RGBColor(230, 159, 0),
    RGBColor(86, 180, 233),
];

/// Registers the bundled font as `sans-serif` (once per process).
fn register() -> Result<(), String> {
    REGISTERED
        .get_or_init(|| {
            register_font("sans-serif", FontStyle::Normal, FONT)
                .map_err(|_| "bundled font rejected".to_string())
        })
        .clone()
}

/// Data range with a 5 % margin (and a non-empty span for constant data).
fn padded(values: impl Iterator<Item = f64>) -> Range<f64> {
    let (lo, hi) = values
        .filter(|v| v.is_finite())
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), v| (a.min(v), b.max(v)));
    if !lo.is_finite() {
        return 0.0..1.0;
    }
    let span = (hi - lo).max(1e-12 * lo.abs().max(1.0));
    (lo - 0.05 * span)..(hi + 0.05 * span)
}

fn draw<DB: DrawingBackend>(
    root: DrawingArea<DB, Shift>,
    title: &str,
    series: &[Series],
) -> Result<(), String> {
    let err = |e: DrawingAreaErrorKind<DB::ErrorType>| e.to_string();
    root.fill(&WHITE).map_err(err)?;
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
                .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 22, y)], colour.stroke_width(3)));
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
    root.present().map_err(err)
}

/// Writes `STEM.png` and `STEM.svg`: acceleration, speed and displacement against time.
pub fn kinematics(stem: &Path, title: &str, series: &[Series]) -> Result<Vec<PathBuf>, PlotError> {
    let size = (1100, 1000);
    let png = stem.with_extension("png");
    let svg = stem.with_extension("svg");
    let fail = |path: &Path, message: String| PlotError { path: path.to_path_buf(), message };
    register().map_err(|m| fail(&png, m))?;
    draw(BitMapBackend::new(&png, size).into_drawing_area(), title, series).map_err(|m| fail(&png, m))?;
    draw(SVGBackend::new(&svg, size).into_drawing_area(), title, series).map_err(|m| fail(&svg, m))?;
    Ok(vec![png, svg])
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn writes_png_and_svg_with_text() {
        let dir = tempfile::tempdir().unwrap();
        let t: Vec<f64> = (0..200).map(|k| k as f64 * 0.005).collect();
        let v: Vec<f64> = t.iter().map(|t| (1.0 + (12.0 * t).sin()) * 0.05).collect();
        let a: Vec<f64> = t.iter().map(|t| 0.6 * (12.0 * t).cos()).collect();
        let x: Vec<f64> = t.iter().map(|t| 0.05 * t).collect();
        let s = |label: &str| Series { label: label.into(), t: &t, a: &a, v: &v, x: &x };
        let files = kinematics(&dir.path().join("fig"), "Test figure", &[s("one"), s("two")]).unwrap();
        let png = std::fs::read(&files[0]).unwrap();
        assert_eq!(&png[1..4], b"PNG");
        let svg = std::fs::read_to_string(&files[1]).unwrap();
        assert!(svg.contains("Test figure") && svg.contains("speed v₁, m/s") && svg.contains("time t, s"));
        // Text was rasterised with the bundled font: the title band, above all axes, has ink.
        let img = image::load_from_memory(&png).unwrap().to_luma8();
        let ink = (0..img.width())
            .flat_map(|x| (0..30).map(move |y| (x, y)))
            .filter(|&(x, y)| img.get_pixel(x, y)[0] < 128)
            .count();
        assert!(ink > 200, "title band has {ink} dark pixels");
    }
}
