//! The small dense linear algebra of the misfit: covariance matrices of a
//! few dozen features, their shrinkage estimate from a few dozen specimens,
//! and quadratic forms with their inverse.

use crate::math::Real;
use rand_distr::Distribution;

/// A square matrix, row-major.
#[derive(Debug, Clone, PartialEq)]
pub struct Matrix {
    n: usize,
    values: Vec<Real>,
}

impl Matrix {
    pub fn zeros(n: usize) -> Matrix {
        Matrix { n, values: vec![0.0; n * n] }
    }

    pub fn diagonal(values: &[Real]) -> Matrix {
        let mut m = Matrix::zeros(values.len());
        for (k, v) in values.iter().enumerate() {
            m[(k, k)] = *v;
        }
        m
    }

    pub fn size(&self) -> usize {
        self.n
    }

    pub fn diag(&self) -> Vec<Real> {
        (0..self.n).map(|k| self[(k, k)]).collect()
    }

    /// `a self + b other`.
    pub fn combine(&self, a: Real, other: &Matrix, b: Real) -> Matrix {
        Matrix { n: self.n, values: self.values.iter().zip(&other.values).map(|(x, y)| a * x + b * y).collect() }
    }

    pub fn scaled(&self, a: Real) -> Matrix {
        Matrix { n: self.n, values: self.values.iter().map(|x| a * x).collect() }
    }

    /// The covariance with its correlations kept and its variances raised
    /// to at least `variances`.
    pub fn with_variances_at_least(&self, variances: &[Real]) -> Matrix {
        let d = self.diag();
        let factor: Vec<Real> =
            d.iter().zip(variances).map(|(v, w)| if *w > *v && *v > 0.0 { (w / v).sqrt() } else { 1.0 }).collect();
        let mut out = self.clone();
        for i in 0..self.n {
            for j in 0..self.n {
                out[(i, j)] *= factor[i] * factor[j];
            }
            if d[i] <= 0.0 {
                out[(i, i)] = variances[i].max(0.0);
            }
        }
        out
    }

    /// The inverse of a symmetric positive definite matrix, by Cholesky;
    /// a ridge of 1e-9 of the mean diagonal (then more) is added until the
    /// factorisation succeeds, so a near-singular estimate stays usable.
    pub fn inverse_spd(&self) -> Matrix {
        self.inverse_spd_with_log_det().0
    }

    /// The inverse and the log-determinant of a symmetric positive definite
    /// matrix (with the ridge of [`Matrix::inverse_spd`]).
    pub fn inverse_spd_with_log_det(&self) -> (Matrix, Real) {
        let scale = (self.diag().iter().sum::<Real>() / self.n.max(1) as Real).max(Real::MIN_POSITIVE);
        let mut ridge = 0.0;
        loop {
            if let Some(l) = self.cholesky(ridge) {
                let log_det = 2.0 * (0..self.n).map(|i| l[(i, i)].ln()).sum::<Real>();
                return (invert_from_cholesky(&l), log_det);
            }
            ridge = if ridge == 0.0 { 1e-9 * scale } else { ridge * 10.0 };
        }
    }

    /// A draw from the zero-mean Gaussian with this covariance (its Cholesky
    /// factor times independent standard normals).
    pub fn sample(&self, rng: &mut impl rand::Rng) -> Vec<Real> {
        let scale = (self.diag().iter().sum::<Real>() / self.n.max(1) as Real).max(Real::MIN_POSITIVE);
        let mut ridge = 0.0;
        let l = loop {
            if let Some(l) = self.cholesky(ridge) {
                break l;
            }
            ridge = if ridge == 0.0 { 1e-9 * scale } else { ridge * 10.0 };
        };
        let z: Vec<Real> = (0..self.n).map(|_| rand_distr::StandardNormal.sample(rng)).collect();
        (0..self.n).map(|i| (0..=i).map(|k| l[(i, k)] * z[k]).sum()).collect()
    }

    /// The lower Cholesky factor of `self + ridge I`; None if not positive definite.
    fn cholesky(&self, ridge: Real) -> Option<Matrix> {
        let n = self.n;
        let mut l = Matrix::zeros(n);
        for i in 0..n {
            for j in 0..=i {
                let mut sum = self[(i, j)] + if i == j { ridge } else { 0.0 };
                for k in 0..j {
                    sum -= l[(i, k)] * l[(j, k)];
                }
                if i == j {
                    if sum <= 0.0 || !sum.is_finite() {
                        return None;
                    }
                    l[(i, i)] = sum.sqrt();
                } else {
                    l[(i, j)] = sum / l[(j, j)];
                }
            }
        }
        Some(l)
    }

    /// `self v`.
    pub fn apply(&self, v: &[Real]) -> Vec<Real> {
        (0..self.n).map(|i| (0..self.n).map(|j| self[(i, j)] * v[j]).sum()).collect()
    }

