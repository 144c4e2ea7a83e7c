//! Risk-layer timings: measures on 10⁵ samples, tightening a double-integrator formula
//! (DR-VaR and empirical margins), and Definition 1 on 2 000 sampled runs.
//! Run: `cargo bench --bench risk` (a few seconds).
use criterion::{criterion_group, criterion_main, Criterion};
use nalgebra::{DMatrix, DVector};
#[path = "../tests/risk_support/mod.rs"]
mod risk_support;
use risk_support::Variates;
use riskstl::risk::semantics::risk_of_violation;
use riskstl::risk::{tighten, RiskMeasure, TighteningMethod, TighteningSettings};
use riskstl::stl::{Formula, Interval, Predicate, Trace};
use riskstl::system::{Disturbance, LinearSystem, NoiseModel};
use std::hint::black_box;
use std::time::Duration;

fn double_integrator() -> (LinearSystem, Disturbance) {
    let dt = 0.1;
    let mut a = DMatrix::<f64>::identity(4, 4);
    a[(0, 2)] = dt;
    a[(1, 3)] = dt;
    let variables = ["px", "py", "vx", "vy"].map(String::from).to_vec();
    let sys = LinearSystem::new(variables, vec![], a, DMatrix::zeros(4, 0), dt).expect("valid");
    let w = Disturbance::new(
        DVector::zeros(4),
        DMatrix::from_diagonal(&DVector::from_vec(vec![0.0, 0.0, 0.005, 0.005])),
        NoiseModel::Gaussian,
    )
    .expect("valid");
    (sys, w)
}

fn pred(coeffs: &[(usize, f64)], constant: f64) -> Predicate {
    Predicate {
        coeffs: coeffs.to_vec(),
        constant,
        margin: vec![],
        delta: None,
        origin: None,
    }
}

/// G[0,50] (obstacle avoidance as a disjunction of four half-planes) ∧ F[30,50] goal.
fn formula() -> Formula {
    let avoid = Formula::Or(vec![
        Formula::NotPred(pred(&[(0, 1.0)], -1.0)),
        Formula::Pred(pred(&[(0, 1.0)], -2.0)),
        Formula::NotPred(pred(&[(1, 1.0)], -1.0)),
        Formula::Pred(pred(&[(1, 1.0)], -2.0)),
    ]);
    let goal = Formula::And(vec![
        Formula::Pred(pred(&[(0, 1.0)], -4.0)),
        Formula::Pred(pred(&[(1, 1.0)], -4.0)),
    ]);
    Formula::And(vec![
        Formula::Always(Interval { a: 0, b: 50 }, Box::new(avoid)),
        Formula::Eventually(Interval { a: 30, b: 50 }, Box::new(goal)),
    ])
}

fn bench(c: &mut Criterion) {
    let mut v = Variates::new(1);
    let x: Vec<f64> = (0..100_000).map(|_| v.normal()).collect();
    for m in [
        RiskMeasure::Cvar { delta: 0.1 },
        RiskMeasure::Evar { delta: 0.1 },
    ] {
        c.bench_function(&format!("{m:?} of 1e5 samples"), |b| {
            b.iter(|| m.from_samples(black_box(&x)).unwrap())
        });
    }
    let (sys, w) = double_integrator();
    let f = formula();
    c.bench_function("tighten dr-var, 6 predicates x 51 steps", |b| {
        b.iter(|| tighten(black_box(&f), &sys, &w, &TighteningSettings::default(), 0).unwrap())
    });
    let emp = TighteningSettings {
        method: TighteningMethod::Empirical,
        samples: 2_000,
        ..Default::default()
    };
    c.bench_function("tighten empirical (2000 samples)", |b| {
        b.iter(|| tighten(black_box(&f), &sys, &w, &emp, 0).unwrap())
    });
    let runs: Vec<Trace> = (0..2_000)
        .map(|_| {
            let data = (0..51 * 4).map(|_| 3.0 * v.uniform()).collect();
            Trace::new(sys.variables().to_vec(), data).expect("finite rows")
        })
        .collect();
    let m = RiskMeasure::Cvar { delta: 0.1 };
    c.bench_function("Definition 1 CVaR on 2000 runs x 51 steps", |b| {
        b.iter(|| risk_of_violation(black_box(&f), &runs, &m, 0).unwrap())
    });
}

criterion_group! {
    name = benches;
    config = Criterion::default()
        .sample_size(10)
        .warm_up_time(Duration::from_millis(300))
        .measurement_time(Duration::from_secs(1));
    targets = bench
}
criterion_main!(benches);
