//! The computations of the API: a run that keeps its samples and events, and a sweep (the
//! study crate's); each bounded by its request's [`Budget`].

use std::ops::ControlFlow;
use std::sync::atomic::AtomicBool;

use axum::http::StatusCode;
use serde_json::{json, Value as JsonValue};
use vibrobot_core::analysis::Sink;
use vibrobot_core::spec::Key;
use vibrobot_core::{Budget, Event};
use vibrobot_scenario::output::summary_json;
use vibrobot_scenario::{Model, Scenario};
use vibrobot_study::{Axis, Grid, PointError, Study, StudyOptions};

use crate::bounds::RunSize;
use crate::errors::ApiError;
use crate::Limits;

/// Keeps the samples and events of a run.
pub struct Collect {
    max_events: usize,
    pub t: Vec<f64>,
    pub y: Vec<Vec<f64>>,
    pub a1: Vec<f64>,
    pub events: Vec<Event>,
}

impl Collect {
    fn new(columns: usize, limits: &Limits) -> Self {
        Collect {
            max_events: limits.max_events,
            t: Vec::new(),
            y: vec![Vec::new(); columns],
            a1: Vec::new(),
            events: Vec::new(),
        }
    }
}

impl Sink for Collect {
    fn sample(&mut self, t: f64, y: &[f64], a1: f64) -> ControlFlow<()> {
        self.t.push(t);
        for (col, v) in self.y.iter_mut().zip(y) {
            col.push(*v);
        }
        self.a1.push(a1);
        ControlFlow::Continue(())
    }

    fn event(&mut self, event: &Event) {
        if self.events.len() < self.max_events {
            self.events.push(event.clone());
        }
    }
}

/// A finished run of a request.
pub struct Done {
    pub scenario: Scenario,
    pub model: Model,
    pub notes: Vec<String>,
    pub summary: JsonValue,
    pub samples: Collect,
}

/// Builds the model of `s` and checks the size of its answer.
fn model_of(s: &Scenario, limits: &Limits) -> Result<(Model, Vec<String>), ApiError> {
    let (model, notes) = Model::from_scenario(s)?;
    let columns = model.state_names().len() + 2;
    s.check_output_size(columns)?;
    RunSize::of(s).check_output(columns, limits)?;
    Ok((model, notes))
}

/// Runs `s` to its end within `budget`, keeping the samples.
pub fn run_scenario(s: Scenario, limits: &Limits, budget: &Budget) -> Result<Done, ApiError> {
    let (model, notes) = model_of(&s, limits)?;
    let mut sink = Collect::new(model.state_names().len(), limits);
    let run = model
        .run_scenario_into_with_budget(&s, budget, &mut sink)
        .map_err(|e| ApiError::simulation(e, s.t_end(), limits.max_request_s))?;
    let summary = summary_json(&model, &s.options(), &run);
    Ok(Done { scenario: s, model, notes, summary, samples: sink })
}

/// The steady mean speed of `base` at each of `xs` of the real key `key`: the study crate's
/// sweep ([`Study`], with `vibrobot sweep`'s steady-state settings) on `threads` threads,
/// every point within `budget` (one budget for the whole sweep); the first failing point, in
/// sweep order, fails the sweep.
pub fn sweep_speeds(
    base: &Scenario,
    key: &'static Key,
    xs: &[f64],
    threads: usize,
    limits: &Limits,
    budget: &Budget,
) -> Result<Vec<JsonValue>, ApiError> {
    let grid = Grid { axes: vec![Axis { key: key.path.to_string(), values: xs.to_vec() }] };
    let study = Study::of_scenario(base.clone(), "request", grid, StudyOptions::default())
        .map_err(|e| ApiError::bad("key", json!(key.path), e.to_string()))?
        .within(budget.clone());
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(threads.clamp(1, xs.len().max(1)))
        .build()
        .map_err(|e| ApiError::new(StatusCode::INTERNAL_SERVER_ERROR, format!("no sweep threads: {e}")))?;
    let indices: Vec<usize> = (0..xs.len()).collect();
    // Every point runs (the budget stops them all within one step): the flag of points skipped
    // unstarted is never set.
    let rows = pool.install(|| study.run(&indices, &AtomicBool::new(false), &|| {}));
    rows.into_iter()
        .map(|row| {
            let x = row.values[0];
            match row.outcome {
                Ok(p) => Ok(json!({ "x": x, "steady_mean_speed_m_s": p.steady.steady_mean_speed_m_s })),
                Err(PointError::Scenario(e)) => {
                    Err(ApiError::scenario(e, |k| (k == key.path).then(|| json!(x))))
                }
                Err(PointError::Simulation(e)) => {
                    let t_end = study.scenario(row.index).map_or(base.t_end(), |p| p.t_end());
                    let mut err = ApiError::simulation(e, t_end, limits.max_request_s);
                    err.message = format!("at {} = {x}: {}", key.path, err.message);
                    Err(err)
                }
            }
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use std::sync::atomic::AtomicBool;
    use std::sync::Arc;
    use std::time::{Duration, Instant};

    use super::*;
    use crate::errors::Stopped;
    use crate::SCENARIOS;

    fn fig7() -> Scenario {
        let (_, text) = SCENARIOS.iter().find(|(n, _)| *n == "fig7_solenoid_6hz_3s").unwrap();
        Scenario::parse(text, "fig7", &[]).unwrap()
    }

    #[test]
    fn a_run_stops_at_its_first_step_once_cancelled_or_out_of_time() {
        let limits = Limits::default();
        assert!(run_scenario(fig7(), &limits, &Budget::default()).is_ok());
        let cancelled = Budget { cancel: Some(Arc::new(AtomicBool::new(true))), deadline: None };
        let e = run_scenario(fig7(), &limits, &cancelled).err().expect("cancelled");
        assert_eq!(e.stopped, Some(Stopped::Cancelled), "{e:?}");
        let late = Budget { cancel: None, deadline: Some(Instant::now() - Duration::from_millis(1)) };
        let e = run_scenario(fig7(), &limits, &late).err().expect("out of time");
        assert_eq!(
            (e.stopped, e.key.as_deref()),
            (Some(Stopped::OutOfTime), Some("simulation.t_end_s")),
            "{e:?}"
        );
        // A sweep shares one budget over its points.
        let key = vibrobot_scenario::keys::find("excitation.frequency_hz").unwrap();
        let e = sweep_speeds(&fig7(), key, &[5.0, 6.0], 2, &limits, &cancelled).expect_err("cancelled");
        assert_eq!(e.stopped, Some(Stopped::Cancelled));
        let e = sweep_speeds(&fig7(), key, &[5.0, 6.0], 2, &limits, &late).expect_err("out of time");
        assert_eq!(e.stopped, Some(Stopped::OutOfTime));
        assert!(e.message.starts_with("at excitation.frequency_hz = 5: the run was stopped"), "{e:?}");
        assert!(sweep_speeds(&fig7(), key, &[5.0, 6.0], 2, &limits, &Budget::default()).is_ok());
    }
}
