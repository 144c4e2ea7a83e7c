//! Golden files: every `fixtures/valid/*.stl` parses (and prints back to the same
//! formula); every `fixtures/invalid/*.stl` fails with the kind and rendered message
//! pinned in its sibling `.err` file (first line `kind: <Kind>`, then the rendering).
//! Every [`ParseErrorKind`] has at least one invalid fixture.
//!
//! A fixture may set parse options in `#!` comment lines: `#! dt = 0.1`,
//! `#! variables = x, y`, `#! max_depth = 4`. Set `BLESS=1` to (re)write `.err` files.

use riskstl::stl::{parse, ParseOptions};
use std::path::{Path, PathBuf};

fn fixtures(dir: &str) -> Vec<PathBuf> {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("tests/fixtures")
        .join(dir);
    let mut files: Vec<PathBuf> = std::fs::read_dir(&root)
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|e| e == "stl"))
        .collect();
    files.sort();
    files
}

fn options(src: &str) -> ParseOptions {
    let mut opts = ParseOptions::default();
    for line in src.lines() {
        let Some(rest) = line.strip_prefix("#!") else {
            continue;
        };
        let (key, value) = rest.split_once('=').expect("#! key = value");
        let value = value.trim();
        match key.trim() {
            "dt" => opts.dt = value.parse().unwrap(),
            "max_depth" => opts.max_depth = value.parse().unwrap(),
            "variables" => {
                opts.variables = Some(value.split(',').map(|v| v.trim().to_string()).collect())
            }
            other => panic!("unknown directive {other}"),
        }
    }
    opts
}

#[test]
fn valid_fixtures_parse_and_round_trip() {
    let files = fixtures("valid");
    assert!(files.len() >= 7);
    for path in files {
        let src = std::fs::read_to_string(&path).unwrap();
        let opts = options(&src);
        let spec = parse(&src, &opts)
            .unwrap_or_else(|e| panic!("{}:\n{}", path.display(), e.render(&src)));
        // print with names and time units, parse again with the same variables
        let text = spec
            .formula
            .display_with(&spec.variables, spec.dt)
            .to_string();
        let again = ParseOptions {
            variables: Some(spec.variables.clone()),
            ..opts
        };
        let back = parse(&text, &again)
            .unwrap_or_else(|e| panic!("{}: reprint {text}\n{}", path.display(), e.render(&text)));
        let mut plain = spec.formula.clone();
        plain.for_each_predicate_mut(|p| {
            p.delta = None;
            p.origin = None;
        });
        assert_eq!(back.formula, plain, "{}", path.display());
    }
}

#[test]
fn invalid_fixtures_fail_with_pinned_messages() {
    let bless = std::env::var("BLESS").is_ok();
    let mut kinds = Vec::new();
    for path in fixtures("invalid") {
        let src = std::fs::read_to_string(&path).unwrap();
        let err = match parse(&src, &options(&src)) {
            Ok(_) => panic!("{} parsed", path.display()),
            Err(e) => e,
        };
        let got = format!("kind: {:?}\n{}\n", err.kind, err.render(&src));
        let err_path = path.with_extension("err");
        if bless {
            std::fs::write(&err_path, &got).unwrap();
        }
        let want = std::fs::read_to_string(&err_path)
            .unwrap_or_else(|_| panic!("missing {}", err_path.display()));
        assert_eq!(got, want, "{}", path.display());
        kinds.push(format!("{:?}", err.kind));
    }
    for kind in [
        "UnexpectedCharacter",
        "InvalidNumber",
        "NumberOutOfRange",
        "UnexpectedToken",
        "UnexpectedEnd",
        "UnclosedParen",
        "UnclosedInterval",
        "MissingInterval",
        "NegativeBound",
        "ReversedInterval",
        "NotMultipleOfDt",
        "IntervalTooLarge",
        "NonLinear",
        "DivisionByZero",
        "ExpectedFormula",
        "ExpectedExpression",
        "ChainedComparison",
        "UndefinedName",
        "UnknownVariable",
        "BadPositionalVariable",
        "DuplicateDefinition",
        "NameClash",
        "UnusedDefinition",
        "MissingFormula",
        "InvalidDelta",
        "MisplacedMargin",
        "TooDeep",
        "TooLarge",
        "InvalidOptions",
    ] {
        assert!(kinds.iter().any(|k| k == kind), "no fixture for {kind}");
    }
}

#[test]
fn paper_formula_structure() {
    let path =
        Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/fixtures/valid/paper_ex_formula.stl");
    let src = std::fs::read_to_string(path).unwrap();
    let spec = parse(&src, &options(&src)).unwrap();
    assert_eq!(spec.variables, vec!["x1", "y1", "x2", "y2"]);
    assert_eq!(spec.formula.horizon(), 30); // 3 s at dt = 0.1
    let preds = spec.formula.predicates();
    assert_eq!(preds.len(), 16);
    let origins: Vec<String> = preds
        .iter()
        .map(|(p, _)| p.origin.clone().unwrap())
        .collect();
    let expect: Vec<String> = (1..=16).map(|i| format!("alpha{i}")).collect();
    assert_eq!(origins, expect);
    let deltas: Vec<Option<f64>> = preds.iter().map(|(p, _)| p.delta).collect();
    let mut want = vec![Some(0.1); 8];
    want.extend([Some(0.5); 4]);
    want.extend([None; 4]);
    assert_eq!(deltas, want);
    // alpha_13 = 1 - x1 + x2
    assert_eq!(preds[12].0.coeffs, vec![(0, -1.0), (2, 1.0)]);
    assert_eq!(preds[12].0.constant, 1.0);
    // alpha_1 = -x1 - 0.5
    assert_eq!(preds[0].0.coeffs, vec![(0, -1.0)]);
    assert_eq!(preds[0].0.constant, -0.5);
}
