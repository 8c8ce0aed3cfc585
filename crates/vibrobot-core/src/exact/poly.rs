//! Polynomials of degree [`DEGREE`] on `[0, 1]`: evaluation, the shift to a subinterval, and
//! enclosures of a derivative's range.

use super::system::DEGREE;

/// Number of coefficients.
pub const LEN: usize = DEGREE + 1;

/// Coefficients `c_0 .. c_DEGREE` of `sum_k c_k s^k`.
pub type Poly = [f64; LEN];

/// `P(s)` (Horner).
pub fn eval(c: &Poly, s: f64) -> f64 {
    c.iter().rev().fold(0.0, |acc, &a| acc * s + a)
}

/// `P'(s)`.
pub fn eval_rate(c: &Poly, s: f64) -> f64 {
    (1..LEN).rev().fold(0.0, |acc, k| acc * s + k as f64 * c[k])
}

/// The coefficients of `Q(u) = P(l + w u)` (Taylor shift by repeated synthetic division,
/// then the scaling by `w^k`).
pub fn shift(c: &Poly, l: f64, w: f64) -> Poly {
    let mut b = *c;
    if l != 0.0 {
        for i in 0..DEGREE {
            for j in (i..DEGREE).rev() {
                b[j] += l * b[j + 1];
            }
        }
    }
    let mut p = 1.0;
    for v in b.iter_mut() {
        *v *= p;
        p *= w;
    }
    b
}

/// An enclosure `(lo, hi)` of the range of `Q^(j)` on `[0, 1]`, `j <= 2`: with
/// `Q^(j)(u) = sum_i d_i u^i`, `d_0 + d_1 u - S u^2 <= Q^(j)(u) <= d_0 + d_1 u + S u^2` for
/// `S = sum_{i >= 2} |d_i|` (as `u^i <= u^2` on `[0, 1]`); the quadratic bounds take their
/// extremes at the ends. Widened by `4 LEN eps sum |d_i|` for the rounding of the shift and
/// of these sums.
pub fn range(c: &Poly, j: usize) -> (f64, f64) {
    let d = |i: usize| {
        let k = i + j;
        let falling: f64 = ((k - j + 1)..=k).map(|x| x as f64).product();
        c[k] * falling
    };
    let (d0, d1) = (d(0), d(1));
    let s: f64 = (2..LEN - j).map(|i| d(i).abs()).sum();
    let slack = 4.0 * LEN as f64 * f64::EPSILON * (d0.abs() + d1.abs() + s);
    (d0.min(d0 + d1 - s) - slack, d0.max(d0 + d1 + s) + slack)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn shift_and_range_agree_with_evaluation() {
        let mut c = [0.0; LEN];
        for (k, v) in c.iter_mut().enumerate() {
            *v = ((k as f64 * 1.7).sin()) / (1..=k).map(|x| x as f64).product::<f64>();
        }
        let (l, w) = (0.3, 0.45);
        let q = shift(&c, l, w);
        for u in [0.0, 0.2, 0.77, 1.0] {
            assert!((eval(&q, u) - eval(&c, l + w * u)).abs() < 1e-15);
            assert!((eval_rate(&q, u) - w * eval_rate(&c, l + w * u)).abs() < 1e-15);
        }
        for j in 0..3 {
            let (lo, hi) = range(&q, j);
            for k in 0..=100 {
                let u = k as f64 / 100.0;
                let v = match j {
                    0 => eval(&q, u),
                    1 => eval_rate(&q, u),
                    _ => {
                        let h = 1e-4;
                        (eval_rate(&q, (u + h).min(1.0)) - eval_rate(&q, (u - h).max(0.0)))
                            / ((u + h).min(1.0) - (u - h).max(0.0))
                    }
                };
                assert!(v >= lo - 1e-9 && v <= hi + 1e-9, "j = {j}, u = {u}: {v} not in [{lo}, {hi}]");
            }
        }
    }
}
