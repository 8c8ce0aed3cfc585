//! Sensitivities of a hybrid trajectory to its initial state and to parameters, through every
//! event.
//!
//! The state transition matrix `S(t) = dy(t) / dy(t0)` obeys the variational equation
//! `S' = J S`, `J = df_q/dy` of the current mode, integrated on the same steps as the state
//! (the system is augmented and run by the same driver, so error control covers both). At an
//! event where guard `h(t, y) = 0` is crossed and the jump map `y+ = g(y-)` (and the new mode)
//! applies, `S` jumps by the saltation matrix (Aizerman & Gantmacher; Leine & Nijmeijer,
//! *Dynamics and Bifurcations of Non-smooth Mechanical Systems*, 2004, sec. 7.1):
//!
//! ```text
//! S+ = G S- + (f+ - G f-) (grad h . S-) / h',   G = dg/dy,   h' = grad h . f- + dh/dt
//! ```
//!
//! with `f-`, `f+` the right-hand sides before and after. Each parameter `p` ([`Parameter`]:
//! the system's members at `p +- h`) adds a column `s_p = dy/dp`, `s_p' = J s_p + df/dp`, that
//! jumps as `s_p+ = G s_p- + dg/dp + (f+ - G f-) (grad h . s_p- + dh/dp) / h'`. An event fired
//! at a breakpoint of the forcing happens at that fixed instant: `S+ = G S-`, `s_p+ = G s_p- +
//! dg/dp` (no time-shift term). A clutch lock (`v1 := 0`) makes the `v1` row of `G` zero, so
//! the direction of `v1` is forgotten: a multiplier 0. A crossing with `h'` near zero (a graze)
//! has no saltation matrix: the flow is not differentiable there; such events are counted in
//! [`Sensitivity::tangential_events`].
//!
//! The augmented state of [`Variational`], for `n` states and parameters `p_1 ... p_k`, is
//!
//! ```text
//! z = [y, S (n*n, column-major; only when carried), s_p1, ..., s_pk]
//! ```
//!
//! The parameter columns do not need `S`: their jump takes `G`, `grad h`, `f+-` and `h'`,
//! which the jump computes from the model itself. So a run that wants `dy/dp` alone
//! ([`Variational::parameters_only`], used by [`parameter_sensitivity`] and
//! [`parameter_sensitivity_at`]) integrates `y' = f`, `s_p' = J s_p + df/dp`: `n (1 + k)`
//! components instead of `n (1 + n + k)`. The stroboscopic map, which needs `DP`, carries `S`
//! ([`Variational::with_parameters`]). Every column obeys its own equations whatever else is
//! carried, but all share the steps, and the error norm (an RMS over all components) chooses
//! them: results with other columns agree to the integrator's tolerance, and to round-off
//! where the steps are the same.
//!
//! `J` is the model's [`HybridSystem::jacobian`]: analytic where the model has one (the
//! force-driven solenoid and the centrifugal robot), else central differences of its
//! right-hand side. `grad h`, `dh/dt` and `G` are central differences of the model's own
//! functions (evaluated only at events; the models are piecewise linear in the state within a
//! mode, so these are exact up to round-off; for a nonlinear model their error is of order
//! `eps^2`). `df/dp`, `dh/dp` and `dg/dp` are central differences between the members: each
//! parameter costs two more right-hand sides at each stage.

use std::cell::{Cell, RefCell};

use std::ops::ControlFlow;

use crate::driver::{NoObserver, Observer, Options, Segment};
use crate::error::SimError;
use crate::hybrid::{Guard, HybridSystem, Jump};
use crate::solve::simulate;

/// Relative size of the difference steps.
const EPS: f64 = 1e-7;
/// `|h'|` below this (relative to `|grad h| |f-|`) is a tangential crossing.
const TANGENTIAL: f64 = 1e-9;

