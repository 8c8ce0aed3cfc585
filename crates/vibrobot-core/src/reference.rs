//! The catalogue of reference problems, the oracles of tests, benchmarks and docs: closed
//! forms (the centrifugal robot from rest, its mean speed, the solenoid's release windows),
//! a brute-force reference for the solenoid robot, and the damped solenoid robot whose
//! regimes the tests pin. The paper's own cases are `vibrobot_scenario::paper`.

use std::f64::consts::PI;

use crate::events::EventKind;
use crate::hybrid::{Direction, Guard, HybridSystem, Jump};

use crate::models::solenoid::{SolenoidParams, SolenoidRobot};

/// Position and velocity `(x1, v1)` of the centrifugal robot from rest with `phi0 = 0`
/// (spec, "Closed-form solution"), with `A = m2 r w^2 / (m1 + m2)`, `T = 1/f`:
///
/// ```text
/// 0 <= t <= T/2:   v1 = (A/w) sin(wt),        x1 = (A/w^2)(1 - cos(wt))
/// T/2 < t < 3T/4:  v1 = 0,                     x1 = 2A/w^2
/// t >= 3T/4:       v1 = (A/w)(1 + sin(wt)),  x1 = 2A/w^2 + (A/w)(t - 3T/4) - (A/w^2) cos(wt)
/// ```
pub fn centrifugal(m1: f64, m2: f64, r: f64, frequency_hz: f64, t: f64) -> (f64, f64) {
    let w = 2.0 * PI * frequency_hz;
    let a = m2 * r * w * w / (m1 + m2);
    let period = 1.0 / frequency_hz;
    let wt = w * t;
    if t <= 0.5 * period {
        ((a / (w * w)) * (1.0 - wt.cos()), (a / w) * wt.sin())
    } else if t < 0.75 * period {
        (2.0 * a / (w * w), 0.0)
    } else {
        let x = 2.0 * a / (w * w) + (a / w) * (t - 0.75 * period) - (a / (w * w)) * wt.cos();
        (x, (a / w) * (1.0 + wt.sin()))
    }
}

/// Steady mean speed of the centrifugal robot, `m2 r w / (m1 + m2)`, m/s (the model's own
/// closed form, which it reports as its reference).
pub use crate::models::centrifugal::closed_form_mean_speed as centrifugal_mean_speed;

/// First clutch lock and release of the centrifugal robot from rest, `(T/2, 3T/4)`, s.
pub fn centrifugal_first_stick(frequency_hz: f64) -> (f64, f64) {
    (0.5 / frequency_hz, 0.75 / frequency_hz)
}

/// A body of inertia `m` driven by `F0 cos(w t)` against a Coulomb rolling resistance
/// `F_r = ratio F0` on an overrunning clutch, from rest at `t = 0`, for `ratio` in
/// `[0.7, 1)`: every period it rolls in a short window around `w t = 2 pi k` and locks
/// again before the next one. Returns `(x1(t_end), locks, releases)` by the piecewise closed
/// form, with `theta = w t - 2 pi k` and `theta_r = acos(ratio)`:
///
/// ```text
/// release at theta = -theta_r (k >= 1; at k = 0 the body rolls from theta = 0),
/// v = F0 / (m w) [sin(theta) - sin(theta_0) - ratio (theta - theta_0)],   theta_0 = -theta_r or 0
/// lock at the root theta_l in (theta_0, pi/2] of v = 0;  dx = integral of v dt
/// ```
///
/// Roots by bisection to round-off; differences of cosines in product form (no cancellation
/// for windows as narrow as `1 - ratio = 1e-6`).
pub fn release_windows(m: f64, f0: f64, frequency_hz: f64, ratio: f64, t_end: f64) -> (f64, u64, u64) {
    assert!((0.7..1.0).contains(&ratio), "ratio = {ratio}: the closed form needs [0.7, 1)");
    let w = 2.0 * PI * frequency_hz;
    let theta_r = ratio.acos();
    // cos(a) - cos(b), stable for a ~ b.
    let cos_diff = |a: f64, b: f64| 2.0 * (0.5 * (a + b)).sin() * (0.5 * (b - a)).sin();
    let speed = |th0: f64, th: f64| (th.sin() - th0.sin()) - ratio * (th - th0);
    // Displacement over [th0, th] in units of F0 / (m w^2).
    let travel =
        |th0: f64, th: f64| cos_diff(th0, th) - th0.sin() * (th - th0) - 0.5 * ratio * (th - th0).powi(2);
    let (mut x, mut locks, mut releases) = (0.0, 0u64, 0u64);
    let theta_end = w * t_end;
    let mut k = 0u64;
    loop {
        let base = 2.0 * PI * k as f64;
        let th0 = if k == 0 { 0.0 } else { -theta_r };
        if base + th0 >= theta_end {
            break;
        }
        if k > 0 {
            releases += 1;
        }
        // v > 0 on (th0, th_l): bisection from the far side of the drive's zero.
        let (mut lo, mut hi) = (theta_r, 0.5 * PI);
        assert!(speed(th0, hi) < 0.0, "no lock before a quarter period at ratio {ratio}");
        for _ in 0..200 {
            let mid = 0.5 * (lo + hi);
            if speed(th0, mid) > 0.0 {
                lo = mid;
            } else {
                hi = mid;
            }
        }
        let th_l = 0.5 * (lo + hi);
        let stop = th_l.min(theta_end - base);
        x += f0 / (m * w * w) * travel(th0, stop);
        if base + th_l < theta_end {
            locks += 1;
        } else {
            break;
        }
        k += 1;
    }
    (x, locks, releases)
}

