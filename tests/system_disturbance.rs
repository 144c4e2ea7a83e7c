//! Disturbance validation, PSD factors, and the seeded samplers: moments of 1e5 samples
//! within stated standard errors, distribution functions against closed forms, and
//! reproducibility.
mod system_support;
use nalgebra::{DMatrix, DVector};
use proptest::prelude::*;
use riskstl::system::presets::{double_integrator_2d, paper_disturbance};
use riskstl::system::{psd_factor, Disturbance, NoiseModel, SystemError};
use system_support::{assert_cov, assert_mean, mat, max_diff};

const N: usize = 100_000;

/// Rank-2 covariance in 3-D: Σ = F Fᵀ with F = [[1, 0], [0.5, 0.8], [1.5, 0.8]], so the
/// third coordinate is (first + second) and v = (1, 1, −1) is in its null space.
fn singular_cov() -> DMatrix<f64> {
    let f = mat(3, 2, &[1.0, 0.0, 0.5, 0.8, 1.5, 0.8]);
    &f * f.transpose()
}

fn mean3() -> DVector<f64> {
    DVector::from_vec(vec![1.0, -2.0, 0.5])
}

/// Standard normal CDF (Abramowitz–Stegun 7.1.26 erf, |error| < 1.5e-7).
fn normal_cdf(x: f64) -> f64 {
    let z = x.abs() / 2f64.sqrt();
    let t = 1.0 / (1.0 + 0.3275911 * z);
    let poly = t
        * (0.254829592
            + t * (-0.284496736 + t * (1.421413741 + t * (-1.453152027 + t * 1.061405429))));
    let erf = 1.0 - poly * (-z * z).exp();
    if x >= 0.0 {
        0.5 * (1.0 + erf)
    } else {
        0.5 * (1.0 - erf)
    }
}

/// Student-t CDF with ν = 3 (closed form).
fn t3_cdf(t: f64) -> f64 {
    let r = t / 3f64.sqrt();
    0.5 + (r / (1.0 + r * r) + r.atan()) / std::f64::consts::PI
}

/// Fraction of samples of coordinate `i` below `c`, within 5 binomial standard errors of `p`.
fn assert_cdf(samples: &[DVector<f64>], i: usize, c: f64, p: f64) {
    let frac = samples.iter().filter(|s| s[i] <= c).count() as f64 / samples.len() as f64;
    let se = (p * (1.0 - p) / samples.len() as f64).sqrt();
    assert!(
        (frac - p).abs() <= 5.0 * se,
        "P(w{i} <= {c}) = {frac}, expected {p}"
    );
}

#[test]
fn validation_errors() {
    let z2 = DVector::zeros(2);
    let g = NoiseModel::Gaussian;
    // Dimension mismatch.
    assert!(matches!(
        Disturbance::new(z2.clone(), DMatrix::identity(3, 3), g.clone()),
        Err(SystemError::Dimension(_))
    ));
    // Non-finite mean / covariance.
    assert!(matches!(
        Disturbance::new(
            DVector::from_vec(vec![0.0, f64::NAN]),
            DMatrix::identity(2, 2),
            g.clone()
        ),
        Err(SystemError::NonFinite(_))
    ));
    assert!(matches!(
        Disturbance::new(
            z2.clone(),
            mat(2, 2, &[1.0, 0.0, 0.0, f64::INFINITY]),
            g.clone()
        ),
        Err(SystemError::NonFinite(_))
    ));
    // Asymmetric.
    let r = Disturbance::new(z2.clone(), mat(2, 2, &[1.0, 0.1, 0.0, 1.0]), g.clone());
    assert!(matches!(r, Err(SystemError::NotPsd(m)) if m.contains("not symmetric")));
    // Not PSD: eigenvalues of [[1, 2], [2, 1]] are 3 and −1.
    let r = Disturbance::new(z2.clone(), mat(2, 2, &[1.0, 2.0, 2.0, 1.0]), g.clone());
    match r {
        Err(SystemError::NotPsd(m)) => {
            assert!(
                m.contains("eigenvalue -1") || m.contains("eigenvalue -0.9999"),
                "{m}"
            )
        }
        other => panic!("{other:?}"),
    }
    // Within tolerance: tiny negative eigenvalue and asymmetry of 1e-12 are accepted.
    let near = mat(2, 2, &[1.0, 1.0 + 1e-12, 1.0, 1.0 - 1e-12]);
    assert!(Disturbance::new(z2.clone(), near, g.clone()).is_ok());
    // Huge entries: no overflow in the eigenvalue check.
    let big = mat(2, 2, &[1e300, 0.0, 0.0, 1e300]);
    assert!(Disturbance::new(z2.clone(), big, g.clone()).is_ok());
    let big = mat(2, 2, &[1e300, 2e300, 2e300, 1e300]);
    assert!(matches!(
        Disturbance::new(z2.clone(), big, g.clone()),
        Err(SystemError::NotPsd(_))
    ));
    // nu <= 2 or non-finite.
    for nu in [2.0, 1.5, -1.0, f64::NAN, f64::INFINITY] {
        let r = Disturbance::new(
            z2.clone(),
            DMatrix::identity(2, 2),
            NoiseModel::StudentT { nu },
        );
        assert!(
            matches!(r, Err(SystemError::Invalid(m)) if m.contains("nu > 2")),
            "nu = {nu}"
        );
    }
    assert!(Disturbance::new(
        z2.clone(),
        DMatrix::identity(2, 2),
        NoiseModel::StudentT { nu: 2.5 }
    )
    .is_ok());
}

