//! Deterministic closed loops (issue 11): with no disturbance the plant follows the plan
//! exactly, so no step may fall back, and by Bellman's principle the closed-loop cost
//! equals the first step's optimum (within the solver's gap). Also the tolerance policy
//! that makes this hold: a value within `FEAS_TOL` of a threshold is on the side the
//! plan put it (docs/milp.md, "Tolerance policy").

use riskstl::milp::encode::{encode, EncodeSettings, HorizonProblem, StlCost};
use riskstl::milp::{BnbSettings, BranchAndBound, MilpSolver, SolveStatus, FEAS_TOL};
use riskstl::mpc::{build_step_problem, ControllerKind};
use riskstl::scenario::Scenario;
use riskstl::sim::run_closed_loop;
use riskstl::stl::{Formula, Interval, Predicate};
use riskstl::system::LinearSystem;
use std::path::Path;

/// `sign * x_i + constant >= 0`.
fn pred(i: usize, sign: f64, constant: f64) -> Formula {
    Formula::Pred(Predicate {
        coeffs: vec![(i, sign)],
        constant,
        margin: vec![],
        delta: None,
        origin: None,
    })
}

/// The 1-D double integrator `p+ = p + v`, `v+ = v + u`, `|u| <= 1`, `p, v in [-10, 10]`.
fn double_integrator() -> LinearSystem {
    use nalgebra::DMatrix;
    LinearSystem::new(
        vec!["p".into(), "v".into()],
        vec!["u".into()],
        DMatrix::from_row_slice(2, 2, &[1.0, 1.0, 0.0, 1.0]),
        DMatrix::from_row_slice(2, 1, &[0.0, 1.0]),
        1.0,
    )
    .and_then(|s| s.with_state_bounds(vec![(-10.0, 10.0), (-10.0, 10.0)]))
    .and_then(|s| s.with_input_bounds(vec![(-1.0, 1.0)]))
    .expect("valid system")
}

/// Status of `formula` over steps `0..=horizon` from the observed `past`.
fn status(formula: &Formula, past: &[Vec<f64>], horizon: usize) -> SolveStatus {
    let sys = double_integrator();
    let p = HorizonProblem {
        formula,
        system: &sys,
        past,
        horizon,
        offset: None,
    };
    let cost = StlCost {
        input_l1: 1.0,
        ..Default::default()
    };
    let m = encode(&p, &cost, &EncodeSettings::default()).expect("encodes");
    BranchAndBound::default()
        .solve(&m.problem, None)
        .expect("solves")
        .status
}

/// `p >= 0.3` or the unreachable `p >= 100` at step `t`, and `p >= 1` at step 3.
fn either(t: usize) -> Formula {
    let at = |f: Formula| Formula::Always(Interval { a: t, b: t }, Box::new(f));
    Formula::And(vec![
        at(Formula::Or(vec![pred(0, 1.0, -0.3), pred(0, 1.0, -100.0)])),
        Formula::Always(Interval { a: 3, b: 3 }, Box::new(pred(0, 1.0, -1.0))),
    ])
}

#[test]
fn an_observed_value_a_rounding_error_short_of_its_threshold_holds() {
    // p_0 - 0.3 = -2.2e-16: the value a plan accepted at the solver's tolerance leaves.
    let p0 = 0.3 - 2e-16;
    assert!(p0 - 0.3 < 0.0 && p0 - 0.3 > -FEAS_TOL);
    assert_eq!(
        status(&either(0), &[vec![p0, 0.0]], 3),
        SolveStatus::Optimal
    );
    // Far short of it (1e-3 >> FEAS_TOL) the disjunction is lost and so is the problem.
    assert_eq!(
        status(&either(0), &[vec![0.299, 0.0]], 3),
        SolveStatus::Infeasible
    );
}

#[test]
fn a_determined_future_value_a_rounding_error_short_of_its_threshold_holds() {
    // p_1 = p_0 + v_0 is fixed by the observed state (a point interval at step 1),
    // 2.2e-16 below 0.3; 1e-3 below it the problem is infeasible.
    let v0 = 0.3 - 2e-16;
    assert_eq!(
        status(&either(1), &[vec![0.0, v0]], 3),
        SolveStatus::Optimal
    );
    assert_eq!(
        status(&either(1), &[vec![0.0, 0.299]], 3),
        SolveStatus::Infeasible
    );
}

#[test]
fn a_reachable_point_a_rounding_error_outside_the_state_box_is_inside() {
    // p_1 = p_0 + v_0 = -10 - 3e-15 against p >= -10: within tolerance the box holds it.
    let past = [vec![-10.0 + 1.0, -1.0 - 3e-15]];
    assert!(past[0][0] + past[0][1] < -10.0);
    let f = Formula::Always(Interval { a: 3, b: 3 }, Box::new(pred(0, 1.0, 10.0)));
    assert_eq!(status(&f, &past, 3), SolveStatus::Optimal);
    // 1e-3 outside it is infeasible.
    let past = [vec![-9.0, -1.001]];
    assert_eq!(status(&f, &past, 3), SolveStatus::Infeasible);
}

