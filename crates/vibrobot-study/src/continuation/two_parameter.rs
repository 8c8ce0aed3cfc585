//! Two-parameter continuation of period doublings: the curve in the plane of two scenario
//! keys `(p1, p2)` along which a period-`n` orbit has the Floquet multiplier -1, the border
//! between period `n` and period `2n`.
//!
//! Unknowns `u = (r, q1, q2)`: the relative state `r` at the section and the scaled parameters
//! `q_i = (p_i - a_i) / (b_i - a_i)` over the box `[a1, b1] x [a2, b2]` (the two ranges). A
//! curve point solves the `m + 1` equations
//!
//! ```text
//! F(r; p1, p2) = P(r) - r = 0,        g(r; p1, p2) = 0
//! ```
//!
//! (`P` the period-`n` stroboscopic map), with `g` the bordered test function of the period
//! doubling (Govaerts 2000, as in MatCont): with `A = DP + I` and borders `b`, `c`,
//!
//! ```text
//! [ A    b ] [v]   [0]          [ A^T  c ] [w]   [0]
//! [ c^T  0 ] [g] = [1],         [ b^T  0 ] [h] = [1].
//! ```
//!
//! `g = 0` exactly where `A` is singular (a multiplier -1). The borders are the left and right
//! singular vectors of `A`'s smallest singular value at the last curve point, so that the
//! bordered matrix is regular there and `g` is of that singular value's scale. `g`'s gradient
//! is `g_z = -w^T A_z v` for each unknown `z`, with `A_z` a forward difference of the exact
//! `DP` (step `1e-5` in `q`, `1e-5 (1 + |r|)` in `r`): `m + 2` runs of `n` periods with the
//! sensitivities through the events, run in parallel, once per curve point. The rest of the
//! Jacobian `J` (`(m + 1) x (m + 2)`) is exact, from one run: `[F_r F_q1 F_q2] = [DP - I,
//! dP/dq1, dP/dq2]`.
//!
//! From a point `u` with unit tangent `t` (the null vector of `J`), the predictor
//! `u + sigma t`, bent by the curve's curvature as on a branch, with `sigma = ds /
//! max(|(t_q1, t_q2)|, 0.1)` (`ds` a step in the box's plane), is corrected by Newton on
//! `(F, g, t . (u - u_pred)) = 0` with `g`'s row of `J` from the last curve point, updated by
//! Broyden's rule after each iteration (`F`'s rows are exact at every iteration), so one
//! corrector iteration is one run. It stops when `|F| <= tol (1 + |r|)` and
//! `|g| <= 1e-8 (1 + |r|)`, so a point's multipliers are its own run's. Step control as on a
//! branch: `ds` grows by 1.3 after a corrector of at most 3 iterations and halves after a
//! failed one (at most 10 iterations).
//!
//! Start: the one-parameter continuation in `p1` over its range at `p2 = p2_0` (the scenario's
//! value of `p2`, or `a2` where that lies outside the range), without branch switching. Each
//! period doubling of its primary branch, located there (regula falsi on `det(DP + I)`, as for
//! the branch switching of [`super::continue_orbit`]), is corrected onto the curve at fixed
//! `p2 = p2_0` (a doubling where that fails is reported in [`DoublingCurves::failures`]), then
//! followed towards both ends of `p2`'s range (the one into the box where `p2_0` is an end).
//! Each half ends at the box's edge (its last point placed on the edge), where the corrector
//! fails even at the smallest step (next to a change of the event sequence the map is not
//! smooth: a doubling meeting a grazing, say), or after `max_points` points.
//!
//! Labels: `event_sequence` between consecutive points whose orbits' event sequences differ:
//! there the doubling meets a discontinuity-induced bifurcation (a grazing, a stick phase
//! appearing or vanishing), a codimension-two point of the hybrid system.

use nalgebra::{DMatrix, DVector};
use rayon::prelude::*;
use vibrobot_core::events::EventKind;
use vibrobot_core::orbit::{MapEval, OrbitError};
use vibrobot_core::spec::Value;
use vibrobot_scenario::output::Num;
use vibrobot_scenario::registry::Neighbours;
use vibrobot_scenario::{Model, Scenario};

use super::{
    continue_orbit, failure_near, tangent, Branch, ContinuationError, ContinuationOptions, Family, Label,
    Tracer,
};
use crate::sweep::OptionError;

