//! Issue 12, items 1–3, 5 and 10–13: every input-sized allocation is bounded by a
//! documented limit checked up front (or streamed), and no non-finite intermediate value
//! becomes a silent margin of 0. Library calls and the `riskstl` binary as a subprocess.

use nalgebra::{DMatrix, DVector};
use riskstl::risk::tighten::{MAX_MARGINS, MAX_SAMPLES, MAX_SAMPLE_VALUES};
use riskstl::risk::{tighten, RiskError, TighteningMethod, TighteningSettings};
use riskstl::stl::{parse, Formula, Interval, ParseOptions, Predicate};
use riskstl::system::{Disturbance, LinearSystem, NoiseModel};
use std::path::PathBuf;
use std::process::{Command, Output};

fn riskstl(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_riskstl"))
        .args(args)
        .output()
        .expect("run riskstl")
}

fn stderr(out: &Output) -> String {
    String::from_utf8_lossy(&out.stderr).into_owned()
}

/// A user error: exit 2 (never 101 = panic, 134 = abort) with `needle` in the message.
fn user_error(out: &Output, needle: &str) {
    assert_eq!(out.status.code(), Some(2), "stderr: {}", stderr(out));
    assert!(stderr(out).contains(needle), "stderr: {}", stderr(out));
}

fn temp_file(name: &str, content: &[u8]) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("riskstl-hostile-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join(name);
    std::fs::write(&path, content).unwrap();
    path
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

fn always(b: usize, f: Formula) -> Formula {
    Formula::Always(Interval { a: 0, b }, Box::new(f))
}

fn scalar(a: f64) -> LinearSystem {
    LinearSystem::new(
        vec!["x".into()],
        vec!["u".into()],
        DMatrix::from_element(1, 1, a),
        DMatrix::from_element(1, 1, 1.0),
        1.0,
    )
    .unwrap()
}

fn gaussian(n: usize, var: f64) -> Disturbance {
    Disturbance::new(
        DVector::zeros(n),
        DMatrix::identity(n, n) * var,
        NoiseModel::Gaussian,
    )
    .unwrap()
}

fn empirical(samples: usize) -> TighteningSettings {
    TighteningSettings {
        method: TighteningMethod::Empirical,
        samples,
        ..Default::default()
    }
}

const SYSTEM_1D: &str = r#"{"variables":["x"],"inputs":["u"],"A":[[1.0]],"B":[[1.0]],"dt":0.1,
  "disturbance":{"cov":[[1.0]],"distribution":"gaussian"}}"#;

// ---- item 1: sample counts ----

#[test]
fn sample_counts_beyond_the_limits_are_errors_before_any_allocation() {
    let sys = scalar(1.0);
    let w = gaussian(1, 1.0);
    let f = always(2, Formula::Pred(pred(&[(0, 1.0)], 0.0)));
    for samples in [0, MAX_SAMPLES + 1, usize::MAX] {
        let e = tighten(&f, &sys, &w, &empirical(samples), 0).unwrap_err();
        assert!(e.to_string().contains("samples"), "{e}");
    }
    // samples x states above MAX_SAMPLE_VALUES: 10^7 samples of 8 states (the scenario
    // range allows 10^7 samples) is refused up front, not after allocating 640 MB.
    let n = 8;
    assert!(MAX_SAMPLES * n > MAX_SAMPLE_VALUES);
    let big = LinearSystem::new(
        (0..n).map(|i| format!("x{i}")).collect(),
        vec!["u".into()],
        DMatrix::identity(n, n),
        DMatrix::zeros(n, 1),
        1.0,
    )
    .unwrap();
    let e = tighten(&f, &big, &gaussian(n, 1.0), &empirical(MAX_SAMPLES), 0).unwrap_err();
    assert!(e.to_string().contains("samples x states"), "{e}");
}

