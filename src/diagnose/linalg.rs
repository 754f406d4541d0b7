//! The small dense linear algebra of the misfit: covariance matrices of a
//! few dozen features, their shrinkage estimate from a few dozen specimens,
//! and quadratic forms with their inverse.

use crate::math::Real;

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
        let scale = (self.diag().iter().sum::<Real>() / self.n.max(1) as Real).max(Real::MIN_POSITIVE);
        let mut ridge = 0.0;
        loop {
            if let Some(l) = self.cholesky(ridge) {
                return invert_from_cholesky(&l);
            }
            ridge = if ridge == 0.0 { 1e-9 * scale } else { ridge * 10.0 };
        }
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

/// The shrinkage estimate of the covariance of `samples` (Schäfer &
/// Strimmer 2005, target D: the sample variances, correlations shrunk
/// towards zero by the optimal weight lambda). A few dozen specimens cannot
/// estimate the full correlation of a few dozen features; shrinking keeps
/// the estimate positive definite and its inverse sane, and lambda comes
/// from the samples themselves (the estimated variance of each correlation
/// against its size). Returns the covariance and lambda.
pub fn shrinkage_covariance(samples: &[&[Real]]) -> (Matrix, Real) {
    let n = samples.len();
    let dim = samples.first().map_or(0, |s| s.len());
    if n < 3 {
        return (Matrix::zeros(dim), 1.0);
    }
    let mean = mean_of(samples);
    let sd: Vec<Real> = (0..dim)
        .map(|k| (samples.iter().map(|s| (s[k] - mean[k]).powi(2)).sum::<Real>() / (n - 1) as Real).sqrt())
        .collect();
    let standard: Vec<Vec<Real>> = samples
        .iter()
        .map(|s| (0..dim).map(|k| if sd[k] > 0.0 { (s[k] - mean[k]) / sd[k] } else { 0.0 }).collect())
        .collect();
    let nf = n as Real;
    let (mut sum_var, mut sum_sq) = (0.0, 0.0);
    let mut correlation = Matrix::zeros(dim);
    for i in 0..dim {
        correlation[(i, i)] = 1.0;
        for j in 0..i {
            let w: Vec<Real> = standard.iter().map(|s| s[i] * s[j]).collect();
            let w_mean = w.iter().sum::<Real>() / nf;
            let r = w_mean * nf / (nf - 1.0);
            let var_r = nf / (nf - 1.0).powi(3) * w.iter().map(|x| (x - w_mean).powi(2)).sum::<Real>();
            sum_var += var_r;
            sum_sq += r * r;
            correlation[(i, j)] = r;
            correlation[(j, i)] = r;
        }
    }
    let lambda = if sum_sq > 0.0 { (sum_var / sum_sq).clamp(0.0, 1.0) } else { 1.0 };
    let mut cov = Matrix::zeros(dim);
    for i in 0..dim {
        for j in 0..dim {
            let r = if i == j { 1.0 } else { (1.0 - lambda) * correlation[(i, j)] };
            cov[(i, j)] = r * sd[i] * sd[j];
        }
    }
    (cov, lambda)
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
    fn shrinkage_keeps_variances_and_shrinks_chance_correlations() {
        // Two independent features from a fixed pseudo-random sequence: their
        // sample correlation is chance, and the shrinkage pulls it in.
        let mut state = 12345u64;
        let mut next = || {
            state = state.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
            (state >> 11) as Real / (1u64 << 53) as Real - 0.5
        };
        let samples: Vec<Vec<Real>> = (0..12).map(|_| vec![next(), 3.0 * next()]).collect();
        let refs: Vec<&[Real]> = samples.iter().map(|s| s.as_slice()).collect();
        let (cov, lambda) = shrinkage_covariance(&refs);
        let mean = mean_of(&refs);
        let var0 = samples.iter().map(|s| (s[0] - mean[0]).powi(2)).sum::<Real>() / 11.0;
        assert!((cov[(0, 0)] - var0).abs() < 1e-12, "variances are kept");
        assert!(lambda > 0.0 && lambda <= 1.0, "lambda {lambda}");
        // Perfectly correlated features keep their correlation (lambda 0).
        let line: Vec<Vec<Real>> = (0..10).map(|k| vec![k as Real, 2.0 * k as Real]).collect();
        let refs: Vec<&[Real]> = line.iter().map(|s| s.as_slice()).collect();
        let (cov, lambda) = shrinkage_covariance(&refs);
        assert!(lambda < 1e-9, "lambda {lambda}");
        assert!((cov[(0, 1)] / (cov[(0, 0)] * cov[(1, 1)]).sqrt() - 1.0).abs() < 1e-9);
    }
}
