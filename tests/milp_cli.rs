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
    // hand optimum of the fixture (see its comment block): max = 9.5, reported in the
    // file's own sense (OBJSENSE MAX), with the bound an upper bound.
    assert!((v["objective"].as_f64().unwrap() - 9.5).abs() < 1e-6);
    assert!(v["best_bound"].as_f64().unwrap() >= 9.5 - 1e-6);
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
        vec![
            "milp",
            "solve",
            "tests/fixtures/mps/small.mps",
            "--lp-engine",
            "gurobi",
        ],
        vec![
            "milp",
            "solve",
            "tests/fixtures/mps/small.mps",
            "--settings",
            "{\"nodes\": 1}",
        ],
        vec![
            "milp",
            "solve",
            "tests/fixtures/mps/small.mps",
            "--settings",
            "{\"rel_gap\": -1}",
        ],
        vec![
            "milp",
            "solve",
            "tests/fixtures/mps/small.mps",
            "--settings",
            "not json",
        ],
    ] {
        let out = riskstl(&args);
        assert_eq!(out.status.code(), Some(2), "{args:?}");
        assert!(!out.stderr.is_empty());
    }
}

#[test]
fn engines_and_settings_give_the_same_optimum() {
    for extra in [
        vec!["--lp-engine", "clarabel"],
        vec!["--lp-engine", "simplex"],
        vec![
            "--settings",
            r#"{"strong_candidates": 0, "presolve_passes": 0}"#,
        ],
    ] {
        let mut args = vec![
            "milp",
            "solve",
            "tests/fixtures/mps/small.mps",
            "--gap",
            "0",
        ];
        args.extend(extra.iter().copied());
        let out = riskstl(&args);
        assert!(
            out.status.success(),
            "{extra:?}: {}",
            String::from_utf8_lossy(&out.stderr)
        );
        let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
        assert!(
            (v["objective"].as_f64().unwrap() - 9.5).abs() < 1e-6,
            "{extra:?}"
        );
        let pivots = v["simplex_iterations"].as_u64().unwrap();
        assert_eq!(
            pivots == 0,
            extra == ["--lp-engine", "clarabel"],
            "{extra:?}"
        );
    }
}
