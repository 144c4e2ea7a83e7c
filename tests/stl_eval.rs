//! Hand-computed Boolean and robustness values per operator, including the interval
//! edges (t+a, t+b, t'' = t', windows that end at the last sample, a = b, a = 0).

mod stl_support;

use riskstl::stl::{
    parse, robustness, robustness_signal, satisfied, satisfied_signal, EvalError, Formula,
    ParseOptions, Trace,
};
use stl_support::{naive_rob, naive_sat};

/// x = [1, -2, 3, 0.5, -1, 4], y = [2, 1, -1, 3, 3, 0].
fn trace() -> Trace {
    let x = [1.0, -2.0, 3.0, 0.5, -1.0, 4.0];
    let y = [2.0, 1.0, -1.0, 3.0, 3.0, 0.0];
    let rows: Vec<Vec<f64>> = x.iter().zip(&y).map(|(a, b)| vec![*a, *b]).collect();
    Trace::from_rows(vec!["x".into(), "y".into()], &rows).unwrap()
}

fn formula(src: &str) -> Formula {
    let opts = ParseOptions {
        variables: Some(vec!["x".into(), "y".into()]),
        ..ParseOptions::default()
    };
    parse(src, &opts).unwrap().formula
}

/// Robustness and satisfaction at `t`, checked against the naive reference as well.
fn check(src: &str, t: usize, rob: f64, sat: bool) {
    let f = formula(src);
    let tr = trace();
    assert_eq!(
        robustness(&f, &tr, t).unwrap(),
        rob,
        "robustness of {src} at {t}"
    );
    assert_eq!(
        satisfied(&f, &tr, t).unwrap(),
        sat,
        "satisfaction of {src} at {t}"
    );
    assert_eq!(
        naive_rob(&f, &tr, t),
        rob,
        "naive robustness of {src} at {t}"
    );
    assert_eq!(
        naive_sat(&f, &tr, t),
        sat,
        "naive satisfaction of {src} at {t}"
    );
}

#[test]
fn predicates_and_boolean_connectives() {
    check("x >= 0", 1, -2.0, false);
    check("x >= 0", 3, 0.5, true);
    check("y <= 0", 5, 0.0, true); // boundary: alpha = 0 holds, robustness 0
    check("!(y <= 0)", 5, -0.0, false);
    check("x >= 0 & y >= 3", 0, -1.0, false);
    check("x >= 0 | y >= 3", 0, 1.0, true);
    check("x >= 0 -> y >= 3", 0, -1.0, false);
    check("x >= 5 -> y >= 3", 0, 4.0, true);
    check("2*x - y + 1 >= 0", 2, 8.0, true); // 6 + 1 + 1
}

#[test]
fn eventually_and_always_windows() {
    check("F[1,3] x >= 0", 0, 3.0, true); // window x1..x3 = -2, 3, 0.5
    check("G[1,3] x >= 0", 0, -2.0, false);
    check("F[1,3] x >= 0", 2, 4.0, true); // window x3..x5 ends at the last sample
    check("G[1,3] x >= 0", 2, -1.0, false);
    check("F[2,2] x >= 0", 1, 0.5, true); // a = b
    check("G[2,2] x >= 0", 1, 0.5, true);
    check("G[0,0] x >= 0", 4, -1.0, false); // a = 0 = b
    check("F[0,1] x >= 0", 4, 4.0, true);
    check("G[0,1] x >= 4", 4, -5.0, false); // t+a = 4 counts
    check("F[0,1] x >= 4", 4, 0.0, true); // t+b = 5 counts
}

#[test]
fn until_edges() {
    // i=1: min(x1=-2, min(y0,y1)=1) = -2; i=2: min(3, -1) = -1; i=3: min(0.5, -1) = -1
    check("y >= 0 U[1,3] x >= 0", 0, -1.0, false);
    check("y >= 0 U[1,3] x >= 0", 2, -1.0, false);
    // i=0 at t=3: psi = x3 = 0.5, phi = y3 = 3 -> 0.5 (t' = t + a = t)
    check("y >= 0 U[0,2] x >= 0", 3, 0.5, true);
    // phi must hold at t'' = t' too: x2 >= 0 but y2 < 0 at t' = 2
    check("y >= 0 U[1,1] x >= 0", 1, -1.0, false);
    // psi at t' = t + b = 5 (last sample), phi on [3, 5] = 3, 3, 0
    check("y >= 0 U[2,2] x >= 0", 3, 0.0, true);
    check("true U[0,2] x >= 0", 0, 3.0, true); // = F[0,2]
    check("false U[0,2] x >= 0", 0, f64::NEG_INFINITY, false);
}

#[test]
fn release_edges() {
    // i=1: max(x1=-2, max(y0,y1)=2) = 2; i=2: 3; i=3: max(0.5, 2) = 2
    check("y >= 0 R[1,3] x >= 0", 0, 2.0, true);
    // i=0: max(y1-2 = -1, x1 = -2)
    check("x >= 0 R[0,0] y >= 2", 1, -1.0, false);
    // t' = 4: y4 - 2 = 1; t' = 5: max(y5 - 2 = -2, max(x4, x5) = 4) = 4 -> min 1
    check("x >= 0 R[0,1] y >= 2", 4, 1.0, true);
    check("false R[1,3] x >= 0", 0, -2.0, false); // = G[1,3]
    check("true R[1,3] x >= 0", 0, f64::INFINITY, true);
}

