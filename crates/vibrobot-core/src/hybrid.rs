//! Hybrid dynamical systems: smooth flows in discrete modes, switched by guards.
//!
//! In mode `q` the state follows `y' = f_q(t, y)`. Each mode declares guard functions
//! `g_{q,i}(t, y)` with a crossing direction; when one crosses zero in its direction the
//! driver locates the instant, and the system's jump map gives the new mode and may reset
//! the state (`v1 := 0` when a clutch locks). Piecewise-defined forcing adds *breakpoints*:
//! instants, known in advance, where the right-hand side jumps; steps end exactly there and
//! the system may change its mode (the active level of a square wave).
//!
//! Conventions every model follows: the state starts with the body position `x1` and
//! velocity `v1` (`y[0]`, `y[1]`); `f_q` writes all components of `dy`.

use std::fmt::Debug;

use crate::error::SimError;
use crate::events::EventKind;

/// Which sign change of a guard counts as a crossing.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Direction {
    /// From `g < 0` (or `g = 0` at the start of a step) to `g > 0`.
    Up,
    /// From `g > 0` (or `g = 0` at the start of a step) to `g < 0`.
    Down,
}

impl Direction {
    /// Whether going from `before` to `after` is a crossing in this direction.
    /// `before` may be exactly zero (a surface just left); `after` must be strictly past.
    pub fn crossed(self, before: f64, after: f64) -> bool {
        match self {
            Direction::Up => before <= 0.0 && after > 0.0,
            Direction::Down => before >= 0.0 && after < 0.0,
        }
    }
}

/// A guard of a mode: its name (the same surface keeps its name across modes) and direction.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Guard {
    /// The guard surface's name, as the event log prints it.
    pub name: &'static str,
    /// The direction of crossing that fires it.
    pub direction: Direction,
}

/// The guards of `a` followed by those of `b` (`N = a.len() + b.len()`), for guard lists built
/// from the lists of a mode's parts.
pub const fn join_guards<const N: usize>(a: &[Guard], b: &[Guard]) -> [Guard; N] {
    assert!(a.len() + b.len() == N, "join_guards: N must be the sum of the lengths");
    let mut out = [PLACEHOLDER; N];
    let mut i = 0;
    while i < N {
        out[i] = if i < a.len() { a[i] } else { b[i - a.len()] };
        i += 1;
    }
    out
}

const PLACEHOLDER: Guard = Guard { name: "", direction: Direction::Up };

/// Most guards a [`GuardList`] holds.
pub const MAX_GUARDS: usize = 8;

/// A guard list of up to [`MAX_GUARDS`] built in a constant (a table of the guards of every
/// combination of a mode's parts, where the lengths differ).
#[derive(Debug, Clone, Copy)]
pub struct GuardList {
    guards: [Guard; MAX_GUARDS],
    len: usize,
}

impl GuardList {
    /// The guards of `a` followed by those of `b`.
    pub const fn join(a: &[Guard], b: &[Guard]) -> GuardList {
        assert!(a.len() + b.len() <= MAX_GUARDS, "GuardList: too many guards");
        let mut guards = [PLACEHOLDER; MAX_GUARDS];
        let mut i = 0;
        while i < a.len() + b.len() {
            guards[i] = if i < a.len() { a[i] } else { b[i - a.len()] };
            i += 1;
        }
        GuardList { guards, len: a.len() + b.len() }
    }

    /// The guards, in order.
    pub const fn as_slice(&self) -> &[Guard] {
        self.guards.split_at(self.len).0
    }
}

/// Result of a jump: the new mode and the name of the event as it appears in the log
/// (`None`: the crossing needed no action and is not logged).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Jump<M> {
    /// The mode after the jump.
    pub mode: M,
    /// The event, if it is logged.
    pub kind: Option<EventKind>,
}

/// A hybrid system the [`crate::driver`] can integrate.
pub trait HybridSystem {
    /// The discrete state.
    type Mode: Copy + PartialEq + Debug;

    /// Dimension of the continuous state.
    fn dim(&self) -> usize;

