//! Dual degeneracy in the branch and bound's LPs (src/milp/simplex/dual.rs: cost
//! perturbation and cost shifting). The first MPC step of multi-target-t20-l1 from the
//! STL planning suite (`benches/stl-suite/problems.rs`) has Σ‖u‖₁ on 40 of its 435
//! columns and zero cost on the rest, so almost every reduced cost is zero: before the
//! perturbation, its node LPs from node 14 on ran into the 20,000-pivot limit (zero dual
//! steps, about 2.5 s each) and went to Clarabel. Its optimum, 2.24367, is HiGHS's and
//! Gurobi's (scripts/bench-stl-suite full).

#[allow(dead_code)]
#[path = "../benches/stl-suite/problems.rs"]
mod problems;

mod milp_support;

use milp_support::suite::first_step_of;
use problems::Set;
use riskstl::milp::{BnbSettings, BranchAndBound, MilpProblem, MilpSolver, SolveStatus};

fn first_step(name: &str) -> MilpProblem {
    let inst = Set::Full
        .instances()
        .into_iter()
        .find(|i| i.name() == name)
        .unwrap_or_else(|| panic!("{name} not in the suite"));
    first_step_of(&inst.scenario_json())
}

#[test]
fn degenerate_node_lps_do_not_stall() {
    let p = first_step("multi-target-t20-l1");
    let zero_cost = p.vars.len() - p.objective.iter().filter(|(_, c)| *c != 0.0).count();
    assert!(zero_cost * 10 > p.vars.len() * 9, "mostly zero costs");
    let s = BranchAndBound::new(BnbSettings {
        node_limit: 40,
        ..BnbSettings::default()
    })
    .solve(&p, None)
    .unwrap();
    assert_eq!(s.nodes, 40, "{s:?}");
    assert_eq!(s.clarabel_fallbacks, 0, "an LP stalled: {s:?}");
    // 23,143 pivots in 244 LPs today (the pump's included); before, the three stalled
    // LPs alone took 60,000.
    assert!(s.simplex_iterations < 40_000, "{s:?}");
    // The bound is valid: at most the optimum of the full solve.
    assert!(s.best_bound <= 2.24367 + 1e-4, "{s:?}");
    assert!(matches!(s.status, SolveStatus::LimitReached), "{s:?}");
}
