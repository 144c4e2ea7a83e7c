//! system.json (`SystemSpec`): parsing, building, field-naming errors, round trip and the
//! paper preset.
use riskstl::system::presets::{double_integrator_2d, paper_agents, paper_disturbance};
use riskstl::system::{NoiseModel, SystemError, SystemSpec};

fn build(
    text: &str,
) -> Result<
    (
        riskstl::system::LinearSystem,
        Option<riskstl::system::Disturbance>,
    ),
    SystemError,
> {
    SystemSpec::from_json(text)?.build()
}

fn err(text: &str) -> String {
    match build(text) {
        Err(e) => e.to_string(),
        Ok(_) => panic!("expected an error for {text}"),
    }
}

const DI1: &str =
    r#""variables": ["x", "v"], "A": [[1, 0.1], [0, 1]], "B": [[0.005], [0.1]], "dt": 0.1"#;

#[test]
fn minimal_spec_defaults() {
    let (sys, w) = build(&format!("{{{DI1}}}")).unwrap();
    assert_eq!(sys.variables(), ["x", "v"]);
    assert_eq!(sys.inputs(), ["u1"]);
    assert_eq!(sys.a_at(0)[(0, 1)], 0.1);
    assert_eq!(sys.b_at(0)[(0, 0)], 0.005);
    assert!(sys.is_time_invariant());
    assert!(w.is_none());
    assert_eq!(sys.state_bounds()[0], (f64::NEG_INFINITY, f64::INFINITY));
}

