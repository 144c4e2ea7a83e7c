//! Prepare-time checks of the closed loop (issue 11): a control problem that can never be
//! built, and horizons beyond the documented cap, are errors when the scenario is
//! prepared (`scenario check`), not runs of zero-input fallbacks or out-of-memory.

use riskstl::scenario::{preset, Scenario, MAX_PLAN_STEPS};

fn paper() -> Scenario {
    preset("paper").expect("preset")
}

#[test]
fn a_disjunction_without_any_bound_is_an_error_at_prepare() {
    let mut s = paper();
    for a in &mut s.agents {
        a.state_bounds = None;
        a.input_bounds = None;
    }
    let e = s.prepare().expect_err("no big-M can be built");
    assert_eq!(e.field, "agents", "{e}");
    assert!(e.message.contains("missing bound"), "{e}");
    // Input bounds alone bound the reachable set: the problem builds again.
    let mut s = paper();
    for a in &mut s.agents {
        a.state_bounds = None;
    }
    s.prepare().expect("input bounds give every big-M");
}

#[test]
fn a_formula_longer_than_the_cap_is_rejected() {
    let mut s = paper();
    s.risk_bounds.definitions.clear();
    // 1e6 s at 0.2 s: 5,000,000 control steps.
    s.formula = "G[0,1e6] (x1 <= 4)".into();
    let e = s.prepare().expect_err("too long");
    assert_eq!(e.field, "formula", "{e}");
    assert!(
        e.message.contains("5000000") && e.message.contains("1000"),
        "{e}"
    );
    // The cap itself is accepted: 1000 steps of 0.2 s.
    s.formula = format!("G[0,{}] (x1 <= 4)", MAX_PLAN_STEPS as f64 * 0.2);
    s.prepare().expect("at the cap");
    s.formula = format!("G[0,{}] (x1 <= 4)", (MAX_PLAN_STEPS + 1) as f64 * 0.2);
    assert_eq!(s.prepare().expect_err("one past").field, "formula");
}

#[test]
fn a_plan_horizon_past_the_cap_is_rejected() {
    let mut s = paper();
    // len(φ) = 15 steps; plans end at 14 + horizon steps.
    s.mpc.horizon = Some((MAX_PLAN_STEPS - 14) as f64 * 0.2);
    s.prepare().expect("last plan ends at the cap");
    s.mpc.horizon = Some((MAX_PLAN_STEPS - 13) as f64 * 0.2);
    let e = s.prepare().expect_err("past the cap");
    assert_eq!(e.field, "mpc.horizon", "{e}");
}
