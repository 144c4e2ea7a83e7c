//! Branch and bound against brute-force enumeration on random small MILPs.
//!
//! Every problem has at most 10 integral variables (binaries and small general
//! integers) and up to 3 bounded continuous ones. The reference enumerates every
//! integral assignment and, when continuous variables remain, solves that LP with
//! Clarabel directly (an independent, minimal formulation: all rows in the
//! nonnegative/zero cones, no presolve, no propagation).

use clarabel::algebra::CscMatrix;
use clarabel::solver::{DefaultSettings, DefaultSolver, IPSolver, SolverStatus, SupportedConeT};
use rand_chacha::ChaCha8Rng;
use rand_core::{RngCore, SeedableRng};
use riskstl::milp::{
    BnbSettings, BranchAndBound, BranchingMemory, LpEngine, MilpProblem, MilpSolver, SolveStatus,
    VarKind,
};

fn uniform(rng: &mut ChaCha8Rng) -> f64 {
    (rng.next_u64() >> 11) as f64 / (1u64 << 53) as f64
}

fn int_in(rng: &mut ChaCha8Rng, lo: i64, hi: i64) -> i64 {
    lo + (rng.next_u64() % ((hi - lo + 1) as u64)) as i64
}

/// A random MILP; `tight` draws right-hand sides that may make it infeasible.
fn random_problem(seed: u64) -> MilpProblem {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let mut p = MilpProblem::new(format!("rand{seed}"));
    let nb = int_in(&mut rng, 1, 9) as usize;
    let ni = int_in(&mut rng, 0, 1) as usize;
    let nc = int_in(&mut rng, 0, 3) as usize;
    for i in 0..nb {
        p.add_binary(format!("b{i}"));
    }
    for i in 0..ni {
        p.add_var(format!("i{i}"), VarKind::Integer, -2.0, 2.0);
    }
    for i in 0..nc {
        let lo = -(int_in(&mut rng, 1, 10) as f64);
        let hi = int_in(&mut rng, 0, 10) as f64;
        p.add_continuous(format!("c{i}"), lo, hi);
    }
    let n = p.vars.len();
    // a reference point (feasible rows are built around it for most problems)
    let x0: Vec<f64> = p
        .vars
        .iter()
        .map(|v| match v.kind {
            VarKind::Continuous => v.lower + (v.upper - v.lower) * uniform(&mut rng),
            _ => int_in(&mut rng, v.lower as i64, v.upper as i64) as f64,
        })
        .collect();
    let infeasible_style = seed.is_multiple_of(5);
    let m = int_in(&mut rng, 1, 6) as usize;
    for r in 0..m {
        let mut coeffs = Vec::new();
        for j in 0..n {
            if uniform(&mut rng) < 0.6 {
                let a = int_in(&mut rng, -6, 6) as f64;
                if a != 0.0 {
                    coeffs.push((j, a));
                }
            }
        }
        let ax0: f64 = coeffs.iter().map(|&(j, a)| a * x0[j]).sum();
        let kind = int_in(&mut rng, 0, 9);
        let slack = if infeasible_style {
            -(int_in(&mut rng, 0, 6) as f64)
        } else {
            int_in(&mut rng, 0, 4) as f64
        };
        if kind == 0 && !infeasible_style {
            p.add_eq(format!("r{r}"), coeffs, ax0);
        } else if kind <= 5 {
            p.add_le(format!("r{r}"), coeffs, ax0 + slack);
        } else if kind <= 8 {
            p.add_ge(format!("r{r}"), coeffs, ax0 - slack);
        } else {
            p.add_row(
                format!("r{r}"),
                coeffs,
                ax0 - slack - 1.0,
                ax0 - slack + 1.0 + slack.max(0.0) * 2.0,
            );
        }
    }
    for j in 0..n {
        let c = int_in(&mut rng, -10, 10) as f64 + 0.5 * uniform(&mut rng);
        p.objective.push((j, c));
    }
    p.objective_offset = int_in(&mut rng, -3, 3) as f64;
    p
}

