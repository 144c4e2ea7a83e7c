//! Test support for the encoder tests: a tiny depth-first branch and bound over
//! Clarabel LPs (independent of the crate's solver), a naive STL evaluator written
//! straight from the paper's definitions, and a seeded random formula generator.
#![allow(dead_code)]

use clarabel::algebra::CscMatrix;
use clarabel::solver::{
    DefaultSettingsBuilder, DefaultSolver, IPSolver, SolverStatus, SupportedConeT,
};
use rand_chacha::ChaCha8Rng;
use rand_core::{RngCore, SeedableRng};
use riskstl::milp::{MilpProblem, VarKind};
use riskstl::stl::{Formula, Interval, Predicate};
use riskstl::system::LinearSystem;

/// Outcome of an LP or MILP solve.
#[derive(Debug, Clone, PartialEq)]
pub enum Outcome {
    Optimal(f64, Vec<f64>),
    Infeasible,
}

/// Solve the LP relaxation with the given variable bounds.
fn lp(p: &MilpProblem, lower: &[f64], upper: &[f64]) -> Outcome {
    let n = p.vars.len();
    // Rows of `A x + s = b`: equalities first, then `<=` rows.
    let mut eq: Vec<(Vec<(usize, f64)>, f64)> = Vec::new();
    let mut le: Vec<(Vec<(usize, f64)>, f64)> = Vec::new();
    let mut push = |coeffs: Vec<(usize, f64)>, lo: f64, hi: f64| {
        if lo == hi {
            eq.push((coeffs, lo));
            return;
        }
        if hi.is_finite() {
            le.push((coeffs.clone(), hi));
        }
        if lo.is_finite() {
            le.push((coeffs.iter().map(|&(j, c)| (j, -c)).collect(), -lo));
        }
    };
    for r in &p.rows {
        push(r.coeffs.clone(), r.lower, r.upper);
    }
    for j in 0..n {
        push(vec![(j, 1.0)], lower[j], upper[j]);
    }
    let m = eq.len() + le.len();
    let (mut ii, mut jj, mut vv, mut b) = (vec![], vec![], vec![], vec![]);
    for (k, (coeffs, rhs)) in eq.iter().chain(le.iter()).enumerate() {
        for &(j, c) in coeffs {
            ii.push(k);
            jj.push(j);
            vv.push(c);
        }
        b.push(*rhs);
    }
    let a = CscMatrix::new_from_triplets(m, n, ii, jj, vv);
    let mut q = vec![0.0; n];
    for &(j, c) in &p.objective {
        q[j] += c;
    }
    let pm = CscMatrix::<f64>::zeros((n, n));
    let cones = [
        SupportedConeT::ZeroConeT(eq.len()),
        SupportedConeT::NonnegativeConeT(le.len()),
    ];
    let settings = DefaultSettingsBuilder::default()
        .verbose(false)
        .build()
        .unwrap();
    let mut s = DefaultSolver::new(&pm, &q, &a, &b, &cones, settings).unwrap();
    s.solve();
    match s.solution.status {
        SolverStatus::Solved | SolverStatus::AlmostSolved => Outcome::Optimal(
            s.solution.obj_val + p.objective_offset,
            s.solution.x.clone(),
        ),
        SolverStatus::PrimalInfeasible | SolverStatus::AlmostPrimalInfeasible => {
            Outcome::Infeasible
        }
        other => panic!("LP status {other:?} for {} vars {} rows", n, m),
    }
}

/// Root LP relaxation bound (objective) or infeasible.
pub fn root_bound(p: &MilpProblem) -> Outcome {
    let lo: Vec<f64> = p.vars.iter().map(|v| v.lower).collect();
    let hi: Vec<f64> = p.vars.iter().map(|v| v.upper).collect();
    lp(p, &lo, &hi)
}

