//! Periodic orbits of the stroboscopic map and their Floquet multipliers.
//!
//! The stroboscopic map `P(r) = R(phi_(nT)(L r))` takes the relative state `r` (the
//! components that repeat, [`Robot::relative_state`], a linear projection `R` of the full
//! state) at `t = 0` to the relative state `n` excitation periods later; `L` is the right
//! inverse of `R` of least norm (the drifting positions are translation invariant, so the
//! choice does not matter). A periodic orbit of period `nT` is a fixed point of `P`, found by
//! Newton's method with the exact Jacobian
//!
//! ```text
//! DP = R S(nT) L,   S = dy(nT)/dy(0) from the variational equation through every event
//! (r_k+1 = r_k - (DP - I)^-1 (P(r_k) - r_k))
//! ```
//!
//! ([`crate::sensitivity`]): single shooting. For `n > 1` the orbit may instead be solved as its
//! `n` section states joined by the one-period map ([`Shooting::Multiple`],
//! [`multiple_shooting`]), which keeps each Newton block one period long. The Floquet multipliers are the eigenvalues of `DP` at the fixed
//! point; the orbit is stable when all lie inside the unit circle. Two degenerate cases are
//! reported, not hidden: a clutch lock resets `v1 := 0`, so that direction has multiplier
//! exactly 0; the undamped solenoid keeps its plunger's free oscillation forever, so it has
//! multipliers on the unit circle (neutral, neither stable nor unstable).

use std::ops::ControlFlow;

use nalgebra::DMatrix;
use thiserror::Error;

use crate::analysis::families;
use crate::driver::{Event, Observer, Options, Segment};
use crate::error::SimError;
use crate::events::EventKind;
use crate::hybrid::HybridSystem;
use crate::model::{Model, Robot};
use crate::registry::with_robot;
use crate::sensitivity::{Parameter, Variational};
use crate::solve::simulate;

mod multiple_shooting;

pub use multiple_shooting::{multiple_shooting, sections, MAX_SECTIONS};

/// How Newton's method poses a period-`n` orbit.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Shooting {
    /// One unknown section state `r`: `P^n(r) - r = 0` with the `n`-period map.
    #[default]
    Single,
    /// The `n` section states `r_0..r_(n-1)` of the orbit's periods: `P(r_i) - r_(i+1) = 0`
    /// (indices mod `n`) with the one-period map (see [`multiple_shooting`]); the same
    /// system as [`Shooting::Single`] for `n = 1`.
    Multiple,
}

impl Shooting {
    /// `single` or `multiple`, as the front ends spell it.
    pub fn name(&self) -> &'static str {
        match self {
            Shooting::Single => "single",
            Shooting::Multiple => "multiple",
        }
    }

    /// The shooting named `name` (see [`Self::name`]).
    pub fn parse(name: &str) -> Option<Shooting> {
        [Shooting::Single, Shooting::Multiple].into_iter().find(|s| s.name() == name)
    }
}

/// Settings of the Newton iteration.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct OrbitOptions {
    /// Period multiple `n` of the orbit.
    pub multiple: usize,
    /// Converged when `|P(r) - r| <= tol (1 + |r|)` (max norm).
    pub tol: f64,
    /// Most Newton iterations.
    pub max_iterations: usize,
    /// Single or multiple shooting.
    pub shooting: Shooting,
}

impl Default for OrbitOptions {
    fn default() -> Self {
        OrbitOptions { multiple: 1, tol: 1e-10, max_iterations: 30, shooting: Shooting::Single }
    }
}

/// Stability of an orbit, from its largest multiplier modulus.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Stability {
    /// Every multiplier inside the unit circle.
    Stable,
    /// A multiplier on the unit circle (within 1e-6): no decay in that direction.
    Neutral,
    /// A multiplier outside it.
    Unstable,
}