/// Settings of the period-doubling curves in a plane of two keys.
#[derive(Debug, Clone)]
pub struct CurveOptions {
    /// The one-parameter continuation in the first key over its range (`start..stop`: the box's
    /// first side) that finds the doublings; its `multiple`, `tol` and `max_points` (per half
    /// of a curve) serve the curves too. Its branch switching is not used.
    pub first: ContinuationOptions,
    /// The second key.
    pub second: String,
    /// The second key's range `(start, stop)`, in its unit: the box's second side.
    pub second_range: (f64, f64),
    /// Largest step along a curve, as a fraction of the box's sides.
    pub max_step: f64,
}

impl CurveOptions {
    /// The defaults for the box `first = start1..stop1`, `second = start2..stop2`: those of
    /// [`ContinuationOptions::new`] for the first key, and a largest step along a curve of
    /// 0.02.
    pub fn new(first: &str, range1: (f64, f64), second: &str, range2: (f64, f64)) -> Self {
        CurveOptions {
            first: ContinuationOptions::new(first, range1.0, range1.1),
            second: second.to_string(),
            second_range: range2,
            max_step: 0.02,
        }
    }

    /// These settings, checked (the front ends name the options from the error's `name`):
    /// [`ContinuationOptions::checked`], the second range's ends finite, the two keys
    /// different (`keys`), `max_step` in `(0, 1]`.
    pub fn checked(self) -> Result<Self, OptionError> {
        let first = self.first.checked()?;
        let bad =
            |name, value: String, expected: &str| Err(OptionError { name, value, expected: expected.into() });
        for (name, v) in [("second_start", self.second_range.0), ("second_stop", self.second_range.1)] {
            if !v.is_finite() {
                return bad(name, v.to_string(), "a finite number");
            }
        }
        if first.key == self.second {
            return bad("keys", self.second, "two different keys");
        }
        if !(self.max_step.is_finite() && self.max_step > 0.0 && self.max_step <= 1.0) {
            return bad("max_step", self.max_step.to_string(), "in (0, 1] (a fraction of the box's sides)");
        }
        Ok(CurveOptions { first, ..self })
    }
}

/// One point of a period-doubling curve.
#[derive(Debug, Clone, PartialEq)]
pub struct CurvePoint {
    /// The two keys' values, in their units.
    pub parameters: [f64; 2],
    /// Relative state of the period-`n` orbit at the section.
    pub relative: Vec<f64>,
    /// The Floquet multiplier nearest -1, `(re, im)`: `(-1, 0)` on the curve, to the
    /// corrector's tolerance.
    pub critical: (f64, f64),
    /// Every Floquet multiplier `(re, im)`, largest modulus first.
    pub multipliers: Vec<(f64, f64)>,
    /// The test function `g` at the point (zero on the curve), with the borders it was
    /// corrected with.
    pub test: f64,
    /// The kinds of the events of one orbit, in order.
    pub events: Vec<EventKind>,
    /// What happened between the previous point and this one (`event_sequence` only).
    pub labels: Vec<Label>,
}

/// Where one half of a curve ended, and why.
#[derive(Debug, Clone, PartialEq)]
pub struct CurveEnd {
    /// The two keys' values at the half's last point.
    pub parameters: [f64; 2],
    /// What happened there, in words.
    pub reason: String,
    /// Whether the half reached the box's edge (rather than stopping inside it).
    pub edge: bool,
}

/// A period-doubling curve.
#[derive(Debug, Clone, PartialEq)]
pub struct DoublingCurve {
    /// Period multiple `n` of the orbit that doubles.
    pub multiple: usize,
    /// `period-n to 2n from P`, `P` the first key's value of the doubling it started from (the
    /// `curve` column of `curves.csv`).
    pub name: String,
    /// Its points, from the half towards the second range's start (reversed) through the start
    /// point to the half towards its stop.
    pub points: Vec<CurvePoint>,
    /// How each half ended, in the order of [`Self::points`].
    pub ends: Vec<CurveEnd>,
    /// Simulated time spent on the curve, in excitation periods (every run of the corrector and
    /// of the gradients).
    pub periods_simulated: f64,
}

/// The period-doubling curves of a box and the branch they started from.
#[derive(Debug, Clone, PartialEq)]
pub struct DoublingCurves {
    /// The second key's value `p2_0` where the curves start.
    pub second_start: f64,
    /// The primary branch of the one-parameter continuation in the first key at `p2_0`.
    pub branch: Branch,
    /// One curve per period doubling of that branch, in the branch's order.
    pub curves: Vec<DoublingCurve>,
    /// The doublings of the branch where no curve could start, and why.
    pub failures: Vec<String>,
}

