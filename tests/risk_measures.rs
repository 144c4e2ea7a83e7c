//! Risk measures of Section II: hand-computed empirical values, the normal quantile
//! against published values, Gaussian closed forms against Monte Carlo and against a
//! brute-force minimisation of the definitions, the coherence axioms, VaR's failure of
//! subadditivity, law invariance and input validation.

mod risk_support;
use risk_support::Variates;
use riskstl::risk::gaussian::{self, normal_cdf, normal_quantile};
use riskstl::risk::{RiskError, RiskMeasure};

fn close(a: f64, b: f64, tol: f64) -> bool {
    (a - b).abs() <= tol
}

#[test]
fn normal_quantile_matches_published_values() {
    // Reference values from standard tables (e.g. Abramowitz & Stegun / R's qnorm).
    let table = [
        (0.5, 0.0),
        (0.9, 1.281_551_565_544_600_4),
        (0.95, 1.644_853_626_951_472_2),
        (0.975, 1.959_963_984_540_054),
        (0.99, 2.326_347_874_040_840_8),
        (0.999, 3.090_232_306_167_813_5),
        (1e-10, -6.361_340_902_404_056),
    ];
    for (p, z) in table {
        let q = normal_quantile(p);
        assert!(close(q, z, 1e-12 * (1.0 + z.abs())), "p = {p}: {q} vs {z}");
        // (1 - p is rounded; for p = 1e-10 that alone moves the quantile by ~2e-7.)
        assert!(close(normal_quantile(1.0 - p), -z, 1e-6), "symmetry at {p}");
    }
    for i in 1..1000 {
        let p = i as f64 / 1000.0;
        assert!(
            close(normal_cdf(normal_quantile(p)), p, 1e-15),
            "round trip {p}"
        );
    }
    assert_eq!(normal_quantile(0.0), f64::NEG_INFINITY);
    assert!(normal_quantile(1.5).is_nan());
}

#[test]
fn empirical_values_by_hand() {
    let x = [3.0, 1.0, 4.0, 2.0];
    let v = |m: RiskMeasure| m.from_samples(&x).unwrap();
    assert_eq!(v(RiskMeasure::Expectation), 2.5);
    assert_eq!(v(RiskMeasure::WorstCase), 4.0);
    // Population variance 1.25.
    assert!(close(
        v(RiskMeasure::MeanVariance { lambda: 2.0 }),
        5.0,
        1e-12
    ));
    // VaR_δ = inf{t : P(X <= t) >= 1 - δ}.
    assert_eq!(v(RiskMeasure::Var { delta: 0.25 }), 3.0);
    assert_eq!(v(RiskMeasure::Var { delta: 0.5 }), 2.0);
    assert_eq!(v(RiskMeasure::Var { delta: 0.2 }), 4.0);
    assert_eq!(v(RiskMeasure::Var { delta: 0.75 }), 1.0);
    assert_eq!(v(RiskMeasure::Var { delta: 1.0 }), f64::NEG_INFINITY);
    // CVaR: mean of the upper tail, with the fractional atom: t + E[X - t]+ / δ at t = 3.
    assert!(close(v(RiskMeasure::Cvar { delta: 0.5 }), 3.5, 1e-12));
    assert!(close(v(RiskMeasure::Cvar { delta: 0.25 }), 4.0, 1e-12));
    assert!(close(v(RiskMeasure::Cvar { delta: 1.0 }), 2.5, 1e-12));
    assert!(close(
        v(RiskMeasure::Cvar { delta: 0.3 }),
        3.0 + 0.25 / 0.3,
        1e-12
    ));
    // DR-VaR from the sample moments: 2.5 + 3 * sqrt(1.25).
    assert!(close(
        v(RiskMeasure::DrVar { delta: 0.1 }),
        2.5 + 3.0 * 1.25f64.sqrt(),
        1e-12
    ));
    assert_eq!(
        v(RiskMeasure::DrVar { delta: 0.1 }),
        v(RiskMeasure::DrCvar { delta: 0.1 })
    );
}

