//! Sensitivities of a hybrid trajectory to its initial state, through every event.
//!
//! The state transition matrix `S(t) = dy(t) / dy(t0)` obeys the variational equation
//! `S' = J S`, `J = df_q/dy` of the current mode, integrated on the same steps as the state
//! (the system is augmented to `[y, S]` and run by the same driver, so error control covers
//! both). At an event where guard `h(t, y) = 0` is crossed and the jump map `y+ = g(y-)` (and
//! the new mode) applies, `S` jumps by the saltation matrix (Aizerman & Gantmacher; Leine &
//! Nijmeijer, *Dynamics and Bifurcations of Non-smooth Mechanical Systems*, 2004, sec. 7.1):
//!
//! ```text
//! S+ = G S- + (f+ - G f-) (grad h . S-) / h',   G = dg/dy,   h' = grad h . f- + dh/dt
//! ```
//!
//! with `f-`, `f+` the right-hand sides before and after. With a parameter `p` ([`Parameter`]:
//! the system's members at `p +- h`), `s_p = dy/dp` is one more column, `s_p' = J s_p + df/dp`,
//! and at an event `s_p+ = G s_p- + dg/dp + (f+ - G f-) (grad h . s_p- + dh/dp) / h'`. An event
//! fired at a breakpoint of the forcing happens at that fixed instant: `S+ = G S-` (no
//! time-shift term). A clutch lock (`v1 := 0`) makes the
//! `v1` row of `G` zero, so the direction of `v1` is forgotten: a multiplier 0. A crossing
//! with `h'` near zero (a graze) has no saltation matrix: the flow is not differentiable there;
//! such events are counted in [`Sensitivity::tangential_events`].
//!
//! `J` is the model's [`HybridSystem::jacobian`]: analytic where the model has one (the
//! force-driven solenoid and the centrifugal robot), else central differences of its
//! right-hand side. `grad h`, `dh/dt` and `G` are central differences of the model's own
//! functions (evaluated only at events; the models are piecewise linear in the state within a
//! mode, so these are exact up to round-off; for a nonlinear model their error is of order
//! `eps^2`).

use std::cell::{Cell, RefCell};

use std::ops::ControlFlow;

use crate::driver::{simulate, NoObserver, Observer, Options, Segment, SimError};
use crate::hybrid::{Guard, HybridSystem, Jump};

/// Relative size of the difference steps.
const EPS: f64 = 1e-7;
/// `|h'|` below this (relative to `|grad h| |f-|`) is a tangential crossing.
const TANGENTIAL: f64 = 1e-9;

/// A scalar parameter of a family of systems: its members at `p - h` and `p + h` (built from
/// the same scenario with only that value changed), for the parameter sensitivity.
pub struct Parameter<'a, S> {
    pub minus: &'a S,
    pub plus: &'a S,
    /// Half the difference of the parameter between `plus` and `minus` (> 0).
    pub h: f64,
}

impl<S: HybridSystem> Parameter<'_, S> {
    /// `(a(plus) - a(minus)) / 2h` of a scalar function of the member.
    pub fn derivative(&self, a: impl Fn(&S) -> f64) -> f64 {
        (a(self.plus) - a(self.minus)) / (2.0 * self.h)
    }
}

/// A hybrid system augmented with its state transition matrix (column-major after `y`) and,
/// with a [`Parameter`], the sensitivity `dy/dp` as one more column.
pub struct Variational<'a, S: HybridSystem> {
    sys: &'a S,
    n: usize,
    param: Option<Parameter<'a, S>>,
    tangential: Cell<u64>,
    moved_breakpoints: Cell<u64>,
    /// Scratch for `J` (row-major) and two right-hand sides, so that the right-hand side
    /// allocates nothing.
    scratch: RefCell<(Vec<f64>, Vec<f64>, Vec<f64>)>,
}

impl<'a, S: HybridSystem> Variational<'a, S> {
    pub fn new(sys: &'a S) -> Self {
        let n = sys.dim();
        Variational {
            sys,
            n,
            param: None,
            tangential: Cell::new(0),
            moved_breakpoints: Cell::new(0),
            scratch: RefCell::new((vec![0.0; n * n], vec![0.0; n], vec![0.0; n])),
        }
    }

