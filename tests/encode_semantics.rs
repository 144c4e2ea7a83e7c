//! With every state fixed to a trace, the satisfy encoding is feasible exactly when the
//! trace satisfies the formula, and the robustness encoding's optimum is the robustness
//! (checked against a naive evaluator of the paper's semantics and a tiny branch and
//! bound over Clarabel LPs, both in `encode_support`).

mod encode_support;

use encode_support::{integrator, len, rho, sat, solve_milp, Gen, Outcome};
use riskstl::milp::encode::{
    encode, DisjunctionEncoding, EncodeMode, EncodeSettings, HorizonProblem, StlCost, StlMilp,
};
use riskstl::milp::MilpError;
use riskstl::stl::{robustness, satisfied, Formula, Trace};

/// The crate's evaluator on the same trace, checked against the naive one; returns
/// `(satisfied, robustness)`.
fn reference(f: &Formula, tr: &[Vec<f64>]) -> (bool, f64) {
    let names: Vec<String> = (0..tr[0].len()).map(|i| format!("x{i}")).collect();
    let trace = Trace::from_rows(names, tr).unwrap();
    let (b, r) = (
        satisfied(f, &trace, 0).unwrap(),
        robustness(f, &trace, 0).unwrap(),
    );
    assert_eq!(b, sat(f, tr, 0), "stl::satisfied vs naive on {f:?}");
    let naive = rho(f, tr, 0);
    assert!(
        r == naive || (r - naive).abs() < 1e-12,
        "stl::robustness {r} vs naive {naive}"
    );
    (b, r)
}

/// How the trace is imposed.
#[derive(Clone, Copy, Debug)]
enum Fix {
    /// `past` = the whole trace: every predicate is folded to a constant.
    Past,
    /// `past` = the first state only; the later states are pinned through their
    /// variable bounds, so every predicate goes through the big-M / hull rows.
    Pinned,
}

fn build(
    f: &Formula,
    tr: &[Vec<f64>],
    fix: Fix,
    settings: &EncodeSettings,
) -> Result<StlMilp, MilpError> {
    let n = tr[0].len();
    let sys = integrator(n, (-5.0, 5.0), (-10.0, 10.0));
    let past: Vec<Vec<f64>> = match fix {
        Fix::Past => tr.to_vec(),
        Fix::Pinned => tr[..1].to_vec(),
    };
    let p = HorizonProblem {
        formula: f,
        system: &sys,
        past: &past,
        horizon: tr.len() - 1,
        offset: None,
    };
    let mut m = encode(&p, &StlCost::default(), settings)?;
    for (t, row) in m.state_vars.clone().iter().enumerate() {
        for (i, &v) in row.iter().enumerate() {
            m.problem.vars[v].lower = tr[t][i];
            m.problem.vars[v].upper = tr[t][i];
        }
    }
    Ok(m)
}

fn settings(disjunction: DisjunctionEncoding, mode: EncodeMode, neg: bool) -> EncodeSettings {
    EncodeSettings {
        disjunction,
        mode,
        allow_negative_robustness: neg,
    }
}

/// Random (formula, trace) pairs; the trace is `len(φ) + extra` long.
fn cases(seed: u64, count: usize) -> Vec<(Formula, Vec<Vec<f64>>)> {
    let mut g = Gen::new(seed, 2);
    (0..count)
        .map(|k| {
            let f = g.formula(3);
            let extra = k % 3;
            let tr = g.trace(len(&f) + 1 + extra);
            (f, tr)
        })
        .collect()
}

fn check_satisfy(seed: u64, fix: Fix, enc: DisjunctionEncoding) {
    let mut n_sat = 0;
    for (k, (f, tr)) in cases(seed, 60).iter().enumerate() {
        let m = build(f, tr, fix, &settings(enc, EncodeMode::Satisfy, false)).unwrap();
        let feasible = matches!(solve_milp(&m.problem), Outcome::Optimal(..));
        let truth = reference(f, tr).0;
        n_sat += truth as usize;
        assert_eq!(
            feasible,
            truth,
            "case {k}: {f:?}\ntrace {tr:?}\nrho {}",
            rho(f, tr, 0)
        );
        // The warm start of the trace itself is feasible exactly when it satisfies φ.
        let inputs: Vec<Vec<f64>> = (m.t0..tr.len() - 1)
            .map(|t| tr[t + 1].iter().zip(&tr[t]).map(|(a, b)| a - b).collect())
            .collect();
        let ws = m.warm_start(tr, &inputs);
        if matches!(fix, Fix::Pinned) {
            assert_eq!(ws.is_some(), truth, "case {k}: warm start");
            if let Some(x) = ws {
                assert!(m.problem.max_violation(&x) <= 1e-6);
                assert_eq!(m.states(&x), *tr);
                assert_eq!(m.inputs(&x), inputs);
            }
        }
    }
    // The generator must produce both outcomes, or the test says little.
    assert!(n_sat > 5 && n_sat < 55, "satisfied {n_sat} of 60");
}

