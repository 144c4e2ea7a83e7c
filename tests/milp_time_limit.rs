//! The time limit is a wall-clock promise (issue 10): a solve with `time_limit = S`
//! returns within `S + 10% + 50 ms` with status `LimitReached`, the best incumbent and a
//! valid bound, whether the time runs out inside one large LP (the dual simplex checks
//! the deadline at every pivot, Clarabel gets the remaining time) or in the tree search
//! (strong branching and heuristics solve their LPs under the same deadline). Runs
//! natively and under wasm-bindgen-test in Node (`scripts/test-web`).

mod milp_support;

use milp_support::synthetic::avoid_reach;
use rand_chacha::ChaCha8Rng;
use rand_core::{RngCore, SeedableRng};
use riskstl::milp::{BnbSettings, BranchAndBound, MilpProblem, MilpSolver, SolveStatus};

#[cfg(not(target_arch = "wasm32"))]
use std::time::Instant;
#[cfg(target_arch = "wasm32")]
use web_time::Instant;

fn unit(rng: &mut ChaCha8Rng) -> f64 {
    (rng.next_u64() >> 11) as f64 / (1u64 << 53) as f64
}

/// A random sparse LP, feasible (rows through a point in the box) and bounded (boxed
/// columns): `min cᵀx`, `Ax <= A x0 + 1`, `0 <= x <= 10`.
fn random_lp(m: usize, n: usize, density: f64, seed: u64) -> MilpProblem {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let mut p = MilpProblem::new("lp");
    let x0: Vec<f64> = (0..n).map(|_| 10.0 * unit(&mut rng)).collect();
    for j in 0..n {
        p.add_continuous(format!("x{j}"), 0.0, 10.0);
        p.objective.push((j, unit(&mut rng) * 2.0 - 1.5));
    }
    for i in 0..m {
        let mut row = Vec::new();
        for j in 0..n {
            if unit(&mut rng) < density {
                row.push((j, unit(&mut rng) * 2.0 - 1.0));
            }
        }
        let ax: f64 = row.iter().map(|&(j, a)| a * x0[j]).sum();
        p.add_le(format!("r{i}"), row, ax + 1.0);
    }
    p
}

fn within_limit(limit: f64, settings: BnbSettings, p: &MilpProblem) -> (SolveStatus, f64) {
    let solver = BranchAndBound::new(BnbSettings {
        time_limit: limit,
        ..settings
    });
    let t0 = Instant::now();
    let s = solver.solve(p, None).unwrap();
    let wall = t0.elapsed().as_secs_f64();
    assert!(
        wall <= limit * 1.1 + 0.05,
        "time limit {limit} s, returned after {wall:.3} s ({:?})",
        s.status
    );
    if let Some(z) = s.objective {
        assert!(s.best_bound <= z + 1e-9 * z.abs().max(1.0));
    }
    (s.status, wall)
}

#[cfg_attr(target_arch = "wasm32", wasm_bindgen_test::wasm_bindgen_test)]
#[cfg_attr(not(target_arch = "wasm32"), test)]
fn time_limit_holds_inside_one_large_lp() {
    // 1500 x 4500 at 2%: far more than 0.3 s of pivots on this machine.
    let p = random_lp(1500, 4500, 0.02, 7);
    let (status, _) = within_limit(0.3, BnbSettings::default(), &p);
    assert_eq!(status, SolveStatus::LimitReached);
}

#[cfg_attr(target_arch = "wasm32", wasm_bindgen_test::wasm_bindgen_test)]
#[cfg_attr(not(target_arch = "wasm32"), test)]
fn time_limit_holds_in_the_tree_search() {
    // Two agents over 40 knots with textbook big-M rows: thousands of nodes.
    let p = avoid_reach(2, 40);
    let settings = BnbSettings {
        rel_gap: 0.0,
        abs_gap: 0.0,
        ..BnbSettings::default()
    };
    let (status, _) = within_limit(0.4, settings, &p);
    assert_eq!(status, SolveStatus::LimitReached);
}