    /// With the sensitivity to `param` (`sys` is the member at `p`).
    pub fn with_parameter(sys: &'a S, param: Parameter<'a, S>) -> Self {
        Variational { param: Some(param), ..Variational::new(sys) }
    }

    /// Events crossed (almost) tangentially so far.
    pub fn tangential_events(&self) -> u64 {
        self.tangential.get()
    }

    /// Breakpoints of the forcing passed so far that move with the parameter (a square
    /// wave's edges, under its frequency, phase or duty). The sensitivity does not carry the
    /// jump of the right-hand side across a moving breakpoint: where this is not 0 the
    /// parameter column misses that term.
    pub fn moved_breakpoints(&self) -> u64 {
        self.moved_breakpoints.get()
    }

    /// Columns after `y`: the state's `n`, and the parameter's.
    fn columns(&self) -> usize {
        self.n + usize::from(self.param.is_some())
    }

    /// `[y0, I, 0]`: the augmented start at `y0` (the parameter column starts at 0: `y0`
    /// does not depend on the parameter).
    pub fn start(&self, y0: &[f64]) -> Vec<f64> {
        let n = self.n;
        let mut z = vec![0.0; n + n * self.columns()];
        z[..n].copy_from_slice(y0);
        for j in 0..n {
            z[n + j * n + j] = 1.0;
        }
        z
    }

    /// Guard `index` of `mode` of `sys` at `(t, y)`.
    fn guard(sys: &S, mode: &S::Mode, index: usize, t: f64, y: &[f64]) -> f64 {
        let mut g = vec![0.0; sys.guards(mode).len()];
        sys.guard_values(mode, t, y, &mut g);
        g[index]
    }
}

/// Sensitivities of one run: the final state and `S(t_end)`.
#[derive(Debug, Clone)]
pub struct Sensitivity {
    pub y: Vec<f64>,
    /// `dy(t_end) / dy(t0)`, row-major: `matrix[i][j] = dy_i / dy0_j`.
    pub matrix: Vec<Vec<f64>>,
    /// Events crossed (almost) tangentially, where the flow is not differentiable.
    pub tangential_events: u64,
}

