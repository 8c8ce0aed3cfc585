//! Design optimisation: the scenario values, within bounds, that maximise or minimise one
//! numeric field of the steady state, subject to limits on other fields.
//!
//! The search runs in the unit box `u ∈ [0, 1]^n` of the bounds (`value = lo + u (hi − lo)`,
//! rounded for a count key), so keys of different units are searched alike. It is
//! gradient-free, because stick–slip and impacts make the objective kinked: CMA-ES
//! ([`cmaes`]) with IPOP restarts (each restart from a uniformly drawn mean with twice the
//! population, after the search distribution has shrunk below [`Settings::tol_x`], its
//! covariance has become ill-conditioned, or the best value of a generation has stayed flat),
//! until the evaluation budget is spent. Each generation is evaluated in parallel; the
//! samples are drawn from one seeded generator before it, so the result depends on the seed
//! only, not on the number of threads.
//!
//! Constraints (`FIELD<=V`, `FIELD>=V`) rank the population by feasibility first (Deb's
//! rule): a point that meets every constraint beats one that does not; two that do not are
//! ordered by their total violation `Σ max(0, value − V)` (or `V − value`); only feasible
//! points are compared by the objective. A point whose run fails, or whose objective or
//! constrained field has no value, ranks last. The returned optimum is the best feasible
//! point evaluated, so it respects every constraint.

pub mod cmaes;
pub mod figure;
pub mod polish;

use std::sync::atomic::{AtomicBool, Ordering};

use rand::rngs::Xoshiro256PlusPlus;
use rand::{RngExt, SeedableRng};
use rayon::prelude::*;
use serde_json::{json, Value as Json};
use thiserror::Error;
use vibrobot_core::spec::{Domain, Key};
use vibrobot_core::steady::SteadyState;
use vibrobot_core::Budget;
use vibrobot_scenario::keys;
use vibrobot_scenario::output::Num;
use vibrobot_scenario::{Scenario, ScenarioError};

use crate::argument::{AboutArgument, Argument, ArgumentError, Flaw};
use crate::columns::{Getter, COLUMNS};
use crate::grid::{value_for, Axis, Grid};
use crate::sweep::{steady_point, OptionError, PointResult, StudyOptions};
use cmaes::Cmaes;
use polish::Polish;

