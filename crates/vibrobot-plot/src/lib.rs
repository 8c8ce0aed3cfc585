//! # vibrobot-plot
//!
//! Figures as PNG and SVG, text in DejaVu Sans bundled in `assets/` (its licence beside it),
//! so figures come out the same on a machine with no fonts:
//! - [`kinematics`]: the paper's Figs. 5–8, acceleration, speed and displacement against time
//!   in three stacked panels, several runs overlaid (Fig. 6);
//! - [`xy`]: curves and markers against a parameter (speed against frequency);
//! - [`heatmap`]: a value over a 2-D grid, with a colour bar (design maps);
//! - [`scatter`]: stroboscopic samples against a parameter (bifurcation diagrams).

mod heatmap;
mod kinematics;
mod scatter;
mod xy;

use std::ops::Range;
use std::path::{Path, PathBuf};
use std::sync::OnceLock;

use plotters::coord::Shift;
use plotters::prelude::*;
use plotters::style::{register_font, FontStyle};
use thiserror::Error;

pub use heatmap::{heatmap, Map};
pub use kinematics::{kinematics, Series};
pub use scatter::{scatter, Panel};
pub use xy::{xy, Curve, Scale, Style};

static FONT: &[u8] = include_bytes!("../assets/DejaVuSans.ttf");
static REGISTERED: OnceLock<Result<(), String>> = OnceLock::new();

/// A figure could not be drawn or written.
#[derive(Debug, Error)]
#[error("cannot draw figure {path}: {message}")]
pub struct PlotError {
    pub path: PathBuf,
    pub message: String,
}

/// Line colours, chosen to stay apart in print and for colour-blind readers (Okabe–Ito).
pub(crate) const COLOURS: [RGBColor; 6] = [
    RGBColor(0, 114, 178),
    RGBColor(213, 94, 0),
    RGBColor(0, 158, 115),
    RGBColor(204, 121, 167),
    RGBColor(230, 159, 0),
    RGBColor(86, 180, 233),
];

/// Registers the bundled font as `sans-serif` (once per process).
pub(crate) fn register() -> Result<(), String> {
    REGISTERED
        .get_or_init(|| {
            register_font("sans-serif", FontStyle::Normal, FONT)
                .map_err(|_| "bundled font rejected".to_string())
        })
        .clone()
}

/// A figure that can draw itself on any backend.
pub(crate) trait Figure {
    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> Result<(), String>;
}

/// Maps a plotters drawing error to its message.
pub(crate) fn msg<E: std::error::Error + Send + Sync>(e: DrawingAreaErrorKind<E>) -> String {
    e.to_string()
}

/// Writes `STEM.png` and `STEM.svg` of `fig` (size in pixels).
pub(crate) fn both(stem: &Path, size: (u32, u32), fig: &impl Figure) -> Result<Vec<PathBuf>, PlotError> {
    let png = stem.with_extension("png");
    let svg = stem.with_extension("svg");
    let fail = |path: &Path, message: String| PlotError { path: path.to_path_buf(), message };
    register().map_err(|m| fail(&png, m))?;
    {
        let root = BitMapBackend::new(&png, size).into_drawing_area();
        root.fill(&WHITE).map_err(|e| fail(&png, msg(e)))?;
        fig.draw(&root).map_err(|m| fail(&png, m))?;
        root.present().map_err(|e| fail(&png, msg(e)))?;
    }
    {
        let root = SVGBackend::new(&svg, size).into_drawing_area();
        root.fill(&WHITE).map_err(|e| fail(&svg, msg(e)))?;
        fig.draw(&root).map_err(|m| fail(&svg, m))?;
        root.present().map_err(|e| fail(&svg, msg(e)))?;
    }
    Ok(vec![png, svg])
}

/// Data range with a 5 % margin (and a non-empty span for constant data).
pub(crate) fn padded(values: impl Iterator<Item = f64>) -> Range<f64> {
    let (lo, hi) = values
        .filter(|v| v.is_finite())
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), v| (a.min(v), b.max(v)));
    if !lo.is_finite() {
        return 0.0..1.0;
    }
    let span = (hi - lo).max(1e-12 * lo.abs().max(1.0));
    (lo - 0.05 * span)..(hi + 0.05 * span)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Dark pixels in the top `rows` rows of a PNG (the title band, above all axes).
    fn ink(png: &Path, rows: u32) -> usize {
        let img = image::open(png).unwrap().to_luma8();
        (0..img.width())
            .flat_map(|x| (0..rows).map(move |y| (x, y)))
            .filter(|&(x, y)| img.get_pixel(x, y)[0] < 128)
            .count()
    }

    fn check(files: &[PathBuf], title: &str, label: &str) {
        assert_eq!(&std::fs::read(&files[0]).unwrap()[1..4], b"PNG");
        let svg = std::fs::read_to_string(&files[1]).unwrap();
        assert!(svg.contains(title) && svg.contains(label), "svg text");
        // Text was rasterised with the bundled font: the title band has ink.
        assert!(ink(&files[0], 30) > 200, "title band is blank");
    }

    #[test]
    fn kinematics_figure() {
        let dir = tempfile::tempdir().unwrap();
        let t: Vec<f64> = (0..200).map(|k| k as f64 * 0.005).collect();
        let v: Vec<f64> = t.iter().map(|t| (1.0 + (12.0 * t).sin()) * 0.05).collect();
        let a: Vec<f64> = t.iter().map(|t| 0.6 * (12.0 * t).cos()).collect();
        let x: Vec<f64> = t.iter().map(|t| 0.05 * t).collect();
        let s = |label: &str| Series { label: label.into(), t: &t, a: &a, v: &v, x: &x };
        let files = kinematics(&dir.path().join("fig"), "Test figure", &[s("one"), s("two")]).unwrap();
        check(&files, "Test figure", "speed v₁, m/s");
    }

    #[test]
    fn xy_heatmap_and_scatter_figures() {
        let dir = tempfile::tempdir().unwrap();
        let x: Vec<f64> = (1..=20).map(f64::from).collect();
        let y: Vec<f64> = x.iter().map(|f| 0.015 * f).collect();
        let curves = [
            Curve { label: "data".into(), x: &x, y: &y, style: Style::Markers },
            Curve { label: "closed form".into(), x: &x, y: &y, style: Style::Reference },
        ];
        for (log_x, log_y) in [(false, false), (true, false), (true, true)] {
            let scale = Scale { log_x, log_y };
            let stem = dir.path().join(format!("xy{log_x}{log_y}"));
            let files = xy(&stem, "Speed sweep", "f, Hz", "speed, m/s", &curves, scale).unwrap();
            check(&files, "Speed sweep", "closed form");
        }
        let ys = [0.1, 0.2, 0.3];
        let values: Vec<Option<f64>> = (0..60).map(|k| if k == 7 { None } else { Some(k as f64) }).collect();
        let map =
            Map { x_label: "f", y_label: "gap", value_label: "speed, m/s", xs: &x, ys: &ys, values: &values };
        check(&heatmap(&dir.path().join("map"), "Design map", &map).unwrap(), "Design map", "speed, m/s");
        let bad = Map { values: &values[..10], ..map };
        assert!(heatmap(&dir.path().join("bad"), "x", &bad).is_err());
        let panels = [Panel { y_label: "v1(kT)".into(), points: x.iter().map(|&f| (f, f.sin())).collect() }];
        check(
            &scatter(&dir.path().join("bif"), "Bifurcation", "f, Hz", &panels).unwrap(),
            "Bifurcation",
            "v1(kT)",
        );
    }
}