/// Forward-difference step of `A_z`, in `q` (and in `r` relative to `1 + |r|`).
const DIFFERENCE: f64 = 1e-5;

/// Tolerance on `|g| / (1 + |r|)`: `g` is of the scale of `DP + I`'s smallest singular value,
/// and its evaluation carries the integration's error, which stalls the corrector well above
/// `tol` on some curves; `curves.csv` reports how near -1 the multiplier then is.
const TEST_TOL: f64 = 1e-8;

/// Most corrector iterations (with `g`'s row updated by Broyden's rule, convergence is
/// superlinear, not quadratic).
const MAX_ITERATIONS: usize = 10;

/// The period-doubling curves through the doublings of the first key's primary branch at the
/// second key's start (see the module documentation).
pub fn doubling_curves(base: &Scenario, opts: &CurveOptions) -> Result<DoublingCurves, ContinuationError> {
    let (a2, b2) = opts.second_range;
    if a2 == b2 || !(b2 - a2).is_finite() {
        return Err(ContinuationError::EmptyRange { start: a2, stop: b2 });
    }
    let key = vibrobot_scenario::keys::find(&opts.second).ok_or_else(|| {
        vibrobot_scenario::ScenarioError::invalid(&opts.second, "(no such key)", "a key of `vibrobot keys`")
    })?;
    let given = base
        .values
        .real_opt(key)
        .ok_or_else(|| ContinuationError::NotNumeric { key: opts.second.clone() })?;
    let p2_0 = if (a2.min(b2)..=a2.max(b2)).contains(&given) { given } else { a2 };
    let mut at_start = base.clone();
    at_start.set(&opts.second, Value::Real(p2_0))?;
    let first = ContinuationOptions { switch: false, ..opts.first.clone() };
    let mut branches = continue_orbit(&at_start, &first)?;
    let branch = branches.swap_remove(0);
    let n = branch.multiple;
    let m = branch.points.first().map_or(0, |p| p.relative.len());
    let range1 = first.stop - first.start;
    let tracer =
        Tracer { family: Family { base: &at_start, key: &first.key }, opts: &first, range: range1, m };
    let plane = Plane {
        base,
        keys: [&first.key, &opts.second],
        start: [first.start, a2],
        stop: [first.stop, b2],
        range: [range1, b2 - a2],
        m,
        n,
        opts,
    };
    let q2_0 = (p2_0 - a2) / (b2 - a2);
    let (mut curves, mut failures) = (Vec::new(), Vec::new());
    for i in (1..branch.points.len()).filter(|&i| branch.points[i].labels.contains(&Label::PeriodDoubling)) {
        let mut periods = 0.0;
        let (a, b) = (&branch.points[i - 1], &branch.points[i]);
        let found = tracer.doubling(n, a, b, &mut periods).and_then(|(ustar, _)| {
            let u0 = DVector::from_iterator(m + 2, ustar.iter().copied().chain([q2_0]));
            plane.curve(u0, &mut periods)
        });
        match found {
            Ok(curve) => curves.push(DoublingCurve { periods_simulated: periods, ..curve }),
            Err(err) => {
                failures.push(format!("no curve from the period doubling near {}: {err}", b.parameter))
            }
        }
    }
    Ok(DoublingCurves { second_start: p2_0, branch, curves, failures })
}

/// `A = DP + I`.
fn shifted(map: &MapEval) -> DMatrix<f64> {
    let m = map.jacobian.nrows();
    &map.jacobian + DMatrix::identity(m, m)
}

/// `(v, g)` of the bordered system `[A b; c^T 0] (v, g) = (0, 1)`.
fn bordered(a: &DMatrix<f64>, b: &DVector<f64>, c: &DVector<f64>) -> Option<(DVector<f64>, f64)> {
    let m = a.nrows();
    let mut k = DMatrix::zeros(m + 1, m + 1);
    k.view_mut((0, 0), (m, m)).copy_from(a);
    k.view_mut((0, m), (m, 1)).copy_from(b);
    k.view_mut((m, 0), (1, m)).copy_from(&c.transpose());
    let mut rhs = DVector::zeros(m + 1);
    rhs[m] = 1.0;
    let x = k.lu().solve(&rhs)?;
    Some((x.rows(0, m).clone_owned(), x[m]))
}

