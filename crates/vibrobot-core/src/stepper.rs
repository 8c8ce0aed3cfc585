//! One explicit Runge–Kutta step, its error norm and its dense output.
//!
//! The stepper knows nothing of step-size control, events or modes: it takes a step of a
//! given size from `(t0, y0)` with `k_1 = f(t0, y0)` already known, and reports the scaled
//! error norm of Hairer's codes,
//!
//! ```text
//! sc_i = atol + rtol * max(|y0_i|, |y1_i|)
//! DOPRI5: err = sqrt( mean_i (err4_i / sc_i)^2 )
//! DOP853: err = |h| E5 / sqrt(n (E5 + 0.01 E3)),  E_q = sum_i (err_q_i / sc_i)^2
//! ```
//!
//! and, on request, the coefficients of the continuous extension (see [`Dense`]).

// The stage loops index several arrays in step with the formulas; zipped iterators would hide them.
#![allow(clippy::needless_range_loop)]

use crate::hybrid::HybridSystem;
use crate::tableau::{Tableau, DOP853, DOPRI5};

/// Which solver to use: a Runge–Kutta pair, or the closed-form flow of a model that is
/// linear within each mode ([`crate::exact`]), or whichever of the two applies.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Method {
    /// Dormand–Prince 5(4), 4th-order dense output (`ode45`, SciPy `RK45`).
    Dopri5,
    /// Dormand–Prince 8(5,3), 7th-order dense output (SciPy `DOP853`).
    #[default]
    Dop853,
    /// Closed-form flows and certified event location ([`crate::exact`]); no tableau.
    Exact,
    /// [`Method::Exact`] where the model is linear within each mode, [`Method::Dop853`]
    /// otherwise ([`Method::for_system`]).
    Auto,
}

impl Method {
    /// The pair's tableau. Panics for [`Method::Exact`] and [`Method::Auto`], for which no
    /// stepper is built (the driver refuses them before building one).
    pub fn tableau(self) -> &'static Tableau {
        match self {
            Method::Dopri5 => &DOPRI5,
            Method::Dop853 => &DOP853,
            Method::Exact | Method::Auto => panic!("{} has no Runge-Kutta tableau", self.name()),
        }
    }

    /// Exponent order used by the step-size controller (`q + 1`, `q` the lower order).
    /// Panics for [`Method::Exact`] and [`Method::Auto`], as [`Method::tableau`].
    pub fn error_exponent(self) -> f64 {
        match self {
            Method::Dopri5 => 5.0,
            Method::Dop853 => 8.0,
            Method::Exact | Method::Auto => panic!("{} has no step-size controller", self.name()),
        }
    }

    /// The method's word for `simulation.method`.
    pub fn name(self) -> &'static str {
        match self {
            Method::Exact => "exact",
            Method::Auto => "auto",
            rk => rk.tableau().name,
        }
    }

    /// The method that runs `sys`: [`Method::Auto`] becomes [`Method::Exact`] where `sys`
    /// declares itself linear within its modes ([`HybridSystem::linear_in_modes`]),
    /// [`Method::Dop853`] otherwise; any other method is itself.
    pub fn for_system<S: HybridSystem + ?Sized>(self, sys: &S) -> Method {
        match self {
            Method::Auto if sys.linear_in_modes().is_ok() => Method::Exact,
            Method::Auto => Method::Dop853,
            m => m,
        }
    }
}

/// Continuous extension of one step, in the nested form of Hairer's codes:
///
/// ```text
/// y(t0 + th h) = r1 + th (r2 + (1-th) (r3 + th (r4 + (1-th) (r5 + ...))))
/// ```
///
/// with `r1 = y0`, `r2 = y1 - y0`, `r3 = h f0 - r2`, `r4 = r2 - h f1 - r3`, and the remaining
/// rows `h * sum_j d_j k_j` from the tableau. The factors alternate `th`, `1 - th`.
#[derive(Debug, Clone)]
pub struct Dense {
    /// Start of the step, s.
    pub t0: f64,
    /// Size of the step, s.
    pub h: f64,
    /// End of the interval on which the interpolant is used (`t0 + h`, or an event time).
    pub t_end: f64,
    n: usize,
    rows: usize,
    /// Row `j` at `r[j * stride ..][.. n]`, `stride` being `n` rounded up to whole blocks (the
    /// padding stays zero).
    stride: usize,
    r: Vec<f64>,
}

impl Dense {
    fn new(n: usize) -> Self {
        let stride = n.div_ceil(BLOCK) * BLOCK;
        Dense { t0: 0.0, h: 0.0, t_end: 0.0, n, rows: 0, stride, r: vec![0.0; 8 * stride] }
    }

