//! The `riskstl parse` and `riskstl eval` commands, run as a subprocess.

use std::path::PathBuf;
use std::process::{Command, Output};

fn riskstl(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_riskstl"))
        .args(args)
        .output()
        .expect("run riskstl")
}

fn json(out: &Output) -> serde_json::Value {
    assert!(
        out.status.success(),
        "stderr: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    serde_json::from_slice(&out.stdout).expect("JSON on stdout")
}

/// A file with `content` in a fresh temporary directory.
fn temp_file(name: &str, content: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("riskstl-cli-{}-{name}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join(name);
    std::fs::write(&path, content).unwrap();
    path
}

#[test]
fn parse_prints_nnf_len_predicates_and_variables() {
    let out = riskstl(&["parse", "!(F[0,0.3] x >= 1 -> y < 2)", "--dt", "0.1"]);
    let v = json(&out);
    // NNF of !(a -> b) is a & !b; len = 0.3 / 0.1 = 3 steps
    assert_eq!(v["nnf"], "F[0, 0.3] x - 1 >= 0 & !(-y + 2 >= 0)");
    assert_eq!(v["len"], 3);
    assert_eq!(v["variables"], serde_json::json!(["x", "y"]));
    let preds = v["predicates"].as_array().unwrap();
    assert_eq!(preds.len(), 2);
    assert_eq!(preds[0]["coeffs"], serde_json::json!([[0, 1.0]]));
    assert_eq!(preds[0]["constant"], -1.0);
    assert_eq!(preds[0]["negated"], false);
    assert_eq!(preds[1]["coeffs"], serde_json::json!([[1, -1.0]]));
    assert_eq!(preds[1]["negated"], true);
}

#[test]
fn parse_reads_formula_files_with_definitions() {
    let file = temp_file(
        "spec.stl",
        "let goal [delta = 0.5] = x >= 2;\nF[0,2] goal\n",
    );
    let arg = format!("@{}", file.display());
    let v = json(&riskstl(&["parse", &arg]));
    assert_eq!(v["len"], 2);
    assert_eq!(v["predicates"][0]["delta"], 0.5);
    assert_eq!(v["predicates"][0]["origin"], "goal");
}

#[test]
fn eval_prints_satisfaction_robustness_and_signal() {
    // x = 1, -2, 3, 0.5 ; y = 2, 1, -1, 3 (the t column is ignored)
    let csv = "t,x,y\n0,1,2\n0.1,-2,1\n0.2,3,-1\n0.3,0.5,3\n";
    let trace = temp_file("trace.csv", csv);
    let path = trace.to_str().unwrap();
    let f = "G[0,0.1] (x >= -3) & F[0.1,0.2] y >= 0";
    let v = json(&riskstl(&[
        "eval", f, "--trace", path, "--dt", "0.1", "--signal",
    ]));
    // t=0: min(min(4, 1), max(1, -1)) = 1 ; t=1: min(min(1, 6), max(-1, 3)) = 1
    assert_eq!(v["satisfied"], true);
    assert_eq!(v["robustness"], 1.0);
    assert_eq!(v["signal"], serde_json::json!([1.0, 1.0]));
    let v = json(&riskstl(&["eval", "x >= 2 | y >= 3", "--trace", path]));
    assert_eq!(v["satisfied"], false);
    assert_eq!(v["robustness"], -1.0);
    assert!(v.get("signal").is_none());
}

#[test]
fn user_errors_exit_with_code_2_and_a_caret() {
    let out = riskstl(&["parse", "G[0, 3 x >= 0"]);
    assert_eq!(out.status.code(), Some(2));
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(
        err,
        "error: unclosed interval: expected ']', found 'x'\n --> line 1, column 2\n  |\n\
         1 | G[0, 3 x >= 0\n  |  ^ expected ']' to close the interval opened here\n"
    );
    assert!(out.stdout.is_empty());

    let trace = temp_file("short.csv", "x\n1\n2\n");
    let path = trace.to_str().unwrap();
    let out = riskstl(&["eval", "G[0,5] x >= 0", "--trace", path]);
    assert_eq!(out.status.code(), Some(2));
    assert_eq!(
        String::from_utf8_lossy(&out.stderr),
        "trace has 2 steps but the formula needs 6\n"
    );
    let out = riskstl(&["eval", "y >= 0", "--trace", path]);
    assert_eq!(out.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&out.stderr).contains("the CSV has no column 'y'"));
    for args in [
        &["eval", "x >= 0"][..],
        &["parse"][..],
        &["parse", "x >= 0", "--bogus", "1"][..],
        &["parse", "x >= 0", "--dt", "abc"][..],
        &["parse", "@/nonexistent/file.stl"][..],
    ] {
        assert_eq!(riskstl(args).status.code(), Some(2), "{args:?}");
    }
}

/// Exit code 2, nothing on stdout, and exactly `message` (plus a newline) on stderr.
fn user_error(args: &[&str], message: &str) {
    let out = riskstl(args);
    assert_eq!(out.status.code(), Some(2), "{args:?}");
    assert!(out.stdout.is_empty(), "{args:?}");
    assert_eq!(
        String::from_utf8_lossy(&out.stderr),
        format!("{message}\n"),
        "{args:?}"
    );
}

/// A usage error (clap's): exit code 2, nothing on stdout, and on stderr an `error:` line
/// containing every fragment, and a pointer to `--help`.
fn usage_error(args: &[&str], fragments: &[&str]) {
    let out = riskstl(args);
    assert_eq!(out.status.code(), Some(2), "{args:?}");
    assert!(out.stdout.is_empty(), "{args:?}");
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(err.starts_with("error: "), "{args:?}: {err}");
    for f in fragments {
        assert!(err.contains(f), "{args:?}: {err} lacks {f}");
    }
    assert!(err.contains("--help"), "{args:?}: {err}");
}

#[test]
fn every_user_error_is_rendered_with_exit_code_2() {
    let ok = temp_file("ok.csv", "t,x\n0,1\n1,2\n");
    let ok = ok.to_str().unwrap();
    // bad formula: rendered with the caret, column in characters after '≥'
    user_error(
        &["eval", "x ≥ 0 ∧ $", "--trace", ok],
        "error: unexpected character '$'\n --> line 1, column 9\n  |\n\
         1 | x ≥ 0 ∧ $\n  |         ^ this character is not part of the STL syntax",
    );
    // formula file missing
    user_error(
        &["parse", "@/nonexistent/f.stl"],
        "cannot read /nonexistent/f.stl: No such file or directory (os error 2)",
    );
    // trace file missing
    user_error(
        &["eval", "x >= 0", "--trace", "/nonexistent/t.csv"],
        "cannot read /nonexistent/t.csv: No such file or directory (os error 2)",
    );
    // bad CSV: a ragged row, a non-number, an empty file
    for (name, content, message) in [
        (
            "ragged.csv",
            "x,y\n1\n",
            "line 2: expected 2 fields, found 1",
        ),
        (
            "nan.csv",
            "x\n1\nabc\n",
            "line 3, column 'x': 'abc' is not a finite number",
        ),
        (
            "empty.csv",
            "",
            "the CSV is empty: expected a header line with the variable names",
        ),
        (
            "dup.csv",
            "x,x\n1,2\n",
            "the CSV header names column 'x' twice",
        ),
    ] {
        let path = temp_file(name, content);
        let path = path.to_str().unwrap();
        user_error(
            &["eval", "x >= 0", "--trace", path],
            &format!("{path}: {message}"),
        );
    }
    // missing column
    user_error(
        &["eval", "y >= 0", "--trace", ok],
        &format!("{ok}: the CSV has no column 'y' (header: t,x)"),
    );
    // --dt not positive or not a number, or without a value: usage errors naming the flag
    for (dt, why) in [
        ("0", "0 is not positive"),
        ("-0.5", "-0.5 is not positive"),
        ("inf", "expected a finite number"),
        ("abc", "expected a finite number"),
    ] {
        usage_error(
            &["eval", "x >= 0", "--trace", ok, "--dt", dt],
            &[&format!("invalid value '{dt}' for '--dt <SECONDS>': {why}")],
        );
    }
    usage_error(
        &["parse", "x >= 0", "--dt"],
        &["a value is required for '--dt <SECONDS>'"],
    );
    // unknown options, also as the last argument, with a suggestion
    usage_error(
        &["eval", "x >= 0", "--trace", ok, "--sigal"],
        &[
            "unexpected argument '--sigal'",
            "a similar argument exists: '--signal'",
        ],
    );
    usage_error(
        &["parse", "x >= 0", "--dtt=0.1"],
        &[
            "unexpected argument '--dtt'",
            "a similar argument exists: '--dt'",
        ],
    );
    // missing pieces
    usage_error(
        &["parse"],
        &["required arguments were not provided", "<FORMULA>"],
    );
    usage_error(
        &["eval", "x >= 0"],
        &["required arguments were not provided", "--trace <FILE.csv>"],
    );
    usage_error(
        &["eval", "x", ">=", "0", "--trace", ok],
        &["unexpected argument '>='"],
    );
    // the trace is too short for len(φ) = 2
    user_error(
        &["eval", "F[0,2] x >= 0", "--trace", ok],
        "trace has 2 steps but the formula needs 3",
    );
    // interval not on the dt grid
    user_error(
        &["eval", "G[0,0.15] x >= 0", "--trace", ok, "--dt", "0.1"],
        "error: interval endpoint 0.15 is not a multiple of dt = 0.1\n --> line 1, column 5\n  |\n\
         1 | G[0,0.15] x >= 0\n  |     ^^^^ intervals are in time units and must fall on sampling steps",
    );
}

#[test]
fn formulas_without_variables_evaluate_on_any_trace() {
    let ok = temp_file("novars.csv", "t,x\n0,1\n1,2\n2,3\n");
    let v = json(&riskstl(&[
        "eval",
        "G[0,2] true",
        "--trace",
        ok.to_str().unwrap(),
        "--signal",
    ]));
    assert_eq!(v["satisfied"], true);
    assert_eq!(v["robustness"], "inf");
    assert_eq!(v["signal"], serde_json::json!(["inf"]));
    let out = riskstl(&["eval", "F[0,3] false", "--trace", ok.to_str().unwrap()]);
    assert_eq!(out.status.code(), Some(2));
}