/// A bad optimisation or fit set-up; every message names the argument and its value.
#[derive(Debug, Error, PartialEq)]
pub enum OptimizeError {
    /// A bound, objective or constraint that does not parse, a key bounded twice, or a bound
    /// that its key refuses.
    #[error(transparent)]
    Argument(#[from] ArgumentError),
    /// No bound given.
    #[error("nothing to vary: give at least one key and its bounds")]
    NoBounds,
    /// The base scenario is invalid.
    #[error(transparent)]
    Scenario(#[from] ScenarioError),
}

impl AboutArgument for OptimizeError {
    fn argument(&self) -> Option<&ArgumentError> {
        match self {
            OptimizeError::Argument(e) => Some(e),
            _ => None,
        }
    }
}

/// A numeric result column of a steady state ([`COLUMNS`]: a number or a count).
#[derive(Debug, Clone, Copy)]
pub struct Field {
    /// The column's name in `sweep.csv`, e.g. `steady_mean_speed_m_s`.
    pub name: &'static str,
    /// The axis label of figures (`steady mean speed, m/s`).
    pub label: &'static str,
    get: Getter,
}

impl PartialEq for Field {
    fn eq(&self, other: &Self) -> bool {
        self.name == other.name
    }
}

impl Field {
    /// The field's value at `p` (`None` where it has none, e.g. no closed form).
    pub fn value(&self, p: &PointResult) -> Option<f64> {
        self.get.number(p).filter(|v| v.is_finite())
    }

    /// The unit of the field's values (` m/s`, with its leading space; empty for a number
    /// without a unit).
    pub fn unit(&self) -> String {
        self.label.rsplit_once(", ").map_or(String::new(), |(_, unit)| format!(" {unit}"))
    }

    /// The field called `name`.
    pub fn find(name: &str) -> Option<Field> {
        fields().find(|f| f.name == name)
    }
}

/// The numeric result columns of `sweep.csv`.
fn fields() -> impl Iterator<Item = Field> {
    COLUMNS.iter().filter(|c| matches!(c.get, Getter::Real(_) | Getter::Count(_))).map(|c| Field {
        name: c.name,
        label: c.label,
        get: c.get,
    })
}

/// The flaw of a field name that is none of the numeric fields.
fn unknown_field(name: &str) -> Flaw {
    let known = fields().map(|f| f.name).collect::<Vec<_>>().join(", ");
    Flaw::UnknownField { field: name.trim().into(), known }
}

fn number(s: &str) -> Option<f64> {
    s.trim().parse::<f64>().ok().filter(|v| v.is_finite())
}

/// One varied key and its bounds.
#[derive(Debug, Clone, PartialEq)]
pub struct Bound {
    /// The varied key; it takes a real number or a count.
    pub key: &'static Key,
    /// Lower bound, in the key's unit.
    pub lo: f64,
    /// Upper bound, in the key's unit (`> lo`).
    pub hi: f64,
}

impl Bound {
    /// Whether `x` lies on (or beyond) one of the bounds.
    pub fn at_bound(&self, x: f64) -> bool {
        x <= self.lo || x >= self.hi
    }

    /// Parses `KEY=LO:HI` (a key that takes a number, `LO < HI`).
    pub fn parse(spec: &str) -> Result<Bound, ArgumentError> {
        let flawed = |flaw| ArgumentError::new(Argument::Bounds, spec, flaw);
        let syntax = || flawed(Flaw::Syntax("KEY=LO:HI"));
        let (name, range) = spec.split_once('=').ok_or_else(syntax)?;
        let (lo, hi) = range.split_once(':').ok_or_else(syntax)?;
        let name = name.trim();
        let key = keys::find(name).ok_or_else(|| flawed(Flaw::UnknownKey(name.into())))?;
        if !matches!(key.domain, Domain::Real(_) | Domain::Count { .. }) {
            let takes = key.domain.describe();
            return Err(flawed(Flaw::NotNumeric { key: name.into(), takes }));
        }
        let num = |s: &str| number(s).ok_or_else(|| flawed(Flaw::NotANumber(s.trim().into())));
        let (lo, hi) = (num(lo)?, num(hi)?);
        if lo >= hi {
            return Err(flawed(Flaw::Inverted { lo, hi }));
        }
        Ok(Bound { key, lo, hi })
    }

    /// The value at `u` in `[0, 1]` (whole for a count key).
    pub fn value(&self, u: f64) -> f64 {
        let v = self.lo + u * (self.hi - self.lo);
        match self.key.domain {
            Domain::Count { .. } => v.round(),
            _ => v,
        }
    }

    /// `u` of `value`.
    pub fn unit(&self, value: f64) -> f64 {
        (value - self.lo) / (self.hi - self.lo)
    }

    /// `KEY=LO:HI`, as given.
    pub fn spec(&self) -> String {
        format!("{}={}:{}", self.key.path, self.lo, self.hi)
    }
}

/// Parses the bounds of every varied key, `KEY=LO:HI`; a key may appear once.
pub fn parse_bounds(specs: &[String]) -> Result<Vec<Bound>, OptimizeError> {
    let mut bounds: Vec<Bound> = Vec::new();
    for s in specs {
        let b = Bound::parse(s)?;
        if bounds.iter().any(|c| c.key.path == b.key.path) {
            return Err(ArgumentError::new(Argument::Bounds, s, Flaw::Duplicate(b.key.path.into())).into());
        }
        bounds.push(b);
    }
    if bounds.is_empty() {
        return Err(OptimizeError::NoBounds);
    }
    Ok(bounds)
}

/// Maximise or minimise.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Sense {
    /// Maximise (`max:FIELD`).
    Max,
    /// Minimise (`min:FIELD`).
    Min,
}

/// What to optimise: `max:FIELD` or `min:FIELD`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Objective {
    /// Maximise or minimise.
    pub sense: Sense,
    /// The field optimised.
    pub field: Field,
}

