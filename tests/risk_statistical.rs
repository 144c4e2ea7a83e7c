//! Statistical verification of the tightening on a 2-D double integrator
//! (state px, py, vx, vy; dt = 0.1; noise on the velocities only, variance 0.005, with a
//! non-zero mean), all with fixed seeds:
//!
//! * every tightened predicate, with the nominal state placed exactly on its tightened
//!   boundary, is violated (`α(X_k) ≤ 0`, the event bounded by eq. rho_minus_as_inf) with
//!   frequency ≤ δ under Gaussian and Student-t (ν = 3) noise (N = 12 000 runs);
//! * for the worst-case distribution of the moment set (a two-point law of the scalar
//!   projection, completed by independent Gaussian directions so the stacked disturbance
//!   keeps its mean and covariance) the frequency is δ within a 4σ binomial interval
//!   (confidence > 0.9999);
//! * the Gaussian VaR margin and the empirical margin give frequency ≈ δ under Gaussian
//!   noise (4σ interval, the empirical one widened by its own sampling error);
//! * Definition 1 risks from sampled runs agree with the closed forms.

mod risk_support;
use nalgebra::{DMatrix, DVector};
use risk_support::Variates;
use riskstl::risk::semantics::{risk_of_violation, risk_of_violation_moments, StateMoments};
use riskstl::risk::{tighten, RiskMeasure, TighteningMethod, TighteningSettings};
use riskstl::stl::{Formula, Interval, Predicate, Trace};
use riskstl::system::{psd_factor, Disturbance, LinearSystem, NoiseModel};

const DT: f64 = 0.1;
const H: usize = 10;
const RUNS: usize = 12_000;

fn system() -> LinearSystem {
    let mut a = DMatrix::<f64>::identity(4, 4);
    a[(0, 2)] = DT;
    a[(1, 3)] = DT;
    let mut b = DMatrix::<f64>::zeros(4, 2);
    b[(0, 0)] = 0.5 * DT * DT;
    b[(1, 1)] = 0.5 * DT * DT;
    b[(2, 0)] = DT;
    b[(3, 1)] = DT;
    let variables = ["px", "py", "vx", "vy"].map(String::from).to_vec();
    LinearSystem::new(variables, vec!["ax".into(), "ay".into()], a, b, DT).expect("valid")
}

fn disturbance(model: NoiseModel) -> Disturbance {
    Disturbance::new(
        DVector::from_vec(vec![0.0, 0.0, 0.002, -0.001]),
        DMatrix::from_diagonal(&DVector::from_vec(vec![0.0, 0.0, 0.005, 0.005])),
        model,
    )
    .expect("valid")
}

fn pred(coeffs: &[(usize, f64)], constant: f64, delta: Option<f64>) -> Predicate {
    Predicate {
        coeffs: coeffs.to_vec(),
        constant,
        margin: vec![],
        delta,
        origin: None,
    }
}

/// G[0,10] (π_a ∧ ¬π_b) ∧ F[5,10] π_c with π_c carrying its own δ = 0.05.
fn formula() -> Formula {
    let pa = pred(&[(0, 1.0), (3, 0.5)], -1.0, None);
    let pb = pred(&[(1, 1.0)], -2.0, None);
    let pc = pred(&[(2, 1.0), (3, -1.0)], 0.0, Some(0.05));
    Formula::And(vec![
        Formula::Always(
            Interval { a: 0, b: H },
            Box::new(Formula::And(vec![Formula::Pred(pa), Formula::NotPred(pb)])),
        ),
        Formula::Eventually(Interval { a: 5, b: H }, Box::new(Formula::Pred(pc))),
    ])
}

/// The tightened predicates (walking the known shape of [`formula`]).
fn tightened_preds(f: &Formula) -> Vec<Predicate> {
    fn walk(f: &Formula, out: &mut Vec<Predicate>) {
        match f {
            Formula::Pred(p) => out.push(p.clone()),
            Formula::NotPred(_) => panic!("NotPred left after tightening"),
            Formula::And(cs) | Formula::Or(cs) => cs.iter().for_each(|c| walk(c, out)),
            Formula::Always(_, g) | Formula::Eventually(_, g) => walk(g, out),
            _ => {}
        }
    }
    let mut out = Vec::new();
    walk(f, &mut out);
    out
}

/// Deterministic inputs, so that the nominal trajectory is not trivial.
fn input(t: usize) -> DVector<f64> {
    DVector::from_vec(vec![0.3 * (t as f64 * 0.7).sin(), -0.2])
}