    /// Interpolated state at `t` (meant for `t0 <= t <= t0 + h`).
    pub fn eval(&self, t: f64, out: &mut [f64]) {
        let th = if self.h == 0.0 { 0.0 } else { (t - self.t0) / self.h };
        let th1 = 1.0 - th;
        // Row j (0-based) is multiplied into the bracket by th (j even) or 1-th (j odd).
        let fac = [th, th1];
        let (n, stride, last) = (self.n, self.stride, self.rows - 1);
        // Blocks of four components, each accumulated in registers.
        for (blk, o) in out[..n].chunks_mut(BLOCK).enumerate() {
            let off = blk * BLOCK;
            let mut acc = [0.0; BLOCK];
            acc.copy_from_slice(&self.r[last * stride + off..last * stride + off + BLOCK]);
            for j in (0..last).rev() {
                let (f, r) = (fac[j & 1], &self.r[j * stride + off..j * stride + off + BLOCK]);
                for l in 0..BLOCK {
                    acc[l] = r[l] + f * acc[l];
                }
            }
            // Element by element: `copy_from_slice` of these few values is a call to memcpy.
            for (o, a) in o.iter_mut().zip(acc) {
                *o = a;
            }
        }
    }

    /// Component `i` of the interpolant at `t` with its first and second time derivatives
    /// (the bracket of [`Dense::eval`] differentiated along with it: each factor `th` or
    /// `1 - th` has the derivative `+1` or `-1` in `th`).
    pub fn eval_rates(&self, t: f64, i: usize) -> [f64; 3] {
        let th = if self.h == 0.0 { 0.0 } else { (t - self.t0) / self.h };
        let (stride, last) = (self.stride, self.rows - 1);
        let (mut y, mut dy, mut d2y) = (self.r[last * stride + i], 0.0, 0.0);
        for j in (0..last).rev() {
            let (f, df) = if j & 1 == 0 { (th, 1.0) } else { (1.0 - th, -1.0) };
            d2y = 2.0 * df * dy + f * d2y;
            dy = df * y + f * dy;
            y = self.r[j * stride + i] + f * y;
        }
        if self.h == 0.0 {
            return [y, 0.0, 0.0];
        }
        [y, dy / self.h, d2y / (self.h * self.h)]
    }
}

/// Width of the component blocks the combination loops work on (the state is padded to a
/// multiple of it, so each block is a fixed-size loop the compiler vectorises).
const BLOCK: usize = 4;

/// The non-zero weights of a row of the tableau, as `(stage, weight)`.
fn nonzero(w: &[f64]) -> Vec<(usize, f64)> {
    w.iter().copied().enumerate().filter(|&(_, x)| x != 0.0).collect()
}

/// `out_i = base_i + h sum_j w_j k_ji` (`base = None`: zero) for every component `i` of `out`,
/// where stage `j` occupies `k[j * stride ..]`.
#[inline(always)]
fn combine(k: &[f64], stride: usize, row: &[(usize, f64)], h: f64, base: Option<&[f64]>, out: &mut [f64]) {
    for (blk, o) in out.chunks_mut(BLOCK).enumerate() {
        let off = blk * BLOCK;
        let mut acc = [0.0; BLOCK];
        for &(j, w) in row {
            let kj = &k[j * stride + off..j * stride + off + BLOCK];
            for l in 0..BLOCK {
                acc[l] += w * kj[l];
            }
        }
        for (l, o) in o.iter_mut().enumerate() {
            *o = base.map_or(0.0, |b| b[off + l]) + h * acc[l];
        }
    }
}

/// Work space and results of one Runge–Kutta step.
///
/// Stage `j` is stored at `k[j * stride ..][.. n]`, the stride being `n` rounded up to whole
/// blocks of four (the padding stays zero), and each linear combination
/// `y0 + h sum_j w_j k_j` runs over the non-zero weights only, four components at a time.
pub struct Stepper {
    /// The pair.
    pub method: Method,
    n: usize,
    stride: usize,
    k: Vec<f64>,
    /// Non-zero weights of the rows `a_st`, of `b`, of the error estimators and of the dense
    /// output rows.
    a: Vec<Vec<(usize, f64)>>,
    b: Vec<(usize, f64)>,
    errors: Vec<Vec<(usize, f64)>>,
    dense_rows: Vec<Vec<(usize, f64)>>,
    ytmp: Vec<f64>,
    /// Solution at the end of the last step.
    pub y1: Vec<f64>,
    /// `f(t0 + h, y1)` after the last step (the next step's stage 0).
    pub f1: Vec<f64>,
    /// Error estimates, one block of `n` per estimator of the tableau.
    err: Vec<f64>,
    /// The continuous extension of the last step.
    pub dense: Dense,
    t0: f64,
    h: f64,
    rtol: f64,
    atol: f64,
    /// Right-hand-side evaluations made by this stepper.
    pub rhs_evals: u64,
}

