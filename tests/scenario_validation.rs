//! Scenario validation: every error names the offending field by its path.
use riskstl::scenario::{preset, Distribution, Dynamics, MatrixDynamics, Scenario, PRESETS};

fn field_of(s: &Scenario) -> String {
    match s.prepare() {
        Ok(_) => "<ok>".to_string(),
        Err(e) => e.field,
    }
}

fn paper() -> Scenario {
    preset("paper").expect("paper preset")
}

#[test]
fn timing_errors_name_their_field() {
    let mut s = paper();
    s.model_step = 0.0;
    assert_eq!(field_of(&s), "model_step");
    let mut s = paper();
    s.control_period = f64::NAN;
    assert_eq!(field_of(&s), "control_period");
    let mut s = paper();
    s.control_period = 0.25; // not a multiple of 0.1
    assert_eq!(field_of(&s), "control_period");
}

#[test]
fn agent_errors_name_the_agent_and_entry() {
    let mut s = paper();
    s.agents[1].initial_state.pop();
    assert_eq!(field_of(&s), "agents[1].initial_state");
    let mut s = paper();
    s.agents[0].initial_state[2] = f64::INFINITY;
    assert_eq!(field_of(&s), "agents[0].initial_state[2]");
    let mut s = paper();
    s.agents[1].input_bounds = Some(vec![(Some(1.0), Some(-1.0)), (None, None)]);
    assert_eq!(field_of(&s), "agents[1].input_bounds[0]");
    let mut s = paper();
    s.agents[0].state_bounds = Some(vec![(None, None)]);
    assert_eq!(field_of(&s), "agents[0].state_bounds");
    let mut s = paper();
    s.agents[1].name = "1".into(); // x1 twice
    assert_eq!(field_of(&s), "agents[1].name");
    let mut s = paper();
    s.agents[0].position = Some([0, 4]);
    assert_eq!(field_of(&s), "agents[0].position");
    let mut s = paper();
    s.agents.clear();
    assert_eq!(field_of(&s), "agents");
}

#[test]
fn matrix_dynamics_errors_name_the_row() {
    let mut s = paper();
    s.agents[1].dynamics = Dynamics::Matrices(MatrixDynamics {
        states: vec!["x".into(), "y".into()],
        inputs: vec!["u".into()],
        a: vec![vec![1.0, 0.0], vec![0.0]],
        b: vec![vec![0.0], vec![1.0]],
    });
    s.agents[1].initial_state = vec![0.0, 0.0];
    s.agents[1].input_bounds = None;
    s.agents[1].state_bounds = None;
    assert_eq!(field_of(&s), "agents[1].dynamics.matrices.a[1]");
}

#[test]
fn disturbance_errors_name_their_field() {
    let mut s = paper();
    if let Some(d) = s.disturbance.as_mut() {
        d.states = Some(vec!["vx1".into(), "vz".into()]);
    }
    assert_eq!(field_of(&s), "disturbance.states[1]");
    let mut s = paper();
    if let Some(d) = s.disturbance.as_mut() {
        d.distribution = Distribution::StudentT { nu: 2.0 };
    }
    assert_eq!(field_of(&s), "disturbance.distribution.student-t.nu");
    let mut s = paper();
    if let Some(d) = s.disturbance.as_mut() {
        d.variance = Some(-1.0);
    }
    assert_eq!(field_of(&s), "disturbance.variance");
    let mut s = paper();
    if let Some(d) = s.disturbance.as_mut() {
        d.variance = None;
        d.states = None;
        let mut cov = vec![vec![0.0; 8]; 8];
        cov[0][0] = 1.0;
        cov[1][1] = 1.0;
        cov[0][1] = 2.0; // symmetric but indefinite
        cov[1][0] = 2.0;
        d.covariance = Some(cov);
    }
    assert_eq!(field_of(&s), "disturbance.covariance");
}

#[test]
fn controller_and_cost_errors_name_their_field() {
    let mut s = paper();
    s.cost.goals[0].states[1] = "z1".into();
    assert_eq!(field_of(&s), "cost.goals[0].states[1]");
    let mut s = paper();
    s.cost.goals[0].point.push(1.0);
    assert_eq!(field_of(&s), "cost.goals[0].point");
    let mut s = paper();
    s.cost.input_l1 = -1.0;
    assert_eq!(field_of(&s), "cost.input_l1");
    let mut s = paper();
    s.tightening.saturate_after = Some(0.3);
    assert_eq!(field_of(&s), "tightening.saturate_after");
    let mut s = paper();
    s.mpc.horizon = Some(-1.0);
    assert_eq!(field_of(&s), "mpc.horizon");
    let mut s = paper();
    s.solver.time_limit = 0.0;
    assert_eq!(field_of(&s), "solver.time_limit");
    let mut s = paper();
    s.runs = 0;
    assert_eq!(field_of(&s), "runs");
}