/// Prediction errors `X_k − x̄_k`, k = 0..=H, for one run with the given disturbances;
/// the mean disturbance enters x̄ only.
fn errors(sys: &LinearSystem, w: &[DVector<f64>], wbar: &DVector<f64>) -> Vec<DVector<f64>> {
    let x0 = DVector::from_vec(vec![0.5, 1.0, 0.2, -0.1]);
    let (mut x, mut xbar) = (x0.clone(), x0);
    let mut out = vec![DVector::zeros(4)];
    for (t, wt) in w.iter().enumerate() {
        x = sys.try_step(t, &x, &input(t), wt).unwrap();
        xbar = sys.try_step(t, &xbar, &input(t), wbar).unwrap();
        out.push(&x - &xbar);
    }
    out
}

/// Violation frequency of each tightened predicate at each step k = 1..=H with the nominal
/// on the tightened boundary: `a'ᵀ(X_k − x̄_k) + m_k ≤ 0` (tolerance 1e-12); steps where
/// the projection has no noise (margin 0) are skipped.
fn frequencies(preds: &[Predicate], runs: &[Vec<DVector<f64>>]) -> Vec<(usize, usize, f64)> {
    let mut out = Vec::new();
    for (i, p) in preds.iter().enumerate() {
        let a = DVector::from_vec(p.dense(4));
        for k in 1..=H {
            let m = p.margin_at(k);
            if m.abs() < 1e-15 {
                continue; // σ = 0 here (e.g. py one step ahead): a deterministic constraint
            }
            let bad = runs.iter().filter(|e| a.dot(&e[k]) + m <= 1e-12).count();
            out.push((i, k, bad as f64 / runs.len() as f64));
        }
    }
    out
}

fn simulate(model: NoiseModel, seed: u64) -> Vec<Vec<DVector<f64>>> {
    let sys = system();
    let w = disturbance(model);
    let mut sampler = w.sampler(seed).unwrap();
    (0..RUNS)
        .map(|_| {
            let ws: Vec<DVector<f64>> = (0..H).map(|_| sampler.sample()).collect();
            errors(&sys, &ws, w.mean())
        })
        .collect()
}

fn deltas() -> [f64; 3] {
    [0.1, 0.1, 0.05]
}

fn binomial_sd(delta: f64, n: f64) -> f64 {
    (delta * (1.0 - delta) / n).sqrt()
}

#[test]
fn dr_var_tightening_is_safe_for_gaussian_and_student_t() {
    let sys = system();
    for (model, seed) in [
        (NoiseModel::Gaussian, 1),
        (NoiseModel::StudentT { nu: 3.0 }, 2),
    ] {
        let w = disturbance(model.clone());
        let out = tighten(&formula(), &sys, &w, &TighteningSettings::default(), 0).unwrap();
        let preds = tightened_preds(&out.formula);
        assert_eq!(preds.len(), 3);
        let runs = simulate(model.clone(), seed);
        let fr = frequencies(&preds, &runs);
        let worst = fr.iter().map(|f| f.2).fold(0.0, f64::max);
        eprintln!("DR-VaR under {model:?}: largest violation frequency {worst}");
        for (i, k, freq) in fr {
            assert!(
                freq <= deltas()[i],
                "{model:?}: predicate {i} step {k}: {freq}"
            );
        }
    }
}

#[test]
fn gaussian_and_empirical_margins_are_tight_under_gaussian_noise() {
    let sys = system();
    let w = disturbance(NoiseModel::Gaussian);
    let runs = simulate(NoiseModel::Gaussian, 9);
    let margin_samples = 10_000.0;
    for method in [TighteningMethod::GaussVar, TighteningMethod::Empirical] {
        let s = TighteningSettings {
            method: method.clone(),
            seed: 4,
            samples: 10_000,
            ..Default::default()
        };
        let out = tighten(&formula(), &sys, &w, &s, 0).unwrap();
        let preds = tightened_preds(&out.formula);
        let fr = frequencies(&preds, &runs);
        eprintln!(
            "{method:?}: frequencies {:?}",
            fr.iter().map(|f| f.2).collect::<Vec<_>>()
        );
        for (i, k, freq) in fr {
            let d = deltas()[i];
            let mut sd = binomial_sd(d, RUNS as f64);
            if method == TighteningMethod::Empirical {
                sd = (sd * sd + binomial_sd(d, margin_samples).powi(2)).sqrt();
            }
            assert!(
                (freq - d).abs() <= 4.0 * sd,
                "{method:?} predicate {i} step {k}: {freq} vs {d}"
            );
        }
    }
}