    /// Names of the state components, in order (`x1`, `v1`, ...): CSV column headers, and
    /// the names errors use. Empty: errors number the components instead.
    fn state_names(&self) -> &'static [&'static str] {
        &[]
    }

    /// Right-hand side of mode `mode`.
    fn rhs(&self, mode: &Self::Mode, t: f64, y: &[f64], dy: &mut [f64]);

    /// The state Jacobian `df/dy` of mode `mode` at `(t, y)`, row-major (`jac[i * n + j] =
    /// df_i / dy_j`), for the variational equations ([`crate::sensitivity`]). The default is
    /// [`difference_jacobian`]; a model whose right-hand side it can differentiate by hand
    /// overrides it (each such override is checked against the default in a test).
    fn jacobian(&self, mode: &Self::Mode, t: f64, y: &[f64], jac: &mut [f64]) {
        difference_jacobian(self, mode, t, y, jac);
    }

    /// Guards active in `mode`, in the order used to break ties between simultaneous events.
    fn guards(&self, mode: &Self::Mode) -> &'static [Guard];

    /// Values of all guards of `mode` at `(t, y)`, in the order of [`Self::guards`].
    fn guard_values(&self, mode: &Self::Mode, t: f64, y: &[f64], out: &mut [f64]);

    /// Jump map for guard `index` of `mode` crossing at `(t, y)`; may reset `y`.
    fn jump(&self, mode: &Self::Mode, index: usize, t: f64, y: &mut [f64]) -> Jump<Self::Mode>;

    /// Mode for a consistent start at `(t, y)`.
    fn initial_mode(&self, t: f64, y: &[f64]) -> Self::Mode;

    /// Whether the model can go on in `mode` at `(t, y)`, checked at the start and after every
    /// jump: an error ends the run (a state the model cannot represent, such as dry friction
    /// on a floor that carries no load).
    fn admissible(&self, _mode: &Self::Mode, _t: f64, _y: &[f64]) -> Result<(), SimError> {
        Ok(())
    }

    /// Largest step the driver may take (the excitation period bounds it, so that a guard
    /// that depends on time explicitly cannot be stepped over).
    fn max_step(&self) -> f64 {
        f64::INFINITY
    }

    /// First instant strictly after `t` at which the right-hand side jumps.
    fn next_breakpoint(&self, _t: f64) -> f64 {
        f64::INFINITY
    }

    /// Mode to use on the smooth piece that starts at breakpoint `t`.
    fn mode_after_breakpoint(&self, mode: &Self::Mode, _t: f64) -> Self::Mode {
        *mode
    }

    /// The premise of the exact solver ([`crate::exact`]): `Ok(w)` if in every mode the
    /// right-hand side and every guard are affine in the state and in `cos(w t)`, `sin(w t)`
    /// (piecewise-constant forcing: affine in the state alone within each mode, any `w`);
    /// otherwise the setting that makes the model nonlinear within a mode, in words
    /// (`excitation.source = coil (nonlinear within a mode)`), for the error that refuses it.
    fn linear_in_modes(&self) -> Result<f64, String> {
        Err("this model (it does not declare itself linear within its modes)".to_string())
    }
}

/// Relative size of the steps of [`difference_jacobian`].
const JACOBIAN_EPS: f64 = 1e-7;

/// `df/dy` of `sys` in `mode` at `(t, y)` by central differences of its right-hand side, one
/// column per state component, step `1e-7 max(|y_j|, 1)`: exact up to round-off where `f` is
/// linear in the state within a mode (the paper's models), error of order the step squared
/// otherwise. Row-major into `jac` (`n x n`).
pub fn difference_jacobian<S: HybridSystem + ?Sized>(
    sys: &S,
    mode: &S::Mode,
    t: f64,
    y: &[f64],
    jac: &mut [f64],
) {
    let n = y.len();
    let mut yy = y.to_vec();
    let (mut fp, mut fm) = (vec![0.0; n], vec![0.0; n]);
    for j in 0..n {
        let h = JACOBIAN_EPS * y[j].abs().max(1.0);
        yy[j] = y[j] + h;
        sys.rhs(mode, t, &yy, &mut fp);
        yy[j] = y[j] - h;
        sys.rhs(mode, t, &yy, &mut fm);
        yy[j] = y[j];
        for i in 0..n {
            jac[i * n + j] = (fp[i] - fm[i]) / (2.0 * h);
        }
    }
}
