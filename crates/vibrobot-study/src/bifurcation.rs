//! Bifurcation diagrams: stroboscopic samples of the relative state against a parameter.
//!
//! For each value of the varied key the run discards `skip` excitation periods (the
//! transient), then records the relative state (`v1`, and for the solenoid robot `x2 - x1`,
//! `v2`) at `samples` instants `t0 + kT`. A period-n motion shows n points per value, an
//! aperiodic one a cloud. Runs start from rest (in parallel), or, with continuation, each
//! from the attractor of the previous value (in sequence, so hysteresis shows when the
//! sweep is run up and down).

use rayon::prelude::*;
use vibrobot_core::{Budget, Options};
use vibrobot_scenario::output::Num;
use vibrobot_scenario::Model;

use crate::grid::Axis;
use crate::sweep::{PointError, Study};

/// Settings of a bifurcation diagram.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct BifurcationOptions {
    /// Periods discarded before sampling.
    pub skip: usize,
    /// Stroboscopic samples kept per value.
    pub samples: usize,
    /// Start each value from the previous value's final state.
    pub continuation: bool,
}

/// Samples at one parameter value.
#[derive(Debug, Clone, PartialEq)]
pub struct Column {
    /// The varied key's value, in its unit.
    pub value: f64,
    /// `samples[k][i]`: component `i` of the relative state at sample `k`.
    pub outcome: Result<Vec<Vec<f64>>, PointError>,
}

/// Component names of the relative state of the study's base model.
pub fn component_names(study: &Study) -> Result<&'static [&'static str], PointError> {
    let s = study.scenario(0)?;
    let (model, _) = Model::from_scenario(&s)?;
    Ok(model.relative_names())
}

/// Runs the diagram over the single axis of `study`.
pub fn bifurcation(study: &Study, opts: &BifurcationOptions) -> Vec<Column> {
    bifurcation_within(study, opts, &Budget::default())
}

/// [`bifurcation`], every run under `budget`: once its flag is set, the run under way stops
/// at its next step and the values not yet run fail at once ([`vibrobot_core::SimError::Cancelled`]).
pub fn bifurcation_within(study: &Study, opts: &BifurcationOptions, budget: &Budget) -> Vec<Column> {
    let axis: &Axis = &study.grid.axes[0];
    let point = |i: usize, y0: Option<&[f64]>| -> Result<(Vec<Vec<f64>>, Vec<f64>), PointError> {
        let s = study.scenario(i)?;
        let (model, _) = Model::from_scenario(&s)?;
        let options = Options { budget: budget.clone(), ..s.options() };
        Ok(model.stroboscope(y0, &options, opts.skip, opts.samples)?)
    };
    if opts.continuation {
        let mut state: Option<Vec<f64>> = None;
        (0..axis.values.len())
            .map(|i| {
                let r = point(i, state.as_deref());
                let outcome = r.map(|(samples, last)| {
                    state = Some(last);
                    samples
                });
                Column { value: axis.values[i], outcome }
            })
            .collect()
    } else {
        (0..axis.values.len())
            .into_par_iter()
            .map(|i| Column { value: axis.values[i], outcome: point(i, None).map(|(s, _)| s) })
            .collect()
    }
}

/// The diagram's data as CSV: `value,sample,<components>,error`.
pub fn render(key: &str, names: &[&str], columns: &[Column]) -> String {
    let mut out = format!("{key},sample,{},error\n", names.join(","));
    for c in columns {
        match &c.outcome {
            Ok(samples) => {
                for (k, s) in samples.iter().enumerate() {
                    let vals: Vec<String> = s.iter().map(|v| Num(*v).to_string()).collect();
                    out += &format!("{},{k},{},\n", Num(c.value), vals.join(","));
                }
            }
            Err(e) => {
                out += &format!(
                    "{},,{},\"{}\"\n",
                    c.value,
                    ",".repeat(names.len() - 1),
                    e.to_string().replace('"', "\"\"")
                );
            }
        }
    }
    out
}