/// A suite fixture (tests/fixtures/scenarios/suite/NAME.json).
fn suite(name: &str) -> Scenario {
    let path = Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("tests/fixtures/scenarios/suite")
        .join(format!("{name}.json"));
    let text = std::fs::read_to_string(&path).expect("fixture");
    Scenario::from_json(&text).expect("valid scenario")
}

/// Run the deterministic closed loop of a suite problem: no fallback, and the
/// closed-loop `Σ|u|` equal to the first step's optimum within the gap.
fn check_loop(name: &str) {
    let prepared = suite(name).prepare().expect("prepares");
    let p = &prepared.problem;
    assert!(p.disturbance.is_none(), "{name} is deterministic");
    let run = run_closed_loop(p, ControllerKind::Nominal, 0).expect("runs");
    let kinds: Vec<_> = run.steps.iter().filter_map(|s| s.fallback).collect();
    assert_eq!(run.fallbacks, 0, "{name}: fallbacks {kinds:?}");
    assert!(
        run.satisfied,
        "{name}: the closed loop satisfies the formula"
    );
    let weight = p.mpc.cost.input_l1;
    let cost: f64 = weight
        * run
            .steps
            .iter()
            .flat_map(|s| s.input.iter())
            .map(|u| u.abs())
            .sum::<f64>();
    // The first step solved on its own to a near-zero gap: the optimum of the whole task.
    let first = build_step_problem(
        &p.mpc,
        ControllerKind::Nominal,
        0,
        std::slice::from_ref(&p.x0),
    )
    .expect("first step builds");
    let settings = BnbSettings {
        rel_gap: 1e-9,
        abs_gap: 1e-9,
        node_limit: 1_000_000,
        time_limit: f64::INFINITY,
        ..p.mpc.solver.clone()
    };
    let sol = BranchAndBound::new(settings)
        .solve(&first.problem, None)
        .expect("solves");
    assert_eq!(sol.status, SolveStatus::Optimal, "{name}");
    let opt = sol.objective.expect("an optimum");
    // The closed loop is feasible for the first step's problem (cost >= opt), and every
    // solve is at most its warm start, the previous plan's remainder (cost <= the first
    // incumbent <= opt (1 + gap)).
    let gap = p.mpc.solver.rel_gap * opt.abs() + p.mpc.solver.abs_gap + 1e-6;
    assert!(
        cost >= opt - 1e-6 && cost <= opt + gap,
        "{name}: closed-loop cost {cost} vs first-step optimum {opt} (gap {gap})"
    );
}

#[test]
fn reach_avoid_loop_has_no_fallback_and_the_first_steps_cost() {
    check_loop("reach-avoid-t10-l1");
}

#[test]
fn reach_avoid_feasibility_loop_has_no_fallback() {
    check_loop("reach-avoid-t10-feas");
}

#[test]
fn narrow_passage_loop_has_no_fallback_and_the_first_steps_cost() {
    check_loop("narrow-passage-t10-l1");
}

#[test]
fn stepping_stones_loop_has_no_fallback_and_the_first_steps_cost() {
    check_loop("stepping-stones-t12-l1");
}

#[test]
fn either_or_t16_loop_has_no_fallback_and_the_first_steps_cost() {
    check_loop("either-or-t16-l1");
}

#[test]
fn either_or_t18_loop_has_no_fallback_and_the_first_steps_cost() {
    check_loop("either-or-t18-l1");
}

#[test]
fn random_multitarget_loop_has_no_fallback_and_the_first_steps_cost() {
    check_loop("random-multitarget-s1-t12-l1");
}

#[test]
fn door_puzzle_loop_has_no_fallback_and_the_first_steps_cost() {
    check_loop("door-puzzle1-t16-l1");
}

#[test]
fn door_puzzle_feasibility_loop_has_no_fallback() {
    check_loop("door-puzzle1-t16-feas");
}

/// The loops that fell back while propagation proved rows violated at 1e-7 (tighter than
/// FEAS_TOL) and after the Markowitz LU: with propagation at FEAS_TOL they hold too.
#[test]
fn loops_that_needed_propagation_at_feas_tol() {
    for name in [
        "multi-target-t15-l1",
        "either-or-t16-feas",
        "narrow-passage-t10-feas",
        "random-multitarget-s1-t12-feas",
        "stepping-stones-t12-feas",
        "either-or-t18-feas",
        "multi-target-t15-feas",
    ] {
        check_loop(name);
    }
}