/// A periodic orbit.
#[derive(Debug, Clone)]
pub struct Orbit {
    /// Period multiple `n`.
    pub multiple: usize,
    /// Full state at `t = 0` of the section (positions as `L r`).
    pub state: Vec<f64>,
    /// Relative state at the section.
    pub relative: Vec<f64>,
    /// Mean body speed over the orbit, m/s.
    pub mean_speed_m_s: f64,
    /// Floquet multipliers `(re, im)`, largest modulus first.
    pub multipliers: Vec<(f64, f64)>,
    /// From the multipliers.
    pub stability: Stability,
    /// The events of one orbit: time from the section, kind.
    pub events: Vec<(f64, EventKind)>,
    /// Events crossed almost tangentially on the orbit (the map is not differentiable there).
    pub tangential_events: u64,
    /// Newton iterations taken.
    pub iterations: usize,
    /// `|P^n(r) - r|` at the returned point (max norm); of multiple shooting, the largest
    /// `|P(r_i) - r_(i+1)|`.
    pub residual: f64,
    /// How Newton's method posed it.
    pub shooting: Shooting,
}

impl Orbit {
    /// Multipliers on the unit circle (within 1e-6): directions that neither grow nor decay.
    pub fn on_unit_circle(&self) -> usize {
        self.multipliers.iter().filter(|z| (z.0.hypot(z.1) - 1.0).abs() <= 1e-6).count()
    }
}

/// Why no orbit was found.
#[derive(Debug, Clone, Error, PartialEq)]
pub enum OrbitError {
    /// A run of the map failed.
    #[error(transparent)]
    Simulation(#[from] SimError),
    /// Newton's iteration did not converge.
    #[error(
        "Newton did not converge in {iterations} iterations (residual {residual:e}); start nearer the orbit"
    )]
    NoConvergence {
        /// Iterations taken.
        iterations: usize,
        /// The last residual.
        residual: f64,
    },
    /// `DP - I` is singular.
    #[error(
        "the Newton matrix DP - I is singular (a multiplier at 1): the fixed point is not isolated \
         (a fold, or a continuum of orbits)"
    )]
    Singular,
    /// A multiple-shooting guess of another number of section states than the period multiple.
    #[error("{given} section states for a period-{multiple} orbit: multiple shooting needs one per period")]
    Sections {
        /// States given.
        given: usize,
        /// The period multiple.
        multiple: usize,
    },
    /// A period multiple above [`MAX_SECTIONS`] for multiple shooting.
    #[error(
        "period multiple {multiple}: multiple shooting takes at most {max} periods (its Newton matrix is dense)",
        max = MAX_SECTIONS
    )]
    TooManySections {
        /// The period multiple.
        multiple: usize,
    },
    /// A period multiple of 0.
    #[error("period multiple {multiple}: must be at least 1")]
    Multiple {
        /// The multiple given.
        multiple: usize,
    },
}

/// Collects the events of a run.
struct Events(Vec<(f64, EventKind)>);

impl<S: HybridSystem> Observer<S> for Events {
    fn on_step(&mut self, _: &S, _: &S::Mode, _: &impl Segment) -> ControlFlow<()> {
        ControlFlow::Continue(())
    }
    fn on_event(&mut self, e: &Event) {
        self.0.push((e.t, e.kind));
    }
}

/// The linear projection `R` onto the relative state, and its least-norm right inverse `L`.
fn projections<R: Robot>(robot: &R) -> (DMatrix<f64>, DMatrix<f64>) {
    let n = robot.dim();
    let zero = robot.relative_state(&vec![0.0; n]);
    let m = zero.len();
    let r = DMatrix::from_fn(m, n, |i, j| {
        let mut e = vec![0.0; n];
        e[j] = 1.0;
        robot.relative_state(&e)[i] - zero[i]
    });
    let gram = &r * r.transpose();
    let l = r.transpose() * gram.try_inverse().expect("the relative state has independent components");
    (r, l)
}

