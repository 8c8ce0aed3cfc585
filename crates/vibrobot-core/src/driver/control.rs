//! Step-size control: Hairer's starting step and the PI controller (Gustafsson;
//! Hairer–Wanner II.4).

use super::Options;
use crate::stepper::Method;

const SAFETY: f64 = 0.9;
const FAC_MIN: f64 = 0.2;
const FAC_MAX: f64 = 10.0;
const BETA: f64 = 0.04;
/// Smallest error norm the integral term remembers (Hairer's `facold` floor).
const ERR_FLOOR: f64 = 1e-4;

/// RMS norm of `v / (atol + rtol |y|)`.
fn scaled_norm(v: &[f64], y: &[f64], rtol: f64, atol: f64) -> f64 {
    let s: f64 = v.iter().zip(y).map(|(vi, yi)| (vi / (atol + rtol * yi.abs())).powi(2)).sum();
    (s / v.len() as f64).sqrt()
}

/// Hairer's starting step size (`hinit` of `dopri5.f`); spends one evaluation of `f`.
pub(super) fn initial_step<F: FnMut(f64, &[f64], &mut [f64])>(
    f: &mut F,
    t0: f64,
    y0: &[f64],
    f0: &[f64],
    order: f64,
    opts: &Options,
    hmax: f64,
) -> f64 {
    let d0 = scaled_norm(y0, y0, opts.rtol, opts.atol);
    let d1 = scaled_norm(f0, y0, opts.rtol, opts.atol);
    let mut h0 = if d0 < 1e-5 || d1 < 1e-5 { 1e-6 } else { 0.01 * d0 / d1 };
    h0 = h0.min(hmax);
    let y1: Vec<f64> = y0.iter().zip(f0).map(|(y, f)| y + h0 * f).collect();
    let mut f1 = vec![0.0; y0.len()];
    f(t0 + h0, &y1, &mut f1);
    let diff: Vec<f64> = f1.iter().zip(f0).map(|(a, b)| a - b).collect();
    let d2 = scaled_norm(&diff, y0, opts.rtol, opts.atol) / h0;
    let dm = d1.max(d2);
    let h1 = if dm <= 1e-15 { (h0 * 1e-3).max(1e-6) } else { (0.01 / dm).powf(1.0 / order) };
    (100.0 * h0).min(h1).min(hmax)
}

/// State of the PI controller
///
/// ```text
/// h_new = h * clamp(0.9 * err^-(1/q - 0.75 beta) * err_prev^beta, 0.2, 10),  beta = 0.04
/// ```
///
/// with no growth right after a rejection.
pub(super) struct Controller {
    /// `1/q - 0.75 beta`, `q` the method's error exponent.
    alpha: f64,
    /// Size proposed for the next attempt.
    pub h: f64,
    /// Error norm of the last accepted step (at least [`ERR_FLOOR`]).
    err_prev: f64,
    /// Proposal of the last step with non-trivial dynamics: a mode whose flow is exactly
    /// polynomial (a held body) lets the proposal grow to `hmax`, which must not carry over
    /// into the next mode.
    h_active: f64,
    last_rejected: bool,
}

impl Controller {
    /// A controller for `method` whose first attempt is `h`.
    pub fn new(method: Method, h: f64) -> Self {
        let alpha = 1.0 / method.error_exponent() - 0.75 * BETA;
        Controller { alpha, h, err_prev: ERR_FLOOR, h_active: h, last_rejected: false }
    }

    /// A step of size `hs` was rejected with error norm `err` (possibly not finite): shrink.
    pub fn reject(&mut self, hs: f64, err: f64) {
        let fac = if err.is_finite() { (SAFETY * err.powf(-self.alpha)).max(FAC_MIN) } else { FAC_MIN };
        self.h = hs * fac;
        self.last_rejected = true;
    }

    /// A step of size `hs` was accepted with error norm `err`; returns the size it proposes
    /// for the next step (which [`Self::after_event`] or [`Self::after_step`] then adopt).
    pub fn accept(&mut self, hs: f64, err: f64) -> f64 {
        let fac = if err == 0.0 {
            FAC_MAX
        } else {
            (SAFETY * err.powf(-self.alpha) * self.err_prev.powf(BETA)).clamp(FAC_MIN, FAC_MAX)
        };
        let h_next = if self.last_rejected { hs * fac.min(1.0) } else { hs * fac };
        if err > 0.0 {
            self.h_active = h_next;
        }
        self.err_prev = err.max(ERR_FLOOR);
        self.last_rejected = false;
        h_next
    }

    /// The step ended at an event: the next mode starts from at most the last proposal of
    /// non-trivial dynamics.
    pub fn after_event(&mut self, h_next: f64) {
        self.h = h_next.min(self.h_active);
    }

    /// The step ran its full length; one shortened to land on a breakpoint or the end
    /// (`landed`) keeps the larger of its proposal and the size attempted before.
    pub fn after_step(&mut self, h_next: f64, landed: bool) {
        self.h = if landed { h_next.max(self.h) } else { h_next };
    }
}