#[test]
fn var_rank_survives_rounding_of_one_minus_delta() {
    // 1 − 0.7 = 0.30000000000000004 in binary: 10 (1 − δ) must still give rank 3.
    let x: Vec<f64> = (1..=10).map(f64::from).collect();
    for (delta, want) in [(0.7, 3.0), (0.3, 7.0), (0.1, 9.0), (0.9, 1.0), (0.05, 10.0)] {
        assert_eq!(
            RiskMeasure::Var { delta }.from_samples(&x).unwrap(),
            want,
            "δ = {delta}"
        );
    }
}

/// `min_z (ln(M(z)/δ))/z` on a dense log grid: an independent evaluation of EVaR.
fn evar_grid(log_mgf: impl Fn(f64) -> f64, delta: f64) -> f64 {
    let mut best = f64::INFINITY;
    for i in 0..=200_000 {
        let z = 10f64.powf(-4.0 + 8.0 * i as f64 / 200_000.0);
        best = best.min((log_mgf(z) - delta.ln()) / z);
    }
    best
}

#[test]
fn evar_matches_brute_force_minimisation() {
    // Two-point {0, 1} with probability 1/2 each, and a skewed 5-point sample.
    let cases: [&[f64]; 3] = [
        &[0.0, 1.0],
        &[0.0, 0.0, 0.0, 1.0, 10.0],
        &[-3.0, 2.0, 2.5, 7.0],
    ];
    for x in cases {
        for delta in [0.05, 0.1, 0.3, 0.7, 0.95] {
            let n = x.len() as f64;
            let lmgf = |z: f64| (x.iter().map(|&v| (z * v).exp()).sum::<f64>() / n).ln();
            let want = evar_grid(lmgf, delta).min(x.iter().copied().fold(f64::MIN, f64::max));
            let got = RiskMeasure::Evar { delta }.from_samples(x).unwrap();
            assert!(
                close(got, want, 1e-5 * (1.0 + want.abs())),
                "{x:?} δ={delta}: {got} vs {want}"
            );
            // CVaR <= EVaR <= max.
            let c = RiskMeasure::Cvar { delta }.from_samples(x).unwrap();
            assert!(c <= got + 1e-9 && got <= 10.0 + 1e-9);
        }
    }
    // EVaR_1 is the mean; a constant sample is its value.
    assert!(close(
        RiskMeasure::Evar { delta: 1.0 }
            .from_samples(&[1.0, 2.0])
            .unwrap(),
        1.5,
        1e-12
    ));
    assert_eq!(
        RiskMeasure::Evar { delta: 0.2 }
            .from_samples(&[4.0; 3])
            .unwrap(),
        4.0
    );
}

#[test]
fn evar_handles_extreme_scales() {
    // log-sum-exp stabilisation: huge values neither overflow nor lose the answer.
    let x: Vec<f64> = (0..100).map(|i| 1e6 * i as f64).collect();
    let e = RiskMeasure::Evar { delta: 0.1 }.from_samples(&x).unwrap();
    let c = RiskMeasure::Cvar { delta: 0.1 }.from_samples(&x).unwrap();
    assert!(e.is_finite() && e >= c - 1e-6 && e <= 99e6 + 1e-6, "{e}");
    let tiny: Vec<f64> = x.iter().map(|v| v * 1e-12).collect();
    let et = RiskMeasure::Evar { delta: 0.1 }
        .from_samples(&tiny)
        .unwrap();
    assert!(
        close(et, e * 1e-12, 1e-9 * e * 1e-12),
        "{et} vs {}",
        e * 1e-12
    );
}

#[test]
fn gaussian_evar_closed_form_is_the_definition() {
    for (mu, sigma, delta) in [(0.0, 1.0, 0.1), (2.0, 0.5, 0.01), (-1.0, 3.0, 0.6)] {
        let want = evar_grid(|z| z * mu + 0.5 * z * z * sigma * sigma, delta);
        let got = gaussian::evar(mu, sigma, delta).unwrap();
        assert!(
            close(got, want, 1e-6 * (1.0 + want.abs())),
            "{got} vs {want}"
        );
    }
}