#[test]
fn constants_and_margins() {
    check("G[0,1] true", 0, f64::INFINITY, true);
    check("F[0,1] false", 0, f64::NEG_INFINITY, false);
    // margin per absolute step, the last entry holds afterwards
    check("x >= 0 margin[0.5, 1]", 0, 0.5, true);
    check("x >= 0 margin[0.5, 1]", 2, 2.0, true);
    check("G[0,2] x >= 0 margin[0.5, 1]", 2, -2.0, false); // x3 - 1 = -0.5, x4 - 1 = -2
    check("!(x >= 0 margin[2])", 0, 1.0, true);
}

#[test]
fn signals_cover_every_defined_step() {
    let tr = trace();
    let f = formula("F[1,3] x >= 0");
    assert_eq!(robustness_signal(&f, &tr).unwrap(), vec![3.0, 3.0, 4.0]);
    assert_eq!(satisfied_signal(&f, &tr).unwrap(), vec![true, true, true]);
    let g = formula("G[0,1] x >= 0");
    assert_eq!(
        robustness_signal(&g, &tr).unwrap(),
        vec![-2.0, -2.0, 0.5, -1.0, -1.0]
    );
}

#[test]
fn short_traces_and_wrong_widths_are_errors() {
    let tr = trace();
    let f = formula("F[1,3] x >= 0");
    assert_eq!(
        robustness(&f, &tr, 3),
        Err(EvalError::TraceTooShort { need: 7, have: 6 })
    );
    assert_eq!(
        satisfied(&formula("G[0,9] x >= 0"), &tr, 0),
        Err(EvalError::TraceTooShort { need: 10, have: 6 })
    );
    let empty = Formula::Always(
        riskstl::stl::Interval { a: 3, b: 1 },
        Box::new(Formula::True),
    );
    assert_eq!(
        robustness(&empty, &tr, 0),
        Err(EvalError::EmptyInterval { a: 3, b: 1 })
    );
    let narrow = Trace::new(vec!["x".into()], vec![1.0, 2.0]).unwrap();
    assert_eq!(
        robustness(&formula("y >= 0"), &narrow, 0),
        Err(EvalError::VariableCountMismatch { need: 2, have: 1 })
    );
}

#[test]
fn trace_csv_reader() {
    let vars = vec!["x".to_string(), "y".to_string()];
    let tr = Trace::from_csv("t, y, x\n0, 1, 2\n\n1, 3.5, -4\n", &vars).unwrap();
    assert_eq!(tr.data(), vec![2.0, 1.0, -4.0, 3.5]);
    let missing = Trace::from_csv("t,x\n0,1\n", &vars).unwrap_err();
    assert_eq!(
        missing.to_string(),
        "the CSV has no column 'y' (header: t,x)"
    );
    let bad = Trace::from_csv("x,y\n1,2\n1,abc\n", &vars).unwrap_err();
    assert_eq!(
        bad.to_string(),
        "line 3, column 'y': 'abc' is not a finite number"
    );
    let short = Trace::from_csv("x,y\n1\n", &vars).unwrap_err();
    assert_eq!(short.to_string(), "line 2: expected 2 fields, found 1");
    assert!(Trace::from_csv("", &vars).is_err());
    assert!(Trace::from_csv("x,y\n1,nan\n", &vars).is_err());
}

#[test]
fn long_traces_are_evaluated_block_by_block_without_seams() {
    // 40_000 steps span several evaluation blocks (16_384 steps each)
    let mut state = 12345u64;
    let mut next = || {
        state = state
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        ((state >> 33) % 9) as f64 - 4.0
    };
    let data: Vec<f64> = (0..80_000).map(|_| next()).collect();
    let tr = Trace::new(vec!["x".into(), "y".into()], data).unwrap();
    for src in [
        "G[0,100] (F[0,10] x >= 0 | y <= 1)",
        "x >= -3 U[2,40] y >= 3",
        "!(x >= 2) R[0,30] (F[5,9] y >= 3 & x <= 3)",
    ] {
        let f = formula(src);
        let sig = robustness_signal(&f, &tr).unwrap();
        let sat = satisfied_signal(&f, &tr).unwrap();
        assert_eq!(sig.len(), 40_000 - f.horizon());
        for t in [
            0,
            1,
            16_383,
            16_384,
            16_385,
            32_767,
            32_768,
            32_769,
            sig.len() - 1,
        ] {
            assert_eq!(sig[t], naive_rob(&f, &tr, t), "{src} at {t}");
            assert_eq!(sig[t], robustness(&f, &tr, t).unwrap(), "{src} at {t}");
            assert_eq!(sat[t], naive_sat(&f, &tr, t), "{src} at {t}");
        }
    }
}

