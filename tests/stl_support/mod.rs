//! Shared test helpers: a naive reference implementation of the semantics, written
//! directly from the paper's definitions (Section III), and random formulas/traces.
#![allow(dead_code)]

use proptest::prelude::*;
use riskstl::stl::{Formula, Interval, Predicate, Trace};

const INF: f64 = f64::INFINITY;

/// Robustness at absolute step `t`, straight from the min/max definitions.
pub fn naive_rob(f: &Formula, tr: &Trace, t: usize) -> f64 {
    match f {
        Formula::True => INF,
        Formula::False => -INF,
        Formula::Pred(p) => p.value(tr.row(t), t),
        Formula::NotPred(p) => -p.value(tr.row(t), t),
        Formula::Not(g) => -naive_rob(g, tr, t),
        Formula::And(v) => v.iter().map(|g| naive_rob(g, tr, t)).fold(INF, f64::min),
        Formula::Or(v) => v.iter().map(|g| naive_rob(g, tr, t)).fold(-INF, f64::max),
        Formula::Implies(a, b) => (-naive_rob(a, tr, t)).max(naive_rob(b, tr, t)),
        Formula::Eventually(iv, g) => (iv.a..=iv.b)
            .map(|i| naive_rob(g, tr, t + i))
            .fold(-INF, f64::max),
        Formula::Always(iv, g) => (iv.a..=iv.b)
            .map(|i| naive_rob(g, tr, t + i))
            .fold(INF, f64::min),
        Formula::Until(iv, a, b) => (iv.a..=iv.b)
            .map(|i| {
                let hold = (0..=i).map(|j| naive_rob(a, tr, t + j)).fold(INF, f64::min);
                naive_rob(b, tr, t + i).min(hold)
            })
            .fold(-INF, f64::max),
        Formula::Release(iv, a, b) => (iv.a..=iv.b)
            .map(|i| {
                let any = (0..=i)
                    .map(|j| naive_rob(a, tr, t + j))
                    .fold(-INF, f64::max);
                naive_rob(b, tr, t + i).max(any)
            })
            .fold(INF, f64::min),
    }
}

/// Boolean satisfaction at `t`, straight from the paper's quantifiers.
pub fn naive_sat(f: &Formula, tr: &Trace, t: usize) -> bool {
    let pred = |p: &Predicate| p.value(tr.row(t), t) >= 0.0;
    match f {
        Formula::True => true,
        Formula::False => false,
        Formula::Pred(p) => pred(p),
        Formula::NotPred(p) => !pred(p),
        Formula::Not(g) => !naive_sat(g, tr, t),
        Formula::And(v) => v.iter().all(|g| naive_sat(g, tr, t)),
        Formula::Or(v) => v.iter().any(|g| naive_sat(g, tr, t)),
        Formula::Implies(a, b) => !naive_sat(a, tr, t) || naive_sat(b, tr, t),
        Formula::Eventually(iv, g) => (t + iv.a..=t + iv.b).any(|s| naive_sat(g, tr, s)),
        Formula::Always(iv, g) => (t + iv.a..=t + iv.b).all(|s| naive_sat(g, tr, s)),
        // exists t' in [t+a, t+b]: psi at t' and phi at every t'' in [t, t']
        Formula::Until(iv, a, b) => (t + iv.a..=t + iv.b)
            .any(|s| naive_sat(b, tr, s) && (t..=s).all(|u| naive_sat(a, tr, u))),
        // for all t' in [t+a, t+b]: psi at t' or phi at some t'' in [t, t']
        Formula::Release(iv, a, b) => (t + iv.a..=t + iv.b)
            .all(|s| naive_sat(b, tr, s) || (t..=s).any(|u| naive_sat(a, tr, u))),
    }
}

/// A predicate `c0*x0 + c1*x1 + b >= 0` with small integer-valued coefficients.
pub fn arb_pred(nvars: usize) -> impl Strategy<Value = Predicate> {
    (
        proptest::collection::vec(-3i32..=3, nvars),
        -4i32..=4,
        proptest::option::of(proptest::collection::vec(-2i32..=2, 1..4)),
    )
        .prop_map(|(cs, b, margin)| Predicate {
            coeffs: cs
                .iter()
                .enumerate()
                .filter(|(_, &c)| c != 0)
                .map(|(i, &c)| (i, c as f64 * 0.5))
                .collect(),
            constant: b as f64 * 0.25,
            margin: margin
                .map(|m| m.iter().map(|&v| v as f64 * 0.5).collect())
                .unwrap_or_default(),
            delta: None,
            origin: None,
        })
}

fn arb_interval() -> impl Strategy<Value = Interval> {
    (0usize..4, 0usize..4).prop_map(|(a, w)| Interval { a, b: a + w })
}

/// Random formulas over `nvars` variables using every constructor (And/Or with 2-3
/// children, as the parser builds them).
pub fn arb_formula(nvars: usize) -> impl Strategy<Value = Formula> {
    let leaf = prop_oneof![
        1 => Just(Formula::True),
        1 => Just(Formula::False),
        6 => arb_pred(nvars).prop_map(Formula::Pred),
        3 => arb_pred(nvars).prop_map(Formula::NotPred),
    ];
    leaf.prop_recursive(4, 24, 3, |inner| {
        let bx = |f: Formula| Box::new(f);
        prop_oneof![
            inner
                .clone()
                .prop_filter("Not(Pred) is printed as NotPred", |f| {
                    !matches!(f, Formula::Pred(_))
                })
                .prop_map(move |f| Formula::Not(bx(f))),
            proptest::collection::vec(inner.clone(), 2..4).prop_map(Formula::And),
            proptest::collection::vec(inner.clone(), 2..4).prop_map(Formula::Or),
            (inner.clone(), inner.clone()).prop_map(move |(a, b)| Formula::Implies(bx(a), bx(b))),
            (arb_interval(), inner.clone(), inner.clone())
                .prop_map(move |(i, a, b)| Formula::Until(i, bx(a), bx(b))),
            (arb_interval(), inner.clone(), inner.clone())
                .prop_map(move |(i, a, b)| Formula::Release(i, bx(a), bx(b))),
            (arb_interval(), inner.clone()).prop_map(move |(i, f)| Formula::Eventually(i, bx(f))),
            (arb_interval(), inner).prop_map(move |(i, f)| Formula::Always(i, bx(f))),
        ]
    })
}

/// Variable names `v0, v1, ...`.
pub fn names(n: usize) -> Vec<String> {
    (0..n).map(|i| format!("v{i}")).collect()
}

/// A random trace of `steps` rows over `nvars` variables with values on a coarse grid
/// (so ties and exact zeros occur).
pub fn arb_trace(nvars: usize, steps: std::ops::Range<usize>) -> impl Strategy<Value = Trace> {
    steps.prop_flat_map(move |n| {
        proptest::collection::vec(-6i32..=6, n * nvars).prop_map(move |v| {
            Trace::new(names(nvars), v.iter().map(|&k| k as f64 * 0.5).collect())
                .expect("valid trace")
        })
    })
}
