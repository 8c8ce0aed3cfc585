//! Levenberg–Marquardt for bounded least squares, `min Σ r_i(x)²` over `lo <= x <= hi`, with
//! the Jacobian's columns from the caller (sensitivities, all from one call) where it has
//! them, else central differences.
//!
//! Each step solves Marquardt's scaled system (K. Madsen, H. B. Nielsen, O. Tingleff,
//! "Methods for non-linear least squares problems", IMM DTU, 2004, §3.2):
//!
//! ```text
//! (JᵀJ + μ diag(JᵀJ)) δ = −Jᵀr,    x' = clamp(x + δ, lo, hi)
//! ```
//!
//! accepting `x'` (and dividing μ by 3) if it lowers the cost, else multiplying μ by 4. The
//! Jacobian column `j` is the caller's `dr/dx_j` where it gives one, else `(r(x + h_j e_j) −
//! r(x − h_j e_j)) / (2 h_j)`, `h_j = 1e-6 (hi_j −
//! lo_j)`, its evaluations in parallel; a column that would leave the box is one-sided.
//! Own code rather than argmin's: the fit needs the Jacobian at the optimum for the
//! covariance, box bounds and a parallel Jacobian, in fewer lines than the adapters.

use nalgebra::{DMatrix, DVector};
use rayon::prelude::*;

/// Most iterations of one run.
pub const MAX_ITERATIONS: usize = 100;
/// Relative finite-difference step, of the bound's width.
pub const FD_STEP: f64 = 1e-6;

/// The Jacobian's columns at `x` that the caller has, one entry per parameter (`None`: not
/// there, take differences).
pub type Columns<'a> = &'a (dyn Fn(&[f64]) -> Vec<Option<Vec<f64>>> + Sync);

/// A converged (or stopped) run.
#[derive(Debug, Clone, PartialEq)]
pub struct Solution {
    /// The parameters reached, within the bounds.
    pub x: Vec<f64>,
    /// `Σ r_i²` at `x`.
    pub cost: f64,
    /// The residuals `r_i` at `x`.
    pub residuals: Vec<f64>,
    /// The Jacobian at `x` (rows: residuals).
    pub jacobian: DMatrix<f64>,
    /// Which columns of `jacobian` came from the caller's [`Columns`].
    pub given_columns: Vec<bool>,
    /// Iterations taken (at most [`MAX_ITERATIONS`]).
    pub iterations: usize,
}

fn cost(r: &[f64]) -> f64 {
    r.iter().map(|v| v * v).sum()
}

/// The Jacobian of `f` at `x`, the columns `given` has from it, the others by central
/// differences (in parallel), and which came from `given` (`None` if a run fails).
fn jacobian(
    f: &(dyn Fn(&[f64]) -> Option<Vec<f64>> + Sync),
    given: Option<Columns>,
    x: &[f64],
    lo: &[f64],
    hi: &[f64],
) -> Option<(DMatrix<f64>, Vec<bool>)> {
    let given = given.map_or_else(|| vec![None; x.len()], |g| g(x));
    assert_eq!(given.len(), x.len(), "one given column or None per parameter");
    let columns: Vec<Option<(Vec<f64>, bool)>> = given
        .into_par_iter()
        .enumerate()
        .map(|(j, given)| {
            if let Some(c) = given {
                return Some((c, true));
            }
            let h = FD_STEP * (hi[j] - lo[j]);
            let at = |v: f64| {
                let mut y = x.to_vec();
                y[j] = v;
                f(&y)
            };
            let (a, b) = ((x[j] - h).max(lo[j]), (x[j] + h).min(hi[j]));
            let (ra, rb) = (at(a)?, at(b)?);
            Some((ra.iter().zip(&rb).map(|(p, q)| (q - p) / (b - a)).collect(), false))
        })
        .collect();
    let (columns, given): (Vec<Vec<f64>>, Vec<bool>) = columns.into_iter().collect::<Option<_>>()?;
    let m = columns.first().map_or(0, Vec::len);
    Some((DMatrix::from_fn(m, x.len(), |i, j| columns[j][i]), given))
}

/// Minimises `Σ f(x)_i²` from `x0` in the box, with the Jacobian's columns from `given`
/// where it has them; `None` if `f` fails at `x0`.
pub fn minimise(
    f: &(dyn Fn(&[f64]) -> Option<Vec<f64>> + Sync),
    given: Option<Columns>,
    x0: &[f64],
    lo: &[f64],
    hi: &[f64],
) -> Option<Solution> {
    let n = x0.len();
    let mut x = x0.to_vec();
    let mut r = f(&x)?;
    let mut c = cost(&r);
    let (mut j, mut given_columns) = jacobian(f, given, &x, lo, hi)?;
    let mut mu = 1e-3;
    let mut iterations = 0;
    while iterations < MAX_ITERATIONS {
        iterations += 1;
        let a = j.transpose() * &j;
        let g = j.transpose() * DVector::from_column_slice(&r);
        let mut damped = a.clone();
        for k in 0..n {
            damped[(k, k)] += mu * a[(k, k)].max(1e-300);
        }
        let Some(delta) = damped.cholesky().map(|ch| ch.solve(&(-&g))) else {
            mu *= 4.0;
            continue;
        };
        let trial: Vec<f64> = (0..n).map(|k| (x[k] + delta[k]).clamp(lo[k], hi[k])).collect();
        let step = (0..n).map(|k| ((trial[k] - x[k]) / (hi[k] - lo[k])).abs()).fold(0.0, f64::max);
        match f(&trial) {
            Some(rt) if cost(&rt) < c => {
                let (ct, old) = (cost(&rt), c);
                x = trial;
                r = rt;
                c = ct;
                (j, given_columns) = jacobian(f, given, &x, lo, hi)?;
                mu /= 3.0;
                if old - ct <= 1e-15 * old || step < 1e-12 {
                    break;
                }
            }
            _ => {
                mu *= 4.0;
                if step < 1e-12 || mu > 1e12 {
                    break;
                }
            }
        }
    }
    Some(Solution { x, cost: c, residuals: r, jacobian: j, given_columns, iterations })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn fits_an_exponential_exactly_and_stays_in_its_box() {
        let t: Vec<f64> = (0..40).map(|i| i as f64 * 0.1).collect();
        let model = |x: &[f64]| t.iter().map(|t| x[0] * (-x[1] * t).exp()).collect::<Vec<f64>>();
        let data = model(&[2.5, 1.3]);
        let f = |x: &[f64]| Some(model(x).iter().zip(&data).map(|(m, d)| m - d).collect());
        let s = minimise(&f, None, &[1.0, 0.2], &[0.0, 0.0], &[10.0, 10.0]).unwrap();
        assert!((s.x[0] - 2.5).abs() < 1e-9 && (s.x[1] - 1.3).abs() < 1e-9, "{:?}", s.x);
        let capped = minimise(&f, None, &[1.0, 0.2], &[0.0, 0.0], &[10.0, 1.0]).unwrap();
        assert_eq!(capped.x[1], 1.0, "the bound holds: {:?}", capped.x);
    }
}
