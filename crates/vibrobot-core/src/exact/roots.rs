//! Certified first crossing of a polynomial on an interval: each piece of the interval is
//! either proved free of crossings (from enclosures of the polynomial, of its slope or of its
//! curvature), or found to hold exactly one ([`isolate`]), which is then located to the
//! tolerance ([`refine`]: Halley's method kept inside the bracket); pieces where no enclosure
//! decides are halved, left first.

use super::poly::{eval, eval_rate, eval_rates, range, shift, Poly};

/// Most pieces examined for one crossing search before giving up (a polynomial that is
/// almost flat at zero over a long stretch; never seen on the shipped models).
const MAX_PIECES: usize = 4096;

/// Width in `s` to which the extremum of a concave piece is located: the value there is
/// flat to second order, so this is far finer than it needs to be.
const PEAK_TOL: f64 = 1e-12;

/// Most iterations of [`refine`]: each step is at most half the one before or a bisection, so
/// the steps fall below the tolerance within about bisection's count from a whole substep
/// (about 45); a bracket still wider is bisected to it after them.
const MAX_REFINE: usize = 200;

/// The piece that holds the first crossing of `P` from `<= 0` to `> 0` in `[from, to]`, where
/// `P(from) <= 0`: `Some((l, r))` where `P` crosses exactly once on `[l, r]` and is past the
/// surface at `r` (as evaluated on the piece), or `r - l <= tol` and `P(r) > 0`; `None` if
/// `P <= 0` on all of `[from, to]` up to excursions narrower than `tol`. `Err(())`:
/// [`MAX_PIECES`] pieces did not decide. `stack` is work space.
pub fn isolate(
    p: &Poly,
    from: f64,
    to: f64,
    tol: f64,
    stack: &mut Vec<(f64, f64)>,
) -> Result<Option<(f64, f64)>, ()> {
    stack.clear();
    stack.push((from, to));
    let mut pieces = 0;
    while let Some((l, r)) = stack.pop() {
        pieces += 1;
        if pieces > MAX_PIECES {
            return Err(());
        }
        let w = r - l;
        let q = if l == 0.0 && w == 1.0 { *p } else { shift(p, l, w) };
        match decide(&q) {
            Piece::Below => continue,
            Piece::Rises { until } => return Ok(Some((l, l + w * until))),
            Piece::Undecided if w <= tol => {
                if eval(&q, 1.0) > 0.0 {
                    return Ok(Some((l, r)));
                }
            }
            Piece::Undecided => {
                let mid = 0.5 * (l + r);
                stack.push((mid, r));
                stack.push((l, mid));
            }
        }
    }
    Ok(None)
}

/// What the enclosures say of `Q` on `[0, 1]`, given `Q(0) <= 0`.
enum Piece {
    /// `Q <= 0` throughout.
    Below,
    /// One crossing, in `[0, until]`, where `Q(until) > 0` and `Q` increases on `[0, until]`
    /// or is convex on `[0, 1]`.
    Rises {
        until: f64,
    },
    Undecided,
}

fn decide(q: &Poly) -> Piece {
    if range(q, 0).1 <= 0.0 {
        return Piece::Below;
    }
    let end = eval(q, 1.0);
    // Monotone: the ends decide.
    let (slope_lo, slope_hi) = range(q, 1);
    if slope_hi <= 0.0 || (slope_lo >= 0.0 && end <= 0.0) {
        return Piece::Below;
    }
    if slope_lo >= 0.0 {
        return Piece::Rises { until: 1.0 };
    }
    // Convex: the maximum is at an end; one crossing if the far end is past.
    let (curve_lo, curve_hi) = range(q, 2);
    if curve_lo >= 0.0 {
        return if end > 0.0 { Piece::Rises { until: 1.0 } } else { Piece::Below };
    }
    // Concave: the slope falls through zero at most once, at the maximum (a graze where it
    // stays at or below zero).
    if curve_hi <= 0.0 {
        let (start_rate, end_rate) = (q[1], eval_rate(q, 1.0));
        if start_rate <= 0.0 {
            return Piece::Below;
        }
        if end_rate >= 0.0 {
            return if end > 0.0 { Piece::Rises { until: 1.0 } } else { Piece::Below };
        }
        // The peak: where -Q' rises through zero, with rate -Q''.
        let fall = |u: f64| {
            let [_, rate, curve] = eval_rates(q, u);
            [-rate, -curve, 0.0]
        };
        let (a, b) = halley(fall, 0.0, -start_rate, 1.0, -end_rate, PEAK_TOL);
        let (qa, qb) = (eval(q, a), eval(q, b));
        return match (qa > 0.0, qb > 0.0) {
            (true, _) => Piece::Rises { until: a },
            (_, true) => Piece::Rises { until: b },
            _ => Piece::Below,
        };
    }
    Piece::Undecided
}