impl Objective {
    /// Parses `max:FIELD` or `min:FIELD` (a numeric field of `sweep.csv`).
    pub fn parse(spec: &str) -> Result<Objective, ArgumentError> {
        let flawed = |flaw| ArgumentError::new(Argument::Objective, spec, flaw);
        let syntax = || flawed(Flaw::Syntax("max:FIELD or min:FIELD"));
        let (sense, name) = spec.split_once(':').ok_or_else(syntax)?;
        let sense = match sense.trim() {
            "max" => Sense::Max,
            "min" => Sense::Min,
            _ => return Err(syntax()),
        };
        let field = Field::find(name.trim()).ok_or_else(|| flawed(unknown_field(name)))?;
        Ok(Objective { sense, field })
    }

    /// `max:FIELD` or `min:FIELD`.
    pub fn spec(&self) -> String {
        format!("{}:{}", if self.sense == Sense::Max { "max" } else { "min" }, self.field.name)
    }

    /// The value to minimise.
    fn score(&self, v: f64) -> f64 {
        match self.sense {
            Sense::Max => -v,
            Sense::Min => v,
        }
    }
}

/// A limit on a field: `FIELD<=V` or `FIELD>=V`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Constraint {
    /// The limited field.
    pub field: Field,
    /// `true` for `<=`.
    pub at_most: bool,
    /// The limit, in the field's unit.
    pub limit: f64,
}

impl Constraint {
    /// Parses `FIELD<=V` or `FIELD>=V` (a numeric field of `sweep.csv`, a finite number).
    pub fn parse(spec: &str) -> Result<Constraint, ArgumentError> {
        let flawed = |flaw| ArgumentError::new(Argument::Constraint, spec, flaw);
        let (name, limit, at_most) = if let Some((a, b)) = spec.split_once("<=") {
            (a, b, true)
        } else if let Some((a, b)) = spec.split_once(">=") {
            (a, b, false)
        } else {
            return Err(flawed(Flaw::Syntax("FIELD<=VALUE or FIELD>=VALUE")));
        };
        let field = Field::find(name.trim()).ok_or_else(|| flawed(unknown_field(name)))?;
        let limit = number(limit).ok_or_else(|| flawed(Flaw::NotANumber(limit.trim().into())))?;
        Ok(Constraint { field, at_most, limit })
    }

    /// `FIELD<=V` or `FIELD>=V`.
    pub fn spec(&self) -> String {
        format!("{}{}{}", self.field.name, if self.at_most { "<=" } else { ">=" }, self.limit)
    }

    /// How far `value` lies outside the limit (0 inside; infinite without a value).
    fn violation(&self, value: Option<f64>) -> f64 {
        match value {
            None => f64::INFINITY,
            Some(v) if self.at_most => (v - self.limit).max(0.0),
            Some(v) => (self.limit - v).max(0.0),
        }
    }
}

/// An optimisation problem: the base scenario, the bounds, the objective and the limits.
#[derive(Debug, Clone)]
pub struct Problem {
    /// The scenario the varied keys are set in.
    pub base: Scenario,
    /// The varied keys and their bounds, in the order of a point's coordinates.
    pub bounds: Vec<Bound>,
    /// What is maximised or minimised.
    pub objective: Objective,
    /// The limits every returned optimum meets.
    pub constraints: Vec<Constraint>,
    /// The steady-state settings of every evaluation (its time limit the scenario's).
    pub options: StudyOptions,
}

/// One evaluated point.
#[derive(Debug, Clone, PartialEq)]
pub struct Evaluation {
    /// The point in the unit box.
    pub u: Vec<f64>,
    /// The values of the varied keys, in their units.
    pub values: Vec<f64>,
    /// The objective field's value (`None`: the run failed or the field has no value).
    pub objective: Option<f64>,
    /// The value of each constrained field.
    pub constrained: Vec<Option<f64>>,
    /// Total constraint violation (0: feasible; infinite: failed or no value).
    pub violation: f64,
    /// Why the run failed, if it did.
    pub error: Option<String>,
}