impl Stepper {
    /// A stepper for `n` components with error norm tolerances `rtol`, `atol`.
    pub fn new(method: Method, n: usize, rtol: f64, atol: f64) -> Self {
        let tab = method.tableau();
        let stride = n.div_ceil(BLOCK) * BLOCK;
        Stepper {
            method,
            n,
            stride,
            k: vec![0.0; tab.c.len() * stride],
            a: tab.a.iter().map(|row| nonzero(row)).collect(),
            b: nonzero(tab.b),
            errors: tab.errors.iter().map(|(_, e)| nonzero(e)).collect(),
            dense_rows: tab.dense.iter().map(|row| nonzero(row)).collect(),
            ytmp: vec![0.0; n],
            y1: vec![0.0; n],
            f1: vec![0.0; n],
            err: vec![0.0; tab.errors.len() * n],
            dense: Dense::new(n),
            t0: 0.0,
            h: 0.0,
            rtol,
            atol,
            rhs_evals: 0,
        }
    }

    /// Stage `st`'s derivative.
    fn k_mut(&mut self, st: usize) -> &mut [f64] {
        &mut self.k[st * self.stride..st * self.stride + self.n]
    }

    /// Evaluates stage `st` at `t0 + c_st h`, from `y0 + h sum_j a_st,j k_j`.
    ///
    /// Always inlined: called with the same `f` from [`Self::step`] and
    /// [`Self::build_dense`], it is otherwise left out of line (about 2 % slower on the paper's
    /// 3-s runs).
    #[inline(always)]
    fn stage<F: FnMut(f64, &[f64], &mut [f64])>(&mut self, f: &mut F, y0: &[f64], st: usize) {
        let c = self.method.tableau().c[st];
        combine(&self.k, self.stride, &self.a[st], self.h, Some(y0), &mut self.ytmp);
        let (t, n, at) = (self.t0 + c * self.h, self.n, st * self.stride);
        f(t, &self.ytmp, &mut self.k[at..at + n]);
        self.rhs_evals += 1;
    }

    /// Takes one step of size `h` from `(t0, y0)` where `f0 = f(t0, y0)`. Leaves `y1`,
    /// `f1 = f(t0 + h, y1)` and the error estimate; returns the scaled error norm
    /// (accept when `<= 1`).
    pub fn step<F>(&mut self, f: &mut F, t0: f64, y0: &[f64], f0: &[f64], h: f64) -> f64
    where
        F: FnMut(f64, &[f64], &mut [f64]),
    {
        let tab = self.method.tableau();
        let n = self.n;
        self.t0 = t0;
        self.h = h;
        self.k_mut(0).copy_from_slice(f0);
        // DOPRI5's last stage is f(t0 + h, y1) itself (first same as last).
        let fsal = if tab.fsal_last_stage { tab.stages - 1 } else { tab.stages };
        for st in 1..fsal {
            self.stage(f, y0, st);
        }
        combine(&self.k, self.stride, &self.b, h, Some(y0), &mut self.y1);
        f(t0 + h, &self.y1, &mut self.f1);
        self.rhs_evals += 1;
        let f1 = std::mem::take(&mut self.f1);
        self.k_mut(fsal).copy_from_slice(&f1);
        self.f1 = f1;
        for (err, w) in self.err.chunks_exact_mut(n).zip(&self.errors) {
            combine(&self.k, self.stride, w, h, None, err);
        }
        self.error_norm(y0)
    }

    fn error_norm(&self, y0: &[f64]) -> f64 {
        let n = self.n as f64;
        let scale = |i: usize| self.atol + self.rtol * y0[i].abs().max(self.y1[i].abs());
        let sum_sq = |e: &[f64]| e.iter().enumerate().map(|(i, ei)| (ei / scale(i)).powi(2)).sum::<f64>();
        match self.method {
            Method::Dopri5 => (sum_sq(&self.err) / n).sqrt(),
            Method::Dop853 | Method::Exact | Method::Auto => {
                let (e5, e3) = (sum_sq(&self.err[..self.n]), sum_sq(&self.err[self.n..]));
                let den = e5 + 0.01 * e3;
                if den <= 0.0 {
                    return 0.0;
                }
                // The estimates already carry the factor h; Hairer's formula divides it out
                // once: |h| * (E5/h^2) / sqrt(n (E5 + 0.01 E3)/h^2) = E5 / sqrt(n den).
                e5 / (n * den).sqrt()
            }
        }
    }

