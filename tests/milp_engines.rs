//! The paper's MPC step problems (scenario preset `paper`, as `riskstl milp export`
//! writes them) solved by our branch and bound with both relaxation engines and all
//! disjunction encodings, against the optima HiGHS 1.16 found on the exported MPS files
//! (threads = 1, default gap 1e-4; recorded 2026-12-12):
//!
//! | step 0 | big-M | convex hull |
//! |---|---|---|
//! | nominal | 13.064952136752135 | 13.064952136752161 |
//! | tightened | 20.894224705425877 | 20.894224705425856 |
//!
//! The convex-hull case is the one that caught a too strict primal tolerance in the
//! simplex (nodes pruned as infeasible by 1e-8, optimum 14.94).

use riskstl::milp::encode::DisjunctionEncoding;
use riskstl::milp::{BnbSettings, BranchAndBound, LpEngine, MilpSolver, SolveStatus};
use riskstl::mpc::ControllerKind;
use riskstl::scenario::preset;
use riskstl::sim::step_problem;

const NOMINAL: f64 = 13.064952136752135;
const TIGHTENED: f64 = 20.894224705425877;

fn solve(kind: ControllerKind, enc: DisjunctionEncoding, engine: LpEngine) -> (f64, usize) {
    let mut sc = preset("paper").unwrap();
    sc.mpc.encoding = enc;
    let prepared = sc.prepare().unwrap();
    let milp = step_problem(&prepared.problem, kind, 0).unwrap();
    // No binding wall-clock limit: under load a 60 s default turned a proof into
    // LimitReached. The node limit bounds the work instead.
    let settings = BnbSettings {
        lp_engine: engine,
        time_limit: 1e9,
        node_limit: 200_000,
        ..BnbSettings::default()
    };
    let sol = BranchAndBound::new(settings)
        .solve(&milp.problem, None)
        .unwrap();
    assert_eq!(sol.status, SolveStatus::Optimal);
    let x = sol.x.as_ref().unwrap();
    assert!(milp.problem.is_feasible_within(x, 1e-6));
    if engine == LpEngine::Clarabel {
        assert_eq!(sol.simplex_iterations, 0);
    } else {
        assert!(sol.simplex_iterations > 0);
    }
    (sol.objective.unwrap(), sol.clarabel_fallbacks)
}

fn close(a: f64, b: f64) -> bool {
    // Both solvers stop at a relative gap of 1e-4.
    (a - b).abs() <= 1e-4 * b.abs()
}

#[test]
fn big_m_step_matches_highs_with_both_engines() {
    for engine in [LpEngine::Simplex, LpEngine::Clarabel] {
        let (z, _) = solve(ControllerKind::Nominal, DisjunctionEncoding::BigM, engine);
        assert!(close(z, NOMINAL), "{engine:?}: {z}");
    }
    let (z, fallbacks) = solve(
        ControllerKind::Tightened,
        DisjunctionEncoding::BigM,
        LpEngine::Simplex,
    );
    assert!(close(z, TIGHTENED), "{z}");
    assert_eq!(fallbacks, 0);
}

#[test]
fn hull_encodings_give_the_big_m_optimum() {
    for enc in [
        DisjunctionEncoding::ConvexHull,
        DisjunctionEncoding::TrajectoryHull,
    ] {
        let (z, _) = solve(ControllerKind::Nominal, enc, LpEngine::Simplex);
        assert!(close(z, NOMINAL), "{enc:?}: {z}");
    }
}