#[test]
fn cli_sample_counts_are_user_errors() {
    let system = temp_file("sys1.json", SYSTEM_1D.as_bytes());
    let s = system.to_str().unwrap();
    for n in ["18446744073709551615", "1000000000"] {
        let out = riskstl(&[
            "tighten",
            "G[0,0.2] x >= 0",
            "--system",
            s,
            "--measure",
            "empirical",
            "--samples",
            n,
        ]);
        user_error(&out, "samples");
    }
}

/// Streaming the samples step by step keeps the statistics: with A = 1, Σ_W = 1 the
/// prediction error after k steps is N(0, k), so the empirical VaR at δ = 0.1 is
/// Φ⁻¹(0.9)·√k (standard error of the quantile ≈ 0.0086·√k at 40 000 samples).
#[test]
fn streamed_empirical_margins_match_the_closed_form() {
    let sys = scalar(1.0);
    let w = gaussian(1, 1.0);
    let f = always(5, Formula::Pred(pred(&[(0, 1.0)], 0.0)));
    let out = tighten(&f, &sys, &w, &empirical(40_000), 0).unwrap();
    let z = 1.281_551_565_544_600_5; // Φ⁻¹(0.9)
    for e in &out.margins {
        let want = z * (e.step as f64).sqrt();
        assert!(
            (e.margin - want).abs() <= 0.05 * want.max(1e-12),
            "{e:?} vs {want}"
        );
    }
}

// ---- item 2: parse output grows with the formula, not with the variable count ----

#[test]
fn parse_prints_sparse_coefficients() {
    let out = riskstl(&["parse", "x[1000000] >= 0 & x[3] <= 1"]);
    assert!(out.status.success(), "{}", stderr(&out));
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(
        v["predicates"][0]["coeffs"],
        serde_json::json!([[1000000, 1.0]])
    );
    assert_eq!(v["predicates"][1]["coeffs"], serde_json::json!([[3, -1.0]]));
    // 10 000 predicates on distinct variables: dense vectors would be 10^8 numbers.
    let text: Vec<String> = (0..10_000).map(|i| format!("v{i} >= 0")).collect();
    let file = temp_file("distinct.stl", text.join(" & ").as_bytes());
    let arg = format!("@{}", file.display());
    let out = riskstl(&["parse", &arg]);
    assert!(out.status.success(), "{}", stderr(&out));
    // about 250 bytes per predicate and 15 per variable name
    assert!(
        out.stdout.len() < 10_000 * 400,
        "{} bytes",
        out.stdout.len()
    );
}

// ---- item 3: margins per call are bounded ----

#[test]
fn margin_count_is_bounded_up_front_and_a_thousand_conjuncts_work() {
    let sys = scalar(1.0);
    let w = gaussian(1, 1.0);
    let conj = |k: usize| {
        Formula::And(
            (0..k)
                .map(|i| Formula::Pred(pred(&[(0, 1.0)], -(i as f64))))
                .collect(),
        )
    };
    // 1000 conjuncts over 1001 steps: 1 001 000 margins, within MAX_MARGINS
    let ok = tighten(
        &always(1000, conj(1000)),
        &sys,
        &w,
        &TighteningSettings::default(),
        0,
    )
    .unwrap();
    assert_eq!(ok.margins.len(), 1000 * 1001);
    // k = 1000 steps of A = 1, Σ_W = 1: σ = √1000, Δ = 3
    let last = ok.margins.last().unwrap();
    assert_eq!(last.step, 1000);
    assert!((last.margin - 3.0 * 1000f64.sqrt()).abs() < 1e-9);
    let too_many = MAX_MARGINS / 1001 + 1;
    let e = tighten(
        &always(1000, conj(too_many)),
        &sys,
        &w,
        &TighteningSettings::default(),
        0,
    )
    .unwrap_err();
    assert!(e.to_string().contains("margins"), "{e}");
}

