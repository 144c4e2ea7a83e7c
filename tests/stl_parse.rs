//! Parser behaviour: operators and precedence, definitions with risk bounds, the
//! variables option, intervals in time units, limits, NNF and len(φ).

use riskstl::stl::{parse, Formula, Interval, ParseErrorKind, ParseOptions, Predicate};

fn p(src: &str) -> Formula {
    parse(src, &ParseOptions::default())
        .unwrap_or_else(|e| panic!("{}", e.render(src)))
        .formula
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

fn iv(a: usize, b: usize) -> Interval {
    Interval { a, b }
}

fn kind(src: &str, opts: &ParseOptions) -> ParseErrorKind {
    parse(src, opts).unwrap_err().kind
}

#[test]
fn affine_predicates_are_normalised() {
    // 2*x1 - x2 + 0.5 <= 1  ->  1 - (2 x1 - x2 + 0.5) = -2 x1 + x2 + 0.5 >= 0
    assert_eq!(
        p("2*x1 - x2 + 0.5 <= 1"),
        Formula::Pred(pred(&[(0, -2.0), (1, 1.0)], 0.5))
    );
    assert_eq!(
        p("1 - x1 + x2 >= 0"),
        Formula::Pred(pred(&[(0, -1.0), (1, 1.0)], 1.0))
    );
    // strict comparisons give the same predicates
    assert_eq!(p("x1 > -0.5"), p("x1 >= -0.5"));
    assert_eq!(p("x < 1"), p("x <= 1"));
    // products and quotients by constants, parentheses in arithmetic, cancellation
    assert_eq!(
        p("(x + 2*y)/2 - y >= 3*(1 - 2)"),
        Formula::Pred(pred(&[(0, 0.5)], 3.0))
    );
    assert_eq!(p("x - x + 1 >= 0"), Formula::Pred(pred(&[], 1.0)));
}

#[test]
fn spellings_and_precedence() {
    let a = || Formula::Pred(pred(&[(0, 1.0)], 0.0));
    let b = || Formula::Pred(pred(&[(1, 1.0)], 0.0));
    let c = || Formula::Pred(pred(&[(2, 1.0)], 0.0));
    let and3 = Formula::And(vec![a(), b(), c()]);
    for src in [
        "a >= 0 & b >= 0 & c >= 0",
        "a>=0 && b>=0 and c>=0",
        "a ≥ 0 ∧ b ≥ 0 ∧ c ≥ 0",
    ] {
        assert_eq!(p(src), and3, "{src}");
    }
    // parentheses keep nesting
    assert_eq!(
        p("(a >= 0 & b >= 0) & c >= 0"),
        Formula::And(vec![Formula::And(vec![a(), b()]), c()])
    );
    // & binds tighter than |, | tighter than ->, -> is right associative
    assert_eq!(
        p("a >= 0 | b >= 0 & c >= 0 -> a >= 0 -> b >= 0"),
        Formula::Implies(
            Box::new(Formula::Or(vec![a(), Formula::And(vec![b(), c()])])),
            Box::new(Formula::Implies(Box::new(a()), Box::new(b())))
        )
    );
    // prefix operators bind tightest; U binds tighter than &
    assert_eq!(
        p("G[0,1] a >= 0 & b >= 0 U[0,2] c >= 0"),
        Formula::And(vec![
            Formula::Always(iv(0, 1), Box::new(a())),
            Formula::Until(iv(0, 2), Box::new(b()), Box::new(c())),
        ])
    );
    for (s1, s2) in [
        ("G[0,1] a >= 0", "always[0,1] a >= 0"),
        ("G[0,1] a >= 0", "alw_[0,1] a >= 0"),
        ("G[0,1] a >= 0", "□[0,1] a >= 0"),
        ("F[0,1] a >= 0", "eventually[0,1] a >= 0"),
        ("F[0,1] a >= 0", "ev_[0,1] a >= 0"),
        ("F[0,1] a >= 0", "◇[0,1] a >= 0"),
        ("!(a >= 0)", "not a >= 0"),
        ("!(a >= 0)", "¬(a ≥ 0)"),
        ("a >= 0 -> b >= 0", "a >= 0 implies b >= 0"),
        ("a >= 0 -> b >= 0", "a >= 0 → b >= 0"),
        ("a >= 0 | b >= 0", "a >= 0 or b >= 0"),
        ("a >= 0 | b >= 0", "a >= 0 ∨ b >= 0"),
        ("a >= 0 U[0,1] b >= 0", "a >= 0 until[0,1] b >= 0"),
        ("a >= 0 R[0,1] b >= 0", "a >= 0 release[0,1] b >= 0"),
        ("true & false", "⊤ & ⊥"),
        ("a - 1 >= 0", "a − 1 >= 0 # a comment\n"),
    ] {
        assert_eq!(p(s1), p(s2), "{s1} vs {s2}");
    }
    assert_eq!(p("!(a >= 0)"), Formula::NotPred(pred(&[(0, 1.0)], 0.0)));
    assert_eq!(p("!true"), Formula::Not(Box::new(Formula::True)));
}

#[test]
fn intervals_are_in_time_units() {
    let opts = ParseOptions {
        dt: 0.1,
        ..ParseOptions::default()
    };
    let f = parse("G[0.2, 0.3] x >= 0", &opts).unwrap().formula;
    assert_eq!(
        f,
        Formula::Always(iv(2, 3), Box::new(Formula::Pred(pred(&[(0, 1.0)], 0.0))))
    );
    assert_eq!(
        kind("G[0, 0.15] x >= 0", &opts),
        ParseErrorKind::NotMultipleOfDt
    );
    assert_eq!(
        kind("G[-0.1, 0.3] x >= 0", &opts),
        ParseErrorKind::NegativeBound
    );
    assert_eq!(
        kind("G[0.3, 0.2] x >= 0", &opts),
        ParseErrorKind::ReversedInterval
    );
    // 1e-9 relative tolerance: 0.3/0.1 = 2.9999999999999996 is accepted as 3 steps
    let g = parse("F[0.3, 0.3] x >= 0", &opts).unwrap().formula;
    assert_eq!(g.horizon(), 3);
    let err = parse(
        "G[0, 1] x >= 0",
        &ParseOptions {
            dt: f64::NAN,
            ..opts.clone()
        },
    );
    assert_eq!(err.unwrap_err().kind, ParseErrorKind::InvalidOptions);
}

#[test]
fn definitions_carry_origin_and_delta() {
    let src = "
        let avoid1 = x <= -0.5 | x >= 0.5;
        let safe [delta = 0.1] = avoid1 & y <= 2;
        let goal [δ = 0.5] = x >= 1.5;
        G[0,3] safe & F[2,3] goal & avoid1";
    let spec = parse(src, &ParseOptions::default()).unwrap();
    let info: Vec<(Option<f64>, Option<&str>)> = spec
        .formula
        .predicates()
        .iter()
        .map(|(p, _)| (p.delta, p.origin.as_deref()))
        .collect();
    assert_eq!(
        info,
        vec![
            (Some(0.1), Some("avoid1")), // inlined into the annotated `safe`
            (Some(0.1), Some("avoid1")),
            (Some(0.1), Some("safe")),
            (Some(0.5), Some("goal")),
            (None, Some("avoid1")), // used directly: no enclosing annotation
            (None, Some("avoid1")),
        ]
    );
    let names: Vec<&str> = spec.definitions.iter().map(|d| d.name.as_str()).collect();
    assert_eq!(names, vec!["avoid1", "safe", "goal"]);
    assert_eq!(spec.definitions[1].delta, Some(0.1));
    assert_eq!(spec.variables, vec!["x", "y"]);
    let o = ParseOptions::default();
    assert_eq!(
        kind("let a = x >= 0; x <= 1", &o),
        ParseErrorKind::UnusedDefinition
    );
    assert_eq!(kind("G[0,1] reach", &o), ParseErrorKind::UndefinedName);
    assert_eq!(
        kind("let b = a; let a = x >= 0; b", &o),
        ParseErrorKind::UndefinedName
    );
    assert_eq!(
        kind("let a = x >= 0; let a = x <= 1; a", &o),
        ParseErrorKind::DuplicateDefinition
    );
}

#[test]
fn variables_option_fixes_the_order() {
    let opts = ParseOptions {
        variables: Some(vec!["y".into(), "x".into(), "z".into()]),
        ..ParseOptions::default()
    };
    let spec = parse("x - y >= 0", &opts).unwrap();
    assert_eq!(spec.variables, vec!["y", "x", "z"]);
    assert_eq!(
        spec.formula,
        Formula::Pred(pred(&[(0, -1.0), (1, 1.0)], 0.0))
    );
    let err = parse("x + w >= 0", &opts).unwrap_err();
    assert_eq!(err.kind, ParseErrorKind::UnknownVariable);
    assert_eq!((err.span.start, err.span.end), (4, 5));
    // positional variables refer to the same indices
    assert_eq!(
        parse("x[1] - x[0] >= 0", &opts).unwrap().formula,
        spec.formula
    );
}

#[test]
fn nesting_and_size_limits() {
    let deep = format!("{}x >= 0{}", "(".repeat(5000), ")".repeat(5000));
    assert_eq!(
        kind(&deep, &ParseOptions::default()),
        ParseErrorKind::TooDeep
    );
    let nots = format!("{}x >= 0", "!".repeat(100_000));
    assert_eq!(
        kind(&nots, &ParseOptions::default()),
        ParseErrorKind::TooDeep
    );
    let minus = format!("{}x >= 0", "-".repeat(100_000));
    assert_eq!(
        kind(&minus, &ParseOptions::default()),
        ParseErrorKind::TooDeep
    );
    // definitions cannot smuggle in depth: each adds 40 levels
    let mut src = String::from("let d0 = x >= 0;\n");
    for i in 1..5 {
        src += &format!("let d{i} = {}d{}{};\n", "G[0,1] ".repeat(40), i - 1, "");
    }
    src += "d4";
    assert_eq!(
        kind(&src, &ParseOptions::default()),
        ParseErrorKind::TooDeep
    );
    // ... nor size: 2^25 nodes
    let mut src = String::from("let d0 = x >= 0 & x <= 1;\n");
    for i in 1..25 {
        src += &format!("let d{i} = d{} & d{};\n", i - 1, i - 1);
    }
    src += "d24";
    assert_eq!(
        kind(&src, &ParseOptions::default()),
        ParseErrorKind::TooLarge
    );
    // within the limit, nnf, printing, len and evaluation work on the deepest formulas
    // (the comparison's right-hand side is one more parser level than the formula depth)
    let ok = format!("{}!(x >= 0)", "G[0,1] !F[0,0] ".repeat(41));
    let f = p(&ok);
    assert_eq!(f.depth(), 124);
    assert_eq!(p(&f.to_string()), f);
    assert_eq!(f.horizon(), 41);
    let g = f.nnf();
    assert!(g.is_nnf());
    let tr = riskstl::stl::Trace::new(vec!["x".into()], vec![-1.0; 42]).unwrap();
    // 41 alternations of G !F: an odd number of negations above !(x >= 0)
    assert_eq!(riskstl::stl::robustness(&g, &tr, 0), Ok(-1.0));
    let over = format!("{}x >= 0", "G[0,1] ".repeat(128));
    assert_eq!(
        kind(&over, &ParseOptions::default()),
        ParseErrorKind::TooDeep
    );
}

#[test]
fn nnf_and_len_follow_the_paper() {
    // Example 1: pi1 U[3,5] (pi2 & !pi3), len = 5
    let f = p("a >= 0 U[3,5] (b >= 0 & !(c >= 0))");
    assert_eq!(f.horizon(), 5);
    assert_eq!(f.nnf(), f);
    // dualities
    assert_eq!(
        p("!(a >= 0 U[1,2] b >= 0)").nnf(),
        p("!(a >= 0) R[1,2] !(b >= 0)")
    );
    assert_eq!(
        p("!(a >= 0 R[1,2] b >= 0)").nnf(),
        p("!(a >= 0) U[1,2] !(b >= 0)")
    );
    assert_eq!(p("!F[0,2] a >= 0").nnf(), p("G[0,2] !(a >= 0)"));
    assert_eq!(p("!G[0,2] a >= 0").nnf(), p("F[0,2] !(a >= 0)"));
    assert_eq!(
        p("!(a >= 0 & (b >= 0 | true))").nnf(),
        p("!(a >= 0) | (!(b >= 0) & false)")
    );
    assert_eq!(p("a >= 0 -> b >= 0").nnf(), p("!(a >= 0) | b >= 0"));
    assert_eq!(p("!(a >= 0 -> b >= 0)").nnf(), p("a >= 0 & !(b >= 0)"));
    assert_eq!(p("!!(a >= 0)").nnf(), p("a >= 0"));
    // len: b plus the max over operands, max over conjuncts
    assert_eq!(
        p("G[0,3] (F[2,4] a >= 0 | b >= 0 U[1,6] c >= 0) & F[0,1] a >= 0").horizon(),
        9
    );
    assert_eq!(p("a >= 0").horizon(), 0);
}

#[test]
fn extreme_numbers_print_and_read_back_exactly() {
    for c in [
        1e-300,
        3.0e-7,
        0.1,
        1.0 / 3.0,
        123456.789,
        1e20,
        1.7976931348623157e308,
    ] {
        let f = Formula::Pred(pred(&[(0, -c), (1, c)], c));
        let text = f.to_string();
        let opts = ParseOptions {
            variables: Some(vec!["a".into(), "b".into()]),
            ..ParseOptions::default()
        };
        assert_eq!(parse(&text, &opts).unwrap().formula, f, "{text}");
    }
    assert_eq!(p("x >= 1e-300").to_string(), "x[0] - 1e-300 >= 0");
    assert_eq!(p("2.5e20 * x >= 0").to_string(), "2.5e20*x[0] >= 0");
}

#[test]
fn columns_count_characters_and_spans_are_bytes() {
    let src = "□[0,2] (x ≥ 0 ∧ y ≥ $)";
    let err = parse(src, &ParseOptions::default()).unwrap_err();
    assert_eq!(err.kind, ParseErrorKind::UnexpectedCharacter);
    assert_eq!((err.line, err.column), (1, 21));
    assert_eq!(&src[err.span.start..err.span.end], "$");
    let src = "let a = x >= 0;\n\nlet b = ;\na & b";
    let err = parse(src, &ParseOptions::default()).unwrap_err();
    assert_eq!(
        (err.kind, err.line, err.column),
        (ParseErrorKind::UnexpectedToken, 3, 9)
    );
}

/// The positional index limit is 10⁶ (docs/stl.md): `x[1000000]` names 10⁶ + 1
/// variables `x[0]` … `x[1000000]` in order; `x[1000001]`, negative and fractional
/// indices are errors; named variables do not mix with positional ones either way.
#[test]
fn positional_index_limit() {
    let spec = parse("x[1000000] >= 0 & x[2] <= 1", &ParseOptions::default()).unwrap();
    assert_eq!(spec.variables.len(), 1_000_001);
    assert_eq!(spec.variables[0], "x[0]");
    assert_eq!(spec.variables[2], "x[2]");
    assert_eq!(spec.variables[1_000_000], "x[1000000]");
    assert_eq!(
        spec.formula,
        Formula::And(vec![
            Formula::Pred(pred(&[(1_000_000, 1.0)], 0.0)),
            Formula::Pred(pred(&[(2, -1.0)], 1.0)),
        ])
    );
    for bad in [
        "x[1000001] >= 0",
        "x[-1] >= 0",
        "x[1.5] >= 0",
        "x[0] >= 0 & y <= 1",
        "y >= 0 & x[0] <= 1",
    ] {
        let e = parse(bad, &ParseOptions::default()).unwrap_err();
        assert_eq!(e.kind, ParseErrorKind::BadPositionalVariable, "{bad}");
    }
}
