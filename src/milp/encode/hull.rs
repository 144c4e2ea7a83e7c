//! Convex-hull (extended) formulation of a disjunction of polyhedra (Balas 1985; the
//! "perspective" formulation used for STL by e.g. Kurtz & Lin 2022).
//!
//! A disjunction `∨_k P_k` where every disjunct is a conjunction of predicates
//! `P_k = {x : a_{kl}·x + b_{kl} >= 0}` over state variables with a finite box
//! `[lo_j, hi_j]` is encoded, under the indicator `z`, as
//!
//! ```text
//! x_j = Σ_k x^k_j + x^0_j,   Σ_k λ_k = z,   λ_k ∈ {0, 1},
//! a_{kl}·x^k + b_{kl} λ_k >= 0,   lo_j λ_k <= x^k_j <= hi_j λ_k,
//! lo_j (1 - z) <= x^0_j <= hi_j (1 - z)           (only when z is not the constant 1)
//! ```
//!
//! whose LP relaxation is the convex hull of `∪_k (P_k ∩ box)` (ideal), against big-M's
//! weaker `a·x + b >= -M (1 - λ_k)`. It is used in satisfy mode (in robustness mode the
//! target `r` would multiply `λ_k`, which is bilinear, so big-M is kept there); any
//! disjunction that is not of this shape, or has an unbounded variable, falls back to
//! big-M.

use super::builder::{Encoder, Ind};
use crate::milp::model::{MilpError, VarKind};
use crate::stl::{Formula, Predicate};

/// The non-trivial predicate leaves of a conjunction of predicates at one step, or
/// `None` when `f` is not of that shape.
fn polyhedron<'f>(f: &'f Formula, out: &mut Vec<(&'f Predicate, bool)>, depth: usize) -> bool {
    if depth > super::builder::MAX_DEPTH {
        return false;
    }
    match f {
        Formula::Pred(p) => {
            out.push((p, false));
            true
        }
        Formula::NotPred(p) => {
            out.push((p, true));
            true
        }
        Formula::True => true,
        Formula::And(cs) => cs.iter().all(|c| polyhedron(c, out, depth + 1)),
        _ => false,
    }
}

