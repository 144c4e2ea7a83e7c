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

fn merge(files: &[&str]) -> Output {
    let mut args = vec!["merge"];
    args.extend(files);
    riskstl(&args)
}

/// Write `lines` as the file `dir/name`; its path.
fn write_lines(dir: &Path, name: &str, lines: &[&str]) -> String {
    let p = dir.join(name);
    std::fs::write(&p, lines.join("\n") + "\n").expect("write");
    s(&p).to_string()
}

/// Damaged copies of `second` (shard 1 of 2 of 2 runs per group, seed 1, `run_lines`
/// run lines) merged with `first` fail, naming what is wrong: truncated, a run repeated,
/// a future format version, a header changed after writing, not a shard file.
fn rejects_damaged(dir: &Path, first: &str, second: &str, run_lines: usize) {
    let text = std::fs::read_to_string(second).expect("shard");
    let lines: Vec<&str> = text.lines().collect();
    let write = |name: &str, lines: &[&str]| write_lines(dir, name, lines);
    let truncated = write("truncated.jsonl", &lines[..lines.len() - 1]);
    let msg = format!("truncated after {run_lines} runs");
    fails_with(&merge(&[first, &truncated]), &msg);
    let mut repeated = lines.clone();
    repeated[2] = repeated[1];
    let repeated = write("repeated.jsonl", &repeated);
    fails_with(
        &merge(&[first, &repeated]),
        "line 3: nominal run 2, expected nominal run 3",
    );
    let not_shard = write("not.jsonl", &["{\"hello\": 1}"]);
    fails_with(&merge(&[&not_shard]), "not a shard file");
    let future = lines[0].replacen("\"version\":1", "\"version\":99", 1);
    let future = write("future.jsonl", &[&future]);
    fails_with(&merge(&[&future]), "shard format version 99");
    let tampered = lines[0].replacen("\"seed\":1", "\"seed\":8", 1);
    let mut t = lines.clone();
    t[0] = &tampered;
    let t = write("tampered.jsonl", &t);
    fails_with(&merge(&[first, &t]), "does not match its hash");
    fails_with(&merge(&[s(&dir.join("nope.jsonl"))]), "cannot read");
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

    // damaged files: 2 runs of 2 controllers, 4 run lines
    rejects_damaged(&dir, &a[0], &a[1], 4);
    let text = std::fs::read_to_string(&a[1]).expect("shard");
    let lines: Vec<&str> = text.lines().collect();
    let mut swapped = lines.clone();
    swapped.swap(1, 2);
    let swapped = write_lines(&dir, "swapped.jsonl", &swapped);
    fails_with(
        &merge(&[&a[0], &swapped]),
        "line 2: nominal run 3, expected nominal run 2",
    );
    let bad_flags = lines[1].replacen("\"d\":\"", "\"d\":\"x", 1);
    let mut bad = lines.clone();
    bad[1] = &bad_flags;
    let bad = write_lines(&dir, "bad.jsonl", &bad);
    fails_with(&merge(&[&a[0], &bad]), "line 2: \"d\" must be");
    // a header whose run shape was changed (the hash covers only the scenario)
    let shape = lines[0].replacen("\"subformulas\":[", "\"subformulas\":[\"extra\",", 1);
    assert_ne!(shape, lines[0]);
    let mut t = lines.clone();
    t[0] = &shape;
    let t = write_lines(&dir, "shape.jsonl", &t);
    fails_with(
        &merge(&[&a[0], &t]),
        "not shards of one experiment: run shape",
    );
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

/// examples/scenario.json (definition `avoid`, δ = 0.05) with a node limit and no time
/// limit, as a file.
fn corridor(dir: &Path, node_limit: usize) -> PathBuf {
    let text = std::fs::read_to_string(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/examples/scenario.json"
    ))
    .expect("examples/scenario.json");
    let mut sc = riskstl::scenario::Scenario::from_json(&text).expect("valid");
    sc.solver.node_limit = node_limit;
    sc.solver.time_limit = 1e9;
    let path = dir.join(format!("corridor-{node_limit}.json"));
    std::fs::write(&path, serde_json::to_string(&sc).expect("json")).expect("write");
    path
}

