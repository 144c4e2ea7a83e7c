//! Property tests: print/parse round trip, NNF equivalence, robustness sign vs Boolean
//! semantics, and the linear-time evaluator against the naive reference.

mod stl_support;

use proptest::prelude::*;
use riskstl::stl::{
    parse, robustness, robustness_signal, satisfied, satisfied_signal, Formula, ParseOptions, Trace,
};
use stl_support::{arb_formula, arb_trace, naive_rob, naive_sat, names};

const NVARS: usize = 2;

fn opts(dt: f64) -> ParseOptions {
    ParseOptions {
        dt,
        variables: Some(names(NVARS)),
        ..ParseOptions::default()
    }
}

/// Formula and a trace long enough for it (plus a few extra steps).
fn formula_and_trace() -> impl Strategy<Value = (Formula, Trace)> {
    arb_formula(NVARS).prop_flat_map(|f| {
        let need = f.horizon() + 1;
        (Just(f), arb_trace(NVARS, need..need + 6))
    })
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(400))]

    #[test]
    fn print_parse_round_trip(f in arb_formula(NVARS)) {
        let text = f.to_string();
        let back = parse(&text, &opts(1.0)).map_err(|e| TestCaseError::fail(e.render(&text)))?;
        prop_assert_eq!(&back.formula, &f, "printed as {}", text);
        // named printing in time units reads back too
        let named = f.display_with(&names(NVARS), 0.1).to_string();
        let back2 = parse(&named, &opts(0.1)).map_err(|e| TestCaseError::fail(e.render(&named)))?;
        prop_assert_eq!(&back2.formula, &f, "printed as {}", named);
    }

    #[test]
    fn nnf_is_equivalent((f, tr) in formula_and_trace()) {
        let g = f.nnf();
        prop_assert!(g.is_nnf());
        prop_assert_eq!(g.horizon(), f.horizon());
        prop_assert_eq!(robustness_signal(&g, &tr).unwrap(), robustness_signal(&f, &tr).unwrap());
        prop_assert_eq!(satisfied_signal(&g, &tr).unwrap(), satisfied_signal(&f, &tr).unwrap());
    }

    #[test]
    fn robustness_sign_agrees_with_boolean((f, tr) in formula_and_trace()) {
        let rob = robustness_signal(&f, &tr).unwrap();
        let sat = satisfied_signal(&f, &tr).unwrap();
        prop_assert_eq!(rob.len(), tr.len() - f.horizon());
        for (t, (r, s)) in rob.iter().zip(&sat).enumerate() {
            if *r > 0.0 { prop_assert!(*s, "t={} rho={}", t, r); }
            if *r < 0.0 { prop_assert!(!*s, "t={} rho={}", t, r); }
            prop_assert_eq!(*s, naive_sat(&f, &tr, t));
        }
    }

    #[test]
    fn linear_time_equals_naive((f, tr) in formula_and_trace()) {
        let rob = robustness_signal(&f, &tr).unwrap();
        for (t, r) in rob.iter().enumerate() {
            let naive = naive_rob(&f, &tr, t);
            prop_assert_eq!(*r, naive, "t={}", t);
            prop_assert_eq!(robustness(&f, &tr, t).unwrap(), naive);
            prop_assert_eq!(satisfied(&f, &tr, t).unwrap(), naive_sat(&f, &tr, t));
        }
    }

    #[test]
    fn wide_windows_equal_naive(
        a in 0usize..30, w in 0usize..60, until in any::<bool>(),
        tr in arb_trace(NVARS, 95..130),
    ) {
        let b = a + w;
        let src = if until {
            format!("v0 >= 0 U[{a},{b}] v1 >= 1")
        } else {
            format!("v0 - v1 >= 0 R[{a},{b}] F[0,3] v1 <= 0")
        };
        let f = parse(&src, &opts(1.0)).unwrap().formula;
        let rob = robustness_signal(&f, &tr).unwrap();
        for (t, r) in rob.iter().enumerate() {
            prop_assert_eq!(*r, naive_rob(&f, &tr, t), "t={}", t);
        }
    }
}

