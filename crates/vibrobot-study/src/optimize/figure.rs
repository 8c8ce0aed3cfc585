//! The figures of an optimisation: convergence, the gap to the final best, and the coarse
//! landscape with the optimiser's path drawn on it.

use std::path::Path;

use vibrobot_plot::{heatmap_with_path, xy, Curve, Map, PlotError, Scale, Style};

use super::{Landscape, Outcome, Problem, Stage};
use crate::figure::{capitalised, key_label, label_name};

/// The best feasible objective against the evaluation count, over every feasible evaluation
/// (the search's and the polish's apart).
pub fn convergence_figure(stem: &Path, p: &Problem, o: &Outcome) -> Result<(), PlotError> {
    let nan = |v: Option<f64>| v.unwrap_or(f64::NAN);
    let feasible = |stage: Stage| -> (Vec<f64>, Vec<f64>) {
        o.history
            .iter()
            .enumerate()
            .filter(|(_, r)| r.stage == stage && r.evaluation.feasible())
            .map(|(i, r)| ((i + 1) as f64, nan(r.evaluation.objective)))
            .unzip()
    };
    let n: Vec<f64> = (1..=o.history.len()).map(|i| i as f64).collect();
    let best: Vec<f64> = o.best_so_far(p).into_iter().map(nan).collect();
    let (search, polish) = (feasible(Stage::Search), feasible(Stage::Polish));
    let mut curves = vec![
        Curve { label: "each feasible evaluation".into(), x: &search.0, y: &search.1, style: Style::Markers },
        Curve { label: "best so far".into(), x: &n, y: &best, style: Style::Line },
    ];
    if !polish.0.is_empty() {
        curves.insert(
            1,
            Curve { label: "gradient polish".into(), x: &polish.0, y: &polish.1, style: Style::Markers },
        );
    }
    xy(
        stem,
        &format!("Convergence of {}", p.objective.spec()),
        "evaluation",
        p.objective.field.label,
        &curves,
        Scale::default(),
    )?;
    Ok(())
}

/// The best so far's relative gap to the final best, on a log axis, the search's part and the
/// polish's apart (none when fewer than two distinct values are above zero gap).
pub fn gap_figure(stem: &Path, p: &Problem, o: &Outcome) -> Result<(), PlotError> {
    let Some(last) = o.best().and_then(|b| b.objective) else {
        return Ok(());
    };
    let gap = |stage: Stage| -> (Vec<f64>, Vec<f64>) {
        o.history
            .iter()
            .zip(o.best_so_far(p))
            .enumerate()
            .filter(|(_, (r, b))| r.stage == stage && b.is_some())
            .map(|(i, (_, b))| {
                ((i + 1) as f64, (b.unwrap() - last).abs() / last.abs().max(f64::MIN_POSITIVE))
            })
            .filter(|(_, g)| *g > 0.0)
            .unzip()
    };
    let (search, polish) = (gap(Stage::Search), gap(Stage::Polish));
    let distinct = search.1.iter().chain(&polish.1).any(|g| *g != search.1.first().copied().unwrap_or(0.0));
    if !distinct {
        return Ok(());
    }
    let curves = [
        Curve { label: "CMA-ES search".into(), x: &search.0, y: &search.1, style: Style::Line },
        Curve { label: "gradient polish".into(), x: &polish.0, y: &polish.1, style: Style::Line },
    ];
    xy(
        stem,
        &format!("Convergence of {}: gap to the final best", p.objective.spec()),
        "evaluation",
        "|best so far - final best| / |final best|",
        &curves,
        Scale { log_y: true, ..Scale::default() },
    )?;
    Ok(())
}

/// A note for a landscape drawn at its feasible points only.
fn feasible_only(p: &Problem) -> &'static str {
    if p.constraints.is_empty() {
        ""
    } else {
        " (feasible points only)"
    }
}

/// The coarse landscape with the path of improvements drawn on it: a curve over one key, a
/// map over two.
pub fn landscape_figure(stem: &Path, p: &Problem, o: &Outcome, land: &Landscape) -> Result<(), PlotError> {
    let mut path: Vec<&[f64]> = Vec::new();
    let mut last = None;
    for (r, b) in o.history.iter().zip(o.best_so_far(p)) {
        if b.is_some() && b != last && r.evaluation.objective == b {
            path.push(&r.evaluation.values);
            last = b;
        }
    }
    match land.grid.axes.as_slice() {
        [ax] => {
            let y: Vec<f64> = land.objective.iter().map(|v| v.unwrap_or(f64::NAN)).collect();
            let (px, py): (Vec<f64>, Vec<f64>) = o
                .history
                .iter()
                .filter(|r| r.evaluation.feasible())
                .map(|r| (r.evaluation.values[0], r.evaluation.objective.unwrap_or(f64::NAN)))
                .unzip();
            let curves = [
                Curve {
                    label: format!("sweep, {} points", ax.values.len()),
                    x: &ax.values,
                    y: &y,
                    style: Style::Line,
                },
                Curve { label: "optimiser's evaluations".into(), x: &px, y: &py, style: Style::Markers },
            ];
            let x_label = key_label(&ax.key);
            let title = format!(
                "{} against {}{}",
                capitalised(label_name(p.objective.field.label)),
                label_name(&x_label),
                feasible_only(p)
            );
            xy(stem, &title, &x_label, p.objective.field.label, &curves, Scale::default())?;
        }
        [ax, ay] => {
            // Grid order has the first key slowest; the map wants rows of constant y.
            let (nx, ny) = (ax.values.len(), ay.values.len());
            let mut values = vec![None; nx * ny];
            for (k, v) in land.objective.iter().enumerate() {
                values[(k % ny) * nx + k / ny] = *v;
            }
            let (x_label, y_label) = (key_label(&ax.key), key_label(&ay.key));
            let missing = if p.constraints.is_empty() {
                "the run failed"
            } else {
                "infeasible: a constraint fails (or the run failed)"
            };
            let map = Map {
                x_label: &x_label,
                y_label: &y_label,
                value_label: p.objective.field.label,
                missing,
                xs: &ax.values,
                ys: &ay.values,
                values: &values,
            };
            let points: Vec<(f64, f64)> = path.iter().map(|v| (v[0], v[1])).collect();
            let title = format!(
                "{}: the optimiser's improvements over a {nx} × {ny} sweep",
                capitalised(label_name(p.objective.field.label))
            );
            heatmap_with_path(stem, &title, &map, &points)?;
        }
        _ => unreachable!("a landscape has one or two keys"),
    }
    Ok(())
}