#[test]
fn empirical_validation_and_moments() {
    assert!(Disturbance::empirical(vec![]).is_err());
    assert!(Disturbance::empirical(vec![vec![0.0, 1.0], vec![1.0]]).is_err());
    assert!(Disturbance::empirical(vec![vec![0.0, f64::NAN]]).is_err());
    // Samples (0,0), (1,0), (0,2): mean (1/3, 2/3); cov (divisor 3) by hand:
    // var1 = 2/9, var2 = 8/9, cov12 = -2/9.
    let d = Disturbance::empirical(vec![vec![0.0, 0.0], vec![1.0, 0.0], vec![0.0, 2.0]]).unwrap();
    assert!((d.mean()[0] - 1.0 / 3.0).abs() < 1e-15 && (d.mean()[1] - 2.0 / 3.0).abs() < 1e-15);
    let expect = mat(2, 2, &[2.0 / 9.0, -2.0 / 9.0, -2.0 / 9.0, 8.0 / 9.0]);
    assert!(max_diff(d.cov(), &expect) < 1e-15);
    // `new` with moments that are not the samples' is an error.
    let model = d.model().clone();
    assert!(Disturbance::new(DVector::zeros(2), d.cov().clone(), model.clone()).is_err());
    assert!(Disturbance::new(d.mean().clone(), DMatrix::identity(2, 2), model.clone()).is_err());
    assert!(Disturbance::new(DVector::zeros(3), DMatrix::identity(3, 3), model).is_err());
}

#[test]
fn on_states_builds_the_paper_covariance() {
    let d = paper_disturbance().unwrap();
    assert_eq!(*d.model(), NoiseModel::StudentT { nu: 3.0 });
    for i in 0..8 {
        let v = if [2, 3, 6, 7].contains(&i) {
            0.005
        } else {
            0.0
        };
        assert_eq!(d.cov()[(i, i)], v);
    }
    assert_eq!(d.cov().iter().filter(|v| **v != 0.0).count(), 4);
    assert!(Disturbance::on_states(4, &[4], 1.0, NoiseModel::Gaussian).is_err());
    assert!(Disturbance::on_states(4, &[1, 1], 1.0, NoiseModel::Gaussian).is_err());
    assert!(Disturbance::on_states(4, &[1], -1.0, NoiseModel::Gaussian).is_err());
    assert!(Disturbance::on_states(4, &[1], 1.0, NoiseModel::StudentT { nu: 1.0 }).is_err());
}

#[test]
fn psd_factor_of_singular_matrices() {
    let s = psd_factor(&singular_cov()).unwrap();
    assert_eq!(s.ncols(), 2);
    assert!(max_diff(&(&s * s.transpose()), &singular_cov()) < 1e-14);
    assert_eq!(psd_factor(&DMatrix::zeros(3, 3)).unwrap().ncols(), 0);
    // Tiny but full-rank covariances keep their rank (the cut-off is relative).
    let tiny = singular_cov() * 1e-20 + DMatrix::identity(3, 3) * 1e-22;
    let s = psd_factor(&tiny).unwrap();
    assert_eq!(s.ncols(), 3);
    assert!(max_diff(&(&s * s.transpose()), &tiny) < 1e-34);
    assert!(psd_factor(&mat(2, 2, &[1.0, 2.0, 2.0, 1.0])).is_err());
}

