//! Risk-tightened predicates (Definition 2, Corollary 1, Lemma 1): Example 1 of the paper
//! with hand-computed margins, the covariance against the explicit `‖Σ^{1/2} Lᵀ a‖` of
//! eq. (X_reform), time variation, saturation, the other margin kinds and the errors.
use nalgebra::{DMatrix, DVector};
use riskstl::risk::gaussian::normal_quantile;
use riskstl::risk::{tighten, RiskError, TighteningMethod, TighteningSettings};
use riskstl::stl::{parse, Formula, Interval, ParseOptions, Predicate};
use riskstl::system::{Disturbance, LinearSystem, NoiseModel, SystemError};

fn pred(coeffs: &[(usize, f64)], constant: f64, delta: Option<f64>) -> Predicate {
    Predicate {
        coeffs: coeffs.to_vec(),
        constant,
        margin: vec![],
        delta,
        origin: None,
    }
}

fn system(a: Vec<DMatrix<f64>>, names: &[&str], dt: f64) -> LinearSystem {
    let n = names.len();
    let variables = names.iter().map(|s| s.to_string()).collect();
    let b = vec![DMatrix::from_element(n, 1, 1.0)];
    LinearSystem::time_varying(variables, vec!["u".into()], a, b, dt).expect("valid")
}

fn scalar(a: f64) -> LinearSystem {
    system(vec![DMatrix::from_element(1, 1, a)], &["x"], 1.0)
}

fn noise(mean: Vec<f64>, cov: DMatrix<f64>) -> Disturbance {
    Disturbance::new(DVector::from_vec(mean), cov, NoiseModel::Gaussian).expect("valid")
}

fn until(a: usize, b: usize, l: Formula, r: Formula) -> Formula {
    Formula::Until(Interval { a, b }, Box::new(l), Box::new(r))
}

/// Example 1: φ = π₁ U[3,5] (π₂ ∧ ¬π₃) → π̄₁ U[3,5] (π̄₂ ∧ π̄₃) on
/// x⁺ = 0.5 x + u + w, Var w = 0.04, π₁ = {x − 1 ≥ 0}, π₂ = {2x + 0.5 ≥ 0},
/// π₃ = {−x + 3 ≥ 0} with its own δ = 0.2.
#[test]
fn example_1_of_the_paper() {
    let (p1, p2, p3) = (
        pred(&[(0, 1.0)], -1.0, None),
        pred(&[(0, 2.0)], 0.5, None),
        pred(&[(0, -1.0)], 3.0, Some(0.2)),
    );
    let phi = until(
        3,
        5,
        Formula::Pred(p1.clone()),
        Formula::And(vec![
            Formula::Pred(p2.clone()),
            Formula::NotPred(p3.clone()),
        ]),
    );
    let w = noise(vec![0.3], DMatrix::from_element(1, 1, 0.04));
    let out = tighten(&phi, &scalar(0.5), &w, &TighteningSettings::default(), 0).unwrap();
    // Σ_k by hand: Σ_1 = 0.04, Σ_{k+1} = 0.25 Σ_k + 0.04.
    let sig = [0.0, 0.04, 0.05, 0.0525, 0.053125, 0.053_281_25].map(f64::sqrt);
    // Δ(0.1) = 3, Δ(0.2) = 2; margins Δ |a| σ_k, and 0 at k = 0 (known state).
    let m1: Vec<f64> = sig.iter().map(|s| 3.0 * s).collect();
    let m2: Vec<f64> = sig.iter().map(|s| 3.0 * 2.0 * s).collect();
    let m3: Vec<f64> = sig.iter().map(|s| 2.0 * s).collect();
    let Formula::Until(i, l, r) = &out.formula else {
        panic!("structure changed: {:?}", out.formula)
    };
    assert_eq!(*i, Interval { a: 3, b: 5 });
    let Formula::Pred(q1) = l.as_ref() else {
        panic!("π̄₁ is not a predicate")
    };
    let Formula::And(cs) = r.as_ref() else {
        panic!("rhs is not a conjunction")
    };
    let [Formula::Pred(q2), Formula::Pred(q3)] = cs.as_slice() else {
        panic!("rhs children are not two predicates: {cs:?}")
    };
    // π̄₁, π̄₂ keep α (the − case); π̄₃ is {x − 3 − m ≥ 0} (the + case: α negated).
    assert_eq!((q1.coeffs.clone(), q1.constant), (p1.coeffs.clone(), -1.0));
    assert_eq!((q2.coeffs.clone(), q2.constant), (p2.coeffs.clone(), 0.5));
    assert_eq!((q3.coeffs.clone(), q3.constant), (vec![(0, 1.0)], -3.0));
    for (q, m) in [(q1, &m1), (q2, &m2), (q3, &m3)] {
        assert_eq!(q.margin.len(), 6);
        for (k, (got, want)) in q.margin.iter().zip(m.iter()).enumerate() {
            assert!((got - want).abs() < 1e-12, "step {k}: {got} vs {want}");
        }
    }
    // margins: 3 predicates × 6 steps, each as listed in the formula.
    assert_eq!(out.margins.len(), 18);
    assert!(out.margins.iter().all(|e| e.step <= 5));
    assert!((out.margins[6 + 4].margin - m2[4]).abs() < 1e-12);
}

