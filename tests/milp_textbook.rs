//! Hand-solved MILPs, statuses, limits, invalid input and determinism.

use riskstl::milp::{
    BnbSettings, BranchAndBound, MilpError, MilpProblem, MilpSolver, SolveStatus, VarKind,
};

fn solve(p: &MilpProblem) -> riskstl::milp::MilpSolution {
    BranchAndBound::default().solve(p, None).unwrap()
}

fn close(a: f64, b: f64) -> bool {
    (a - b).abs() <= 1e-5 * (1.0 + b.abs())
}

/// max 8x1 + 11x2 + 6x3 + 4x4 s.t. 5x1 + 7x2 + 4x3 + 3x4 <= 14: optimum 21 at (0,1,1,1)
/// (by hand: the only weight-14 sets are {2,3,4}; {1,2} weighs 12 and is worth 19).
#[test]
fn knapsack_by_hand() {
    let mut p = MilpProblem::new("knap");
    let x: Vec<usize> = (0..4).map(|i| p.add_binary(format!("x{i}"))).collect();
    let w = [5.0, 7.0, 4.0, 3.0];
    let v = [8.0, 11.0, 6.0, 4.0];
    p.add_le("cap", x.iter().zip(w).map(|(&j, a)| (j, a)).collect(), 14.0);
    p.objective = x.iter().zip(v).map(|(&j, c)| (j, -c)).collect();
    let s = solve(&p);
    assert_eq!(s.status, SolveStatus::Optimal);
    assert!(close(s.objective.unwrap(), -21.0));
    let xs = s.x.unwrap();
    for (got, want) in xs.iter().zip([0.0, 1.0, 1.0, 1.0]) {
        assert!((got - want).abs() < 1e-9);
    }
}

/// max x + y s.t. -x + y <= 1, 3x + 2y <= 12, 2x + 3y <= 12, x, y >= 0 integer.
/// LP optimum 4.8 at (2.4, 2.4); integer optimum 4 (e.g. (2, 2)): x + y = 5 needs
/// (3,2), (2,3), (4,1) or (1,4), all violating a row.
#[test]
fn integer_program_by_hand() {
    let mut p = MilpProblem::new("ip");
    let x = p.add_var("x", VarKind::Integer, 0.0, f64::INFINITY);
    let y = p.add_var("y", VarKind::Integer, 0.0, f64::INFINITY);
    p.add_le("a", vec![(x, -1.0), (y, 1.0)], 1.0);
    p.add_le("b", vec![(x, 3.0), (y, 2.0)], 12.0);
    p.add_le("c", vec![(x, 2.0), (y, 3.0)], 12.0);
    p.objective = vec![(x, -1.0), (y, -1.0)];
    let s = solve(&p);
    assert_eq!(s.status, SolveStatus::Optimal);
    assert!(close(s.objective.unwrap(), -4.0));
    assert!(close(s.best_bound, -4.0) || s.best_bound <= -4.0 + 1e-4 * 4.0);
}

/// max x + 2y s.t. x + y <= 3.5, y <= 2.2, x >= 0 continuous, y integer: y = 2, x = 1.5.
#[test]
fn mixed_program_by_hand() {
    let mut p = MilpProblem::new("mixed");
    let x = p.add_continuous("x", 0.0, f64::INFINITY);
    let y = p.add_var("y", VarKind::Integer, 0.0, f64::INFINITY);
    p.add_le("a", vec![(x, 1.0), (y, 1.0)], 3.5);
    p.add_le("b", vec![(y, 1.0)], 2.2);
    p.objective = vec![(x, -1.0), (y, -2.0)];
    let s = solve(&p);
    assert_eq!(s.status, SolveStatus::Optimal);
    assert!(close(s.objective.unwrap(), -5.5));
    let xs = s.x.unwrap();
    assert!(close(xs[0], 1.5) && close(xs[1], 2.0));
}

/// min (x - 1.3)^2 = 1/2 * 2 x^2 - 2.6 x + 1.69 over integers: x = 1, value 0.09.
#[test]
fn quadratic_objective_by_hand() {
    let mut p = MilpProblem::new("qp");
    let x = p.add_var("x", VarKind::Integer, -5.0, 5.0);
    p.objective = vec![(x, -2.6)];
    p.quadratic = vec![(x, x, 2.0)];
    p.objective_offset = 1.69;
    let s = solve(&p);
    assert_eq!(s.status, SolveStatus::Optimal);
    assert!(close(s.objective.unwrap(), 0.09));
    assert!(close(s.x.unwrap()[0], 1.0));
}