/// Plunger damping `c1` and viscous rolling damping of the damped solenoid robot, N s/m.
pub const DAMPED_SOLENOID_C1: f64 = 0.5;
/// Its viscous rolling resistance, N s/m.
pub const DAMPED_SOLENOID_ROLLING_DAMPING: f64 = 2.0;

/// The damped solenoid robot at `frequency_hz` (plunger damping 0.5 N s/m, rolling damping
/// 2 N s/m; otherwise the paper's values, the force amplitude that of the default 6 Hz): it
/// has a period-doubling cascade in frequency, found with `vibrobot bifurcation`.
pub fn damped_solenoid(frequency_hz: f64) -> SolenoidParams {
    SolenoidParams {
        frequency_hz,
        c1: DAMPED_SOLENOID_C1,
        damping_n_s_m: DAMPED_SOLENOID_ROLLING_DAMPING,
        ..Default::default()
    }
}

/// `scenarios/solenoid_damped.toml` at `frequency_hz`: [`damped_solenoid`] with the force
/// amplitude fixed at 3.979 N.
pub fn damped_solenoid_scenario(frequency_hz: f64) -> SolenoidParams {
    SolenoidParams { amplitude_n: 3.979, ..damped_solenoid(frequency_hz) }
}

/// Brute-force reference for the solenoid robot: classical RK4 at a fixed, small step, with
/// the contact force as the plain function `max(0, k2 delta + c2 delta')` while
/// `delta = d - delta0 > 0` (the clamped Kelvin-Voigt law), the damper `c1 d'`, and the clutch
/// handled by exact projection at the end of each step (lock: `v1 := 0` once it turns negative
/// with `N < 0`; release once `N > 0`). A step across which the regime changes (contact,
/// clamp, clutch) is retaken as `REFINE` substeps, so a switch costs an error of order
/// `h / REFINE` instead of `h` (the damped buffer's force jumps by `c2 delta'` at an impact).
/// Returns the final state, the contact closings, and the locks that held for more than
/// `hold` seconds.
pub fn solenoid_brute_force(p: &SolenoidParams, t_end: f64, h: f64, hold: f64) -> ([f64; 4], u32, u32) {
    const REFINE: usize = 256;
    let mb = SolenoidRobot::new(*p).expect("valid solenoid parameters").body_mass;
    let force = |t: f64| p.amplitude_n * (std::f64::consts::TAU * p.frequency_hz * t).cos();
    let buffer_law = |y: &[f64; 4]| p.k2 * (y[2] - y[0] - p.delta0) + p.c2 * (y[3] - y[1]);
    let net = |t: f64, y: &[f64; 4]| {
        let (d, dv) = (y[2] - y[0], y[3] - y[1]);
        let buffer = if d > p.delta0 { buffer_law(y).max(0.0) } else { 0.0 };
        force(t) + p.k1 * d + p.c1 * dv + buffer
    };
    // The plunger feels -F - k1 d - c1 d' - contact = -N.
    let f = |t: f64, y: &[f64; 4], stuck: bool| {
        let n = net(t, y);
        [y[1], if stuck { 0.0 } else { n / mb }, y[3], -n / p.m2]
    };
    #[derive(Clone, Copy)]
    struct State {
        t: f64,
        y: [f64; 4],
        stuck: bool,
        closings: u32,
        long_locks: u32,
        lock_t: f64,
    }
    let regime = |s: &State| (s.y[2] - s.y[0] > p.delta0, buffer_law(&s.y) > 0.0, s.stuck);
    let step = |s: &mut State, h: f64| {
        let add = |a: &[f64; 4], k: &[f64; 4], c: f64| {
            [a[0] + c * k[0], a[1] + c * k[1], a[2] + c * k[2], a[3] + c * k[3]]
        };
        let (t, y) = (s.t, s.y);
        let k1 = f(t, &y, s.stuck);
        let k2 = f(t + 0.5 * h, &add(&y, &k1, 0.5 * h), s.stuck);
        let k3 = f(t + 0.5 * h, &add(&y, &k2, 0.5 * h), s.stuck);
        let k4 = f(t + h, &add(&y, &k3, h), s.stuck);
        let open_before = y[2] - y[0] < p.delta0;
        for i in 0..4 {
            s.y[i] += h / 6.0 * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i]);
        }
        s.t += h;
        if open_before && s.y[2] - s.y[0] >= p.delta0 {
            s.closings += 1;
        }
        if !s.stuck && s.y[1] < 0.0 {
            s.y[1] = 0.0;
            if net(s.t, &s.y) < 0.0 {
                s.stuck = true;
                s.lock_t = s.t;
            }
        } else if s.stuck && net(s.t, &s.y) > 0.0 {
            s.stuck = false;
            if s.t - s.lock_t > hold {
                s.long_locks += 1;
            }
        }
    };
    let mut s = State { t: 0.0, y: [0.0; 4], stuck: false, closings: 0, long_locks: 0, lock_t: 0.0 };
    for _ in 0..(t_end / h).round() as usize {
        let before = s;
        step(&mut s, h);
        if regime(&before) != regime(&s) {
            s = before;
            for _ in 0..REFINE {
                step(&mut s, h / REFINE as f64);
            }
        }
    }
    if s.stuck && s.t - s.lock_t > hold {
        s.long_locks += 1;
    }
    (s.y, s.closings, s.long_locks)
}