impl<S: HybridSystem> HybridSystem for Variational<'_, S> {
    type Mode = S::Mode;

    fn dim(&self) -> usize {
        self.n + self.n * self.columns()
    }

    fn rhs(&self, mode: &S::Mode, t: f64, z: &[f64], dz: &mut [f64]) {
        let n = self.n;
        let (y, s) = z.split_at(n);
        let (dy, ds) = dz.split_at_mut(n);
        self.sys.rhs(mode, t, y, dy);
        let mut scratch = self.scratch.borrow_mut();
        let (jac, fp, fm) = &mut *scratch;
        self.sys.jacobian(mode, t, y, jac);
        for (col, dcol) in s.chunks(n).zip(ds.chunks_mut(n)) {
            for (i, d) in dcol.iter_mut().enumerate() {
                *d = jac[i * n..(i + 1) * n].iter().zip(col).map(|(a, b)| a * b).sum();
            }
        }
        // The parameter column: `s_p' = J s_p + df/dp`.
        if let Some(p) = &self.param {
            p.plus.rhs(mode, t, y, fp);
            p.minus.rhs(mode, t, y, fm);
            for (i, d) in ds[n * n..].iter_mut().enumerate() {
                *d += (fp[i] - fm[i]) / (2.0 * p.h);
            }
        }
    }

    fn guards(&self, mode: &S::Mode) -> &'static [Guard] {
        self.sys.guards(mode)
    }

    fn guard_values(&self, mode: &S::Mode, t: f64, z: &[f64], out: &mut [f64]) {
        self.sys.guard_values(mode, t, &z[..self.n], out);
    }

    fn jump(&self, mode: &S::Mode, index: usize, t: f64, z: &mut [f64]) -> Jump<S::Mode> {
        let n = self.n;
        let before: Vec<f64> = z[..n].to_vec();
        let jump = self.sys.jump(mode, index, t, &mut z[..n]);
        let after: Vec<f64> = z[..n].to_vec();
        if jump.mode == *mode && before == after {
            return jump;
        }
        // Gradient of the guard and its time derivative.
        let mut grad = vec![0.0; n];
        for (i, g) in grad.iter_mut().enumerate() {
            let h = EPS * before[i].abs().max(1.0);
            let (mut yp, mut ym) = (before.clone(), before.clone());
            yp[i] += h;
            ym[i] -= h;
            *g = (Self::guard(self.sys, mode, index, t, &yp) - Self::guard(self.sys, mode, index, t, &ym))
                / (2.0 * h);
        }
        let ht = EPS * t.abs().max(1e-3);
        let dh_dt = (Self::guard(self.sys, mode, index, t + ht, &before)
            - Self::guard(self.sys, mode, index, t - ht, &before))
            / (2.0 * ht);
        let (mut f_minus, mut f_plus) = (vec![0.0; n], vec![0.0; n]);
        self.sys.rhs(mode, t, &before, &mut f_minus);
        self.sys.rhs(&jump.mode, t, &after, &mut f_plus);
        let h_dot: f64 = grad.iter().zip(&f_minus).map(|(a, b)| a * b).sum::<f64>() + dh_dt;
        let size = grad.iter().map(|v| v * v).sum::<f64>().sqrt()
            * f_minus.iter().map(|v| v * v).sum::<f64>().sqrt();
        // An event fired at a breakpoint of the forcing (the guard's sign flipped with the
        // forcing's jump) happens at that fixed instant, whatever the state: no time shift,
        // `S+ = G S-`.
        let at_breakpoint = {
            let eps = 1e-9 * t.abs().max(1.0);
            (self.sys.next_breakpoint(t - eps) - t).abs() <= eps
        };
        let shift = if at_breakpoint { 0.0 } else { 1.0 / h_dot };
        if !at_breakpoint && h_dot.abs() <= TANGENTIAL * size.max(f64::MIN_POSITIVE) {
            self.tangential.set(self.tangential.get() + 1);
        }
        // Jacobian of the jump map, column by column.
        let mut g_mat = vec![vec![0.0; n]; n];
        for j in 0..n {
            let h = EPS * before[j].abs().max(1.0);
            let (mut yp, mut ym) = (before.clone(), before.clone());
            yp[j] += h;
            ym[j] -= h;
            self.sys.jump(mode, index, t, &mut yp);
            self.sys.jump(mode, index, t, &mut ym);
            for i in 0..n {
                g_mat[i][j] = (yp[i] - ym[i]) / (2.0 * h);
            }
        }
        let g_times =
            |v: &[f64]| -> Vec<f64> { (0..n).map(|i| (0..n).map(|j| g_mat[i][j] * v[j]).sum()).collect() };
        let gf = g_times(&f_minus);
        let jump_dir: Vec<f64> = (0..n).map(|i| f_plus[i] - gf[i]).collect();
        // The parameter column also sees the guard's and the jump's own dependence on `p`:
        // `s_p+ = G s_p- + dg/dp + (f+ - G f-) (grad h . s_p- + dh/dp) / h'`.
        let (dh_dp, dg_dp) = match &self.param {
            Some(p) => {
                let dh_dp = p.derivative(|m| Self::guard(m, mode, index, t, &before));
                let jumped = |m: &S| {
                    let mut y = before.clone();
                    m.jump(mode, index, t, &mut y);
                    y
                };
                let (yp, ym) = (jumped(p.plus), jumped(p.minus));
                (dh_dp, (0..n).map(|i| (yp[i] - ym[i]) / (2.0 * p.h)).collect())
            }
            None => (0.0, vec![0.0; n]),
        };
        for (c, col) in z[n..].chunks_mut(n).enumerate() {
            let is_param = c == n;
            let mut dh: f64 = grad.iter().zip(col.iter()).map(|(a, b)| a * b).sum();
            let mut gs = g_times(col);
            if is_param {
                dh += dh_dp;
                gs.iter_mut().zip(&dg_dp).for_each(|(a, b)| *a += b);
            }
            for i in 0..n {
                col[i] = gs[i] + jump_dir[i] * dh * shift;
            }
        }
        jump
    }

    fn initial_mode(&self, t: f64, z: &[f64]) -> S::Mode {
        self.sys.initial_mode(t, &z[..self.n])
    }

    fn max_step(&self) -> f64 {
        self.sys.max_step()
    }

    fn next_breakpoint(&self, t: f64) -> f64 {
        let next = self.sys.next_breakpoint(t);
        if let Some(p) = &self.param {
            if next.is_finite() && p.plus.next_breakpoint(t) != p.minus.next_breakpoint(t) {
                self.moved_breakpoints.set(self.moved_breakpoints.get() + 1);
            }
        }
        next
    }

    fn mode_after_breakpoint(&self, mode: &S::Mode, t: f64) -> S::Mode {
        self.sys.mode_after_breakpoint(mode, t)
    }
}