/// The borders `b`, `c` of the test function: the left and right singular vectors of the
/// smallest singular value of `A` at a curve point.
#[derive(Clone)]
struct Borders {
    b: DVector<f64>,
    c: DVector<f64>,
}

impl Borders {
    fn of(a: &DMatrix<f64>) -> Borders {
        let svd = a.clone().svd(true, true);
        let k = svd.singular_values.imin();
        let b = svd.u.expect("asked for U").column(k).clone_owned();
        let c = svd.v_t.expect("asked for V^T").row(k).transpose();
        Borders { b, c }
    }

    /// `g` at `A`.
    fn test(&self, a: &DMatrix<f64>) -> Option<f64> {
        bordered(a, &self.b, &self.c).map(|(_, g)| g)
    }
}

/// One run at a curve's unknowns: `F`, `[F_r F_q1 F_q2]` and the map's evaluation.
#[derive(Clone)]
struct PlaneEval {
    f: DVector<f64>,
    jac: DMatrix<f64>,
    map: MapEval,
}

/// A curve point in the making: its unknowns, run, borders, `g`, `g`'s gradient and tangent.
#[derive(Clone)]
struct State {
    u: DVector<f64>,
    eval: PlaneEval,
    borders: Borders,
    test: f64,
    gradient: DVector<f64>,
    tangent: DVector<f64>,
}

/// What following a curve in the box shares: the family, the box, the sizes, the settings.
struct Plane<'a> {
    base: &'a Scenario,
    keys: [&'a str; 2],
    start: [f64; 2],
    stop: [f64; 2],
    /// `stop - start`.
    range: [f64; 2],
    /// Size of the relative state.
    m: usize,
    /// Period multiple of the orbit.
    n: usize,
    opts: &'a CurveOptions,
}