proptest! {
    #[test]
    fn psd_factor_reconstructs_random_low_rank(
        v in proptest::collection::vec(-2.0f64..2.0, 12), rank in 1usize..=4
    ) {
        let f = DMatrix::from_row_slice(4, 3, &v[..12]).columns(0, rank.min(3)).into_owned();
        let cov = &f * f.transpose();
        let s = psd_factor(&cov).unwrap();
        prop_assert!(s.ncols() <= rank.min(3));
        let scale = cov.abs().max().max(1.0);
        prop_assert!(max_diff(&(&s * s.transpose()), &cov) < 1e-12 * scale);
    }
}

#[test]
fn gaussian_sampler_moments_and_law() {
    let cov = singular_cov();
    let d = Disturbance::new(mean3(), cov.clone(), NoiseModel::Gaussian).unwrap();
    let xs = d.sampler(1).unwrap().samples(N);
    assert_mean(&xs, d.mean(), &cov, 5.0);
    assert_cov(&xs, &cov, 3.0, 5.0);
    // Supported on the mean plus the range of Σ: v = (1, 1, −1) is orthogonal to it.
    for x in &xs[..1000] {
        let dx = x - mean3();
        assert!((dx[0] + dx[1] - dx[2]).abs() < 1e-12);
    }
    // Coordinate 0 is N(1, 1): P(w0 <= 1 + c) = Φ(c).
    for c in [-1.5, 0.0, 0.7, 2.0] {
        assert_cdf(&xs, 0, 1.0 + c, normal_cdf(c));
    }
}

#[test]
fn student_t_sampler_nu5_moments() {
    // ν = 5: kurtosis 3 + 6/(ν−4) = 9, so the sample covariance has a finite variance.
    let cov = singular_cov();
    let d = Disturbance::new(mean3(), cov.clone(), NoiseModel::StudentT { nu: 5.0 }).unwrap();
    let xs = d.sampler(2).unwrap().samples(N);
    assert_mean(&xs, d.mean(), &cov, 5.0);
    assert_cov(&xs, &cov, 9.0, 5.0);
}

#[test]
fn student_t_sampler_nu3_law() {
    // ν = 3 (the paper): the covariance exists but the fourth moment does not, so check
    // the law itself: w / σ · √(ν/(ν−2)) = w/σ · √3 is standard t₃.
    let d = paper_disturbance().unwrap();
    let sigma = 0.005f64.sqrt();
    let xs = d.sampler(3).unwrap().samples(N);
    for c in [-3.0, -1.0, -0.3, 0.0, 0.5, 2.0, 5.0] {
        // coordinate 2 is vx1
        assert_cdf(&xs, 2, c * sigma / 3f64.sqrt(), t3_cdf(c));
    }
    assert!(xs
        .iter()
        .all(|x| x[0] == 0.0 && x[1] == 0.0 && x[4] == 0.0 && x[5] == 0.0));
    // The mean has finite variance σ²: within 5 standard errors of 0.
    let m: f64 = xs.iter().map(|x| x[7]).sum::<f64>() / N as f64;
    assert!(m.abs() < 5.0 * sigma / (N as f64).sqrt());
}

#[test]
fn uniform_sampler_moments_and_support() {
    let cov = singular_cov();
    let d = Disturbance::new(mean3(), cov.clone(), NoiseModel::Uniform).unwrap();
    let xs = d.sampler(4).unwrap().samples(N);
    assert_mean(&xs, d.mean(), &cov, 5.0);
    assert_cov(&xs, &cov, 3.0, 5.0);
    // Diagonal Σ = diag(4, 0.25): coordinates uniform on mean ± √3 σ.
    let diag = mat(2, 2, &[4.0, 0.0, 0.0, 0.25]);
    let d = Disturbance::new(DVector::from_vec(vec![1.0, 0.0]), diag, NoiseModel::Uniform).unwrap();
    let xs = d.sampler(5).unwrap().samples(N);
    let h0 = 2.0 * 3f64.sqrt();
    assert!(xs
        .iter()
        .all(|x| (x[0] - 1.0).abs() <= h0 && x[1].abs() <= 0.5 * 3f64.sqrt()));
    // Linear CDF: P(w0 <= 1 + c) = (c + h0) / (2 h0).
    for c in [-3.0, -1.0, 0.0, 2.5] {
        assert_cdf(&xs, 0, 1.0 + c, (c + h0) / (2.0 * h0));
    }
    // Uniform kurtosis is 1.8: variance of the sample variance 0.8 σ⁴ / N.
    assert_cov(&xs, d.cov(), 1.8, 5.0);
}

