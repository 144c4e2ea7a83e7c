//! Golden scenario files: every file in fixtures/scenarios/valid prepares; every file in
//! fixtures/scenarios/invalid fails at the field path pinned in its sibling `.field` file.
use riskstl::scenario::{preset, Scenario};
use std::path::Path;

fn files(dir: &str) -> Vec<std::path::PathBuf> {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("tests/fixtures/scenarios")
        .join(dir);
    let mut v: Vec<_> = std::fs::read_dir(dir)
        .expect("fixture dir")
        .filter_map(|e| e.ok().map(|e| e.path()))
        .filter(|p| p.extension().is_some_and(|e| e == "json"))
        .collect();
    v.sort();
    v
}

fn read(path: &Path) -> Result<Scenario, riskstl::scenario::ScenarioError> {
    Scenario::from_json(&std::fs::read_to_string(path).expect("readable"))
}

#[test]
fn valid_scenarios_prepare() {
    let all = files("valid");
    assert!(all.len() >= 4);
    for path in all {
        let s = read(&path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
        s.prepare()
            .unwrap_or_else(|e| panic!("{}: {e}", path.display()));
        // the preset files are exactly the presets
        let stem = path.file_stem().and_then(|s| s.to_str()).unwrap_or("");
        if let Some(p) = preset(stem) {
            assert_eq!(p, s, "{stem}.json differs from the preset");
        }
    }
}

#[test]
fn invalid_scenarios_fail_at_the_pinned_field() {
    let all = files("invalid");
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
fn matrix_scenario_builds_the_given_model() {
    let path =
        Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/fixtures/scenarios/valid/matrices.json");
    let p = read(&path).expect("reads").prepare().expect("valid");
    assert_eq!(p.problem.system.variables, ["p", "v"]);
    assert_eq!(p.problem.system.inputs, ["a"]);
    // over 0.2 s: A^2 = [[1, 0.2], [0, 1]], B + A B = [0.005 + 0.005 + 0.01, 0.2]
    let (a, b) = (p.problem.mpc.system.a_at(0), p.problem.mpc.system.b_at(0));
    assert!((a[(0, 1)] - 0.2).abs() < 1e-15 && (b[(0, 0)] - 0.02).abs() < 1e-15);
    assert!((b[(1, 0)] - 0.2).abs() < 1e-15);
    // risk bounds: annotations kept (no definitions entry), default for nothing else
    let reach = p
        .problem
        .checks
        .iter()
        .find(|c| c.name == "reach")
        .expect("reach");
    let cap = p
        .problem
        .checks
        .iter()
        .find(|c| c.name == "cap")
        .expect("cap");
    assert_eq!((reach.delta, cap.delta), (0.2, 0.1));
    // partial solver settings: the given node limit, the library default elsewhere
    assert_eq!(p.problem.mpc.solver.node_limit, 2000);
    assert_eq!(
        p.problem.mpc.solver.time_limit,
        riskstl::milp::BnbSettings::default().time_limit
    );
}
