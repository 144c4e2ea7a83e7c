//! Hostile input: no string makes the parser, `nnf`, the printer, `len(φ)` or the evaluator
//! panic or exhaust the stack. Each case only checks that a `Result` comes back (and, for
//! input that parses, that the rest of the pipeline runs and the print reads back).
//!
//! Test threads have a 2 MiB stack (smaller than the main thread's), which is close to the
//! 1 MiB the wasm32 target gets, so a recursion that is not bounded shows up here.

use proptest::prelude::*;
use riskstl::stl::{parse, robustness_signal, satisfied_signal, ParseErrorKind, ParseOptions};
use riskstl::stl::{Formula, Trace};

/// Run everything downstream of a successful parse; parse errors must render.
fn pipeline(src: &str, opts: &ParseOptions) {
    match parse(src, opts) {
        Err(e) => {
            let text = e.render(src);
            assert!(text.starts_with("error: "), "{text}");
            assert!(e.span.start <= e.span.end && e.span.end <= src.len());
            assert!(e.line >= 1 && e.column >= 1);
        }
        Ok(spec) => {
            let f = &spec.formula;
            let g = f.nnf();
            assert!(g.is_nnf());
            let len = f.horizon();
            let text = f.to_string();
            let named = f.display_with(&spec.variables, spec.dt).to_string();
            let back = parse(
                &named,
                &ParseOptions {
                    variables: Some(spec.variables.clone()),
                    ..opts.clone()
                },
            );
            let mut plain = f.clone();
            plain.for_each_predicate_mut(|p| {
                p.delta = None;
                p.origin = None;
            });
            match back {
                Ok(b) => assert_eq!(b.formula, plain, "reprint {named:?} of {src:?}"),
                Err(e) => panic!("reprint {named:?} of {src:?} fails: {}", e.render(&named)),
            }
            // positional print reads back (variables x[i])
            let _ = parse(&text, &ParseOptions::default());
            let n = spec.variables.len().max(1);
            let steps = len.min(64) + 2;
            let names = if spec.variables.is_empty() {
                vec!["x".to_string()]
            } else {
                spec.variables.clone()
            };
            let data: Vec<f64> = (0..steps * n).map(|k| (k % 7) as f64 - 3.0).collect();
            let tr = Trace::new(names, data).expect("valid trace");
            // too short (len > 64) or fine: either way a Result
            let _ = robustness_signal(f, &tr);
            let _ = satisfied_signal(&g, &tr);
        }
    }
}

fn opts() -> ParseOptions {
    ParseOptions::default()
}

/// Every token of the grammar, in several spellings, with spaces around.
const TOKENS: &[&str] = &[
    "(",
    ")",
    "[",
    "]",
    ",",
    ";",
    "=",
    ">=",
    ">",
    "<=",
    "<",
    "+",
    "-",
    "*",
    "/",
    "!",
    "&",
    "&&",
    "|",
    "||",
    "->",
    "¬",
    "∧",
    "∨",
    "→",
    "≥",
    "≤",
    "□",
    "◇",
    "⊤",
    "⊥",
    "δ",
    "−",
    "G",
    "F",
    "U",
    "R",
    "always",
    "eventually",
    "until",
    "release",
    "alw_",
    "ev_",
    "not",
    "and",
    "or",
    "implies",
    "true",
    "false",
    "let",
    "margin",
    "delta",
    "x",
    "y",
    "a",
    "x[0]",
    "x[1]",
    "0",
    "1",
    "2.5",
    "-1",
    "1e-300",
    "1e300",
    "1e999",
    "0.1",
    "#c\n",
    "\n",
    "\t",
    "$",
    "é",
];