impl Evaluation {
    /// Whether the point meets every constraint and has an objective value.
    pub fn feasible(&self) -> bool {
        self.violation == 0.0 && self.objective.is_some()
    }
}

impl Problem {
    /// A problem whose bounds are valid values of their keys in `base` (both ends are tried).
    pub fn new(
        base: Scenario,
        bounds: Vec<Bound>,
        objective: Objective,
        constraints: Vec<Constraint>,
        options: StudyOptions,
    ) -> Result<Problem, OptimizeError> {
        for b in &bounds {
            for v in [b.lo, b.hi] {
                base.clone()
                    .set(b.key.path, value_for(b.key, b.value(b.unit(v))))
                    .map_err(|e| ArgumentError::new(Argument::Bounds, &b.spec(), Flaw::OutOfRange(e)))?;
            }
        }
        Ok(Problem { base, bounds, objective, constraints, options })
    }

    /// The scenario at the key values `values` (set together, then checked).
    pub fn scenario(&self, values: &[f64]) -> Result<Scenario, ScenarioError> {
        let mut s = self.base.clone();
        s.set_all(self.bounds.iter().zip(values).map(|(b, v)| (b.key.path, value_for(b.key, *v))))?;
        Ok(s)
    }

    /// Runs the point `u` of the unit box.
    pub fn evaluate(&self, u: &[f64]) -> Evaluation {
        self.evaluate_point(u).0
    }

    /// [`Self::evaluate`], with the steady state (or why the run failed).
    pub fn evaluate_point(&self, u: &[f64]) -> (Evaluation, Result<SteadyState, String>) {
        let values: Vec<f64> = self.bounds.iter().zip(u).map(|(b, u)| b.value(*u)).collect();
        let result = self
            .scenario(&values)
            .map_err(Into::into)
            .and_then(|s| steady_point(&s, &self.options, &Budget::default()));
        let (objective, constrained, error) = match &result {
            Ok(p) => (
                self.objective.field.value(p),
                self.constraints.iter().map(|c| c.field.value(p)).collect(),
                None,
            ),
            Err(e) => (None, vec![None; self.constraints.len()], Some(e.to_string())),
        };
        let violation = if objective.is_none() {
            f64::INFINITY
        } else {
            self.constraints.iter().zip(&constrained).map(|(c, v)| c.violation(*v)).sum()
        };
        let e = Evaluation { u: u.to_vec(), values, objective, constrained, violation, error };
        (e, result.map(|p| p.steady).map_err(|e| e.to_string()))
    }

    /// Whether `a` ranks before `b`: feasibility first, then violation, then the objective.
    fn ranks_before(&self, a: &Evaluation, b: &Evaluation) -> std::cmp::Ordering {
        let score = |e: &Evaluation| e.objective.map_or(f64::INFINITY, |v| self.objective.score(v));
        a.violation.total_cmp(&b.violation).then_with(|| {
            if a.violation == 0.0 {
                score(a).total_cmp(&score(b))
            } else {
                std::cmp::Ordering::Equal
            }
        })
    }
}

/// Settings of the search.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Settings {
    /// Seed of the generator of every sample and restart mean (default 1).
    pub seed: u64,
    /// Evaluation budget (no generation is started that would exceed it; default 1000).
    /// The polish's evaluations are not counted in it.
    pub evaluations: usize,
    /// Initial step size in the unit box (default 0.3).
    pub sigma0: f64,
    /// A run restarts once its largest coordinate standard deviation (unit box) is below this
    /// (default 1e-7).
    pub tol_x: f64,
    /// Iterations of the gradient polish after the search ([`polish`]; 0: none; default 50).
    pub polish: usize,
}

impl Settings {
    /// Checks the budget against the first generation's size for `n` varied keys.
    pub fn check(&self, n: usize) -> Result<(), OptionError> {
        let min = Cmaes::default_lambda(n);
        if self.evaluations < min {
            return Err(OptionError {
                name: "evaluations",
                value: self.evaluations.to_string(),
                expected: format!("at least {min} (one generation)"),
            });
        }
        Ok(())
    }
}

