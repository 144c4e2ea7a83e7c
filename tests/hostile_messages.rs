//! Issue 12, items 15, 16, 18–23: messages stay short and readable, whatever the input,
//! and inputs that used to be accepted silently are errors. Library calls and the
//! `riskstl` binary as a subprocess.

use riskstl::stl::{parse, ParseOptions, Trace, TraceError};
use riskstl::system::{Disturbance, NoiseModel};
use std::path::PathBuf;
use std::process::{Command, Output};

fn riskstl(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_riskstl"))
        .args(args)
        .output()
        .expect("run riskstl")
}

fn temp_file(name: &str, content: &[u8]) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("riskstl-messages-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join(name);
    std::fs::write(&path, content).unwrap();
    path
}

// ---- item 18: a long one-line input is not echoed whole ----

/// The excerpt line and the caret line of a rendered error; the character at the caret.
fn excerpt_and_caret(text: &str) -> (String, char) {
    let lines: Vec<&str> = text.lines().collect();
    let col = lines[4].find('^').expect("a caret");
    (
        lines[3].to_string(),
        lines[3][col..].chars().next().unwrap(),
    )
}

#[test]
fn parse_error_excerpt_is_cut_around_the_caret() {
    // an error far into a long line: cut on both sides, the caret on the offending ')'
    let long = format!(
        "{}x >= 0 ) {}",
        "x >= 0 & ".repeat(500_000),
        "y".repeat(5_000_000)
    );
    let e = parse(&long, &ParseOptions::default()).unwrap_err();
    let text = e.render(&long);
    assert!(text.len() < 1000, "{} bytes", text.len());
    let (line, at) = excerpt_and_caret(&text);
    assert!(
        line.starts_with("1 | ...") && line.ends_with("..."),
        "{line}"
    );
    assert_eq!(at, ')', "{text}");
    // a span longer than the window (a 5 MB word) is cut too
    let word = format!("x >= 0 & {}", "y".repeat(5_000_000));
    let text = parse(&word, &ParseOptions::default())
        .unwrap_err()
        .render(&word);
    assert!(text.len() < 1000, "{} bytes", text.len());
    assert_eq!(excerpt_and_caret(&text).1, 'y');
    // a short input is shown whole, as before
    let e = parse("x >= 0 )", &ParseOptions::default()).unwrap_err();
    assert!(e.render("x >= 0 )").contains("1 | x >= 0 )"));
}

#[test]
fn cli_error_on_a_10_mb_line_is_short() {
    let file = temp_file(
        "long.stl",
        format!("x >= 0 & {}$", "y".repeat(10_000_000)).as_bytes(),
    );
    let out = riskstl(&["parse", &format!("@{}", file.display())]);
    assert_eq!(out.status.code(), Some(2));
    assert!(
        out.stderr.len() < 2000,
        "{} bytes of stderr",
        out.stderr.len()
    );
}

// ---- item 19: short round-trip floats ----

#[test]
fn numbers_in_messages_are_short() {
    for (src, want) in [
        ("x[1e300] >= 0", "x[1e300]"),
        ("G[0, 1e300] x >= 0", "1e300"),
        ("let a [delta = 1e300] = x >= 0; a", "delta = 1e300"),
    ] {
        let e = parse(src, &ParseOptions::default()).unwrap_err();
        let text = e.render(src);
        assert!(text.contains(want), "{text}");
        assert!(!text.contains("000000000000"), "{text}");
    }
    let e = Disturbance::on_states(2, &[0], -1e300, NoiseModel::Gaussian).unwrap_err();
    assert!(e.to_string().contains("-1e300"), "{e}");
    let e = riskstl::risk::RiskMeasure::Var { delta: 1e300 }
        .from_samples(&[1.0])
        .unwrap_err();
    assert!(
        e.to_string().contains("1e300") && e.to_string().len() < 200,
        "{e}"
    );
}

// ---- item 20: flag errors are not "invalid model" ----

#[test]
fn milp_flag_errors_name_the_flag() {
    let mps = temp_file(
        "m.mps",
        b"NAME m\nROWS\n N obj\n G c1\nCOLUMNS\n x obj 1 c1 1\nRHS\n rhs c1 1\nENDATA\n",
    );
    let m = mps.to_str().unwrap();
    for args in [
        vec!["milp", "solve", m, "--settings", "[]"],
        vec!["milp", "solve", m, "--settings", r#"{"node_limit": -1}"#],
        vec!["milp", "solve", m, "--time-limit", "-1"],
        vec!["milp", "solve", m, "--gap", "NaN"],
    ] {
        let out = riskstl(&args);
        let err = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(2), "{args:?}: {err}");
        assert!(!err.contains("invalid model"), "{args:?}: {err}");
    }
}

// ---- item 21: predicates as the user wrote them ----

#[test]
fn risk_and_tighten_messages_print_predicates_as_written() {
    let sys = temp_file(
        "sys.json",
        br#"{"variables":["px","vx"],"inputs":["u"],"A":[[1,0.1],[0,1]],"B":[[0],[0.1]],"dt":0.1,
            "disturbance":{"cov":[[0,0],[0,0.01]],"distribution":"gaussian"}}"#,
    );
    let out = riskstl(&[
        "tighten",
        "G[0,0.2] !(px >= 0.5)",
        "--system",
        sys.to_str().unwrap(),
    ]);
    assert!(out.status.success());
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(v["margins"][0]["predicate"], "!(px - 0.5 >= 0)");
}