/// min x + y s.t. x + 2y >= 4, 3x + y >= 6, x, y >= 0: vertex (1.6, 1.2), value 2.8.
#[test]
fn continuous_only_is_one_lp() {
    let mut p = MilpProblem::new("lp");
    let x = p.add_continuous("x", 0.0, f64::INFINITY);
    let y = p.add_continuous("y", 0.0, f64::INFINITY);
    p.add_ge("a", vec![(x, 1.0), (y, 2.0)], 4.0);
    p.add_ge("b", vec![(x, 3.0), (y, 1.0)], 6.0);
    p.objective = vec![(x, 1.0), (y, 1.0)];
    let s = solve(&p);
    assert_eq!(s.status, SolveStatus::Optimal);
    assert!(close(s.objective.unwrap(), 2.8));
    assert_eq!(s.nodes, 1);
    assert_eq!(s.lp_count, 1);
}

/// x + y = 1.5 with binaries: the LP is feasible, the MILP is not.
#[test]
fn integer_infeasible() {
    let mut p = MilpProblem::new("inf");
    let x = p.add_binary("x");
    let y = p.add_binary("y");
    p.add_eq("half", vec![(x, 1.0), (y, 1.0)], 1.5);
    p.objective = vec![(x, 1.0)];
    let s = solve(&p);
    assert_eq!(s.status, SolveStatus::Infeasible);
    assert!(s.x.is_none() && s.objective.is_none());
}

/// x + y <= -1 with x, y >= 0: the relaxation itself is infeasible.
#[test]
fn lp_infeasible() {
    let mut p = MilpProblem::new("inf2");
    let x = p.add_continuous("x", 0.0, 10.0);
    let y = p.add_var("y", VarKind::Integer, 0.0, 10.0);
    p.add_le("neg", vec![(x, 1.0), (y, 1.0)], -1.0);
    assert_eq!(solve(&p).status, SolveStatus::Infeasible);
}

/// min -x - y, x >= 0 integer, y >= 0, x - y <= 2: unbounded along x = y + 2.
#[test]
fn unbounded() {
    let mut p = MilpProblem::new("unb");
    let x = p.add_var("x", VarKind::Integer, 0.0, f64::INFINITY);
    let y = p.add_continuous("y", 0.0, f64::INFINITY);
    p.add_le("r", vec![(x, 1.0), (y, -1.0)], 2.0);
    p.objective = vec![(x, -1.0), (y, -1.0)];
    let s = solve(&p);
    assert_eq!(s.status, SolveStatus::Unbounded);
    assert_eq!(s.best_bound, f64::NEG_INFINITY);
}

/// An unbounded relaxation with no integer point (2x = 1) is infeasible, not unbounded.
#[test]
fn unbounded_relaxation_but_integer_infeasible() {
    let mut p = MilpProblem::new("unb-inf");
    let x = p.add_var("x", VarKind::Integer, -10.0, 10.0);
    let y = p.add_continuous("y", 0.0, f64::INFINITY);
    p.add_eq("odd", vec![(x, 2.0)], 1.0);
    p.objective = vec![(y, -1.0)];
    assert_eq!(solve(&p).status, SolveStatus::Infeasible);
}

/// A 16-item knapsack, optimum by enumerating all 2^16 subsets.
fn knapsack16() -> (MilpProblem, f64) {
    let w: Vec<f64> = (0..16).map(|i| f64::from((i * 7 + 3) % 11 + 2)).collect();
    let v: Vec<f64> = (0..16).map(|i| f64::from((i * 5 + 1) % 13 + 3)).collect();
    let cap = 30.0;
    let mut best = 0.0f64;
    for mask in 0u32..(1 << 16) {
        let (mut tw, mut tv) = (0.0, 0.0);
        for i in 0..16 {
            if mask >> i & 1 == 1 {
                tw += w[i];
                tv += v[i];
            }
        }
        if tw <= cap {
            best = best.max(tv);
        }
    }
    let mut p = MilpProblem::new("knap16");
    let x: Vec<usize> = (0..16).map(|i| p.add_binary(format!("x{i}"))).collect();
    p.add_le("cap", x.iter().map(|&j| (j, w[j])).collect(), cap);
    p.objective = x.iter().map(|&j| (j, -v[j])).collect();
    (p, -best)
}

#[test]
fn knapsack16_matches_enumeration() {
    let (p, opt) = knapsack16();
    let s = BranchAndBound::new(BnbSettings {
        rel_gap: 0.0,
        ..BnbSettings::default()
    })
    .solve(&p, None)
    .unwrap();
    assert_eq!(s.status, SolveStatus::Optimal);
    assert!(close(s.objective.unwrap(), opt));
}