/// One `A` and fewer predicates than states takes the vector recursion
/// `σ²_k = Σ_{j<k} vⱼᵀ Σ_W vⱼ`, otherwise the covariance recursion: both equal the
/// closed form for a diagonal system, `σ²_k = Σ_{j<k} Σ_i aᵢ² λᵢ^{2j} s_i`.
#[test]
fn vector_and_covariance_recursions_agree_with_the_closed_form() {
    let lambda = [0.9, 1.1, 0.5];
    let s = [0.2, 0.1, 0.4];
    let sys = LinearSystem::new(
        vec!["a".into(), "b".into(), "c".into()],
        vec!["u".into()],
        DMatrix::from_diagonal(&DVector::from_row_slice(&lambda)),
        DMatrix::zeros(3, 1),
        1.0,
    )
    .unwrap();
    let w = Disturbance::new(
        DVector::zeros(3),
        DMatrix::from_diagonal(&DVector::from_row_slice(&s)),
        NoiseModel::Gaussian,
    )
    .unwrap();
    let coeffs = [(0, 1.0), (1, -2.0), (2, 0.5)];
    let p = Formula::Pred(pred(&coeffs, 0.0));
    let closed = |k: usize| -> f64 {
        let mut v = 0.0;
        for j in 0..k {
            for (i, c) in coeffs.iter().map(|&(_, c)| c).enumerate() {
                v += c * c * lambda[i].powi(2 * j as i32) * s[i];
            }
        }
        3.0 * v.sqrt() // Δ(0.1) = 3
    };
    let one = tighten(
        &always(6, p.clone()),
        &sys,
        &w,
        &TighteningSettings::default(),
        0,
    )
    .unwrap();
    let many = tighten(
        &always(6, Formula::And(vec![p.clone(), p.clone(), p.clone(), p])),
        &sys,
        &w,
        &TighteningSettings::default(),
        0,
    )
    .unwrap();
    for e in &one.margins {
        assert!((e.margin - closed(e.step)).abs() < 1e-12, "{e:?}");
    }
    for e in &many.margins {
        assert!((e.margin - closed(e.step)).abs() < 1e-12, "{e:?}");
    }
}

// ---- item 5: non-UTF-8 arguments ----

#[cfg(unix)]
#[test]
fn non_utf8_arguments_are_usage_errors() {
    use std::ffi::OsStr;
    use std::os::unix::ffi::OsStrExt;
    let bad = OsStr::from_bytes(b"x \xff>= 0");
    for args in [
        vec![OsStr::new("parse"), bad],
        vec![bad],
        vec![
            OsStr::new("eval"),
            OsStr::new("x >= 0"),
            OsStr::new("--trace"),
            bad,
        ],
    ] {
        let out = Command::new(env!("CARGO_BIN_EXE_riskstl"))
            .args(&args)
            .output()
            .unwrap();
        assert_eq!(out.status.code(), Some(2), "{}", stderr(&out));
    }
}

// ---- item 10: non-finite spreads are errors, never margin 0 ----

#[test]
fn overflowing_spread_is_an_error_not_a_zero_margin() {
    // A = 10: σ²_k = Σ_{j<k} 100^j overflows f64 near k = 155.
    let sys = scalar(10.0);
    let w = gaussian(1, 1.0);
    let f = always(160, Formula::Pred(pred(&[(0, 1.0)], 0.0)));
    for method in [
        TighteningMethod::DrVar,
        TighteningMethod::GaussVar,
        TighteningMethod::GaussCvar,
    ] {
        let s = TighteningSettings {
            method,
            ..Default::default()
        };
        let e = tighten(&f, &sys, &w, &s, 0).unwrap_err();
        assert!(
            matches!(e, RiskError::Invalid(_)) && e.to_string().contains("not finite"),
            "{e}"
        );
    }
    // Below the overflow every margin is positive and grows (σ_k ≥ 10^(k−1)).
    let ok = tighten(
        &always(150, Formula::Pred(pred(&[(0, 1.0)], 0.0))),
        &sys,
        &w,
        &TighteningSettings::default(),
        0,
    )
    .unwrap();
    for pair in ok.margins.windows(2).skip(1) {
        assert!(pair[1].margin > pair[0].margin && pair[1].margin.is_finite());
    }
    // The empirical spread stays finite here (no squares): margins are ≥ 0 and finite.
    let emp = tighten(&f, &sys, &w, &empirical(200), 0).unwrap();
    assert!(emp.margins.iter().all(|e| e.margin.is_finite()));
}