/// Example 1 again, from text: the parser's NNF and `[delta = ..]` annotation give the
/// same tightened predicates and margins as the hand-built formula.
#[test]
fn example_1_from_text() {
    let text = "let p3 [delta = 0.2] = -x + 3 >= 0;
                (x - 1 >= 0) U[3, 5] ((2*x + 0.5 >= 0) & !p3)";
    let opts = ParseOptions {
        variables: Some(vec!["x".into()]),
        ..ParseOptions::default()
    };
    let parsed = parse(text, &opts).unwrap().formula.nnf();
    let hand = until(
        3,
        5,
        Formula::Pred(pred(&[(0, 1.0)], -1.0, None)),
        Formula::And(vec![
            Formula::Pred(pred(&[(0, 2.0)], 0.5, None)),
            Formula::NotPred(pred(&[(0, -1.0)], 3.0, Some(0.2))),
        ]),
    );
    let w = noise(vec![0.0], DMatrix::from_element(1, 1, 0.04));
    let s = TighteningSettings::default();
    let a = tighten(&parsed, &scalar(0.5), &w, &s, 0).unwrap();
    let b = tighten(&hand, &scalar(0.5), &w, &s, 0).unwrap();
    let strip = |m: &[riskstl::risk::MarginEntry]| -> Vec<(usize, f64)> {
        m.iter().map(|e| (e.step, e.margin)).collect()
    };
    assert_eq!(strip(&a.margins), strip(&b.margins));
    assert_eq!(a.margins[12].predicate, b.margins[12].predicate);
}

#[test]
fn known_state_offset_and_time_varying_a() {
    // A_0 = 1, A_1 = 2, A_t = 3 for t >= 2; start known at t0 = 1.
    let sys = system(
        [1.0, 2.0, 3.0]
            .iter()
            .map(|&a| DMatrix::from_element(1, 1, a))
            .collect(),
        &["x"],
        1.0,
    );
    let w = noise(vec![0.0], DMatrix::from_element(1, 1, 1.0));
    let phi = Formula::Always(
        Interval { a: 0, b: 2 },
        Box::new(Formula::Pred(pred(&[(0, 1.0)], 0.0, None))),
    );
    let out = tighten(&phi, &sys, &w, &TighteningSettings::default(), 1).unwrap();
    let Formula::Always(_, g) = &out.formula else {
        panic!()
    };
    let Formula::Pred(q) = g.as_ref() else {
        panic!()
    };
    // Steps 0, 1 known (margin 0); step 2: Σ = 1; step 3: Σ = A_2² + 1 = 10.
    let want = [0.0, 0.0, 3.0, 3.0 * 10f64.sqrt()];
    assert_eq!(q.margin.len(), 4);
    for (got, want) in q.margin.iter().zip(want) {
        assert!((got - want).abs() < 1e-12, "{got} vs {want}");
    }
    assert_eq!(
        out.margins.iter().map(|e| e.step).collect::<Vec<_>>(),
        vec![1, 2, 3]
    );
}

