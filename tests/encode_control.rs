//! Hand-checked control problems, bound errors, infeasible specifications, structure.

mod encode_support;
mod milp_support;

use encode_support::{integrator, pred1, root_bound, solve_milp, Outcome};
use milp_support::paper::paper_first_step;
use riskstl::milp::encode::{
    encode, DisjunctionEncoding, EncodeMode, EncodeSettings, GoalCost, HorizonProblem, StlCost,
};
use riskstl::milp::{BranchAndBound, MilpError, MilpSolver, SolveStatus, VarKind};
use riskstl::stl::{Formula, Interval};
use riskstl::system::LinearSystem;

fn iv(a: usize, b: usize) -> Interval {
    Interval { a, b }
}

fn ev(a: usize, b: usize, f: Formula) -> Formula {
    Formula::Eventually(iv(a, b), Box::new(f))
}

fn always(a: usize, b: usize, f: Formula) -> Formula {
    Formula::Always(iv(a, b), Box::new(f))
}

/// `x >= k`.
fn ge(k: f64) -> Formula {
    Formula::Pred(pred1(0, 1.0, -k))
}

/// `x <= k`.
fn le(k: f64) -> Formula {
    Formula::Pred(pred1(0, -1.0, k))
}

fn l1() -> StlCost {
    StlCost {
        input_l1: 1.0,
        ..Default::default()
    }
}

/// Optimal objective of the 1-D integrator `x+ = x + u`, `|u| <= 1`, `x_0 = 0`.
fn integrator_optimum(f: &Formula, horizon: usize, cost: &StlCost, s: &EncodeSettings) -> Outcome {
    let sys = integrator(1, (-10.0, 10.0), (-1.0, 1.0));
    let past = vec![vec![0.0]];
    let p = HorizonProblem {
        formula: f,
        system: &sys,
        past: &past,
        horizon,
        offset: None,
    };
    let m = encode(&p, cost, s).unwrap();
    let ours = solve_milp(&m.problem);
    // The crate's branch and bound agrees (status and objective).
    let sol = BranchAndBound::default().solve(&m.problem, None).unwrap();
    match &ours {
        Outcome::Optimal(v, _) => {
            assert_eq!(sol.status, SolveStatus::Optimal);
            assert!((sol.objective.unwrap() - v).abs() < 1e-5, "{sol:?} vs {v}");
            // The optimal plan's warm start is feasible and keeps its objective.
            let x = sol.x.unwrap();
            let w = m.warm_start(&m.states(&x), &m.inputs(&x));
            let w = w.expect("warm start of an optimal plan");
            assert!(m.problem.objective_value(&w) <= v + 1e-5);
        }
        Outcome::Infeasible => assert_eq!(sol.status, SolveStatus::Infeasible),
    }
    ours
}

fn assert_opt(o: Outcome, expect: f64) {
    match o {
        Outcome::Optimal(v, _) => assert!(
            (v - expect).abs() < 1e-6,
            "objective {v}, expected {expect}"
        ),
        Outcome::Infeasible => panic!("infeasible, expected {expect}"),
    }
}