impl Plane<'_> {
    /// The keys' values at `u` (the range's stop exactly at `q = 1`).
    fn params(&self, u: &DVector<f64>) -> [f64; 2] {
        let at = |k: usize| {
            let q = u[self.m + k];
            if q == 1.0 {
                self.stop[k]
            } else {
                self.start[k] + q * self.range[k]
            }
        };
        [at(0), at(1)]
    }

    fn at(&self, p: [f64; 2]) -> Result<(Scenario, Model), ContinuationError> {
        let mut s = self.base.clone();
        s.set(self.keys[1], Value::Real(p[1]))?;
        Family { base: &s, key: self.keys[0] }.at(p[0])
    }

    fn scale(&self, u: &DVector<f64>) -> f64 {
        1.0 + u.rows(0, self.m).amax()
    }

    /// `F`, `[F_r F_q1 F_q2]` and the map at `u`: one run with both parameters' sensitivities.
    fn eval(&self, u: &DVector<f64>, periods: &mut f64) -> Result<PlaneEval, ContinuationError> {
        let m = self.m;
        let p = self.params(u);
        let r: Vec<f64> = u.rows(0, m).iter().copied().collect();
        let (s, model) = self.at(p)?;
        let near = [Neighbours::of(&s, self.keys[0], p[0])?, Neighbours::of(&s, self.keys[1], p[1])?];
        let map = model.map_eval_with_parameters(
            &Neighbours::parameters(&near),
            &r,
            self.n,
            &self.opts.first.run_options(&s),
        )?;
        *periods += self.n as f64;
        let f = DVector::from_iterator(m, map.image.iter().zip(&r).map(|(a, b)| a - b));
        let mut jac = DMatrix::zeros(m, m + 2);
        jac.view_mut((0, 0), (m, m)).copy_from(&(&map.jacobian - DMatrix::identity(m, m)));
        for (k, dp) in map.parameters.iter().enumerate() {
            for i in 0..m {
                jac[(i, m + k)] = dp[i] * self.range[k];
            }
        }
        Ok(PlaneEval { f, jac, map })
    }

    /// `g`'s gradient at `u` (where `A = a`) with `borders`: `-w^T A_z v`, `A_z` by forward
    /// differences of the exact `DP`, the `m + 2` runs in parallel.
    fn gradient(
        &self,
        u: &DVector<f64>,
        a: &DMatrix<f64>,
        borders: &Borders,
        periods: &mut f64,
    ) -> Result<DVector<f64>, ContinuationError> {
        let m = self.m;
        let (v, _) = bordered(a, &borders.b, &borders.c).ok_or(OrbitError::Singular)?;
        let (w, _) = bordered(&a.transpose(), &borders.c, &borders.b).ok_or(OrbitError::Singular)?;
        let r: Vec<f64> = u.rows(0, m).iter().copied().collect();
        let (s, model) = self.at(self.params(u))?;
        let sopts = self.opts.first.run_options(&s);
        let column = |j: usize| -> Result<f64, ContinuationError> {
            let (jacobian, h) = if j < m {
                let h = DIFFERENCE * self.scale(u);
                let mut moved = r.clone();
                moved[j] += h;
                (model.map_eval(&moved, self.n, &sopts)?.jacobian, h)
            } else {
                let mut moved = u.clone();
                moved[j] += DIFFERENCE;
                let (s, model) = self.at(self.params(&moved))?;
                (model.map_eval(&r, self.n, &self.opts.first.run_options(&s))?.jacobian, DIFFERENCE)
            };
            // A(z + h) - A(z) = DP(z + h) - DP(z).
            let da = jacobian + DMatrix::identity(m, m) - a;
            Ok(-w.dot(&(da * &v)) / h)
        };
        let g: Vec<f64> = (0..m + 2).into_par_iter().map(column).collect::<Result<_, _>>()?;
        *periods += ((m + 2) * self.n) as f64;
        Ok(DVector::from_vec(g))
    }

    /// Newton from `pred` on `F = 0`, `g = 0` (with `borders` and the chord row `gradient`) and
    /// `normal . (u - pred) = 0`: the point, its run, `g` there and the iterations taken.
    fn correct(
        &self,
        pred: &DVector<f64>,
        normal: &DVector<f64>,
        borders: &Borders,
        gradient: &DVector<f64>,
        periods: &mut f64,
    ) -> Option<(DVector<f64>, PlaneEval, f64, usize)> {
        let (m, tol) = (self.m, self.opts.first.tol);
        let mut v = pred.clone();
        let mut gradient = gradient.clone();
        let mut last: Option<(DVector<f64>, f64)> = None;
        for iteration in 0..MAX_ITERATIONS {
            let ev = self.eval(&v, periods).ok()?;
            let g = borders.test(&shifted(&ev.map))?;
            let scale = self.scale(&v);
            if ev.f.amax() <= tol * scale && g.abs() <= TEST_TOL * scale {
                return Some((v, ev, g, iteration));
            }
            // Broyden's update of g's row by the last step `dv` and the change of `g` it made.
            if let Some((dv, g_before)) = last.take() {
                let miss = g - g_before - gradient.dot(&dv);
                gradient += &dv * (miss / dv.norm_squared());
            }
            let mut k = DMatrix::zeros(m + 2, m + 2);
            k.view_mut((0, 0), (m, m + 2)).copy_from(&ev.jac);
            k.row_mut(m).copy_from(&gradient.transpose());
            k.row_mut(m + 1).copy_from(&normal.transpose());
            let mut rhs = DVector::zeros(m + 2);
            rhs.rows_mut(0, m).copy_from(&(-&ev.f));
            rhs[m] = -g;
            rhs[m + 1] = -normal.dot(&(&v - pred));
            let dv = k.lu().solve(&rhs)?;
            v += &dv;
            last = Some((dv, g));
        }
        None
    }

    /// The state at a corrected point `u` (run `eval`, test value `test`): new borders, `g`'s
    /// gradient with them, and the tangent oriented along `prev`.
    fn state(
        &self,
        u: DVector<f64>,
        eval: PlaneEval,
        test: f64,
        prev: &DVector<f64>,
        periods: &mut f64,
    ) -> Result<State, ContinuationError> {
        let m = self.m;
        let a = shifted(&eval.map);
        let borders = Borders::of(&a);
        let gradient = self.gradient(&u, &a, &borders, periods)?;
        let mut jac = DMatrix::zeros(m + 1, m + 2);
        jac.view_mut((0, 0), (m, m + 2)).copy_from(&eval.jac);
        jac.row_mut(m).copy_from(&gradient.transpose());
        let mut t = tangent(&jac, prev).ok_or(OrbitError::Singular)?;
        if t.dot(prev) < 0.0 {
            t = -t;
        }
        Ok(State { u, eval, borders, test, gradient, tangent: t })
    }

    fn point(&self, s: &State) -> CurvePoint {
        let (multipliers, _) = s.eval.map.multipliers();
        let critical = multipliers
            .iter()
            .copied()
            .min_by(|x, y| (x.0 + 1.0).hypot(x.1).total_cmp(&(y.0 + 1.0).hypot(y.1)))
            .unwrap_or((f64::NAN, f64::NAN));
        CurvePoint {
            parameters: self.params(&s.u),
            relative: s.u.rows(0, self.m).iter().copied().collect(),
            critical,
            multipliers,
            test: s.test,
            events: s.eval.map.events.iter().map(|e| e.1).collect(),
            labels: Vec::new(),
        }
    }

    fn describe(&self, p: [f64; 2]) -> String {
        let num = |v| vibrobot_scenario::number::significant(v, 6);
        format!("{} = {}, {} = {}", self.keys[0], num(p[0]), self.keys[1], num(p[1]))
    }

    /// The curve through the doubling near `u0` (at the start's `q2`): corrected there at fixed
    /// `q2`, then followed both ways.
    fn curve(&self, u0: DVector<f64>, periods: &mut f64) -> Result<DoublingCurve, ContinuationError> {
        let m = self.m;
        let mut along = DVector::zeros(m + 2);
        along[m + 1] = 1.0;
        let e0 = self.eval(&u0, periods)?;
        let a0 = shifted(&e0.map);
        let borders = Borders::of(&a0);
        let gradient = self.gradient(&u0, &a0, &borders, periods)?;
        let (u, eval, test, _) = self
            .correct(&u0, &along, &borders, &gradient, periods)
            .ok_or(OrbitError::NoConvergence { iterations: MAX_ITERATIONS, residual: f64::NAN })?;
        let start = self.state(u, eval, test, &along, periods)?;
        let first = self.point(&start);
        let q2 = start.u[m + 1];
        let mut points = Vec::new();
        let mut ends = Vec::new();
        if q2 > 0.0 {
            let (half, end) = self.half(&start, -1.0, periods);
            points.extend(half.into_iter().rev());
            ends.push(end);
        }
        points.push(first);
        if q2 < 1.0 {
            let (half, end) = self.half(&start, 1.0, periods);
            points.extend(half);
            ends.push(end);
        }
        for i in 1..points.len() {
            if points[i].events != points[i - 1].events {
                points[i].labels.push(Label::EventSequence);
            }
        }
        let p1 = self.params(&start.u)[0];
        let name = format!("period-{} to {} from {p1:.4}", self.n, 2 * self.n);
        Ok(DoublingCurve { multiple: self.n, name, points, ends, periods_simulated: 0.0 })
    }

    /// One half of a curve from `start`, along its tangent times `sign`: its points (not the
    /// start) and how it ended.
    fn half(&self, start: &State, sign: f64, periods: &mut f64) -> (Vec<CurvePoint>, CurveEnd) {
        let (m, opts) = (self.m, self.opts);
        let mut s = State { tangent: &start.tangent * sign, ..start.clone() };
        let mut points: Vec<CurvePoint> = Vec::new();
        let mut ds = opts.max_step;
        let min_step = opts.max_step * 1e-4;
        let mut curvature: Option<DVector<f64>> = None;
        let end = |s: &State, reason: String, edge| CurveEnd { parameters: self.params(&s.u), reason, edge };
        loop {
            if points.len() >= opts.first.max_points {
                let reason = format!("{} points computed (the most asked for)", points.len());
                return (points, end(&s, reason, false));
            }
            let t = &s.tangent;
            let sigma = ds / t[m].hypot(t[m + 1]).max(0.1);
            let mut pred = &s.u + t * sigma;
            if let Some(k) = &curvature {
                pred += k * (0.5 * sigma * sigma);
            }
            let Some((mut v, mut ev, mut g, iterations)) =
                self.correct(&pred, t, &s.borders, &s.gradient, periods)
            else {
                ds *= 0.5;
                if ds < min_step {
                    let near = points
                        .windows(2)
                        .rev()
                        .take(5)
                        .find(|w| w[0].events != w[1].events)
                        .map(|w| self.describe(w[1].parameters));
                    return (points, end(&s, failure_near(near, "curve"), false));
                }
                continue;
            };
            // Past the box's edge: the point on the edge instead, where the chord to `v` crosses it.
            let crossing = [m, m + 1]
                .into_iter()
                .filter_map(|k| {
                    let bound = if v[k] > 1.0 {
                        1.0
                    } else if v[k] < 0.0 {
                        0.0
                    } else {
                        return None;
                    };
                    Some(((bound - s.u[k]) / (v[k] - s.u[k]), k, bound))
                })
                .min_by(|a, b| a.0.total_cmp(&b.0));
            if let Some((w, k, bound)) = crossing {
                let mut on_edge = &s.u + (&v - &s.u) * w;
                on_edge[k] = bound;
                let mut normal = DVector::zeros(m + 2);
                normal[k] = 1.0;
                let Some(found) = self.correct(&on_edge, &normal, &s.borders, &s.gradient, periods) else {
                    let reason = "the corrector did not converge on the box's edge".to_string();
                    return (points, end(&s, reason, false));
                };
                (v, ev, g, _) = found;
            }
            let next = match self.state(v, ev, g, &s.tangent, periods) {
                Ok(next) => next,
                Err(err) => return (points, end(&s, err.to_string(), false)),
            };
            points.push(self.point(&next));
            if let Some((_, k, _)) = crossing {
                let edge = self.params(&next.u)[k - m];
                let reason = format!("it reaches the box's edge {} = {}", self.keys[k - m], Num(edge));
                return (points, end(&next, reason, true));
            }
            let moved = (&next.u - &s.u).norm();
            curvature = (moved > 0.0).then(|| (&next.tangent - &s.tangent) / moved);
            s = next;
            if iterations <= 3 {
                ds = (ds * 1.3).min(opts.max_step);
            }
        }
    }
}

