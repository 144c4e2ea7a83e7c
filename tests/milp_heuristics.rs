//! The root feasibility pump and propagation rounding (src/milp/bnb/heuristics.rs):
//! statuses and points checked by hand on tiny problems, and on the first MPC step of the
//! STL planning suite's feasibility fixtures (`tests/fixtures/scenarios/suite/`), where
//! any feasible point is optimal (zero cost) and the pump must find one at the root.

mod milp_support;
#[allow(dead_code)]
#[path = "../benches/stl-suite/problems.rs"]
mod problems;

use milp_support::suite::first_step_of;
use problems::Set;
use riskstl::milp::{BnbSettings, BranchAndBound, MilpProblem, MilpSolver, SolveStatus};
use std::path::Path;

fn solve(p: &MilpProblem, s: BnbSettings) -> riskstl::milp::MilpSolution {
    BranchAndBound::new(s).solve(p, None).unwrap()
}

fn first_step(name: &str) -> MilpProblem {
    let path = Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("tests/fixtures/scenarios/suite")
        .join(format!("{name}.json"));
    first_step_of(&std::fs::read_to_string(&path).unwrap())
}

/// An odd cycle of "exactly one of two" rows: the LP point is 1/2 everywhere, every
/// rounding violates a row, and there is no integer point. The pump must not claim one.
#[test]
fn odd_cycle_stays_infeasible() {
    let mut p = MilpProblem::new("odd-cycle");
    let x: Vec<usize> = (0..5).map(|i| p.add_binary(format!("x{i}"))).collect();
    for i in 0..5 {
        p.add_row(
            format!("r{i}"),
            vec![(x[i], 1.0), (x[(i + 1) % 5], 1.0)],
            1.0,
            1.0,
        );
    }
    for rounds in [0, 30] {
        let s = solve(
            &p,
            BnbSettings {
                pump_rounds: rounds,
                ..BnbSettings::default()
            },
        );
        assert_eq!(s.status, SolveStatus::Infeasible, "pump_rounds {rounds}");
        assert!(s.x.is_none());
    }
}

/// A chain `x_i + x_{i+1} = 1` (i < 9) with `x_0 = 1` forced by a row: the one integer
/// point alternates 1, 0, 1, …; the LP relaxation without the forcing row is 1/2
/// everywhere, so rounding alone does not find it, propagation rounding does.
#[test]
fn chain_has_its_one_point() {
    let mut p = MilpProblem::new("chain");
    let x: Vec<usize> = (0..10).map(|i| p.add_binary(format!("x{i}"))).collect();
    for i in 0..9 {
        p.add_row(
            format!("r{i}"),
            vec![(x[i], 1.0), (x[i + 1], 1.0)],
            1.0,
            1.0,
        );
    }
    // x_0 + x_2 + x_4 + x_6 + x_8 >= 4.5 - 0.5 (all five even ones), a row the LP can
    // meet at 1/2 … only with the odd ones small: it has the point x_even = 1.
    let evens: Vec<(usize, f64)> = (0..10).step_by(2).map(|i| (x[i], 1.0)).collect();
    p.add_row("evens", evens, 5.0, f64::INFINITY);
    let s = solve(&p, BnbSettings::default());
    assert_eq!(s.status, SolveStatus::Optimal);
    let got: Vec<f64> = s.x.unwrap();
    let want: Vec<f64> = (0..10)
        .map(|i| if i % 2 == 0 { 1.0 } else { 0.0 })
        .collect();
    assert_eq!(got, want);
}

#[test]
fn suite_feasibility_fixtures_at_the_root() {
    for name in [
        "reach-avoid-t10-feas",
        "narrow-passage-t10-feas",
        "either-or-t16-feas",
        "either-or-t18-feas",
        "multi-target-t15-feas",
        "random-multitarget-s1-t12-feas",
        "door-puzzle1-t16-feas",
        "stepping-stones-t12-feas",
    ] {
        let p = first_step(name);
        for rounds in [0, 30] {
            let s = solve(
                &p,
                BnbSettings {
                    pump_rounds: rounds,
                    ..BnbSettings::default()
                },
            );
            assert_eq!(
                s.status,
                SolveStatus::Optimal,
                "{name} pump_rounds {rounds}"
            );
            let x = s.x.as_deref().unwrap();
            assert!(p.is_feasible_within(x, 1e-6), "{name}");
            assert_eq!(s.objective, Some(0.0), "{name}");
            // At the root with the pump, except on the two fixtures where it stalls
            // (the branch and bound finds their points: 2 and 17 nodes on 2026-12-25).
            let hard = ["either-or-t16-feas", "door-puzzle1-t16-feas"].contains(&name);
            if rounds > 0 && !hard {
                assert_eq!(s.nodes, 1, "{name}: found at the root");
            }
        }
    }
}

/// Propagation rounding with backtracking (`propagation_round`): where both sides of a
/// binary are refuted, the rounding goes back to the latest fixing with an untried side.
/// On these first steps of the full STL suite the root's rounding met such a conflict
/// on every pump round, and the branch and bound took 64, 168, 16 and 2 nodes to find a
/// plan (2026-12-25, before the backtracking); the pump now finds one at the root (10
/// backtracks on door-puzzle1-t30-feas). HiGHS and Gurobi agree that all four are
/// feasible (scripts/bench-stl-suite full). The plan must satisfy the original rows.
#[test]
fn backtracking_rounding_finds_plans_at_the_root() {
    for name in [
        "door-puzzle1-t25-feas",
        "door-puzzle1-t30-feas",
        "random-multitarget-s2-t20-feas",
        "stepping-stones-t10-feas",
    ] {
        let inst = Set::Full
            .instances()
            .into_iter()
            .find(|i| i.name() == name)
            .unwrap();
        let p = first_step_of(&inst.scenario_json());
        let s = solve(&p, BnbSettings::default());
        assert_eq!(s.status, SolveStatus::Optimal, "{name}");
        assert!(
            p.is_feasible_within(s.x.as_deref().unwrap(), 1e-6),
            "{name}: plan off the rows"
        );
        assert_eq!(s.nodes, 1, "{name}: found at the root");
    }
}
