//! Probing on the binaries: in the presolve on problems with an objective
//! (src/milp/presolve.rs, item 5), at the root after its heuristics and before its
//! strong branching on problems without (item 4): infeasibility that row propagation
//! alone does not see, proven without branching.

mod milp_support;
#[allow(dead_code)]
#[path = "../benches/stl-suite/problems.rs"]
mod problems;

use milp_support::suite::first_step_of;
use problems::Set;
use riskstl::milp::{BnbSettings, BranchAndBound, MilpProblem, MilpSolver, SolveStatus};

fn solve(p: &MilpProblem, s: BnbSettings) -> riskstl::milp::MilpSolution {
    BranchAndBound::new(s).solve(p, None).unwrap()
}

/// The first MPC step of the full STL suite's instance `name`.
fn suite_first_step(name: &str) -> MilpProblem {
    let inst = Set::Full
        .instances()
        .into_iter()
        .find(|i| i.name() == name)
        .unwrap();
    first_step_of(&inst.scenario_json())
}

/// `a + b = 1`, `x ∈ [0, 10]`; `a = 1` forces `x ≥ 6` and (with `b = 0`) `x ≤ 5`;
/// `b = 1` forces the same pair. By hand: each of the two integer points empties `x`,
/// so the problem is infeasible, while the relaxation at `a = b = 1/2` is feasible
/// (`x ∈ [3, 7.5]`) and no single row implies anything on the box.
fn two_dead_ends() -> MilpProblem {
    let mut p = MilpProblem::new("two-dead-ends");
    let x = p.add_continuous("x", 0.0, 10.0);
    let a = p.add_binary("a");
    let b = p.add_binary("b");
    p.add_eq("one", vec![(a, 1.0), (b, 1.0)], 1.0);
    p.add_ge("a_high", vec![(x, 1.0), (a, -6.0)], 0.0);
    p.add_le("b0_low", vec![(x, 1.0), (b, -5.0)], 5.0);
    p.add_ge("b_high", vec![(x, 1.0), (b, -6.0)], 0.0);
    p.add_le("a0_low", vec![(x, 1.0), (a, -5.0)], 5.0);
    p.objective = vec![(x, 1.0)];
    p
}

#[test]
fn probing_proves_two_dead_ends_infeasible_at_the_root() {
    let p = two_dead_ends();
    // With an objective, probing's hull runs in the presolve (item 5): no node.
    let probed = solve(&p, BnbSettings::default());
    assert_eq!(probed.status, SolveStatus::Infeasible);
    assert_eq!(probed.nodes, 0, "{probed:?}");
    // Without one, the probing after the root's heuristics (item 4): the root only.
    let mut feasibility = p.clone();
    feasibility.objective.clear();
    let probed = solve(&feasibility, BnbSettings::default());
    assert_eq!(probed.status, SolveStatus::Infeasible);
    assert_eq!(probed.nodes, 1, "{probed:?}");
    // Without the presolve (probing included) the branch and bound agrees (here strong
    // branching at the root sees both children empty).
    let branched = solve(
        &p,
        BnbSettings {
            presolve_passes: 0,
            ..BnbSettings::default()
        },
    );
    assert_eq!(branched.status, SolveStatus::Infeasible);
}

/// A feasible problem keeps its optimum: the same structure with `x ≤ 6` allowed
/// when `b = 0` (by hand: `a = 1, x = 6`, objective 6).
#[test]
fn probing_keeps_a_feasible_optimum() {
    let mut p = two_dead_ends();
    let row = p.rows.iter_mut().find(|r| r.name == "b0_low").unwrap();
    row.upper = 6.0;
    let s = solve(&p, BnbSettings::default());
    assert_eq!(s.status, SolveStatus::Optimal);
    assert!((s.objective.unwrap() - 6.0).abs() < 1e-6, "{s:?}");
}

/// The suite's infeasible T = 14 instances (HiGHS and Gurobi agree, scripts/bench-stl-suite
/// full): the targets cannot all be visited in 14 steps. Probing proves it at the root;
/// the branch and bound needed 7–765 nodes before.
#[test]
fn suite_infeasible_instances_at_the_root() {
    for name in [
        "multi-target-t14-feas",
        "multi-target-t14-l1",
        "either-or-t14-feas",
    ] {
        let p = suite_first_step(name);
        let s = solve(&p, BnbSettings::default());
        assert_eq!(s.status, SolveStatus::Infeasible, "{name}");
        assert!(s.nodes <= 1, "{name}: {s:?}");
        // Probing runs after the root's heuristics and before its strong branching:
        // the proof takes the same LPs whether strong branching is on or off.
        let no_strong = solve(
            &p,
            BnbSettings {
                strong_candidates: 0,
                ..BnbSettings::default()
            },
        );
        assert_eq!(no_strong.status, SolveStatus::Infeasible, "{name}");
        assert_eq!(
            (s.lp_count, s.simplex_iterations),
            (no_strong.lp_count, no_strong.simplex_iterations),
            "{name}"
        );
    }
}

/// A problem without objective whose root heuristics find nothing starts over once on
/// probing's hull when probing fixes at least 10% of its free binaries
/// (`HULL_MIN_FIXED`). Without the restart, door-puzzle1-t14-feas took 96 nodes to be
/// proven infeasible and door-puzzle1-t15-feas 118 to find a plan (HiGHS and Gurobi
/// agree on both statuses, scripts/bench-stl-suite full). A plan found must satisfy the
/// original problem's rows and bounds. (stepping-stones-t10-feas, which took 14 nodes
/// without the restart and 2 with it, is now found by the root's pump before probing:
/// tests/milp_heuristics.rs.)
#[test]
fn feasibility_problems_restart_on_probings_hull() {
    for (name, status, max_nodes) in [
        ("door-puzzle1-t14-feas", SolveStatus::Infeasible, 3),
        ("door-puzzle1-t15-feas", SolveStatus::Optimal, 20),
    ] {
        let p = suite_first_step(name);
        let s = solve(&p, BnbSettings::default());
        assert_eq!(s.status, status, "{name}: {s:?}");
        if status == SolveStatus::Optimal {
            let x = s.x.as_ref().unwrap();
            assert!(p.is_feasible_within(x, 1e-6), "{name}: plan off the rows");
        }
        // The first root and the restarted one are both counted.
        assert!(
            (2..=max_nodes).contains(&s.nodes),
            "{name}: {} nodes",
            s.nodes
        );
    }
}