#[test]
fn integrator_reach_costs_the_distance() {
    // Reaching x >= d needs Σ|u| >= d (triangle inequality) and u = 1 steps achieve it.
    let both = [
        DisjunctionEncoding::BigM,
        DisjunctionEncoding::ConvexHull,
        DisjunctionEncoding::TrajectoryHull,
    ];
    for enc in both {
        let s = EncodeSettings {
            disjunction: enc,
            ..Default::default()
        };
        assert_opt(integrator_optimum(&ev(0, 4, ge(2.0)), 4, &l1(), &s), 2.0);
        assert_opt(integrator_optimum(&ev(0, 3, ge(2.5)), 3, &l1(), &s), 2.5);
        // Either side: the closer set x <= -1.5 wins.
        let either = ev(1, 3, Formula::Or(vec![ge(2.0), le(-1.5)]));
        assert_opt(integrator_optimum(&either, 3, &l1(), &s), 1.5);
        // Visit 2, then be back at <= 0 by the end: 2 + 2.
        let there_and_back = Formula::And(vec![ev(0, 2, ge(2.0)), always(5, 5, le(0.0))]);
        assert_opt(integrator_optimum(&there_and_back, 5, &l1(), &s), 4.0);
        // x >= 1 until x >= 2 within [1, 4] from x_0 = 0: x_0 violates x >= 1, so infeasible.
        let until = Formula::Until(iv(1, 4), Box::new(ge(1.0)), Box::new(ge(2.0)));
        assert_eq!(
            integrator_optimum(&until, 4, &l1(), &s),
            Outcome::Infeasible
        );
        // x >= -0.5 until x >= 2: reach 2 at step 2 or later, cost 2.
        let until = Formula::Until(iv(1, 4), Box::new(ge(-0.5)), Box::new(ge(2.0)));
        assert_opt(integrator_optimum(&until, 4, &l1(), &s), 2.0);
    }
}

#[test]
fn infeasible_specifications_are_infeasible_programs() {
    let s = EncodeSettings::default();
    // Out of reach in one step (decided by the reachable set).
    assert_eq!(
        integrator_optimum(&ev(0, 1, ge(2.5)), 1, &l1(), &s),
        Outcome::Infeasible
    );
    // Reachable, but contradicting an invariant (decided by the LP).
    let f = Formula::And(vec![always(0, 3, le(1.0)), ev(0, 3, ge(1.5))]);
    assert_eq!(integrator_optimum(&f, 3, &l1(), &s), Outcome::Infeasible);
    assert_eq!(
        integrator_optimum(&Formula::False, 0, &l1(), &s),
        Outcome::Infeasible
    );
}

#[test]
fn goal_cost_and_robustness_closed_forms() {
    let s = EncodeSettings::default();
    let goal = |g: f64, step: Option<usize>| StlCost {
        goals: vec![GoalCost {
            variables: vec![0],
            point: vec![g],
            weight: 1.0,
            step,
        }],
        ..Default::default()
    };
    // |x_3 - 5| with x_3 <= 3: optimum 2; |x_3 - 3| reachable: 0; at step 0: |0 - 5|.
    assert_opt(
        integrator_optimum(&Formula::True, 3, &goal(5.0, None), &s),
        2.0,
    );
    assert_opt(
        integrator_optimum(&Formula::True, 3, &goal(3.0, None), &s),
        0.0,
    );
    assert_opt(
        integrator_optimum(&Formula::True, 3, &goal(5.0, Some(0)), &s),
        5.0,
    );
    // max r s.t. r <= min(x_1, x_2) with x_t <= t: r = 1 (objective -1).
    let rob = EncodeSettings {
        mode: EncodeMode::Robustness { weight: 1.0 },
        ..Default::default()
    };
    assert_opt(
        integrator_optimum(&always(1, 2, ge(0.0)), 2, &StlCost::default(), &rob),
        -1.0,
    );
    // max r s.t. r <= max(x_1 - 2, 0.5 - x_2): x_2 >= -2 so r = 2.5 via the second.
    let f = Formula::Or(vec![always(1, 1, ge(2.0)), always(2, 2, le(0.5))]);
    assert_opt(integrator_optimum(&f, 2, &StlCost::default(), &rob), -2.5);
    // Quadratic input cost lands in the quadratic part with P = 2 w I.
    let sys = integrator(1, (-10.0, 10.0), (-1.0, 1.0));
    let past = vec![vec![0.0]];
    let p = HorizonProblem {
        formula: &Formula::True,
        system: &sys,
        past: &past,
        horizon: 2,
        offset: None,
    };
    let q = StlCost {
        input_quadratic: 0.5,
        ..Default::default()
    };
    let m = encode(&p, &q, &s).unwrap();
    let us: Vec<usize> = m.input_vars.iter().map(|r| r[0]).collect();
    assert_eq!(
        m.problem.quadratic,
        vec![(us[0], us[0], 1.0), (us[1], us[1], 1.0)]
    );
}