/// Depth-first branch and bound on the binaries (exact up to LP tolerance).
pub fn solve_milp(p: &MilpProblem) -> Outcome {
    let lo: Vec<f64> = p.vars.iter().map(|v| v.lower).collect();
    let hi: Vec<f64> = p.vars.iter().map(|v| v.upper).collect();
    let mut best: Option<(f64, Vec<f64>)> = None;
    let mut stack = vec![(lo, hi)];
    let mut nodes = 0;
    while let Some((lo, hi)) = stack.pop() {
        nodes += 1;
        assert!(nodes < 200_000, "test branch and bound: too many nodes");
        let Outcome::Optimal(obj, x) = lp(p, &lo, &hi) else {
            continue;
        };
        if let Some((b, _)) = &best {
            if obj >= *b - 1e-7 {
                continue;
            }
        }
        let frac = (0..x.len())
            .filter(|&j| p.vars[j].kind != VarKind::Continuous)
            .max_by(|&i, &j| {
                let fi = (x[i] - x[i].round()).abs();
                let fj = (x[j] - x[j].round()).abs();
                fi.partial_cmp(&fj).unwrap()
            })
            .filter(|&j| (x[j] - x[j].round()).abs() > 1e-6);
        match frac {
            None => best = Some((obj, x)),
            Some(j) => {
                let (lo_down, mut hi_down) = (lo.clone(), hi.clone());
                hi_down[j] = x[j].floor();
                let (mut lo_up, hi_up) = (lo, hi);
                lo_up[j] = x[j].ceil();
                // Explore the nearer side first (pushed last).
                if x[j] - x[j].floor() > 0.5 {
                    stack.push((lo_down, hi_down));
                    stack.push((lo_up, hi_up));
                } else {
                    stack.push((lo_up, hi_up));
                    stack.push((lo_down, hi_down));
                }
            }
        }
    }
    match best {
        Some((o, x)) => Outcome::Optimal(o, x),
        None => Outcome::Infeasible,
    }
}

/// Naive robustness straight from the definitions (no memo), `trace[t][i]`.
pub fn rho(f: &Formula, tr: &[Vec<f64>], t: usize) -> f64 {
    match f {
        Formula::True => f64::INFINITY,
        Formula::False => f64::NEG_INFINITY,
        Formula::Pred(p) => p.value(&tr[t], t),
        Formula::NotPred(p) => -p.value(&tr[t], t),
        Formula::And(cs) => cs
            .iter()
            .map(|c| rho(c, tr, t))
            .fold(f64::INFINITY, f64::min),
        Formula::Or(cs) => cs
            .iter()
            .map(|c| rho(c, tr, t))
            .fold(f64::NEG_INFINITY, f64::max),
        Formula::Always(iv, c) => (t + iv.a..=t + iv.b)
            .map(|s| rho(c, tr, s))
            .fold(f64::INFINITY, f64::min),
        Formula::Eventually(iv, c) => (t + iv.a..=t + iv.b)
            .map(|s| rho(c, tr, s))
            .fold(f64::NEG_INFINITY, f64::max),
        Formula::Until(iv, l, r) => (t + iv.a..=t + iv.b)
            .map(|s| {
                let pre = (t..=s).map(|q| rho(l, tr, q)).fold(f64::INFINITY, f64::min);
                rho(r, tr, s).min(pre)
            })
            .fold(f64::NEG_INFINITY, f64::max),
        Formula::Release(iv, l, r) => (t + iv.a..=t + iv.b)
            .map(|s| {
                let pre = (t..=s)
                    .map(|q| rho(l, tr, q))
                    .fold(f64::NEG_INFINITY, f64::max);
                rho(r, tr, s).max(pre)
            })
            .fold(f64::INFINITY, f64::min),
        _ => panic!("not NNF"),
    }
}

/// Naive boolean semantics (the paper's, with strict `< 0` for ¬π).
pub fn sat(f: &Formula, tr: &[Vec<f64>], t: usize) -> bool {
    match f {
        Formula::True => true,
        Formula::False => false,
        Formula::Pred(p) => p.value(&tr[t], t) >= 0.0,
        Formula::NotPred(p) => p.value(&tr[t], t) < 0.0,
        Formula::And(cs) => cs.iter().all(|c| sat(c, tr, t)),
        Formula::Or(cs) => cs.iter().any(|c| sat(c, tr, t)),
        Formula::Always(iv, c) => (t + iv.a..=t + iv.b).all(|s| sat(c, tr, s)),
        Formula::Eventually(iv, c) => (t + iv.a..=t + iv.b).any(|s| sat(c, tr, s)),
        Formula::Until(iv, l, r) => {
            (t + iv.a..=t + iv.b).any(|s| sat(r, tr, s) && (t..=s).all(|q| sat(l, tr, q)))
        }
        Formula::Release(iv, l, r) => {
            (t + iv.a..=t + iv.b).all(|s| sat(r, tr, s) || (t..=s).any(|q| sat(l, tr, q)))
        }
        _ => panic!("not NNF"),
    }
}