/// `curves.csv`: a row per curve point: the curve's name ([`DoublingCurve::name`]), the two
/// keys' values, the section's relative state, the multiplier nearest -1 (real and imaginary
/// parts, and its distance from -1), the test function `g`, the event sequence of one orbit
/// (kinds joined by `;`) and the labels.
pub fn curves_csv(curves: &[DoublingCurve], keys: [&str; 2], relative_names: &[&str]) -> String {
    let mut w = csv::WriterBuilder::new().from_writer(Vec::new());
    let mut header = vec!["curve".to_string(), keys[0].to_string(), keys[1].to_string()];
    header.extend(relative_names.iter().map(|n| format!("section_{n}")));
    header.extend(
        ["multiplier_re", "multiplier_im", "multiplier_distance", "test_function", "events", "label"]
            .map(String::from),
    );
    w.write_record(&header).expect("writing to memory");
    for c in curves {
        for p in &c.points {
            let num = |v: f64| Num(v).to_string();
            let mut row = vec![c.name.clone(), num(p.parameters[0]), num(p.parameters[1])];
            row.extend(p.relative.iter().map(|v| num(*v)));
            let (re, im) = p.critical;
            row.extend([num(re), num(im), num((re + 1.0).hypot(im)), num(p.test)]);
            row.push(p.events.iter().map(|e| e.name()).collect::<Vec<_>>().join(";"));
            row.push(p.labels.iter().map(|l| l.name()).collect::<Vec<_>>().join(";"));
            w.write_record(&row).expect("writing to memory");
        }
    }
    String::from_utf8(w.into_inner().expect("flushing to memory")).expect("CSV of UTF-8 fields")
}