proptest! {
    #![proptest_config(ProptestConfig::with_cases(600))]

    #[test]
    fn random_bytes_never_panic(bytes in proptest::collection::vec(any::<u8>(), 0..200)) {
        let src = String::from_utf8_lossy(&bytes).into_owned();
        pipeline(&src, &opts());
    }

    #[test]
    fn random_token_soup_never_panics(
        toks in proptest::collection::vec(proptest::sample::select(TOKENS), 0..60),
        dt in prop_oneof![Just(1.0), Just(0.1), Just(0.5)],
    ) {
        let src = toks.join(" ");
        pipeline(&src, &ParseOptions { dt, ..opts() });
    }

    /// Token soup around a valid core, so that deeper parser states are reached.
    #[test]
    fn mutated_formulas_never_panic(
        pre in proptest::collection::vec(proptest::sample::select(TOKENS), 0..8),
        post in proptest::collection::vec(proptest::sample::select(TOKENS), 0..8),
        core in proptest::sample::select(&[
            "G[0,3] (x >= 0 & y <= 1)",
            "let a = x >= 1; F[0,2] a",
            "x >= 0 U[1,2] !(y < 2)",
            "let a [delta = 0.1] = 2*x - y <= 1 margin[0.1, 0.2]; a R[0,1] true",
        ][..]),
        cut in 0usize..40,
    ) {
        let src = format!("{} {} {}", pre.join(" "), core, post.join(" "));
        pipeline(&src, &opts());
        // and every prefix cut at a char boundary
        let cut = src.char_indices().nth(cut).map_or(src.len(), |(i, _)| i);
        pipeline(&src[..cut], &opts());
    }
}

fn kind(src: &str) -> Option<ParseErrorKind> {
    parse(src, &opts()).err().map(|e| e.kind)
}

#[test]
fn deep_parentheses_100k() {
    let n = 100_000;
    let deep = format!("{}x >= 0{}", "(".repeat(n), ")".repeat(n));
    assert_eq!(kind(&deep), Some(ParseErrorKind::TooDeep));
    // unclosed and unopened
    assert_eq!(kind(&"(".repeat(n)), Some(ParseErrorKind::TooDeep));
    assert_eq!(
        kind(&format!("x >= 0{}", ")".repeat(n))),
        Some(ParseErrorKind::UnexpectedToken)
    );
    // parentheses inside arithmetic
    let arith = format!("{}x{} >= 0", "(".repeat(n), ")".repeat(n));
    assert_eq!(kind(&arith), Some(ParseErrorKind::TooDeep));
    let brackets = format!("G{} x >= 0", "[".repeat(n));
    assert!(kind(&brackets).is_some());
}

#[test]
fn long_prefix_chains_100k() {
    let n = 100_000;
    for prefix in [
        "!",
        "¬",
        "not ",
        "-",
        "G[0,1] ",
        "F[0,0] ",
        "□[0,1]",
        "alw_[0,1] ",
        "!(",
        "-(",
    ] {
        let src = format!("{}x >= 0", prefix.repeat(n));
        assert_eq!(kind(&src), Some(ParseErrorKind::TooDeep), "{prefix}");
    }
}

#[test]
fn long_binary_chains_100k() {
    let n = 100_000;
    // a flat n-ary chain: parses, prints, nnf, evaluates
    let mut src = "x >= 0".to_string();
    for _ in 1..n {
        src.push_str(" & x >= 0");
    }
    let spec = parse(&src, &opts()).expect("flat chain parses");
    let Formula::And(v) = &spec.formula else {
        panic!("not an And")
    };
    assert_eq!(v.len(), n);
    assert_eq!(
        parse(&spec.formula.to_string(), &opts()).unwrap().formula,
        spec.formula
    );
    let tr = Trace::new(vec!["x".into()], vec![2.0, -1.0]).unwrap();
    assert_eq!(
        robustness_signal(&spec.formula.nnf(), &tr),
        Ok(vec![2.0, -1.0])
    );
    pipeline("x >= 0 | ".repeat(n).trim_end_matches("| "), &opts());
    // `a & a & ...` with `a` undefined: an error, not a crash
    let names = vec!["a"; n].join("&");
    assert_eq!(kind(&names), Some(ParseErrorKind::UndefinedName));
    let defined = format!("let a = x >= 0; {names}");
    pipeline(&defined, &opts());
    assert!(parse(&defined, &opts()).is_ok());
    // right- or left-nested binary operators must hit the depth limit or stay flat
    for op in [
        "->",
        "implies",
        "U[0,1]",
        "R[0,1]",
        "until[0,1]",
        "+",
        "*",
        "<=",
    ] {
        let src = vec!["x >= 0"; 2000].join(&format!(" {op} "));
        pipeline(&src, &opts());
        let src = vec!["x"; n].join(&format!(" {op} "));
        pipeline(&src, &opts());
    }
    // long arithmetic sums are flat
    let sum = format!("{} >= 0", vec!["x"; n].join(" + "));
    let spec = parse(&sum, &opts()).expect("long sum");
    let Formula::Pred(p) = &spec.formula else {
        panic!("not a predicate")
    };
    assert_eq!(p.coeffs, vec![(0, n as f64)]);
}

