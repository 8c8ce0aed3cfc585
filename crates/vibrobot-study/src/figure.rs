//! The figures of a study: the sweep table as a curve (one key) or a map (two keys), and the
//! bifurcation diagram, drawn from the results in memory.

use std::path::Path;

use thiserror::Error;
use vibrobot_core::Run;
use vibrobot_plot::{heatmap, scatter, xy, Curve, Map, Panel, PlotError, Scale, Series, Style};

use crate::bifurcation::Column;
use crate::grid::Grid;
use crate::table::Table;

/// A figure that could not be drawn.
#[derive(Debug, Error)]
pub enum FigureError {
    /// The table lacks a column the figure plots (its name).
    #[error("the table has no column {0:?}")]
    MissingColumn(String),
    /// The figure could not be drawn or written.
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

/// The plotted series of a run: acceleration, speed and displacement of the body, labelled.
pub fn series(label: String, run: &Run) -> Series<'_> {
    let tr = &run.trajectory;
    Series { label, t: &tr.t, a: &tr.a1, v: &tr.y[1], x: &tr.y[0] }
}

/// The axis label of the scenario key `path` from the key registry (`frequency f, Hz`), or
/// the path itself for a key it does not know.
pub fn key_label(path: &str) -> String {
    vibrobot_scenario::keys::find(path).map_or_else(|| path.to_string(), |k| k.label())
}

/// The name in a label `name, unit` (for titles: `frequency f`).
pub fn label_name(label: &str) -> &str {
    label.rsplit_once(", ").map_or(label, |(name, _)| name)
}

/// `s` with its first letter upper-case, for the start of a title.
pub fn capitalised(s: &str) -> String {
    let mut chars = s.chars();
    chars.next().map_or_else(String::new, |c| c.to_uppercase().chain(chars).collect())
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
            let mut curves = vec![Curve {
                label: "vibrobot, steady-state runs".into(),
                x: &x,
                y: &y,
                style: Style::Markers,
            }];
            if r.iter().any(|v| v.is_finite()) {
                curves.push(Curve {
                    label: "closed form m₂ r ω / (m₁ + m₂)".into(),
                    x: &x,
                    y: &r,
                    style: Style::Reference,
                });
            }
            let scale = Scale { log_x: geometric(&ax.values), log_y: false };
            let x_label = key_label(&ax.key);
            let title = format!("Steady mean speed against {}", label_name(&x_label));
            xy(stem, &title, &x_label, label, &curves, scale)?;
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
            let (x_label, y_label) = (key_label(&ax.key), key_label(&ay.key));
            let title =
                format!("Steady mean speed over {} and {}", label_name(&x_label), label_name(&y_label));
            let map = Map {
                x_label: &x_label,
                y_label: &y_label,
                value_label: label,
                missing: "the run failed (sweep.csv gives why)",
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

/// A state component as the models name it: its quantity, symbol and unit.
fn component(name: &str) -> Option<(&'static str, &'static str, &'static str)> {
    Some(match name {
        "x1" => ("body displacement", "x₁", "m"),
        "v1" => ("body speed", "v₁", "m/s"),
        "a1" => ("body acceleration", "a₁", "m/s²"),
        "x2" => ("plunger displacement", "x₂", "m"),
        "v2" => ("plunger speed", "v₂", "m/s"),
        "d" => ("relative displacement", "x₂ − x₁", "m"),
        "i" => ("coil current", "i", "A"),
        "omega" => ("rotor speed", "ω", "rad/s"),
        "phi" => ("rotor angle", "φ", "rad"),
        "cos_phi" => ("rotor angle's cosine", "cos φ", ""),
        "sin_phi" => ("rotor angle's sine", "sin φ", ""),
        "y" => ("height", "y", "m"),
        "vy" => ("vertical speed", "v_y", "m/s"),
        _ => return None,
    })
}

/// Axis label of a state component, `quantity symbol, unit` (`body speed v₁, m/s`); `at`
/// follows the symbol (`(kT)` for stroboscopic samples).
pub(crate) fn component_label(name: &str, at: &str) -> String {
    let Some((quantity, symbol, unit)) = component(name) else {
        return name.to_string();
    };
    let symbol = if symbol.contains(' ') { format!("({symbol})") } else { symbol.to_string() };
    let unit = if unit.is_empty() { String::new() } else { format!(", {unit}") };
    format!("{quantity} {symbol}{at}{unit}")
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
            y_label: component_label(n, "(kT)"),
            points: columns
                .iter()
                .filter_map(|c| c.outcome.as_ref().ok().map(|s| (c.value, s)))
                .flat_map(|(v, s)| s.iter().map(move |row| (v, row[i])))
                .collect(),
        })
        .collect();
    let how = if continuation { "each value continued from the last" } else { "each value from rest" };
    let x_label = key_label(key);
    scatter(stem, &format!("Stroboscopic map against {} ({how})", label_name(&x_label)), &x_label, &panels)?;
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
