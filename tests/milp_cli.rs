//! `riskstl milp solve` end to end.

use std::process::Command;

fn riskstl(args: &[&str]) -> std::process::Output {
    Command::new(env!("CARGO_BIN_EXE_riskstl"))
        .args(args)
        .output()
        .expect("run riskstl")
}

#[test]
fn solve_prints_the_hand_optimum() {
    let out = riskstl(&[
        "milp",
        "solve",
        "tests/fixtures/mps/small.mps",
        "--gap",
        "0",
    ]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(v["status"], "Optimal");
    // hand optimum of the fixture (see its comment block): min = -9.5
    assert!((v["objective"].as_f64().unwrap() + 9.5).abs() < 1e-6);
    assert!(v["best_bound"].as_f64().unwrap() <= -9.5 + 1e-6);
    assert!(v["nodes"].as_u64().is_some());
    assert!(v["time_ms"].as_f64().is_some());
}

#[test]
fn user_errors_exit_2() {
    for args in [
        vec!["milp", "solve", "no/such/file.mps"],
        vec!["milp", "solve"],
        vec![
            "milp",
            "solve",
            "tests/fixtures/mps/small.mps",
            "--gap",
            "abc",
        ],
        vec![
            "milp",
            "solve",
            "tests/fixtures/mps/small.mps",
            "--bogus",
            "1",
        ],
        vec!["milp", "solve", "Cargo.toml"],
        vec!["milp", "frobnicate"],
    ] {
        let out = riskstl(&args);
        assert_eq!(out.status.code(), Some(2), "{args:?}");
        assert!(!out.stderr.is_empty());
    }
}
