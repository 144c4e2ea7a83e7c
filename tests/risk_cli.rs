//! `riskstl tighten` and `riskstl risk` end to end (formulas given as JSON ASTs so the test
//! does not depend on the text parser).
use riskstl::stl::{Formula, Interval, Predicate};
use serde_json::Value;
use std::path::PathBuf;
use std::process::Command;

fn tmp(name: &str, contents: &str) -> PathBuf {
    let p = std::env::temp_dir().join(format!("riskstl-risk-cli-{}-{name}", std::process::id()));
    std::fs::write(&p, contents).unwrap();
    p
}

fn run(args: &[&str]) -> (i32, String, String) {
    let out = Command::new(env!("CARGO_BIN_EXE_riskstl"))
        .args(args)
        .output()
        .unwrap();
    (
        out.status.code().unwrap_or(-1),
        String::from_utf8_lossy(&out.stdout).into_owned(),
        String::from_utf8_lossy(&out.stderr).into_owned(),
    )
}

fn pred(constant: f64) -> Predicate {
    Predicate {
        coeffs: vec![(0, 1.0)],
        constant,
        margin: vec![],
        delta: None,
        origin: None,
    }
}

fn always_x_nonneg() -> String {
    let f = Formula::Always(Interval { a: 0, b: 2 }, Box::new(Formula::Pred(pred(0.0))));
    serde_json::to_string(&f).unwrap()
}

/// x⁺ = x + u + w, Var w = 1: σ_k = √k.
const SYSTEM: &str = r#"{"variables": ["x"], "inputs": ["u"], "A": [[1.0]], "B": [[1.0]],
  "dt": 0.5, "disturbance": {"mean": [0.2], "cov": [[1.0]]}}"#;

fn margins(stdout: &str) -> Vec<(usize, f64)> {
    let v: Value = serde_json::from_str(stdout).unwrap();
    v["margins"]
        .as_array()
        .unwrap()
        .iter()
        .map(|m| {
            (
                m["step"].as_u64().unwrap() as usize,
                m["margin"].as_f64().unwrap(),
            )
        })
        .collect()
}

#[test]
fn tighten_prints_margins_per_step() {
    let sys = tmp("sys1.json", SYSTEM);
    let s = sys.to_str().unwrap();
    let f = always_x_nonneg();
    let (code, out, err) = run(&["tighten", &f, "--system", s, "--delta", "0.1"]);
    assert_eq!(code, 0, "{err}");
    // Δ = 3: margins 0, 3, 3√2 at steps 0, 1, 2.
    let want = [(0, 0.0), (1, 3.0), (2, 3.0 * 2f64.sqrt())];
    let got = margins(&out);
    assert_eq!(got.len(), 3);
    assert!(
        got.iter()
            .zip(want)
            .all(|(g, w)| g.0 == w.0 && (g.1 - w.1).abs() < 1e-12),
        "{got:?}"
    );
    let v: Value = serde_json::from_str(&out).unwrap();
    assert!(v["formula"].is_string());
    // --saturate-after 0.5 s = 1 step at dt = 0.5; gauss-var: Φ⁻¹(0.9) √k.
    let (code, out, _) = run(&[
        "tighten",
        &f,
        "--system",
        s,
        "--delta",
        "0.1",
        "--saturate-after",
        "0.5",
        "--measure",
        "gauss-var",
        "--ast",
    ]);
    assert_eq!(code, 0);
    let z = 1.281_551_565_544_600_4;
    let got = margins(&out);
    assert!(
        (got[1].1 - z).abs() < 1e-9 && (got[2].1 - z).abs() < 1e-9,
        "{got:?}"
    );
    let v: Value = serde_json::from_str(&out).unwrap();
    let ast: Formula = serde_json::from_value(v["ast"].clone()).unwrap();
    let Formula::Always(_, g) = ast else { panic!() };
    let Formula::Pred(p) = *g else { panic!() };
    assert_eq!(p.margin.len(), 3);
}

/// STL text with a per-definition risk bound: `a` (δ = 0.2, Δ = 2) and `x <= 5` (default
/// δ = 0.1, Δ = 3); dt = 0.5 maps [0, 1] to steps 0..=2.
#[test]
fn tighten_text_formula_with_delta_annotation() {
    let sys = tmp("sys4.json", SYSTEM);
    let s = sys.to_str().unwrap();
    let f = "let a [delta = 0.2] = x >= 1; G[0, 1] a & F[0.5, 1] (x <= 5)";
    let (code, out, err) = run(&["tighten", f, "--system", s, "--delta", "0.1"]);
    assert_eq!(code, 0, "{err}");
    let got = margins(&out);
    let r2 = 2f64.sqrt();
    let want = [
        (0, 0.0),
        (1, 2.0),
        (2, 2.0 * r2),
        (0, 0.0),
        (1, 3.0),
        (2, 3.0 * r2),
    ];
    assert_eq!(got.len(), 6, "{out}");
    for (g, w) in got.iter().zip(want) {
        assert!(g.0 == w.0 && (g.1 - w.1).abs() < 1e-12, "{got:?}");
    }
    let v: Value = serde_json::from_str(&out).unwrap();
    let text = v["formula"].as_str().unwrap();
    assert!(text.contains('x') && text.contains("margin"), "{text}");
    let names: Vec<&str> = v["margins"]
        .as_array()
        .unwrap()
        .iter()
        .map(|m| m["predicate"].as_str().unwrap())
        .collect();
    assert!(
        names.iter().all(|n| n.contains('x') && !n.contains("x[0]")),
        "{names:?}"
    );
    // A parse error is rendered and exits with 2.
    let (code, _, err) = run(&["tighten", "G[0, 1] (x >=", "--system", s]);
    assert_eq!(code, 2);
    assert!(!err.is_empty());
}