/// Gaussian closed forms against Monte Carlo with N = 200 000 draws of N(1, 2²)
/// (seed 7). Tolerances are about 5 standard errors: VaR_0.1 s.e. ≈ 2·√(0.09/N)/φ(1.28)
/// ≈ 0.0077; CVaR s.e. ≈ 0.01; EVaR via the MGF at z ≈ 1.07 ≈ 0.02.
#[test]
fn gaussian_closed_forms_match_monte_carlo() {
    let (mu, sigma, n) = (1.0, 2.0, 200_000);
    let mut v = Variates::new(7);
    let x: Vec<f64> = (0..n).map(|_| mu + sigma * v.normal()).collect();
    for delta in [0.05, 0.1, 0.3] {
        let mc = |m: RiskMeasure| m.from_samples(&x).unwrap();
        let var = gaussian::var(mu, sigma, delta).unwrap();
        let cvar = gaussian::cvar(mu, sigma, delta).unwrap();
        let evar = gaussian::evar(mu, sigma, delta).unwrap();
        let dr = gaussian::dr_var(mu, sigma, delta).unwrap();
        assert!(
            close(mc(RiskMeasure::Var { delta }), var, 0.05),
            "VaR δ={delta}"
        );
        assert!(
            close(mc(RiskMeasure::Cvar { delta }), cvar, 0.06),
            "CVaR δ={delta}"
        );
        assert!(
            close(mc(RiskMeasure::Evar { delta }), evar, 0.1),
            "EVaR δ={delta}"
        );
        assert!(
            close(mc(RiskMeasure::DrVar { delta }), dr, 0.06),
            "DR-VaR δ={delta}"
        );
        // The known ordering VaR <= CVaR <= EVaR and CVaR <= DR-CVaR = DR-VaR.
        assert!(var <= cvar && cvar <= evar && cvar <= dr);
    }
    assert!(close(
        RiskMeasure::Expectation.from_samples(&x).unwrap(),
        mu,
        0.03
    ));
    let mv = RiskMeasure::MeanVariance { lambda: 0.5 }
        .from_samples(&x)
        .unwrap();
    assert!(close(mv, mu + 0.5 * sigma * sigma, 0.05));
}

fn random_sample(v: &mut Variates, n: usize) -> Vec<f64> {
    // A mixture with heavy-ish right tail so the tails matter.
    (0..n)
        .map(|_| {
            let z = v.normal();
            if v.uniform() < 0.2 {
                3.0 * z.abs() + 1.0
            } else {
                z
            }
        })
        .collect()
}

fn coherent_measures() -> Vec<RiskMeasure> {
    vec![
        RiskMeasure::Expectation,
        RiskMeasure::WorstCase,
        RiskMeasure::Cvar { delta: 0.1 },
        RiskMeasure::Cvar { delta: 0.37 },
        RiskMeasure::Evar { delta: 0.1 },
        RiskMeasure::Evar { delta: 0.5 },
    ]
}

#[test]
fn coherence_axioms_hold_on_random_samples() {
    let mut v = Variates::new(11);
    for case in 0..40 {
        let n = 5 + case * 7;
        let x1 = random_sample(&mut v, n);
        let x2 = random_sample(&mut v, n);
        let bigger: Vec<f64> = x1.iter().map(|&a| a + v.uniform().powi(3)).collect();
        let c = 4.0 * v.normal();
        let beta = 3.0 * v.uniform();
        for m in coherent_measures() {
            let r = |x: &[f64]| m.from_samples(x).unwrap();
            let tol = 1e-7 * (1.0 + r(&x1).abs() + r(&x2).abs());
            assert!(r(&x1) <= r(&bigger) + tol, "monotonicity {m:?}");
            let shifted: Vec<f64> = x1.iter().map(|a| a + c).collect();
            assert!(close(r(&shifted), r(&x1) + c, tol), "translation {m:?}");
            let scaled: Vec<f64> = x1.iter().map(|a| a * beta).collect();
            assert!(
                close(r(&scaled), beta * r(&x1), tol * (1.0 + beta)),
                "homogeneity {m:?}"
            );
            let sum: Vec<f64> = x1.iter().zip(&x2).map(|(a, b)| a + b).collect();
            assert!(r(&sum) <= r(&x1) + r(&x2) + tol, "subadditivity {m:?}");
        }
    }
}

