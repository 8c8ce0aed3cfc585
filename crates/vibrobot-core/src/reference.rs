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