#[test]
fn tighten_rejects_bad_input() {
    let sys = tmp("sys2.json", SYSTEM);
    let s = sys.to_str().unwrap();
    let f = always_x_nonneg();
    let (code, _, err) = run(&["tighten", &f, "--system", s, "--delta", "1.5"]);
    assert_eq!(code, 2);
    assert!(err.contains("delta"), "{err}");
    let (code, _, err) = run(&["tighten", &f, "--system", s, "--measure", "magic"]);
    assert_eq!(code, 2);
    assert!(err.contains("magic"), "{err}");
    assert_eq!(run(&["tighten", &f]).0, 2);
    let bad = tmp(
        "sys3.json",
        r#"{"variables": ["x"], "A": [[1.0, 2.0]], "dt": 1.0,
        "disturbance": {"mean": [0.0], "cov": [[1.0]]}}"#,
    );
    let (code, _, err) = run(&["tighten", &f, "--system", bad.to_str().unwrap()]);
    assert_eq!(code, 2);
    assert!(err.contains("A: row 0"), "{err}");
    let no_w = tmp(
        "sys5.json",
        r#"{"variables": ["x"], "A": [[1.0]], "B": [[1.0]], "dt": 1.0}"#,
    );
    let (code, _, err) = run(&["tighten", &f, "--system", no_w.to_str().unwrap()]);
    assert_eq!(code, 2);
    assert!(err.contains("no disturbance"), "{err}");
}

#[test]
fn risk_of_sampled_runs() {
    // Four runs of x at steps 0, 1: −α(x_0) = 1 − x_0 = 1, 0, −1, −2 (also as text below).
    let runs = tmp(
        "runs1.json",
        r#"{"variables": ["x"], "runs": [[[0.0],[5.0]], [[1.0],[5.0]], [[2.0],[5.0]], [[3.0],[5.0]]]}"#,
    );
    let r = runs.to_str().unwrap();
    let f = serde_json::to_string(&Formula::Pred(pred(-1.0))).unwrap();
    let (code, out, err) = run(&[
        "risk",
        &f,
        "--runs",
        r,
        "--measure",
        "cvar",
        "--delta",
        "0.5",
    ]);
    assert_eq!(code, 0, "{err}");
    let v: Value = serde_json::from_str(&out).unwrap();
    // CVaR_0.5 of {1, 0, −1, −2} is the mean of the upper half: 0.5.
    assert!((v["value"].as_f64().unwrap() - 0.5).abs() < 1e-12, "{out}");
    assert_eq!(v["atom"]["step"], 0);
    assert_eq!(v["atom"]["polarity"], "positive");
    let (code, out2, err) = run(&[
        "risk",
        "x >= 1",
        "--runs",
        r,
        "--measure",
        "cvar",
        "--delta",
        "0.5",
    ]);
    assert_eq!(code, 0, "{err}");
    let v2: Value = serde_json::from_str(&out2).unwrap();
    assert_eq!(v2["value"], v["value"]);
    let top = serde_json::to_string(&Formula::True).unwrap();
    let (code, out, _) = run(&["risk", &top, "--runs", r, "--measure", "expectation"]);
    assert_eq!(code, 0);
    let v: Value = serde_json::from_str(&out).unwrap();
    assert_eq!(
        (v["value"].as_str(), v["atom"].is_null()),
        (Some("-inf"), true)
    );
    let ragged = tmp(
        "runs2.json",
        r#"{"variables": ["x"], "runs": [[[0.0],[1.0, 2.0]]]}"#,
    );
    let (code, _, err) = run(&[
        "risk",
        &f,
        "--runs",
        ragged.to_str().unwrap(),
        "--delta",
        "0.1",
    ]);
    assert_eq!(code, 2);
    assert!(err.contains("run 0 step 1"), "{err}");
    let (code, _, err) = run(&["risk", &f, "--runs", r, "--measure", "cvar"]);
    assert_eq!(code, 2);
    assert!(err.contains("--delta"), "{err}");
}