/// min over continuous vars of the LP with integers fixed; None if infeasible.
fn lp_value(p: &MilpProblem, fixed: &[(usize, f64)]) -> Option<f64> {
    let cont: Vec<usize> = (0..p.vars.len())
        .filter(|&j| p.vars[j].kind == VarKind::Continuous)
        .collect();
    let mut xval = vec![0.0; p.vars.len()];
    for &(j, v) in fixed {
        xval[j] = v;
    }
    let col = |j: usize| cont.iter().position(|&c| c == j);
    let n = cont.len();
    let mut q = vec![0.0; n];
    let mut offset = p.objective_offset;
    for &(j, c) in &p.objective {
        match col(j) {
            Some(k) => q[k] += c,
            None => offset += c * xval[j],
        }
    }
    let mut pdiag = vec![0.0; n];
    for &(i, j, v) in &p.quadratic {
        assert_eq!(i, j, "reference handles diagonal P only");
        match col(j) {
            Some(k) => pdiag[k] += v,
            None => offset += 0.5 * v * xval[j] * xval[j],
        }
    }
    if n == 0 {
        let x: Vec<f64> = xval.clone();
        return (p.max_violation(&x) <= 1e-9).then(|| p.objective_value(&x));
    }
    let (mut ri, mut ci, mut vi, mut b) = (vec![], vec![], vec![], vec![]);
    let mut eq_rows = Vec::new();
    let mut ineq_rows = Vec::new();
    for r in &p.rows {
        let fixed_part: f64 = r
            .coeffs
            .iter()
            .filter(|&&(j, _)| col(j).is_none())
            .map(|&(j, a)| a * xval[j])
            .sum();
        let free: Vec<(usize, f64)> = r
            .coeffs
            .iter()
            .filter_map(|&(j, a)| col(j).map(|k| (k, a)))
            .collect();
        if r.lower == r.upper {
            eq_rows.push((free, r.upper - fixed_part));
        } else {
            if r.upper.is_finite() {
                ineq_rows.push((free.clone(), r.upper - fixed_part));
            }
            if r.lower.is_finite() {
                let neg: Vec<(usize, f64)> = free.iter().map(|&(k, a)| (k, -a)).collect();
                ineq_rows.push((neg, fixed_part - r.lower));
            }
        }
    }
    for (k, &j) in cont.iter().enumerate() {
        ineq_rows.push((vec![(k, 1.0)], p.vars[j].upper));
        ineq_rows.push((vec![(k, -1.0)], -p.vars[j].lower));
    }
    for (row, (coeffs, rhs)) in eq_rows.iter().chain(ineq_rows.iter()).enumerate() {
        for &(k, a) in coeffs {
            ri.push(row);
            ci.push(k);
            vi.push(a);
        }
        b.push(*rhs);
    }
    let a = CscMatrix::new_from_triplets(b.len(), n, ri, ci, vi);
    let (pi, pv): (Vec<usize>, Vec<f64>) = pdiag
        .iter()
        .enumerate()
        .filter(|(_, &v)| v != 0.0)
        .map(|(k, &v)| (k, v))
        .unzip();
    let pm = CscMatrix::new_from_triplets(n, n, pi.clone(), pi, pv);
    let mut cones = vec![];
    if !eq_rows.is_empty() {
        cones.push(SupportedConeT::ZeroConeT(eq_rows.len()));
    }
    cones.push(SupportedConeT::NonnegativeConeT(ineq_rows.len()));
    let settings = DefaultSettings {
        verbose: false,
        ..DefaultSettings::default()
    };
    let mut s = DefaultSolver::new(&pm, &q, &a, &b, &cones, settings).unwrap();
    s.solve();
    match s.solution.status {
        SolverStatus::Solved | SolverStatus::AlmostSolved => Some(s.solution.obj_val + offset),
        SolverStatus::PrimalInfeasible | SolverStatus::AlmostPrimalInfeasible => None,
        other => panic!("reference LP failed: {other:?}"),
    }
}

/// Enumerate all integral assignments.
fn brute_force(p: &MilpProblem) -> Option<f64> {
    let ints: Vec<usize> = (0..p.vars.len())
        .filter(|&j| p.vars[j].kind != VarKind::Continuous)
        .collect();
    let ranges: Vec<(i64, i64)> = ints
        .iter()
        .map(|&j| (p.vars[j].lower as i64, p.vars[j].upper as i64))
        .collect();
    let mut cur: Vec<i64> = ranges.iter().map(|r| r.0).collect();
    let mut best: Option<f64> = None;
    loop {
        let fixed: Vec<(usize, f64)> = ints
            .iter()
            .zip(&cur)
            .map(|(&j, &v)| (j, v as f64))
            .collect();
        if let Some(z) = lp_value(p, &fixed) {
            best = Some(best.map_or(z, |b: f64| b.min(z)));
        }
        // odometer increment
        let mut k = 0;
        loop {
            if k == cur.len() {
                return best;
            }
            if cur[k] < ranges[k].1 {
                cur[k] += 1;
                break;
            }
            cur[k] = ranges[k].0;
            k += 1;
        }
    }
}

fn tight_settings() -> BnbSettings {
    BnbSettings {
        abs_gap: 1e-7,
        rel_gap: 1e-9,
        ..BnbSettings::default()
    }
}

#[test]
fn random_milps_match_brute_force() {
    for engine in [LpEngine::Simplex, LpEngine::Clarabel] {
        match_brute_force(engine);
    }
}

fn match_brute_force(lp_engine: LpEngine) {
    let solver = BranchAndBound::new(BnbSettings {
        lp_engine,
        ..tight_settings()
    });
    let (mut feasible, mut infeasible) = (0, 0);
    for seed in 0..240u64 {
        let p = random_problem(seed);
        let reference = brute_force(&p);
        let sol = solver.solve(&p, None).unwrap();
        match reference {
            None => {
                infeasible += 1;
                assert_eq!(sol.status, SolveStatus::Infeasible, "seed {seed}: {sol:?}");
                assert!(sol.x.is_none());
            }
            Some(z) => {
                feasible += 1;
                assert_eq!(sol.status, SolveStatus::Optimal, "seed {seed}: {sol:?}");
                let got = sol.objective.unwrap();
                assert!(
                    (got - z).abs() <= 1e-5 * (1.0 + z.abs()),
                    "seed {seed}: bnb {got} vs brute force {z}"
                );
                let x = sol.x.as_ref().unwrap();
                assert!(p.max_violation(x) <= 1e-5, "seed {seed}: infeasible x");
                assert!((p.objective_value(x) - got).abs() <= 1e-9 * (1.0 + got.abs()));
                assert!(sol.best_bound <= got + 1e-9);
                assert!(sol.best_bound >= z - 1e-5 * (1.0 + z.abs()));
            }
        }
    }
    assert!(feasible >= 100, "only {feasible} feasible problems");
    assert!(infeasible >= 20, "only {infeasible} infeasible problems");
}