/// The period of the motion from rest over an `n x n` grid of the box: the brute-force picture
/// the curves are drawn over.
#[derive(Debug, Clone, PartialEq)]
pub struct PeriodMap {
    /// The first key's grid values.
    pub xs: Vec<f64>,
    /// The second key's grid values.
    pub ys: Vec<f64>,
    /// `periods[iy * xs.len() + ix]`: the period multiple at `(xs[ix], ys[iy])`; `None` where
    /// the motion is not periodic, undecided or the run failed.
    pub periods: Vec<Option<f64>>,
}

/// The [`PeriodMap`] of `base` over `n` (at least 1) values of each of `keys` in `ranges`
/// (inclusive, evenly spaced): one steady-state run from rest per point ([`crate::sweep::Study`], in parallel,
/// with the default steady-state settings and the scenario's time limit).
pub fn period_map(
    base: &Scenario,
    keys: [&str; 2],
    ranges: [(f64, f64); 2],
    n: usize,
) -> Result<PeriodMap, crate::sweep::StudyError> {
    let axis = |k: usize| {
        let (a, b) = ranges[k];
        let values =
            (0..n).map(|i| if n == 1 { a } else { a + (b - a) * i as f64 / (n - 1) as f64 }).collect();
        crate::grid::Axis { key: keys[k].to_string(), values }
    };
    let grid = crate::grid::Grid { axes: vec![axis(0), axis(1)] };
    let study = crate::sweep::Study::of_scenario(
        base.clone(),
        "the continued scenario",
        grid,
        crate::sweep::StudyOptions::default(),
    )?;
    let (xs, ys) = (study.grid.axes[0].values.clone(), study.grid.axes[1].values.clone());
    let indices: Vec<usize> = (0..study.grid.len()).collect();
    let mut periods = vec![None; xs.len() * ys.len()];
    // Rows come in grid order, the first key slowest.
    for row in study.run(&indices, &std::sync::atomic::AtomicBool::new(false), &|| {}) {
        if let Ok(p) = &row.outcome {
            if let vibrobot_core::steady::Periodicity::Periodic(k) = p.steady.periodicity {
                periods[(row.index % ys.len()) * xs.len() + row.index / ys.len()] = Some(k as f64);
            }
        }
    }
    Ok(PeriodMap { xs, ys, periods })
}

