//! One mode's augmented linear system, read off the model, and its Taylor flow over one
//! substep.
//!
//! The model declares (through [`HybridSystem::linear_in_modes`]) that within a mode its
//! right-hand side and guards are affine in the state and in `cos(w t)`, `sin(w t)`. Such a
//! map is fixed by its values at a few points, so the matrices are read off the model's own
//! `rhs` and `guard_values` (unit states at `t = 0`, the zero state at `w t = 0, pi/2, pi`)
//! rather than written a second time, and checked at one more, generic point: a model that is
//! not affine after all is refused there.

use nalgebra::{Matrix3, Vector3};

use crate::hybrid::HybridSystem;

/// Degree of the Taylor polynomials of the flow and of the guards on a substep.
pub const DEGREE: usize = 24;

/// Bound on `theta = |D^-1 A D|_inf h`, the balanced norm of the augmented matrix times the
/// substep: with it the Taylor remainder of degree [`DEGREE`] is below [`tail`]`(THETA)`
/// (2.4e-18) relative to the balanced size of the state.
pub const THETA: f64 = 2.0;

/// `sum_{k > DEGREE} theta^k / k!`, bounded by its first term over `1 - theta / (DEGREE + 2)`.
pub fn tail(theta: f64) -> f64 {
    let mut term = 1.0;
    for k in 1..=DEGREE + 1 {
        term *= theta / k as f64;
    }
    term / (1.0 - theta / (DEGREE + 2) as f64)
}

/// The affine data of one mode: `z' = A z` for the augmented state
/// `z = [y, cos(w t), sin(w t), 1]`, and the guards `g = C z`.
pub struct Affine {
    /// State dimension `n`; `z` has `n + 3` components.
    pub n: usize,
    /// `A`, `(n + 3) x (n + 3)`, row-major.
    pub a: Vec<f64>,
    /// `C`, one row of `n + 3` per guard.
    pub c: Vec<f64>,
}

/// Relative size of the disagreement between the read-off affine map and the model at a
/// generic point beyond which the mode is refused as not affine (round-off is ~1e-16).
const AFFINE_CHECK: f64 = 1e-9;

impl Affine {
    /// Reads the affine data of `mode` off `sys`, with harmonic terms at `w` rad/s (`w = 0`:
    /// none). `Err`: the model is not affine in this mode (the check at a generic point).
    pub fn of<S: HybridSystem + ?Sized>(sys: &S, mode: &S::Mode, w: f64) -> Result<Affine, String> {
        let n = sys.dim();
        let ng = sys.guards(mode).len();
        let m = n + 3;
        let eval = |t: f64, y: &[f64], out: &mut Vec<f64>| {
            out.resize(n + ng, 0.0);
            sys.rhs(mode, t, y, &mut out[..n]);
            sys.guard_values(mode, t, y, &mut out[n..]);
        };
        let zero = vec![0.0; n];
        // Constant and harmonic parts: f(t, 0) = b + p cos(w t) + q sin(w t).
        let times =
            if w > 0.0 { [0.0, 0.5 * std::f64::consts::PI / w, std::f64::consts::PI / w] } else { [0.0; 3] };
        let mut probes = [Vec::new(), Vec::new(), Vec::new()];
        for (t, out) in times.iter().zip(probes.iter_mut()) {
            eval(*t, &zero, out);
        }
        let rows = n + ng;
        let (mut b, mut p, mut q) = (vec![0.0; rows], vec![0.0; rows], vec![0.0; rows]);
        if w > 0.0 {
            let basis = Matrix3::from_fn(|r, col| {
                let th = w * times[r];
                [1.0, th.cos(), th.sin()][col]
            });
            let inv = basis.try_inverse().ok_or("singular probe times")?;
            for i in 0..rows {
                let x = inv * Vector3::new(probes[0][i], probes[1][i], probes[2][i]);
                (b[i], p[i], q[i]) = (x[0], x[1], x[2]);
            }
        } else {
            b.copy_from_slice(&probes[0]);
        }
        // Linear part: columns from unit states at t = 0.
        let mut lin = vec![0.0; rows * n];
        let mut unit = zero.clone();
        let mut out = Vec::new();
        for j in 0..n {
            unit[j] = 1.0;
            eval(0.0, &unit, &mut out);
            unit[j] = 0.0;
            for i in 0..rows {
                lin[i * n + j] = out[i] - probes[0][i];
            }
        }
        let row = |i: usize, dst: &mut [f64]| {
            dst[..n].copy_from_slice(&lin[i * n..(i + 1) * n]);
            (dst[n], dst[n + 1], dst[n + 2]) = (p[i], q[i], b[i]);
        };
        let mut a = vec![0.0; m * m];
        for i in 0..n {
            row(i, &mut a[i * m..(i + 1) * m]);
        }
        // The forcing oscillator: cos' = -w sin, sin' = w cos; the constant stays.
        a[n * m + n + 1] = -w;
        a[(n + 1) * m + n] = w;
        let mut c = vec![0.0; ng * m];
        for i in 0..ng {
            row(n + i, &mut c[i * m..(i + 1) * m]);
        }
        let affine = Affine { n, a, c };
        affine.check(eval, w, rows, &mut out)?;
        Ok(affine)
    }

