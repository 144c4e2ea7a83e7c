//! Core logic under wasm32 (no facade), run in Node by wasm-bindgen-test-runner
//! (`scripts/test-web`): seeded disturbance samplers are reproducible and have the
//! moments they are scaled to; parsing and robustness give hand-computed values.
#![cfg(target_arch = "wasm32")]

use nalgebra::{DMatrix, DVector};
use riskstl::stl::{parse, robustness, satisfied, ParseOptions, Trace};
use riskstl::system::{Disturbance, NoiseModel};
use wasm_bindgen_test::*;

fn student_t() -> Disturbance {
    let cov = DMatrix::from_row_slice(2, 2, &[0.005, 0.0, 0.0, 0.02]);
    Disturbance::new(DVector::zeros(2), cov, NoiseModel::StudentT { nu: 3.0 }).unwrap()
}

#[wasm_bindgen_test]
fn same_seed_same_samples_different_seed_different_samples() {
    let d = student_t();
    let a = d.sampler(42).unwrap().samples(50);
    let b = d.sampler(42).unwrap().samples(50);
    let c = d.sampler(43).unwrap().samples(50);
    assert_eq!(a, b);
    assert_ne!(a, c);
}

#[wasm_bindgen_test]
fn gaussian_sample_moments_match_the_covariance() {
    // Gaussian, var 0.01 and 0.04: with n = 40000 the sample variance has a relative
    // standard error of sqrt(2/n) = 0.7%; allow 5%.
    let cov = DMatrix::from_row_slice(2, 2, &[0.01, 0.0, 0.0, 0.04]);
    let d = Disturbance::new(DVector::zeros(2), cov, NoiseModel::Gaussian).unwrap();
    let xs = d.sampler(7).unwrap().samples(40_000);
    let n = xs.len() as f64;
    for (i, var) in [(0usize, 0.01), (1, 0.04)] {
        let mean = xs.iter().map(|x| x[i]).sum::<f64>() / n;
        let v = xs
            .iter()
            .map(|x| (x[i] - mean) * (x[i] - mean))
            .sum::<f64>()
            / n;
        assert!(mean.abs() < 5.0 * (var / n).sqrt(), "mean {mean}");
        assert!((v / var - 1.0).abs() < 0.05, "variance {v} vs {var}");
    }
}

#[wasm_bindgen_test]
fn parse_and_robustness_by_hand() {
    let opts = ParseOptions {
        dt: 0.5,
        ..ParseOptions::default()
    };
    // F[0,1] at dt 0.5 is the window [t, t+2]; y - 2*x >= 1 on the rows below:
    // t=0: 0 - 0 - 1 = -1; t=1: 3 - 2 - 1 = 0; t=2: 5 - 2 - 1 = 2 -> max = 2.
    let spec = parse("F[0,1] y - 2*x >= 1", &opts).unwrap();
    assert_eq!(spec.formula.horizon(), 2);
    // Columns follow first appearance: y then x; rows (y, x) = (0,0), (3,1), (5,1).
    assert_eq!(spec.variables, vec!["y".to_string(), "x".to_string()]);
    let trace = Trace::new(spec.variables.clone(), vec![0.0, 0.0, 3.0, 1.0, 5.0, 1.0]).unwrap();
    assert_eq!(robustness(&spec.formula, &trace, 0).unwrap(), 2.0);
    assert!(satisfied(&spec.formula, &trace, 0).unwrap());
}
