//! Event location on one step: which guard crosses first, when (ITP on the interpolant), and
//! which guard values carry over a jump.

use crate::hybrid::{Direction, Guard};

/// Most scans of one step in [`first_crossing`]: each rescan follows a located crossing, and
/// stops as soon as the same crossing is found again.
const MAX_SCANS: usize = 8;

/// Most iterations of [`locate`]; ITP needs at most one more than bisection's
/// `log2(width / tol)`, about 50 for a step of a quarter period at `tol = 1e-13`.
const MAX_ITP_ITERATIONS: usize = 200;

/// Where guard `index` of the current step first crosses, refined on the interpolant.
pub(super) struct Crossing {
    /// End of the final bracket, past the surface: the event time.
    pub t: f64,
    /// Start of the final bracket, before the surface.
    pub before: f64,
    pub index: usize,
}

/// ITP search (Oliveira & Takahashi, ACM TOMS 47(1), 2021) for the crossing in `[a, b]`
/// where `fa` is before the surface (or on it) and `fb` past it. Returns the final bracket
/// `(before, past)`, at most `tol` wide.
///
/// ITP interpolates like regula falsi, truncates the step towards the midpoint and projects
/// it into a shrinking window around the midpoint, so it converges superlinearly on simple
/// roots and never needs more than one evaluation beyond bisection's count, also at the
/// nearly tangent crossings of a graze where regula falsi stalls.
pub(crate) fn locate(
    g: &mut impl FnMut(f64) -> f64,
    dir: Direction,
    mut a: f64,
    fa: f64,
    mut b: f64,
    fb: f64,
    tol: f64,
) -> (f64, f64) {
    // Oriented so that "before" is <= 0 and "past" is > 0.
    let orient = |v: f64| match dir {
        Direction::Up => v,
        Direction::Down => -v,
    };
    let (mut fa, mut fb) = (orient(fa), orient(fb));
    let eps = 0.5 * tol;
    if b - a <= tol {
        return (a, b);
    }
    let kappa1 = 0.2 / (b - a);
    let n_max = ((b - a) / tol).log2().ceil() as i32 + 1;
    // eps 2^(n_max - j) at iteration j.
    let mut reach = eps * 2f64.powi(n_max);
    for _ in 0..MAX_ITP_ITERATIONS {
        if b - a <= tol {
            break;
        }
        let mid = 0.5 * (a + b);
        let radius = reach - 0.5 * (b - a);
        reach *= 0.5;
        let delta = kappa1 * (b - a) * (b - a);
        let xf = (b * fa - a * fb) / (fa - fb);
        let sigma = (mid - xf).signum();
        let xt = if delta <= (mid - xf).abs() { xf + sigma * delta } else { mid };
        let mut x = if (xt - mid).abs() <= radius { xt } else { mid - sigma * radius };
        // Keep the probe strictly inside, at least a quarter tolerance from either end.
        let margin = 0.25 * tol;
        if !(x > a + margin && x < b - margin) {
            x = mid;
        }
        let fx = orient(g(x));
        if fx > 0.0 {
            b = x;
            fb = fx;
        } else {
            a = x;
            fa = fx;
        }
    }
    (a, b)
}

/// For guards that keep their name and direction across a jump, the value to compare with
/// at restart: the last value known to be before the surface. `values` holds the new
/// guards' values at the jump on entry; those of guards that carry are replaced. Guard
/// `skip` of `old` (the one just handled) never carries.
pub(crate) fn carry(
    old: &[Guard],
    before: &[f64],
    at: &[f64],
    skip: Option<usize>,
    new: &[Guard],
    values: &mut [f64],
) {
    for (g, value) in new.iter().zip(values) {
        let kept = old
            .iter()
            .enumerate()
            .find(|(j, o)| Some(*j) != skip && o.name == g.name && o.direction == g.direction);
        if let Some((j, o)) = kept {
            *value = if o.direction.crossed(before[j], at[j]) { before[j] } else { at[j] };
        }
    }
}

/// Earliest guard crossing on the sampled step (`ts` sorted, `gs` row-major, one row of guard
/// values per sample), refined by [`locate`]. Both ends of each located bracket are added as
/// samples and the scan repeated: a guard that crossed and came back between two samples (a
/// shallow dip, as of `v1` at a graze) shows up against the new samples, and its earlier
/// crossing wins. `eval(t, row)` writes all guard values at `t`; `row` is work space of one
/// value per guard.
pub(super) fn first_crossing(
    guards: &[Guard],
    ts: &mut Vec<f64>,
    gs: &mut Vec<f64>,
    eval: &mut impl FnMut(f64, &mut [f64]),
    tol: f64,
    row: &mut [f64],
) -> Option<Crossing> {
    let ng = guards.len();
    let mut best: Option<Crossing> = None;
    let row = &mut row[..ng];
    for _ in 0..MAX_SCANS {
        let mut found: Option<Crossing> = None;
        for (i, guard) in guards.iter().enumerate() {
            let dir = guard.direction;
            let Some(j) = (0..ts.len() - 1).find(|&j| dir.crossed(gs[j * ng + i], gs[(j + 1) * ng + i]))
            else {
                continue;
            };
            if found.as_ref().is_some_and(|c| c.t <= ts[j]) {
                continue;
            }
            let mut g = |tt: f64| {
                eval(tt, &mut *row);
                row[i]
            };
            let (before, te) =
                locate(&mut g, dir, ts[j], gs[j * ng + i], ts[j + 1], gs[(j + 1) * ng + i], tol);
            if found.as_ref().is_none_or(|c| te < c.t) {
                found = Some(Crossing { t: te, before, index: i });
            }
        }
        let Some(c) = found else {
            return best;
        };
        if best.as_ref().is_some_and(|b| b.t == c.t && b.index == c.index) {
            return best;
        }
        // Both ends of the final bracket become samples, so the rescan sees this crossing
        // again on a bracket already narrower than `tol` and needs no new search.
        for tc in [c.before, c.t] {
            let pos = ts.partition_point(|&s| s < tc);
            if ts.get(pos) != Some(&tc) {
                eval(tc, &mut *row);
                ts.insert(pos, tc);
                let at = pos * ng;
                gs.splice(at..at, row.iter().copied());
            }
        }
        best = Some(c);
    }
    best
}