    /// Compares the model with the affine map at a generic point.
    fn check(
        &self,
        eval: impl Fn(f64, &[f64], &mut Vec<f64>),
        w: f64,
        rows: usize,
        out: &mut Vec<f64>,
    ) -> Result<(), String> {
        let (n, m) = (self.n, self.n + 3);
        let t = if w > 0.0 { 0.3719 / w } else { 0.3719 };
        let y: Vec<f64> =
            (0..n).map(|j| 0.01 * (1.0 + 0.37 * j as f64) * if j % 2 == 0 { 1.0 } else { -1.3 }).collect();
        let z = augmented(&y, w, t);
        eval(t, &y, out);
        for (i, &value) in out.iter().enumerate().take(rows) {
            let r = if i < n { &self.a[i * m..(i + 1) * m] } else { &self.c[(i - n) * m..(i - n + 1) * m] };
            let terms: Vec<f64> = r.iter().zip(&z).map(|(a, b)| a * b).collect();
            let model: f64 = terms.iter().sum();
            let size: f64 = terms.iter().map(|v| v.abs()).sum::<f64>() + value.abs();
            if (model - value).abs() > AFFINE_CHECK * size.max(f64::MIN_POSITIVE) {
                let what = if i < n { format!("rate {i}") } else { format!("guard {}", i - n) };
                return Err(format!("its {what} is not affine in the state within a mode"));
            }
        }
        Ok(())
    }
}

/// The augmented state `[y, cos(w t), sin(w t), 1]` at `t`.
pub fn augmented(y: &[f64], w: f64, t: f64) -> Vec<f64> {
    let mut z = y.to_vec();
    let (s, c) = (w * t).sin_cos();
    z.extend([c, s, 1.0]);
    z
}

/// Diagonal similarity `D` (powers of two) that balances `a` (`m x m`, row-major), so that
/// `|D^-1 a D|` is close to the spectral radius (Parlett and Reinsch's algorithm). Components
/// with a zero row (the constant 1) are then scaled so that their columns add at most the
/// balanced norm to the rows they enter.
pub fn balance(a: &[f64], m: usize) -> Vec<f64> {
    let mut b = a.to_vec();
    let mut d = vec![1.0; m];
    let off = |b: &[f64], i: usize| -> (f64, f64) {
        let (mut c, mut r) = (0.0, 0.0);
        for j in (0..m).filter(|&j| j != i) {
            c += b[j * m + i].abs();
            r += b[i * m + j].abs();
        }
        (c, r)
    };
    for _ in 0..100 {
        let mut done = true;
        for i in 0..m {
            let (mut c, r) = off(&b, i);
            if c == 0.0 || r == 0.0 {
                continue;
            }
            let s = c + r;
            let mut f = 1.0;
            while c < r / 2.0 {
                f *= 2.0;
                c *= 4.0;
            }
            while c >= r * 2.0 {
                f /= 2.0;
                c /= 4.0;
            }
            if (c + r) / f < 0.95 * s {
                done = false;
                d[i] *= f;
                for j in 0..m {
                    b[i * m + j] /= f;
                    b[j * m + i] *= f;
                }
            }
        }
        if done {
            break;
        }
    }
    let zero_rows: Vec<usize> = (0..m).filter(|&i| off(&b, i).1 == 0.0 && off(&b, i).0 > 0.0).collect();
    let norm = (0..m)
        .map(|i| (0..m).filter(|j| !zero_rows.contains(j)).map(|j| b[i * m + j].abs()).sum::<f64>())
        .fold(0.0, f64::max);
    if norm > 0.0 {
        for &j in &zero_rows {
            let col = (0..m).map(|i| b[i * m + j].abs()).fold(0.0, f64::max);
            let target = norm / (zero_rows.len() as f64 * col);
            let f = 2f64.powi(target.log2().floor() as i32);
            d[j] *= f;
            for i in 0..m {
                b[i * m + j] *= f;
            }
        }
    }
    d
}

/// `|D^-1 a D|_inf`.
pub fn balanced_norm(a: &[f64], d: &[f64], m: usize) -> f64 {
    (0..m).map(|i| (0..m).map(|j| (a[i * m + j] * d[j] / d[i]).abs()).sum::<f64>()).fold(0.0, f64::max)
}