/// The stroboscopic map at a relative state, with its exact Jacobian.
#[derive(Debug, Clone)]
pub struct MapEval {
    /// The full state `L r` the map starts from.
    pub start: Vec<f64>,
    /// `P(r)`.
    pub image: Vec<f64>,
    /// `DP(r)`, `m x m`.
    pub jacobian: DMatrix<f64>,
    /// Of each parameter, `dP/dp` (from [`map_eval_with_parameters`]; none from
    /// [`map_eval`]).
    pub parameters: Vec<Vec<f64>>,
    /// Body advance `x1(nT) - x1(0)`, m.
    pub advance: f64,
    /// `d advance / dr`, m per unit of each relative component.
    pub advance_gradient: Vec<f64>,
    /// Of each parameter, `d advance / dp` (with [`Self::parameters`]).
    pub advance_parameters: Vec<f64>,
    /// The events on the way: time, kind.
    pub events: Vec<(f64, EventKind)>,
    /// Events met tangentially on the orbit (grazes): there the map is not smooth.
    pub tangential_events: u64,
    /// Of each parameter: see [`crate::sensitivity::Variational::moved_breakpoints`].
    pub moved_breakpoints: Vec<u64>,
}

impl MapEval {
    /// The Floquet multipliers (eigenvalues of `DP`), largest modulus first, and the stability
    /// they give.
    pub fn multipliers(&self) -> (Vec<(f64, f64)>, Stability) {
        multipliers(&self.jacobian)
    }
}

/// The eigenvalues of the monodromy matrix `jacobian`, largest modulus first, and the
/// stability they give.
fn multipliers(jacobian: &DMatrix<f64>) -> (Vec<(f64, f64)>, Stability) {
    let mut multipliers: Vec<(f64, f64)> =
        jacobian.complex_eigenvalues().iter().map(|z| (z.re, z.im)).collect();
    multipliers.sort_by(|a, b| b.0.hypot(b.1).total_cmp(&a.0.hypot(a.1)));
    let largest = multipliers.first().map_or(0.0, |z| z.0.hypot(z.1));
    let stability = if (largest - 1.0).abs() <= 1e-6 {
        Stability::Neutral
    } else if largest < 1.0 {
        Stability::Stable
    } else {
        Stability::Unstable
    };
    (multipliers, stability)
}

/// The relative state of a full state (`R y`) and the full state of a relative one (`L r`).
pub struct Section {
    r: DMatrix<f64>,
    l: DMatrix<f64>,
}

impl Section {
    /// The stroboscopic section of `robot`.
    pub fn of<R: Robot>(robot: &R) -> Section {
        let (r, l) = projections(robot);
        Section { r, l }
    }

    /// `R y`.
    pub fn relative(&self, y: &[f64]) -> Vec<f64> {
        (&self.r * DMatrix::from_column_slice(y.len(), 1, y)).as_slice().to_vec()
    }

    /// `L r`.
    pub fn full(&self, rel: &[f64]) -> Vec<f64> {
        (&self.l * DMatrix::from_column_slice(rel.len(), 1, rel)).as_slice().to_vec()
    }
}

/// Evaluates the period-`multiple` stroboscopic map at `rel` with its Jacobian.
pub fn map_eval<R: Robot>(
    robot: &R,
    rel: &[f64],
    multiple: usize,
    opts: &Options,
) -> Result<MapEval, SimError> {
    map_eval_with_parameters(robot, Vec::new(), rel, multiple, opts)
}

