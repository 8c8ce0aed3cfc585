//! CMA-ES, the covariance matrix adaptation evolution strategy, as an ask-and-tell state.
//!
//! The (μ/μ_w, λ) strategy with cumulative step-size adaptation, rank-one and rank-μ updates
//! of the covariance, and the default parameters of N. Hansen, "The CMA Evolution Strategy: A
//! Tutorial", arXiv:1604.00772 (2016), Table 1 and Fig. 6 (positive weights only):
//!
//! ```text
//! x_k    = m + σ y_k,   y_k = B D z_k,   z_k ~ N(0, I)                       k = 1 .. λ
//! y_w    = Σ_i w_i y_(i:λ)                  (the μ best, w_i ∝ ln((λ+1)/2) − ln i)
//! m     <- m + σ y_w
//! p_σ   <- (1 − c_σ) p_σ + sqrt(c_σ (2 − c_σ) μ_eff) C^(-1/2) y_w
//! σ     <- σ exp(c_σ / d_σ (|p_σ| / E|N(0, I)| − 1))
//! p_c   <- (1 − c_c) p_c + h_σ sqrt(c_c (2 − c_c) μ_eff) y_w
//! C     <- (1 − c_1 − c_μ) C + c_1 (p_c p_cᵀ + (1 − h_σ) c_c (2 − c_c) C) + c_μ Σ_i w_i y_(i:λ) y_(i:λ)ᵀ
//! ```
//!
//! The caller ranks the population (only the order matters, so a ranking by constraint
//! violation first is as valid as one by objective). Sampling is inside a box: a sample
//! outside it is drawn again (at most [`MAX_RESAMPLES`] times, then clamped).

use nalgebra::{DMatrix, DVector, SymmetricEigen};
use rand::rngs::Xoshiro256PlusPlus;
use rand::RngExt;

/// Draws of a sample that falls outside the box before it is clamped into it.
pub const MAX_RESAMPLES: usize = 100;

/// A standard normal variate (Box–Muller).
pub fn standard_normal(rng: &mut Xoshiro256PlusPlus) -> f64 {
    let u1 = 1.0 - rng.random::<f64>(); // in (0, 1]
    let u2 = rng.random::<f64>();
    (-2.0 * u1.ln()).sqrt() * (std::f64::consts::TAU * u2).cos()
}

/// The state of one CMA-ES run.
#[derive(Debug, Clone)]
pub struct Cmaes {
    lambda: usize,
    weights: Vec<f64>,
    mueff: f64,
    cs: f64,
    ds: f64,
    cc: f64,
    c1: f64,
    cmu: f64,
    chi_n: f64,
    mean: DVector<f64>,
    sigma: f64,
    pc: DVector<f64>,
    ps: DVector<f64>,
    c: DMatrix<f64>,
    b: DMatrix<f64>,
    d: DVector<f64>,
    generation: usize,
}

impl Cmaes {
    /// The default population size for `n` dimensions, `4 + floor(3 ln n)`.
    pub fn default_lambda(n: usize) -> usize {
        4 + (3.0 * (n as f64).ln()).floor() as usize
    }

