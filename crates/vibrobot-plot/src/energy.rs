//! The energy figure of a run: the actuator's cumulative work with the cumulative losses
//! stacked under it, the stored energy, and the balance residual, in three panels over time.

use std::path::{Path, PathBuf};

use crate::{stacked_xy, Axes, Curve, PlotError, Scale, Style};

/// The cumulative account of a run, sampled at times `t` (J).
pub struct Account<'a> {
    pub t: &'a [f64],
    pub input: &'a [f64],
    /// Each loss by name, cumulative; those below `1e-9` of the largest input work are left
    /// out of the stack (they stay in the sum that meets the input work).
    pub losses: &'a [(&'a str, Vec<f64>)],
    /// Stored energy minus that at the start.
    pub stored: &'a [f64],
    pub residual: &'a [f64],
}

/// Writes `STEM.png` and `STEM.svg`. The top panel stacks the losses: each curve is the sum of
/// the losses up to it (`+ name`), and the stored-energy change on top of them all meets the
/// input work where the balance closes.
pub fn energy(stem: &Path, title: &str, a: &Account) -> Result<Vec<PathBuf>, PlotError> {
    let largest = |v: &[f64]| v.iter().fold(0.0f64, |m, x| m.max(x.abs()));
    let visible = 1e-9 * largest(a.input);
    let mut stacked: Vec<(String, Vec<f64>)> = Vec::new();
    let mut sum = vec![0.0; a.t.len()];
    for (name, values) in a.losses.iter().filter(|(_, v)| largest(v) > visible) {
        for (s, v) in sum.iter_mut().zip(values) {
            *s += v;
        }
        // `plunger_damping` reads "plunger damping" in a legend.
        let name = name.replace('_', " ");
        let label = if stacked.is_empty() { name } else { format!("+ {name}") };
        stacked.push((label, sum.clone()));
    }
    let all_losses = a.losses.iter().map(|(_, v)| v).fold(vec![0.0; a.t.len()], |mut acc, v| {
        acc.iter_mut().zip(v).for_each(|(s, x)| *s += x);
        acc
    });
    let with_stored: Vec<f64> = all_losses.iter().zip(a.stored).map(|(s, e)| s + e).collect();
    // The residual in a unit its ticks can show (1e-12 J, ...).
    let exponent = largest(a.residual).log10().floor();
    let (unit, residual) = if exponent.is_finite() && exponent < -3.0 {
        let scale = 10f64.powf(exponent);
        (format!("residual [1e{exponent} J]"), a.residual.iter().map(|r| r / scale).collect())
    } else {
        ("residual [J]".to_string(), a.residual.to_vec())
    };
    let mut top = vec![Curve { label: "input work".into(), x: a.t, y: a.input, style: Style::Line }];
    top.extend(stacked.iter().map(|(label, y)| Curve {
        label: label.clone(),
        x: a.t,
        y,
        style: Style::Line,
    }));
    top.push(Curve {
        label: "all losses + stored change".into(),
        x: a.t,
        y: &with_stored,
        style: Style::Reference,
    });
    let middle = [Curve { label: "stored energy change".into(), x: a.t, y: a.stored, style: Style::Line }];
    let bottom = [Curve {
        label: "input work - losses - stored change".into(),
        x: a.t,
        y: &residual,
        style: Style::Line,
    }];
    let panels = [
        Axes { y_label: "work, losses (stacked) [J]", curves: &top },
        Axes { y_label: "stored energy [J]", curves: &middle },
        Axes { y_label: &unit, curves: &bottom },
    ];
    stacked_xy(stem, title, "t [s]", &panels, Scale::default())
}