#[test]
fn random_milps_match_brute_force_with_a_carried_branching_memory() {
    // One memory through all problems: their variables share names (b0, b1, ...), so
    // every solve ranks by the gains the previous problem left. The memory steers the
    // branching only; the answers must stay the brute-force ones. One strong-branching
    // candidate a node, so that the ranking decides which (with four, these small
    // problems strong-branch every fractional variable and the ranking never matters).
    let solver = BranchAndBound::new(BnbSettings {
        strong_candidates: 1,
        ..tight_settings()
    });
    let mut memory = BranchingMemory::new();
    let (mut recalled, mut steered, mut widest) = (0, 0, 0);
    for seed in 0..240u64 {
        let p = random_problem(seed);
        widest = widest.max(p.n_integer());
        let reference = brute_force(&p);
        recalled += usize::from(!memory.is_empty());
        let plain = solver.solve(&p, None).unwrap();
        let sol = solver.solve_remembering(&p, None, &mut memory).unwrap();
        steered += usize::from(plain.nodes != sol.nodes);
        // Replaced by each search (a solve that presolve ends keeps the one before).
        assert!(memory.len() <= widest, "seed {seed}: memory of one problem");
        match reference {
            None => assert_eq!(sol.status, SolveStatus::Infeasible, "seed {seed}: {sol:?}"),
            Some(z) => {
                assert_eq!(sol.status, SolveStatus::Optimal, "seed {seed}: {sol:?}");
                let got = sol.objective.unwrap();
                assert!(
                    (got - z).abs() <= 1e-5 * (1.0 + z.abs()),
                    "seed {seed}: bnb {got} vs brute force {z}"
                );
                assert!(
                    p.max_violation(sol.x.as_ref().unwrap()) <= 1e-5,
                    "seed {seed}"
                );
                assert!(sol.best_bound >= z - 1e-5 * (1.0 + z.abs()));
            }
        }
    }
    assert!(
        recalled >= 200,
        "the memory was empty before {} solves",
        240 - recalled
    );
    assert!(steered > 0, "the memory never changed a search");
}

#[test]
fn random_milps_match_with_a_start_and_without_heuristics() {
    // Same problems, presolve/propagation/strong branching/heuristics off and the brute-force optimum unknown to
    // the solver: the answers must not depend on these switches.
    let plain = BranchAndBound::new(BnbSettings {
        presolve_passes: 0,
        propagation_passes: 0,
        strong_candidates: 0,
        dive_lps: 0,
        pump_rounds: 0,
        ..tight_settings()
    });
    let full = BranchAndBound::new(tight_settings());
    for seed in 1000..1060u64 {
        let p = random_problem(seed);
        let a = plain.solve(&p, None).unwrap();
        let b = full.solve(&p, None).unwrap();
        assert_eq!(a.status, b.status, "seed {seed}");
        if let (Some(za), Some(zb)) = (a.objective, b.objective) {
            assert!((za - zb).abs() <= 1e-5 * (1.0 + za.abs()), "seed {seed}");
            // restarting from the optimum keeps it
            let c = full.solve(&p, a.x.as_deref()).unwrap();
            assert!((c.objective.unwrap() - za).abs() <= 1e-5 * (1.0 + za.abs()));
        }
    }
}

#[test]
fn random_miqps_match_brute_force() {
    // diagonal convex quadratic objectives on top of the random MILPs
    let solver = BranchAndBound::new(tight_settings());
    let mut solved = 0;
    for seed in 2000..2060u64 {
        let mut p = random_problem(seed);
        let mut rng = ChaCha8Rng::seed_from_u64(seed ^ 0x9e37);
        for j in 0..p.vars.len() {
            if uniform(&mut rng) < 0.6 {
                p.quadratic.push((j, j, 0.5 + 3.0 * uniform(&mut rng)));
            }
        }
        let reference = brute_force(&p);
        let sol = solver.solve(&p, None).unwrap();
        match reference {
            None => assert_eq!(sol.status, SolveStatus::Infeasible, "seed {seed}"),
            Some(z) => {
                solved += 1;
                assert_eq!(sol.status, SolveStatus::Optimal, "seed {seed}: {sol:?}");
                let got = sol.objective.unwrap();
                assert!(
                    (got - z).abs() <= 1e-5 * (1.0 + z.abs()),
                    "seed {seed}: bnb {got} vs brute force {z}"
                );
            }
        }
    }
    assert!(solved >= 30);
}