    /// Builds the continuous extension of the last step (DOP853 spends three more
    /// right-hand-side evaluations here).
    pub fn build_dense<F>(&mut self, f: &mut F, y0: &[f64])
    where
        F: FnMut(f64, &[f64], &mut [f64]),
    {
        let tab = self.method.tableau();
        let (h, n) = (self.h, self.n);
        for st in tab.stages + 1..tab.c.len() {
            self.stage(f, y0, st);
        }
        let d = &mut self.dense;
        d.t0 = self.t0;
        d.h = h;
        d.t_end = self.t0 + h;
        d.rows = 4 + tab.dense.len();
        for i in 0..n {
            let dy = self.y1[i] - y0[i];
            let bspl = h * self.k[i] - dy;
            let st = d.stride;
            d.r[i] = y0[i];
            d.r[st + i] = dy;
            d.r[2 * st + i] = bspl;
            d.r[3 * st + i] = dy - h * self.f1[i] - bspl;
        }
        for (row, w) in self.dense_rows.iter().enumerate() {
            let at = (4 + row) * d.stride;
            combine(&self.k, self.stride, w, h, None, &mut d.r[at..at + n]);
        }
    }
}

#[cfg(test)]
mod tests {
    //! Convergence order at fixed step size on a smooth non-autonomous problem with a known
    //! solution: `x'' = -x + cos(2t)` from rest, `x = (cos t - cos 2t) / 3`.
    use super::*;

    fn rhs(t: f64, y: &[f64], dy: &mut [f64]) {
        dy[0] = y[1];
        dy[1] = -y[0] + (2.0 * t).cos();
    }

    fn exact(t: f64) -> [f64; 2] {
        [(t.cos() - (2.0 * t).cos()) / 3.0, (-t.sin() + 2.0 * (2.0 * t).sin()) / 3.0]
    }

    /// Max error at step ends and at step midpoints (via dense output) over [0, 4].
    fn run(method: Method, steps: usize) -> (f64, f64) {
        let mut st = Stepper::new(method, 2, 1e-6, 1e-6);
        let mut f = rhs;
        let h = 4.0 / steps as f64;
        let mut y = vec![0.0, 0.0];
        let mut f0 = vec![0.0; 2];
        rhs(0.0, &y, &mut f0);
        let (mut e_end, mut e_mid) = (0.0f64, 0.0f64);
        let mut mid = [0.0; 2];
        for s in 0..steps {
            let t0 = s as f64 * h;
            st.step(&mut f, t0, &y, &f0, h);
            st.build_dense(&mut f, &y);
            st.dense.eval(t0 + 0.5 * h, &mut mid);
            let ex = exact(t0 + 0.5 * h);
            e_mid = e_mid.max((mid[0] - ex[0]).abs()).max((mid[1] - ex[1]).abs());
            y.copy_from_slice(&st.y1);
            f0.copy_from_slice(&st.f1);
            let ex = exact(t0 + h);
            e_end = e_end.max((y[0] - ex[0]).abs()).max((y[1] - ex[1]).abs());
        }
        (e_end, e_mid)
    }

    fn observed_order(method: Method, n1: usize) -> (f64, f64) {
        let (a_end, a_mid) = run(method, n1);
        let (b_end, b_mid) = run(method, 2 * n1);
        ((a_end / b_end).log2(), (a_mid / b_mid).log2())
    }

    #[test]
    fn dopri5_converges_with_order_5() {
        let (p, pd) = observed_order(Method::Dopri5, 40);
        assert!((p - 5.0).abs() <= 0.3, "observed order {p}");
        // Shampine's dense output is locally O(h^5): the interpolant converges like y.
        assert!((pd - 5.0).abs() <= 0.3, "observed dense order {pd}");
    }

    #[test]
    fn dop853_converges_with_order_8() {
        let (p, pd) = observed_order(Method::Dop853, 10);
        assert!((p - 8.0).abs() <= 0.3, "observed order {p}");
        // The 7th-order continuous extension has local error O(h^8).
        assert!((pd - 8.0).abs() <= 0.3, "observed dense order {pd}");
    }

    #[test]
    fn dense_output_hits_both_ends() {
        for m in [Method::Dopri5, Method::Dop853] {
            let mut st = Stepper::new(m, 2, 1e-6, 1e-6);
            let mut f = rhs;
            let y0 = [0.3, -0.2];
            let mut f0 = [0.0; 2];
            rhs(0.1, &y0, &mut f0);
            st.step(&mut f, 0.1, &y0, &f0, 0.25);
            st.build_dense(&mut f, &y0);
            let mut out = [0.0; 2];
            st.dense.eval(0.1, &mut out);
            assert_eq!(out, y0);
            st.dense.eval(0.35, &mut out);
            for i in 0..2 {
                assert!((out[i] - st.y1[i]).abs() < 1e-15);
            }
        }
    }
}
