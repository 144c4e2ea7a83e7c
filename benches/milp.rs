//! MILP benchmark: our branch and bound on the synthetic avoid/reach MILP and on the
//! paper's first MPC step (`encode::paper_first_step`, big-M and convex hull, nominal and
//! tightened), writing the problems as MPS to
//! `target/milp-bench/` and our times to `target/milp-bench/riskstl.json` for
//! `scripts/bench-highs.py` (HiGHS on the same files, with the ratio).
//!
//! Run: `cargo bench --bench milp` (release). Short: each problem is solved 3 times.
//! `MILP_BENCH_ONLY=name` keeps the problems whose name contains `name` (and skips
//! the extras; `MILP_BENCH_ABLATION=1` then runs the settings ablation on the first). `MILP_BENCH_SCALING=1` adds nodes/time versus horizon; `MILP_BENCH_ABLATION_2X16=1`
//! the settings ablation on the two-agent problem. `MILP_BENCH_ENGINE=clarabel` solves
//! every relaxation with Clarabel instead of the dual simplex (the comparison of the two
//! relaxation engines). `scripts/bench-paper-steps.sh` compares with HiGHS and Gurobi on
//! the scenario preset's MPC steps.

#[path = "../tests/milp_support/mod.rs"]
mod milp_support;

use milp_support::paper::paper_first_step;
use milp_support::synthetic::avoid_reach;
use riskstl::milp::encode::DisjunctionEncoding;
use riskstl::milp::mps::write_mps;
use riskstl::milp::{BnbSettings, BranchAndBound, LpEngine, MilpProblem, MilpSolver};
use std::fmt::Write as _;
use std::time::Instant;

fn main() {
    let out = std::path::Path::new("target/milp-bench");
    let _ = std::fs::create_dir_all(out);
    let mut problems: Vec<(String, MilpProblem)> = Vec::new();
    for (agents, steps) in [(1, 12), (1, 16), (2, 16)] {
        let p = avoid_reach(agents, steps);
        problems.push((p.name.clone(), p));
    }
    for (enc, tag) in [
        (DisjunctionEncoding::BigM, "bigm"),
        (DisjunctionEncoding::ConvexHull, "hull"),
    ] {
        for (tightened, t) in [(false, "nominal"), (true, "tightened")] {
            match paper_first_step(enc, tightened) {
                Ok(m) => problems.push((format!("paper_step1_{tag}_{t}"), m.problem)),
                Err(e) => println!("paper_step1_{tag}_{t}: encoding failed: {e}"),
            }
        }
    }
    let lp_engine = match std::env::var("MILP_BENCH_ENGINE").as_deref() {
        Ok("clarabel") => LpEngine::Clarabel,
        _ => LpEngine::Simplex,
    };
    println!("relaxations: {lp_engine:?}");
    let solver = BranchAndBound::new(BnbSettings {
        time_limit: 20.0,
        lp_engine,
        ..BnbSettings::default()
    });
    let mut json = String::from("{");
    let only = std::env::var("MILP_BENCH_ONLY").ok();
    if let Some(f) = &only {
        problems.retain(|(name, _)| name.contains(f.as_str()));
    }
    for (i, (name, p)) in problems.iter().enumerate() {
        let _ = std::fs::write(out.join(format!("{name}.mps")), write_mps(p));
        let mut best = f64::INFINITY;
        let mut last = None;
        let repeats = if p.n_integer() > 150 { 1 } else { 3 };
        for _ in 0..repeats {
            let c = Instant::now();
            let sol = solver.solve(p, None).expect("valid benchmark problem");
            best = best.min(c.elapsed().as_secs_f64());
            last = Some(sol);
        }
        let Some(sol) = last else { continue };
        println!(
            "{name}: cols {} rows {} int {}  {:?} obj {:?} bound {:.6} nodes {} lps {}  best: {:.4} s",
            p.vars.len(),
            p.rows.len(),
            p.n_integer(),
            sol.status,
            sol.objective,
            sol.best_bound,
            sol.nodes,
            sol.lp_count,
            best
        );
        if let Some(x) = &sol.x {
            // how much of the search is proof: restart from the optimum as warm start
            let c = Instant::now();
            let warm = solver.solve(p, Some(x)).expect("valid benchmark problem");
            println!(
                "  {name} from optimal start: nodes {} lps {} {:.4} s",
                warm.nodes,
                warm.lp_count,
                c.elapsed().as_secs_f64()
            );
        }
        let sep = if i == 0 { "" } else { "," };
        let _ = write!(
            json,
            "{sep}\"{name}\":{{\"seconds\":{best},\"objective\":{},\"nodes\":{}}}",
            sol.objective
                .unwrap_or(f64::NAN)
                .to_string()
                .replace("NaN", "null"),
            sol.nodes
        );
    }
    json.push('}');
    let _ = std::fs::write(out.join("riskstl.json"), &json);
    if only.is_some() {
        if std::env::var("MILP_BENCH_ABLATION").is_ok() {
            if let Some((_, p)) = problems.first() {
                ablation(p);
            }
        }
        return;
    }
    lp_timing(&problems[1].1);
    ablation(&problems[1].1);
    if std::env::var("MILP_BENCH_SCALING").is_ok() {
        scaling();
    }
    if std::env::var("MILP_BENCH_ABLATION_2X16").is_ok() {
        ablation(&problems[2].1);
    }
}