impl Default for Settings {
    fn default() -> Self {
        Settings { seed: 1, evaluations: 1000, sigma0: 0.3, tol_x: 1e-7, polish: 50 }
    }
}

/// A run restarts once C's condition number exceeds this.
const MAX_CONDITION: f64 = 1e14;

/// Which part of the optimisation made an evaluation.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Stage {
    /// CMA-ES.
    Search,
    /// The gradient polish after it ([`polish`]).
    Polish,
}

/// One evaluation, in order.
#[derive(Debug, Clone, PartialEq)]
pub struct Record {
    /// The search or the polish.
    pub stage: Stage,
    /// From 0; restart `r` has population `λ₀ 2^r` (of the polish: the search's last).
    pub restart: usize,
    /// The search's generation, or the polish's iteration.
    pub generation: usize,
    /// The point and what it gave.
    pub evaluation: Evaluation,
}

/// Why the search stopped.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Stop {
    /// The evaluation budget is spent.
    Budget,
    /// Interrupted (Ctrl-C): the best so far.
    Interrupted,
}

/// The result of a search: every evaluation and the best feasible one.
#[derive(Debug, Clone, PartialEq)]
pub struct Outcome {
    /// Every evaluation, the search's then the polish's, in the order they were made.
    pub history: Vec<Record>,
    /// Index into `history` of the best feasible point (none if no point was feasible).
    pub best: Option<usize>,
    /// Why the search stopped.
    pub stop: Stop,
    /// What the gradient polish did.
    pub polish: Polish,
}

impl Outcome {
    /// The best feasible evaluation (`None` if no point was feasible).
    pub fn best(&self) -> Option<&Evaluation> {
        self.best.map(|i| &self.history[i].evaluation)
    }

    /// The best feasible objective after each evaluation (`None` before the first feasible point).
    pub fn best_so_far(&self, p: &Problem) -> Vec<Option<f64>> {
        let mut best: Option<&Evaluation> = None;
        self.history
            .iter()
            .map(|r| {
                let e = &r.evaluation;
                if e.feasible() && best.is_none_or(|b| p.ranks_before(e, b).is_lt()) {
                    best = Some(e);
                }
                best.and_then(|b| b.objective)
            })
            .collect()
    }
}

/// Number of recent generations over which a flat best value triggers a restart.
fn flat_window(n: usize, lambda: usize) -> usize {
    10 + (30 * n).div_ceil(lambda)
}

/// Minimises (or maximises) the problem's objective: CMA-ES with IPOP restarts until the
/// budget is spent or `cancel` is set, then (unless interrupted) the gradient polish of the
/// best point for `s.polish` iterations; `done` is called after each evaluation.
pub fn optimize(p: &Problem, s: &Settings, cancel: &AtomicBool, done: &(dyn Fn() + Sync)) -> Outcome {
    let (history, best, stop) = search(p, s, cancel, done);
    let mut o = Outcome { history, best, stop, polish: Polish::skipped(p, "interrupted".into()) };
    if stop == Stop::Budget {
        polish::polish(p, &mut o, s.polish, cancel, done);
    }
    o
}