#[test]
fn satisfy_folded_past_matches_semantics() {
    check_satisfy(1, Fix::Past, DisjunctionEncoding::BigM);
}

#[test]
fn satisfy_bigm_matches_semantics() {
    check_satisfy(2, Fix::Pinned, DisjunctionEncoding::BigM);
}

#[test]
fn satisfy_hull_matches_semantics() {
    check_satisfy(3, Fix::Pinned, DisjunctionEncoding::ConvexHull);
}

#[test]
fn satisfy_trajectory_hull_matches_semantics() {
    check_satisfy(8, Fix::Pinned, DisjunctionEncoding::TrajectoryHull);
}

fn check_robustness(seed: u64, fix: Fix, neg: bool) {
    let mut checked = 0;
    for (k, (f, tr)) in cases(seed, 50).iter().enumerate() {
        let expect = reference(f, tr).1;
        if !expect.is_finite() {
            continue; // ⊤ / ⊥ decide the formula: robustness ±inf
        }
        let mode = EncodeMode::Robustness { weight: 1.0 };
        let m = build(f, tr, fix, &settings(DisjunctionEncoding::BigM, mode, neg)).unwrap();
        let r = m.robustness_var.unwrap();
        if m.problem.n_integer() > 20 {
            continue; // keep the test's naive branch and bound fast
        }
        checked += 1;
        // The warm start of the trace sets r = ρ: feasible exactly when r may be ρ.
        if matches!(fix, Fix::Pinned) {
            let inputs: Vec<Vec<f64>> = (0..tr.len() - 1)
                .map(|t| tr[t + 1].iter().zip(&tr[t]).map(|(a, b)| a - b).collect())
                .collect();
            let ws = m.warm_start(tr, &inputs);
            assert_eq!(ws.is_some(), neg || expect >= 0.0, "case {k}: warm start");
            if let Some(w) = ws {
                assert!((m.problem.objective_value(&w) + expect).abs() < 1e-9);
            }
        }
        match solve_milp(&m.problem) {
            Outcome::Optimal(obj, x) => {
                assert!(neg || expect >= 0.0, "case {k}: feasible but rho {expect}");
                assert!(
                    (x[r] - expect).abs() < 1e-5,
                    "case {k}: r {} rho {expect}\n{f:?}",
                    x[r]
                );
                assert!((obj + expect).abs() < 1e-5);
            }
            Outcome::Infeasible => {
                assert!(
                    !neg && expect < 0.0,
                    "case {k}: infeasible, rho {expect}\n{f:?}"
                )
            }
        }
    }
    assert!(checked >= 30, "only {checked} cases checked");
}

#[test]
fn robustness_bigm_optimum_is_robustness() {
    check_robustness(4, Fix::Pinned, true);
}

#[test]
fn robustness_nonnegative_is_infeasible_when_violated() {
    check_robustness(5, Fix::Pinned, false);
}

#[test]
fn robustness_folded_past() {
    check_robustness(6, Fix::Past, true);
}

/// Many shallow until/release formulas, where off-by-one errors at the window ends
/// (is φ required at t' itself? does the window include t + b?) show up.
#[test]
fn until_release_edges() {
    let mut g = Gen::new(7, 1);
    let mut n_sat = 0;
    for k in 0..120 {
        let iv = g.interval();
        let (l, r) = (g.formula(1), g.formula(1));
        let f = if k % 2 == 0 {
            Formula::Until(iv, Box::new(l), Box::new(r))
        } else {
            Formula::Release(iv, Box::new(l), Box::new(r))
        };
        let tr = g.trace(len(&f) + 1);
        let (truth, expect) = reference(&f, &tr);
        n_sat += truth as usize;
        for enc in [
            DisjunctionEncoding::BigM,
            DisjunctionEncoding::ConvexHull,
            DisjunctionEncoding::TrajectoryHull,
        ] {
            let m = build(
                &f,
                &tr,
                Fix::Pinned,
                &settings(enc, EncodeMode::Satisfy, false),
            )
            .unwrap();
            let feasible = matches!(solve_milp(&m.problem), Outcome::Optimal(..));
            assert_eq!(feasible, truth, "case {k}: {f:?}\ntrace {tr:?}");
        }
        let mode = EncodeMode::Robustness { weight: 1.0 };
        let m = build(
            &f,
            &tr,
            Fix::Pinned,
            &settings(DisjunctionEncoding::BigM, mode, true),
        )
        .unwrap();
        if expect == f64::INFINITY {
            continue; // decided true: r unbounded
        }
        match solve_milp(&m.problem) {
            Outcome::Optimal(obj, _) => {
                assert!((obj + expect).abs() < 1e-5, "case {k}: {obj} vs {expect}")
            }
            Outcome::Infeasible => assert_eq!(expect, f64::NEG_INFINITY, "case {k}"),
        }
    }
    assert!(n_sat > 12 && n_sat < 108, "satisfied {n_sat} of 120");
}