    /// `v' self v`.
    pub fn quadratic(&self, v: &[Real]) -> Real {
        v.iter().zip(self.apply(v)).map(|(a, b)| a * b).sum()
    }
}

impl std::ops::Index<(usize, usize)> for Matrix {
    type Output = Real;
    fn index(&self, (i, j): (usize, usize)) -> &Real {
        &self.values[i * self.n + j]
    }
}

impl std::ops::IndexMut<(usize, usize)> for Matrix {
    fn index_mut(&mut self, (i, j): (usize, usize)) -> &mut Real {
        &mut self.values[i * self.n + j]
    }
}

fn invert_from_cholesky(l: &Matrix) -> Matrix {
    let n = l.n;
    // L^-1 by forward substitution, then (L L')^-1 = L^-T L^-1.
    let mut inv_l = Matrix::zeros(n);
    for col in 0..n {
        for i in col..n {
            let mut sum = if i == col { 1.0 } else { 0.0 };
            for k in col..i {
                sum -= l[(i, k)] * inv_l[(k, col)];
            }
            inv_l[(i, col)] = sum / l[(i, i)];
        }
    }
    let mut out = Matrix::zeros(n);
    for i in 0..n {
        for j in 0..=i {
            let value: Real = (i..n).map(|k| inv_l[(k, i)] * inv_l[(k, j)]).sum();
            out[(i, j)] = value;
            out[(j, i)] = value;
        }
    }
    out
}

/// Mean of equally long vectors.
pub fn mean_of(samples: &[&[Real]]) -> Vec<Real> {
    let n = samples.len().max(1) as Real;
    let dim = samples.first().map_or(0, |s| s.len());
    (0..dim).map(|k| samples.iter().map(|s| s[k]).sum::<Real>() / n).collect()
}

/// What the specimen covariance is shrunk towards.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Target {
    /// No correlation (Schäfer & Strimmer 2005's target D).
    Diagonal,
    /// One common factor: the first principal component's loadings b, with
    /// correlations b_i b_j (Ledoit & Wolf 2003's single index): what
    /// specimens share most, a stronger or weaker packing that lifts every
    /// strength feature together.
    OneFactor,
}

/// A shrinkage estimate's target and weight.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct Shrinkage {
    pub target: Target,
    /// Weight of the target (0: the sample correlation, 1: the target).
    pub lambda: Real,
}

/// Weights tried for each target.
const LAMBDAS: [Real; 11] = [0.0, 0.1, 0.2, 0.3, 0.4, 0.5, 0.6, 0.7, 0.8, 0.9, 1.0];

impl Shrinkage {
    /// The target and weight that predict a left-out specimen best: the
    /// sum, over each specimen in turn, of its Gaussian log-likelihood under
    /// the estimate from the others. A lab specimen is one more such
    /// specimen, so this is the estimate its misfit needs; a few dozen
    /// specimens cannot estimate the full correlation of a few dozen
    /// features, and the data say how far to trust it.
    pub fn chosen_for(samples: &[&[Real]]) -> Shrinkage {
        let mut best = (Real::NEG_INFINITY, Shrinkage { target: Target::Diagonal, lambda: 1.0 });
        if samples.len() < 4 {
            return best.1;
        }
        for target in [Target::Diagonal, Target::OneFactor] {
            for lambda in LAMBDAS {
                let shrinkage = Shrinkage { target, lambda };
                let score = shrinkage.left_out_score(samples);
                if score > best.0 {
                    best = (score, shrinkage);
                }
            }
        }
        best.1
    }

    /// The sum over `samples` of each one's Gaussian log-likelihood (less
    /// its constant) under this estimate from the others.
    pub fn left_out_score(&self, samples: &[&[Real]]) -> Real {
        (0..samples.len())
            .map(|j| {
                let others: Vec<&[Real]> =
                    samples.iter().enumerate().filter(|(k, _)| *k != j).map(|(_, s)| *s).collect();
                let mean = mean_of(&others);
                let (precision, log_det) = self.covariance(&others).inverse_spd_with_log_det();
                let d: Vec<Real> = samples[j].iter().zip(&mean).map(|(a, b)| a - b).collect();
                -0.5 * (precision.quadratic(&d) + log_det)
            })
            .sum()
    }

