//! The figures of a study: the sweep table as a curve (one key) or a map (two keys), and the
//! bifurcation diagram, drawn from the results in memory.

use std::path::Path;

use thiserror::Error;
use vibrobot_plot::{heatmap, scatter, xy, Curve, Map, Panel, PlotError, Scale, Style};

use crate::bifurcation::Column;
use crate::grid::Grid;
use crate::table::Table;

/// A figure that could not be drawn.
#[derive(Debug, Error)]
pub enum FigureError {
    #[error("the table has no column {0:?}")]
    MissingColumn(String),
    #[error(transparent)]
    Plot(#[from] PlotError),
}

/// What [`sweep_figure`] drew.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Drawn {
    /// Mean speed against the varied key.
    Curve,
    /// Mean speed over the two varied keys.
    Map,
    /// Nothing: a grid of this many keys has no figure.
    None(usize),
}

fn column(t: &Table, name: &str) -> Result<Vec<Option<f64>>, FigureError> {
    t.column(name).ok_or_else(|| FigureError::MissingColumn(name.to_string()))
}

/// Values spaced by a constant ratio other than 1 (a logarithmic range, drawn on a log axis).
fn geometric(values: &[f64]) -> bool {
    let positive = values.iter().all(|v| *v > 0.0);
    positive && values.len() > 2 && {
        let q = values[1] / values[0];
        values.windows(2).all(|w| ((w[1] / w[0]) / q - 1.0).abs() < 1e-9) && (q - 1.0).abs() > 1e-9
    }
}

/// `stem.png` and `stem.svg` of the sweep table `t` over `grid`: the steady mean speed against
/// the varied key (1-D, with the closed form where the table has one), or a map over the two
/// keys (2-D).
pub fn sweep_figure(stem: &Path, grid: &Grid, t: &Table) -> Result<Drawn, FigureError> {
    let speed = column(t, "steady_mean_speed_m_s")?;
    let label = "steady mean speed, m/s";
    match grid.axes.as_slice() {
        [ax] => {
            let nan =
                |c: Vec<Option<f64>>| -> Vec<f64> { c.into_iter().map(|v| v.unwrap_or(f64::NAN)).collect() };
            let x = nan(column(t, &ax.key)?);
            let y = nan(speed);
            let r = nan(t.column("reference_mean_speed_m_s").unwrap_or_default());
            let mut curves = vec![Curve { label: "vibrobot".into(), x: &x, y: &y, style: Style::Markers }];
            if r.iter().any(|v| v.is_finite()) {
                curves.push(Curve {
                    label: "closed form m₂ r ω / (m₁ + m₂)".into(),
                    x: &x,
                    y: &r,
                    style: Style::Reference,
                });
            }
            let scale = Scale { log_x: geometric(&ax.values), log_y: false };
            xy(stem, &format!("Steady mean speed against {}", ax.key), &ax.key, label, &curves, scale)?;
            Ok(Drawn::Curve)
        }
        [ax, ay] => {
            // Rows are in grid order (x slowest); the map wants rows of constant y.
            let (nx, ny) = (ax.values.len(), ay.values.len());
            let mut values = vec![None; nx * ny];
            for (p, v) in column(t, "point")?.iter().zip(&speed) {
                if let Some(p) = p {
                    let p = *p as usize;
                    values[(p % ny) * nx + p / ny] = *v;
                }
            }
            let title = format!("Steady mean speed over {} and {}", ax.key, ay.key);
            let map = Map {
                x_label: &ax.key,
                y_label: &ay.key,
                value_label: label,
                xs: &ax.values,
                ys: &ay.values,
                values: &values,
            };
            heatmap(stem, &title, &map)?;
            Ok(Drawn::Map)
        }
        axes => Ok(Drawn::None(axes.len())),
    }
}

/// Axis label of a stroboscopic component.
fn component_label(name: &str) -> String {
    match name {
        "v1" => "body speed v₁(kT), m/s".to_string(),
        "d" => "relative displacement x₂ − x₁ (kT), m".to_string(),
        "v2" => "plunger speed v₂(kT), m/s".to_string(),
        other => other.to_string(),
    }
}

/// `stem.png` and `stem.svg`: one panel per component `names` of the samples in `columns`
/// against the varied `key`, titled by how each value started (`continuation` or from rest).
pub fn bifurcation_figure(
    stem: &Path,
    key: &str,
    names: &[&str],
    columns: &[Column],
    continuation: bool,
) -> Result<(), FigureError> {
    let panels: Vec<Panel> = names
        .iter()
        .enumerate()
        .map(|(i, n)| Panel {
            y_label: component_label(n),
            points: columns
                .iter()
                .filter_map(|c| c.outcome.as_ref().ok().map(|s| (c.value, s)))
                .flat_map(|(v, s)| s.iter().map(move |row| (v, row[i])))
                .collect(),
        })
        .collect();
    let how = if continuation { "continued" } else { "from rest" };
    scatter(stem, &format!("Stroboscopic map against {key} ({how})"), key, &panels)?;
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_log_range_is_geometric_and_a_linear_one_is_not() {
        assert!(geometric(&[1.0, 2.0, 4.0, 8.0]));
        assert!(!geometric(&[1.0, 2.0, 3.0]));
        assert!(!geometric(&[2.0, 2.0, 2.0]));
        assert!(!geometric(&[-1.0, -2.0, -4.0]));
        assert!(!geometric(&[1.0, 2.0]));
    }

    #[test]
    fn a_table_without_the_speed_column_names_it() {
        let grid = Grid::parse(&["excitation.frequency_hz=1,2,3".to_string()], false).unwrap();
        let t = Table { header: vec!["point".into()], rows: vec![] };
        let dir = std::env::temp_dir().join("vibrobot-figure-test-missing");
        let err = sweep_figure(&dir, &grid, &t).unwrap_err();
        assert_eq!(err.to_string(), "the table has no column \"steady_mean_speed_m_s\"");
    }
}
