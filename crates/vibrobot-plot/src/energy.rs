//! The energy figure of a run: the actuator's cumulative work with the cumulative losses
//! stacked under it, the stored energy, and the balance residual, in three panels over time.

use std::path::{Path, PathBuf};

use crate::smooth::smooth;
use crate::{stacked_xy, Axes, Curve, PlotError, Scale, Style};

/// The cumulative account of a run, sampled at times `t` (J).
pub struct Account<'a> {
    /// Sample times, s.
    pub t: &'a [f64],
    /// The actuator's cumulative work, J.
    pub input: &'a [f64],
    /// Each loss by name, cumulative; those below `1e-9` of the largest input work are left
    /// out of the stack (they stay in the sum that meets the input work).
    pub losses: &'a [(&'a str, Vec<f64>)],
    /// Stored energy minus that at the start.
    pub stored: &'a [f64],
    /// The balance residual: input work minus losses minus stored-energy change, J.
    pub residual: &'a [f64],
}

/// Writes `STEM.png` and `STEM.svg`. The top panel stacks the losses: each curve is the sum of
/// the losses up to it (`+ name`), and the stored-energy change on top of them all meets the
/// input work where the balance closes. Without losses, input work and stored energy share the
/// top panel.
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
        (format!("balance residual, 1e{exponent} J"), a.residual.iter().map(|r| r / scale).collect())
    } else {
        ("balance residual, J".to_string(), a.residual.to_vec())
    };
    // The account is sampled once per integrator step: drawn through a monotone cubic, the
    // curves have no kinks at the samples (and no wiggles between them).
    let t = smooth(a.t, a.t).0;
    let drawn = |y: &[f64]| smooth(a.t, y).1;
    let (input, stored, with_stored, residual) =
        (drawn(a.input), drawn(a.stored), drawn(&with_stored), drawn(&residual));
    let stacked: Vec<(String, Vec<f64>)> =
        stacked.iter().map(|(label, y)| (label.clone(), drawn(y))).collect();
    let line = |label: &str, y| Curve { label: label.into(), x: &t, y, style: Style::Line };
    let bottom = [line("input work − losses − stored change", &residual)];
    if stacked.is_empty() {
        // Nothing is lost: the losses panel would repeat the stored energy, so work and stored
        // energy share one panel.
        let top = [
            line("input work", &input),
            Curve {
                label: "stored energy change (no losses)".into(),
                x: &t,
                y: &stored,
                style: Style::Reference,
            },
        ];
        let panels = [Axes { y_label: "energy, J", curves: &top }, Axes { y_label: &unit, curves: &bottom }];
        return stacked_xy(stem, title, "time t, s", &panels, Scale::default());
    }
    let mut top = vec![line("input work", &input)];
    top.extend(stacked.iter().map(|(label, y)| line(label, y)));
    top.push(Curve {
        label: "all losses + stored change".into(),
        x: &t,
        y: &with_stored,
        style: Style::Reference,
    });
    let middle = [line("stored energy change", &stored)];
    let panels = [
        Axes { y_label: "work, losses stacked, J", curves: &top },
        Axes { y_label: "stored energy change, J", curves: &middle },
        Axes { y_label: &unit, curves: &bottom },
    ];
    stacked_xy(stem, title, "time t, s", &panels, Scale::default())
}
