//! The figures of a fit: of a trace, data and model with the residuals; of reported points,
//! each point with its tolerance bar beside the fitted model's value, numbered as the points
//! of the file.

use std::path::{Path, PathBuf};

use vibrobot_plot::{stacked_xy, Axes, Curve, PlotError, Scale, Style};

use super::{Point, Trace};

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

/// Writes `STEM.png` and `STEM.svg` of a trace fit: the data and the fitted `model` (one series
/// per column of `trace`, at its times) of each column in one panel, its residuals in the
/// panel below. Every panel draws data, model and residual alike (the data in one colour, the
/// model dashed over it, the residuals in another), the y axis naming the column.
pub fn trace(stem: &Path, title: &str, trace: &Trace, model: &[Vec<f64>]) -> Result<Vec<PathBuf>, PlotError> {
    let residuals: Vec<Vec<f64>> = trace
        .columns
        .iter()
        .zip(model)
        .map(|(c, m)| m.iter().zip(&c.values).map(|(m, d)| d - m).collect())
        .collect();
    let labels: Vec<(String, String)> = trace
        .columns
        .iter()
        .map(|c| {
            let unit = super::points::column_unit(c.name);
            (crate::figure::component_label(c.name, ""), format!("data − fitted model, {unit}"))
        })
        .collect();
    let curves: Vec<[Curve; 2]> = trace
        .columns
        .iter()
        .zip(model)
        .map(|(c, m)| {
            [
                Curve { label: "data".into(), x: &trace.t, y: &c.values, style: Style::Markers },
                Curve { label: "fitted model".into(), x: &trace.t, y: m, style: Style::Reference },
            ]
        })
        .collect();
    let residual_curves: Vec<[Curve; 1]> = residuals
        .iter()
        .map(|r| [Curve { label: "data − fitted model".into(), x: &trace.t, y: r, style: Style::Markers }])
        .collect();
    let mut panels = Vec::new();
    for (i, (l, lr)) in labels.iter().enumerate() {
        panels.push(Axes { y_label: l, curves: &curves[i] });
        panels.push(Axes { y_label: lr, curves: &residual_curves[i] });
    }
    stacked_xy(stem, title, "time t, s", &panels, Scale::default())
}
