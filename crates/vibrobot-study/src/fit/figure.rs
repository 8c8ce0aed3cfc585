//! The figure of a points fit: each reported point with its tolerance bar beside the fitted
//! model's value, numbered as the points of the file.

use std::path::{Path, PathBuf};

use vibrobot_plot::{stacked_xy, Axes, Curve, PlotError, Scale, Style};

use super::Point;

/// Writes `STEM.png` and `STEM.svg`: above, model and reported value (with its tolerance
/// bar) as fractions of the reported value; below, the normalised residual `(model −
/// reported) / tolerance` against the bar ±1. `residuals` are the fit's, point by point. A
/// point reported as 0 has no fraction and appears below only.
pub fn points(
    stem: &Path,
    title: &str,
    points: &[Point],
    residuals: &[f64],
) -> Result<Vec<PathBuf>, PlotError> {
    let n: Vec<f64> = (1..=points.len()).map(|i| i as f64).collect();
    let ratio: Vec<f64> =
        points.iter().zip(residuals).map(|(p, r)| (p.value + r * p.tolerance) / p.value).collect();
    let bars_ratio: Vec<([f64; 2], [f64; 2])> = points
        .iter()
        .zip(&n)
        .map(|(p, i)| ([*i, *i], [1.0 - p.tolerance / p.value.abs(), 1.0 + p.tolerance / p.value.abs()]))
        .collect();
    let bars_residual: Vec<([f64; 2], [f64; 2])> = n.iter().map(|i| ([*i, *i], [-1.0, 1.0])).collect();
    let ones = vec![1.0; n.len()];
    let zeros = vec![0.0; n.len()];
    let top = panel(&n, &ones, &bars_ratio, &ratio);
    let bottom = panel(&n, &zeros, &bars_residual, residuals);
    let panels = [
        Axes { y_label: "value / reported value", curves: &top },
        Axes { y_label: "(model − reported) / tolerance", curves: &bottom },
    ];
    stacked_xy(
        stem,
        title,
        "point, numbered as in the points file (fit.json and report.md list each)",
        &panels,
        Scale::default(),
    )
}

/// The curves of a panel: a bar per point, the reported level, the model's markers.
fn panel<'a>(
    n: &'a [f64],
    level: &'a [f64],
    bars: &'a [([f64; 2], [f64; 2])],
    model: &'a [f64],
) -> Vec<Curve<'a>> {
    let mut c: Vec<Curve> = bars
        .iter()
        .map(|(x, y)| Curve {
            label: "reported ± tolerance".into(),
            x: &x[..],
            y: &y[..],
            style: Style::Line,
        })
        .collect();
    c.push(Curve { label: "reported".into(), x: n, y: level, style: Style::Reference });
    c.push(Curve { label: "fitted model".into(), x: n, y: model, style: Style::Markers });
    c
}
