//! The exact solver's run: substeps of each mode's closed-form flow and the certified search
//! for each guard's first crossing; the jumps, restarts and breakpoints are the Runge–Kutta
//! driver's own ([`crate::driver`]'s `Switching`).

use std::cell::OnceCell;
use std::ops::ControlFlow;
use std::rc::Rc;

use super::flow::ModeFlow;
use super::poly::{Poly, LEN};
use super::roots::first_crossing;
use super::system::{augmented, Affine};
use crate::driver::{overflow, validate, Context, Observer, Options, Outcome, Segment};
use crate::driver::{Stats, StopReason, Switching};
use crate::error::SimError;
use crate::hybrid::{Direction, HybridSystem};
use crate::stepper::Method;

/// Integrates `sys` from `(t0, y0)` to `t_end` in closed form, reporting steps and events to
/// `obs` as [`crate::solve::simulate`] does. Refuses a model that is not linear within its
/// modes ([`SimError::Unsupported`], naming the setting).
pub fn simulate<S: HybridSystem, O: Observer<S>>(
    sys: &S,
    t0: f64,
    y0: &[f64],
    t_end: f64,
    opts: &Options,
    obs: &mut O,
) -> Result<Outcome<S::Mode>, SimError> {
    validate(opts, t0, t_end)?;
    let w = sys.linear_in_modes().map_err(refusal)?;
    assert_eq!(y0.len(), sys.dim(), "initial state has the wrong dimension");
    let mut run = Run::new(sys, t0, y0, t_end, w, opts, obs)?;
    loop {
        if let Some(stop) = run.advance()? {
            return Ok(Outcome { t: run.t, y: run.y, mode: run.sw.mode, stop, stats: run.stats });
        }
    }
}

fn refusal(reason: String) -> SimError {
    SimError::Unsupported { option: "simulation.method", value: "exact", reason }
}

/// The solution on one substep, as observers see it; the state's Taylor coefficients are
/// computed at the first `eval`.
struct Piece<'a> {
    t0: f64,
    t1: f64,
    flow: &'a ModeFlow,
    z0: &'a [f64],
    series: OnceCell<Vec<f64>>,
}

impl<'a> Piece<'a> {
    fn new(t0: f64, t1: f64, flow: &'a ModeFlow, z0: &'a [f64]) -> Self {
        Piece { t0, t1, flow, z0, series: OnceCell::new() }
    }
}

impl Segment for Piece<'_> {
    fn t0(&self) -> f64 {
        self.t0
    }

    fn t1(&self) -> f64 {
        self.t1
    }

    fn eval(&self, t: f64, out: &mut [f64]) {
        let series = self.series.get_or_init(|| self.flow.series(self.z0));
        self.flow.sum_series(series, (t - self.t0) / self.flow.h, out);
    }

    fn eval_rates(&self, t: f64, i: usize) -> [f64; 3] {
        let series = self.series.get_or_init(|| self.flow.series(self.z0));
        self.flow.series_rates(series, (t - self.t0) / self.flow.h, i)
    }
}

struct Run<'a, S: HybridSystem, O> {
    sys: &'a S,
    opts: &'a Options,
    obs: &'a mut O,
    t_end: f64,
    /// Angular frequency of the harmonic terms, rad/s.
    w: f64,
    /// Largest substep, s.
    h_max: f64,
    t: f64,
    y: Vec<f64>,
    /// The mode, its guards and their carried values.
    sw: Switching<S::Mode>,
    /// The flows of the modes met so far.
    flows: Vec<(S::Mode, Rc<ModeFlow>)>,
    next_bp: f64,
    steps_taken: u64,
    stats: Stats,
    z: Vec<f64>,
}

impl<'a, S: HybridSystem, O: Observer<S>> Run<'a, S, O> {
    fn new(
        sys: &'a S,
        t0: f64,
        y0: &[f64],
        t_end: f64,
        w: f64,
        opts: &'a Options,
        obs: &'a mut O,
    ) -> Result<Self, SimError> {
        let y = y0.to_vec();
        let sw = Switching::new(sys, t0, &y)?;
        let h_max = opts.max_step.unwrap_or_else(|| sys.max_step());
        Ok(Run {
            sys,
            opts,
            obs,
            t_end,
            w,
            h_max: if h_max.is_finite() { h_max } else { 1.0 },
            t: t0,
            y,
            sw,
            flows: Vec::new(),
            next_bp: sys.next_breakpoint(t0),
            steps_taken: 0,
            stats: Stats { method: Method::Exact, ..Stats::default() },
            z: Vec::new(),
        })
    }

    /// The flow of the current mode, built on first use.
    fn flow(&mut self) -> Result<Rc<ModeFlow>, SimError> {
        let mode = self.sw.mode;
        if let Some((_, f)) = self.flows.iter().find(|(m, _)| *m == mode) {
            return Ok(f.clone());
        }
        let affine = Affine::of(self.sys, &mode, self.w).map_err(|r| refusal(format!("this model: {r}")))?;
        let flow = Rc::new(ModeFlow::new(&affine, self.h_max));
        self.flows.push((mode, flow.clone()));
        Ok(flow)
    }

