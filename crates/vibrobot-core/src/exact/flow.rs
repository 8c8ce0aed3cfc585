//! The flow of one mode over one substep: the Taylor matrices of `exp(A s h)`, the guards'
//! Taylor rows, and the state at any instant of the substep.

use super::poly::{Poly, LEN};
use super::system::{balance, balanced_norm, Affine, DEGREE, THETA};

/// One mode's flow on substeps of length `h`: `z(t0 + s h) = sum_k s^k T_k z(t0)` for
/// `0 <= s <= 1`, with `T_k = (A h)^k / k!`.
pub struct ModeFlow {
    pub n: usize,
    pub m: usize,
    /// Substep, s: `THETA / |D^-1 A D|_inf`, at most the largest step allowed.
    pub h: f64,
    /// The first `n` rows of each `T_k`, `k = 0..=DEGREE` (`n x m` each, row-major).
    taylor: Vec<f64>,
    /// The first `n` rows of `sum_k T_k`: the flow over a whole substep.
    whole: Vec<f64>,
    /// `c_i^T T_k` for guard `i`, degree `k`: `ng x LEN x m`.
    guard_rows: Vec<f64>,
    /// Balancing scales `D` and `|c_i^T D|_1` per guard, for [`Self::remainder`] (which the
    /// tests evaluate; the run relies on its bound, stated in the module doc).
    #[cfg_attr(not(test), allow(dead_code))]
    scale: Vec<f64>,
    #[cfg_attr(not(test), allow(dead_code))]
    guard_norms: Vec<f64>,
}

impl ModeFlow {
    /// The flow of `affine` on substeps of at most `h_max`.
    pub fn new(affine: &Affine, h_max: f64) -> ModeFlow {
        let (n, m) = (affine.n, affine.n + 3);
        let ng = affine.c.len() / m;
        let scale = balance(&affine.a, m);
        let norm = balanced_norm(&affine.a, &scale, m);
        let h = if norm > 0.0 { (THETA / norm).min(h_max) } else { h_max };
        // Powers in the balanced coordinates, S_k = (D^-1 A D h)^k / k!; T_k = D S_k D^-1
        // (exact: the scales are powers of two).
        let ah: Vec<f64> = (0..m * m).map(|ij| affine.a[ij] * scale[ij % m] / scale[ij / m] * h).collect();
        let mut s = vec![0.0; m * m];
        for i in 0..m {
            s[i * m + i] = 1.0;
        }
        let mut taylor = vec![0.0; LEN * n * m];
        let mut whole = vec![0.0; n * m];
        let mut guard_rows = vec![0.0; ng * LEN * m];
        let mut next = vec![0.0; m * m];
        for k in 0..LEN {
            for i in 0..m {
                for j in 0..m {
                    let t = s[i * m + j] * scale[i] / scale[j];
                    if i < n {
                        taylor[(k * n + i) * m + j] = t;
                        whole[i * m + j] += t;
                    }
                }
            }
            for g in 0..ng {
                let c = &affine.c[g * m..(g + 1) * m];
                for j in 0..m {
                    let t: f64 = (0..m).map(|i| c[i] * s[i * m + j] * scale[i] / scale[j]).sum();
                    guard_rows[(g * LEN + k) * m + j] = t;
                }
            }
            if k < DEGREE {
                for i in 0..m {
                    for j in 0..m {
                        next[i * m + j] =
                            (0..m).map(|l| s[i * m + l] * ah[l * m + j]).sum::<f64>() / (k + 1) as f64;
                    }
                }
                std::mem::swap(&mut s, &mut next);
            }
        }
        let guard_norms =
            (0..ng).map(|g| (0..m).map(|j| (affine.c[g * m + j] * scale[j]).abs()).sum()).collect();
        ModeFlow { n, m, h, taylor, whole, guard_rows, scale, guard_norms }
    }

    /// Taylor coefficients in `s` of guard `i` on the substep from `z0`.
    pub fn guard_poly(&self, i: usize, z0: &[f64], out: &mut Poly) {
        let m = self.m;
        for (k, c) in out.iter_mut().enumerate() {
            let row = &self.guard_rows[(i * LEN + k) * m..(i * LEN + k + 1) * m];
            *c = row.iter().zip(z0).map(|(a, b)| a * b).sum();
        }
    }

    /// The state after the whole substep from `z0`.
    pub fn advance(&self, z0: &[f64], y: &mut [f64]) {
        let m = self.m;
        for (i, v) in y.iter_mut().enumerate().take(self.n) {
            *v = self.whole[i * m..(i + 1) * m].iter().zip(z0).map(|(a, b)| a * b).sum();
        }
    }

