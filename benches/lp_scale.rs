//! LP speed at scale (issue 10, "LP speed at scale"): our branch and bound on pure LPs of
//! 10³–10⁵ rows, where nearly all the time is the dual simplex and its basis LU.
//!
//! Instances (all feasible and bounded by construction, no integers):
//! * `rand_1000x3000_5pct`, `rand_2000x5000_1pct`: random sparse LPs (see [`random_lp`]);
//! * `scenario_K`: the LP of the first MPC step of a single integrator kept in a box
//!   for `K` steps and at a goal box at the end (`G[0,T] keep & G[T,T] goal`, a
//!   conjunction only, so no binaries), Σ|u| plus final-distance cost; see [`scenario`].
//!
//! Each problem is written as MPS to `target/lp-scale/NAME.mps` and our time, status,
//! objective and simplex iterations to `target/lp-scale/riskstl.json`, so that
//! `scripts/bench-lp-scale.sh` solves the identical files with HiGHS and prints the
//! ratio in the same run.
//!
//! Run: `cargo bench --bench lp_scale`. Environment:
//! * `LP_SCALE_ONLY=a,b`: keep the problems whose name contains `a` or `b`;
//! * `LP_SCALE_STEPS=100,1000`: the scenario horizons (default `100,300,1000`);
//! * `LP_SCALE_TIME_LIMIT=S`: our time limit per solve (default 300 s);
//! * `LP_SCALE_REPEATS=N`: solves per problem, best time kept (default 1);
//! * `LP_SCALE_ENGINE=simplex|clarabel`: the LP engine (default `auto`: Clarabel first on
//!   these LPs under the default limit, `LpEngine::Auto`; `simplex` measures the dual
//!   simplex alone).

use riskstl::milp::mps::write_mps;
use riskstl::milp::{BnbSettings, BranchAndBound, LpEngine, MilpProblem, MilpSolver};
use riskstl::scenario::Scenario;
use riskstl::sim::{step_problem, ControllerKind};
use std::fmt::Write as _;
use std::time::Instant;

use rand_chacha::ChaCha8Rng;
use rand_core::{RngCore, SeedableRng};

/// Uniform in `[0, 1)`.
fn unif(rng: &mut ChaCha8Rng) -> f64 {
    (rng.next_u64() >> 11) as f64 / (1u64 << 53) as f64
}

/// A random sparse LP `min cᵀx, rows L ≤ A x ≤ U, 0 ≤ x ≤ u` with `m` rows, `n` columns
/// and each entry of `A` nonzero with probability `density` (value uniform in [−1, 1]).
///
/// Feasible: a point `x0` (uniform in [0, 1]) satisfies every row: 10% are equalities
/// `A_i x = A_i x0`, 60% `A_i x ≤ A_i x0 + s`, 30% `A_i x ≥ A_i x0 − s` (`s` uniform in
/// [0, 1]). A third of the columns get an upper bound `x0_j + U[0, 1]`.
///
/// Bounded: the cost is `c = Aᵀ y0 + z` with `y0_i ≤ 0` on `≤` rows, `≥ 0` on `≥` rows,
/// free on equalities (half of them zero) and `z_j ≥ 0` on the columns without an upper
/// bound, so `(y0, z)` is dual feasible and `b(y0) + uᵀ z⁻` bounds the objective below.
pub fn random_lp(m: usize, n: usize, density: f64, seed: u64) -> MilpProblem {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let mut p = MilpProblem::new(format!("rand_{m}x{n}"));
    let x0: Vec<f64> = (0..n).map(|_| unif(&mut rng)).collect();
    let boxed: Vec<bool> = (0..n).map(|_| unif(&mut rng) < 1.0 / 3.0).collect();
    for j in 0..n {
        let hi = if boxed[j] {
            x0[j] + unif(&mut rng)
        } else {
            f64::INFINITY
        };
        p.add_continuous(format!("x{j}"), 0.0, hi);
    }
    let mut rows: Vec<Vec<(usize, f64)>> = vec![Vec::new(); m];
    for j in 0..n {
        for row in rows.iter_mut() {
            if unif(&mut rng) < density {
                row.push((j, 2.0 * unif(&mut rng) - 1.0));
            }
        }
    }
    // Every row and column gets at least one entry (an empty one is trivial, not sparse).
    for row in rows.iter_mut() {
        if row.is_empty() {
            row.push(((rng.next_u64() % n as u64) as usize, 1.0 + unif(&mut rng)));
        }
    }
    let mut col_used = vec![false; n];
    for row in &rows {
        for &(j, _) in row {
            col_used[j] = true;
        }
    }
    for (j, used) in col_used.iter().enumerate() {
        if !used {
            let i = (rng.next_u64() % m as u64) as usize;
            rows[i].push((j, 1.0 + unif(&mut rng)));
        }
    }
    let mut cost = vec![0.0; n];
    for (i, row) in rows.into_iter().enumerate() {
        let ax0: f64 = row.iter().map(|&(j, a)| a * x0[j]).sum();
        let kind = unif(&mut rng);
        let s = unif(&mut rng);
        let y = if unif(&mut rng) < 0.5 {
            0.0
        } else {
            unif(&mut rng)
        };
        let (lo, hi, y) = if kind < 0.1 {
            (ax0, ax0, if unif(&mut rng) < 0.5 { y } else { -y })
        } else if kind < 0.7 {
            (f64::NEG_INFINITY, ax0 + s, -y)
        } else {
            (ax0 - s, f64::INFINITY, y)
        };
        for &(j, a) in &row {
            cost[j] += a * y;
        }
        p.add_row(format!("r{i}"), row, lo, hi);
    }
    for (j, c) in cost.iter_mut().enumerate() {
        *c += if boxed[j] {
            2.0 * unif(&mut rng) - 1.0
        } else {
            unif(&mut rng)
        };
    }
    p.objective = cost.into_iter().enumerate().collect();
    p
}