#[test]
fn bounds_with_nulls() {
    let (sys, _) = build(&format!(
        r#"{{{DI1}, "inputs": ["a"], "state_bounds": [null, [-1, null]], "input_bounds": [[-2, 2]]}}"#
    ))
    .unwrap();
    assert_eq!(sys.inputs(), ["a"]);
    assert_eq!(sys.state_bounds()[0], (f64::NEG_INFINITY, f64::INFINITY));
    assert_eq!(sys.state_bounds()[1], (-1.0, f64::INFINITY));
    assert_eq!(sys.input_bounds()[0], (-2.0, 2.0));
    let e = err(&format!(r#"{{{DI1}, "input_bounds": [[2, -2]]}}"#));
    assert!(
        e.contains("input_bounds: bound 0 has lower 2 > upper -2"),
        "{e}"
    );
    let e = err(&format!(r#"{{{DI1}, "state_bounds": [null]}}"#));
    assert!(e.contains("state_bounds: 1 entries, expected 2"), "{e}");
}

#[test]
fn matrix_errors_name_the_field() {
    let e = err(
        r#"{"variables": ["a", "b", "c", "d"], "B": [[1], [1], [1], [1]], "dt": 1,
            "A": [[1, 0, 0, 0], [0, 1, 0, 0], [0, 0, 1], [0, 0, 0, 1]]}"#,
    );
    assert_eq!(e, "dimension mismatch: A: row 2 has 3 entries, expected 4");
    let e = err(r#"{"variables": ["x", "v"], "A": [[1, 0]], "B": [[0], [1]], "dt": 1}"#);
    assert!(e.contains("A: 1 rows, expected 2"), "{e}");
    let e = err(r#"{"variables": ["x", "v"], "A": [[1, 0], [0, 1]], "B": [[0, 1], [1]], "dt": 1}"#);
    assert!(e.contains("B: row 1 has 1 entries, expected 2"), "{e}");
    let e = err(&format!(r#"{{{DI1}, "inputs": ["a", "b"]}}"#));
    assert!(e.contains("B: row 0 has 1 entries, expected 2"), "{e}");
    let e = err(r#"{"variables": ["x"], "B": [[1]], "dt": 1}"#);
    assert!(e.contains("A: missing"), "{e}");
    let e = err(r#"{"variables": ["x"], "A": [[1]], "A_t": [[[1]]], "B": [[1]], "dt": 1}"#);
    assert!(e.contains("not both"), "{e}");
    let e = err(r#"{"variables": ["x"], "A": [[1]], "B": [[1]], "dt": 0}"#);
    assert!(e.contains("dt"), "{e}");
    let e = err(r#"{"variables": [], "A": [], "B": [], "dt": 1}"#);
    assert!(e.contains("variables"), "{e}");
}

#[test]
fn unknown_fields_are_rejected() {
    let e = err(&format!(r#"{{{DI1}, "discretize": true}}"#));
    assert!(e.contains("unknown field `discretize`"), "{e}");
    let e = err(&format!(
        r#"{{{DI1}, "disturbance": {{"cov": [[1, 0], [0, 1]], "sigma": 1}}}}"#
    ));
    assert!(e.contains("unknown field `sigma`"), "{e}");
    let e = err(&format!(
        r#"{{{DI1}, "disturbance": {{"cov": [[1, 0], [0, 1]], "distribution": {{"student-t": {{"nu": 3, "df": 3}}}}}}}}"#
    ));
    assert!(e.contains("unknown field `df`"), "{e}");
    let e = err(&format!(
        r#"{{{DI1}, "disturbance": {{"cov": [[1, 0], [0, 1]], "distribution": "cauchy"}}}}"#
    ));
    assert!(e.contains("unknown variant `cauchy`"), "{e}");
}

#[test]
fn disturbance_families() {
    let with = |dist: &str| {
        build(&format!(
            r#"{{{DI1}, "disturbance": {{"mean": [0, 0.5], "cov": [[0, 0], [0, 0.01]]{dist}}}}}"#
        ))
        .map(|(_, w)| w.unwrap())
    };
    let g = with("").unwrap();
    assert_eq!(*g.model(), NoiseModel::Gaussian);
    assert_eq!(g.mean()[1], 0.5);
    assert_eq!(g.cov()[(1, 1)], 0.01);
    assert_eq!(
        *with(r#", "distribution": "gaussian""#).unwrap().model(),
        NoiseModel::Gaussian
    );
    assert_eq!(
        *with(r#", "distribution": "uniform""#).unwrap().model(),
        NoiseModel::Uniform
    );
    assert_eq!(
        *with(r#", "distribution": {"student-t": {"nu": 3}}"#)
            .unwrap()
            .model(),
        NoiseModel::StudentT { nu: 3.0 }
    );
    let e = with(r#", "distribution": {"student-t": {"nu": 2}}"#)
        .unwrap_err()
        .to_string();
    assert!(e.contains("nu > 2"), "{e}");
    // Mean length and missing cov.
    let e = err(&format!(
        r#"{{{DI1}, "disturbance": {{"mean": [0], "cov": [[1, 0], [0, 1]]}}}}"#
    ));
    assert!(e.contains("disturbance.mean: 1 entries, expected 2"), "{e}");
    let e = err(&format!(r#"{{{DI1}, "disturbance": {{"mean": [0, 0]}}}}"#));
    assert!(e.contains("disturbance.cov: missing"), "{e}");
}

#[test]
fn covariance_errors_name_the_field() {
    let e = err(&format!(
        r#"{{{DI1}, "disturbance": {{"cov": [[1, 0], [0, -0.2]]}}}}"#
    ));
    assert_eq!(
        e,
        "covariance is not symmetric positive semidefinite: \
         disturbance.cov: not positive semidefinite (eigenvalue -0.2)"
    );
    let e = err(&format!(
        r#"{{{DI1}, "disturbance": {{"cov": [[1, 0.5], [0, 1]]}}}}"#
    ));
    assert!(e.contains("disturbance.cov: not symmetric"), "{e}");
    let e = err(&format!(
        r#"{{{DI1}, "disturbance": {{"cov": [[1, 0, 0], [0, 1, 0]]}}}}"#
    ));
    assert!(
        e.contains("disturbance.cov: row 0 has 3 entries, expected 2"),
        "{e}"
    );
}

#[test]
fn empirical_disturbance() {
    let (_, w) = build(&format!(
        r#"{{{DI1}, "disturbance": {{"distribution": {{"empirical": [[0, 0], [1, 0], [0, 2]]}}}}}}"#
    ))
    .unwrap();
    let w = w.unwrap();
    assert!((w.mean()[1] - 2.0 / 3.0).abs() < 1e-15);
    assert!((w.cov()[(1, 1)] - 8.0 / 9.0).abs() < 1e-15);
    let e = err(&format!(
        r#"{{{DI1}, "disturbance": {{"mean": [5, 5], "distribution": {{"empirical": [[0, 0], [1, 0]]}}}}}}"#
    ));
    assert!(e.contains("not the mean of the empirical samples"), "{e}");
    let e = err(&format!(
        r#"{{{DI1}, "disturbance": {{"distribution": {{"empirical": [[0], [1]]}}}}}}"#
    ));
    assert!(e.contains("expected 2"), "{e}");
    let e = err(&format!(
        r#"{{{DI1}, "disturbance": {{"distribution": {{"empirical": []}}}}}}"#
    ));
    assert!(e.contains("no samples"), "{e}");
}

#[test]
fn continuous_time_is_discretised_by_zoh() {
    let (sys, _) = build(
        r#"{"variables": ["x", "y", "vx", "vy"], "inputs": ["ax", "ay"], "dt": 0.1,
            "continuous": true,
            "A": [[0, 0, 1, 0], [0, 0, 0, 1], [0, 0, 0, 0], [0, 0, 0, 0]],
            "B": [[0, 0], [0, 0], [1, 0], [0, 1]]}"#,
    )
    .unwrap();
    let di = double_integrator_2d(0.1).unwrap();
    assert!((sys.a_at(0) - di.a_at(0)).abs().max() < 1e-15);
    assert!((sys.b_at(0) - di.b_at(0)).abs().max() < 1e-15);
    // Scalar continuous time-varying: a = [-1, -2], b = 1 -> e^{a dt}, (e^{a dt} - 1)/a.
    let (sys, _) = build(
        r#"{"variables": ["x"], "dt": 0.5, "continuous": true, "A_t": [[[-1]], [[-2]]], "B": [[1]]}"#,
    )
    .unwrap();
    for (t, a) in [(0usize, -1.0f64), (1, -2.0), (5, -2.0)] {
        let e = (a * 0.5).exp();
        assert!((sys.a_at(t)[(0, 0)] - e).abs() < 1e-15);
        assert!((sys.b_at(t)[(0, 0)] - (e - 1.0) / a).abs() < 1e-15);
    }
}

#[test]
fn time_varying_lists() {
    let (sys, _) = build(
        r#"{"variables": ["x"], "dt": 1, "A_t": [[[1]], [[2]], [[3]]], "B_t": [[[1]], [[0.5]]]}"#,
    )
    .unwrap();
    assert_eq!(sys.a_matrices().len(), 3);
    assert_eq!(sys.a_at(9)[(0, 0)], 3.0);
    assert_eq!(sys.b_at(1)[(0, 0)], 0.5);
    let e = err(r#"{"variables": ["x"], "dt": 1, "A_t": [[[1]], [[2, 0]]], "B": [[1]]}"#);
    assert!(e.contains("A_t[1]: row 0 has 2 entries, expected 1"), "{e}");
    let e = err(r#"{"variables": ["x"], "dt": 1, "A_t": [], "B": [[1]]}"#);
    assert!(e.contains("A_t: empty list"), "{e}");
}

#[test]
fn paper_preset_round_trips() {
    let spec = SystemSpec::paper().unwrap();
    let text = serde_json::to_string_pretty(&spec).unwrap();
    let back = SystemSpec::from_json(&text).unwrap();
    assert_eq!(back, spec);
    let (sys, w) = back.build().unwrap();
    assert_eq!(sys, paper_agents().unwrap());
    assert_eq!(w.unwrap(), paper_disturbance().unwrap());
    assert!(text.contains(r#""student-t""#));
    // Bounds survive a round trip; infinite sides become null.
    let sys = double_integrator_2d(0.1)
        .unwrap()
        .with_input_bounds(vec![(-1.0, 1.0), (f64::NEG_INFINITY, 2.0)])
        .unwrap();
    let text = serde_json::to_string(&SystemSpec::from_system(&sys, None)).unwrap();
    assert!(
        text.contains(r#""input_bounds":[[-1.0,1.0],[null,2.0]]"#),
        "{text}"
    );
    let (again, _) = SystemSpec::from_json(&text).unwrap().build().unwrap();
    assert_eq!(again, sys);
}