    /// The state at `t0 + s h` from `z0`, `0 <= s <= 1`.
    pub fn state_at(&self, z0: &[f64], s: f64, y: &mut [f64]) {
        let (n, m) = (self.n, self.m);
        y[..n].fill(0.0);
        for k in (0..LEN).rev() {
            for (i, v) in y.iter_mut().enumerate().take(n) {
                let row = &self.taylor[(k * n + i) * m..(k * n + i + 1) * m];
                *v = *v * s + row.iter().zip(z0).map(|(a, b)| a * b).sum::<f64>();
            }
        }
    }

    /// The state's Taylor coefficients on the substep from `z0`: `T_k z0` (first `n` rows),
    /// `LEN x n`, for [`Self::sum_series`] at many instants.
    pub fn series(&self, z0: &[f64]) -> Vec<f64> {
        let m = self.m;
        self.taylor.chunks_exact(m).map(|row| row.iter().zip(z0).map(|(a, b)| a * b).sum()).collect()
    }

    /// The state at `t0 + s h` from the coefficients of [`Self::series`].
    pub fn sum_series(&self, series: &[f64], s: f64, y: &mut [f64]) {
        let n = self.n;
        y[..n].fill(0.0);
        for coeffs in series.chunks_exact(n).rev() {
            for (v, c) in y.iter_mut().zip(coeffs) {
                *v = *v * s + c;
            }
        }
    }

    /// Component `i` at `t0 + s h` with its first and second time derivatives, from the
    /// coefficients of [`Self::series`] (Horner's scheme differentiated along).
    pub fn series_rates(&self, series: &[f64], s: f64, i: usize) -> [f64; 3] {
        let (mut y, mut dy, mut d2y) = (0.0, 0.0, 0.0);
        for coeffs in series.chunks_exact(self.n).rev() {
            d2y = d2y * s + 2.0 * dy;
            dy = dy * s + y;
            y = y * s + coeffs[i];
        }
        let h = self.h;
        [y, dy / h, d2y / (h * h)]
    }

    /// Bound on `|g_i - P_i|` on the substep from `z0`, where `P_i` is the Taylor polynomial
    /// of [`Self::guard_poly`]: `|c_i^T D|_1 tail(THETA) |D^-1 z0|_inf`.
    #[cfg(test)]
    pub fn remainder(&self, i: usize, z0: &[f64]) -> f64 {
        let size = z0.iter().zip(&self.scale).map(|(z, d)| (z / d).abs()).fold(0.0, f64::max);
        self.guard_norms[i] * super::system::tail(THETA) * size
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::exact::system::augmented;

    /// `x'' = -wn^2 x + F cos(w t)`: the flow over a substep and inside it against the closed
    /// form, and the guard `x` with its remainder bound.
    #[test]
    fn a_forced_oscillator_follows_its_closed_form() {
        let (wn, w, force) = (40.0f64, 9.0f64, 3.0);
        let m = 5;
        let mut a = vec![0.0; m * m];
        a[1] = 1.0; // x' = v
        a[m] = -wn * wn; // v' = -wn^2 x + F cos
        a[m + 2] = force;
        a[2 * m + 3] = -w;
        a[3 * m + 2] = w;
        let c = vec![1.0, 0.0, 0.0, 0.0, 0.0];
        let flow = ModeFlow::new(&Affine { n: 2, a, c }, 1.0);
        assert!(flow.h > 0.02 && flow.h < 0.06, "h = {}", flow.h);
        // From rest: x = F / (wn^2 - w^2) (cos(w t) - cos(wn t)).
        let x = |t: f64| force / (wn * wn - w * w) * ((w * t).cos() - (wn * t).cos());
        let v = |t: f64| force / (wn * wn - w * w) * (wn * (wn * t).sin() - w * (w * t).sin());
        let (mut t, mut y) = (0.0, vec![0.0, 0.0]);
        let mut p = [0.0; LEN];
        for _ in 0..100 {
            let z0 = augmented(&y, w, t);
            flow.guard_poly(0, &z0, &mut p);
            let mut inside = [0.0; 2];
            flow.state_at(&z0, 0.37, &mut inside);
            let series = flow.series(&z0);
            let mut summed = [0.0; 2];
            flow.sum_series(&series, 0.37, &mut summed);
            let tm = t + 0.37 * flow.h;
            assert!((inside[0] - x(tm)).abs() < 1e-15 && (summed[0] - inside[0]).abs() < 1e-17);
            assert!((crate::exact::poly::eval(&p, 0.37) - inside[0]).abs() < 1e-17);
            assert!(flow.remainder(0, &z0) < 1e-19, "{}", flow.remainder(0, &z0));
            flow.advance(&z0, &mut y);
            t += flow.h;
        }
        assert!((y[0] - x(t)).abs() < 1e-14 && (y[1] - v(t)).abs() < 1e-12, "{y:?} at {t}");
    }
}