#[test]
fn cli_overflow_is_a_user_error() {
    let system = temp_file(
        "sys10.json",
        br#"{"variables":["x"],"inputs":["u"],"A":[[10.0]],"B":[[1.0]],"dt":1.0,
            "disturbance":{"cov":[[1.0]],"distribution":"gaussian"}}"#,
    );
    let out = riskstl(&[
        "tighten",
        "G[0,160] x >= 0",
        "--system",
        system.to_str().unwrap(),
    ]);
    user_error(&out, "not finite");
}

// ---- item 11: --dt must match the system ----

#[test]
fn tighten_dt_must_match_the_system() {
    let system = temp_file("sys-dt.json", SYSTEM_1D.as_bytes());
    let s = system.to_str().unwrap();
    let out = riskstl(&["tighten", "G[0,0.2] x >= 0", "--system", s, "--dt", "0.05"]);
    user_error(&out, "differs from the system's dt 0.1");
    let same = riskstl(&["tighten", "G[0,0.2] x >= 0", "--system", s, "--dt", "0.1"]);
    let plain = riskstl(&["tighten", "G[0,0.2] x >= 0", "--system", s]);
    assert!(same.status.success(), "{}", stderr(&same));
    assert_eq!(same.stdout, plain.stdout);
    // two steps of A = 1, Σ_W = 1: margins 0, 3, 3√2
    let v: serde_json::Value = serde_json::from_slice(&plain.stdout).unwrap();
    let m: Vec<f64> = v["margins"]
        .as_array()
        .unwrap()
        .iter()
        .map(|e| e["margin"].as_f64().unwrap())
        .collect();
    assert_eq!(m.len(), 3);
    assert!(
        (m[1] - 3.0).abs() < 1e-12 && (m[2] - 3.0 * 2f64.sqrt()).abs() < 1e-12,
        "{m:?}"
    );
}

// ---- item 12: a reversed interval in a JSON AST ----

#[test]
fn reversed_interval_in_a_json_ast_is_rejected_by_tighten_as_by_risk() {
    let f = Formula::Always(
        Interval { a: 3, b: 1 },
        Box::new(Formula::Pred(pred(&[(0, 1.0)], 0.0))),
    );
    let e = tighten(
        &f,
        &scalar(1.0),
        &gaussian(1, 1.0),
        &TighteningSettings::default(),
        0,
    )
    .unwrap_err();
    assert!(e.to_string().contains("a > b"), "{e}");
    let system = temp_file("sys-rev.json", SYSTEM_1D.as_bytes());
    let ast = serde_json::to_string(&f).unwrap();
    let out = riskstl(&["tighten", &ast, "--system", system.to_str().unwrap()]);
    user_error(&out, "a > b");
}

// ---- item 13: printed margins read back ----

#[test]
fn tightened_text_reads_back_with_its_margins() {
    let sys = scalar(1.0);
    let f = always(4, Formula::Pred(pred(&[(0, 1.0)], -0.5)));
    let out = tighten(
        &f,
        &sys,
        &gaussian(1, 1e-3),
        &TighteningSettings::default(),
        0,
    )
    .unwrap();
    let text = out
        .formula
        .display_with(sys.variables(), sys.dt())
        .to_string();
    assert!(!text.contains("inf") && !text.contains("NaN"), "{text}");
    let back = parse(
        &text,
        &ParseOptions {
            variables: Some(sys.variables().to_vec()),
            ..ParseOptions::default()
        },
    )
    .unwrap();
    let (p, _) = back.formula.predicates()[0];
    let (q, _) = out.formula.predicates()[0];
    assert_eq!(p.margin, q.margin);
}
