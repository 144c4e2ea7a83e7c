//! Covariance checks and square roots.
//!
//! * [`check_covariance`]: a covariance must be square, finite, symmetric and positive
//!   semidefinite **within a tolerance**: with `s = max(1, max_ij |Σ_ij|)` and
//!   [`COV_TOLERANCE`] `= 1e-9`, we require `|Σ_ij − Σ_ji| ≤ 1e-9·s` and
//!   `λ_min(Σ) ≥ −1e-9·s` (eigenvalues of the symmetric part).
//! * [`psd_factor`]: a factor `S` (`n×r`, `r` = numerical rank) with `S Sᵀ = Σ` by a
//!   diagonally pivoted (semidefinite) Cholesky factorisation, which handles singular
//!   matrices such as the paper's Σ that is zero on the position states. It uses only
//!   `+ − × / sqrt`, so it is bit-identical natively and on wasm32.
use super::linear::{check_finite, SystemError};
use nalgebra::{DMatrix, DVector, SymmetricEigen};

/// Relative tolerance for symmetry and positive semidefiniteness (see the module docs).
pub const COV_TOLERANCE: f64 = 1e-9;

/// `max(1, max |Σ_ij|)`, the scale the tolerances are relative to.
fn scale(m: &DMatrix<f64>) -> f64 {
    m.iter().fold(1.0_f64, |acc, v| acc.max(v.abs()))
}

/// Validate a covariance of dimension `n`; `what` names it in the messages.
///
/// # Errors
/// [`SystemError::Dimension`] for a wrong shape, [`SystemError::NonFinite`] for NaN or
/// infinity, [`SystemError::NotPsd`] for asymmetry or a negative eigenvalue beyond the
/// tolerance (the message gives the offending entry or eigenvalue).
pub fn check_covariance(what: &str, cov: &DMatrix<f64>, n: usize) -> Result<(), SystemError> {
    if cov.shape() != (n, n) {
        return Err(SystemError::Dimension(format!(
            "{what}: {}x{}, expected {n}x{n}",
            cov.nrows(),
            cov.ncols()
        )));
    }
    check_finite(what, cov)?;
    let tol = COV_TOLERANCE * scale(cov);
    for i in 0..n {
        for j in 0..i {
            if (cov[(i, j)] - cov[(j, i)]).abs() > tol {
                return Err(SystemError::NotPsd(format!(
                    "{what}: not symmetric, entry ({i}, {j}) = {} but ({j}, {i}) = {}",
                    cov[(i, j)],
                    cov[(j, i)]
                )));
            }
        }
    }
    if n == 0 {
        return Ok(());
    }
    // Eigenvalues of the symmetric part scaled to entries in [-1, 1] (no overflow), with
    // a bounded iteration count (no endless loop on hostile input).
    let s = scale(cov);
    let sym = (cov + cov.transpose()) * (0.5 / s);
    let Some(eig) = SymmetricEigen::try_new(sym, f64::EPSILON, 10_000) else {
        return Err(SystemError::NotPsd(format!(
            "{what}: eigenvalue computation did not converge"
        )));
    };
    let min = s * eig
        .eigenvalues
        .iter()
        .fold(f64::INFINITY, |acc, &v| acc.min(v));
    if min < -tol {
        return Err(SystemError::NotPsd(format!(
            "{what}: not positive semidefinite (eigenvalue {min})"
        )));
    }
    Ok(())
}

/// A factor `S` with `S Sᵀ = Σ` (`n×r`, `r` the numerical rank) of a symmetric positive
/// semidefinite `Σ`, by pivoted Cholesky: at each step the largest remaining diagonal
/// entry is the pivot; the factorisation stops when it is at most `16·n·ε·max_i Σ_ii`
/// (relative, so tiny covariances keep their rank). Rows of `S` are in the original
/// order.
///
/// # Errors
/// [`SystemError`] as [`check_covariance`].
///
/// # Example
/// ```
/// use nalgebra::DMatrix;
/// let cov = DMatrix::from_row_slice(3, 3, &[4.0, 2.0, 0.0, 2.0, 1.0, 0.0, 0.0, 0.0, 0.0]); // rank 1
/// let s = riskstl::system::psd_factor(&cov).unwrap();
/// assert_eq!(s.ncols(), 1);
/// assert!((&s * s.transpose() - cov).abs().max() < 1e-15);
/// ```
pub fn psd_factor(cov: &DMatrix<f64>) -> Result<DMatrix<f64>, SystemError> {
    let n = cov.nrows();
    check_covariance("covariance", cov, n)?;
    let sym = (cov + cov.transpose()) * 0.5;
    let mut d: Vec<f64> = (0..n).map(|i| sym[(i, i)]).collect();
    // The residual pivots of a rank-r matrix after r steps are rounding, a small
    // multiple of ε·max Σ_ii: with the cut-off n·ε·max, a 4 × 4 rank-3 case found by
    // proptest (tests/system_disturbance.proptest-regressions) kept a fourth column.
    // Dropping a pivot of at most `stop` changes S·Sᵀ by at most `stop` per entry.
    let stop = 16.0 * n as f64 * f64::EPSILON * d.iter().fold(0.0_f64, |a, &v| a.max(v));
    let mut l = DMatrix::zeros(n, n);
    let mut done = vec![false; n];
    let mut rank = 0;
    while rank < n {
        let pivot = (0..n)
            .filter(|&i| !done[i])
            .fold(None, |best: Option<usize>, i| match best {
                Some(b) if d[b] >= d[i] => Some(b),
                _ => Some(i),
            });
        let Some(p) = pivot else { break };
        if d[p] <= stop {
            break;
        }
        let root = d[p].sqrt();
        l[(p, rank)] = root;
        done[p] = true;
        for i in (0..n).filter(|&i| !done[i]) {
            let mut v = sym[(i, p)];
            for c in 0..rank {
                v -= l[(i, c)] * l[(p, c)];
            }
            let lij = v / root;
            l[(i, rank)] = lij;
            d[i] -= lij * lij;
        }
        rank += 1;
    }
    Ok(l.columns(0, rank).into_owned())
}

