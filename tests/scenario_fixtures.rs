//! Golden scenario files: every built-in preset (`src/scenario/presets/*.json`, the files
//! the library compiles in) and every file in fixtures/scenarios/valid prepares; every
//! file in fixtures/scenarios/invalid fails at the field path pinned in its sibling
//! `.field` file.
//!
//! An invalid fixture is either a scenario of its own or a patch of a preset,
//! `{ "preset": NAME, "set": { "/json/pointer": value, ... } }`, so that no fixture
//! repeats a preset.
use riskstl::scenario::{preset, preset_json, Scenario, ScenarioError, PRESETS};
use serde_json::Value;
use std::path::{Path, PathBuf};

fn json_files(dir: &Path) -> Vec<PathBuf> {
    let mut v: Vec<_> = std::fs::read_dir(dir)
        .expect("fixture dir")
        .filter_map(|e| e.ok().map(|e| e.path()))
        .filter(|p| p.extension().is_some_and(|e| e == "json"))
        .collect();
    v.sort();
    v
}

fn root() -> &'static Path {
    Path::new(env!("CARGO_MANIFEST_DIR"))
}

fn fixtures(dir: &str) -> Vec<PathBuf> {
    json_files(&root().join("tests/fixtures/scenarios").join(dir))
}

/// Sets `pointer` (RFC 6901, `/a/0/b`) in `doc` to `value`, adding the last key of an
/// object if it is missing.
fn set(doc: &mut Value, pointer: &str, value: Value) {
    let (parent, key) = pointer.rsplit_once('/').expect("a pointer starts with /");
    let target = doc
        .pointer_mut(parent)
        .unwrap_or_else(|| panic!("{pointer}: no {parent}"));
    match target {
        Value::Object(m) => {
            m.insert(key.to_string(), value);
        }
        Value::Array(a) => {
            let i: usize = key.parse().expect("an array index");
            a[i] = value;
        }
        other => panic!("{pointer}: {other} is not a container"),
    }
}

/// The scenario text of a fixture: the file, or the patched preset.
fn scenario_text(path: &Path) -> String {
    let text = std::fs::read_to_string(path).expect("readable");
    let doc: Value = serde_json::from_str(&text).expect("a fixture is JSON");
    let Some(name) = doc.get("preset").and_then(Value::as_str) else {
        return text;
    };
    let mut base: Value =
        serde_json::from_str(preset_json(name).expect("known preset")).expect("preset JSON");
    for (pointer, value) in doc["set"].as_object().expect("set: {pointer: value}") {
        set(&mut base, pointer, value.clone());
    }
    base.to_string()
}

fn read(path: &Path) -> Result<Scenario, ScenarioError> {
    Scenario::from_json(&scenario_text(path))
}

#[test]
fn the_preset_files_are_the_presets_and_prepare() {
    let files = json_files(&root().join("src/scenario/presets"));
    let names: Vec<String> = files
        .iter()
        .map(|p| {
            p.file_stem()
                .and_then(|s| s.to_str())
                .unwrap_or("")
                .to_string()
        })
        .collect();
    let mut listed: Vec<&str> = PRESETS.to_vec();
    listed.sort();
    let mut on_disk: Vec<&str> = names.iter().map(String::as_str).collect();
    on_disk.sort();
    assert_eq!(
        on_disk, listed,
        "every preset file is listed in PRESETS and back"
    );
    for (path, name) in files.iter().zip(&names) {
        let s = read(path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
        assert_eq!(s.name, *name, "{} names itself", path.display());
        assert_eq!(
            preset(name),
            Some(s.clone()),
            "{name}: compiled in as on disk"
        );
        s.prepare().unwrap_or_else(|e| panic!("{name}: {e}"));
    }
}

#[test]
fn valid_scenarios_prepare() {
    let all = fixtures("valid");
    assert!(!all.is_empty());
    for path in all {
        let s = read(&path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
        s.prepare()
            .unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    }
}

#[test]
fn invalid_scenarios_fail_at_the_pinned_field() {
    let all = fixtures("invalid");
    assert!(all.len() >= 8);
    for path in all {
        let field = std::fs::read_to_string(path.with_extension("field")).expect("field file");
        let err = match read(&path) {
            Ok(s) => s.prepare().err(),
            Err(e) => Some(e),
        };
        let err = err.unwrap_or_else(|| panic!("{} was accepted", path.display()));
        assert_eq!(err.field, field.trim(), "{}: {err}", path.display());
        assert!(!err.message.is_empty());
    }
}

#[test]
fn a_patch_changes_only_what_it_sets() {
    // the patch applier itself: the patched preset differs from the preset exactly there
    let path = root().join("tests/fixtures/scenarios/invalid/student-t-nu.json");
    let patched: Value = serde_json::from_str(&scenario_text(&path)).expect("json");
    let mut base: Value = serde_json::from_str(preset_json("paper").expect("paper")).expect("json");
    assert_ne!(patched, base);
    base["disturbance"]["distribution"]["student-t"]["nu"] = serde_json::json!(1.5);
    assert_eq!(patched, base);
}

#[test]
fn matrix_scenario_builds_the_given_model() {
    let path = root().join("tests/fixtures/scenarios/valid/matrices.json");
    let p = read(&path).expect("reads").prepare().expect("valid");
    let (sim, mpc) = (&p.problem, &p.problem.mpc);
    assert_eq!(sim.system.variables(), ["p", "v"]);
    assert_eq!(sim.system.inputs(), ["a"]);
    // over 0.2 s: A^2 = [[1, 0.2], [0, 1]], B + A B = [0.005 + 0.005 + 0.01, 0.2]
    let (a, b) = (mpc.system.a_at(0), mpc.system.b_at(0));
    assert!((a[(0, 1)] - 0.2).abs() < 1e-15 && (b[(0, 0)] - 0.02).abs() < 1e-15);
    assert!((b[(1, 0)] - 0.2).abs() < 1e-15);
    // risk bounds: annotations kept (no definitions entry), default for nothing else
    let delta = |name: &str| {
        let check = sim.checks.iter().find(|c| c.name == name);
        check.unwrap_or_else(|| panic!("{name} checked")).delta
    };
    assert_eq!((delta("reach"), delta("cap")), (0.2, 0.1));
    // partial solver settings: the given node limit, the library default elsewhere
    assert_eq!(mpc.solver.node_limit, 2000);
    assert_eq!(
        mpc.solver.time_limit,
        riskstl::milp::BnbSettings::default().time_limit
    );
}
