//! Randomised cross-check of our branch and bound against HiGHS (issue 10).
//!
//! 1200 random LPs and MILPs (seeded) with free, fixed, half-bounded, boxed and unbounded
//! variables; `<=`, `>=`, equality, ranged, free and empty rows; minimisation and
//! `OBJSENSE MAX`; infeasible, unbounded and degenerate instances (duplicate rows, zero
//! sides). Each is written as MPS and solved by HiGHS (`scripts/highs-reference.py`,
//! highspy, which `scripts/test` installs) and by us: the statuses must be equal and
//! optima agree within 1e-6 relative. The seed is printed on failure; set
//! `RISKSTL_CROSSCHECK_SEED` and `RISKSTL_CROSSCHECK_COUNT` to rerun or widen it,
//! `RISKSTL_CROSSCHECK_KEEP=DIR` to keep the MPS files.

use rand_chacha::ChaCha8Rng;
use rand_core::{RngCore, SeedableRng};
use riskstl::milp::mps::write_mps;
use riskstl::milp::{
    BnbSettings, BranchAndBound, MilpProblem, MilpSolver, ObjectiveSense, SolveStatus, VarKind,
};
use std::collections::HashMap;
use std::path::Path;

/// Uniform integer in `lo..=hi`.
fn int(rng: &mut ChaCha8Rng, lo: i64, hi: i64) -> i64 {
    lo + (rng.next_u64() % (hi - lo + 1) as u64) as i64
}

/// `true` with probability `p`.
fn coin(rng: &mut ChaCha8Rng, p: f64) -> bool {
    ((rng.next_u64() >> 11) as f64 / (1u64 << 53) as f64) < p
}

/// One random problem: 1-7 variables, 0-6 rows.
fn random_problem(rng: &mut ChaCha8Rng, id: usize) -> MilpProblem {
    let mut p = MilpProblem::new(format!("x{id}"));
    let n = int(rng, 1, 7) as usize;
    let milp = coin(rng, 0.5);
    let inf = f64::INFINITY;
    for j in 0..n {
        let kind = if milp && coin(rng, 0.5) {
            if coin(rng, 0.4) {
                VarKind::Binary
            } else {
                VarKind::Integer
            }
        } else {
            VarKind::Continuous
        };
        let a = int(rng, -6, 3) as f64;
        let b = a + int(rng, 0, 6) as f64;
        let (lo, hi) = match (kind, int(rng, 0, 9)) {
            (VarKind::Binary, _) => (0.0, 1.0),
            // Integers stay bounded on at least one side in most problems; unbounded
            // integer MILPs are drawn too, with a box of rows.
            (VarKind::Integer, 0) => (a, inf),
            (VarKind::Integer, 1) => (-inf, b),
            (VarKind::Integer, _) => (a, b),
            (_, 0 | 1) => (-inf, inf),
            (_, 2) => (a, a),
            (_, 3 | 4) => (a, inf),
            (_, 5) => (-inf, b),
            // a huge but finite bound: finite by the 1e20 rule
            (_, 6) => (a, 1e9),
            _ => (a, b),
        };
        p.add_var(format!("v{j}"), kind, lo, hi);
    }
    // Most problems get rows through a point `x0` inside the bounds (integral where it
    // must be), so that they are feasible; the rest get random sides.
    let through = coin(rng, 0.6);
    let x0: Vec<f64> = p
        .vars
        .iter()
        .map(|v| {
            let (l, h) = (v.lower.max(-5.0), v.upper.min(5.0).max(v.lower.max(-5.0)));
            let t = l + (h - l) * int(rng, 0, 4) as f64 / 4.0;
            if v.kind == VarKind::Continuous {
                t
            } else {
                t.round().clamp(v.lower, v.upper)
            }
        })
        .collect();
    let m = int(rng, 0, 6) as usize;
    for r in 0..m {
        let mut coeffs = Vec::new();
        if !coin(rng, 0.08) {
            for j in 0..n {
                if coin(rng, 0.6) {
                    let c = int(rng, -5, 5) as f64;
                    if c != 0.0 {
                        coeffs.push((j, c));
                    }
                }
            }
        }
        let rhs = if through {
            let ax: f64 = coeffs.iter().map(|&(j, c)| c * x0[j]).sum();
            ax.round() + int(rng, -1, 2) as f64
        } else if coin(rng, 0.25) {
            0.0
        } else {
            int(rng, -8, 12) as f64
        };
        let (lo, hi) = match int(rng, 0, 9) {
            0..=3 => (-inf, rhs),
            4..=5 => (rhs, inf),
            6 => (rhs, rhs),
            7 | 8 => (rhs, rhs + int(rng, 1, 6) as f64),
            _ => (-inf, inf),
        };
        p.add_row(format!("r{r}"), coeffs.clone(), lo, hi);
        if coin(rng, 0.1) {
            // degenerate: the same row twice
            p.add_row(format!("d{r}"), coeffs, lo, hi);
        }
    }
    for j in 0..n {
        if coin(rng, 0.8) {
            let c = int(rng, -4, 4) as f64;
            if c != 0.0 {
                p.objective.push((j, c));
            }
        }
    }
    if coin(rng, 0.2) {
        p.objective_offset = int(rng, -3, 3) as f64;
    }
    if coin(rng, 0.3) {
        p.sense = ObjectiveSense::Maximize;
    }
    p
}

