//! The flow of one mode over one substep: the Taylor matrices of `exp(A s h)`, the guards'
//! Taylor rows, and the state at any instant of the substep.

use super::poly::{Poly, LEN};
use super::system::{balance, balanced_norm, tail, Affine, DEGREE, THETA};

/// One mode's flow on substeps of length `h`: `z(t0 + s h) = sum_k s^k T_k z(t0)` for
/// `0 <= s <= 1`, with `T_k = (A h)^k / k!`.
pub struct ModeFlow {
    pub n: usize,
    pub m: usize,
    pub ng: usize,
    /// Substep, s: `THETA / |D^-1 A D|_inf`, at most the largest step allowed.
    pub h: f64,
    /// The first `n` rows of each `T_k`, `k = 0..=DEGREE` (`n x m` each, row-major).
    taylor: Vec<f64>,
    /// The first `n` rows of `sum_k T_k`: the flow over a whole substep.
    whole: Vec<f64>,
    /// `c_i^T T_k` for guard `i`, degree `k`: `ng x LEN x m`.
    guard_rows: Vec<f64>,
    /// Balancing scales `D`.
    scale: Vec<f64>,
    /// `|c_i^T D|_1` per guard.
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
        ModeFlow { n, m, ng, h, taylor, whole, guard_rows, scale, guard_norms }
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

    /// Bound on `|g_i - P_i|` on the substep from `z0`, where `P_i` is the Taylor polynomial
    /// of [`Self::guard_poly`]: `|c_i^T D|_1 tail(THETA) |D^-1 z0|_inf`.
    pub fn remainder(&self, i: usize, z0: &[f64]) -> f64 {
        let size = z0.iter().zip(&self.scale).map(|(z, d)| (z / d).abs()).fold(0.0, f64::max);
        self.guard_norms[i] * tail(THETA) * size
    }
}
