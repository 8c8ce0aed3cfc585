//! Multiple shooting: a period-`n` orbit as its `n` section states `R = (r_0, .., r_(n-1))`,
//! one per excitation period, joined by the one-period map `P`:
//!
//! ```text
//! G_i(R) = P(r_i) - r_(i+1 mod n) = 0,   i = 0 .. n-1
//!
//!      [ DP(r_0)   -I                   ]
//! DG = [           DP(r_1)  -I          ]       R_k+1 = R_k - DG^-1 G(R_k)
//!      [                     ...     -I ]
//!      [ -I                    DP(r_n-1)]
//! ```
//!
//! Each block `DP(r_i)` is the exact one-period Jacobian ([`map_eval`]), so an iteration costs
//! the `n` periods one of single shooting does; the block-cyclic matrix is factored whole
//! (dense LU, `nm x nm`). Its entries grow like `|DP|`, where single shooting's `D(P^n) - I`
//! grows like `|DP|^n`: each unknown is carried one period only, so an unstable orbit or a
//! long period keeps the Newton basin of the one-period map, and a guess may be `n` states
//! that do not yet join up (samples of a run). Converged when
//! `max_i |G_i| <= tol (1 + max_i |r_i|)` (max norms). The Floquet multipliers are the
//! eigenvalues of the monodromy `DP(r_(n-1)) ... DP(r_0)`, which is `D(P^n)(r_0)` by the chain
//! rule; `DG` is singular exactly where that has a multiplier 1 (`DG v = 0` is `v_(i+1) =
//! DP(r_i) v_i` with `v_0` a fixed vector of the monodromy). For `n = 1` the system, and every
//! iterate, is single shooting's. The dense matrix holds `(n m)^2` numbers and its
//! factorisation takes `(n m)^3` operations, so `n` is at most [`MAX_SECTIONS`].

use nalgebra::{DMatrix, DVector};

use super::{map_eval, multipliers, Orbit, OrbitError, OrbitOptions, Section, Shooting};
use crate::driver::{NoObserver, Options};
use crate::error::SimError;
use crate::model::Robot;
use crate::solve::simulate;

/// The most sections (the period multiple) multiple shooting takes: at 256 and `m = 3` its
/// Newton matrix is 768 x 768 (4.7 MB), factored in about 0.3 G operations.
pub const MAX_SECTIONS: usize = 256;

/// `count` full section states (at least one): `y` and its images under the one-period flow,
/// `y, phi_T(y), phi_T(phi_T(y)), ..` (a multiple-shooting guess from one state; from the end
/// of a run from rest, the section states of that run continued).
pub fn sections<R: Robot>(
    robot: &R,
    y: &[f64],
    count: usize,
    opts: &Options,
) -> Result<Vec<Vec<f64>>, SimError> {
    let period = robot.excitation().period();
    let mut states = vec![y.to_vec()];
    while states.len() < count {
        let next = simulate(robot, 0.0, &states[states.len() - 1], period, opts, &mut NoObserver)?.y;
        states.push(next);
    }
    Ok(states)
}

/// Finds the period-`n` orbit (`n = oopts.multiple`) through the full section states
/// `guess` (one per period, `n` of them) by multiple shooting, with its multipliers; its
/// [`Orbit::state`] is the section of `guess[0]`'s period.
pub fn multiple_shooting<R: Robot>(
    robot: &R,
    guess: &[Vec<f64>],
    opts: &Options,
    oopts: &OrbitOptions,
) -> Result<Orbit, OrbitError> {
    let n = oopts.multiple;
    if n == 0 {
        return Err(OrbitError::Multiple { multiple: 0 });
    }
    if n > MAX_SECTIONS {
        return Err(OrbitError::TooManySections { multiple: n });
    }
    if guess.len() != n {
        return Err(OrbitError::Sections { given: guess.len(), multiple: n });
    }
    let sec = Section::of(robot);
    let mut r: Vec<DVector<f64>> = guess.iter().map(|y| DVector::from_vec(sec.relative(y))).collect();
    let m = r[0].len();
    let mut residual = f64::INFINITY;
    for iteration in 0..=oopts.max_iterations {
        let evals =
            r.iter().map(|ri| map_eval(robot, ri.as_slice(), 1, opts)).collect::<Result<Vec<_>, _>>()?;
        let g = DVector::from_iterator(
            n * m,
            (0..n).flat_map(|i| evals[i].image.iter().zip(r[(i + 1) % n].iter()).map(|(a, b)| a - b)),
        );
        residual = g.amax();
        let scale = r.iter().map(|ri| ri.amax()).fold(0.0, f64::max);
        if residual <= oopts.tol * (1.0 + scale) {
            return Ok(joined(robot, &r[0], evals, iteration, residual));
        }
        if iteration == oopts.max_iterations {
            break;
        }
        let mut jac = DMatrix::zeros(n * m, n * m);
        for (i, ev) in evals.iter().enumerate() {
            jac.view_mut((i * m, i * m), (m, m)).copy_from(&ev.jacobian);
            let next = (i + 1) % n;
            for k in 0..m {
                jac[(i * m + k, next * m + k)] -= 1.0;
            }
        }
        let step = jac.lu().solve(&g).ok_or(OrbitError::Singular)?;
        for (i, ri) in r.iter_mut().enumerate() {
            *ri -= step.rows(i * m, m);
        }
    }
    Err(OrbitError::NoConvergence { iterations: oopts.max_iterations, residual })
}

/// The orbit of the converged sections from their one-period evaluations: the monodromy's
/// multipliers, the periods' events one after the other, their advances summed.
fn joined<R: Robot>(
    robot: &R,
    r0: &DVector<f64>,
    evals: Vec<super::MapEval>,
    iterations: usize,
    residual: f64,
) -> Orbit {
    let period = robot.excitation().period();
    let n = evals.len();
    let m = r0.len();
    let monodromy = evals.iter().fold(DMatrix::identity(m, m), |acc, ev| &ev.jacobian * acc);
    let (multipliers, stability) = multipliers(&monodromy);
    let advance: f64 = evals.iter().map(|ev| ev.advance).sum();
    let events = evals
        .iter()
        .enumerate()
        .flat_map(|(i, ev)| ev.events.iter().map(move |&(t, kind)| (t + i as f64 * period, kind)))
        .collect();
    let tangential_events = evals.iter().map(|ev| ev.tangential_events).sum();
    let state = evals.into_iter().next().expect("at least one section").start;
    Orbit {
        multiple: n,
        state,
        relative: r0.as_slice().to_vec(),
        mean_speed_m_s: advance / (n as f64 * period),
        multipliers,
        stability,
        events,
        tangential_events,
        iterations,
        residual,
        shooting: Shooting::Multiple,
    }
}
