//! The periodic orbit near the attractor a simulation reaches from rest, or near the
//! scenario's initial state ([`find`], as `vibrobot orbit` and Python's `vibrobot.orbit` search
//! it), by single or multiple shooting, and its files: `orbit.json` and the figure of one
//! orbit.

use std::path::{Path, PathBuf};

use serde_json::{json, Value as Json};
use vibrobot_core::orbit::{Orbit, OrbitError, OrbitOptions, Shooting, Stability};
use vibrobot_core::steady::Periodicity;
use vibrobot_core::{Options, SimError};
use vibrobot_plot::{stacked_xy, xy, Axes, Curve, PlotError, Scale, Style};
use vibrobot_scenario::{Model, Scenario};

use crate::sweep::StudyOptions;

/// Samples of an orbit's time history (the figure's and Python's trace).
pub const TRACE_SAMPLES: usize = 1000;

/// A periodic orbit found from the attractor, with one period of its time history.
#[derive(Debug, Clone)]
pub struct Found {
    /// The orbit: its section state, period multiple, multipliers, speed.
    pub orbit: Orbit,
    /// The steady mean speed of the simulation from rest, m/s, where its period is the orbit's
    /// (none from [`Guess::Initial`]: no simulation).
    pub steady_speed: Option<f64>,
    /// `TRACE_SAMPLES + 1` instants over one orbit, s, and the full state at each.
    pub t: Vec<f64>,
    /// `y[k]`: the full state at `t[k]`, components in the model's state order.
    pub y: Vec<Vec<f64>>,
}

/// Why no orbit was found.
#[derive(Debug, Clone, thiserror::Error, PartialEq)]
pub enum FindError {
    /// The simulation from rest failed.
    #[error("simulation failed: {0}")]
    Simulation(#[from] SimError),
    /// The motion from rest is not periodic within the time limit: a period multiple must
    /// be given (each front end names its own argument).
    #[error("the motion from rest is {motion} within simulation.t_end_s = {t_end} s: give a period multiple to look for a period-n orbit near where it ended")]
    NoPeriod {
        /// What the motion is instead: `not periodic` or `undecided`.
        motion: String,
        /// The time limit, `simulation.t_end_s`, s.
        t_end: f64,
    },
    /// Newton's method found no periodic orbit near where the simulation ended.
    #[error("no periodic orbit: {0}")]
    Orbit(#[from] OrbitError),
}

/// Where Newton's method starts.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Guess {
    /// Where the simulation from the scenario's start (at rest, or its `initial.*` state)
    /// ends, `simulation.t_end_s` or the steady state earlier; multiple shooting takes that
    /// run's section states, continued `n - 1` periods.
    #[default]
    Attractor,
    /// The scenario's start itself (`initial.*`, at `initial.t_s = 0`), with no run first;
    /// multiple shooting takes it and its images under the one-period map. The period
    /// multiple is 1 unless given.
    Initial,
}

impl Guess {
    /// `attractor` or `initial`, as the front ends spell it.
    pub fn name(&self) -> &'static str {
        match self {
            Guess::Attractor => "attractor",
            Guess::Initial => "initial",
        }
    }

    /// The guess named `name` (see [`Self::name`]).
    pub fn parse(name: &str) -> Option<Guess> {
        [Guess::Attractor, Guess::Initial].into_iter().find(|g| g.name() == name)
    }
}

/// What [`find`] looks for and how.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Search {
    /// Period multiple `n` (default: the period the simulation from rest finds; with
    /// [`Guess::Initial`], 1).
    pub multiple: Option<usize>,
    /// Newton tolerance (see [`OrbitOptions::tol`]).
    pub tol: f64,
    /// Single or multiple shooting.
    pub shooting: Shooting,
    /// Where Newton starts.
    pub guess: Guess,
}

impl Default for Search {
    /// The period found, tolerance 1e-10, single shooting from the attractor.
    fn default() -> Self {
        Search { multiple: None, tol: 1e-10, shooting: Shooting::Single, guess: Guess::Attractor }
    }
}

/// The orbit `search` asks for in `s`, every run with `opts` (the scenario's integrator
/// options, perhaps with a budget): from the attractor, the period-`multiple` orbit (default:
/// the period the simulation from rest finds) near where that simulation ends; from the
/// initial state, the period-`multiple` orbit (default 1) near it.
pub fn find(s: &Scenario, model: &Model, search: &Search, opts: &Options) -> Result<Found, FindError> {
    let (guess, n, steady_speed) = match search.guess {
        Guess::Initial => {
            let start = model.start_at_zero(None)?.unwrap_or_else(|| model.rest_state());
            (start, search.multiple.unwrap_or(1), None)
        }
        Guess::Attractor => {
            let st = model.steady(None, opts, &StudyOptions::default().steady(s), false)?;
            let found = match st.periodicity {
                Periodicity::Periodic(n) => Some(n),
                _ => None,
            };
            let n = match (search.multiple, found) {
                (Some(m), _) => m,
                (None, Some(n)) => n,
                (None, None) => {
                    return Err(FindError::NoPeriod { motion: st.periodicity.label(), t_end: s.t_end() })
                }
            };
            let speed = found.filter(|&m| m == n).map(|_| st.steady_mean_speed_m_s);
            (st.strobe_state, n, speed)
        }
    };
    let oopts =
        OrbitOptions { multiple: n, tol: search.tol, shooting: search.shooting, ..OrbitOptions::default() };
    let orbit = model.orbit(&guess, opts, &oopts)?;
    let (t, y) = model.trace(&orbit.state, n as f64 * model.period(), opts, TRACE_SAMPLES)?;
    Ok(Found { orbit, steady_speed, t, y })
}