/// A scalar parameter of a family of systems: its members at `p - h` and `p + h` (built from
/// the same scenario with only that value changed), for the parameter sensitivity.
pub struct Parameter<'a, S: ?Sized> {
    /// The system at `p - h`.
    pub minus: &'a S,
    /// The system at `p + h`.
    pub plus: &'a S,
    /// Half the difference of the parameter between `plus` and `minus` (> 0).
    pub h: f64,
}

impl<S: ?Sized> Parameter<'_, S> {
    /// `(a(plus) - a(minus)) / 2h` of a scalar function of the member.
    pub fn derivative(&self, a: impl Fn(&S) -> f64) -> f64 {
        (a(self.plus) - a(self.minus)) / (2.0 * self.h)
    }
}

/// A hybrid system augmented with its state transition matrix (when carried) and the
/// sensitivities to its parameters, laid out as the module doc says.
pub struct Variational<'a, S: HybridSystem> {
    sys: &'a S,
    n: usize,
    /// Whether `z` carries `S`.
    matrix: bool,
    params: Vec<Parameter<'a, S>>,
    tangential: Cell<u64>,
    /// Of each parameter, the breakpoints passed that move with it.
    moved_breakpoints: Vec<Cell<u64>>,
    /// Scratch for `J` (row-major) and two right-hand sides, so that the right-hand side
    /// allocates nothing.
    scratch: RefCell<(Vec<f64>, Vec<f64>, Vec<f64>)>,
}

impl<'a, S: HybridSystem> Variational<'a, S> {
    fn build(sys: &'a S, matrix: bool, params: Vec<Parameter<'a, S>>) -> Self {
        let n = sys.dim();
        Variational {
            sys,
            n,
            matrix,
            moved_breakpoints: params.iter().map(|_| Cell::new(0)).collect(),
            params,
            tangential: Cell::new(0),
            scratch: RefCell::new((vec![0.0; n * n], vec![0.0; n], vec![0.0; n])),
        }
    }

    /// `[y, S]`.
    pub fn new(sys: &'a S) -> Self {
        Variational::build(sys, true, Vec::new())
    }

    /// `[y, S, s_p1, ..., s_pk]` (`sys` is the member at each `p`).
    pub fn with_parameters(sys: &'a S, params: Vec<Parameter<'a, S>>) -> Self {
        Variational::build(sys, true, params)
    }

    /// `[y, s_p1, ..., s_pk]`: the parameter sensitivities without `S`.
    pub fn parameters_only(sys: &'a S, params: Vec<Parameter<'a, S>>) -> Self {
        Variational::build(sys, false, params)
    }

    /// Events crossed (almost) tangentially so far.
    pub fn tangential_events(&self) -> u64 {
        self.tangential.get()
    }

    /// Of each parameter, the breakpoints of the forcing passed so far that move with it (a
    /// square wave's edges, under its frequency, phase or duty). The sensitivity does not
    /// carry the jump of the right-hand side across a moving breakpoint: where this is not 0
    /// that parameter's column misses that term.
    pub fn moved_breakpoints(&self) -> Vec<u64> {
        self.moved_breakpoints.iter().map(Cell::get).collect()
    }

    /// Index in `z` of the first parameter column.
    fn parameter_offset(&self) -> usize {
        if self.matrix {
            self.n + self.n * self.n
        } else {
            self.n
        }
    }