#[test]
fn empirical_sampler_resamples_uniformly() {
    let samples = vec![vec![0.0, 0.0], vec![1.0, 0.0], vec![0.0, 2.0]];
    let d = Disturbance::empirical(samples.clone()).unwrap();
    let xs = d.sampler(6).unwrap().samples(N);
    for s in &samples {
        let count = xs.iter().filter(|x| x.as_slice() == s.as_slice()).count() as f64;
        let se = (2.0 / 9.0 / N as f64).sqrt();
        assert!((count / N as f64 - 1.0 / 3.0).abs() < 5.0 * se);
    }
    assert!(xs
        .iter()
        .all(|x| samples.iter().any(|s| x.as_slice() == s.as_slice())));
}

#[test]
fn same_seed_same_numbers_different_seed_different() {
    let models = [
        NoiseModel::Gaussian,
        NoiseModel::StudentT { nu: 3.0 },
        NoiseModel::Uniform,
    ];
    for model in models {
        let d = Disturbance::new(mean3(), singular_cov(), model).unwrap();
        let a = d.sampler(99).unwrap().samples(50);
        let b = d.sampler(99).unwrap().samples(50);
        let c = d.sampler(100).unwrap().samples(50);
        assert_eq!(a, b);
        assert!(a.iter().zip(&c).all(|(x, y)| x != y));
    }
    let d = Disturbance::empirical((0..100).map(|i| vec![i as f64]).collect()).unwrap();
    let a = d.sampler(1).unwrap().samples(50);
    assert_eq!(a, d.sampler(1).unwrap().samples(50));
    assert_ne!(a, d.sampler(2).unwrap().samples(50));
}

#[test]
fn an_invalid_disturbance_cannot_be_built() {
    // The fields are private: `Disturbance::new` is the only way in, so a sampler never
    // sees an invalid covariance. [[1, 2], [2, 1]] has eigenvalues 3 and -1 (by hand:
    // (1 - λ)² = 4).
    let e = Disturbance::new(
        DVector::zeros(2),
        mat(2, 2, &[1.0, 2.0, 2.0, 1.0]),
        NoiseModel::Gaussian,
    )
    .unwrap_err();
    match &e {
        SystemError::NotPsd(m) => assert!(m.contains("eigenvalue -1"), "{m}"),
        other => panic!("expected NotPsd, got {other:?}"),
    }
    // a 2x3 covariance for a 2-vector mean
    let e =
        Disturbance::new(DVector::zeros(2), DMatrix::zeros(2, 3), NoiseModel::Uniform).unwrap_err();
    assert_eq!(
        e.to_string(),
        "dimension mismatch: disturbance.cov: 2x3, expected 2x2"
    );
}

#[test]
fn coarsened_disturbance_moments() {
    // Double integrator, W̄ = (0, 0, c, 0), velocity variance q on vx:
    // Σ_{i<n} A^i W̄ = (c dt n(n−1)/2, 0, n c, 0).
    let sys = double_integrator_2d(0.1).unwrap();
    let (c, q, n) = (0.3, 0.01, 4usize);
    let mut cov = DMatrix::zeros(4, 4);
    cov[(2, 2)] = q;
    let mut mean = DVector::zeros(4);
    mean[2] = c;
    let d = Disturbance::new(mean, cov.clone(), NoiseModel::StudentT { nu: 4.0 }).unwrap();
    let agg = d.coarsen(&sys, n).unwrap();
    let nf = n as f64;
    assert!((agg.mean()[0] - c * 0.1 * nf * (nf - 1.0) / 2.0).abs() < 1e-15);
    assert!((agg.mean()[2] - nf * c).abs() < 1e-15);
    assert_eq!(agg.mean()[1], 0.0);
    assert!(max_diff(agg.cov(), &sys.prediction_covariance(&cov, 0, n).unwrap()) < 1e-18);
    assert_eq!(*agg.model(), NoiseModel::StudentT { nu: 4.0 });
    assert!(d.coarsen(&sys, 0).is_err());
    // Sum of n fine Gaussian draws through A matches the coarse moments (Monte Carlo).
    let g = Disturbance::new(d.mean().clone(), cov, NoiseModel::Gaussian).unwrap();
    let mut s = g.sampler(8).unwrap();
    let xs: Vec<_> = (0..N)
        .map(|_| {
            let mut acc = DVector::zeros(4);
            for _ in 0..n {
                acc = sys.a_at(0) * acc + s.sample();
            }
            acc
        })
        .collect();
    let agg_g = g.coarsen(&sys, n).unwrap();
    assert_mean(&xs, agg_g.mean(), agg_g.cov(), 5.0);
    assert_cov(&xs, agg_g.cov(), 3.0, 5.0);
}