#[test]
fn missing_bounds_are_reported() {
    let f = ev(0, 2, ge(1.0));
    let past = vec![vec![0.0]];
    let unbounded = integrator(
        1,
        (f64::NEG_INFINITY, f64::INFINITY),
        (f64::NEG_INFINITY, f64::INFINITY),
    );
    let p = HorizonProblem {
        formula: &f,
        system: &unbounded,
        past: &past,
        horizon: 2,
        offset: None,
    };
    let err = encode(&p, &l1(), &EncodeSettings::default()).unwrap_err();
    assert!(matches!(err, MilpError::MissingBound(_)), "{err:?}");
    // A conjunction needs no big-M, so no bound is needed.
    let g = always(0, 2, ge(1.0));
    let p = HorizonProblem {
        formula: &g,
        ..p.clone()
    };
    assert!(encode(&p, &l1(), &EncodeSettings::default()).is_ok());
    // Infinite state box but bounded inputs: the reachable set gives M.
    let reach_only = integrator(1, (f64::NEG_INFINITY, f64::INFINITY), (-1.0, 1.0));
    let p = HorizonProblem {
        formula: &f,
        system: &reach_only,
        ..p
    };
    let m = encode(&p, &l1(), &EncodeSettings::default()).unwrap();
    assert_opt(solve_milp(&m.problem), 1.0);
}

#[test]
fn bad_inputs_are_errors() {
    let sys = integrator(1, (-10.0, 10.0), (-1.0, 1.0));
    let past = vec![vec![0.0]];
    let f = ev(0, 3, ge(1.0));
    let p = HorizonProblem {
        formula: &f,
        system: &sys,
        past: &past,
        horizon: 2,
        offset: None,
    };
    assert!(matches!(
        encode(&p, &l1(), &EncodeSettings::default()),
        Err(MilpError::Encoding(_))
    ));
    let not = Formula::Not(Box::new(ge(1.0)));
    let p = HorizonProblem {
        formula: &not,
        horizon: 3,
        ..p
    };
    assert!(matches!(
        encode(&p, &l1(), &EncodeSettings::default()),
        Err(MilpError::Encoding(_))
    ));
    let bad_index = Formula::Pred(pred1(3, 1.0, 0.0));
    let p = HorizonProblem {
        formula: &bad_index,
        ..p
    };
    assert!(matches!(
        encode(&p, &l1(), &EncodeSettings::default()),
        Err(MilpError::Encoding(_))
    ));
    let no_past: Vec<Vec<f64>> = vec![];
    let p = HorizonProblem {
        formula: &f,
        past: &no_past,
        ..p
    };
    assert!(encode(&p, &l1(), &EncodeSettings::default()).is_err());
}

#[test]
fn conjunctions_cost_no_binaries_and_past_is_folded() {
    let sys = integrator(1, (-10.0, 10.0), (-1.0, 1.0));
    let past = vec![vec![0.0], vec![1.0], vec![2.0]];
    // G and ∧ only: no binaries at all.
    let f = always(0, 5, Formula::And(vec![ge(-5.0), le(5.0)]));
    let p = HorizonProblem {
        formula: &f,
        system: &sys,
        past: &past,
        horizon: 5,
        offset: None,
    };
    let m = encode(&p, &l1(), &EncodeSettings::default()).unwrap();
    assert_eq!(m.problem.n_integer(), 0);
    assert_eq!(m.t0, 2);
    assert_eq!(m.input_vars.len(), 3);
    // F over steps 0..=5 where step 2 (past, x = 2) already satisfies x >= 1.5: nothing left.
    let f = ev(0, 5, ge(1.5));
    let p = HorizonProblem { formula: &f, ..p };
    let m = encode(&p, &l1(), &EncodeSettings::default()).unwrap();
    assert_eq!(m.problem.n_integer(), 0);
    assert_opt(solve_milp(&m.problem), 0.0);
    // F over steps 0..=5 of x >= 3.5: past fails, steps 3, 4 cannot reach (x <= 3, 4 - ...):
    // reachable x_t <= t - 0 + ... = 2 + (t - 2), so only t = 4, 5 can: 2 binaries.
    let f = ev(0, 5, ge(3.5));
    let p = HorizonProblem { formula: &f, ..p };
    let m = encode(&p, &l1(), &EncodeSettings::default()).unwrap();
    assert_eq!(m.problem.n_integer(), 2);
    assert_opt(solve_milp(&m.problem), 1.5);
    // The fixed states are fixed.
    for (t, x) in past.iter().enumerate() {
        let v = &m.problem.vars[m.state_vars[t][0]];
        assert_eq!((v.lower, v.upper), (x[0], x[0]));
    }
}