    /// A run from `mean` with step size `sigma`, population `lambda` (at least 2), and C = I.
    pub fn new(mean: &[f64], sigma: f64, lambda: usize) -> Cmaes {
        let n = mean.len();
        let nf = n as f64;
        let lambda = lambda.max(2);
        let mu = lambda / 2;
        let raw: Vec<f64> = (1..=mu).map(|i| ((lambda as f64 + 1.0) / 2.0).ln() - (i as f64).ln()).collect();
        let total: f64 = raw.iter().sum();
        let weights: Vec<f64> = raw.iter().map(|w| w / total).collect();
        let mueff = 1.0 / weights.iter().map(|w| w * w).sum::<f64>();
        let cs = (mueff + 2.0) / (nf + mueff + 5.0);
        let ds = 1.0 + 2.0 * (((mueff - 1.0) / (nf + 1.0)).sqrt() - 1.0).max(0.0) + cs;
        let cc = (4.0 + mueff / nf) / (nf + 4.0 + 2.0 * mueff / nf);
        let c1 = 2.0 / ((nf + 1.3).powi(2) + mueff);
        let cmu = (1.0 - c1).min(2.0 * (mueff - 2.0 + 1.0 / mueff) / ((nf + 2.0).powi(2) + mueff));
        let chi_n = nf.sqrt() * (1.0 - 1.0 / (4.0 * nf) + 1.0 / (21.0 * nf * nf));
        Cmaes {
            lambda,
            weights,
            mueff,
            cs,
            ds,
            cc,
            c1,
            cmu,
            chi_n,
            mean: DVector::from_column_slice(mean),
            sigma,
            pc: DVector::zeros(n),
            ps: DVector::zeros(n),
            c: DMatrix::identity(n, n),
            b: DMatrix::identity(n, n),
            d: DVector::from_element(n, 1.0),
            generation: 0,
        }
    }

    /// The population size `λ`: points per generation.
    pub fn lambda(&self) -> usize {
        self.lambda
    }

    /// The largest standard deviation of the search distribution along a coordinate,
    /// `σ max_i sqrt(C_ii)`.
    pub fn spread(&self) -> f64 {
        self.sigma * (0..self.c.nrows()).map(|i| self.c[(i, i)].sqrt()).fold(0.0, f64::max)
    }

    /// The condition number of C.
    pub fn condition(&self) -> f64 {
        let (lo, hi) = self.d.iter().fold((f64::INFINITY, 0.0f64), |(a, b), &v| (a.min(v), b.max(v)));
        (hi / lo).powi(2)
    }

    /// Samples a population of `lambda` points inside the box `[lo, hi]^n` (coordinate-wise).
    pub fn ask(&self, rng: &mut Xoshiro256PlusPlus, lo: f64, hi: f64) -> Vec<Vec<f64>> {
        let n = self.mean.len();
        let draw = |rng: &mut Xoshiro256PlusPlus| {
            let z = DVector::from_fn(n, |_, _| standard_normal(rng));
            let y = &self.b * z.component_mul(&self.d);
            &self.mean + self.sigma * y
        };
        (0..self.lambda)
            .map(|_| {
                let mut x = draw(rng);
                for _ in 0..MAX_RESAMPLES {
                    if x.iter().all(|v| (lo..=hi).contains(v)) {
                        break;
                    }
                    x = draw(rng);
                }
                x.iter().map(|v| v.clamp(lo, hi)).collect()
            })
            .collect()
    }

    /// Updates the distribution from `population` (as asked) and its ranking `order`
    /// (indices into `population`, best first).
    pub fn tell(&mut self, population: &[Vec<f64>], order: &[usize]) {
        let n = self.mean.len();
        let nf = n as f64;
        let ys: Vec<DVector<f64>> = order
            .iter()
            .take(self.weights.len())
            .map(|&k| (DVector::from_column_slice(&population[k]) - &self.mean) / self.sigma)
            .collect();
        let yw = ys.iter().zip(&self.weights).fold(DVector::zeros(n), |acc, (y, w)| acc + y * *w);
        self.mean += self.sigma * &yw;
        // C^(-1/2) y_w = B D^-1 Bᵀ y_w
        let inv_sqrt_c_yw = &self.b * (self.b.transpose() * &yw).component_div(&self.d);
        self.ps =
            (1.0 - self.cs) * &self.ps + (self.cs * (2.0 - self.cs) * self.mueff).sqrt() * inv_sqrt_c_yw;
        self.generation += 1;
        let ps_norm = self.ps.norm();
        let h_sigma = ps_norm / (1.0 - (1.0 - self.cs).powi(2 * self.generation as i32)).sqrt()
            < (1.4 + 2.0 / (nf + 1.0)) * self.chi_n;
        let h = if h_sigma { 1.0 } else { 0.0 };
        self.pc = (1.0 - self.cc) * &self.pc + h * (self.cc * (2.0 - self.cc) * self.mueff).sqrt() * &yw;
        let rank_mu = ys
            .iter()
            .zip(&self.weights)
            .fold(DMatrix::zeros(n, n), |acc, (y, w)| acc + *w * y * y.transpose());
        let rank_one = &self.pc * self.pc.transpose() + (1.0 - h) * self.cc * (2.0 - self.cc) * &self.c;
        self.c = (1.0 - self.c1 - self.cmu) * &self.c + self.c1 * rank_one + self.cmu * rank_mu;
        self.sigma *= ((self.cs / self.ds) * (ps_norm / self.chi_n - 1.0)).exp();
        // Symmetrise against rounding, then C = B D² Bᵀ.
        self.c = 0.5 * (&self.c + self.c.transpose());
        let eig = SymmetricEigen::new(self.c.clone());
        self.b = eig.eigenvectors;
        self.d = eig.eigenvalues.map(|v| v.max(1e-300).sqrt());
    }
}