/// [`map_eval`] of the member at each `p` of the families `params`, with each `dP/dp` in
/// [`MapEval::parameters`]: `R (dy/dp + f dt_end/dp)` at the end `t_end = n T(p)` (the
/// section moves with the period). One run carries `S` and every parameter column.
pub fn map_eval_with_parameters<R: Robot>(
    robot: &R,
    params: Vec<Parameter<'_, R>>,
    rel: &[f64],
    multiple: usize,
    opts: &Options,
) -> Result<MapEval, SimError> {
    let sec = Section::of(robot);
    let n = robot.dim();
    let period = multiple as f64 * robot.excitation().period();
    let y0 = sec.full(rel);
    let dt_end: Vec<f64> =
        params.iter().map(|p| multiple as f64 * p.derivative(|m| m.excitation().period())).collect();
    let var = Variational::with_parameters(robot, params);
    let mut events = Events(Vec::new());
    let out = simulate(&var, 0.0, &var.start(&y0), period, opts, &mut events)?;
    let s = DMatrix::from_column_slice(n, n, &out.y[n..n + n * n]);
    let mut f = vec![0.0; n];
    robot.rhs(&out.mode, period, &out.y[..n], &mut f);
    let dy_dp: Vec<Vec<f64>> = dt_end
        .iter()
        .enumerate()
        .map(|(k, dt)| var.parameter_column(&out.y, k).iter().zip(&f).map(|(s, f)| s + f * dt).collect())
        .collect();
    let sl = s * &sec.l;
    Ok(MapEval {
        image: sec.relative(&out.y[..n]),
        jacobian: &sec.r * &sl,
        parameters: dy_dp.iter().map(|dy| sec.relative(dy)).collect(),
        advance: out.y[0] - y0[0],
        advance_gradient: (0..sl.ncols()).map(|j| sl[(0, j)] - sec.l[(0, j)]).collect(),
        advance_parameters: dy_dp.iter().map(|dy| dy[0]).collect(),
        start: y0,
        events: events.0,
        tangential_events: var.tangential_events(),
        moved_breakpoints: var.moved_breakpoints(),
    })
}

/// The period-`multiple` stroboscopic map at `rel`, without its Jacobian.
pub fn map<R: Robot>(robot: &R, rel: &[f64], multiple: usize, opts: &Options) -> Result<Vec<f64>, SimError> {
    let sec = Section::of(robot);
    let period = multiple as f64 * robot.excitation().period();
    let out = simulate(robot, 0.0, &sec.full(rel), period, opts, &mut crate::driver::NoObserver)?;
    Ok(sec.relative(&out.y))
}

/// Finds the period-`multiple` orbit near the full state `guess` (at a section `t = kT`),
/// with its multipliers: by single shooting from `guess`, or by multiple shooting from
/// `guess` and its images under the one-period map ([`sections`]).
pub fn periodic_orbit<R: Robot>(
    robot: &R,
    guess: &[f64],
    opts: &Options,
    oopts: &OrbitOptions,
) -> Result<Orbit, OrbitError> {
    if oopts.multiple == 0 {
        return Err(OrbitError::Multiple { multiple: 0 });
    }
    match oopts.shooting {
        Shooting::Single => single_shooting(robot, guess, opts, oopts),
        Shooting::Multiple if oopts.multiple > MAX_SECTIONS => {
            Err(OrbitError::TooManySections { multiple: oopts.multiple })
        }
        Shooting::Multiple => {
            multiple_shooting(robot, &sections(robot, guess, oopts.multiple, opts)?, opts, oopts)
        }
    }
}

/// Newton on `P^n(r) - r = 0` from `guess`.
fn single_shooting<R: Robot>(
    robot: &R,
    guess: &[f64],
    opts: &Options,
    oopts: &OrbitOptions,
) -> Result<Orbit, OrbitError> {
    let period = oopts.multiple as f64 * robot.excitation().period();
    let mut r = DMatrix::from_vec(robot.relative_state(guess).len(), 1, Section::of(robot).relative(guess));
    let m = r.nrows();
    let mut residual = f64::INFINITY;
    for iteration in 0..=oopts.max_iterations {
        let ev = map_eval(robot, r.as_slice(), oopts.multiple, opts)?;
        let f = DMatrix::from_column_slice(m, 1, &ev.image) - &r;
        residual = f.amax();
        if residual <= oopts.tol * (1.0 + r.amax()) {
            let (multipliers, stability) = ev.multipliers();
            return Ok(Orbit {
                multiple: oopts.multiple,
                state: ev.start,
                relative: r.as_slice().to_vec(),
                mean_speed_m_s: ev.advance / period,
                multipliers,
                stability,
                events: ev.events,
                tangential_events: ev.tangential_events,
                iterations: iteration,
                residual,
                shooting: Shooting::Single,
            });
        }
        if iteration == oopts.max_iterations {
            break;
        }
        let newton = ev.jacobian - DMatrix::identity(m, m);
        let step = newton.lu().solve(&f).ok_or(OrbitError::Singular)?;
        r -= step;
    }
    Err(OrbitError::NoConvergence { iterations: oopts.max_iterations, residual })
}