/// The CMA-ES search: the history, the best feasible point's index, why it stopped.
fn search(
    p: &Problem,
    s: &Settings,
    cancel: &AtomicBool,
    done: &(dyn Fn() + Sync),
) -> (Vec<Record>, Option<usize>, Stop) {
    let n = p.bounds.len();
    let mut rng = Xoshiro256PlusPlus::seed_from_u64(s.seed);
    let mut history: Vec<Record> = Vec::new();
    let mut best: Option<usize> = None;
    let mut restart = 0;
    loop {
        let lambda = Cmaes::default_lambda(n) << restart.min(20);
        let start: Vec<f64> = (0..n).map(|_| rng.random::<f64>()).collect();
        let mut es = Cmaes::new(&start, s.sigma0, lambda);
        let mut recent: Vec<Evaluation> = Vec::new();
        for generation in 0.. {
            if cancel.load(Ordering::Relaxed) {
                return (history, best, Stop::Interrupted);
            }
            if history.len() + es.lambda() > s.evaluations {
                return (history, best, Stop::Budget);
            }
            let population = es.ask(&mut rng, 0.0, 1.0);
            let evals: Vec<Evaluation> = population
                .par_iter()
                .map(|u| {
                    let e = p.evaluate(u);
                    done();
                    e
                })
                .collect();
            let mut order: Vec<usize> = (0..evals.len()).collect();
            order.sort_by(|&a, &b| p.ranks_before(&evals[a], &evals[b]));
            let leader = evals[order[0]].clone();
            for e in evals {
                let better =
                    e.feasible() && best.is_none_or(|b| p.ranks_before(&e, &history[b].evaluation).is_lt());
                history.push(Record { stage: Stage::Search, restart, generation, evaluation: e });
                if better {
                    best = Some(history.len() - 1);
                }
            }
            es.tell(&population, &order);
            recent.push(leader);
            let window = flat_window(n, es.lambda());
            let flat = recent.len() >= window && {
                let last = &recent[recent.len() - window..];
                last.iter().all(|e| p.ranks_before(e, &last[0]).is_eq() && e.objective == last[0].objective)
            };
            if flat || es.spread() < s.tol_x || es.condition() > MAX_CONDITION {
                break;
            }
        }
        restart += 1;
    }
}

/// The objective over a coarse grid of the bounds.
#[derive(Debug, Clone, PartialEq)]
pub struct Landscape {
    /// The grid of the varied keys, in their units, the bounds included.
    pub grid: Grid,
    /// At each grid point (row-major, first key slowest); `None` where the point fails a
    /// constraint or its run.
    pub objective: Vec<Option<f64>>,
}

/// The landscape on `points` values per key (ends included), in parallel; points not
/// started once `cancel` is set are left `None`.
pub fn landscape(p: &Problem, points: usize, cancel: &AtomicBool) -> Landscape {
    let points = points.max(2);
    let units: Vec<f64> = (0..points).map(|i| i as f64 / (points - 1) as f64).collect();
    let unit_grid = Grid {
        axes: p.bounds.iter().map(|b| Axis { key: b.key.path.into(), values: units.clone() }).collect(),
    };
    let objective = (0..unit_grid.len())
        .into_par_iter()
        .map(|i| {
            if cancel.load(Ordering::Relaxed) {
                return None;
            }
            let e = p.evaluate(&unit_grid.point(i));
            e.objective.filter(|_| e.feasible())
        })
        .collect();
    let grid = Grid {
        axes: p
            .bounds
            .iter()
            .map(|b| Axis { key: b.key.path.into(), values: units.iter().map(|u| b.value(*u)).collect() })
            .collect(),
    };
    Landscape { grid, objective }
}

fn num_or_empty(v: Option<f64>) -> String {
    v.map_or(String::new(), |v| Num(v).to_string())
}

/// `history.csv`: one row per evaluation, in order: `evaluation` (from 1), `stage` (`search`
/// or `polish`), `restart`, `generation` (of the polish: its iteration), the varied keys, `objective`, the field of each constraint (headed by the
/// constraint), `violation`, `feasible`, `best_so_far` and `error`.
pub fn history_csv(p: &Problem, o: &Outcome) -> String {
    let mut header: Vec<String> = ["evaluation", "stage", "restart", "generation"].map(String::from).to_vec();
    header.extend(p.bounds.iter().map(|b| b.key.path.to_string()));
    header.push("objective".into());
    header.extend(p.constraints.iter().map(Constraint::spec));
    header.extend(["violation", "feasible", "best_so_far", "error"].map(String::from));
    let mut w = csv::Writer::from_writer(Vec::new());
    w.write_record(&header).expect("CSV into memory cannot fail");
    for (i, (r, best)) in o.history.iter().zip(o.best_so_far(p)).enumerate() {
        let e = &r.evaluation;
        let stage = match r.stage {
            Stage::Search => "search",
            Stage::Polish => "polish",
        };
        let mut f = vec![(i + 1).to_string(), stage.into(), r.restart.to_string(), r.generation.to_string()];
        f.extend(e.values.iter().map(|v| Num(*v).to_string()));
        f.push(num_or_empty(e.objective));
        f.extend(e.constrained.iter().map(|v| num_or_empty(*v)));
        f.extend([
            num_or_empty(Some(e.violation).filter(|v| v.is_finite())),
            e.feasible().to_string(),
            num_or_empty(best),
            e.error.clone().unwrap_or_default(),
        ]);
        w.write_record(&f).expect("CSV into memory cannot fail");
    }
    String::from_utf8(w.into_inner().expect("CSV into memory cannot fail")).expect("CSV of strings is UTF-8")
}