/// Integrates `sys` from `(t0, y0)` to `t_end` with its state transition matrix.
pub fn sensitivity<S: HybridSystem>(
    sys: &S,
    t0: f64,
    y0: &[f64],
    t_end: f64,
    opts: &Options,
) -> Result<Sensitivity, SimError> {
    run(Variational::new(sys), t0, y0, t_end, opts).map(|(s, _)| s)
}

/// The sensitivity of a run to a parameter.
#[derive(Debug, Clone)]
pub struct ParameterSensitivity {
    /// The final state and `dy(t_end)/dy(t0)` (as [`sensitivity`] gives them).
    pub state: Sensitivity,
    /// `dy(t_end)/dp` at fixed `t_end` and `y0`.
    pub dy_dp: Vec<f64>,
    /// See [`Variational::moved_breakpoints`].
    pub moved_breakpoints: u64,
}

/// Integrates `sys` (the member at `p` of the family `param`) from `(t0, y0)` to `t_end` with
/// its state transition matrix and its sensitivity to `p` (`df/dp`, `dh/dp` and the jump's
/// `dg/dp` are central differences between `param.plus` and `param.minus`).
pub fn parameter_sensitivity<S: HybridSystem>(
    sys: &S,
    param: Parameter<'_, S>,
    t0: f64,
    y0: &[f64],
    t_end: f64,
    opts: &Options,
) -> Result<ParameterSensitivity, SimError> {
    let var = Variational::with_parameter(sys, param);
    let (state, z) = run(var, t0, y0, t_end, opts)?;
    let n = sys.dim();
    Ok(ParameterSensitivity { dy_dp: z.0[n + n * n..].to_vec(), moved_breakpoints: z.1, state })
}

/// The sensitivity to a parameter along a run, at given times.
#[derive(Debug, Clone)]
pub struct SampledSensitivity {
    /// At each time: the state, `dy/dp`, and `d(dy/dt)/dp = J dy/dp + df/dp` (its
    /// component of `v1` is the sensitivity of `a1`), all in the mode of the step there.
    pub y: Vec<Vec<f64>>,
    pub dy_dp: Vec<Vec<f64>>,
    pub drate_dp: Vec<Vec<f64>>,
    /// See [`Variational::moved_breakpoints`].
    pub moved_breakpoints: u64,
}

/// Samples the augmented dense output at increasing `times` (a time between steps is taken
/// from the first step that reaches it, as the run's own samples are).
struct Sampler<'t> {
    n: usize,
    times: &'t [f64],
    next: usize,
    z: Vec<f64>,
    dz: Vec<f64>,
    out: SampledSensitivity,
}

impl<S: HybridSystem> Observer<Variational<'_, S>> for Sampler<'_> {
    fn on_step(&mut self, sys: &Variational<'_, S>, mode: &S::Mode, seg: &impl Segment) -> ControlFlow<()> {
        let (n, p) = (self.n, self.n + self.n * self.n);
        while let Some(&t) = self.times.get(self.next).filter(|t| **t <= seg.t1()) {
            seg.eval(t, &mut self.z);
            sys.rhs(mode, t, &self.z, &mut self.dz);
            self.out.y.push(self.z[..n].to_vec());
            self.out.dy_dp.push(self.z[p..].to_vec());
            self.out.drate_dp.push(self.dz[p..].to_vec());
            self.next += 1;
        }
        ControlFlow::Continue(())
    }
}