/// The worst case of the moment set for the projection `a'ᵀ X̂_k`: the stacked disturbance
/// `W_{0:k−1} = W̄ + S (u s + (I − u uᵀ) z)` with `S Sᵀ = Σ_{W_{0:k−1}}`,
/// (`S` block-diagonal with blocks `S₁`, `S₁ S₁ᵀ = Σ_W`, `S₁` of full column rank),
/// `u = Sᵀ Lᵀ a' / ‖Sᵀ Lᵀ a'‖`, `z` standard normal and `s` two-point
/// (`−Δ` with probability δ, `1/Δ` otherwise: mean 0, variance 1). It has the mean and
/// covariance of the ambiguity set and `a'ᵀ X̂_k = ‖Sᵀ Lᵀ a'‖ s`, which reaches the margin
/// `Δ σ` with probability exactly δ.
#[test]
fn worst_case_distribution_attains_the_dr_var_bound() {
    let sys = system();
    let w = disturbance(NoiseModel::Gaussian);
    let out = tighten(&formula(), &sys, &w, &TighteningSettings::default(), 0).unwrap();
    let preds = tightened_preds(&out.formula);
    let s1 = psd_factor(w.cov()).unwrap(); // 4 × r, r = rank Σ_W
    let r = s1.ncols();
    let a_mat = &sys.a_matrices()[0];
    let mut v = Variates::new(77);
    for (i, k) in [(0usize, 10usize), (1, 4), (2, 7), (0, 1)] {
        let p = &preds[i];
        let delta = deltas()[i];
        let big_delta = ((1.0 - delta) / delta).sqrt();
        let a = DVector::from_vec(p.dense(4));
        // g = Sᵀ Lᵀ a' block by block: block j is S₁ᵀ (A^{k−1−j})ᵀ a'.
        let mut g = DVector::zeros(r * k);
        for j in 0..k {
            let mut blk = a.clone();
            for _ in 0..(k - 1 - j) {
                blk = a_mat.transpose() * blk;
            }
            g.rows_mut(r * j, r).copy_from(&(s1.transpose() * blk));
        }
        let u = &g / g.norm();
        let mut bad = 0usize;
        for _ in 0..RUNS {
            let s = if v.uniform() < delta {
                -big_delta
            } else {
                1.0 / big_delta
            };
            let z = DVector::from_fn(r * k, |_, _| v.normal());
            let xi = &u * s + (&z - &u * u.dot(&z));
            let ws: Vec<DVector<f64>> =
                (0..k).map(|j| w.mean() + &s1 * xi.rows(r * j, r)).collect();
            let e = errors(&sys, &ws, w.mean());
            if a.dot(&e[k]) + p.margin_at(k) <= 1e-9 * g.norm() {
                bad += 1;
            }
        }
        let freq = bad as f64 / RUNS as f64;
        eprintln!("worst case: predicate {i} step {k}: frequency {freq} (δ = {delta})");
        let sd = binomial_sd(delta, RUNS as f64);
        assert!(
            (freq - delta).abs() <= 4.0 * sd,
            "predicate {i} step {k}: {freq} vs {delta}"
        );
    }
}

/// Definition 1 from 12 000 sampled Gaussian runs against the closed forms with the exact
/// moments `x̄_t`, `Σ_t`. Tolerance 0.025 ≈ 4.5 standard errors of a CVaR_0.1 estimate
/// (s.e. ≈ 0.0176 σ at N = 12 000) at the largest σ of the formula's atoms (≈ 0.32).
#[test]
fn sampled_risk_agrees_with_closed_form() {
    let sys = system();
    let w = disturbance(NoiseModel::Gaussian);
    let x0 = DVector::from_vec(vec![0.5, 1.0, 0.2, -0.1]);
    // Exact moments by hand: x̄_{t+1} = A x̄ + B u + W̄, Σ_{t+1} = A Σ Aᵀ + Σ_W.
    let (mut means, mut covs) = (vec![x0.clone()], vec![DMatrix::zeros(4, 4)]);
    for t in 0..H {
        means.push(sys.try_step(t, &means[t], &input(t), w.mean()).unwrap());
        covs.push(&sys.a_matrices()[0] * &covs[t] * sys.a_matrices()[0].transpose() + w.cov());
    }
    let moments = StateMoments {
        means: means.clone(),
        covs,
    };
    let runs: Vec<Trace> = simulate(NoiseModel::Gaussian, 5)
        .iter()
        .map(|e| {
            let data = (0..=H)
                .flat_map(|t| (&means[t] + &e[t]).iter().copied().collect::<Vec<_>>())
                .collect();
            Trace::new(sys.variables().to_vec(), data).expect("finite rows")
        })
        .collect();
    let f = formula();
    for m in [
        RiskMeasure::Cvar { delta: 0.1 },
        RiskMeasure::Var { delta: 0.1 },
        RiskMeasure::Evar { delta: 0.3 },
        RiskMeasure::Expectation,
        RiskMeasure::DrVar { delta: 0.1 },
    ] {
        let sampled = risk_of_violation(&f, &runs, &m, 0).unwrap();
        let closed = risk_of_violation_moments(&f, &moments, &m, 0).unwrap();
        eprintln!(
            "{m:?}: sampled {} closed form {} ({:?})",
            sampled.value,
            closed.value,
            closed.atom.as_ref().map(|a| a.step)
        );
        assert!(
            (sampled.value - closed.value).abs() <= 0.025,
            "{m:?}: sampled {} vs closed form {}",
            sampled.value,
            closed.value
        );
    }
}
