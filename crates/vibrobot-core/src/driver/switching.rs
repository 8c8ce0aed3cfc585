//! The discrete side of a run, shared by the Runge–Kutta driver and the exact solver: the
//! mode, its guards with the values they carry across jumps, the jumps themselves, the restart
//! check, breakpoints, and the event log with its chattering guard.

use super::locate::carry;
use super::{Event, Observer, Options, Stats};
use crate::error::SimError;
use crate::events::{EventClass, EventKind};
use crate::hybrid::{Guard, HybridSystem};

/// The mode of a run and its guards.
pub(crate) struct Switching<M> {
    pub mode: M,
    pub guards: &'static [Guard],
    /// One value per guard: at `t`, or carried across the last jump (see [`carry`]).
    pub g_prev: Vec<f64>,
    /// Guard values at `(t, y)` when a restart or an event is handled.
    pub g_now: Vec<f64>,
    /// Work space of one value per guard.
    pub g_work: Vec<f64>,
    /// A jump or a mode change happened at `t`: check the guards before the next step.
    pub restart: bool,
    /// Time of the last logged event and the number of events in the current burst.
    last_event_t: f64,
    burst: u32,
}

/// What a jump needs of the run besides the mode: the system, the options, the observer and
/// the counters.
pub(crate) struct Context<'x, S, O> {
    pub sys: &'x S,
    pub opts: &'x Options,
    pub obs: &'x mut O,
    pub stats: &'x mut Stats,
}

impl<M: Copy + PartialEq + std::fmt::Debug> Switching<M> {
    /// The initial mode at `(t0, y)`, checked admissible, with its guards' values.
    pub fn new<S: HybridSystem<Mode = M>>(sys: &S, t0: f64, y: &[f64]) -> Result<Self, SimError> {
        let mode = sys.initial_mode(t0, y);
        sys.admissible(&mode, t0, y)?;
        let guards = sys.guards(&mode);
        let mut g_prev = vec![0.0; guards.len()];
        sys.guard_values(&mode, t0, y, &mut g_prev);
        Ok(Switching {
            mode,
            guards,
            g_now: g_prev.clone(),
            g_work: g_prev.clone(),
            g_prev,
            restart: false,
            last_event_t: f64::NEG_INFINITY,
            burst: 0,
        })
    }

    /// Guard values of the current mode at `(t, y)` into `g_now`.
    pub fn guards_now<S: HybridSystem<Mode = M>>(&mut self, sys: &S, t: f64, y: &[f64]) {
        self.g_now.resize(self.guards.len(), 0.0);
        sys.guard_values(&self.mode, t, y, &mut self.g_now);
    }

    /// Restart check: while a guard's carried value and its value at `(t, y)` differ in its
    /// direction, that guard fires now (two surfaces crossed at one instant, a forcing that
    /// jumps at a breakpoint); `entered(mode, y)` follows each jump.
    pub fn check_restart<S: HybridSystem<Mode = M>, O: Observer<S>>(
        &mut self,
        cx: &mut Context<'_, S, O>,
        t: f64,
        y: &mut [f64],
        mut entered: impl FnMut(&M, &[f64]),
    ) -> Result<(), SimError> {
        while self.restart {
            self.restart = false;
            self.guards_now(cx.sys, t, y);
            let (guards, before, now) = (self.guards, &self.g_prev, &self.g_now);
            match (0..guards.len()).find(|&i| guards[i].direction.crossed(before[i], now[i])) {
                Some(i) => {
                    self.fire(cx, i, t, y)?;
                    entered(&self.mode, y);
                }
                None => self.g_prev.copy_from_slice(&self.g_now),
            }
        }
        Ok(())
    }

    /// Applies the jump of guard `index` at `(t, y)`, logs the event, and enters the new
    /// mode; `g_prev` and `g_now` hold the guard values before the surface and at it.
    pub fn fire<S: HybridSystem<Mode = M>, O: Observer<S>>(
        &mut self,
        cx: &mut Context<'_, S, O>,
        index: usize,
        t: f64,
        y: &mut [f64],
    ) -> Result<(), SimError> {
        let old = self.guards;
        let jump = cx.sys.jump(&self.mode, index, t, y);
        if let Some(kind) = jump.kind {
            if kind.class() == EventClass::Fault {
                let message = format!("run stopped at t = {t} s: {}", kind.fault_text());
                return Err(SimError::model(t, kind.name(), None, message));
            }
            self.log_event(cx, kind, old[index].name, t, y)?;
        }
        self.mode = jump.mode;
        cx.sys.admissible(&self.mode, t, y)?;
        // The guard just handled never carries over: it starts on its far side.
        self.enter_guards(cx.sys, old, Some(index), t, y);
        self.restart = true;
        Ok(())
    }

    /// At breakpoint `t`: the mode of the next smooth piece and its guards (carried from the
    /// values at the end of the step just taken). Whether the mode changed.
    pub fn cross_breakpoint<S: HybridSystem<Mode = M>>(&mut self, sys: &S, t: f64, y: &[f64]) -> bool {
        let new_mode = sys.mode_after_breakpoint(&self.mode, t);
        if new_mode == self.mode {
            return false;
        }
        self.mode = new_mode;
        let old = self.guards;
        if sys.guards(&self.mode) != old {
            self.g_now.clone_from(&self.g_prev);
            self.enter_guards(sys, old, None, t, y);
        }
        self.restart = true;
        true
    }

    /// Counts and reports an event at `t`; a burst of more than `zeno_events` events each
    /// within `zeno_window` of the previous one is [`SimError::Chattering`].
    fn log_event<S: HybridSystem<Mode = M>, O: Observer<S>>(
        &mut self,
        cx: &mut Context<'_, S, O>,
        kind: EventKind,
        guard: &'static str,
        t: f64,
        y: &[f64],
    ) -> Result<(), SimError> {
        *cx.stats.events.entry(kind).or_insert(0) += 1;
        cx.obs.on_event(&Event { t, kind, guard, y: y.to_vec() });
        let window = cx.opts.zeno_window;
        if t - self.last_event_t <= window {
            self.burst += 1;
            if self.burst > cx.opts.zeno_events {
                return Err(SimError::Chattering { t, guard, events: self.burst, window });
            }
        } else {
            self.burst = 0;
        }
        self.last_event_t = t;
        Ok(())
    }

    /// Takes the guards of the current mode at `(t, y)`, those shared with `old` carrying
    /// their value from `g_prev` (before the surface) and `g_now` (at it), see [`carry`].
    fn enter_guards<S: HybridSystem<Mode = M>>(
        &mut self,
        sys: &S,
        old: &'static [Guard],
        skip: Option<usize>,
        t: f64,
        y: &[f64],
    ) {
        self.guards = sys.guards(&self.mode);
        self.g_work.resize(self.guards.len(), 0.0);
        sys.guard_values(&self.mode, t, y, &mut self.g_work);
        carry(old, &self.g_prev, &self.g_now, skip, self.guards, &mut self.g_work);
        std::mem::swap(&mut self.g_prev, &mut self.g_work);
    }
}