    /// One substep: to its end, or to the first crossing on it and its jump.
    fn advance(&mut self) -> Result<Option<StopReason>, SimError> {
        let mut cx = Context { sys: self.sys, opts: self.opts, obs: &mut *self.obs, stats: &mut self.stats };
        self.sw.check_restart(&mut cx, self.t, &mut self.y, |_, _| {})?;
        if self.t >= self.t_end {
            return Ok(Some(StopReason::EndTime));
        }
        if self.steps_taken >= self.opts.max_steps {
            return Err(SimError::TooManySteps { t: self.t, max_steps: self.opts.max_steps });
        }
        self.opts.budget.check(self.steps_taken, self.t)?;
        self.steps_taken += 1;
        let flow = self.flow()?;
        let t = self.t;
        let t_stop = self.t_end.min(self.next_bp);
        let lands = t + flow.h >= t_stop;
        let s_end = if lands { (t_stop - t) / flow.h } else { 1.0 };
        self.z = augmented(&self.y, self.w, t);
        // To machine precision: four ulps of t (the option `event_tol` is the Runge–Kutta
        // driver's).
        let tol = 4.0 * f64::EPSILON * t_stop.abs().max(f64::MIN_POSITIVE) / flow.h;
        let crossing = self.first_crossing(&flow, s_end, tol)?;
        self.stats.accepted_steps += 1;
        let cf = match crossing {
            Some((index, before, past)) => {
                let piece = Piece::new(t, t + before * flow.h, &flow, &self.z);
                let cf = self.obs.on_step(self.sys, &self.sw.mode, &piece);
                flow.state_at(&self.z, past, &mut self.y);
                self.t = (t + past * flow.h).min(t_stop);
                overflow(self.sys, self.t, &self.y, &[])?;
                if cf.is_continue() {
                    self.sw.guards_now(self.sys, self.t, &self.y);
                    let mut cx = Context {
                        sys: self.sys,
                        opts: self.opts,
                        obs: &mut *self.obs,
                        stats: &mut self.stats,
                    };
                    self.sw.fire(&mut cx, index, self.t, &mut self.y)?;
                }
                cf
            }
            None => {
                let t1 = if lands {
                    flow.state_at(&self.z, s_end, &mut self.y);
                    t_stop
                } else {
                    flow.advance(&self.z, &mut self.y);
                    t + flow.h
                };
                let piece = Piece::new(t, t1, &flow, &self.z);
                let cf = self.obs.on_step(self.sys, &self.sw.mode, &piece);
                self.t = t1;
                overflow(self.sys, t1, &self.y, &[])?;
                if cf.is_continue() {
                    self.sys.guard_values(&self.sw.mode, t1, &self.y, &mut self.sw.g_prev);
                    if lands && t_stop == self.next_bp && t1 < self.t_end {
                        self.sw.cross_breakpoint(self.sys, t1, &self.y);
                        self.next_bp = self.sys.next_breakpoint(t1);
                    }
                }
                cf
            }
        };
        if cf == ControlFlow::Break(()) {
            return Ok(Some(StopReason::Observer));
        }
        if self.next_bp <= self.t {
            self.next_bp = self.sys.next_breakpoint(self.t);
        }
        Ok(None)
    }

    /// The earliest crossing on the substep `[0, s_end]` (in units of the substep), as
    /// `(guard, before, past)`; ties go to the guard listed first. Each guard's polynomial
    /// starts from its value in `g_prev` (carried across a jump, as the Runge–Kutta driver's
    /// first sample): a guard that starts past its surface must come back before it can cross.
    fn first_crossing(
        &self,
        flow: &ModeFlow,
        s_end: f64,
        tol: f64,
    ) -> Result<Option<(usize, f64, f64)>, SimError> {
        let mut best: Option<(usize, f64, f64)> = None;
        let mut p: Poly = [0.0; LEN];
        for (i, guard) in self.sw.guards.iter().enumerate() {
            flow.guard_poly(i, &self.z, &mut p);
            if guard.direction == Direction::Down {
                p.iter_mut().for_each(|c| *c = -*c);
            }
            p[0] = match guard.direction {
                Direction::Up => self.sw.g_prev[i],
                Direction::Down => -self.sw.g_prev[i],
            };
            let limit = best.map_or(s_end, |b| b.2);
            let uncertified = |_| SimError::Uncertified { t: self.t, guard: guard.name };
            let mut from = 0.0;
            if p[0] > 0.0 {
                let back = p.map(|c| -c);
                match first_crossing(&back, 0.0, limit, tol).map_err(uncertified)? {
                    Some((_, past)) => from = past,
                    None => continue,
                }
            }
            if let Some((before, past)) = first_crossing(&p, from, limit, tol).map_err(uncertified)? {
                if best.is_none_or(|b| past < b.2) {
                    best = Some((i, before, past));
                }
            }
        }
        Ok(best)
    }
}
