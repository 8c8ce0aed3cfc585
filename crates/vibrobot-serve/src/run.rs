//! The computations of the API: a run that keeps its samples and events, and a sweep's
//! runs; each bounded by its request's [`Budget`].

use std::ops::ControlFlow;

use serde_json::{json, Value as JsonValue};
use vibrobot_core::analysis::Sink;
use vibrobot_core::spec::{Key, Value};
use vibrobot_core::{Budget, Event};
use vibrobot_scenario::output::summary_json;
use vibrobot_scenario::{Model, Scenario};

use crate::bounds::RunSize;
use crate::errors::ApiError;
use crate::Limits;

/// Keeps the samples and events of a run (or nothing, for a sweep point).
pub struct Collect {
    keep: bool,
    max_events: usize,
    pub t: Vec<f64>,
    pub y: Vec<Vec<f64>>,
    pub a1: Vec<f64>,
    pub events: Vec<Event>,
}

impl Collect {
    fn new(columns: usize, keep: bool, limits: &Limits) -> Self {
        Collect {
            keep,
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
        if self.keep {
            self.t.push(t);
            for (col, v) in self.y.iter_mut().zip(y) {
                col.push(*v);
            }
            self.a1.push(a1);
        }
        ControlFlow::Continue(())
    }

    fn event(&mut self, event: &Event) {
        if self.keep && self.events.len() < self.max_events {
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
    let mut sink = Collect::new(model.state_names().len(), true, limits);
    let run = model
        .run_scenario_into_with_budget(&s, budget, &mut sink)
        .map_err(|e| ApiError::simulation(e, s.t_end(), limits.max_request_s))?;
    let summary = summary_json(&model, &s.options(), &run);
    Ok(Done { scenario: s, model, notes, summary, samples: sink })
}

/// The steady mean speed of `base` at each of `xs` of the real key `key`, within `budget`
/// (one budget for the whole sweep), computed on `threads` threads (each takes every
/// `threads`-th point); the first failing point, in sweep order, fails the sweep.
pub fn sweep_speeds(
    base: &Scenario,
    key: &'static Key,
    xs: &[f64],
    threads: usize,
    limits: &Limits,
    budget: &Budget,
) -> Result<Vec<JsonValue>, ApiError> {
    let point = |x: f64| -> Result<JsonValue, ApiError> {
        let mut p = base.clone();
        p.set(key.path, Value::Real(x)).map_err(|e| ApiError::scenario(e, |_| Some(json!(x))))?;
        let (model, _) = model_of(&p, limits)?;
        let mut sink = Collect::new(0, false, limits);
        let run = model.run_scenario_into_with_budget(&p, budget, &mut sink).map_err(|e| {
            let mut err = ApiError::simulation(e, p.t_end(), limits.max_request_s);
            err.message = format!("at {} = {x}: {}", key.path, err.message);
            err
        })?;
        Ok(json!({ "x": x, "steady_mean_speed_m_s": run.summary.steady_mean_speed_m_s }))
    };
    let threads = threads.clamp(1, xs.len().max(1));
    let mut out: Vec<Option<Result<JsonValue, ApiError>>> = (0..xs.len()).map(|_| None).collect();
    std::thread::scope(|scope| {
        let workers: Vec<_> = (0..threads)
            .map(|w| {
                let point = &point;
                scope.spawn(move || {
                    let mut done = Vec::new();
                    for i in (w..xs.len()).step_by(threads) {
                        let r = point(xs[i]);
                        let failed = r.is_err();
                        done.push((i, r));
                        if failed {
                            break; // the sweep fails; its other points are of no use
                        }
                    }
                    done
                })
            })
            .collect();
        for w in workers {
            for (i, r) in w.join().expect("a sweep point does not panic") {
                out[i] = Some(r);
            }
        }
    });
    // A point is missing only after another failed: the first error in sweep order is answered.
    out.into_iter().flatten().collect()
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
    }
}
