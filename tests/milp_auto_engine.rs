//! `LpEngine::Auto` (the default) on linear programs of `IPM_MIN_ROWS` rows or more
//! (issue 10): Clarabel's interior-point method first, the dual simplex when Clarabel's
//! answer is anything but an optimal point feasible on the original rows. Optima worked
//! out by hand, and against the dual simplex alone; statuses that only the simplex may
//! give; and the engine choice, which depends on the limit as set, not on speed.

use riskstl::milp::{
    BnbSettings, BranchAndBound, LpEngine, MilpProblem, MilpSolution, MilpSolver, SolveStatus,
    IPM_MIN_ROWS, IPM_MIN_TIME,
};

const INF: f64 = f64::INFINITY;

fn solve(p: &MilpProblem, lp_engine: LpEngine, time_limit: f64) -> MilpSolution {
    BranchAndBound::new(BnbSettings {
        lp_engine,
        time_limit,
        ..BnbSettings::default()
    })
    .solve(p, None)
    .unwrap()
}

/// Vertex cover of a path with `n` vertices: `min Σ x_i`, `x_i + x_{i+1} >= 1`,
/// `0 <= x <= 1`. The path is bipartite, so the LP is integral and its optimum is the
/// least vertex cover, `floor(n / 2)`.
fn path_cover(n: usize) -> MilpProblem {
    let mut p = MilpProblem::new("path");
    for i in 0..n {
        let x = p.add_continuous(format!("x{i}"), 0.0, 1.0);
        p.objective.push((x, 1.0));
    }
    for i in 0..n - 1 {
        p.add_ge(format!("e{i}"), vec![(i, 1.0), (i + 1, 1.0)], 1.0);
    }
    p
}

/// A chain `x_i - x_{i+1} >= step` over `n` variables in `[lo, hi]`.
fn chain(n: usize, step: f64, lo: f64, hi: f64, cost: f64) -> MilpProblem {
    let mut p = MilpProblem::new("chain");
    for i in 0..n {
        p.add_continuous(format!("x{i}"), lo, hi);
    }
    p.objective.push((0, cost));
    for i in 0..n - 1 {
        p.add_ge(format!("c{i}"), vec![(i, 1.0), (i + 1, -1.0)], step);
    }
    p
}

fn close(a: f64, b: f64) -> bool {
    (a - b).abs() <= 1e-6 * b.abs().max(1.0)
}

#[test]
fn a_large_lp_goes_to_the_interior_point_method_and_matches_the_closed_form() {
    let n = IPM_MIN_ROWS + 101;
    let p = path_cover(n);
    let want = (n / 2) as f64;
    let auto = solve(&p, LpEngine::Auto, 60.0);
    assert_eq!(auto.status, SolveStatus::Optimal);
    assert_eq!(auto.simplex_iterations, 0, "Clarabel solved it");
    assert!(close(auto.objective.unwrap(), want), "{:?}", auto.objective);
    assert!(p.is_feasible_within(auto.x.as_ref().unwrap(), 1e-6));
    // The same LP by the dual simplex alone: the same optimum, a vertex.
    let simplex = solve(&p, LpEngine::Simplex, 60.0);
    assert_eq!(simplex.status, SolveStatus::Optimal);
    assert!(simplex.simplex_iterations > 0);
    assert!(close(simplex.objective.unwrap(), want));
}

#[test]
fn a_short_limit_or_a_small_lp_keeps_the_simplex() {
    // Under IPM_MIN_TIME the simplex solves it (it checks the deadline at every pivot).
    let p = path_cover(IPM_MIN_ROWS + 101);
    let s = solve(&p, LpEngine::Auto, IPM_MIN_TIME * 0.99);
    assert_eq!(s.status, SolveStatus::Optimal);
    assert!(s.simplex_iterations > 0);
    // Below IPM_MIN_ROWS rows as well.
    let small = path_cover(IPM_MIN_ROWS - 10);
    let s = solve(&small, LpEngine::Auto, 60.0);
    assert!(s.simplex_iterations > 0);
    assert!(close(s.objective.unwrap(), ((IPM_MIN_ROWS - 9) / 2) as f64));
}

#[test]
fn infeasible_and_unbounded_large_lps_get_the_simplex_statuses() {
    let n = IPM_MIN_ROWS + 50;
    // x_0 >= x_{n-1} + (n - 1) > 10: no point in [0, 10]^n.
    let infeasible = chain(n, 1.0, 0.0, 10.0, 1.0);
    let s = solve(&infeasible, LpEngine::Auto, 60.0);
    assert_eq!(s.status, SolveStatus::Infeasible);
    assert_eq!(s.objective, None);
    // min -x_0 over free variables with x_i >= x_{i+1} + 1: x_0 grows without limit.
    let unbounded = chain(n, 1.0, -INF, INF, -1.0);
    let s = solve(&unbounded, LpEngine::Auto, 60.0);
    assert_eq!(s.status, SolveStatus::Unbounded);
    assert_eq!(s.best_bound, f64::NEG_INFINITY);
    // Bounded below on the last variable and minimising x_0 instead: x_0 = n - 1.
    let bounded = chain(n, 1.0, 0.0, INF, 1.0);
    let s = solve(&bounded, LpEngine::Auto, 60.0);
    assert_eq!(s.status, SolveStatus::Optimal);
    assert!(
        close(s.objective.unwrap(), (n - 1) as f64),
        "{:?}",
        s.objective
    );
}

#[test]
fn the_documented_thresholds_are_the_constants() {
    // LpEngine::Auto's doc comment (the CLI help), docs/milp.md and docs/scenario.md
    // quote these two numbers.
    assert_eq!(IPM_MIN_ROWS, 500);
    assert_eq!(IPM_MIN_TIME, 50.0);
}