/// `optimum.json`: the best point, its objective and constraint values, the search's
/// settings and size, what the polish did, and the history of improvements.
pub fn optimum_json(p: &Problem, s: &Settings, o: &Outcome) -> Json {
    let best = o.best();
    let point: serde_json::Map<String, Json> = match best {
        Some(e) => p.bounds.iter().zip(&e.values).map(|(b, v)| (b.key.path.to_string(), json!(v))).collect(),
        None => serde_json::Map::new(),
    };
    let constraints: Vec<Json> = p
        .constraints
        .iter()
        .enumerate()
        .map(|(i, c)| {
            let value = best.and_then(|e| e.constrained[i]);
            json!({"constraint": c.spec(), "value": value, "satisfied": best.is_some()})
        })
        .collect();
    let mut improvements = Vec::new();
    let mut last = None;
    for (i, b) in o.best_so_far(p).into_iter().enumerate() {
        if b.is_some() && b != last {
            improvements.push(json!({"evaluation": i + 1, "objective": b}));
            last = b;
        }
    }
    json!({
        "objective": {
            "spec": p.objective.spec(),
            "field": p.objective.field.name,
            "value": best.and_then(|e| e.objective),
        },
        "best": if best.is_some() { Json::Object(point) } else { Json::Null },
        "constraints": constraints,
        "bounds": p.bounds.iter().map(|b| (b.key.path.to_string(), json!([b.lo, b.hi]))).collect::<serde_json::Map<_, _>>(),
        "evaluations": o.history.len(),
        "feasible_evaluations": o.history.iter().filter(|r| r.evaluation.feasible()).count(),
        "restarts": o.history.last().map_or(0, |r| r.restart + 1),
        "stop": match o.stop { Stop::Budget => "budget", Stop::Interrupted => "interrupted" },
        "method": "CMA-ES with IPOP restarts (Hansen, arXiv:1604.00772), in the unit box of the bounds; \
                   then a projected-BFGS polish on the gradient of the steady mean speed from the orbit's \
                   parameter sensitivities, where that is the objective",
        "polish": polish_json(p, &o.polish),
        "settings": {
            "seed": s.seed, "evaluations": s.evaluations, "sigma0": s.sigma0, "tol_x": s.tol_x, "polish": s.polish,
        },
        "steady_state": p.options,
        "history": improvements,
    })
}

/// The `polish` object of `optimum.json`.
fn polish_json(p: &Problem, polish: &Polish) -> Json {
    let by_key = |v: &[f64]| -> Json {
        Json::Object(p.bounds.iter().zip(v).map(|(b, v)| (b.key.path.to_string(), json!(v))).collect())
    };
    json!({
        "status": polish.status.name(),
        "reason": polish.status.reason(),
        "iterations": polish.iterations,
        "evaluations": polish.evaluations,
        "objective_before": polish.before,
        "objective_after": polish.after,
        "gradient": polish.gradient.as_deref().map(by_key),
        "at_bound": p.bounds.iter().zip(&polish.at_bound).filter(|(_, a)| **a).map(|(b, _)| b.key.path).collect::<Vec<_>>(),
    })
}