/// `len(φ)`.
pub fn len(f: &Formula) -> usize {
    match f {
        Formula::And(cs) | Formula::Or(cs) => cs.iter().map(len).max().unwrap_or(0),
        Formula::Always(iv, c) | Formula::Eventually(iv, c) => iv.b + len(c),
        Formula::Until(iv, l, r) | Formula::Release(iv, l, r) => iv.b + len(l).max(len(r)),
        _ => 0,
    }
}

/// A seeded generator of NNF formulas and traces.
pub struct Gen {
    pub rng: ChaCha8Rng,
    pub n: usize,
}

impl Gen {
    pub fn new(seed: u64, n: usize) -> Self {
        Gen {
            rng: ChaCha8Rng::seed_from_u64(seed),
            n,
        }
    }

    /// Uniform in [0, 1).
    pub fn unif(&mut self) -> f64 {
        (self.rng.next_u64() >> 11) as f64 / (1u64 << 53) as f64
    }

    pub fn below(&mut self, k: usize) -> usize {
        (self.rng.next_u64() % k as u64) as usize
    }

    pub fn pred(&mut self) -> Predicate {
        let i = self.below(self.n);
        let c = if self.below(2) == 0 { 1.0 } else { -1.0 } * (0.5 + self.unif());
        let mut coeffs = vec![(i, c)];
        if self.n > 1 && self.below(3) == 0 {
            let j = (i + 1) % self.n;
            coeffs.push((j, self.unif() - 0.5));
            coeffs.sort_by_key(|x| x.0);
        }
        let margin = if self.below(4) == 0 {
            (0..8).map(|_| 0.3 * self.unif()).collect()
        } else {
            vec![]
        };
        Predicate {
            coeffs,
            constant: 2.0 * self.unif() - 1.0,
            margin,
            delta: None,
            origin: None,
        }
    }

    pub fn interval(&mut self) -> Interval {
        let a = self.below(3);
        let b = a + self.below(3);
        Interval { a, b }
    }

    pub fn formula(&mut self, depth: usize) -> Formula {
        let k = if depth == 0 {
            self.below(3)
        } else {
            self.below(10)
        };
        let d = depth.saturating_sub(1);
        match k {
            0 | 1 => Formula::Pred(self.pred()),
            2 => {
                if self.below(8) == 0 {
                    if self.below(2) == 0 {
                        Formula::True
                    } else {
                        Formula::False
                    }
                } else {
                    Formula::NotPred(self.pred())
                }
            }
            3 => Formula::And((0..2 + self.below(2)).map(|_| self.formula(d)).collect()),
            4 => Formula::Or((0..2 + self.below(2)).map(|_| self.formula(d)).collect()),
            5 => Formula::Eventually(self.interval(), Box::new(self.formula(d))),
            6 => Formula::Always(self.interval(), Box::new(self.formula(d))),
            7 => Formula::Until(
                self.interval(),
                Box::new(self.formula(d)),
                Box::new(self.formula(d)),
            ),
            8 => Formula::Release(
                self.interval(),
                Box::new(self.formula(d)),
                Box::new(self.formula(d)),
            ),
            _ => Formula::Or(vec![self.formula(d), self.formula(d)]),
        }
    }

    /// A trace of `steps` states with entries in [-2, 2].
    pub fn trace(&mut self, steps: usize) -> Vec<Vec<f64>> {
        (0..steps)
            .map(|_| (0..self.n).map(|_| 4.0 * self.unif() - 2.0).collect())
            .collect()
    }
}

/// `x_{t+1} = x_t + u_t` in `n` dimensions with the given boxes.
pub fn integrator(n: usize, state: (f64, f64), input: (f64, f64)) -> LinearSystem {
    LinearSystem::new(
        (0..n).map(|i| format!("x{i}")).collect(),
        (0..n).map(|i| format!("u{i}")).collect(),
        nalgebra::DMatrix::identity(n, n),
        nalgebra::DMatrix::identity(n, n),
        1.0,
    )
    .and_then(|s| s.with_state_bounds(vec![state; n]))
    .and_then(|s| s.with_input_bounds(vec![input; n]))
    .expect("valid integrator")
}

/// A predicate `c x_i + k >= 0`.
pub fn pred1(i: usize, c: f64, k: f64) -> Predicate {
    Predicate {
        coeffs: vec![(i, c)],
        constant: k,
        margin: vec![],
        delta: None,
        origin: None,
    }
}