/// `sweep SCENARIO --definition avoid --deltas DELTAS --runs N --seed S` plus `extra`.
fn sweep(scn: &Path, deltas: &str, runs: usize, seed: u64, extra: &[&str]) -> Output {
    let (runs, seed) = (runs.to_string(), seed.to_string());
    let mut args = vec![
        "sweep",
        s(scn),
        "--definition",
        "avoid",
        "--deltas",
        deltas,
        "--runs",
        &runs,
        "--seed",
        &seed,
        "--quiet",
    ];
    args.extend(extra);
    riskstl(&args)
}

fn sweep_shards(
    scn: &Path,
    dir: &Path,
    deltas: &str,
    runs: usize,
    seed: u64,
    m: usize,
) -> Vec<String> {
    (0..m)
        .map(|k| {
            let shard = format!("{k}/{m}");
            ok(&sweep(
                scn,
                deltas,
                runs,
                seed,
                &["--shard", &shard, "--out", s(dir)],
            ));
            let file = dir.join(format!("sweep-shard-{k}-of-{m}.jsonl"));
            assert!(file.is_file());
            s(&file).to_string()
        })
        .collect()
}

fn merge_into(files: &[String], out: &Path) -> Output {
    let mut args: Vec<&str> = files.iter().map(String::as_str).collect();
    args.extend(["--out", s(out)]);
    merge(&args)
}

/// Point `p`'s satisfied runs and its worst unit's violations, counted from the shard
/// files' run lines (not through riskstl's merge).
fn count_point(files: &[String], p: u64) -> (u64, u64) {
    let (mut satisfied, mut units) = (0, Vec::<u64>::new());
    for f in files {
        for line in std::fs::read_to_string(f).expect("shard").lines().skip(1) {
            let v: serde_json::Value = serde_json::from_str(line).expect("json line");
            if v["p"].as_u64() != Some(p) {
                continue;
            }
            satisfied += u64::from(v["s"] == true);
            let flags = v["v"].as_str().expect("flags");
            units.resize(flags.len(), 0);
            for (u, c) in units.iter_mut().zip(flags.chars()) {
                *u += u64::from(c == '1');
            }
        }
    }
    (satisfied, units.into_iter().max().unwrap_or(0))
}

