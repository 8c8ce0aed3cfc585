//! Reference solutions with closed forms: the oracles of tests, benchmarks and docs.

use std::f64::consts::PI;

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

/// Steady mean speed of the centrifugal robot, `m2 r w / (m1 + m2)`, m/s.
pub fn centrifugal_mean_speed(m1: f64, m2: f64, r: f64, frequency_hz: f64) -> f64 {
    m2 * r * 2.0 * PI * frequency_hz / (m1 + m2)
}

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