/// A ball bouncing on a floor with restitution `e` under `g = 9.81 m/s^2`: state `[y, v]`,
/// one guard (`y` falling through 0) and the jump `v := -e v`. Dropped from 1 m at rest, its
/// `k`-th impact is at `t_1 (1 + 2 (e + ... + e^(k-1)))`, `t_1 = sqrt(2/g)`: the oracle of the
/// driver's event location and of the sensitivities through impacts.
pub struct BouncingBall {
    /// Coefficient of restitution.
    pub e: f64,
}

/// Gravity of [`BouncingBall`], m/s^2.
pub const BALL_G: f64 = 9.81;

static FLOOR: [Guard; 1] = [Guard { name: "floor", direction: Direction::Down }];

impl HybridSystem for BouncingBall {
    type Mode = ();
    fn dim(&self) -> usize {
        2
    }
    fn rhs(&self, _: &(), _: f64, y: &[f64], dy: &mut [f64]) {
        dy[0] = y[1];
        dy[1] = -BALL_G;
    }
    fn guards(&self, _: &()) -> &'static [Guard] {
        &FLOOR
    }
    fn guard_values(&self, _: &(), _: f64, y: &[f64], out: &mut [f64]) {
        out[0] = y[0];
    }
    fn jump(&self, _: &(), _: usize, _: f64, y: &mut [f64]) -> Jump<()> {
        y[1] *= -self.e;
        Jump { mode: (), kind: Some(EventKind::other("bounce")) }
    }
    fn initial_mode(&self, _: f64, _: &[f64]) {}
}