/// Sample mean and population covariance (divisor `N`) of equally weighted samples: the
/// exact moments of the empirical distribution.
pub(crate) fn sample_moments(samples: &[DVector<f64>], n: usize) -> (DVector<f64>, DMatrix<f64>) {
    let count = samples.len().max(1) as f64;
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
    cov /= count;
    (mean, cov)
}

/// The product `a·b` with a fixed summation order (`Σ_k a_ik b_kj`, `k` ascending,
/// separate multiply and add).
///
/// nalgebra's `DMatrix * DMatrix` hands products whose dimensions all exceed 5 to
/// `matrixmultiply`, which picks FMA/AVX kernels at run time on x86-64; those round
/// differently from wasm32 (and from x86 CPUs without FMA). Everything that feeds margins
/// or the MPC (prediction covariances, `Φ`, `G/H/L`, ZOH) uses this product instead, so it
/// is bit-identical on every platform.
///
/// # Errors
/// [`SystemError::Dimension`] when `a.ncols() != b.nrows()` (never a product over the
/// common prefix).
///
/// # Example
/// ```
/// use nalgebra::DMatrix;
/// use riskstl::system::matmul;
/// let a = DMatrix::from_row_slice(1, 2, &[1.0, 2.0]);
/// let b = DMatrix::from_row_slice(2, 1, &[3.0, 4.0]);
/// assert_eq!(matmul(&a, &b).unwrap()[(0, 0)], 11.0);
/// assert!(matmul(&a, &a).is_err()); // 1x2 times 1x2
/// ```
pub fn matmul(a: &DMatrix<f64>, b: &DMatrix<f64>) -> Result<DMatrix<f64>, SystemError> {
    if a.ncols() != b.nrows() {
        return Err(SystemError::Dimension(format!(
            "matmul: {}x{} times {}x{} (inner dimensions {} and {} differ)",
            a.nrows(),
            a.ncols(),
            b.nrows(),
            b.ncols(),
            a.ncols(),
            b.nrows()
        )));
    }
    Ok(fixed_matmul(a, b))
}

/// `a · s · aᵀ` with the fixed-order product [`matmul`].
///
/// # Errors
/// [`SystemError::Dimension`] unless `s` is square with `a.ncols()` rows.
pub fn congruence(a: &DMatrix<f64>, s: &DMatrix<f64>) -> Result<DMatrix<f64>, SystemError> {
    if s.nrows() != s.ncols() {
        return Err(SystemError::Dimension(format!(
            "congruence: s is {}x{}, not square",
            s.nrows(),
            s.ncols()
        )));
    }
    matmul(&matmul(a, s)?, &a.transpose())
}

/// The product `a·x` with a fixed summation order (as [`matmul`]).
///
/// # Errors
/// [`SystemError::Dimension`] when `a.ncols() != x.len()`.
pub fn matvec(a: &DMatrix<f64>, x: &DVector<f64>) -> Result<DVector<f64>, SystemError> {
    if a.ncols() != x.len() {
        return Err(SystemError::Dimension(format!(
            "matvec: {}x{} times a vector of {} entries",
            a.nrows(),
            a.ncols(),
            x.len()
        )));
    }
    Ok(fixed_matvec(a, x))
}

/// [`matmul`] for shapes the caller guarantees (the matrices of a validated
/// [`LinearSystem`](super::LinearSystem) and products of them): a mismatch is a bug, caught
/// by a `debug_assert!` (and an index panic in release), never a product over a prefix.
pub(crate) fn fixed_matmul(a: &DMatrix<f64>, b: &DMatrix<f64>) -> DMatrix<f64> {
    debug_assert_eq!(a.ncols(), b.nrows(), "fixed_matmul: inner dimensions");
    DMatrix::from_fn(a.nrows(), b.ncols(), |i, j| {
        let mut acc = 0.0;
        for k in 0..a.ncols() {
            acc += a[(i, k)] * b[(k, j)];
        }
        acc
    })
}

/// [`congruence`] for shapes the caller guarantees (see [`fixed_matmul`]).
pub(crate) fn fixed_congruence(a: &DMatrix<f64>, s: &DMatrix<f64>) -> DMatrix<f64> {
    fixed_matmul(&fixed_matmul(a, s), &a.transpose())
}

/// [`matvec`] for shapes the caller guarantees (see [`fixed_matmul`]).
pub(crate) fn fixed_matvec(a: &DMatrix<f64>, x: &DVector<f64>) -> DVector<f64> {
    debug_assert_eq!(a.ncols(), x.len(), "fixed_matvec: inner dimension");
    DVector::from_fn(a.nrows(), |i, _| {
        let mut acc = 0.0;
        for k in 0..a.ncols() {
            acc += a[(i, k)] * x[k];
        }
        acc
    })
}
