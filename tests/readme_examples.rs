//! The README's shell examples as a newcomer meets them.
//!
//! 1. Every ```sh block of README.md runs verbatim (under `set -euo pipefail`) in a fresh
//!    copy of the repository that holds only the files git tracks: a command that needs
//!    an uncommitted file, a misspelt flag or a stale path fails here.
//! 2. Each input file in examples/ gives the result worked out by hand in
//!    examples/README.md.
//!
//! The copy keeps the files' modification times and shares this checkout's target
//! directory (target/ is a symbolic link), so the block's `cargo build --release` reuses
//! the release build of the same sources (scripts/test-web needs that build too) instead
//! of compiling everything a second time.
use std::path::{Path, PathBuf};
use std::process::{Command, Output};

fn root() -> &'static Path {
    Path::new(env!("CARGO_MANIFEST_DIR"))
}

/// The fenced blocks of `markdown` whose info string is `lang`.
fn fenced_blocks(markdown: &str, lang: &str) -> Vec<String> {
    let mut blocks = Vec::new();
    let mut current: Option<String> = None;
    for line in markdown.lines() {
        let fence = line.trim_start().strip_prefix("```");
        match (&mut current, fence) {
            (None, Some(info)) if info.trim() == lang => current = Some(String::new()),
            (Some(block), Some(_)) => {
                blocks.push(std::mem::take(block));
                current = None;
            }
            (Some(block), None) => {
                block.push_str(line);
                block.push('\n');
            }
            (None, _) => {}
        }
    }
    blocks
}