#[test]
fn long_definition_lists_and_comments() {
    let mut src = String::new();
    for i in 0..5000 {
        src.push_str(&format!("let d{i} = x >= {i}; # comment {i}\n"));
    }
    src.push_str(
        &(0..5000)
            .map(|i| format!("d{i}"))
            .collect::<Vec<_>>()
            .join(" | "),
    );
    pipeline(&src, &opts());
    assert!(parse(&src, &opts()).is_ok());
    // a huge comment and huge whitespace
    let src = format!(
        "#{}\n{} x >= 0",
        "é".repeat(200_000),
        " \t\n".repeat(100_000)
    );
    assert!(parse(&src, &opts()).is_ok());
    let long_number = format!("x >= {}", "9".repeat(100_000));
    assert_eq!(kind(&long_number), Some(ParseErrorKind::NumberOutOfRange));
    let long_word = format!("{} >= 0", "v".repeat(100_000));
    pipeline(&long_word, &opts());
}

/// At the largest allowed depth the whole pipeline (including the reprint, which needs
/// more parser levels than the original) still works.
#[test]
fn maximum_depth_runs_the_whole_pipeline() {
    let opts = ParseOptions {
        max_depth: riskstl::stl::parse::MAX_DEPTH_LIMIT,
        ..ParseOptions::default()
    };
    let mut deepest = 0;
    for unit in [
        "!",
        "G[0,1] ",
        "G[0,0] ",
        "(",
        "x >= 0 -> ",
        "x >= 0 U[0,0] ",
    ] {
        for reps in [100, 170, 250, 254, 255, 300] {
            let close = if unit == "(" {
                ")".repeat(reps)
            } else {
                String::new()
            };
            let src = format!("{}x >= 0{close}", unit.repeat(reps));
            pipeline(&src, &opts);
            if let Ok(spec) = parse(&src, &opts) {
                deepest = deepest.max(spec.formula.depth());
                // len 0 formulas are evaluated at full depth
                if spec.formula.horizon() == 0 {
                    let tr = Trace::new(vec!["x".into()], vec![1.0, -1.0]).unwrap();
                    let r = robustness_signal(&spec.formula, &tr).unwrap();
                    assert_eq!(r.len(), 2);
                    assert_eq!(r[0].abs(), 1.0);
                }
            }
        }
    }
    assert_eq!(
        deepest,
        riskstl::stl::parse::MAX_DEPTH_LIMIT,
        "deepest parsed formula"
    );
    let src = format!("{}x >= 0", "G[0,1] !F[0,0] ".repeat(85));
    assert!(parse(&src, &opts).is_ok());
    pipeline(&src, &opts);
}

/// The wasm32 target has a 1 MiB stack: the default options and the largest depth limit
/// fit in it (run here in a thread of that size).
#[test]
fn one_mebibyte_stack_is_enough() {
    let job = || {
        for max_depth in [128, riskstl::stl::parse::MAX_DEPTH_LIMIT] {
            let opts = ParseOptions {
                max_depth,
                ..ParseOptions::default()
            };
            for unit in ["!", "G[0,0] ", "(", "x >= 0 -> ", "-", "x >= 0 U[0,0] "] {
                let reps = max_depth - 2;
                let close = if unit == "(" {
                    ")".repeat(reps)
                } else {
                    String::new()
                };
                pipeline(&format!("{}x >= 0{close}", unit.repeat(reps)), &opts);
                pipeline(&format!("{}x >= 0", unit.repeat(100_000)), &opts);
            }
        }
    };
    let handle = std::thread::Builder::new()
        .stack_size(1 << 20)
        .spawn(job)
        .expect("spawn");
    assert!(handle.join().is_ok());
}
