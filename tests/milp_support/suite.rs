//! The first MPC step of an STL planning suite instance (`benches/stl-suite/problems.rs`)
//! as a MILP, from its scenario JSON.

use riskstl::milp::MilpProblem;
use riskstl::mpc::{build_step_problem, ControllerKind};
use riskstl::scenario::Scenario;

/// The nominal controller's problem at step 0 from the scenario's initial state.
pub fn first_step_of(scenario_json: &str) -> MilpProblem {
    let prepared = Scenario::from_json(scenario_json)
        .and_then(|s| s.prepare())
        .unwrap();
    let p = &prepared.problem;
    build_step_problem(
        &p.mpc,
        ControllerKind::Nominal,
        0,
        std::slice::from_ref(&p.x0),
    )
    .unwrap()
    .problem
}