fn double_integrator(dt: f64) -> LinearSystem {
    let mut a = DMatrix::<f64>::identity(4, 4);
    a[(0, 2)] = dt;
    a[(1, 3)] = dt;
    system(vec![a], &["px", "py", "vx", "vy"], dt)
}

/// σ from the covariance recursion equals ‖Σ_{W_{0:k−1}}^{1/2} L_{k−1}ᵀ a‖ built
/// explicitly from eq. (X_reform) (L = [A^{k−1} … A I], block-diagonal Σ).
#[test]
fn margin_equals_lemma_1_norm_on_double_integrator() {
    let dt = 0.2;
    let sys = double_integrator(dt);
    let var = [0.001, 0.002, 0.005, 0.004];
    let cov = DMatrix::from_diagonal(&DVector::from_row_slice(&var));
    let w = noise(vec![0.0; 4], cov);
    let a = [(0, 1.0), (1, -0.5), (3, 2.0)];
    let phi = Formula::Eventually(
        Interval { a: 0, b: 7 },
        Box::new(Formula::Pred(pred(&a, 1.0, None))),
    );
    let settings = TighteningSettings {
        default_delta: 0.05,
        ..Default::default()
    };
    let out = tighten(&phi, &sys, &w, &settings, 0).unwrap();
    let Formula::Eventually(_, g) = &out.formula else {
        panic!()
    };
    let Formula::Pred(q) = g.as_ref() else {
        panic!()
    };
    let av = DVector::from_vec(vec![1.0, -0.5, 0.0, 2.0]);
    let big_delta = (0.95f64 / 0.05).sqrt();
    for k in 1..=7 {
        // L_{k-1}^T a stacked block by block: (A^{k-1-j})^T a for j = 0..k.
        let mut norm2 = 0.0;
        for j in 0..k {
            let mut blk = av.clone();
            for _ in 0..(k - 1 - j) {
                blk = sys.a_matrices()[0].transpose() * blk;
            }
            norm2 += (0..4).map(|i| var[i] * blk[i] * blk[i]).sum::<f64>();
        }
        let want = big_delta * norm2.sqrt();
        assert!(
            (q.margin[k] - want).abs() < 1e-12,
            "k = {k}: {} vs {want}",
            q.margin[k]
        );
    }
}

#[test]
fn saturation_and_other_margin_kinds() {
    let w = noise(vec![0.0], DMatrix::from_element(1, 1, 1.0));
    let phi = Formula::Always(
        Interval { a: 0, b: 4 },
        Box::new(Formula::NotPred(pred(&[(0, 1.0)], 0.0, None))),
    );
    let sys = scalar(1.0); // Σ_k = k
    let sat = TighteningSettings {
        saturate_after_steps: Some(2),
        ..Default::default()
    };
    let out = tighten(&phi, &sys, &w, &sat, 0).unwrap();
    let got: Vec<f64> = out.margins.iter().map(|e| e.margin).collect();
    let s2 = 3.0 * 2f64.sqrt();
    let want = [0.0, 3.0, s2, s2, s2];
    assert!(
        got.iter().zip(want).all(|(g, w)| (g - w).abs() < 1e-12),
        "{got:?}"
    );
    // Gaussian VaR: Φ⁻¹(0.9) = 1.2815515655446004; Gaussian CVaR: φ(Φ⁻¹(0.9))/0.1 =
    // 1.7549833193248685 (standard table values), times σ_k = √k.
    for (method, factor) in [
        (TighteningMethod::GaussVar, 1.281_551_565_544_600_4),
        (TighteningMethod::GaussCvar, 1.754_983_319_324_868_5),
    ] {
        let s = TighteningSettings {
            method,
            ..Default::default()
        };
        let out = tighten(&phi, &sys, &w, &s, 0).unwrap();
        for e in &out.margins {
            let want = factor * (e.step as f64).sqrt();
            assert!((e.margin - want).abs() < 1e-9, "{e:?} vs {want}");
        }
    }
}

