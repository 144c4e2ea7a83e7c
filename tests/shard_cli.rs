//! `experiment --shard K/M` and `merge` (issue 15): merged shards give the results and
//! the figure of one process for the same scenario, seed and N (solve times aside), and
//! shards that do not belong together, are missing, repeated or damaged fail clearly.
use std::path::{Path, PathBuf};
use std::process::{Command, Output};

fn riskstl(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_riskstl"))
        .args(args)
        .output()
        .expect("binary runs")
}

fn ok(out: &Output) {
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
}

fn fails_with(out: &Output, needle: &str) {
    assert_eq!(
        out.status.code(),
        Some(2),
        "{}",
        String::from_utf8_lossy(&out.stdout)
    );
    let msg = String::from_utf8_lossy(&out.stderr);
    assert!(msg.contains(needle), "expected {needle:?} in: {msg}");
}

fn tmp(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("riskstl-shard-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).expect("mkdir");
    d
}

fn s(p: &Path) -> &str {
    p.to_str().expect("utf-8 path")
}

/// reach-avoid with a small node limit and no time limit (results must not depend on the
/// machine's speed), as a file.
fn scenario(dir: &Path) -> PathBuf {
    let mut sc = riskstl::scenario::preset("reach-avoid").expect("preset");
    sc.solver.node_limit = 30;
    sc.solver.time_limit = 1e9;
    let path = dir.join("scenario.json");
    std::fs::write(&path, serde_json::to_string(&sc).expect("json")).expect("write");
    path
}

/// results.json without the solve times.
fn results(dir: &Path) -> serde_json::Value {
    fn strip(v: &mut serde_json::Value) {
        match v {
            serde_json::Value::Object(m) => {
                m.remove("solve_ms");
                m.values_mut().for_each(strip);
            }
            serde_json::Value::Array(a) => a.iter_mut().for_each(strip),
            _ => {}
        }
    }
    let text = std::fs::read(dir.join("results.json")).expect("results.json");
    let mut v = serde_json::from_slice(&text).expect("json");
    strip(&mut v);
    v
}

fn shards(scn: &Path, dir: &Path, runs: usize, seed: u64, m: usize) -> Vec<String> {
    (0..m)
        .map(|k| {
            let shard = format!("{k}/{m}");
            let out = riskstl(&[
                "experiment",
                s(scn),
                "--runs",
                &runs.to_string(),
                "--seed",
                &seed.to_string(),
                "--shard",
                &shard,
                "--out",
                s(dir),
                "--quiet",
            ]);
            ok(&out);
            let file = dir.join(format!("shard-{k}-of-{m}.jsonl"));
            assert!(file.is_file());
            s(&file).to_string()
        })
        .collect()
}

#[test]
fn merged_shards_equal_one_process() {
    let dir = tmp("equal");
    let scn = scenario(&dir);
    let single = dir.join("single");
    ok(&riskstl(&[
        "experiment",
        s(&scn),
        "--runs",
        "7",
        "--seed",
        "3",
        "--out",
        s(&single),
        "--quiet",
    ]));
    // uneven shards (7 runs in 3), and more shards than runs (an empty shard)
    for (runs, m) in [(7, 3), (7, 1)] {
        let sh = dir.join(format!("shards-{m}"));
        let mut files = shards(&scn, &sh, runs, 3, m);
        files.reverse(); // any order
        let merged = dir.join(format!("merged-{m}"));
        let mut args = vec!["merge"];
        args.extend(files.iter().map(String::as_str));
        args.extend(["--out", s(&merged)]);
        let out = riskstl(&args);
        ok(&out);
        assert_eq!(results(&merged), results(&single), "M = {m}");
        let fig = |d: &Path| std::fs::read(d.join("figure.svg")).expect("figure");
        assert_eq!(fig(&merged), fig(&single), "M = {m}: figure");
        assert!(!merged.join("runs.json").exists());
        // stdout has the summary as experiment prints it
        let v: serde_json::Value = serde_json::from_slice(&out.stdout).expect("json");
        assert_eq!(
            (v["runs_per_controller"].as_u64(), v["shards"].as_u64()),
            (Some(7), Some(m as u64))
        );
    }
    let single2 = dir.join("single2");
    ok(&riskstl(&[
        "experiment",
        s(&scn),
        "--runs",
        "2",
        "--seed",
        "3",
        "--out",
        s(&single2),
        "--quiet",
    ]));
    let sh = dir.join("shards-empty");
    let files = shards(&scn, &sh, 2, 3, 3);
    let first = std::fs::read_to_string(&files[0]).expect("shard");
    assert_eq!(
        first.lines().nth(1),
        Some(r#"{"end":0}"#),
        "shard 0/3 of 2 runs is empty"
    );
    let merged = dir.join("merged-empty");
    let mut args = vec!["merge"];
    args.extend(files.iter().map(String::as_str));
    args.extend(["--out", s(&merged)]);
    ok(&riskstl(&args));
    assert_eq!(results(&merged), results(&single2));
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn merge_rejects_shards_that_do_not_belong_together() {
    let dir = tmp("reject");
    let scn = scenario(&dir);
    let a = shards(&scn, &dir.join("a"), 4, 1, 2);
    let other_seed = shards(&scn, &dir.join("b"), 4, 2, 2);
    let other_n = shards(&scn, &dir.join("c"), 5, 1, 2);
    let merge = |files: &[&str]| {
        let mut args = vec!["merge"];
        args.extend(files);
        riskstl(&args)
    };
    fails_with(&merge(&[&a[0]]), "missing shards: 1/2 (runs 2..4)");
    fails_with(&merge(&[&a[0], &a[0]]), "shard 0/2 given twice");
    fails_with(&merge(&[&a[0], &other_seed[1]]), "seed 1 vs 2");
    fails_with(&merge(&[&a[0], &other_n[1]]), "runs 4 vs 5");
    // another scenario: the same preset with another node limit
    let mut sc = riskstl::scenario::preset("reach-avoid").expect("preset");
    sc.solver.node_limit = 31;
    sc.solver.time_limit = 1e9;
    let other = dir.join("other.json");
    std::fs::write(&other, serde_json::to_string(&sc).expect("json")).expect("write");
    let other_scn = shards(&other, &dir.join("d"), 4, 1, 2);
    fails_with(
        &merge(&[&a[0], &other_scn[1]]),
        "not shards of one experiment: scenario fnv1a64:",
    );

    // damaged files
    let text = std::fs::read_to_string(&a[1]).expect("shard");
    let lines: Vec<&str> = text.lines().collect();
    let write = |name: &str, lines: &[&str]| {
        let p = dir.join(name);
        std::fs::write(&p, lines.join("\n") + "\n").expect("write");
        s(&p).to_string()
    };
    let truncated = write("truncated.jsonl", &lines[..lines.len() - 1]);
    fails_with(&merge(&[&a[0], &truncated]), "truncated after 4 runs");
    let mut swapped = lines.clone();
    swapped.swap(1, 2);
    let swapped = write("swapped.jsonl", &swapped);
    fails_with(
        &merge(&[&a[0], &swapped]),
        "line 2: nominal run 3, expected nominal run 2",
    );
    let mut repeated = lines.clone();
    repeated[2] = repeated[1];
    let repeated = write("repeated.jsonl", &repeated);
    fails_with(
        &merge(&[&a[0], &repeated]),
        "nominal run 2, expected nominal run 3",
    );
    let bad_flags = lines[1].replacen("\"d\":\"", "\"d\":\"x", 1);
    let mut bad = lines.clone();
    bad[1] = &bad_flags;
    let bad = write("bad.jsonl", &bad);
    fails_with(&merge(&[&a[0], &bad]), "line 2: \"d\" must be");
    let not_shard = write("not.jsonl", &["{\"hello\": 1}"]);
    fails_with(&merge(&[&not_shard]), "not a shard file");
    let future = lines[0].replacen("\"version\":1", "\"version\":99", 1);
    let future = write("future.jsonl", &[&future]);
    fails_with(&merge(&[&future]), "shard format version 99");
    let tampered = lines[0].replacen("\"seed\":1", "\"seed\":8", 1);
    let mut t = lines.clone();
    t[0] = &tampered;
    let t = write("tampered.jsonl", &t);
    fails_with(&merge(&[&a[0], &t]), "does not match its hash");
    fails_with(&merge(&[s(&dir.join("nope.jsonl"))]), "cannot read");
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn shard_flag_errors() {
    let dir = tmp("flags");
    let out = riskstl(&["experiment", "reach-avoid", "--runs", "2", "--shard", "0/2"]);
    fails_with(&out, "--shard 0/2: needs --out DIR");
    for bad in ["2/2", "a/b", "1", "0/0"] {
        let out = riskstl(&[
            "experiment",
            "reach-avoid",
            "--shard",
            bad,
            "--out",
            s(&dir),
        ]);
        fails_with(&out, "is not a shard K/M");
    }
    assert_eq!(
        std::fs::read_dir(&dir).expect("dir").count(),
        0,
        "nothing written"
    );
    let _ = std::fs::remove_dir_all(&dir);
}