/// [`parameter_sensitivity`] sampled at `times` (increasing, in `[t0, t_end]`), instead of
/// at the end alone.
pub fn parameter_sensitivity_at<S: HybridSystem>(
    sys: &S,
    param: Parameter<'_, S>,
    t0: f64,
    y0: &[f64],
    times: &[f64],
    opts: &Options,
) -> Result<SampledSensitivity, SimError> {
    let var = Variational::with_parameter(sys, param);
    let dim = var.dim();
    let empty = SampledSensitivity { y: vec![], dy_dp: vec![], drate_dp: vec![], moved_breakpoints: 0 };
    let mut sampler = Sampler { n: var.n, times, next: 0, z: vec![0.0; dim], dz: vec![0.0; dim], out: empty };
    let t_end = times.last().copied().unwrap_or(t0);
    simulate(&var, t0, &var.start(y0), t_end, opts, &mut sampler)?;
    sampler.out.moved_breakpoints = var.moved_breakpoints();
    Ok(sampler.out)
}

/// Runs `var` from `y0`: the sensitivities, the whole final augmented state and the moved
/// breakpoints.
fn run<S: HybridSystem>(
    var: Variational<'_, S>,
    t0: f64,
    y0: &[f64],
    t_end: f64,
    opts: &Options,
) -> Result<(Sensitivity, (Vec<f64>, u64)), SimError> {
    let n = var.n;
    let out = simulate(&var, t0, &var.start(y0), t_end, opts, &mut NoObserver)?;
    let matrix = (0..n).map(|i| (0..n).map(|j| out.y[n + j * n + i]).collect()).collect();
    let sens = Sensitivity { y: out.y[..n].to_vec(), matrix, tangential_events: var.tangential_events() };
    Ok((sens, (out.y, var.moved_breakpoints())))
}

#[cfg(test)]
mod tests {
    use super::*;

    use crate::reference::BouncingBall as Ball;

    /// Through a bounce, against central differences of whole runs.
    #[test]
    fn matches_finite_differences_through_impacts() {
        let ball = Ball { e: 0.7 };
        let opts = Options { rtol: 1e-11, atol: 1e-13, ..Options::default() };
        let (y0, t_end) = ([1.0, 0.3], 1.2);
        let s = sensitivity(&ball, 0.0, &y0, t_end, &opts).unwrap();
        let end = |y: [f64; 2]| sensitivity(&ball, 0.0, &y, t_end, &opts).unwrap().y;
        for j in 0..2 {
            let h = 1e-6;
            let (mut p, mut m) = (y0, y0);
            p[j] += h;
            m[j] -= h;
            let (yp, ym) = (end(p), end(m));
            for i in 0..2 {
                let fd = (yp[i] - ym[i]) / (2.0 * h);
                assert!(
                    (s.matrix[i][j] - fd).abs() <= 1e-6 * fd.abs().max(1.0),
                    "S[{i}][{j}] {} vs {fd}",
                    s.matrix[i][j]
                );
            }
        }
        assert_eq!(s.tangential_events, 0);
    }

    /// To the restitution `e` (a parameter of the jump alone), through three bounces, against
    /// central differences of whole runs.
    #[test]
    fn parameter_sensitivity_matches_finite_differences_through_impacts() {
        let opts = Options { rtol: 1e-11, atol: 1e-13, ..Options::default() };
        let (y0, t_end, e, h) = ([1.0, 0.3], 1.6, 0.7, 1e-6);
        let (ball, plus, minus) = (Ball { e }, Ball { e: e + h }, Ball { e: e - h });
        let param = Parameter { plus: &plus, minus: &minus, h };
        let s = parameter_sensitivity(&ball, param, 0.0, &y0, t_end, &opts).unwrap();
        let end = |b: &Ball| simulate(b, 0.0, &y0, t_end, &opts, &mut NoObserver).unwrap();
        let (yp, ym) = (end(&plus), end(&minus));
        assert_eq!(end(&ball).stats.events.values().sum::<u64>(), 3, "three bounces");
        for i in 0..2 {
            let fd = (yp.y[i] - ym.y[i]) / (2.0 * h);
            assert!((s.dy_dp[i] - fd).abs() <= 1e-6 * fd.abs().max(1.0), "dy{i}/de {} vs {fd}", s.dy_dp[i]);
        }
        assert!(s.dy_dp[0].abs() > 0.1, "the bounces move the ball: {:?}", s.dy_dp);
        assert_eq!((s.state.tangential_events, s.moved_breakpoints), (0, 0));
    }
}