/// The scenario behind `scenario_K`: a single integrator (0.1 s step, |u| ≤ 1 per axis)
/// from (0, 0), noise variance 1e-6 per step (so the tightened boxes stay wide over long
/// horizons), kept in [−0.5, 2.5] × [−1, 1] for `steps` steps and in the goal
/// [1.5, 2] × [−0.5, 0.5] at the last one, with Σ|u| + |x_T − (1.75, 0)|₁ as cost.
pub fn scenario_json(steps: usize) -> String {
    let t = steps as f64 / 10.0;
    format!(
        r#"{{
  "name": "long-box-{steps}",
  "description": "benches/lp_scale.rs: single integrator kept in a box for {steps} steps, at the goal at the end (no disjunction, so an LP)",
  "model_step": 0.1,
  "control_period": 0.1,
  "agents": [{{
    "dynamics": "single-integrator",
    "initial_state": [0.0, 0.0],
    "input_bounds": [[-1.0, 1.0], [-1.0, 1.0]],
    "state_bounds": [[-3.0, 3.0], [-3.0, 3.0]]
  }}],
  "disturbance": {{"distribution": "gaussian", "variance": 0.000001}},
  "formula": "let keep [delta = 0.05] = x <= 2.5 & x >= -0.5 & y <= 1 & y >= -1;\nlet goal [delta = 0.2] = x >= 1.5 & x <= 2 & y >= -0.5 & y <= 0.5;\nG[0,{t}] keep & G[{t},{t}] goal\n",
  "cost": {{"input_l1": 1.0, "goals": [{{"states": ["x", "y"], "point": [1.75, 0.0], "weight": 1.0}}]}},
  "solver": {{"node_limit": 200, "time_limit": 10.0}},
  "runs": 1,
  "seed": 1
}}"#
    )
}

/// The first MPC step's LP of [`scenario_json`]`(steps)` (tightened controller).
fn scenario(steps: usize) -> Result<MilpProblem, String> {
    let s = Scenario::from_json(&scenario_json(steps)).map_err(|e| e.to_string())?;
    let prepared = s.prepare().map_err(|e| e.to_string())?;
    let milp =
        step_problem(&prepared.problem, ControllerKind::Tightened, 0).map_err(|e| e.to_string())?;
    Ok(milp.problem)
}

/// CPU time of this process in seconds (user + system, from `/proc/self/stat`, Linux;
/// `None` elsewhere). The machine the benchmark runs on may be shared, so the CPU time is
/// reported next to the wall time.
fn cpu_seconds() -> Option<f64> {
    let stat = std::fs::read_to_string("/proc/self/stat").ok()?;
    // Fields after the command name (which is in parentheses and may contain spaces).
    let rest = &stat[stat.rfind(')')? + 2..];
    let f: Vec<&str> = rest.split_whitespace().collect();
    let ticks: f64 = f.get(11)?.parse::<f64>().ok()? + f.get(12)?.parse::<f64>().ok()?;
    Some(ticks / 100.0)
}