/// More hand-computed edges on x = [1, -2, 3, 0.5, -1, 4], y = [2, 1, -1, 3, 3, 0].
#[test]
fn more_interval_edges_by_hand() {
    // U[0,0] is psi & phi at t
    check("y >= 0 U[0,0] x >= 0", 2, -1.0, false); // min(x2 = 3, y2 = -1)
    check("y >= 0 U[0,0] x >= 0", 3, 0.5, true); // min(x3 = 0.5, y3 = 3)
                                                 // at the last sample, a = b = 0: min(x5 = 4, y5 = 0) = 0, both hold (>= 0)
    check("y >= 0 U[0,0] x >= 0", 5, 0.0, true);
    // a = b = 2: phi on [t, t+a] = x0..x2 = 1, -2, 3 -> -2; psi = y2 = -1 -> -2
    check("x >= 0 U[2,2] y >= 0", 0, -2.0, false);
    // release at the trace end, a = b = 0 at t = 5: max(y5 - 2 = -2, x5 = 4)
    check("x >= 0 R[0,0] y >= 2", 5, 4.0, true);
    // release with t' = t + b = 5 the last sample: psi = y5 - 1 = -1 fails, phi at
    // t'' = t' (x5 - 3 = 1) saves it, phi before (x3 - 3, x4 - 3 < 0) does not
    check("x >= 3 R[2,2] y >= 1", 3, 1.0, true);
    check("x >= 4.5 R[2,2] y >= 1", 3, -0.5, false); // max(-1, -3.5, -5.5, -0.5)
                                                     // phi at t'' < t + a counts for release: max over x0..x2 = 3, then x0..x3 = 3
    check("x >= 0 R[2,3] y >= 2", 0, 3.0, true);
    // ... and must hold from t (not t + a) for until: x1 = -2 < 0 breaks it
    check("x >= 0 U[2,3] y >= 0", 0, -2.0, false);
    // F/G with a = b = 0 at the last sample
    check("F[0,0] x >= 5", 5, -1.0, false);
    check("G[0,0] x <= 5", 5, 1.0, true);
    // nested windows ending exactly at the last sample: G[0,1] F[2,3] at t = 1 is
    // min(F at 1 = max(x3, x4) = 0.5, F at 2 = max(x4, x5) = 4) = 0.5
    check("G[0,1] F[2,3] x >= 0", 1, 0.5, true);
}

#[test]
fn windows_past_the_trace_end_are_errors_not_values() {
    let tr = trace(); // 6 samples
                      // len = 5: exactly one defined step
    let f = formula("G[0,5] x >= -2");
    assert_eq!(robustness_signal(&f, &tr).unwrap(), vec![0.0]);
    assert_eq!(robustness(&f, &tr, 0), Ok(0.0)); // min x = -2 -> 0
    assert_eq!(
        robustness(&f, &tr, 1),
        Err(EvalError::TraceTooShort { need: 7, have: 6 })
    );
    // len = 6: no step is defined, for the signal too
    let g = formula("x >= 0 U[1,6] y >= 0");
    assert_eq!(
        robustness_signal(&g, &tr),
        Err(EvalError::TraceTooShort { need: 7, have: 6 })
    );
    assert_eq!(
        satisfied_signal(&g, &tr),
        Err(EvalError::TraceTooShort { need: 7, have: 6 })
    );
    // a huge start step saturates instead of overflowing
    assert_eq!(
        robustness(&formula("x >= 0"), &tr, usize::MAX),
        Err(EvalError::TraceTooShort {
            need: usize::MAX,
            have: 6
        })
    );
    // a hand-built interval near usize::MAX: len saturates, still an error
    let wide = Formula::Eventually(
        riskstl::stl::Interval {
            a: 0,
            b: usize::MAX,
        },
        Box::new(Formula::Always(
            riskstl::stl::Interval { a: 0, b: 10 },
            Box::new(Formula::True),
        )),
    );
    assert_eq!(wide.horizon(), usize::MAX);
    assert!(matches!(
        robustness(&wide, &tr, 0),
        Err(EvalError::TraceTooShort { .. })
    ));
}

#[test]
fn deserialising_a_trace_goes_through_validation() {
    // a valid trace round-trips
    let tr = trace();
    let json = serde_json::to_string(&tr).unwrap();
    let back: Trace = serde_json::from_str(&json).unwrap();
    assert_eq!(back, tr);
    assert_eq!(back.data()[2..4], [-2.0, 1.0]); // step 1: x = -2, y = 1
                                                // 5 values cannot fill rows of 2 variables; no variables at all is not a trace
    let ragged = r#"{"variables": ["x", "y"], "data": [1, 2, 3, 4, 5]}"#;
    let e = serde_json::from_str::<Trace>(ragged).unwrap_err();
    assert_eq!(e.to_string(), "5 values do not fill rows of 2 variables");
    let none = r#"{"variables": [], "data": []}"#;
    let e = serde_json::from_str::<Trace>(none).unwrap_err();
    assert_eq!(e.to_string(), "a trace needs at least one variable");
}
