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
