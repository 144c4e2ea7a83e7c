//! Helpers shared by the system tests: sample moments and tolerance checks.
#![allow(dead_code)]
use nalgebra::{DMatrix, DVector};

/// Sample mean and covariance (divisor N).
pub fn moments(samples: &[DVector<f64>]) -> (DVector<f64>, DMatrix<f64>) {
    let n = samples[0].len();
    let count = samples.len() as f64;
    let mut mean = DVector::zeros(n);
    for s in samples {
        mean += s;
    }
    mean /= count;
    let mut cov = DMatrix::zeros(n, n);
    for s in samples {
        let d = s - &mean;
        cov += &d * d.transpose();
    }
    (mean, cov / count)
}

/// Assert the sample mean is within `z` standard errors of `mean` (per coordinate).
pub fn assert_mean(samples: &[DVector<f64>], mean: &DVector<f64>, cov: &DMatrix<f64>, z: f64) {
    let (m, _) = moments(samples);
    let n = samples.len() as f64;
    for i in 0..mean.len() {
        let se = (cov[(i, i)] / n).sqrt();
        assert!(
            (m[i] - mean[i]).abs() <= z * se + 1e-15,
            "mean[{i}] = {} vs {} (se {se})",
            m[i],
            mean[i]
        );
    }
}

/// Assert every sample covariance entry is within `z` standard errors of `cov`, where the
/// standard error of a diagonal entry is `sqrt((kurt − 1) σ_i⁴ / N)` (kurtosis `kurt`,
/// 3 for Gaussian) and off the diagonal `sqrt(max(kurt/3, 1)(σ_i² σ_j² + 2 c_ij²) / N)`,
/// an upper bound of `Var(X_i X_j)` for elliptical laws and for linear images of
/// independent coordinates with non-positive excess kurtosis (uniform).
pub fn assert_cov(samples: &[DVector<f64>], cov: &DMatrix<f64>, kurt: f64, z: f64) {
    let (_, c) = moments(samples);
    let n = samples.len() as f64;
    let d = cov.nrows();
    for i in 0..d {
        for j in 0..d {
            let var = if i == j {
                (kurt - 1.0) * cov[(i, i)] * cov[(i, i)]
            } else {
                (cov[(i, i)] * cov[(j, j)] + 2.0 * cov[(i, j)] * cov[(i, j)])
                    * (kurt / 3.0).max(1.0)
            };
            let se = (var / n).sqrt();
            assert!(
                (c[(i, j)] - cov[(i, j)]).abs() <= z * se + 1e-15,
                "cov[{i},{j}] = {} vs {} (se {se})",
                c[(i, j)],
                cov[(i, j)]
            );
        }
    }
}

/// Max absolute entry of a difference.
pub fn max_diff(a: &DMatrix<f64>, b: &DMatrix<f64>) -> f64 {
    assert_eq!(a.shape(), b.shape());
    (a - b).abs().max()
}

/// A matrix from row-major entries.
pub fn mat(rows: usize, cols: usize, entries: &[f64]) -> DMatrix<f64> {
    DMatrix::from_row_slice(rows, cols, entries)
}