#[test]
fn merged_sweep_shards_equal_one_process() {
    let dir = tmp("sweep-equal");
    let scn = corridor(&dir, 40);
    let deltas = "0.05,0.3";
    let single = dir.join("single");
    ok(&sweep(&scn, deltas, 5, 2, &["--out", s(&single)]));
    let file = |d: &Path, name: &str| std::fs::read(d.join(name)).expect(name);
    let want: serde_json::Value =
        serde_json::from_slice(&file(&single, "sweep.json")).expect("json");
    // uneven shards (5 runs in 2 and 3), one shard, and more shards than runs
    for (runs, m) in [(5, 1), (5, 2), (5, 3), (2, 3)] {
        let sh = dir.join(format!("shards-{runs}-{m}"));
        let mut files = sweep_shards(&scn, &sh, deltas, runs, 2, m);
        files.reverse(); // any order
        let merged = dir.join(format!("merged-{runs}-{m}"));
        let out = merge_into(&files, &merged);
        ok(&out);
        let reference = if runs == 5 {
            single.clone()
        } else {
            let r = dir.join("single-2");
            ok(&sweep(&scn, deltas, runs, 2, &["--out", s(&r)]));
            r
        };
        // a sweep has no timings: the files are the same bytes
        for name in ["sweep.json", "sweep.svg"] {
            assert_eq!(
                file(&merged, name),
                file(&reference, name),
                "{runs} runs, M = {m}: {name}"
            );
        }
        let v: serde_json::Value = serde_json::from_slice(&out.stdout).expect("json");
        assert_eq!(v["shards"].as_u64(), Some(m as u64));
        // the tightened point at δ = 0.3, recounted from the shard lines
        let got = serde_json::from_slice::<serde_json::Value>(&file(&merged, "sweep.json"))
            .expect("json");
        let (satisfied, violations) = count_point(&files, 2);
        assert_eq!(got["points"][1]["satisfied"].as_u64(), Some(satisfied));
        assert_eq!(got["points"][1]["violations"].as_u64(), Some(violations));
        assert_eq!(got["points"][1]["runs"].as_u64(), Some(runs as u64));
    }
    assert_eq!(want["points"].as_array().map(Vec::len), Some(2));
    assert_eq!(want["nominal"]["runs"], 5);
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn merge_rejects_sweep_shards_that_do_not_belong_together() {
    let dir = tmp("sweep-reject");
    let scn = corridor(&dir, 40);
    let a = sweep_shards(&scn, &dir.join("a"), "0.05,0.3", 4, 1, 2);
    fails_with(&merge(&[&a[0]]), "missing shards: 1/2 (runs 2..4)");
    fails_with(&merge(&[&a[1], &a[1]]), "shard 1/2 given twice");
    let other = |name: &str, deltas: &str, runs: usize, seed: u64, scn: &Path| {
        sweep_shards(scn, &dir.join(name), deltas, runs, seed, 2)
    };
    let b = other("seed", "0.05,0.3", 4, 2, &scn);
    fails_with(
        &merge(&[&a[0], &b[1]]),
        "not shards of one sweep: seed 1 vs 2",
    );
    let c = other("n", "0.05,0.3", 5, 1, &scn);
    fails_with(&merge(&[&a[0], &c[1]]), "runs 4 vs 5");
    let d = other("deltas", "0.05,0.2", 4, 1, &scn);
    fails_with(&merge(&[&a[0], &d[1]]), "deltas [0.05,0.3] vs [0.05,0.2]");
    let e = other("scenario", "0.05,0.3", 4, 1, &corridor(&dir, 41));
    fails_with(
        &merge(&[&a[0], &e[1]]),
        "not shards of one sweep: scenario fnv1a64:",
    );
    let sh = dir.join("goal");
    ok(&riskstl(&[
        "sweep",
        s(&scn),
        "--definition",
        "goal",
        "--deltas",
        "0.05,0.3",
        "--runs",
        "4",
        "--seed",
        "1",
        "--shard",
        "1/2",
        "--out",
        s(&sh),
        "--quiet",
    ]));
    let goal = s(&sh.join("sweep-shard-1-of-2.jsonl")).to_string();
    fails_with(&merge(&[&a[0], &goal]), "definition avoid vs goal");
    // an experiment shard with sweep shards
    let x = shards(&scn, &dir.join("x"), 4, 1, 2);
    fails_with(&merge(&[&a[0], &x[1]]), "is a sweep shard and");
    fails_with(&merge(&[&x[0], &a[1]]), "is an experiment shard and");
    fails_with(
        &merge(&[&a[0], &a[1], "--table"]),
        "--table: only for experiment shards",
    );

    // damaged files: 2 runs of 3 points, 6 run lines
    rejects_damaged(&dir, &a[0], &a[1], 6);
    let text = std::fs::read_to_string(&a[1]).expect("shard");
    let lines: Vec<&str> = text.lines().collect();
    let mut dropped = lines.clone();
    dropped.remove(6); // δ=0.3's last run
    let n = dropped.len();
    dropped[n - 1] = "{\"end\":5}";
    let dropped = write_lines(&dir, "dropped.jsonl", &dropped);
    fails_with(&merge(&[&a[0], &dropped]), "ends before δ=0.3 run 3");
    let bad_flags = lines[1].replacen("\"v\":\"", "\"v\":\"01", 1);
    let mut bad = lines.clone();
    bad[1] = &bad_flags;
    let bad = write_lines(&dir, "bad.jsonl", &bad);
    fails_with(&merge(&[&a[0], &bad]), "line 2: \"v\" must be");
    // a header whose run shape was changed (the hash covers only the scenario)
    let units = lines[0].replacen("\"units\":[11,", "\"units\":[12,", 1);
    assert_ne!(units, lines[0], "the corridor's avoid has 11 checked units");
    let mut u = lines.clone();
    u[0] = &units;
    let u = write_lines(&dir, "units.jsonl", &u);
    fails_with(
        &merge(&[&a[0], &u]),
        "checked units [11, 11, 11] vs [12, 11, 11]",
    );
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn sweep_shard_flag_errors() {
    let dir = tmp("sweep-flags");
    let scn = corridor(&dir, 40);
    let out = sweep(&scn, "0.1", 2, 1, &["--shard", "0/2"]);
    fails_with(&out, "--shard 0/2: needs --out DIR");
    let empty = dir.join("empty");
    let out = sweep(&scn, "0.1", 2, 1, &["--shard", "2/2", "--out", s(&empty)]);
    fails_with(&out, "is not a shard K/M");
    assert!(!empty.exists(), "nothing written");
    let _ = std::fs::remove_dir_all(&dir);
}