/// Node/LP counts of setting variants on one problem (counts are machine independent).
fn ablation(p: &MilpProblem) {
    let base = BnbSettings {
        time_limit: 20.0,
        ..BnbSettings::default()
    };
    let variants: Vec<(&str, BnbSettings)> = vec![
        (
            "root only",
            BnbSettings {
                node_limit: 1,
                ..base.clone()
            },
        ),
        ("default", base.clone()),
        (
            "no strong branching",
            BnbSettings {
                strong_candidates: 0,
                ..base.clone()
            },
        ),
        (
            "strong 8, reliability 2",
            BnbSettings {
                strong_candidates: 8,
                reliability: 2,
                ..base.clone()
            },
        ),
        (
            "no presolve",
            BnbSettings {
                presolve_passes: 0,
                ..base.clone()
            },
        ),
        (
            "heuristics every 50 nodes",
            BnbSettings {
                heuristic_frequency: 50,
                ..base.clone()
            },
        ),
        (
            "strong 2",
            BnbSettings {
                strong_candidates: 2,
                ..base.clone()
            },
        ),
        (
            "strong 3",
            BnbSettings {
                strong_candidates: 3,
                ..base.clone()
            },
        ),
        (
            "strong 2, reliability 2",
            BnbSettings {
                strong_candidates: 2,
                reliability: 2,
                ..base.clone()
            },
        ),
        (
            "strong 8",
            BnbSettings {
                strong_candidates: 8,
                ..base.clone()
            },
        ),
        (
            "no dive",
            BnbSettings {
                dive_lps: 0,
                ..base.clone()
            },
        ),
        (
            "no pump",
            BnbSettings {
                pump_rounds: 0,
                ..base.clone()
            },
        ),
        (
            "propagation 1 pass",
            BnbSettings {
                propagation_passes: 1,
                ..base.clone()
            },
        ),
        (
            "lp_tol 1e-8",
            BnbSettings {
                lp_tol: 1e-8,
                ..base.clone()
            },
        ),
        (
            "lp_tol 1e-6",
            BnbSettings {
                lp_tol: 1e-6,
                ..base.clone()
            },
        ),
    ];
    for (name, s) in variants {
        let c = Instant::now();
        let sol = BranchAndBound::new(s).solve(p, None).expect("valid");
        println!(
            "  {}: {name:<24} {:?} obj {:?} bound {:.4} nodes {} lps {} {:.3} s",
            p.name,
            sol.status,
            sol.objective,
            sol.best_bound,
            sol.nodes,
            sol.lp_count,
            c.elapsed().as_secs_f64()
        );
    }
}

/// Time of the root relaxation (a root-only solve: presolve, propagation, one LP and the
/// root heuristics) with each relaxation engine and, for Clarabel, a tighter tolerance.
fn lp_timing(p: &MilpProblem) {
    let root = BnbSettings {
        node_limit: 1,
        ..BnbSettings::default()
    };
    for (name, s) in [
        ("dual simplex", root.clone()),
        (
            "clarabel",
            BnbSettings {
                lp_engine: LpEngine::Clarabel,
                ..root.clone()
            },
        ),
        (
            "clarabel tol 1e-6",
            BnbSettings {
                lp_engine: LpEngine::Clarabel,
                lp_tol: 1e-6,
                ..root.clone()
            },
        ),
    ] {
        let solver = BranchAndBound::new(s);
        let c = Instant::now();
        let mut bound = f64::NAN;
        for _ in 0..30 {
            if let Ok(sol) = solver.solve(p, None) {
                bound = sol.best_bound;
            }
        }
        println!(
            "  {} root {name:<18} {:.3} ms  bound {bound:.6}",
            p.name,
            (c.elapsed().as_secs_f64() * 1000.0) / 30.0
        );
    }
}

/// Nodes and time versus horizon (1 agent, 10 s limit each).
fn scaling() {
    let solver = BranchAndBound::new(BnbSettings {
        time_limit: 10.0,
        ..BnbSettings::default()
    });
    for steps in [16, 18, 20, 24] {
        let p = avoid_reach(1, steps);
        let sol = solver.solve(&p, None).expect("valid");
        println!(
            "  scaling 1 agent {steps} steps: int {} {:?} obj {:?} bound {:.4} nodes {} lps {} {:.3} s",
            p.n_integer(),
            sol.status,
            sol.objective,
            sol.best_bound,
            sol.nodes,
            sol.lp_count,
            sol.time_ms / 1000.0
        );
    }
}