use crate::figure::component_label;

/// `orbit.json`: the section state, the period multiple, the mean speed, the event sequence,
/// the Floquet multipliers and the stability of an orbit, with what Newton's method did (its
/// shooting, iterations and residual).
pub fn orbit_json(model: &Model, orbit: &Orbit, steady_speed: Option<f64>) -> Json {
    let names = model.state_names();
    let state: serde_json::Map<String, Json> =
        names.iter().zip(&orbit.state).map(|(n, v)| (n.to_string(), json!(v))).collect();
    let relative: serde_json::Map<String, Json> =
        model.relative_names().iter().zip(&orbit.relative).map(|(n, v)| (n.to_string(), json!(v))).collect();
    let multipliers: Vec<Json> = orbit
        .multipliers
        .iter()
        .map(|&(re, im)| json!({"re": re, "im": im, "modulus": re.hypot(im)}))
        .collect();
    let events: Vec<Json> = orbit.events.iter().map(|(t, k)| json!({"t_s": t, "kind": k.name()})).collect();
    json!({
        "robot": model.kind(),
        "parameters": model.parameters_json(),
        "period_multiple": orbit.multiple,
        "period_s": orbit.multiple as f64 * model.period(),
        "section_state": state,
        "section_relative_state": relative,
        "mean_speed_m_s": orbit.mean_speed_m_s,
        "simulated_steady_mean_speed_m_s": steady_speed,
        "multipliers": multipliers,
        "stability": match orbit.stability {
            Stability::Stable => "stable",
            Stability::Neutral => "neutral",
            Stability::Unstable => "unstable",
        },
        "multipliers_on_unit_circle": orbit.on_unit_circle(),
        "events": events,
        "tangential_events": orbit.tangential_events,
        "shooting": orbit.shooting.name(),
        "newton_iterations": orbit.iterations,
        "residual": orbit.residual,
    })
}

/// `STEM.png/.svg`: speed and displacement over one orbit; `STEM-phase.png/.svg`: the phase
/// portrait of the first two relative components (for one-component models, speed against
/// displacement).
pub fn orbit_figures(
    stem: &Path,
    title: &str,
    model: &Model,
    t: &[f64],
    y: &[Vec<f64>],
) -> Result<Vec<PathBuf>, PlotError> {
    let x0 = y.first().map_or(0.0, |s| s[0]);
    let x: Vec<f64> = y.iter().map(|s| s[0] - x0).collect();
    let v: Vec<f64> = y.iter().map(|s| s[1]).collect();
    // One colour for the orbit in both panels: the legend names the plotted function.
    let speed = [Curve { label: "the orbit".into(), x: t, y: &v, style: Style::Line }];
    let shift = [Curve { label: "the orbit".into(), x: t, y: &x, style: Style::Line }];
    let shift_label = "body displacement x₁ − x₁(0), m";
    let speed_label = component_label("v1", "");
    let panels =
        [Axes { y_label: &speed_label, curves: &speed }, Axes { y_label: shift_label, curves: &shift }];
    let mut files = stacked_xy(stem, title, "time in the orbit, s", &panels, Scale::default())?;
    let names = model.relative_names();
    let rel: Vec<Vec<f64>> = y.iter().map(|s| model.relative_state(s)).collect();
    let (px, py, lx, ly) = if names.len() >= 3 {
        let a: Vec<f64> = rel.iter().map(|r| r[1]).collect();
        let b: Vec<f64> = rel.iter().map(|r| r[2]).collect();
        (a, b, component_label(names[1], ""), component_label(names[2], ""))
    } else {
        (x.clone(), v.clone(), shift_label.to_string(), speed_label.clone())
    };
    let phase = [Curve { label: "the orbit".into(), x: &px, y: &py, style: Style::Line }];
    let phase_stem =
        stem.with_file_name(format!("{}-phase", stem.file_name().unwrap_or_default().to_string_lossy()));
    files.extend(xy(&phase_stem, &format!("{title}, phase portrait"), &lx, &ly, &phase, Scale::default())?);
    Ok(files)
}