    /// The estimate from `samples`: their correlation shrunk by `lambda`
    /// towards the target, their variances kept.
    pub fn covariance(&self, samples: &[&[Real]]) -> Matrix {
        let n = samples.len();
        let dim = samples.first().map_or(0, |s| s.len());
        if n < 3 {
            return Matrix::zeros(dim);
        }
        let mean = mean_of(samples);
        let sd: Vec<Real> = (0..dim)
            .map(|k| (samples.iter().map(|s| (s[k] - mean[k]).powi(2)).sum::<Real>() / (n - 1) as Real).sqrt())
            .collect();
        let mut correlation = Matrix::zeros(dim);
        for i in 0..dim {
            correlation[(i, i)] = 1.0;
            for j in 0..i {
                let r = if sd[i] > 0.0 && sd[j] > 0.0 {
                    samples.iter().map(|s| (s[i] - mean[i]) * (s[j] - mean[j])).sum::<Real>()
                        / ((n - 1) as Real * sd[i] * sd[j])
                } else {
                    0.0
                };
                correlation[(i, j)] = r;
                correlation[(j, i)] = r;
            }
        }
        let loadings = match self.target {
            Target::Diagonal => vec![0.0; dim],
            Target::OneFactor => first_factor(&correlation),
        };
        let mut cov = Matrix::zeros(dim);
        for i in 0..dim {
            for j in 0..dim {
                let r = if i == j {
                    1.0
                } else {
                    self.lambda * loadings[i] * loadings[j] + (1.0 - self.lambda) * correlation[(i, j)]
                };
                cov[(i, j)] = r * sd[i] * sd[j];
            }
        }
        cov
    }
}

/// Loadings of the first principal component of a correlation matrix,
/// scaled so b_i^2 is the share of feature i's variance it explains (at
/// most 0.95, so the target stays positive definite); power iteration.
fn first_factor(correlation: &Matrix) -> Vec<Real> {
    let n = correlation.size();
    let mut v = vec![1.0 / (n.max(1) as Real).sqrt(); n];
    let mut eigenvalue = 0.0;
    for _ in 0..200 {
        let w = correlation.apply(&v);
        let norm = w.iter().map(|x| x * x).sum::<Real>().sqrt();
        if norm <= 0.0 {
            return vec![0.0; n];
        }
        eigenvalue = norm;
        v = w.iter().map(|x| x / norm).collect();
    }
    v.iter().map(|x| (x * eigenvalue.sqrt()).clamp(-0.95f64.sqrt(), 0.95f64.sqrt())).collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_inverse_undoes_the_matrix() {
        let mut a = Matrix::diagonal(&[4.0, 3.0, 2.0]);
        a[(0, 1)] = 1.0;
        a[(1, 0)] = 1.0;
        a[(1, 2)] = 0.5;
        a[(2, 1)] = 0.5;
        let inv = a.inverse_spd();
        for i in 0..3 {
            let row: Vec<Real> = (0..3).map(|j| (0..3).map(|k| a[(i, k)] * inv[(k, j)]).sum()).collect();
            for (j, v) in row.iter().enumerate() {
                assert!((v - if i == j { 1.0 } else { 0.0 }).abs() < 1e-12, "{row:?}");
            }
        }
        assert!((a.quadratic(&[1.0, 0.0, 0.0]) - 4.0).abs() < 1e-12);
    }

    #[test]
    fn shrinkage_keeps_variances_and_picks_what_predicts_a_left_out_sample() {
        // Three features driven by one common factor plus independent noise:
        // the one-factor target should predict left-out samples best.
        let mut state = 12345u64;
        let mut next = || {
            state = state.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
            (state >> 11) as Real / (1u64 << 53) as Real - 0.5
        };
        let samples: Vec<Vec<Real>> = (0..30)
            .map(|_| {
                let common = next();
                vec![common + 0.3 * next(), 2.0 * common + 0.6 * next(), -common + 0.3 * next()]
            })
            .collect();
        let refs: Vec<&[Real]> = samples.iter().map(|s| s.as_slice()).collect();
        let chosen = Shrinkage::chosen_for(&refs);
        assert!(chosen.lambda < 1.0 || chosen.target == Target::OneFactor, "{chosen:?}");
        let cov = chosen.covariance(&refs);
        let mean = mean_of(&refs);
        let var0 = samples.iter().map(|s| (s[0] - mean[0]).powi(2)).sum::<Real>() / 29.0;
        assert!((cov[(0, 0)] - var0).abs() < 1e-12, "variances are kept");
        let r02 = cov[(0, 2)] / (cov[(0, 0)] * cov[(2, 2)]).sqrt();
        assert!(r02 < -0.5, "the strong negative correlation survives: {r02}");
        // Independent features: the choice predicts left-out samples at least
        // as well as either extreme (the sample correlation, none at all).
        let noise: Vec<Vec<Real>> = (0..30).map(|_| vec![next(), next(), next()]).collect();
        let refs: Vec<&[Real]> = noise.iter().map(|s| s.as_slice()).collect();
        let chosen = Shrinkage::chosen_for(&refs).left_out_score(&refs);
        for lambda in [0.0, 1.0] {
            let extreme = Shrinkage { target: Target::Diagonal, lambda }.left_out_score(&refs);
            assert!(chosen >= extreme, "chosen {chosen} against lambda {lambda}: {extreme}");
        }
    }
}
