//! The command line's grammar, run as a user meets it (the real binary): help and version
//! on every subcommand, `--opt=value`, suggestions for misspelt commands and options,
//! non-UTF-8 arguments (issue 12 item 5), shell completions, and flag errors that name the
//! flag (issue 12 item 20, `--settings '[]'`).
use std::ffi::OsStr;
use std::process::{Command, Output};

fn riskstl<S: AsRef<OsStr>>(args: &[S]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_riskstl"))
        .args(args)
        .current_dir(env!("CARGO_MANIFEST_DIR"))
        .output()
        .expect("run riskstl")
}

fn stdout(out: &Output) -> String {
    String::from_utf8_lossy(&out.stdout).into_owned()
}

fn stderr(out: &Output) -> String {
    String::from_utf8_lossy(&out.stderr).into_owned()
}

/// Exit code 2, nothing on stdout, every fragment on stderr; never a panic.
fn fails_with(args: &[&str], fragments: &[&str]) -> String {
    let out = riskstl(args);
    let err = stderr(&out);
    assert_eq!(out.status.code(), Some(2), "{args:?}: {err}");
    assert!(out.stdout.is_empty(), "{args:?}: {}", stdout(&out));
    assert!(!err.contains("panicked"), "{args:?}: {err}");
    for f in fragments {
        assert!(err.contains(f), "{args:?}: {err:?} lacks {f:?}");
    }
    err
}

/// Every subcommand, as the words that select it.
const SUBCOMMANDS: &[&[&str]] = &[
    &[],
    &["parse"],
    &["eval"],
    &["tighten"],
    &["risk"],
    &["milp"],
    &["milp", "solve"],
    &["milp", "export"],
    &["scenario"],
    &["scenario", "list"],
    &["scenario", "show"],
    &["scenario", "check"],
    &["experiment"],
    &["simulate"],
    &["completions"],
];

#[test]
fn help_on_every_subcommand_exits_0_on_stdout() {
    for words in SUBCOMMANDS {
        for flag in ["--help", "-h"] {
            let mut args = words.to_vec();
            args.push(flag);
            let out = riskstl(&args);
            assert_eq!(out.status.code(), Some(0), "{args:?}: {}", stderr(&out));
            let text = stdout(&out);
            assert!(text.contains("Usage: riskstl"), "{args:?}: {text}");
            assert!(out.stderr.is_empty(), "{args:?}");
        }
    }
    // `help SUBCOMMAND` too, and the options are described
    let out = riskstl(&["help", "experiment"]);
    assert_eq!(out.status.code(), Some(0));
    let text = stdout(&out);
    for flag in ["--runs", "--seed", "--out", "--table", "--quiet"] {
        assert!(text.contains(flag), "{text}");
    }
    assert!(text.contains("Without --out nothing is written"), "{text}");
}

#[test]
fn version_prints_the_crate_version() {
    let version = env!("CARGO_PKG_VERSION");
    for (args, name) in [
        (&["--version"][..], "riskstl"),
        (&["-V"], "riskstl"),
        (&["parse", "--version"], "riskstl-parse"),
    ] {
        let out = riskstl(args);
        assert_eq!(out.status.code(), Some(0), "{args:?}");
        assert_eq!(stdout(&out), format!("{name} {version}\n"), "{args:?}");
    }
}

#[test]
fn no_command_and_unknown_commands_are_usage_errors_with_suggestions() {
    fails_with(&[], &["Usage: riskstl <COMMAND>"]);
    fails_with(&["frobnicate"], &["unrecognized subcommand 'frobnicate'"]);
    fails_with(
        &["pars", "x >= 0"],
        &["a similar subcommand exists: 'parse'"],
    );
    fails_with(
        &["experimnt", "paper"],
        &["a similar subcommand exists: 'experiment'"],
    );
    fails_with(
        &["milp", "slove", "x.mps"],
        &["a similar subcommand exists: 'solve'"],
    );
    fails_with(
        &["milp", "solve", "examples/problem.mps", "--time-limt", "1"],
        &["a similar argument exists: '--time-limit'"],
    );
    fails_with(
        &["scenario", "show", "papr"],
        &["invalid value 'papr'", "paper"],
    );
    fails_with(
        &[
            "tighten",
            "x >= 0",
            "--system",
            "examples/system.json",
            "--measure",
            "drvar",
        ],
        &["invalid value 'drvar' for '--measure", "dr-var"],
    );
}