/// max sum x_i s.t. 2 sum x_i <= 11 over 12 binaries: optimum 5, but every node that
/// leaves 6 variables free has relaxation value 5.5, so 3 nodes cannot prove it.
#[test]
fn node_limit_gives_valid_incumbent_and_bound() {
    let mut p = MilpProblem::new("parity");
    let x: Vec<usize> = (0..12).map(|i| p.add_binary(format!("x{i}"))).collect();
    // A continuous column fixed at 0 keeps presolve from rounding the side to 10 (the
    // gcd rule for all-integer rows would prove 5 at the root).
    let s0 = p.add_continuous("s0", 0.0, 0.0);
    let mut row: Vec<(usize, f64)> = x.iter().map(|&j| (j, 2.0)).collect();
    row.push((s0, 1.0));
    p.add_le("half", row, 11.0);
    p.objective = x.iter().map(|&j| (j, -1.0)).collect();
    let opt = -5.0;
    let settings = BnbSettings {
        node_limit: 3,
        rel_gap: 0.0,
        ..BnbSettings::default()
    };
    let s = BranchAndBound::new(settings).solve(&p, None).unwrap();
    assert_eq!(s.status, SolveStatus::LimitReached);
    assert_eq!(s.nodes, 3);
    assert!(
        s.best_bound <= opt + 1e-6,
        "bound {} above optimum {opt}",
        s.best_bound
    );
    assert!(s.best_bound >= -5.5 - 1e-6);
    let z = s.objective.expect("rounding finds an incumbent");
    assert!(z >= opt - 1e-6);
    assert!(p.max_violation(s.x.as_ref().unwrap()) <= 1e-6);
    assert!(s.best_bound <= z);
}

#[test]
fn feasible_start_is_the_incumbent_and_infeasible_start_is_ignored() {
    let (p, opt) = knapsack16();
    let settings = BnbSettings {
        node_limit: 1,
        dive_lps: 0,
        ..BnbSettings::default()
    };
    let solver = BranchAndBound::new(settings);
    // the empty knapsack: objective 0
    let zero = vec![0.0; 16];
    let s = solver.solve(&p, Some(&zero)).unwrap();
    assert!(s.objective.unwrap() <= 0.0);
    // all items: infeasible, must not be reported
    let all = vec![1.0; 16];
    let s = solver.solve(&p, Some(&all)).unwrap();
    if let Some(x) = &s.x {
        assert!(p.max_violation(x) <= 1e-6);
    }
    // wrong length: ignored, no panic
    let s = solver.solve(&p, Some(&[1.0, 0.0])).unwrap();
    assert!(s.objective.is_none_or(|z| z >= opt - 1e-6));
}

#[test]
fn deterministic() {
    let (p, _) = knapsack16();
    let a = solve(&p);
    let b = solve(&p);
    assert_eq!(a.nodes, b.nodes);
    assert_eq!(a.lp_count, b.lp_count);
    assert_eq!(a.x, b.x);
    assert_eq!(a.objective, b.objective);
    assert_eq!(a.best_bound, b.best_bound);
}

#[test]
fn invalid_models_and_settings_are_errors() {
    let mut p = MilpProblem::new("bad");
    let x = p.add_binary("x");
    p.add_le("r", vec![(x, f64::NAN)], 1.0);
    assert!(matches!(solve_err(&p), MilpError::InvalidModel(_)));
    let mut p = MilpProblem::new("bad2");
    p.add_binary("x");
    p.add_le("r", vec![(7, 1.0)], 1.0);
    assert!(matches!(solve_err(&p), MilpError::InvalidModel(_)));
    let mut p = MilpProblem::new("bad3");
    p.add_continuous("x", 2.0, 1.0);
    assert!(matches!(solve_err(&p), MilpError::InvalidModel(_)));
    let p = MilpProblem::new("ok");
    for bad in [
        BnbSettings {
            time_limit: 0.0,
            ..BnbSettings::default()
        },
        BnbSettings {
            rel_gap: -1.0,
            ..BnbSettings::default()
        },
        BnbSettings {
            int_tol: 0.7,
            ..BnbSettings::default()
        },
    ] {
        assert!(BranchAndBound::new(bad).solve(&p, None).is_err());
    }
}

fn solve_err(p: &MilpProblem) -> MilpError {
    BranchAndBound::default().solve(p, None).unwrap_err()
}
