//! Monotone cubic (Fritsch–Carlson) interpolation, to draw a curve sampled sparsely (once per
//! integrator step) without kinks: it passes through every sample and adds no extremum between
//! two of them.

/// Points per interval of the drawn curve.
const PER_INTERVAL: usize = 8;

/// Slopes at the samples: zero at a local extremum, else limited so that the cubic stays
/// monotone between samples.
fn slopes(t: &[f64], y: &[f64]) -> Vec<f64> {
    let n = t.len();
    let secant: Vec<f64> = (0..n - 1).map(|i| (y[i + 1] - y[i]) / (t[i + 1] - t[i])).collect();
    let mut m = vec![0.0; n];
    m[0] = secant[0];
    m[n - 1] = secant[n - 2];
    for i in 1..n - 1 {
        let (a, b) = (secant[i - 1], secant[i]);
        if a * b > 0.0 {
            // The weighted harmonic mean of the two secants (Fritsch and Butland).
            let (h0, h1) = (t[i] - t[i - 1], t[i + 1] - t[i]);
            let (w0, w1) = (2.0 * h1 + h0, h1 + 2.0 * h0);
            m[i] = (w0 + w1) / (w0 / a + w1 / b);
        }
    }
    m
}

/// `y(t)` resampled at [`PER_INTERVAL`] points per interval; returned as given where there are
/// fewer than three samples, the times do not increase, or a value is not finite.
pub(crate) fn smooth(t: &[f64], y: &[f64]) -> (Vec<f64>, Vec<f64>) {
    let usable = t.len() >= 3
        && t.len() == y.len()
        && t.windows(2).all(|w| w[1] > w[0])
        && y.iter().chain(t).all(|v| v.is_finite());
    if !usable {
        return (t.to_vec(), y.to_vec());
    }
    let m = slopes(t, y);
    let (mut ts, mut ys) = (Vec::new(), Vec::new());
    for i in 0..t.len() - 1 {
        let h = t[i + 1] - t[i];
        for k in 0..PER_INTERVAL {
            let s = k as f64 / PER_INTERVAL as f64;
            let (s2, s3) = (s * s, s * s * s);
            let value = (2.0 * s3 - 3.0 * s2 + 1.0) * y[i]
                + (s3 - 2.0 * s2 + s) * h * m[i]
                + (-2.0 * s3 + 3.0 * s2) * y[i + 1]
                + (s3 - s2) * h * m[i + 1];
            ts.push(t[i] + s * h);
            ys.push(value);
        }
    }
    ts.push(t[t.len() - 1]);
    ys.push(y[y.len() - 1]);
    (ts, ys)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn passes_through_the_samples_without_overshoot() {
        let t = [0.0, 1.0, 2.0, 3.0, 4.0];
        let y = [0.0, 1.0, 1.0, 3.0, -1.0];
        let (ts, ys) = smooth(&t, &y);
        assert_eq!(ts.len(), 4 * PER_INTERVAL + 1);
        for (i, &ti) in t.iter().enumerate() {
            let k = ts.iter().position(|&x| x == ti).unwrap();
            assert!((ys[k] - y[i]).abs() < 1e-15);
        }
        // Between the equal samples at 1 and 2 it stays at 1; it never leaves the samples' range.
        assert!(ts
            .iter()
            .zip(&ys)
            .filter(|(t, _)| (1.0..=2.0).contains(*t))
            .all(|(_, y)| (*y - 1.0).abs() < 1e-12));
        assert!(ys.iter().all(|y| (-1.0..=3.0).contains(y)));
    }

    #[test]
    fn unusable_input_is_returned_as_given() {
        assert_eq!(smooth(&[0.0, 1.0], &[1.0, 2.0]), (vec![0.0, 1.0], vec![1.0, 2.0]));
        assert_eq!(smooth(&[0.0, 0.0, 1.0], &[1.0, 2.0, 3.0]).0.len(), 3);
    }
}