/// `STEM.png/.svg`: the curves in the plane of `keys`, each in its own colour, over `map` (its
/// colour `log2 n` of the period `n`), or alone on plain axes without one.
pub fn curves_figure(
    stem: &std::path::Path,
    title: &str,
    keys: [&str; 2],
    curves: &[DoublingCurve],
    map: Option<&PeriodMap>,
) -> Result<Vec<std::path::PathBuf>, vibrobot_plot::PlotError> {
    let (x_label, y_label) = (crate::figure::key_label(keys[0]), crate::figure::key_label(keys[1]));
    let points: Vec<Vec<(f64, f64)>> = curves
        .iter()
        .map(|c| c.points.iter().map(|p| (p.parameters[0], p.parameters[1])).collect())
        .collect();
    let labels: Vec<String> = curves.iter().map(|c| format!("period doubling: {}", c.name)).collect();
    match map {
        Some(map) => {
            let overlays: Vec<vibrobot_plot::Overlay> = labels
                .iter()
                .zip(&points)
                .map(|(label, points)| vibrobot_plot::Overlay { label, points })
                .collect();
            // log2 n: periods 1, 2, 4 and 8 evenly apart on the colour ramp.
            let values: Vec<Option<f64>> = map.periods.iter().map(|n| n.map(f64::log2)).collect();
            let m = vibrobot_plot::Map {
                x_label: &x_label,
                y_label: &y_label,
                value_label: "log₂ n, n the period of the motion from rest (sweep)",
                missing: "not periodic, undecided or failed (sweep)",
                xs: &map.xs,
                ys: &map.ys,
                values: &values,
            };
            vibrobot_plot::heatmap_with_curves(stem, title, &m, &overlays)
        }
        None => {
            let xy: Vec<(Vec<f64>, Vec<f64>)> = points.iter().map(|p| p.iter().copied().unzip()).collect();
            let lines: Vec<vibrobot_plot::Curve> = labels
                .iter()
                .zip(&xy)
                .map(|(label, (x, y))| vibrobot_plot::Curve {
                    label: label.clone(),
                    x,
                    y,
                    style: vibrobot_plot::Style::Line,
                })
                .collect();
            vibrobot_plot::xy(stem, title, &x_label, &y_label, &lines, vibrobot_plot::Scale::default())
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// `g` is zero exactly at a singular `A`, of the scale of its smallest singular value
    /// nearby, and `-w^T A_z v` is its derivative.
    #[test]
    fn the_bordered_test_function_vanishes_where_dp_plus_i_is_singular() {
        let a = |s: f64| DMatrix::from_row_slice(3, 3, &[s, 0.0, 0.0, 0.3, 2.0, 0.5, 0.1, 0.0, 1.5]);
        let borders = Borders::of(&a(1e-3));
        assert!(borders.test(&a(0.0)).unwrap().abs() <= 1e-3 * 1e-3, "{:?}", borders.test(&a(0.0)));
        let (g, h) = (borders.test(&a(1e-3)).unwrap(), 1e-7);
        let sigma = a(1e-3).singular_values().min();
        assert!((g.abs() - sigma).abs() <= 0.01 * sigma, "g = {g}, smallest singular value {sigma}");
        let (v, _) = bordered(&a(1e-3), &borders.b, &borders.c).unwrap();
        let (w, _) = bordered(&a(1e-3).transpose(), &borders.c, &borders.b).unwrap();
        let mut da = DMatrix::zeros(3, 3);
        da[(0, 0)] = 1.0;
        let formula = -w.dot(&(da * &v));
        let difference = (borders.test(&a(1e-3 + h)).unwrap() - g) / h;
        assert!((formula - difference).abs() <= 1e-5 * difference.abs(), "{formula} against {difference}");
    }
}
