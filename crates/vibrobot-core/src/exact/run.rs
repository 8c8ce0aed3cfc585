//! The exact solver's run: substeps of each mode's closed-form flow, the certified search for
//! each guard's first crossing, and the jumps, restarts and breakpoints with the Runge–Kutta
//! driver's rules (see [`crate::driver`]).

use std::ops::ControlFlow;
use std::rc::Rc;

use super::flow::ModeFlow;
use super::poly::{Poly, LEN};
use super::roots::first_crossing;
use super::system::{augmented, Affine};
use crate::driver::{carry, event_tol, overflow, validate, Event, Observer, Options, Outcome, Segment};
use crate::driver::{Stats, StopReason};
use crate::error::SimError;
use crate::events::{EventClass, EventKind};
use crate::hybrid::{Direction, Guard, HybridSystem};

/// Integrates `sys` from `(t0, y0)` to `t_end` in closed form, reporting steps and events to
/// `obs` as [`crate::driver::simulate`] does. Refuses a model that is not linear within its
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
            return Ok(Outcome { t: run.t, y: run.y, mode: run.mode, stop, stats: run.stats });
        }
    }
}

fn refusal(reason: String) -> SimError {
    SimError::Unsupported { option: "simulation.method", value: "exact", reason }
}

/// The solution on one substep, as observers see it.
struct Piece<'a> {
    t0: f64,
    t1: f64,
    flow: &'a ModeFlow,
    z0: &'a [f64],
}