#[test]
fn options_take_their_value_with_an_equals_sign_too() {
    let spaced = riskstl(&["parse", "F[0,0.3] x >= 1", "--dt", "0.1"]);
    let joined = riskstl(&["parse", "--dt=0.1", "F[0,0.3] x >= 1"]);
    assert!(spaced.status.success() && joined.status.success());
    assert_eq!(spaced.stdout, joined.stdout);
    let v: serde_json::Value = serde_json::from_slice(&joined.stdout).expect("JSON");
    assert_eq!(v["len"], 3, "0.3 s at dt = 0.1 is 3 steps");
    // a formula starting with '-' is a formula, not an option
    let neg = riskstl(&["parse", "-x >= 1"]);
    assert!(neg.status.success(), "{}", stderr(&neg));
    let v: serde_json::Value = serde_json::from_slice(&neg.stdout).expect("JSON");
    assert_eq!(v["predicates"][0]["coeffs"], serde_json::json!([[0, -1.0]]));
}

#[cfg(unix)]
#[test]
fn non_utf8_arguments_are_errors_not_panics() {
    use std::os::unix::ffi::OsStrExt;
    let bad = OsStr::from_bytes(b"x >= \xff");
    for args in [
        vec![OsStr::new("parse"), bad],
        vec![OsStr::from_bytes(b"\xffparse")],
        vec![
            OsStr::new("parse"),
            OsStr::new("x >= 0"),
            OsStr::new("--dt"),
            bad,
        ],
        vec![OsStr::new("scenario"), OsStr::new("show"), bad],
    ] {
        let out = riskstl(&args);
        let err = stderr(&out);
        assert_eq!(out.status.code(), Some(2), "{args:?}: {err}");
        assert!(!err.contains("panicked"), "{err}");
        assert!(err.starts_with("error: "), "{err}");
    }
    let out = riskstl(&[OsStr::new("parse"), bad]);
    assert!(stderr(&out).contains("invalid UTF-8"), "{}", stderr(&out));
    // A path is not text: a file whose name is not UTF-8 is read like any other.
    let dir = std::env::temp_dir().join(format!("riskstl-usage-{}", std::process::id()));
    std::fs::create_dir_all(&dir).expect("temp dir");
    let name = OsStr::from_bytes(b"trace-\xff.csv");
    std::fs::write(dir.join(name), "x\n2\n").expect("write trace");
    let path = dir.join(name);
    let out = riskstl(&[
        OsStr::new("eval"),
        OsStr::new("x >= 0"),
        OsStr::new("--trace"),
        path.as_os_str(),
    ]);
    assert!(out.status.success(), "{}", stderr(&out));
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).expect("JSON");
    assert_eq!(v["robustness"], 2.0);
    let _ = std::fs::remove_dir_all(dir);
}

#[test]
fn completions_are_scripts_for_every_shell() {
    for (shell, marker) in [
        ("bash", "complete -F"),
        ("zsh", "#compdef riskstl"),
        ("fish", "complete -c riskstl"),
        ("elvish", "riskstl"),
        ("powershell", "Register-ArgumentCompleter"),
    ] {
        let out = riskstl(&["completions", shell]);
        assert!(out.status.success(), "{shell}: {}", stderr(&out));
        let text = stdout(&out);
        assert!(text.contains(marker), "{shell}: {text}");
        // subcommands and their options are in the script
        for word in ["experiment", "tighten", "saturate-after"] {
            assert!(text.contains(word), "{shell} lacks {word}");
        }
    }
    fails_with(&["completions", "tcsh"], &["invalid value 'tcsh'", "bash"]);
}

/// The bash script really completes: sourced into bash, it offers the subcommands and a
/// subcommand's options.
#[test]
fn bash_completion_completes_subcommands_and_options() {
    let out = riskstl(&["completions", "bash"]);
    let script = stdout(&out);
    let probe = format!(
        "{script}\n\
         COMP_WORDS=(riskstl exp); COMP_CWORD=1; COMP_LINE='riskstl exp'; COMP_POINT=11\n\
         _riskstl riskstl exp riskstl; echo \"1:${{COMPREPLY[*]}}\"\n\
         COMP_WORDS=(riskstl experiment --ta); COMP_CWORD=2\n\
         _riskstl riskstl --ta experiment; echo \"2:${{COMPREPLY[*]}}\"\n"
    );
    let bash = Command::new("bash")
        .args(["--norc", "-c", &probe])
        .output()
        .expect("bash runs");
    let text = stdout(&bash);
    assert!(text.contains("1:experiment"), "{text} {}", stderr(&bash));
    assert!(text.contains("2:--table"), "{text} {}", stderr(&bash));
}