fn env_u64(name: &str, default: u64) -> u64 {
    std::env::var(name)
        .ok()
        .and_then(|v| v.parse().ok())
        .unwrap_or(default)
}

#[test]
fn random_lps_and_milps_agree_with_highs() {
    let seed = env_u64("RISKSTL_CROSSCHECK_SEED", 1);
    let count = env_u64("RISKSTL_CROSSCHECK_COUNT", 1200) as usize;
    let keep = std::env::var("RISKSTL_CROSSCHECK_KEEP").ok();
    let dir = match &keep {
        Some(d) => {
            std::fs::create_dir_all(d).unwrap();
            std::path::PathBuf::from(d)
        }
        None => {
            let d = std::env::temp_dir()
                .join(format!("riskstl-crosscheck-{seed}-{}", std::process::id()));
            std::fs::create_dir_all(&d).unwrap();
            d
        }
    };
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let problems: Vec<MilpProblem> = (0..count).map(|i| random_problem(&mut rng, i)).collect();
    for (i, p) in problems.iter().enumerate() {
        std::fs::write(dir.join(format!("p{i:05}.mps")), write_mps(p)).unwrap();
    }
    let script = Path::new(env!("CARGO_MANIFEST_DIR")).join("scripts/highs-reference.py");
    let out = std::process::Command::new("python3")
        .arg(&script)
        .arg(&dir)
        .output()
        .expect("python3 runs");
    assert!(
        out.status.success(),
        "scripts/highs-reference.py failed (is highspy installed? `pip install highspy`, which scripts/test does):\n{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let text = std::fs::read_to_string(dir.join("highs.json")).unwrap();
    let reference: HashMap<String, serde_json::Value> = serde_json::from_str(&text).unwrap();
    let settings = BnbSettings {
        abs_gap: 1e-9,
        rel_gap: 1e-9,
        node_limit: 50_000,
        ..BnbSettings::default()
    };
    let solver = BranchAndBound::new(settings);
    let mut failures = Vec::new();
    let mut counts: HashMap<String, usize> = HashMap::new();
    for (i, p) in problems.iter().enumerate() {
        let name = format!("p{i:05}.mps");
        let r = &reference[&name];
        let status = r["status"].as_str().unwrap().to_string();
        *counts
            .entry(format!(
                "{status}/{}",
                if p.n_integer() > 0 { "MILP" } else { "LP" }
            ))
            .or_default() += 1;
        let ours = solver.solve(p, None).unwrap();
        let ours_status = format!("{:?}", ours.status);
        if ours_status != status {
            failures.push(format!("{name}: HiGHS {status}, ours {ours_status}"));
            continue;
        }
        if ours.status == SolveStatus::Optimal {
            let z = r["objective"].as_f64().unwrap();
            let o = ours.objective.unwrap();
            if (o - z).abs() > 1e-6 * z.abs().max(1.0) {
                failures.push(format!("{name}: HiGHS optimum {z}, ours {o}"));
                continue;
            }
            let x = ours.x.as_ref().unwrap();
            if !p.is_feasible_within(x, 1e-6) {
                failures.push(format!("{name}: our point violates the rows or bounds"));
            }
            let b = ours.best_bound;
            let worse = match p.sense {
                ObjectiveSense::Minimize => b > o + 1e-9 * o.abs().max(1.0),
                _ => b < o - 1e-9 * o.abs().max(1.0),
            };
            if worse {
                failures.push(format!("{name}: best_bound {b} on the wrong side of {o}"));
            }
        }
    }
    let mut summary: Vec<_> = counts.into_iter().collect();
    summary.sort();
    eprintln!("cross-check seed {seed}, {count} problems: {summary:?}");
    assert!(
        failures.is_empty(),
        "seed {seed} (RISKSTL_CROSSCHECK_SEED={seed} RISKSTL_CROSSCHECK_KEEP=DIR to keep the MPS files in DIR): {} of {count} disagree with HiGHS:\n{}",
        failures.len(),
        failures.join("\n")
    );
    if keep.is_none() {
        let _ = std::fs::remove_dir_all(&dir);
    }
}
