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
    assert_eq!(preds[0]["coeffs"], serde_json::json!([1.0, 0.0]));
    assert_eq!(preds[0]["constant"], -1.0);
    assert_eq!(preds[0]["negated"], false);
    assert_eq!(preds[1]["coeffs"], serde_json::json!([0.0, -1.0]));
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