fn env_or<T: std::str::FromStr>(name: &str, default: T) -> T {
    std::env::var(name)
        .ok()
        .and_then(|v| v.parse().ok())
        .unwrap_or(default)
}

fn main() {
    let out = std::path::Path::new("target/lp-scale");
    let _ = std::fs::create_dir_all(out);
    let only: Vec<String> = std::env::var("LP_SCALE_ONLY")
        .map(|v| v.split(',').map(str::to_string).collect())
        .unwrap_or_default();
    let keep = |name: &str| only.is_empty() || only.iter().any(|o| name.contains(o.as_str()));
    let steps: Vec<usize> = std::env::var("LP_SCALE_STEPS")
        .unwrap_or_else(|_| "100,300,1000".into())
        .split(',')
        .filter_map(|s| s.trim().parse().ok())
        .collect();
    let time_limit: f64 = env_or("LP_SCALE_TIME_LIMIT", 300.0);
    let repeats: usize = env_or("LP_SCALE_REPEATS", 1);

    let mut problems: Vec<(String, MilpProblem)> = Vec::new();
    for (m, n, density, tag) in [(1000, 3000, 0.05, "5pct"), (2000, 5000, 0.01, "1pct")] {
        let name = format!("rand_{m}x{n}_{tag}");
        if keep(&name) {
            let mut p = random_lp(m, n, density, 10);
            p.name.clone_from(&name);
            problems.push((name, p));
        }
    }
    for k in steps {
        let name = format!("scenario_{k}");
        if !keep(&name) {
            continue;
        }
        match scenario(k) {
            Ok(mut p) => {
                p.name.clone_from(&name);
                problems.push((name, p));
            }
            Err(e) => println!("{name}: not built: {e}"),
        }
    }

    let lp_engine = match std::env::var("LP_SCALE_ENGINE").as_deref() {
        Ok("simplex") => LpEngine::Simplex,
        Ok("clarabel") => LpEngine::Clarabel,
        _ => LpEngine::Auto,
    };
    let solver = BranchAndBound::new(BnbSettings {
        time_limit,
        lp_engine,
        ..BnbSettings::default()
    });
    let mut json = String::from("{");
    for (i, (name, p)) in problems.iter().enumerate() {
        let _ = std::fs::write(out.join(format!("{name}.mps")), write_mps(p));
        let nnz: usize = p.rows.iter().map(|r| r.coeffs.len()).sum();
        let mut best = f64::INFINITY;
        let mut best_cpu = f64::INFINITY;
        let mut last = None;
        for _ in 0..repeats.max(1) {
            let cpu0 = cpu_seconds();
            let c = Instant::now();
            let sol = match solver.solve(p, None) {
                Ok(s) => s,
                Err(e) => {
                    println!("{name}: {e}");
                    break;
                }
            };
            let wall = c.elapsed().as_secs_f64();
            best = best.min(wall);
            best_cpu = best_cpu.min(match (cpu0, cpu_seconds()) {
                (Some(a), Some(b)) => b - a,
                _ => wall,
            });
            last = Some(sol);
        }
        let Some(sol) = last else { continue };
        println!(
            "{name}: rows {} cols {} nnz {nnz}  {:?} obj {:?}  simplex iterations {} lps {} clarabel fallbacks {}  {:.3} s (cpu {:.2} s)",
            p.rows.len(),
            p.vars.len(),
            sol.status,
            sol.objective,
            sol.simplex_iterations,
            sol.lp_count,
            sol.clarabel_fallbacks,
            best,
            best_cpu
        );
        let obj = sol
            .objective
            .filter(|o| o.is_finite())
            .map_or("null".to_string(), |o| format!("{o:.10e}"));
        let _ = write!(
            json,
            "{}\"{name}\": {{\"seconds\": {best:.6}, \"cpu_seconds\": {best_cpu:.2}, \"status\": \"{:?}\", \"objective\": {obj}, \
             \"rows\": {}, \"cols\": {}, \"nnz\": {nnz}, \"iterations\": {}, \"fallbacks\": {}}}",
            if i == 0 { "" } else { ", " },
            sol.status,
            p.rows.len(),
            p.vars.len(),
            sol.simplex_iterations,
            sol.clarabel_fallbacks,
        );
        // Written after every problem, so that an interrupted run keeps what it measured.
        let _ = std::fs::write(out.join("riskstl.json"), format!("{json}}}"));
    }
}
