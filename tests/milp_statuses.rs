//! Statuses and optima of tiny problems worked out by hand (issue 10): free and
//! half-bounded variables, unbounded LPs with and without rows, `OBJSENSE MAX` reported in
//! the user's sense, the one infinity rule (|v| >= 1e20), and objectives evaluated on the
//! original rows (never on loosened ones).

use riskstl::milp::mps::{read_mps, write_mps};
use riskstl::milp::{
    BnbSettings, BranchAndBound, MilpError, MilpProblem, MilpSolution, MilpSolver, ObjectiveSense,
    SolveStatus, VarKind, INFINITE_BOUND,
};

const INF: f64 = f64::INFINITY;

fn solve(p: &MilpProblem) -> MilpSolution {
    BranchAndBound::default().solve(p, None).unwrap()
}

fn one_var(lo: f64, hi: f64, cost: f64) -> MilpProblem {
    let mut p = MilpProblem::new("t");
    let x = p.add_continuous("x", lo, hi);
    p.objective = vec![(x, cost)];
    p
}

#[test]
fn free_variable_without_rows_is_unbounded() {
    // min -x, x free: -x -> -inf.
    let s = solve(&one_var(-INF, INF, -1.0));
    assert_eq!(s.status, SolveStatus::Unbounded);
    assert_eq!(s.best_bound, f64::NEG_INFINITY);
    assert_eq!(s.objective, None);
}

#[test]
fn free_variable_bounded_by_a_row_on_the_wrong_side_is_unbounded() {
    // min x s.t. x <= 1, x free: x -> -inf.
    let mut p = one_var(-INF, INF, 1.0);
    p.add_le("c", vec![(0, 1.0)], 1.0);
    assert_eq!(solve(&p).status, SolveStatus::Unbounded);
    // ... and on the right side it has the optimum 1 (max -x ... min x s.t. x >= 1).
    let mut q = one_var(-INF, INF, 1.0);
    q.add_ge("c", vec![(0, 1.0)], 1.0);
    let s = solve(&q);
    assert_eq!(s.status, SolveStatus::Optimal);
    assert_eq!(s.objective, Some(1.0));
}

#[test]
fn half_bounded_variables() {
    // min x, x >= -3 (bound only): -3.   min -x, x <= 2.5: -2.5.
    let s = solve(&one_var(-3.0, INF, 1.0));
    assert_eq!((s.status, s.objective), (SolveStatus::Optimal, Some(-3.0)));
    let s = solve(&one_var(-INF, 2.5, -1.0));
    assert_eq!((s.status, s.objective), (SolveStatus::Optimal, Some(-2.5)));
    // min x, x <= 2.5: unbounded.
    assert_eq!(
        solve(&one_var(-INF, 2.5, 1.0)).status,
        SolveStatus::Unbounded
    );
}

#[test]
fn unbounded_relaxation_of_an_infeasible_problem_is_infeasible() {
    // min -x, x free, y binary with 0.2 <= y <= 0.8: the LP is unbounded, no integer y.
    let mut p = one_var(-INF, INF, -1.0);
    let y = p.add_binary("y");
    p.add_row("y", vec![(y, 1.0)], 0.2, 0.8);
    assert_eq!(solve(&p).status, SolveStatus::Infeasible);
    // ... and x + y <= 3, x - y >= 4 is infeasible for any y in [0, 1]: x <= 3 - y and
    // x >= 4 + y.
    let mut q = one_var(-INF, INF, -1.0);
    let y = q.add_binary("y");
    q.add_le("a", vec![(0, 1.0), (y, 1.0)], 3.0);
    q.add_ge("b", vec![(0, 1.0), (y, -1.0)], 4.0);
    assert_eq!(solve(&q).status, SolveStatus::Infeasible);
}

#[test]
fn unbounded_milp() {
    // min -x - z, x integer >= 0, z continuous, z <= x / 2: unbounded along x.
    let mut p = MilpProblem::new("u");
    let x = p.add_var("x", VarKind::Integer, 0.0, INF);
    let z = p.add_continuous("z", -INF, INF);
    p.add_le("c", vec![(z, 1.0), (x, -0.5)], 0.0);
    p.objective = vec![(x, -1.0), (z, -1.0)];
    assert_eq!(solve(&p).status, SolveStatus::Unbounded);
}