#[test]
fn paper_model_size_and_hull_bound() {
    let big_m = paper_first_step(DisjunctionEncoding::BigM, false).unwrap();
    let hull = paper_first_step(DisjunctionEncoding::ConvexHull, false).unwrap();
    // 16 knots x 8 states, 15 x 4 inputs.
    assert_eq!(big_m.state_vars.len(), 16);
    assert_eq!(big_m.input_vars.len(), 15);
    // At most 4 binaries per agent and free step for avoidance, 6 for the reach window.
    assert!(
        big_m.n_binaries() <= 2 * 15 * 4 + 6,
        "{}",
        big_m.n_binaries()
    );
    assert!(big_m.n_binaries() > 60);
    assert_eq!(hull.n_binaries(), big_m.n_binaries());
    let kinds = big_m
        .problem
        .vars
        .iter()
        .filter(|v| v.kind == VarKind::Integer)
        .count();
    assert_eq!(kinds, 0);
    // The hull relaxation is at least as tight as big-M's.
    let (Outcome::Optimal(rb, _), Outcome::Optimal(rh, _)) =
        (root_bound(&big_m.problem), root_bound(&hull.problem))
    else {
        panic!("root relaxations infeasible")
    };
    assert!(rh >= rb - 1e-6, "hull {rh} < big-M {rb}");
    assert!(paper_first_step(DisjunctionEncoding::BigM, true).is_ok());
}

#[test]
fn offset_and_time_varying_dynamics() {
    // x_{t+1} = x_t + u_t + 0.5: reaching x >= 2 at step 2 costs 2 - 1 = 1.
    let sys = integrator(1, (-10.0, 10.0), (-1.0, 1.0));
    let past = vec![vec![0.0]];
    let f = always(2, 2, ge(2.0));
    let offset = [0.5];
    let p = HorizonProblem {
        formula: &f,
        system: &sys,
        past: &past,
        horizon: 2,
        offset: Some(&offset),
    };
    let m = encode(&p, &l1(), &EncodeSettings::default()).unwrap();
    assert_opt(solve_milp(&m.problem), 1.0);
    // B_0 = 2, B_1 = 1 (then B_1 holds): x_2 = 2 u_0 + u_1 >= 2 costs 1 (u_0 = 1).
    let tv = LinearSystem::time_varying(
        vec!["x0".into()],
        vec!["u0".into()],
        vec![nalgebra::DMatrix::identity(1, 1)],
        vec![
            nalgebra::DMatrix::from_element(1, 1, 2.0),
            nalgebra::DMatrix::identity(1, 1),
        ],
        1.0,
    )
    .and_then(|s| s.with_state_bounds(vec![(-10.0, 10.0)]))
    .and_then(|s| s.with_input_bounds(vec![(-1.0, 1.0)]))
    .unwrap();
    let p = HorizonProblem {
        formula: &f,
        system: &tv,
        past: &past,
        horizon: 2,
        offset: None,
    };
    let m = encode(&p, &l1(), &EncodeSettings::default()).unwrap();
    assert_opt(solve_milp(&m.problem), 1.0);
}