/// Samples `count + 1` states of the run of `robot` from `y0` over `[0, t_end]`, evenly in
/// time (the time history of an orbit).
pub fn trace<R: Robot>(
    robot: &R,
    y0: &[f64],
    t_end: f64,
    opts: &Options,
    count: usize,
) -> Result<(Vec<f64>, Vec<Vec<f64>>), SimError> {
    struct Samples {
        dt: f64,
        next: usize,
        count: usize,
        t: Vec<f64>,
        y: Vec<Vec<f64>>,
        buf: Vec<f64>,
    }
    impl<S: HybridSystem> Observer<S> for Samples {
        fn on_step(&mut self, _: &S, _: &S::Mode, seg: &impl Segment) -> ControlFlow<()> {
            while self.next <= self.count && self.next as f64 * self.dt <= seg.t1() {
                let t = self.next as f64 * self.dt;
                seg.eval(t, &mut self.buf);
                self.t.push(t);
                self.y.push(self.buf.clone());
                self.next += 1;
            }
            ControlFlow::Continue(())
        }
    }
    let count = count.max(1);
    let mut obs = Samples {
        dt: t_end / count as f64,
        next: 0,
        count,
        t: Vec::new(),
        y: Vec::new(),
        buf: vec![0.0; y0.len()],
    };
    simulate(robot, 0.0, y0, t_end, opts, &mut obs)?;
    Ok((obs.t, obs.y))
}

/// The stroboscopic map and periodic orbits of a built model.
impl Model {
    /// The period-`multiple` map at relative state `rel` with its Jacobian (see [`map_eval`]).
    pub fn map_eval(&self, rel: &[f64], multiple: usize, opts: &Options) -> Result<MapEval, SimError> {
        with_robot!(self, r => map_eval(r, rel, multiple, opts))
    }

    /// [`Self::map_eval`] with `dP/dp` of each parameter of `params` (see
    /// [`map_eval_with_parameters`]).
    pub fn map_eval_with_parameters(
        &self,
        params: &[Parameter<'_, Model>],
        rel: &[f64],
        multiple: usize,
        opts: &Options,
    ) -> Result<MapEval, SimError> {
        with_robot!(self, r => map_eval_with_parameters(r, families(r, params)?, rel, multiple, opts))
    }

    /// The map alone (see [`map`]).
    pub fn map(&self, rel: &[f64], multiple: usize, opts: &Options) -> Result<Vec<f64>, SimError> {
        with_robot!(self, r => map(r, rel, multiple, opts))
    }

    /// The periodic orbit near the full state `guess` (see [`periodic_orbit`]).
    pub fn orbit(&self, guess: &[f64], opts: &Options, oopts: &OrbitOptions) -> Result<Orbit, OrbitError> {
        with_robot!(self, r => periodic_orbit(r, guess, opts, oopts))
    }

    /// The periodic orbit through the full section states `sections` by multiple shooting (see
    /// [`multiple_shooting`]).
    pub fn orbit_through(
        &self,
        sections: &[Vec<f64>],
        opts: &Options,
        oopts: &OrbitOptions,
    ) -> Result<Orbit, OrbitError> {
        with_robot!(self, r => multiple_shooting(r, sections, opts, oopts))
    }

    /// `y` and its images under the one-period map, `count` states (see [`sections`]).
    pub fn sections(&self, y: &[f64], count: usize, opts: &Options) -> Result<Vec<Vec<f64>>, SimError> {
        with_robot!(self, r => sections(r, y, count, opts))
    }

    /// `count + 1` evenly spaced states of the run from `y0` over `[0, t_end]` (see [`trace`]).
    pub fn trace(
        &self,
        y0: &[f64],
        t_end: f64,
        opts: &Options,
        count: usize,
    ) -> Result<(Vec<f64>, Vec<Vec<f64>>), SimError> {
        with_robot!(self, r => trace(r, y0, t_end, opts, count))
    }
}