#[test]
fn maximisation_is_reported_in_the_users_sense() {
    // max 3x s.t. x <= 2 (row), x >= 0: 6, with the bound 6 (an upper bound for a max).
    let mut p = one_var(0.0, INF, 3.0);
    p.add_le("c", vec![(0, 1.0)], 2.0);
    p.sense = ObjectiveSense::Maximize;
    let s = solve(&p);
    assert_eq!(s.status, SolveStatus::Optimal);
    assert_eq!(s.objective, Some(6.0));
    assert_eq!(s.best_bound, 6.0);
    // MPS OBJSENSE MAX gives the same problem, and writes back.
    let text = "NAME t\nOBJSENSE\n    MAX\nROWS\n N obj\n L c\nCOLUMNS\n    x obj 3 c 1\nRHS\n    RHS c 2\nENDATA\n";
    let q = read_mps(text).unwrap();
    assert_eq!(q.sense, ObjectiveSense::Maximize);
    assert_eq!(solve(&q).objective, Some(6.0));
    let back = read_mps(&write_mps(&q)).unwrap();
    assert_eq!(back.sense, ObjectiveSense::Maximize);
    assert_eq!(back.objective, q.objective);
    // A max knapsack: max 5a + 4b + 3c s.t. 2a + 3b + c <= 5, binaries: a = c = 1 gives 8
    // (a + b needs 5 and gives 9: 9 is the optimum), by enumeration of the 8 points.
    let mut k = MilpProblem::new("k");
    let v: Vec<usize> = (0..3).map(|i| k.add_binary(format!("b{i}"))).collect();
    k.add_le("w", vec![(v[0], 2.0), (v[1], 3.0), (v[2], 1.0)], 5.0);
    k.objective = vec![(v[0], 5.0), (v[1], 4.0), (v[2], 3.0)];
    k.sense = ObjectiveSense::Maximize;
    let mut best = f64::NEG_INFINITY;
    for m in 0..8u32 {
        let b: Vec<f64> = (0..3).map(|i| f64::from((m >> i) & 1)).collect();
        if 2.0 * b[0] + 3.0 * b[1] + b[2] <= 5.0 {
            best = best.max(5.0 * b[0] + 4.0 * b[1] + 3.0 * b[2]);
        }
    }
    let s = solve(&k);
    assert_eq!(s.objective, Some(best));
    assert!(s.best_bound >= best - 1e-9);
}

#[test]
fn objective_is_evaluated_on_the_original_rows() {
    // min -x s.t. x <= 4 as a row: exactly -4 (a loosened row gave -4.0000005).
    let mut p = one_var(-INF, INF, -1.0);
    p.add_le("c", vec![(0, 1.0)], 4.0);
    let s = solve(&p);
    assert_eq!(s.objective, Some(-4.0));
    assert_eq!(s.best_bound, -4.0);
    // x <= 1e12: within the feasibility tolerance in absolute terms (it was off by 1e5).
    let mut p = one_var(-INF, INF, -1.0);
    p.add_le("c", vec![(0, 1.0)], 1e12);
    let s = solve(&p);
    let z = s.objective.unwrap();
    assert!((z + 1e12).abs() <= 1e-6, "{z}");
    assert!((s.best_bound + 1e12).abs() <= 1e-6, "{}", s.best_bound);
    assert!(p.is_feasible_within(s.x.as_ref().unwrap(), 1e-6));
}

#[test]
fn one_infinity_rule() {
    // Bounds below 1e20 are finite, at or above it infinite: in the model and in MPS.
    let s = solve(&one_var(-INF, 1e19, -1.0));
    assert_eq!((s.status, s.objective), (SolveStatus::Optimal, Some(-1e19)));
    assert_eq!(
        solve(&one_var(-INF, INFINITE_BOUND, -1.0)).status,
        SolveStatus::Unbounded
    );
    let mps = |ub: &str| {
        format!(
            "NAME t\nROWS\n N obj\nCOLUMNS\n    x obj -1\nRHS\nBOUNDS\n UP BND x {ub}\nENDATA\n"
        )
    };
    assert_eq!(read_mps(&mps("1e19")).unwrap().vars[0].upper, 1e19);
    assert_eq!(read_mps(&mps("1e20")).unwrap().vars[0].upper, INF);
    assert_eq!(read_mps(&mps("1e30")).unwrap().vars[0].upper, INF);
    // A lower bound at "+infinity" is not a model.
    let mut p = one_var(0.0, INF, 1.0);
    p.vars[0].lower = 1e25;
    assert!(matches!(
        BranchAndBound::default().solve(&p, None),
        Err(MilpError::InvalidModel(_))
    ));
}

#[test]
fn empty_and_free_rows() {
    // An empty row 0 in [1, 2] is infeasible; 0 in [-1, 2] is not; a free row binds nothing.
    let mut p = one_var(0.0, 5.0, -1.0);
    p.add_row("empty", vec![], 1.0, 2.0);
    assert_eq!(solve(&p).status, SolveStatus::Infeasible);
    let mut p = one_var(0.0, 5.0, -1.0);
    p.add_row("empty", vec![], -1.0, 2.0);
    p.add_row("free", vec![(0, 1.0)], -INF, INF);
    assert_eq!(solve(&p).objective, Some(-5.0));
}

#[test]
fn unclosed_intorg_marker_is_an_error() {
    let text =
        "NAME t\nROWS\n N obj\nCOLUMNS\n    MARKER 'MARKER' 'INTORG'\n    x obj 1\nRHS\nENDATA\n";
    match read_mps(text) {
        Err(MilpError::Mps { line, message }) => {
            assert_eq!(line, 5);
            assert!(message.contains("INTEND"), "{message}");
        }
        other => panic!("{other:?}"),
    }
}

#[test]
fn settings_are_checked() {
    let bad = BnbSettings {
        time_limit: f64::NAN,
        ..BnbSettings::default()
    };
    let p = one_var(0.0, 1.0, 1.0);
    assert!(BranchAndBound::new(bad).solve(&p, None).is_err());
}
