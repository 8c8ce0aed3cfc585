//! Certified first crossing of a polynomial on an interval: each piece of the interval is
//! either proved free of crossings (from enclosures of the polynomial, of its slope or of its
//! curvature), or found to hold exactly one, which is then located to the tolerance; pieces
//! where no enclosure decides are halved, left first.

use super::poly::{eval, eval_rate, range, shift, Poly};
use crate::driver::locate;
use crate::hybrid::Direction;

/// Most pieces examined for one crossing search before giving up (a polynomial that is
/// almost flat at zero over a long stretch; never seen on the shipped models).
const MAX_PIECES: usize = 4096;

/// Width in `s` to which the extremum of a concave piece is located: the value there is
/// flat to second order, so this is far finer than it needs to be.
const PEAK_TOL: f64 = 1e-12;

/// The first crossing of `P` from `<= 0` to `> 0` in `[from, to]`, where `P(from) <= 0`:
/// `Some((before, past))` with `P(before) <= 0 < P(past)` and `past - before <= tol` (or
/// `before = past` where the rounding of the polynomial shifted to a piece disagrees with that
/// of `P` at an end), `None` if `P <= 0` on all of it up to excursions narrower than `tol`.
/// `Err(())`: [`MAX_PIECES`] pieces did not decide.
pub fn first_crossing(p: &Poly, from: f64, to: f64, tol: f64) -> Result<Option<(f64, f64)>, ()> {
    let mut stack = vec![(from, to)];
    let mut pieces = 0;
    while let Some((l, r)) = stack.pop() {
        pieces += 1;
        if pieces > MAX_PIECES {
            return Err(());
        }
        let w = r - l;
        let q = shift(p, l, w);
        match decide(&q) {
            Piece::Below => continue,
            Piece::Rises { until } => return Ok(Some(refine(p, l, l + w * until, tol))),
            Piece::Undecided if w <= tol => {
                if eval(&q, 1.0) > 0.0 {
                    return Ok(Some(refine(p, l, r, tol)));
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
    let end = eval(q, 1.0);
    if range(q, 0).1 <= 0.0 {
        return Piece::Below;
    }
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
        let mut fall = |u: f64| eval_rate(q, u);
        let (a, b) = locate(&mut fall, Direction::Down, 0.0, start_rate, 1.0, end_rate, PEAK_TOL);
        let (qa, qb) = (eval(q, a), eval(q, b));
        return match (qa > 0.0, qb > 0.0) {
            (true, _) => Piece::Rises { until: a },
            (_, true) => Piece::Rises { until: b },
            _ => Piece::Below,
        };
    }
    Piece::Undecided
}

/// The crossing of `P` in `[l, r]`, where `P` rises through zero once: ITP to `tol`.
fn refine(p: &Poly, l: f64, r: f64, tol: f64) -> (f64, f64) {
    let (fl, fr) = (eval(p, l), eval(p, r));
    if fl > 0.0 {
        return (l, l);
    }
    if fr <= 0.0 {
        return (r, r);
    }
    let mut g = |s: f64| eval(p, s);
    locate(&mut g, Direction::Up, l, fl, r, fr, tol)
}
