//! Encoding benchmark: the paper's first MPC step (`encode::paper_first_step`), big-M
//! against the convex-hull disjunctions, nominal and risk-tightened: model size, root
//! relaxation bound, and the full solve with our branch and bound (status, objective,
//! nodes, LPs, time). Also a warm start from the optimal plan.
//!
//! Run: `cargo bench --bench encode` (release; a few seconds).

#[path = "../tests/milp_support/mod.rs"]
mod milp_support;

use milp_support::paper::paper_first_step;
use riskstl::milp::encode::DisjunctionEncoding;
use riskstl::milp::{BnbSettings, BranchAndBound, MilpSolver};
use std::time::Instant;

fn main() {
    let root_only = BranchAndBound::new(BnbSettings {
        node_limit: 1,
        ..BnbSettings::default()
    });
    let full = BranchAndBound::new(BnbSettings {
        time_limit: 10.0,
        ..BnbSettings::default()
    });
    for tightened in [false, true] {
        for enc in [
            DisjunctionEncoding::BigM,
            DisjunctionEncoding::ConvexHull,
            DisjunctionEncoding::TrajectoryHull,
        ] {
            let m = match paper_first_step(enc, tightened) {
                Ok(m) => m,
                Err(e) => {
                    println!("{enc:?} tightened={tightened}: encode error {e}");
                    continue;
                }
            };
            let p = &m.problem;
            let root = root_only
                .solve(p, None)
                .map(|s| s.best_bound)
                .unwrap_or(f64::NAN);
            let c = Instant::now();
            let sol = match full.solve(p, None) {
                Ok(s) => s,
                Err(e) => {
                    println!("{enc:?}: solve error {e}");
                    continue;
                }
            };
            let secs = c.elapsed().as_secs_f64();
            // Warm start from the optimal plan, re-solved.
            let warm = sol
                .x
                .as_ref()
                .and_then(|x| m.warm_start(&m.states(x), &m.inputs(x)));
            let (wsecs, wnodes) = match &warm {
                Some(w) => {
                    let c = Instant::now();
                    let s = full.solve(p, Some(w)).ok();
                    (c.elapsed().as_secs_f64(), s.map_or(0, |s| s.nodes))
                }
                None => (f64::NAN, 0),
            };
            println!(
                "paper step 0 {:>10} {:>9}: cols {} rows {} bins {}  root {:.4}  {:?} obj {:?} nodes {} lps {} {:.3} s | warm start {} -> {:.3} s, {} nodes",
                format!("{enc:?}"),
                if tightened { "tightened" } else { "nominal" },
                p.vars.len(),
                p.rows.len(),
                p.n_integer(),
                root,
                sol.status,
                sol.objective,
                sol.nodes,
                sol.lp_count,
                secs,
                if warm.is_some() { "ok" } else { "none" },
                wsecs,
                wnodes
            );
        }
    }
}