/// The crossing of `P` in `[l, r]`, where `P` rises through zero once: `(before, past)` with
/// `P(before) <= 0 < P(past)` and `past - before <= tol`, or `before = past` at an end where
/// the rounding of `P` disagrees with that of the piece it was isolated on.
pub fn refine(p: &Poly, l: f64, r: f64, tol: f64) -> (f64, f64) {
    let (fl, fr) = (eval(p, l), eval(p, r));
    if fl > 0.0 {
        return (l, l);
    }
    if fr <= 0.0 {
        return (r, r);
    }
    halley(|s| eval_rates(p, s), l, fl, r, fr, tol)
}

/// The bracket `(a, b)`, `f(a) <= 0 < f(b)`, at most `tol` wide, of a crossing of `f` in
/// `[a, b]`, where `f(x) = [value, rate, curvature]`: Halley's method (Newton's where the
/// curvature is given as 0) from the end nearer the surface, bisection instead where a step
/// leaves the bracket or is not at most half the step before (so the steps shrink at least
/// geometrically; should the iterations run out, bisection finishes). Once a step is below
/// `tol / 2` its target `x*` is bracketed by `x* - tol / 4` and `x* + 0.7 tol`: the end past
/// the surface (where the event is placed) is then a good part of the tolerance beyond the
/// crossing, not within the rounding of the state there.
fn halley(f: impl Fn(f64) -> [f64; 3], mut a: f64, fa: f64, mut b: f64, fb: f64, tol: f64) -> (f64, f64) {
    let mut x = if -fa < fb { a } else { b };
    // The last step of Halley's (or Newton's), infinite after a bisection.
    let mut last = f64::INFINITY;
    let probe = |x: f64, a: &mut f64, b: &mut f64| {
        let [v, rate, curve] = f(x);
        if x > *a && x < *b {
            if v > 0.0 {
                *b = x;
            } else {
                *a = x;
            }
        }
        [v, rate, curve]
    };
    for _ in 0..MAX_REFINE {
        let [v, rate, curve] = probe(x, &mut a, &mut b);
        if b - a <= tol {
            break;
        }
        // Halley's step (Newton's where the curvature is not given, as 0).
        let step = -2.0 * v * rate / (2.0 * rate * rate - v * curve);
        if step.abs() < 0.5 * tol {
            let target = (x + step).clamp(a, b);
            probe(target - 0.25 * tol, &mut a, &mut b);
            probe(target + 0.7 * tol, &mut a, &mut b);
            if b - a <= tol {
                break;
            }
            (x, last) = (0.5 * (a + b), f64::INFINITY);
        } else if x + step > a && x + step < b && step.abs() <= 0.5 * last {
            (x, last) = (x + step, step.abs());
        } else {
            (x, last) = (0.5 * (a + b), f64::INFINITY);
        }
    }
    // Bisection to the tolerance, should the iterations have run out (never seen); bounded,
    // as a bracket of adjacent numbers cannot be halved.
    for _ in 0..64 {
        if b - a <= tol {
            break;
        }
        probe(0.5 * (a + b), &mut a, &mut b);
    }
    (a, b)
}
