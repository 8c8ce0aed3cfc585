//! The extrema of the body's speed `v1` and acceleration `a1` along a run, from the dense
//! output of every accepted step rather than from the output samples, so that they do not
//! depend on `output.sample_hz`.
//!
//! On each step `[t0, t1]` (all in one mode: events end steps, so `t0` and `t1` give the
//! one-sided limits at every event) the interpolant of `v1` and its first two time
//! derivatives (`a1` and the jerk) are read at `n + 1` equally spaced instants, at most
//! `T / 32` apart. Between two instants where `a1` changes sign, `v1` has an extremum: its
//! instant is found by bisection on `a1` to `1e-14 s` (or the spacing of floating-point times)
//! and `v1` read there; likewise a sign change of the jerk brackets an extremum of `a1`. The
//! extrema are thus those of the dense output (of the method's order) wherever `v1` and `a1`
//! have at most one extremum between instants `T / 32` apart.

use crate::driver::Segment;

/// Running extrema of `v1` and `a1`.
#[derive(Debug, Clone, Copy)]
pub struct Extrema {
    spacing: f64,
    /// `(min, max)` of `v1`, m/s.
    pub speed: (f64, f64),
    /// `(min, max)` of `a1`, m/s^2.
    pub accel: (f64, f64),
}

impl Extrema {
    /// No values yet, for an excitation period `period`.
    pub fn new(period: f64) -> Self {
        Extrema {
            spacing: period / 32.0,
            speed: (f64::INFINITY, f64::NEG_INFINITY),
            accel: (f64::INFINITY, f64::NEG_INFINITY),
        }
    }

    /// Takes a speed and an acceleration in.
    pub fn add(&mut self, v: f64, a: f64) {
        self.speed = (self.speed.0.min(v), self.speed.1.max(v));
        self.accel = (self.accel.0.min(a), self.accel.1.max(a));
    }

    /// The extrema on one accepted step.
    pub fn step(&mut self, seg: &impl Segment) {
        self.over(seg, seg.t0(), seg.t1());
    }

    /// The extrema on `[t0, t1]`, a part of the step `seg`.
    pub fn over(&mut self, seg: &impl Segment, t0: f64, t1: f64) {
        let mut prev = (t0, seg.eval_rates(t0, 1));
        self.add(prev.1[0], prev.1[1]);
        if t1 <= t0 {
            return;
        }
        let n = ((t1 - t0) / self.spacing).ceil().max(1.0) as usize;
        for k in 1..=n {
            let t = if k == n { t1 } else { t0 + (t1 - t0) * (k as f64 / n as f64) };
            let now = seg.eval_rates(t, 1);
            self.add(now[0], now[1]);
            for d in [1, 2] {
                if (prev.1[d] > 0.0) != (now[d] > 0.0) {
                    let at = seg.eval_rates(sign_change(seg, prev.0, t, d), 1);
                    self.add(at[0], at[1]);
                }
            }
            prev = (t, now);
        }
    }
}

/// Bisection on `[a, b]` for where the `d`-th derivative of `v1` changes sign.
fn sign_change(seg: &impl Segment, mut a: f64, mut b: f64, d: usize) -> f64 {
    let positive = |t: f64| seg.eval_rates(t, 1)[d] > 0.0;
    let left = positive(a);
    while b - a > 1e-14 {
        let m = 0.5 * (a + b);
        if m <= a || m >= b {
            break;
        }
        if positive(m) == left {
            a = m;
        } else {
            b = m;
        }
    }
    0.5 * (a + b)
}