/// The files git tracks, copied with their modification times into a fresh directory.
fn fresh_copy() -> Option<PathBuf> {
    let listed = Command::new("git")
        .args(["ls-files", "-z"])
        .current_dir(root())
        .output()
        .ok()
        .filter(|o| o.status.success())?;
    let dest = std::env::temp_dir().join(format!("riskstl-readme-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dest);
    for name in listed.stdout.split(|&b| b == 0).filter(|n| !n.is_empty()) {
        let name = std::str::from_utf8(name).expect("tracked paths are UTF-8");
        let (from, to) = (root().join(name), dest.join(name));
        let Ok(meta) = std::fs::metadata(&from) else {
            continue; // deleted in the work tree, not committed yet
        };
        std::fs::create_dir_all(to.parent().expect("a parent")).expect("mkdir");
        std::fs::copy(&from, &to).expect("copy");
        let mtime = meta.modified().expect("mtime");
        let file = std::fs::File::options()
            .write(true)
            .open(&to)
            .expect("open");
        file.set_modified(mtime).expect("keep the mtime");
    }
    Some(dest)
}

/// The target directory of this build (CARGO_TARGET_DIR or ./target).
fn target_dir() -> PathBuf {
    std::env::var_os("CARGO_TARGET_DIR")
        .map(PathBuf::from)
        .map(|p| if p.is_absolute() { p } else { root().join(p) })
        .unwrap_or_else(|| root().join("target"))
}

#[cfg(unix)]
#[test]
fn readme_shell_blocks_run_verbatim_in_a_fresh_copy() {
    let readme = std::fs::read_to_string(root().join("README.md")).expect("README.md");
    let blocks = fenced_blocks(&readme, "sh");
    assert!(!blocks.is_empty(), "README.md has no ```sh block");
    let Some(copy) = fresh_copy() else {
        eprintln!("not a git checkout: skipped");
        return;
    };
    std::os::unix::fs::symlink(target_dir(), copy.join("target")).expect("link target/");
    for (i, block) in blocks.iter().enumerate() {
        let out = Command::new("bash")
            .args(["--norc", "--noprofile", "-c"])
            .arg(format!("set -euo pipefail\n{block}"))
            .current_dir(&copy)
            .env_remove("CARGO_TARGET_DIR")
            .env("CARGO_TERM_COLOR", "never")
            .output()
            .expect("bash runs");
        assert!(
            out.status.success(),
            "README ```sh block {i} failed ({}):\n{block}\n--- stdout\n{}\n--- stderr\n{}",
            out.status,
            String::from_utf8_lossy(&out.stdout),
            String::from_utf8_lossy(&out.stderr)
        );
    }
    // the block's last commands wrote into results/ of the copy, not of this checkout
    assert!(copy.join("results/results.json").is_file());
    let _ = std::fs::remove_file(copy.join("target"));
    let _ = std::fs::remove_dir_all(&copy);
}

fn riskstl(args: &[&str]) -> serde_json::Value {
    let out: Output = Command::new(env!("CARGO_BIN_EXE_riskstl"))
        .args(args)
        .current_dir(root())
        .output()
        .expect("run riskstl");
    assert!(
        out.status.success(),
        "{args:?}: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    serde_json::from_slice(&out.stdout).expect("JSON on stdout")
}

fn close(v: &serde_json::Value, want: f64) -> bool {
    v.as_f64().is_some_and(|x| (x - want).abs() < 1e-9)
}

#[test]
fn spec_stl_has_the_documented_horizon_and_bounds() {
    let v = riskstl(&["parse", "@examples/spec.stl", "--dt", "0.2"]);
    assert_eq!(v["len"], 15);
    let preds = v["predicates"].as_array().expect("list");
    assert_eq!(preds.len(), 7);
    let by_origin = |o: &str| preds.iter().filter(|p| p["origin"] == o).count();
    assert_eq!((by_origin("safe"), by_origin("reach")), (4, 3));
    assert!(preds
        .iter()
        .all(|p| p["delta"] == if p["origin"] == "safe" { 0.1 } else { 0.2 }));
}

#[test]
fn trace_csv_gives_the_hand_robustness() {
    let v = riskstl(&[
        "eval",
        "F[0,0.2] x >= 1",
        "--trace",
        "examples/trace.csv",
        "--dt",
        "0.1",
        "--signal",
    ]);
    assert_eq!(v["satisfied"], true);
    assert!(close(&v["robustness"], 0.3), "{v}");
    let signal = v["signal"].as_array().expect("list");
    let want = [0.3, 0.3, 0.3, -0.2];
    assert_eq!(signal.len(), want.len());
    for (got, want) in signal.iter().zip(want) {
        assert!(close(got, want), "{v}");
    }
}

#[test]
fn system_json_gives_the_lemma_1_margins() {
    let v = riskstl(&[
        "tighten",
        "G[0,1] x >= 0",
        "--system",
        "examples/system.json",
        "--delta",
        "0.1",
        "--measure",
        "dr-var",
        "--saturate-after",
        "0.5",
    ]);
    let margins: Vec<f64> = v["margins"]
        .as_array()
        .expect("list")
        .iter()
        .map(|m| m["margin"].as_f64().expect("number"))
        .collect();
    assert_eq!(margins.len(), 11, "steps 0..=10");
    let hand = [
        0.0,
        3.0 * 1e-4_f64.sqrt(),
        3.0 * 2.04e-4_f64.sqrt(),
        3.0 * 3.2e-4_f64.sqrt(),
    ];
    for (k, want) in hand.iter().enumerate() {
        assert!((margins[k] - want).abs() < 1e-12, "step {k}: {margins:?}");
    }
    assert!(
        margins.windows(2).take(5).all(|w| w[1] > w[0]),
        "grows to step 5"
    );
    assert!(
        margins[5..].iter().all(|&m| m == margins[5]),
        "saturated after 0.5 s"
    );
}

#[test]
fn runs_json_gives_the_hand_cvar() {
    for (delta, want) in [("0.1", 0.3), ("0.2", 0.25)] {
        let v = riskstl(&[
            "risk",
            "F[0,2] x >= 1",
            "--runs",
            "examples/runs.json",
            "--measure",
            "cvar",
            "--delta",
            delta,
        ]);
        assert!(close(&v["value"], want), "delta {delta}: {v}");
        assert_eq!(v["atom"]["step"], 2);
    }
}

#[test]
fn problem_mps_has_the_hand_optimum() {
    let v = riskstl(&["milp", "solve", "examples/problem.mps", "--gap", "0"]);
    assert_eq!(v["status"], "Optimal");
    assert!(close(&v["objective"], 21.0), "{v}");
    assert!(close(&v["best_bound"], 21.0), "{v}");
    assert!(
        v["nodes"].as_u64().is_some_and(|n| n > 1),
        "the LP bound 22 forces branching: {v}"
    );
}

#[test]
fn scenario_json_checks_and_the_tightened_controller_is_safer() {
    let v = riskstl(&["scenario", "check", "examples/scenario.json"]);
    assert_eq!(v["control_steps"], 10);
    assert_eq!(v["model_steps_per_control_step"], 2);
    assert_eq!(v["definitions"]["avoid"], 0.05);
    assert_eq!(v["definitions"]["goal"], 0.2);
    let v = riskstl(&[
        "experiment",
        "examples/scenario.json",
        "--runs",
        "20",
        "--seed",
        "1",
    ]);
    let sat = |k: &str| v[k]["satisfied"].as_u64().expect("count");
    assert_eq!(sat("tightened"), 20, "{v}");
    assert!(sat("nominal") < sat("tightened"), "{v}");
}