    /// Column `k` of the parameters in an augmented state (or its rate).
    pub fn parameter_column<'z>(&self, z: &'z [f64], k: usize) -> &'z [f64] {
        let start = self.parameter_offset() + k * self.n;
        &z[start..start + self.n]
    }

    /// All parameter columns of `z`, one vector each.
    fn parameter_columns(&self, z: &[f64]) -> Vec<Vec<f64>> {
        (0..self.params.len()).map(|k| self.parameter_column(z, k).to_vec()).collect()
    }

    /// `S` of an augmented state that carries it, row-major: `matrix[i][j] = dy_i / dy0_j`.
    pub fn matrix_of(&self, z: &[f64]) -> Vec<Vec<f64>> {
        assert!(self.matrix, "this augmented state does not carry S");
        let n = self.n;
        (0..n).map(|i| (0..n).map(|j| z[n + j * n + i]).collect()).collect()
    }

    /// The augmented start at `y0`: `S = I` where carried, and the parameter columns at 0
    /// (`y0` does not depend on the parameters).
    pub fn start(&self, y0: &[f64]) -> Vec<f64> {
        let n = self.n;
        let mut z = vec![0.0; self.dim()];
        z[..n].copy_from_slice(y0);
        if self.matrix {
            for j in 0..n {
                z[n + j * n + j] = 1.0;
            }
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
    /// The state.
    pub y: Vec<f64>,
    /// `dy(t_end) / dy(t0)`, row-major: `matrix[i][j] = dy_i / dy0_j`.
    pub matrix: Vec<Vec<f64>>,
    /// Events crossed (almost) tangentially, where the flow is not differentiable.
    pub tangential_events: u64,
}

impl<S: HybridSystem> HybridSystem for Variational<'_, S> {
    type Mode = S::Mode;

    fn dim(&self) -> usize {
        self.parameter_offset() + self.n * self.params.len()
    }

    fn rhs(&self, mode: &S::Mode, t: f64, z: &[f64], dz: &mut [f64]) {
        let n = self.n;
        let (y, columns) = z.split_at(n);
        let (dy, dcolumns) = dz.split_at_mut(n);
        self.sys.rhs(mode, t, y, dy);
        let mut scratch = self.scratch.borrow_mut();
        let (jac, fp, fm) = &mut *scratch;
        self.sys.jacobian(mode, t, y, jac);
        // `J` times every column, of `S` and of the parameters.
        for (col, dcol) in columns.chunks(n).zip(dcolumns.chunks_mut(n)) {
            for (i, d) in dcol.iter_mut().enumerate() {
                *d = jac[i * n..(i + 1) * n].iter().zip(col).map(|(a, b)| a * b).sum();
            }
        }
        // Plus `df/dp` in the parameter columns.
        let dparams = &mut dcolumns[self.parameter_offset() - n..];
        for (p, dcol) in self.params.iter().zip(dparams.chunks_mut(n)) {
            p.plus.rhs(mode, t, y, fp);
            p.minus.rhs(mode, t, y, fm);
            for (i, d) in dcol.iter_mut().enumerate() {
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
        // `col+ = G col- + dg + (f+ - G f-) (grad h . col- + dh) / h'`, with `dg`, `dh` the
        // jump's and the guard's own dependence on the column's parameter (0 for `S`).
        let saltate = |col: &mut [f64], dh: f64, dg: &[f64]| {
            let dh = dh + grad.iter().zip(col.iter()).map(|(a, b)| a * b).sum::<f64>();
            let gs = g_times(col);
            for i in 0..n {
                col[i] = gs[i] + dg[i] + jump_dir[i] * dh * shift;
            }
        };
        let (matrix, params) = z[n..].split_at_mut(self.parameter_offset() - n);
        let zero = vec![0.0; n];
        for col in matrix.chunks_mut(n) {
            saltate(col, 0.0, &zero);
        }
        let jumped = |m: &S| {
            let mut y = before.clone();
            m.jump(mode, index, t, &mut y);
            y
        };
        for (p, col) in self.params.iter().zip(params.chunks_mut(n)) {
            let dh_dp = p.derivative(|m| Self::guard(m, mode, index, t, &before));
            let (yp, ym) = (jumped(p.plus), jumped(p.minus));
            let dg_dp: Vec<f64> = (0..n).map(|i| (yp[i] - ym[i]) / (2.0 * p.h)).collect();
            saltate(col, dh_dp, &dg_dp);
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
        if next.is_finite() {
            for (p, moved) in self.params.iter().zip(&self.moved_breakpoints) {
                if p.plus.next_breakpoint(t) != p.minus.next_breakpoint(t) {
                    moved.set(moved.get() + 1);
                }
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
    let var = Variational::new(sys);
    let z = simulate(&var, t0, &var.start(y0), t_end, opts, &mut NoObserver)?.y;
    Ok(Sensitivity {
        y: z[..var.n].to_vec(),
        matrix: var.matrix_of(&z),
        tangential_events: var.tangential_events(),
    })
}

/// The sensitivities of a run to parameters, at its end.
#[derive(Debug, Clone)]
pub struct ParameterSensitivity {
    /// The final state.
    pub y: Vec<f64>,
    /// Of each parameter, `dy(t_end)/dp` at fixed `t_end` and `y0`.
    pub dy_dp: Vec<Vec<f64>>,
    /// Events crossed (almost) tangentially, where the flow is not differentiable.
    pub tangential_events: u64,
    /// Of each parameter: see [`Variational::moved_breakpoints`].
    pub moved_breakpoints: Vec<u64>,
}

/// Integrates `sys` (the member at each `p` of the families `params`) from `(t0, y0)` to
/// `t_end` with its sensitivities to them, in one run without `S`
/// ([`Variational::parameters_only`]).
pub fn parameter_sensitivity<S: HybridSystem>(
    sys: &S,
    params: Vec<Parameter<'_, S>>,
    t0: f64,
    y0: &[f64],
    t_end: f64,
    opts: &Options,
) -> Result<ParameterSensitivity, SimError> {
    let var = Variational::parameters_only(sys, params);
    let z = simulate(&var, t0, &var.start(y0), t_end, opts, &mut NoObserver)?.y;
    Ok(ParameterSensitivity {
        y: z[..var.n].to_vec(),
        dy_dp: var.parameter_columns(&z),
        tangential_events: var.tangential_events(),
        moved_breakpoints: var.moved_breakpoints(),
    })
}

/// The sensitivities to parameters along a run, at given times.
#[derive(Debug, Clone)]
pub struct SampledSensitivity {
    /// At each time `i`, the state `y[i]`; of each parameter `k`, `dy_dp[k][i] = dy/dp_k` and
    /// `drate_dp[k][i] = d(dy/dt)/dp_k = J dy/dp_k + df/dp_k` (its component of `v1` is the
    /// sensitivity of `a1`), all in the mode of the step there.
    pub y: Vec<Vec<f64>>,
    /// `dy/dp` at each sample, by parameter.
    pub dy_dp: Vec<Vec<Vec<f64>>>,
    /// `d(dy/dt)/dp` at each sample, by parameter.
    pub drate_dp: Vec<Vec<Vec<f64>>>,
    /// Of each parameter: see [`Variational::moved_breakpoints`].
    pub moved_breakpoints: Vec<u64>,
}

/// Samples the augmented dense output at increasing `times` (a time between steps is taken
/// from the first step that reaches it, as the run's own samples are).
struct Sampler<'t> {
    times: &'t [f64],
    next: usize,
    z: Vec<f64>,
    dz: Vec<f64>,
    out: SampledSensitivity,
}

impl<S: HybridSystem> Observer<Variational<'_, S>> for Sampler<'_> {
    fn on_step(&mut self, sys: &Variational<'_, S>, mode: &S::Mode, seg: &impl Segment) -> ControlFlow<()> {
        while let Some(&t) = self.times.get(self.next).filter(|t| **t <= seg.t1()) {
            seg.eval(t, &mut self.z);
            sys.rhs(mode, t, &self.z, &mut self.dz);
            self.out.y.push(self.z[..sys.n].to_vec());
            for k in 0..sys.params.len() {
                self.out.dy_dp[k].push(sys.parameter_column(&self.z, k).to_vec());
                self.out.drate_dp[k].push(sys.parameter_column(&self.dz, k).to_vec());
            }
            self.next += 1;
        }
        ControlFlow::Continue(())
    }
}

/// [`parameter_sensitivity`] sampled at `times` (increasing, in `[t0, t_end]`), instead of
/// at the end alone.
pub fn parameter_sensitivity_at<S: HybridSystem>(
    sys: &S,
    params: Vec<Parameter<'_, S>>,
    t0: f64,
    y0: &[f64],
    times: &[f64],
    opts: &Options,
) -> Result<SampledSensitivity, SimError> {
    let var = Variational::parameters_only(sys, params);
    let (dim, k) = (var.dim(), var.params.len());
    let empty = SampledSensitivity {
        y: vec![],
        dy_dp: vec![vec![]; k],
        drate_dp: vec![vec![]; k],
        moved_breakpoints: vec![],
    };
    let mut sampler = Sampler { times, next: 0, z: vec![0.0; dim], dz: vec![0.0; dim], out: empty };
    let t_end = times.last().copied().unwrap_or(t0);
    simulate(&var, t0, &var.start(y0), t_end, opts, &mut sampler)?;
    sampler.out.moved_breakpoints = var.moved_breakpoints();
    Ok(sampler.out)
}

#[cfg(test)]
mod tests {
    use super::*;

    use crate::model::Robot;
    use crate::models::solenoid::{SolenoidParams, SolenoidRobot};
    use crate::reference::{damped_solenoid_scenario, BouncingBall as Ball};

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
        let s = parameter_sensitivity(&ball, vec![param], 0.0, &y0, t_end, &opts).unwrap();
        let end = |b: &Ball| simulate(b, 0.0, &y0, t_end, &opts, &mut NoObserver).unwrap();
        let (yp, ym) = (end(&plus), end(&minus));
        assert_eq!(end(&ball).stats.events.values().sum::<u64>(), 3, "three bounces");
        let dy_de = &s.dy_dp[0];
        for (i, d) in dy_de.iter().enumerate() {
            let fd = (yp.y[i] - ym.y[i]) / (2.0 * h);
            assert!((d - fd).abs() <= 1e-6 * fd.abs().max(1.0), "dy{i}/de {d} vs {fd}");
        }
        assert!(dy_de[0].abs() > 0.1, "the bounces move the ball: {dy_de:?}");
        assert_eq!((s.tangential_events, s.moved_breakpoints), (0, vec![0]));
    }

    /// The damped solenoid at 6 Hz (clutch locks and releases, buffer impacts) and its members
    /// at `k1 +- h` and `c1 +- h`, `h = 1e-6` of the value.
    struct Family {
        base: SolenoidRobot,
        members: Vec<(SolenoidRobot, SolenoidRobot, f64)>,
    }

    impl Family {
        fn new() -> Family {
            let p = damped_solenoid_scenario(6.0);
            let at = |q: SolenoidParams| SolenoidRobot::new(q).unwrap();
            let (hk, hc) = (1e-6 * p.k1, 1e-6 * p.c1);
            Family {
                base: at(p),
                members: vec![
                    (
                        at(SolenoidParams { k1: p.k1 + hk, ..p }),
                        at(SolenoidParams { k1: p.k1 - hk, ..p }),
                        hk,
                    ),
                    (
                        at(SolenoidParams { c1: p.c1 + hc, ..p }),
                        at(SolenoidParams { c1: p.c1 - hc, ..p }),
                        hc,
                    ),
                ],
            }
        }

        /// The parameters `which` (0: `k1`, 1: `c1`).
        fn params(&self, which: &[usize]) -> Vec<Parameter<'_, SolenoidRobot>> {
            which
                .iter()
                .map(|k| {
                    let (plus, minus, h) = &self.members[*k];
                    Parameter { plus, minus, h: *h }
                })
                .collect()
        }
    }

    /// The parameter columns of `var` after 1 s from rest, and the accepted and rejected steps.
    fn columns(var: &Variational<'_, SolenoidRobot>, opts: &Options) -> (Vec<Vec<f64>>, (u64, u64)) {
        let y0 = var.sys.rest_state();
        let out = simulate(var, 0.0, &var.start(&y0), 1.0, opts, &mut NoObserver).unwrap();
        assert!(out.stats.events.values().sum::<u64>() >= 10, "through locks and impacts: {:?}", out.stats);
        (var.parameter_columns(&out.y), (out.stats.accepted_steps, out.stats.rejected_steps))
    }

    /// The largest difference of two sets of columns, relative to the largest component of each
    /// column.
    fn worst(a: &[Vec<f64>], b: &[Vec<f64>]) -> f64 {
        a.iter()
            .zip(b)
            .map(|(a, b)| {
                let scale = a.iter().fold(0.0f64, |m, v| m.max(v.abs()));
                assert!(scale > 0.0);
                a.iter().zip(b).map(|(x, y)| (x - y).abs() / scale).fold(0.0, f64::max)
            })
            .fold(0.0, f64::max)
    }

    /// Steps of at most 0.1 ms at loose tolerances: the error norm of every step is so small
    /// that the controller grows each proposal by its largest factor, whatever columns the norm
    /// covers, so runs carrying different columns take the same steps.
    fn fixed_steps() -> Options {
        Options { max_step: Some(1e-4), rtol: 1e-3, atol: 1e-3, ..Options::default() }
    }

    /// Two parameters in one run against each in its own run: to round-off on the same steps;
    /// each run choosing its own steps at the default tolerances, to the integrator's
    /// tolerance (100 rtol, rtol = 1e-9, over the run's locks and impacts).
    #[test]
    fn two_parameters_in_one_run_equal_each_in_its_own_run() {
        let family = Family::new();
        let run = |which: &[usize], opts: &Options| {
            columns(&Variational::parameters_only(&family.base, family.params(which)), opts)
        };
        let (both, both_steps) = run(&[0, 1], &fixed_steps());
        let (k1, k1_steps) = run(&[0], &fixed_steps());
        let (c1, c1_steps) = run(&[1], &fixed_steps());
        assert_eq!((both_steps, both_steps), (k1_steps, c1_steps), "the same steps");
        let own = [k1[0].clone(), c1[0].clone()];
        assert!(worst(&both, &own) <= 1e-13, "on the same steps: {:e}", worst(&both, &own));
        let opts = Options::default();
        let (both, _) = run(&[0, 1], &opts);
        let own = [run(&[0], &opts).0[0].clone(), run(&[1], &opts).0[0].clone()];
        assert!(worst(&both, &own) <= 1e-7, "on their own steps: {:e}", worst(&both, &own));
    }

    /// The parameter columns without `S` against those of the run carrying it: to round-off on
    /// the same steps, to the integrator's tolerance on their own (as above).
    #[test]
    fn without_the_matrix_the_parameter_columns_are_those_of_the_run_carrying_it() {
        let family = Family::new();
        let with = |opts: &Options| {
            columns(&Variational::with_parameters(&family.base, family.params(&[0, 1])), opts)
        };
        let without = |opts: &Options| {
            columns(&Variational::parameters_only(&family.base, family.params(&[0, 1])), opts)
        };
        let ((a, a_steps), (b, b_steps)) = (with(&fixed_steps()), without(&fixed_steps()));
        assert_eq!(a_steps, b_steps, "the same steps");
        assert!(worst(&a, &b) <= 1e-13, "on the same steps: {:e}", worst(&a, &b));
        let ((a, _), (b, _)) = (with(&Options::default()), without(&Options::default()));
        assert!(worst(&a, &b) <= 1e-7, "on their own steps: {:e}", worst(&a, &b));
    }
}