#[test]
fn formula_and_risk_bound_errors_name_their_field() {
    let mut s = paper();
    s.formula = "G[0,1] z9 >= 0".into(); // unknown variable
    assert_eq!(field_of(&s), "formula");
    let mut s = paper();
    s.risk_bounds.definitions.insert("nowhere".into(), 0.1);
    assert_eq!(field_of(&s), "risk_bounds.definitions.nowhere");
    let mut s = paper();
    s.risk_bounds.definitions.insert("avoid1".into(), 1.5);
    assert_eq!(field_of(&s), "risk_bounds.definitions.avoid1");
    let mut s = paper();
    s.risk_bounds.default = Some(0.0);
    assert_eq!(field_of(&s), "risk_bounds.default");
    // a named temporal definition is reported by every run
    let mut s = paper();
    s.formula = s.formula.replace("safety & goal", "safety & early & goal");
    s.formula = format!("let early = F[0,3] x1 >= -5;\n{}", s.formula);
    let p = s.prepare().expect("early definition");
    assert!(p.problem.subformulas.iter().any(|d| d.name == "early"));
}

#[test]
fn unknown_fields_are_rejected() {
    let mut v = serde_json::to_value(paper()).expect("serialise");
    v["agents"][0]["colour"] = serde_json::json!("red");
    let e = Scenario::from_json(&v.to_string()).expect_err("unknown field");
    assert!(e.message.contains("colour"), "{}", e.message);
}

#[test]
fn presets_round_trip_through_json_and_validate() {
    for name in PRESETS {
        let s = preset(name).expect("listed preset exists");
        let back = Scenario::from_json(&s.to_json().expect("json")).expect("reads back");
        assert_eq!(back, s);
        let p = s.prepare().unwrap_or_else(|e| panic!("{name}: {e}"));
        assert!(p.problem.mpc.steps > 0);
        assert!(
            !p.problem.checks.is_empty(),
            "{name} has risk-bounded parts"
        );
    }
}

#[test]
fn paper_preset_matches_the_issue() {
    let p = paper().prepare().expect("paper validates");
    // len φ = 3 s / 0.2 s; two model steps per control step
    assert_eq!((p.problem.mpc.steps, p.problem.ratio), (15, 2));
    assert_eq!(
        p.problem.system.variables(),
        ["x1", "y1", "vx1", "vy1", "x2", "y2", "vx2", "vy2"]
    );
    assert_eq!(p.problem.x0, [-1.5, -0.25, 0.0, 0.0, -2.0, -1.0, 0.0, 0.0]);
    // control model of the double integrator over 0.2 s: x+ = x + 0.2 v + 0.02 a
    let a = p.problem.mpc.system.a_at(0);
    let b = p.problem.mpc.system.b_at(0);
    assert!((a[(0, 2)] - 0.2).abs() < 1e-15 && (b[(0, 0)] - 0.02).abs() < 1e-15);
    assert!((b[(2, 0)] - 0.2).abs() < 1e-15);
    // aggregated noise over 0.2 s: velocity variance 2 × 0.005, position 0.1² × 0.005
    let d = p.problem.mpc.disturbance.as_ref().expect("noise");
    assert!((d.cov()[(2, 2)] - 0.01).abs() < 1e-15);
    assert!((d.cov()[(0, 0)] - 0.00005).abs() < 1e-15);
    assert!((d.cov()[(0, 2)] - 0.0005).abs() < 1e-15);
    assert_eq!(d.cov()[(1, 1)], d.cov()[(0, 0)]);
    // saturation after 1 s = 5 control steps
    assert_eq!(p.problem.mpc.tightening.saturate_after_steps, Some(5));
    // risk bounds: obstacle 0.1 per step, goal 0.5 per run, formation 0.5 per step
    let avoid = p
        .problem
        .checks
        .iter()
        .find(|c| c.name == "avoid1")
        .expect("avoid1 checked");
    assert_eq!((avoid.delta, avoid.units.len()), (0.1, 16));
    let reach = p
        .problem
        .checks
        .iter()
        .find(|c| c.name == "reach")
        .expect("reach checked");
    assert_eq!((reach.delta, reach.units.len()), (0.5, 1));
    let form = p
        .problem
        .checks
        .iter()
        .find(|c| c.name == "formation")
        .expect("formation");
    assert_eq!((form.delta, form.units.len()), (0.5, 4 * 11));
}

#[test]
fn seeds_beyond_2_53_are_strings_in_json_and_round_trip() {
    let mut v = serde_json::to_value(paper()).expect("serialise");
    assert_eq!(
        v["seed"],
        serde_json::json!(1),
        "a small seed stays a number"
    );
    for (given, want) in [
        (serde_json::json!("18446744073709551615"), Some(u64::MAX)),
        (serde_json::json!(9007199254740991u64), Some((1 << 53) - 1)),
        (serde_json::json!(18446744073709551615u64), Some(u64::MAX)),
        (serde_json::json!("12"), Some(12)),
        (serde_json::json!(-1), None),
        (serde_json::json!(1.5), None),
        (serde_json::json!("0x10"), None),
    ] {
        v["seed"] = given.clone();
        let s = Scenario::from_json(&v.to_string());
        assert_eq!(s.as_ref().ok().map(|s| s.seed), want, "{given}: {s:?}");
    }
    let mut s = paper();
    s.seed = u64::MAX;
    let text = s.to_json().expect("json");
    assert!(
        text.contains("\"seed\": \"18446744073709551615\""),
        "{text}"
    );
    assert_eq!(Scenario::from_json(&text).expect("reads back"), s);
    s.seed = 1 << 53;
    assert!(s
        .to_json()
        .expect("json")
        .contains("\"seed\": \"9007199254740992\""));
}