/// Any finite `f64`, with the extremes and signed zeros drawn often.
fn arb_number() -> impl Strategy<Value = f64> {
    prop_oneof![
        3 => any::<f64>().prop_filter("finite", |x| x.is_finite()),
        1 => proptest::sample::select(&[
            0.0, -0.0, 1e-300, -1e-300, 1e300, -1e300, 5e-324, -5e-324, f64::MAX, f64::MIN,
            f64::MIN_POSITIVE, 1.0, -1.0, 0.1, -0.5, 1e16, 9.999e15, 1e-5, 9.99e-6,
        ][..]),
        2 => (-1000i32..1000).prop_map(|k| f64::from(k) / 8.0),
    ]
}

/// A predicate with arbitrary finite (nonzero) coefficients, constant and margins.
fn arb_wild_pred() -> impl Strategy<Value = riskstl::stl::Predicate> {
    (
        proptest::collection::vec(proptest::option::of(arb_number()), NVARS),
        arb_number(),
        proptest::collection::vec(arb_number(), 0..4),
    )
        .prop_map(|(cs, constant, margin)| riskstl::stl::Predicate {
            coeffs: cs
                .iter()
                .enumerate()
                .filter_map(|(i, c)| c.filter(|c| *c != 0.0).map(|c| (i, c)))
                .collect(),
            constant,
            margin,
            delta: None,
            origin: None,
        })
}

/// Nested temporal operators over wild predicates (intervals up to large step counts).
fn arb_wild_formula() -> impl Strategy<Value = Formula> {
    let leaf = prop_oneof![
        3 => arb_wild_pred().prop_map(Formula::Pred),
        1 => arb_wild_pred().prop_map(Formula::NotPred),
    ];
    let iv = (0usize..1000, 0usize..1000).prop_map(|(a, w)| riskstl::stl::Interval { a, b: a + w });
    leaf.prop_recursive(5, 20, 2, move |inner| {
        let b = |f: Formula| Box::new(f);
        prop_oneof![
            (iv.clone(), inner.clone()).prop_map(move |(i, f)| Formula::Always(i, b(f))),
            (iv.clone(), inner.clone()).prop_map(move |(i, f)| Formula::Eventually(i, b(f))),
            (iv.clone(), inner.clone(), inner.clone()).prop_map(move |(i, f, g)| Formula::Until(
                i,
                b(f),
                b(g)
            )),
            (iv.clone(), inner.clone(), inner.clone()).prop_map(move |(i, f, g)| Formula::Release(
                i,
                b(f),
                b(g)
            )),
            proptest::collection::vec(inner.clone(), 2..4).prop_map(Formula::And),
            (inner.clone(), inner).prop_map(move |(f, g)| Formula::Implies(b(f), b(g))),
        ]
    })
}

/// Bitwise equality of every number (so `-0.0` vs `0.0` would be caught too).
fn same_bits(f: &Formula, g: &Formula) -> bool {
    let bits = |f: &Formula| {
        let mut f = f.clone();
        let mut out = Vec::new();
        f.for_each_predicate_mut(|p| {
            out.extend(p.coeffs.iter().map(|&(i, c)| (i as u64, c.to_bits())));
            out.push((u64::MAX, p.constant.to_bits()));
            out.extend(p.margin.iter().map(|m| (u64::MAX - 1, m.to_bits())));
        });
        out
    };
    // a zero constant is not printed, so its sign is not kept
    let norm = |v: Vec<(u64, u64)>| -> Vec<(u64, u64)> {
        v.into_iter()
            .map(|(k, b)| {
                if f64::from_bits(b) == 0.0 {
                    (k, 0)
                } else {
                    (k, b)
                }
            })
            .collect()
    };
    norm(bits(f)) == norm(bits(g))
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(300))]

    #[test]
    fn round_trip_with_extreme_numbers(f in arb_wild_formula()) {
        let text = f.to_string();
        let back = parse(&text, &opts(1.0)).map_err(|e| TestCaseError::fail(e.render(&text)))?;
        prop_assert_eq!(&back.formula, &f, "printed as {}", text);
        prop_assert!(same_bits(&back.formula, &f), "printed as {}", text);
        for dt in [0.1, 0.25, 1e-3] {
            let named = f.display_with(&names(NVARS), dt).to_string();
            let back = parse(&named, &opts(dt)).map_err(|e| TestCaseError::fail(e.render(&named)))?;
            prop_assert_eq!(&back.formula, &f, "printed as {}", named);
        }
        let g = f.nnf();
        let text = g.to_string();
        let back = parse(&text, &opts(1.0)).map_err(|e| TestCaseError::fail(e.render(&text)))?;
        prop_assert_eq!(&back.formula, &g, "nnf printed as {}", text);
    }
}
