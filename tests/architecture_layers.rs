//! The module dependencies follow the pipeline (shared/STYLE.md, issue 14):
//! `stl → system → risk → milp → mpc → sim → scenario → plot`, with the crate's error
//! type, the wasm facade and the binary on top. A module may use itself and the stages
//! before it, never a later one, so there are no cycles.
//!
//! The test reads every `crate::<module>` path in the code of `src/<module>.rs` and
//! `src/<module>/**.rs` (comments are skipped) and fails on any path to a later stage.
//! `risk` comes after `system`: the tightening needs the system's covariances.

use std::path::{Path, PathBuf};

/// The stages in pipeline order; a module may depend only on those before it.
const ORDER: &[&str] = &[
    "stl", "system", "risk", "milp", "mpc", "sim", "scenario", "plot", "error", "wasm",
];

fn rank(module: &str) -> Option<usize> {
    ORDER.iter().position(|m| *m == module)
}

fn sources(dir: &Path, out: &mut Vec<PathBuf>) {
    let Ok(entries) = std::fs::read_dir(dir) else {
        return;
    };
    for e in entries.flatten() {
        let path = e.path();
        if path.is_dir() {
            sources(&path, out);
        } else if path.extension().is_some_and(|x| x == "rs") {
            out.push(path);
        }
    }
}

/// The files of a module: `src/<m>.rs` and everything under `src/<m>/`.
fn module_files(src: &Path, module: &str) -> Vec<PathBuf> {
    let mut files = Vec::new();
    let single = src.join(format!("{module}.rs"));
    if single.is_file() {
        files.push(single);
    }
    sources(&src.join(module), &mut files);
    files.sort();
    files
}

/// The code of a line without its `//` comment (doc comments included).
fn code(line: &str) -> &str {
    match line.find("//") {
        Some(i) => &line[..i],
        None => line,
    }
}

/// Every module named by a `crate::<module>` path in `text`, with its line number.
fn crate_paths(text: &str) -> Vec<(usize, String)> {
    let mut out = Vec::new();
    for (n, line) in text.lines().enumerate() {
        let line = code(line);
        let mut rest = line;
        while let Some(i) = rest.find("crate::") {
            let before = rest[..i].chars().next_back();
            rest = &rest[i + "crate::".len()..];
            // `riskstl_crate::` or `$crate::` are not paths of this crate
            if before.is_some_and(|c| c.is_alphanumeric() || c == '_' || c == '$') {
                continue;
            }
            let name: String = rest
                .chars()
                .take_while(|c| c.is_alphanumeric() || *c == '_')
                .collect();
            if !name.is_empty() {
                out.push((n + 1, name));
            }
        }
    }
    out
}

/// `(file, line, from, to)` for every dependency on a later stage.
fn violations(src: &Path) -> Vec<(PathBuf, usize, String, String)> {
    let mut bad = Vec::new();
    for (r, module) in ORDER.iter().enumerate() {
        for file in module_files(src, module) {
            let text = std::fs::read_to_string(&file).expect("readable source");
            for (line, target) in crate_paths(&text) {
                match rank(&target) {
                    Some(t) if t > r => {
                        bad.push((file.clone(), line, module.to_string(), target));
                    }
                    // `crate::Error` / `crate::Result` are the error module's re-exports
                    None if target == "Error" || target == "Result" => {
                        bad.push((file.clone(), line, module.to_string(), "error".into()));
                    }
                    _ => {}
                }
            }
        }
    }
    bad
}

#[test]
fn modules_depend_only_on_earlier_stages() {
    let src = Path::new(env!("CARGO_MANIFEST_DIR")).join("src");
    let bad = violations(&src);
    let report: Vec<String> = bad
        .iter()
        .map(|(f, l, from, to)| format!("{}:{l}: {from} uses {to}", f.display()))
        .collect();
    assert!(
        report.is_empty(),
        "dependencies against the pipeline order {ORDER:?}:\n{}",
        report.join("\n")
    );
}

#[test]
fn every_module_of_the_crate_has_a_stage() {
    // a new top-level module must be placed in ORDER (or the test above would not see it)
    let src = Path::new(env!("CARGO_MANIFEST_DIR")).join("src");
    let lib = std::fs::read_to_string(src.join("lib.rs")).expect("lib.rs");
    for line in lib.lines().map(str::trim) {
        if let Some(rest) = line.strip_prefix("pub mod ").or(line.strip_prefix("mod ")) {
            let name = rest.trim_end_matches(';');
            assert!(rank(name).is_some(), "module {name} is not in ORDER");
        }
    }
}

#[test]
fn the_scanner_sees_uses_paths_and_skips_comments() {
    // the checker itself, on a made-up file: a `use`, an inline path, a doc link
    let text = "use crate::sim::RunResult;\n\
                fn f() -> crate::scenario::Prepared { todo!() }\n\
                /// see [`crate::plot::experiment_svg`]\n\
                let x = 1; // crate::wasm is not used\n\
                macro_rules! m { () => { $crate::stl::parse } }\n\
                let e: crate::Error;";
    let found: Vec<(usize, String)> = crate_paths(text);
    assert_eq!(
        found,
        [
            (1, "sim".to_string()),
            (2, "scenario".to_string()),
            (6, "Error".to_string())
        ]
    );
}

#[test]
fn solver_internals_and_fixtures_are_not_public_api() {
    // issue 14: the branch and bound's internals are crate-private, and the benchmark
    // fixtures (synthetic MILP, the paper's first step) live in tests/milp_support
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let milp = std::fs::read_to_string(root.join("src/milp/mod.rs")).expect("milp/mod.rs");
    let declared = |vis: &str, m: &str| milp.lines().any(|l| l.trim() == format!("{vis}mod {m};"));
    for m in ["clock", "conic", "presolve", "propagate", "simplex"] {
        assert!(declared("pub(crate) ", m), "milp::{m} must be pub(crate)");
    }
    for m in ["synthetic", "relax"] {
        assert!(
            !declared("pub ", m) && !declared("pub(crate) ", m) && !declared("", m),
            "milp::{m} must not exist in the library"
        );
    }
    assert!(!root.join("src/milp/encode/paper.rs").exists());
    assert!(root.join("tests/milp_support/synthetic.rs").is_file());
    assert!(root.join("tests/milp_support/paper.rs").is_file());
}

#[test]
fn validated_types_have_no_public_fields() {
    // issue 14: `LinearSystem`, `Disturbance` and `Trace` are built only by their
    // constructors (which validate), so none of their fields may be `pub`
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("src");
    for (file, name) in [
        ("system/linear.rs", "LinearSystem"),
        ("system/disturbance.rs", "Disturbance"),
        ("stl/trace.rs", "Trace"),
    ] {
        let text = std::fs::read_to_string(root.join(file)).expect("source");
        let start = format!("pub struct {name} {{");
        let body = text.split(&start).nth(1).expect("struct definition");
        let body = &body[..body.find("\n}").expect("end of struct")];
        let public: Vec<&str> = body
            .lines()
            .map(str::trim)
            .filter(|l| l.starts_with("pub"))
            .collect();
        assert!(public.is_empty(), "{name} has public fields: {public:?}");
    }
}