#[test]
fn var_is_not_subadditive() {
    // 100 equally likely outcomes; X1 loses 1 on outcomes 0..4, X2 on 4..8 (4 % each).
    let x1: Vec<f64> = (0..100).map(|i| if i < 4 { 1.0 } else { 0.0 }).collect();
    let x2: Vec<f64> = (0..100)
        .map(|i| if (4..8).contains(&i) { 1.0 } else { 0.0 })
        .collect();
    let sum: Vec<f64> = x1.iter().zip(&x2).map(|(a, b)| a + b).collect();
    let var = RiskMeasure::Var { delta: 0.05 };
    // P(X_i <= 0) = 0.96 >= 0.95, but P(X1 + X2 <= 0) = 0.92 < 0.95.
    assert_eq!(var.from_samples(&x1).unwrap(), 0.0);
    assert_eq!(var.from_samples(&x2).unwrap(), 0.0);
    assert_eq!(var.from_samples(&sum).unwrap(), 1.0);
}

#[test]
fn law_invariance_under_permutation() {
    let mut v = Variates::new(5);
    let x = random_sample(&mut v, 257);
    let mut perm = x.clone();
    for i in (1..perm.len()).rev() {
        perm.swap(i, v.index(i + 1));
    }
    assert_ne!(perm, x);
    let mut all = coherent_measures();
    all.extend([
        RiskMeasure::Var { delta: 0.1 },
        RiskMeasure::MeanVariance { lambda: 1.0 },
        RiskMeasure::DrVar { delta: 0.2 },
    ]);
    for m in all {
        let (a, b) = (m.from_samples(&x).unwrap(), m.from_samples(&perm).unwrap());
        assert!(close(a, b, 1e-12 * (1.0 + a.abs())), "{m:?}: {a} vs {b}");
    }
}

/// The two-point law −σ/Δ w.p. 1 − δ, σΔ w.p. δ (mean 0, variance σ² = 1) has CVaR_δ = Δ,
/// so DR-CVaR over the mean–variance set is at least DR-VaR = Δ: the two are equal.
#[test]
fn two_point_law_attains_dr_cvar() {
    let big_delta = 3.0; // δ = 0.1
    let mut x = vec![-1.0 / big_delta; 9];
    x.push(big_delta);
    let (m, v) = (RiskMeasure::Expectation.from_samples(&x).unwrap(), {
        let mv = RiskMeasure::MeanVariance { lambda: 1.0 }
            .from_samples(&x)
            .unwrap();
        mv - RiskMeasure::Expectation.from_samples(&x).unwrap()
    });
    assert!(close(m, 0.0, 1e-12) && close(v, 1.0, 1e-12));
    let cvar = RiskMeasure::Cvar { delta: 0.1 }.from_samples(&x).unwrap();
    assert!(close(
        cvar,
        gaussian::dr_cvar(0.0, 1.0, 0.1).unwrap(),
        1e-12
    ));
    assert!(close(cvar, gaussian::dr_var(0.0, 1.0, 0.1).unwrap(), 1e-12));
}

#[test]
fn invalid_parameters_are_errors() {
    let x = [1.0, 2.0];
    for d in [0.0, -0.1, 1.5, f64::NAN] {
        for m in [
            RiskMeasure::Var { delta: d },
            RiskMeasure::Cvar { delta: d },
            RiskMeasure::Evar { delta: d },
            RiskMeasure::DrVar { delta: d },
        ] {
            assert!(
                matches!(m.from_samples(&x), Err(RiskError::Delta(_))),
                "{m:?}"
            );
        }
        assert!(matches!(
            gaussian::var(0.0, 1.0, d),
            Err(RiskError::Delta(_))
        ));
    }
    for l in [0.0, -1.0, f64::INFINITY] {
        let m = RiskMeasure::MeanVariance { lambda: l };
        assert!(matches!(m.from_samples(&x), Err(RiskError::Invalid(_))));
    }
    assert!(RiskMeasure::Expectation.from_samples(&[]).is_err());
    assert!(RiskMeasure::Expectation
        .from_samples(&[1.0, f64::NAN])
        .is_err());
    assert!(gaussian::cvar(0.0, -1.0, 0.1).is_err());
}
