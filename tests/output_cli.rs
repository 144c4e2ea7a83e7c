//! What `riskstl experiment` prints and writes (the real binary): the summary as JSON on
//! stdout, the table on stderr behind `--table`, no files without `--out`, progress only
//! on a terminal, and output integrity (issue 12 item 14): a bad `--out` is found before
//! any run, and the result set is replaced as a whole or not at all.
use std::path::{Path, PathBuf};
use std::process::{Command, Output};

/// The example scenario (examples/scenario.json) with 2 runs: a fraction of a second.
const QUICK: &[&str] = &[
    "experiment",
    "examples/scenario.json",
    "--runs",
    "2",
    "--seed",
    "3",
];

fn riskstl_in(dir: &Path, args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_riskstl"))
        .args(args)
        .current_dir(dir)
        .output()
        .expect("run riskstl")
}

fn riskstl(args: &[&str]) -> Output {
    riskstl_in(Path::new(env!("CARGO_MANIFEST_DIR")), args)
}

fn with(base: &[&str], extra: &[&str]) -> Vec<String> {
    base.iter().chain(extra).map(|s| s.to_string()).collect()
}

fn run(args: &[String]) -> Output {
    riskstl(&args.iter().map(String::as_str).collect::<Vec<_>>())
}

fn stderr(out: &Output) -> String {
    String::from_utf8_lossy(&out.stderr).into_owned()
}

/// A fresh empty directory.
fn temp_dir(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("riskstl-out-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).expect("temp dir");
    dir
}

fn files_in(dir: &Path) -> Vec<String> {
    let mut v: Vec<String> = std::fs::read_dir(dir)
        .expect("readable")
        .map(|e| e.expect("entry").file_name().to_string_lossy().into_owned())
        .collect();
    v.sort();
    v
}

#[test]
fn summary_is_json_on_stdout_and_the_table_goes_to_stderr() {
    let out = run(&with(QUICK, &["--table"]));
    assert!(out.status.success(), "{}", stderr(&out));
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).expect("stdout is JSON");
    for kind in ["nominal", "tightened"] {
        assert_eq!(v[kind]["runs"], 2);
        assert!(v[kind]["satisfied"].as_u64().is_some_and(|k| k <= 2));
        assert_eq!(v[kind]["violation_rate"]["avoid"]["delta"], 0.05);
    }
    assert_eq!(v["scenario"], "corridor");
    assert_eq!(v["seed"], 3);
    assert_eq!(v["runs_per_controller"], 2);
    assert!(v["wall_time_s"].as_f64().is_some_and(|t| t >= 0.0));
    assert_eq!(v["written"], serde_json::json!([]));
    let table = stderr(&out);
    let first = table.lines().next().unwrap_or("");
    assert!(
        first.starts_with("nominal") && first.contains("tightened"),
        "{table}"
    );
    assert!(table.contains("fallbacks:"), "{table}");
    // without --table: stderr stays empty (no progress either: it is not a terminal)
    let plain = run(&with(QUICK, &[]));
    assert!(plain.status.success());
    assert!(plain.stderr.is_empty(), "{}", stderr(&plain));
    // the same seed gives the same statistics
    let a: serde_json::Value = serde_json::from_slice(&plain.stdout).expect("JSON");
    for kind in ["nominal", "tightened"] {
        assert_eq!(a[kind]["satisfied"], v[kind]["satisfied"]);
        assert_eq!(a[kind]["robustness"], v[kind]["robustness"]);
    }
}

#[test]
fn without_out_nothing_is_written() {
    let dir = temp_dir("no-out");
    let scenario = Path::new(env!("CARGO_MANIFEST_DIR")).join("examples/scenario.json");
    let out = riskstl_in(
        &dir,
        &[
            "experiment",
            scenario.to_str().expect("utf-8"),
            "--runs",
            "1",
        ],
    );
    assert!(out.status.success(), "{}", stderr(&out));
    assert_eq!(
        files_in(&dir),
        Vec::<String>::new(),
        "no ./results/ or anything else"
    );
    let _ = std::fs::remove_dir_all(dir);
}

#[test]
fn out_writes_the_three_files_and_lists_them() {
    let dir = temp_dir("write").join("new/nested");
    let d = dir.to_str().expect("utf-8").to_string();
    let out = run(&with(QUICK, &["--out", &d]));
    assert!(out.status.success(), "{}", stderr(&out));
    assert_eq!(files_in(&dir), ["figure.svg", "results.json", "runs.json"]);
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).expect("JSON");
    let written: Vec<&str> = v["written"]
        .as_array()
        .expect("list")
        .iter()
        .filter_map(|p| p.as_str())
        .collect();
    assert_eq!(written.len(), 3);
    // results.json is the summary on stdout without the run metadata
    let results: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.join("results.json")).expect("read"))
            .expect("JSON");
    assert_eq!(results["nominal"], v["nominal"]);
    assert_eq!(results["tightened"], v["tightened"]);
    assert!(results.get("wall_time_s").is_none());
    let runs: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.join("runs.json")).expect("read"))
            .expect("JSON");
    assert_eq!(runs["nominal"].as_array().map(Vec::len), Some(2));
    assert_eq!(runs["tightened"].as_array().map(Vec::len), Some(2));
    let svg = std::fs::read_to_string(dir.join("figure.svg")).expect("read");
    assert!(svg.starts_with("<svg") && svg.trim_end().ends_with("</svg>"));
    let _ = std::fs::remove_dir_all(dir.parent().and_then(Path::parent).expect("temp"));
}