#[cfg(test)]
mod tests {
    use rand::SeedableRng;

    use super::*;

    /// Minimises `f` from `start`, returning the best point and value after `generations`.
    fn minimise(f: impl Fn(&[f64]) -> f64, start: &[f64], generations: usize, seed: u64) -> (Vec<f64>, f64) {
        let mut rng = Xoshiro256PlusPlus::seed_from_u64(seed);
        let mut es = Cmaes::new(start, 0.3, Cmaes::default_lambda(start.len()));
        let mut best = (start.to_vec(), f(start));
        for _ in 0..generations {
            let pop = es.ask(&mut rng, -5.0, 5.0);
            let fs: Vec<f64> = pop.iter().map(|x| f(x)).collect();
            let mut order: Vec<usize> = (0..pop.len()).collect();
            order.sort_by(|&a, &b| fs[a].total_cmp(&fs[b]));
            if fs[order[0]] < best.1 {
                best = (pop[order[0]].clone(), fs[order[0]]);
            }
            es.tell(&pop, &order);
        }
        best
    }

    #[test]
    fn minimises_an_ill_conditioned_ellipsoid_and_rosenbrock() {
        let ellipsoid =
            |x: &[f64]| x.iter().enumerate().map(|(i, v)| 1e3f64.powi(i as i32) * v * v).sum::<f64>();
        let (x, fx) = minimise(ellipsoid, &[1.0, 1.0, 1.0], 300, 1);
        assert!(fx < 1e-12, "ellipsoid: f = {fx:e} at {x:?}");
        let rosen = |x: &[f64]| 100.0 * (x[1] - x[0] * x[0]).powi(2) + (1.0 - x[0]).powi(2);
        let (x, fx) = minimise(rosen, &[-1.0, 2.0], 400, 2);
        assert!((x[0] - 1.0).abs() < 1e-5 && (x[1] - 1.0).abs() < 1e-5, "rosenbrock: f = {fx:e} at {x:?}");
    }

    #[test]
    fn samples_stay_in_the_box_and_repeat_for_a_seed() {
        let es = Cmaes::new(&[0.95, 0.05], 0.5, 50);
        let a = es.ask(&mut Xoshiro256PlusPlus::seed_from_u64(7), 0.0, 1.0);
        let b = es.ask(&mut Xoshiro256PlusPlus::seed_from_u64(7), 0.0, 1.0);
        assert_eq!(a, b);
        assert!(a.iter().flatten().all(|v| (0.0..=1.0).contains(v)));
    }

    #[test]
    fn normal_variates_have_unit_variance() {
        let mut rng = Xoshiro256PlusPlus::seed_from_u64(3);
        let z: Vec<f64> = (0..100_000).map(|_| standard_normal(&mut rng)).collect();
        let mean = z.iter().sum::<f64>() / z.len() as f64;
        let var = z.iter().map(|v| (v - mean).powi(2)).sum::<f64>() / z.len() as f64;
        assert!(mean.abs() < 0.01 && (var - 1.0).abs() < 0.02, "mean {mean}, variance {var}");
    }
}
