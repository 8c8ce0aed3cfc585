//! The Hunt–Crossley buffer's restitution, exactly.
//!
//! A mass `m` meeting the buffer `F = k delta^n (1 + lambda delta')` at speed `v_i` leaves it at
//! `v_o = e v_i`. Along the contact `m v dv/d(delta) = -k delta^n (1 + lambda v)`, so
//! `m v dv / (1 + lambda v) = -k delta^n d(delta)`; over the whole contact (`delta` from 0 back
//! to 0) the right-hand side integrates to zero, which leaves, whatever `m`, `k` and `n`,
//!
//! ```text
//! lambda (v_i + v_o) = ln((1 + lambda v_i) / (1 - lambda v_o))
//! ```
//!
//! In `u = lambda v_i`: `g(u, e) = u (1 + e) - ln(1 + u) + ln(1 - e u) = 0`. For `0 < e < 1` it
//! has one root `u > 0` (`g` grows from 0 like `u^2 (1 - e^2) / 2` and falls to `-inf` at
//! `u = 1/e`), found here by bisection to round-off; `e = 1` is `lambda = 0`. The first-order
//! `lambda = 3 (1 - e) / (2 v_i)` (Hunt and Crossley's) is this root's limit as `e -> 1`; at
//! `e = 0.8`, `v_i = 3.2 m/s` it gives 0.094 s/m where the exact damping is 0.1166 s/m.
//!
//! In the robot the plunger is also pulled by its spring and the force while it is in
//! contact, so its restitution there is this one only for an impact much shorter than a
//! period; the conversion fixes the buffer's own damping.

/// `g(u, e) / u^2`, which has the sign of `g` and keeps its digits for small `u`: there the
/// series `sum_{k >= 2} u^(k-2) ((-1)^k - e^k) / k` (the linear terms cancel), with
/// `1 - e^k = -expm1(k ln(1 + (e - 1)))` so that an `e` near 1 loses nothing either.
fn g(u: f64, e: f64) -> f64 {
    if u >= 0.1 {
        return (u * (1.0 + e) - u.ln_1p() + (-e * u).ln_1p()) / (u * u);
    }
    let ln_e = (e - 1.0).ln_1p();
    let (mut sum, mut power) = (0.0, 1.0);
    for k in 2..60 {
        let bracket = if k % 2 == 0 { -(k as f64 * ln_e).exp_m1() } else { -1.0 - (k as f64 * ln_e).exp() };
        sum += power * bracket / k as f64;
        power *= u;
        if power < 1e-18 * sum.abs() {
            break;
        }
    }
    sum
}

/// Bisection of a function positive at `lo` and negative at `hi`, to round-off.
fn bisect(f: impl Fn(f64) -> f64, mut lo: f64, mut hi: f64) -> f64 {
    for _ in 0..200 {
        let mid = 0.5 * (lo + hi);
        if mid <= lo || mid >= hi {
            break;
        }
        if f(mid) > 0.0 {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    0.5 * (lo + hi)
}

/// The damping `lambda`, s/m, that gives restitution `e` (in `(0, 1]`) at impact speed `v`
/// (m/s, > 0).
pub fn damping_for(e: f64, v: f64) -> f64 {
    if e >= 1.0 {
        return 0.0;
    }
    // g / u^2 -> (1 - e^2) / 2 > 0 as u -> 0 and g -> -inf at u = 1/e.
    bisect(|u| g(u, e), 0.0, 1.0 / e) / v
}

/// The restitution of an impact at speed `v` (m/s) against damping `lambda` (s/m).
pub fn restitution(lambda: f64, v: f64) -> f64 {
    let u = lambda * v;
    if u == 0.0 {
        return 1.0;
    }
    // g(u, .) falls from u - ln(1 + u) > 0 at e = 0 to below zero at e = min(1, 1/u).
    bisect(|e| g(u, e), 0.0, 1.0f64.min(1.0 / u))
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The exit speed of a unit mass meeting `k delta^n (1 + lambda delta')` at `v`, by RK4 with
    /// small steps until `delta` returns to 0 (the crossing interpolated linearly).
    fn simulated_restitution(k: f64, n: f64, lambda: f64, v: f64) -> f64 {
        let f = |y: [f64; 2]| [y[1], -k * y[0].max(0.0).powf(n) * (1.0 + lambda * y[1])];
        let (mut y, h) = ([0.0, v], 1e-6);
        loop {
            let k1 = f(y);
            let k2 = f([y[0] + 0.5 * h * k1[0], y[1] + 0.5 * h * k1[1]]);
            let k3 = f([y[0] + 0.5 * h * k2[0], y[1] + 0.5 * h * k2[1]]);
            let k4 = f([y[0] + h * k3[0], y[1] + h * k3[1]]);
            let next = [
                y[0] + h / 6.0 * (k1[0] + 2.0 * k2[0] + 2.0 * k3[0] + k4[0]),
                y[1] + h / 6.0 * (k1[1] + 2.0 * k2[1] + 2.0 * k3[1] + k4[1]),
            ];
            if next[0] < 0.0 && y[1] < 0.0 {
                let s = y[0] / (y[0] - next[0]);
                return -(y[1] + s * (next[1] - y[1])) / v;
            }
            y = next;
        }
    }

    #[test]
    fn the_closed_relation_is_what_an_impact_gives() {
        for (k, n, lambda, v) in [(5774.0, 1.5, 0.094, 3.2), (1e4, 1.0, 0.3, 1.0), (2e5, 2.5, 0.05, 5.0)] {
            let (exact, simulated) = (restitution(lambda, v), simulated_restitution(k, n, lambda, v));
            assert!(
                (exact - simulated).abs() < 1e-6,
                "k {k}, n {n}, lambda {lambda}: {exact} vs {simulated}"
            );
        }
    }

    #[test]
    fn damping_and_restitution_are_inverses() {
        // The shipped Hunt–Crossley scenario's old damping: e = 0.832, not the 0.8 it was meant for.
        assert!((restitution(0.094, 3.2) - 0.832).abs() < 5e-4, "{}", restitution(0.094, 3.2));
        assert!((damping_for(0.8, 3.2) - 0.1166).abs() < 5e-5, "{}", damping_for(0.8, 3.2));
        for e in [0.05, 0.3, 0.8, 0.99, 0.999999] {
            for v in [0.01, 1.0, 30.0] {
                let lambda = damping_for(e, v);
                assert!((restitution(lambda, v) - e).abs() < 1e-12, "e {e}, v {v}: lambda {lambda}");
            }
        }
        assert_eq!(damping_for(1.0, 2.0), 0.0);
        // The first-order formula is the limit e -> 1.
        let e = 0.9999;
        assert!((damping_for(e, 1.0) / (1.5 * (1.0 - e)) - 1.0).abs() < 1e-3);
    }
}
