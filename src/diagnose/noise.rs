//! The measurements' own noise: its size, read off the measured curves, and
//! what it does to the features, by a parametric bootstrap (the model's mean
//! curve plus noise of that size, many times over, through the same feature
//! windows). Specimen scatter is the other part of the variance; see
//! `statistic`.

use super::features::{Layout, Sampled};
use super::linalg::{Matrix, mean_of};
use crate::math::Real;
use rand::SeedableRng;
use rand_distr::{Distribution, Normal};
use serde::Serialize;

/// Bootstrap draws for the noise covariance.
const BOOTSTRAP_DRAWS: usize = 200;

/// The standard deviation of the measurement noise of each block's main
/// channel and vertical displacement, in their units.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct MeasurementNoise {
    pub main: Vec<Real>,
    pub vertical: Vec<Option<Real>>,
}

impl MeasurementNoise {
    /// Read off the lab's repeats against the model's mean curve: the
    /// difference of the two is smooth but for the noise, and the residual
    /// of each of its samples from the line through its neighbours (Gasser,
    /// Sroka & Jennen-Steinmetz 1986, normalised to the noise's variance)
    /// measures the noise whatever the curve's shape; its median absolute
    /// value (x 1.4826) keeps a kink at the peak from counting as noise.
    pub fn estimate(layout: &Layout, model_mean: &Sampled) -> MeasurementNoise {
        let mut main = Vec::new();
        let mut vertical = Vec::new();
        for (b, (_, _, x)) in layout.blocks().enumerate() {
            let residuals = |get: &dyn Fn(&Sampled) -> Option<&Vec<Real>>| -> Option<Real> {
                let model = get(model_mean)?;
                let mut all = Vec::new();
                for lab in layout.lab() {
                    let y = get(lab)?;
                    let d: Vec<Real> = y.iter().zip(model).map(|(a, b)| a - b).collect();
                    all.extend(pseudo_residuals(x, &d));
                }
                Some(robust_sd(&mut all))
            };
            main.push(residuals(&|s| Some(&s.blocks[b].y)).unwrap_or(0.0));
            vertical.push(residuals(&|s| s.blocks[b].v.as_ref()));
        }
        MeasurementNoise { main, vertical }
    }

    /// `sampled` with independent Gaussian noise of this size added.
    pub fn perturb(&self, sampled: &Sampled, rng: &mut impl rand::Rng) -> Sampled {
        let mut out = sampled.clone();
        for (k, block) in out.blocks.iter_mut().enumerate() {
            add(&mut block.y, self.main[k], rng);
            if let (Some(v), Some(sd)) = (block.v.as_mut(), self.vertical[k]) {
                add(v, sd, rng);
            }
        }
        out
    }

    /// The covariance the noise gives the features of one measured curve:
    /// `model_mean` perturbed [`BOOTSTRAP_DRAWS`] times (fixed seed, so a
    /// diagnosis is reproducible).
    pub fn feature_covariance(&self, layout: &Layout, model_mean: &Sampled) -> Matrix {
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(0x0b00_7573);
        let draws: Vec<Vec<Real>> =
            (0..BOOTSTRAP_DRAWS).filter_map(|_| layout.features(&self.perturb(model_mean, &mut rng))).collect();
        let dim = layout.names().len();
        if draws.len() < 3 {
            return Matrix::zeros(dim);
        }
        let refs: Vec<&[Real]> = draws.iter().map(|d| d.as_slice()).collect();
        let mean = mean_of(&refs);
        let mut cov = Matrix::zeros(dim);
        for d in &draws {
            for i in 0..dim {
                for j in 0..dim {
                    cov[(i, j)] += (d[i] - mean[i]) * (d[j] - mean[j]) / (draws.len() - 1) as Real;
                }
            }
        }
        cov
    }
}

fn add(values: &mut [Real], sd: Real, rng: &mut impl rand::Rng) {
    if let Ok(normal) = Normal::new(0.0, sd)
        && sd > 0.0
    {
        for v in values {
            *v += normal.sample(rng);
        }
    }
}

/// Each interior sample's departure from the line through its two
/// neighbours, scaled so that white noise of variance s^2 gives residuals of
/// variance s^2.
fn pseudo_residuals(x: &[Real], y: &[Real]) -> Vec<Real> {
    (1..x.len().saturating_sub(1))
        .filter_map(|k| {
            let span = x[k + 1] - x[k - 1];
            if span <= 0.0 {
                return None;
            }
            let a = (x[k + 1] - x[k]) / span;
            let b = (x[k] - x[k - 1]) / span;
            Some((a * y[k - 1] + b * y[k + 1] - y[k]) / (a * a + b * b + 1.0).sqrt())
        })
        .collect()
}

/// 1.4826 x the median absolute value: the standard deviation of Gaussian
/// values, unmoved by a few large ones.
fn robust_sd(values: &mut [Real]) -> Real {
    if values.is_empty() {
        return 0.0;
    }
    let mut abs: Vec<Real> = values.iter().map(|v| v.abs()).collect();
    abs.sort_by(Real::total_cmp);
    let m = abs.len() / 2;
    let median = if abs.len().is_multiple_of(2) { 0.5 * (abs[m - 1] + abs[m]) } else { abs[m] };
    1.4826 * median
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn pseudo_residuals_measure_white_noise_on_a_curved_line() {
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(3);
        let normal = Normal::new(0.0, 0.5).unwrap();
        let x: Vec<Real> = (0..2000).map(|k| k as Real * 0.01).collect();
        let y: Vec<Real> = x.iter().map(|v| 10.0 * v.sin() + normal.sample(&mut rng)).collect();
        let mut r = pseudo_residuals(&x, &y);
        let sd = robust_sd(&mut r);
        // 2000 samples: the median's relative error is about 1.25 / sqrt(2000) = 3 %.
        assert!((sd - 0.5).abs() < 0.05, "estimated {sd}, true 0.5");
    }
}