impl Segment for Piece<'_> {
    fn t0(&self) -> f64 {
        self.t0
    }

    fn t1(&self) -> f64 {
        self.t1
    }

    fn eval(&self, t: f64, out: &mut [f64]) {
        self.flow.state_at(self.z0, (t - self.t0) / self.flow.h, out);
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
    mode: S::Mode,
    guards: &'static [Guard],
    /// One value per guard: at `t`, or carried across the last jump (see [`carry`]).
    g_prev: Vec<f64>,
    g_now: Vec<f64>,
    g_work: Vec<f64>,
    /// The flows of the modes met so far.
    flows: Vec<(S::Mode, Rc<ModeFlow>)>,
    next_bp: f64,
    restart: bool,
    last_event_t: f64,
    burst: u32,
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
        let mode = sys.initial_mode(t0, &y);
        sys.admissible(&mode, t0, &y)?;
        let guards = sys.guards(&mode);
        let mut g_prev = vec![0.0; guards.len()];
        sys.guard_values(&mode, t0, &y, &mut g_prev);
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
            mode,
            guards,
            g_now: g_prev.clone(),
            g_work: g_prev.clone(),
            g_prev,
            flows: Vec::new(),
            next_bp: sys.next_breakpoint(t0),
            restart: false,
            last_event_t: f64::NEG_INFINITY,
            burst: 0,
            steps_taken: 0,
            stats: Stats::default(),
            z: Vec::new(),
        })
    }

    /// The flow of the current mode, built on first use.
    fn flow(&mut self) -> Result<Rc<ModeFlow>, SimError> {
        if let Some((_, f)) = self.flows.iter().find(|(m, _)| *m == self.mode) {
            return Ok(f.clone());
        }
        let affine =
            Affine::of(self.sys, &self.mode, self.w).map_err(|r| refusal(format!("this model: {r}")))?;
        let flow = Rc::new(ModeFlow::new(&affine, self.h_max));
        self.flows.push((self.mode, flow.clone()));
        Ok(flow)
    }

    /// One substep: to its end, or to the first crossing on it and its jump.
    fn advance(&mut self) -> Result<Option<StopReason>, SimError> {
        self.check_restart()?;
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
        let tol = event_tol(self.opts, t_stop) / flow.h;
        let crossing = self.first_crossing(&flow, s_end, tol)?;
        self.stats.accepted_steps += 1;
        let cf = match crossing {
            Some((index, before, past)) => {
                let piece = Piece { t0: t, t1: t + before * flow.h, flow: &flow, z0: &self.z };
                let cf = self.obs.on_step(self.sys, &self.mode, &piece);
                flow.state_at(&self.z, past, &mut self.y);
                self.t = (t + past * flow.h).min(t_stop);
                overflow(self.sys, self.t, &self.y, &[])?;
                if cf.is_continue() {
                    self.g_now.resize(self.guards.len(), 0.0);
                    self.sys.guard_values(&self.mode, self.t, &self.y, &mut self.g_now);
                    self.fire(index)?;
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
                let piece = Piece { t0: t, t1, flow: &flow, z0: &self.z };
                let cf = self.obs.on_step(self.sys, &self.mode, &piece);
                self.t = t1;
                overflow(self.sys, t1, &self.y, &[])?;
                if cf.is_continue() {
                    self.sys.guard_values(&self.mode, t1, &self.y, &mut self.g_prev);
                    if lands && t_stop == self.next_bp && t1 < self.t_end {
                        self.cross_breakpoint();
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
        for (i, guard) in self.guards.iter().enumerate() {
            flow.guard_poly(i, &self.z, &mut p);
            if guard.direction == Direction::Down {
                p.iter_mut().for_each(|c| *c = -*c);
            }
            p[0] = match guard.direction {
                Direction::Up => self.g_prev[i],
                Direction::Down => -self.g_prev[i],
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

    /// At breakpoint `t`: the mode of the next smooth piece, its guards (carried from the
    /// values at the end of the substep just taken), and the next breakpoint.
    fn cross_breakpoint(&mut self) {
        let new_mode = self.sys.mode_after_breakpoint(&self.mode, self.t);
        if new_mode != self.mode {
            self.mode = new_mode;
            let old = self.guards;
            if self.sys.guards(&self.mode) != old {
                self.g_now.clone_from(&self.g_prev);
                self.enter_guards(old, None);
            }
            self.restart = true;
        }
        self.next_bp = self.sys.next_breakpoint(self.t);
    }

    /// While a guard's carried value and its value at `(t, y)` differ in its direction, that
    /// guard fires now.
    fn check_restart(&mut self) -> Result<(), SimError> {
        while self.restart {
            self.restart = false;
            self.g_now.resize(self.guards.len(), 0.0);
            self.sys.guard_values(&self.mode, self.t, &self.y, &mut self.g_now);
            let (guards, before, now) = (self.guards, &self.g_prev, &self.g_now);
            match (0..guards.len()).find(|&i| guards[i].direction.crossed(before[i], now[i])) {
                Some(i) => self.fire(i)?,
                None => self.g_prev.copy_from_slice(&self.g_now),
            }
        }
        Ok(())
    }

    /// Applies the jump of guard `index` at `(t, y)`, logs the event, and enters the new mode.
    fn fire(&mut self, index: usize) -> Result<(), SimError> {
        let old = self.guards;
        let jump = self.sys.jump(&self.mode, index, self.t, &mut self.y);
        if let Some(kind) = jump.kind {
            if kind.class() == EventClass::Fault {
                let message = format!("run stopped at t = {} s: {}", self.t, kind.fault_text());
                return Err(SimError::model(self.t, kind.name(), None, message));
            }
            self.log_event(kind, old[index].name)?;
        }
        self.mode = jump.mode;
        self.sys.admissible(&self.mode, self.t, &self.y)?;
        self.enter_guards(old, Some(index));
        self.restart = true;
        Ok(())
    }

    /// Counts and reports an event; a burst of more than `zeno_events` events each within
    /// `zeno_window` of the previous one is [`SimError::Chattering`].
    fn log_event(&mut self, kind: EventKind, guard: &'static str) -> Result<(), SimError> {
        let t = self.t;
        *self.stats.events.entry(kind).or_insert(0) += 1;
        self.obs.on_event(&Event { t, kind, guard, y: self.y.clone() });
        if t - self.last_event_t <= self.opts.zeno_window {
            self.burst += 1;
            if self.burst > self.opts.zeno_events {
                return Err(SimError::Chattering {
                    t,
                    guard,
                    events: self.burst,
                    window: self.opts.zeno_window,
                });
            }
        } else {
            self.burst = 0;
        }
        self.last_event_t = t;
        Ok(())
    }

    /// Takes the guards of the current mode at `(t, y)`, those shared with `old` carrying
    /// their value (see [`carry`]).
    fn enter_guards(&mut self, old: &'static [Guard], skip: Option<usize>) {
        self.guards = self.sys.guards(&self.mode);
        self.g_work.resize(self.guards.len(), 0.0);
        self.sys.guard_values(&self.mode, self.t, &self.y, &mut self.g_work);
        carry(old, &self.g_prev, &self.g_now, skip, self.guards, &mut self.g_work);
        std::mem::swap(&mut self.g_prev, &mut self.g_work);
    }
}