/// Empirical margins from 40 000 simulated Gaussian sequences approach Φ⁻¹(1 − δ) σ_k;
/// the quantile's standard error is √(δ(1 − δ)/N)/φ(z) σ ≈ 0.0086 σ, tolerance 0.05 σ.
#[test]
fn empirical_margin_matches_gaussian_quantile_and_is_seeded() {
    let w = noise(vec![0.7], DMatrix::from_element(1, 1, 0.25));
    let phi = Formula::Always(
        Interval { a: 0, b: 3 },
        Box::new(Formula::Pred(pred(&[(0, 1.0)], 0.0, None))),
    );
    let sys = scalar(0.9);
    let s = TighteningSettings {
        method: TighteningMethod::Empirical,
        samples: 40_000,
        seed: 3,
        ..Default::default()
    };
    let out = tighten(&phi, &sys, &w, &s, 0).unwrap();
    let mut cov: f64 = 0.0;
    for e in &out.margins {
        let sigma = cov.sqrt();
        let want = normal_quantile(0.9) * sigma;
        assert!((e.margin - want).abs() <= 0.05 * sigma, "{e:?} vs {want}");
        cov = 0.81 * cov + 0.25;
    }
    assert_eq!(
        out,
        tighten(&phi, &sys, &w, &s, 0).unwrap(),
        "same seed, same margins"
    );
}

#[test]
fn bad_input_is_an_error() {
    let w = noise(vec![0.0], DMatrix::from_element(1, 1, 1.0));
    let p = Formula::Pred(pred(&[(0, 1.0)], 0.0, None));
    let sys = scalar(1.0);
    for d in [0.0, 1.0, -0.5, f64::NAN] {
        let s = TighteningSettings {
            default_delta: d,
            ..Default::default()
        };
        assert!(matches!(
            tighten(&p, &sys, &w, &s, 0),
            Err(RiskError::Delta(_))
        ));
        let own = Formula::Pred(pred(&[(0, 1.0)], 0.0, Some(d)));
        let r = tighten(&own, &sys, &w, &TighteningSettings::default(), 0);
        assert!(matches!(r, Err(RiskError::Delta(_))));
    }
    let s = TighteningSettings::default();
    let not = Formula::Not(Box::new(p.clone()));
    assert!(matches!(
        tighten(&not, &sys, &w, &s, 0),
        Err(RiskError::Invalid(_))
    ));
    let out_of_range = Formula::Pred(pred(&[(3, 1.0)], 0.0, None));
    assert!(tighten(&out_of_range, &sys, &w, &s, 0).is_err());
    let w2 = noise(vec![0.0, 0.0], DMatrix::identity(2, 2));
    assert!(tighten(&p, &sys, &w2, &s, 0).is_err());
    // a variance of -1 cannot even be built into a disturbance (private fields, issue 14)
    let not_psd = Disturbance::new(
        DVector::zeros(1),
        DMatrix::from_element(1, 1, -1.0),
        NoiseModel::Gaussian,
    );
    assert!(matches!(not_psd, Err(SystemError::NotPsd(_))));
    let long = Formula::Always(
        Interval {
            a: 0,
            b: 10_000_000,
        },
        Box::new(p.clone()),
    );
    assert!(tighten(&long, &sys, &w, &s, 0).is_err());
    let huge = Interval {
        a: 0,
        b: usize::MAX,
    };
    let nested = Formula::Always(
        huge,
        Box::new(Formula::Eventually(huge, Box::new(p.clone()))),
    );
    assert!(tighten(&nested, &sys, &w, &s, 0).is_err());
    let mut deep = p;
    for _ in 0..1000 {
        deep = Formula::And(vec![deep]);
    }
    assert!(tighten(&deep, &sys, &w, &s, 0).is_err());
}