// ---- item 22: a UTF-8 BOM before the CSV header ----

#[test]
fn csv_with_a_byte_order_mark_reads() {
    let csv = "\u{feff}x,y\n1,2\n3,4\n";
    let t = Trace::from_csv(csv, &["x".to_string()]).unwrap();
    assert_eq!(t.data(), vec![1.0, 3.0]);
    // an invisible character elsewhere is shown escaped
    let e = Trace::from_csv("x\u{200b},y\n1,2\n", &["x".to_string()]).unwrap_err();
    assert!(e.to_string().contains("\\u{200b}"), "{e}");
    let file = temp_file("bom.csv", csv.as_bytes());
    let out = riskstl(&["eval", "G[0,1] x >= 0", "--trace", file.to_str().unwrap()]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
}

#[test]
fn csv_messages_are_cut() {
    let header: Vec<String> = (0..100_000).map(|i| format!("c{i}")).collect();
    let csv = format!("{}\n", header.join(","));
    match Trace::from_csv(&csv, &["x".to_string()]) {
        Err(e @ TraceError::MissingColumn { .. }) => {
            assert!(e.to_string().len() < 300, "{} bytes", e.to_string().len())
        }
        other => panic!("{other:?}"),
    }
}

// ---- items 15, 16: linear in the number of variables and columns ----

/// 200 000 distinct variables (quadratic before: 53 s) and a 200 000-column CSV (29 s):
/// the results are checked, the speed is in the benchmarks.
#[test]
fn many_variables_and_columns() {
    let names: Vec<String> = (0..200_000).map(|i| format!("v{i}")).collect();
    let src = names
        .iter()
        .map(|v| format!("{v} >= 0"))
        .collect::<Vec<_>>()
        .join(" & ");
    let spec = parse(&src, &ParseOptions::default()).unwrap();
    assert_eq!(spec.variables, names);
    let csv = format!(
        "{}\n{}\n",
        names.join(","),
        (0..names.len())
            .map(|i| (i % 5).to_string())
            .collect::<Vec<_>>()
            .join(",")
    );
    let t = Trace::from_csv(&csv, &names).unwrap();
    assert_eq!(t.len(), 1);
    // robustness of the conjunction = min over i of (i mod 5) = 0
    assert_eq!(riskstl::stl::robustness(&spec.formula, &t, 0).unwrap(), 0.0);
    // listing known variables in an error stays short
    let e = parse(
        "w >= 0",
        &ParseOptions {
            variables: Some(names),
            ..ParseOptions::default()
        },
    )
    .unwrap_err();
    assert!(e.render("w >= 0").len() < 1000);
}

// ---- item 23: accepted silently before ----

#[test]
fn silently_accepted_inputs_are_errors() {
    let e = parse("x >= 0 margin[]", &ParseOptions::default()).unwrap_err();
    assert!(e.render("x >= 0 margin[]").contains("the list is empty"));
    // duplicate states, also with variance 0 (the diagonal cannot tell a repeat)
    for v in [0.0, 0.5] {
        let e = Disturbance::on_states(3, &[1, 1], v, NoiseModel::Gaussian).unwrap_err();
        assert!(e.to_string().contains("repeated"), "{e}");
    }
}

#[test]
fn scenario_with_duplicate_disturbed_states_is_an_error() {
    let text = riskstl::scenario::presets::preset_json("paper").expect("paper preset");
    let mut v: serde_json::Value = serde_json::from_str(text).unwrap();
    let d = &mut v["disturbance"];
    let states = d["states"].as_array().cloned().unwrap_or_default();
    assert!(
        !states.is_empty(),
        "paper preset names its disturbed states: {d}"
    );
    let mut twice = states.clone();
    twice.push(states[0].clone());
    d["states"] = serde_json::Value::Array(twice);
    let s = riskstl::scenario::Scenario::from_json(&v.to_string()).unwrap();
    let Err(e) = s.prepare() else {
        panic!("duplicate state accepted")
    };
    assert!(e.to_string().contains("listed twice"), "{e}");
}

/// Found by tests/fuzz.rs: a serde error quoted a long string value whole, and the field
/// path held a long map key whole.
#[test]
fn scenario_errors_do_not_echo_long_values_or_keys() {
    let text = riskstl::scenario::presets::preset_json("paper").expect("paper preset");
    let mut v: serde_json::Value = serde_json::from_str(text).unwrap();
    let long = "k".repeat(10_000);
    v["risk_bounds"]["definitions"] = serde_json::json!({ long.clone(): "not a number" });
    let e = riskstl::scenario::Scenario::from_json(&v.to_string()).unwrap_err();
    assert!(e.to_string().len() < 1000, "{} bytes", e.to_string().len());
    let mut v: serde_json::Value = serde_json::from_str(text).unwrap();
    v["control_period"] = serde_json::json!(long);
    let e = riskstl::scenario::Scenario::from_json(&v.to_string()).unwrap_err();
    assert!(e.to_string().len() < 1000, "{} bytes", e.to_string().len());
    assert!(e.to_string().contains("column"), "{e}");
}
