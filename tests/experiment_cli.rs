//! The `scenario` and `experiment` subcommands of the built binary.
use std::process::Command;

fn riskstl(args: &[&str]) -> std::process::Output {
    Command::new(env!("CARGO_BIN_EXE_riskstl"))
        .args(args)
        .output()
        .expect("binary runs")
}

#[test]
fn scenario_show_prints_the_preset() {
    let out = riskstl(&["scenario", "show", "paper"]);
    assert!(out.status.success());
    let s: riskstl::scenario::Scenario =
        serde_json::from_slice(&out.stdout).expect("scenario JSON");
    assert_eq!(Some(s), riskstl::scenario::preset("paper"));
    let out = riskstl(&["scenario", "show", "nope"]);
    assert_eq!(out.status.code(), Some(2));
}

#[test]
fn scenario_check_names_the_field() {
    let dir = env!("CARGO_MANIFEST_DIR");
    let ok = riskstl(&[
        "scenario",
        "check",
        &format!("{dir}/tests/fixtures/scenarios/valid/matrices.json"),
    ]);
    assert!(
        ok.status.success(),
        "{}",
        String::from_utf8_lossy(&ok.stderr)
    );
    let v: serde_json::Value = serde_json::from_slice(&ok.stdout).expect("json");
    assert_eq!(v["len"], 10);
    let bad = riskstl(&[
        "scenario",
        "check",
        &format!("{dir}/tests/fixtures/scenarios/invalid/short-initial-state.json"),
    ]);
    assert_eq!(bad.status.code(), Some(2));
    let msg = String::from_utf8_lossy(&bad.stderr);
    assert!(msg.contains("agents[1].initial_state"), "{msg}");
}

#[test]
#[ignore = "PENDING-ENCODER: needs milestone encode"]
fn experiment_writes_results_and_figure() {
    let out_dir = std::env::temp_dir().join(format!("riskstl-exp-{}", std::process::id()));
    let out = riskstl(&[
        "experiment",
        "reach-avoid",
        "--runs",
        "2",
        "--seed",
        "5",
        "--quiet",
        "--out",
        out_dir.to_str().expect("utf-8 path"),
    ]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let text = std::fs::read_to_string(out_dir.join("results.json")).expect("results.json");
    let v: serde_json::Value = serde_json::from_str(&text).expect("json");
    for kind in ["nominal", "tightened"] {
        assert_eq!(v[kind]["runs"], 2);
        assert!(v[kind]["satisfied"].as_u64().is_some_and(|k| k <= 2));
        assert!(v[kind]["subformulas"].get("avoid").is_some());
        assert_eq!(v[kind]["violation_rate"]["avoid"]["delta"], 0.05);
        assert!(v[kind]["solve_ms"]["median"].is_number());
        assert!(v[kind]["fallbacks"].is_number());
    }
    let svg = std::fs::read_to_string(out_dir.join("figure.svg")).expect("figure.svg");
    assert!(svg.starts_with("<svg") && svg.contains("x [m]"));
    let table = String::from_utf8_lossy(&out.stdout);
    assert!(table.contains("nominal") && table.contains("tightened"));
    let _ = std::fs::remove_dir_all(out_dir);
    // a bad option is a user error
    let bad = riskstl(&["experiment", "paper", "--runs", "many"]);
    assert_eq!(bad.status.code(), Some(2));
}