/// An `--out` that cannot work is reported at once: before the first run, in well under
/// the time the paper preset's 1000 runs would take, and without creating anything.
#[test]
fn a_bad_out_is_found_before_any_run() {
    let dir = temp_dir("bad");
    let file = dir.join("a-file");
    std::fs::write(&file, "not a directory").expect("write");
    let taken = dir.join("taken");
    std::fs::create_dir_all(taken.join("results.json")).expect("a directory named results.json");
    let mut cases = vec![
        (file.clone(), "exists and is not a directory"),
        (file.join("below"), "cannot create it"),
        (taken.clone(), "results.json exists and is not a file"),
    ];
    // A directory nobody can create files in, root included (the tests may run as root,
    // for whom permission bits are no obstacle).
    if cfg!(target_os = "linux") {
        cases.push((PathBuf::from("/proc"), "cannot write there"));
    }
    for (out_dir, fragment) in cases {
        let started = std::time::Instant::now();
        let out = riskstl(&[
            "experiment",
            "paper",
            "--runs",
            "1000",
            "--out",
            out_dir.to_str().expect("utf-8"),
        ]);
        let secs = started.elapsed().as_secs_f64();
        let err = stderr(&out);
        assert_eq!(out.status.code(), Some(2), "{err}");
        let named = format!("--out {}", out_dir.display());
        assert!(err.contains(&named) && err.contains(fragment), "{err}");
        assert!(out.stdout.is_empty());
        // 1000 runs of the paper preset take minutes; the check takes milliseconds.
        assert!(secs < 20.0, "{secs} s: the runs were started");
    }
    assert_eq!(
        std::fs::read_to_string(&file).expect("kept"),
        "not a directory"
    );
    assert!(!file.join("below").exists());
    let _ = std::fs::remove_dir_all(dir);
}

/// A failing write leaves the old set as it was: no new results.json beside an old
/// figure.svg, and no temporary files left behind. The write is made to fail by a
/// file-size limit that the small results.json fits under but runs.json does not.
#[cfg(target_os = "linux")]
#[test]
fn a_failed_write_keeps_the_old_set_whole() {
    let dir = temp_dir("keep");
    let d = dir.to_str().expect("utf-8").to_string();
    for (name, old) in [
        ("results.json", "old results"),
        ("runs.json", "old runs"),
        ("figure.svg", "old figure"),
    ] {
        std::fs::write(dir.join(name), old).expect("old file");
    }
    // runs.json of 2 runs is ~10 KB and results.json ~3 KB: a 4 KB file-size limit
    // (ulimit -f counts 1 KB blocks in bash) lets results.json through but not runs.json.
    let args = with(QUICK, &["--out", &d]).join("' '");
    let script = format!(
        "trap '' XFSZ; ulimit -f 4; exec '{}' '{args}'",
        env!("CARGO_BIN_EXE_riskstl")
    );
    let out = Command::new("bash")
        .args(["-c", &script])
        .current_dir(env!("CARGO_MANIFEST_DIR"))
        .output()
        .expect("bash");
    let err = stderr(&out);
    assert_eq!(out.status.code(), Some(2), "{err}");
    assert!(err.contains("the old files are unchanged"), "{err}");
    assert_eq!(files_in(&dir), ["figure.svg", "results.json", "runs.json"]);
    for (name, old) in [
        ("results.json", "old results"),
        ("runs.json", "old runs"),
        ("figure.svg", "old figure"),
    ] {
        assert_eq!(std::fs::read_to_string(dir.join(name)).expect("read"), old);
    }
    // and a run that can write replaces all three
    let out = run(&with(QUICK, &["--out", &d]));
    assert!(out.status.success(), "{}", stderr(&out));
    assert_eq!(files_in(&dir), ["figure.svg", "results.json", "runs.json"]);
    for name in ["results.json", "runs.json", "figure.svg"] {
        let text = std::fs::read_to_string(dir.join(name)).expect("read");
        assert!(!text.starts_with("old"), "{name} was not replaced");
    }
    let _ = std::fs::remove_dir_all(dir);
}

/// Under a terminal (script(1) gives the command a pseudo-terminal) the progress bar is
/// drawn on stderr; `--quiet` hides it.
#[cfg(target_os = "linux")]
#[test]
fn progress_is_drawn_only_on_a_terminal() {
    let have_script = Command::new("script").arg("--version").output().is_ok();
    if !have_script {
        eprintln!("script(1) not found: util-linux is not installed; skipped");
        return;
    }
    let under_tty = |extra: &str| {
        let cmd = format!(
            "'{}' {} {extra} >/dev/null",
            env!("CARGO_BIN_EXE_riskstl"),
            QUICK.join(" ")
        );
        let out = Command::new("script")
            .args(["-qec", &cmd, "/dev/null"])
            .current_dir(env!("CARGO_MANIFEST_DIR"))
            .output()
            .expect("script runs");
        assert!(out.status.success(), "{}", stderr(&out));
        String::from_utf8_lossy(&out.stdout).into_owned()
    };
    let shown = under_tty("");
    assert!(
        shown.contains("runs"),
        "no progress bar on the terminal: {shown:?}"
    );
    let quiet = under_tty("--quiet");
    assert!(!quiet.contains("runs"), "--quiet drew a bar: {quiet:?}");
}