impl Encoder<'_> {
    /// Encode `ind = 1 ⇒ ∨ items` by the hull formulation if every item is a polyhedron
    /// over bounded variables; returns whether it did.
    pub(crate) fn try_hull(
        &mut self,
        items: &[(&Formula, usize)],
        ind: Ind,
        tag: &str,
    ) -> Result<bool, MilpError> {
        let mut disjuncts: Vec<Vec<(&Predicate, usize, bool)>> = Vec::new();
        for &(f, t) in items {
            let mut leaves = Vec::new();
            if !polyhedron(f, &mut leaves, 0) || t <= self.t0 {
                return Ok(false);
            }
            disjuncts.push(leaves.into_iter().map(|(p, neg)| (p, t, neg)).collect());
        }
        // Disjuncts at different steps (F, U): disaggregate the whole trajectory and its
        // dynamics, so each copy is a dynamically feasible plan meeting its disjunct.
        let multi_step = items.iter().any(|&(_, t)| t != items[0].1);
        let cols = if multi_step {
            match self.trajectory_cols() {
                Some(c) => c,
                None => return Ok(false),
            }
        } else {
            match self.local_cols(&disjuncts) {
                Some(c) => c,
                None => return Ok(false),
            }
        };
        // Trajectory copies: the scaled input boxes and the dynamics make a copy vanish
        // with its λ, so the scaled state-box rows are left out (a weaker, smaller LP).
        let unscaled = if multi_step {
            (self.p.horizon - self.t0) * self.p.system.n_states()
        } else {
            0
        };
        let chosen = self.first_true(items, ind);
        let mut links: Vec<Vec<(usize, f64)>> =
            cols.iter().map(|&(v, _, _)| vec![(v, 1.0)]).collect();
        let mut lambdas = Vec::new();
        for (k, d) in disjuncts.iter().enumerate() {
            let on = if chosen == Some(k) { 1.0 } else { 0.0 };
            let lam = self.var(format!("{tag}-hull#{k}"), VarKind::Binary, 0.0, 1.0, on);
            lambdas.push((lam, 1.0));
            let copies = self.hull_copies(
                &cols,
                &format!("{tag}-hull#{k}"),
                (lam, 1.0),
                0.0,
                on,
                unscaled,
            );
            if multi_step {
                self.hull_dynamics(&copies, &format!("{tag}-hull#{k}"), (lam, 1.0), 0.0);
            }
            for (c, link) in copies.iter().zip(links.iter_mut()) {
                link.push((*c, -1.0));
            }
            for &(p, t, neg) in d {
                let s = if neg { -1.0 } else { 1.0 };
                let mut coeffs: Vec<(usize, f64)> = p
                    .coeffs
                    .iter()
                    .map(|&(i, c)| {
                        let v = self.state_vars[t][i];
                        let pos = cols.iter().position(|col| col.0 == v).unwrap_or(0);
                        (copies[pos], s * c)
                    })
                    .collect();
                coeffs.push((lam, s * (p.constant - p.margin_at(t))));
                self.prob
                    .add_ge(format!("{tag}-hull#{k}[{t}]"), coeffs, 0.0);
            }
        }
        if let Some(z) = ind.var {
            // The "off" component x^0 in the box scaled by (1 - z).
            let copies = self.hull_copies(
                &cols,
                &format!("{tag}-hull-off"),
                (z, -1.0),
                1.0,
                1.0 - ind.value,
                unscaled,
            );
            if multi_step {
                self.hull_dynamics(&copies, &format!("{tag}-hull-off"), (z, -1.0), 1.0);
            }
            for (c, link) in copies.iter().zip(links.iter_mut()) {
                link.push((*c, -1.0));
            }
        }
        for (j, link) in links.into_iter().enumerate() {
            self.prob.add_eq(format!("{tag}-hull-link{j}"), link, 0.0);
        }
        let mut sum = lambdas;
        let rhs = match ind.var {
            Some(z) => {
                sum.push((z, -1.0));
                0.0
            }
            None => 1.0,
        };
        self.prob.add_eq(format!("{tag}-hull-choose"), sum, rhs);
        Ok(true)
    }

    /// `(variable, lo, hi)` of the state variables the disjuncts use, or `None` when one
    /// is unbounded.
    fn local_cols(
        &self,
        disjuncts: &[Vec<(&Predicate, usize, bool)>],
    ) -> Option<Vec<(usize, f64, f64)>> {
        let mut cols: Vec<(usize, f64, f64)> = Vec::new();
        for d in disjuncts {
            for &(p, t, _) in d {
                for &(i, _) in &p.coeffs {
                    let v = self.state_vars[t][i];
                    let (lo, hi) = self.bounds.boxes[t][i];
                    if !lo.is_finite() || !hi.is_finite() {
                        return None;
                    }
                    if !cols.iter().any(|c| c.0 == v) {
                        cols.push((v, lo, hi));
                    }
                }
            }
        }
        Some(cols)
    }

    /// All free states (steps `t0+1..=horizon`, in order) then all inputs, with their
    /// boxes, or `None` when one is unbounded.
    fn trajectory_cols(&self) -> Option<Vec<(usize, f64, f64)>> {
        let mut cols = Vec::new();
        for t in self.t0 + 1..=self.p.horizon {
            for (i, &v) in self.state_vars[t].iter().enumerate() {
                let (lo, hi) = self.bounds.boxes[t][i];
                cols.push((v, lo, hi));
            }
        }
        for row in &self.input_vars {
            for (j, &v) in row.iter().enumerate() {
                let (lo, hi) = self.p.system.input_bounds()[j];
                cols.push((v, lo, hi));
            }
        }
        cols.iter()
            .all(|c| c.1.is_finite() && c.2.is_finite())
            .then_some(cols)
    }

    /// The dynamics on trajectory copies (laid out as [`Self::trajectory_cols`]) scaled
    /// by `μ = coef * var + constant`: `x^k_{t+1} = A x^k_t + B u^k_t + (w̄ [+ A x_{t0}]) μ`.
    fn hull_dynamics(
        &mut self,
        copies: &[usize],
        name: &str,
        (var, coef): (usize, f64),
        constant: f64,
    ) {
        let sys = self.p.system;
        let (n, m, t0) = (sys.n_states(), sys.n_inputs(), self.t0);
        let n_state_cols = (self.p.horizon - t0) * n;
        for t in t0..self.p.horizon {
            let (a, b) = (sys.a_at(t), sys.b_at(t));
            for i in 0..n {
                let mut coeffs = vec![(copies[(t - t0) * n + i], 1.0)];
                let mut k_i = self.p.offset.map_or(0.0, |o| o[i]);
                for j in 0..n {
                    if a[(i, j)] == 0.0 {
                        continue;
                    }
                    if t == t0 {
                        k_i += a[(i, j)] * self.p.past[t0][j];
                    } else {
                        coeffs.push((copies[(t - t0 - 1) * n + j], -a[(i, j)]));
                    }
                }
                for k in 0..m {
                    if b[(i, k)] != 0.0 {
                        coeffs.push((copies[n_state_cols + (t - t0) * m + k], -b[(i, k)]));
                    }
                }
                coeffs.push((var, -k_i * coef));
                self.prob
                    .add_eq(format!("{name}.dyn[{t}][{i}]"), coeffs, k_i * constant);
            }
        }
    }

    /// Copies `x^k_j` with `lo_j μ <= x^k_j <= hi_j μ` for the scale
    /// `μ = coef * var + constant`; `mu_value` is `μ` in a valuation pass.
    fn hull_copies(
        &mut self,
        cols: &[(usize, f64, f64)],
        name: &str,
        (var, coef): (usize, f64),
        constant: f64,
        mu_value: f64,
        unscaled: usize,
    ) -> Vec<usize> {
        let mut out = Vec::with_capacity(cols.len());
        for (j, &(v, lo, hi)) in cols.iter().enumerate() {
            let val = mu_value * self.value_of(v);
            let c = self.var(
                format!("{name}.x{j}"),
                VarKind::Continuous,
                lo.min(0.0),
                hi.max(0.0),
                val,
            );
            if j < unscaled {
                out.push(c);
                continue;
            }
            // c - lo * mu >= 0 and c - hi * mu <= 0.
            self.prob.add_ge(
                format!("{name}.lo{j}"),
                vec![(c, 1.0), (var, -lo * coef)],
                lo * constant,
            );
            self.prob.add_le(
                format!("{name}.hi{j}"),
                vec![(c, 1.0), (var, -hi * coef)],
                hi * constant,
            );
            out.push(c);
        }
        out
    }
}