/// Flag errors name the flag; no "invalid model:" (that is for model files).
#[test]
fn flag_errors_name_the_flag_not_an_invalid_model() {
    let mps = "examples/problem.mps";
    for (args, fragment) in [
        (
            vec!["--time-limit", "0"],
            "'--time-limit <SECONDS>': 0 is not positive",
        ),
        (
            vec!["--time-limit", "-1"],
            "'--time-limit <SECONDS>': -1 is not positive",
        ),
        (
            vec!["--time-limit", "nan"],
            "'--time-limit <SECONDS>': expected a finite number",
        ),
        (vec!["--gap", "-0.1"], "'--gap <GAP>': -0.1 is negative"),
        (
            vec!["--lp-engine", "gurobi"],
            "invalid value 'gurobi' for '--lp-engine",
        ),
        (
            vec!["--settings", r#"{"time_limit": -1}"#],
            "--settings: setting time_limit = -1 is out of range",
        ),
        (
            vec!["--settings", r#"{"int_tol": 0.7}"#],
            "--settings: setting int_tol = 0.7 is out of range",
        ),
        (
            vec!["--settings", r#"{"rel_gap": -1}"#],
            "--settings: setting rel_gap = -1 is out of range",
        ),
        (
            vec!["--settings", r#"{"lp_max_iter": 0}"#],
            "--settings: setting lp_max_iter = 0 is out of range",
        ),
        (
            vec!["--settings", r#"{"nodes": 1}"#],
            "--settings: nodes: unknown field `nodes`",
        ),
        (
            vec!["--settings", r#"{"node_limit": "many"}"#],
            "--settings: node_limit: invalid type: string \"many\"",
        ),
        (vec!["--settings", "not json"], "--settings: not JSON"),
    ] {
        let mut all = vec!["milp", "solve", mps];
        all.extend(args.iter().copied());
        let err = fails_with(&all, &[fragment]);
        assert!(!err.contains("invalid model"), "{all:?}: {err}");
    }
    // tighten, risk, experiment and export flags are checked the same way
    let tighten = |extra: &[&'static str]| {
        [
            &["tighten", "x >= 0", "--system", "examples/system.json"][..],
            extra,
        ]
        .concat()
    };
    let risk = |extra: &[&'static str]| {
        [
            &["risk", "x >= 0", "--runs", "examples/runs.json"][..],
            extra,
        ]
        .concat()
    };
    for (args, fragment) in [
        (
            tighten(&["--delta", "0"]),
            "'--delta <DELTA>': 0 is not in (0, 1]",
        ),
        (tighten(&["--delta", "1.5"]), "1.5 is not in (0, 1]"),
        (tighten(&["--samples", "0"]), "'--samples <SAMPLES>'"),
        (tighten(&["--saturate-after", "-1"]), "-1 is negative"),
        (
            risk(&["--measure", "var"]),
            "--measure var: --delta is required",
        ),
        (
            risk(&["--measure", "mean-variance"]),
            "--lambda is required",
        ),
        (vec!["experiment", "paper", "--runs", "0"], "'--runs <N>'"),
        (
            vec!["experiment", "paper", "--runs", "many"],
            "invalid value 'many' for '--runs <N>'",
        ),
        (
            vec!["experiment", "paper", "--seed", "-1"],
            "'--seed <SEED>'",
        ),
        (
            vec!["milp", "export", "paper", "--kind", "robust"],
            "invalid value 'robust' for '--kind",
        ),
    ] {
        let err = fails_with(&args, &[fragment]);
        assert!(!err.contains("invalid model"), "{args:?}: {err}");
    }
}

/// `--settings` must be a JSON object: serde would read `[]` as "all defaults".
#[test]
fn settings_must_be_a_json_object() {
    for (json, kind) in [
        ("[]", "an array"),
        ("[1000]", "an array"),
        ("null", "null"),
        ("7", "a number"),
        ("\"fast\"", "a string"),
        ("true", "a boolean"),
    ] {
        fails_with(
            &["milp", "solve", "examples/problem.mps", "--settings", json],
            &[&format!(
                "--settings: expected a JSON object such as '{{\"node_limit\": 1000}}', got {kind}"
            )],
        );
    }
    // the empty object is the defaults, and a subset is applied
    let out = riskstl(&["milp", "solve", "examples/problem.mps", "--settings", "{}"]);
    assert!(out.status.success(), "{}", stderr(&out));
    let out = riskstl(&[
        "milp",
        "solve",
        "examples/problem.mps",
        "--settings",
        r#"{"node_limit": 1}"#,
    ]);
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).expect("JSON");
    assert!(v["nodes"].as_u64().is_some_and(|n| n <= 1), "{v}");
}
