//! The formula encoding (after Raman et al. 2014, with stlpy's "fewer binaries").
//!
//! Every constraint has the form "`z = 1` ⇒ `r <= ρ(φ, t)`" for an indicator
//! `z ∈ [0, 1]` (the constant 1 at the top level) and the target `r` (the constant 0 in
//! satisfy mode, so `r <= ρ` is `(ξ, t) ⊨ φ` with ¬π read as `α - margin <= 0`; the
//! robustness variable in robustness mode). Because the formula is in NNF, ρ is
//! monotone in its leaves and one implication direction is enough:
//! - leaf `ℓ = ±(a·x_t + b - margin(t))`: `r - ℓ <= M (1 - z)` with `M = r̄ - ℓ_lo`
//!   from the interval bounds (a plain row when `z ≡ 1`; [`MilpError::MissingBound`]
//!   when `M` is needed and infinite);
//! - `∧`, `G`: the children under the same `z` (no variable at all);
//! - `∨`, `F`: binaries `b_k` with `Σ b_k = z`, child `k` under `b_k`;
//! - `φ U[a,b] ψ` at `t` (∃t' ∈ [t+a, t+b]: ψ(t') ∧ ∀t'' ∈ [t, t']: φ(t'')): binaries
//!   `b_{t'}` with `Σ b_{t'} = z`, ψ(t') under `b_{t'}`, φ(t'') under
//!   `y_{t''} >= Σ_{t' >= t''} b_{t'}` (`z` itself when every `t'` covers `t''`);
//! - `φ R[a,b] ψ` (∀t': ψ(t') ∨ ∃t'' ∈ [t, t']: φ(t'')): binaries `e_{t''}` with
//!   `Σ e <= z` marking the first φ, and ψ(t') under `w_{t'} >= z - Σ_{t'' <= t'} e_{t''}`.
//!
//! Subformulas whose robustness interval lies above `r̄ - FEAS_TOL` are dropped (always
//! hold) and those below `r_lo - FEAS_TOL` force their indicator to 0 (never hold);
//! predicates at the fixed steps `t <= t0` are exactly such constants, so they never
//! cost a binary. A value within [`FEAS_TOL`] of the threshold counts as holding: it is
//! where a plan accepted at the solver's tolerance put it (docs/milp.md, "Tolerance
//! policy"). Every big-M gets `FEAS_TOL` of room beyond its interval for the same
//! reason. A disjunction with a single remaining candidate takes its parent's indicator.

use super::builder::{Encoder, Ind};
use super::DisjunctionEncoding;
use crate::milp::model::{is_inf, MilpError, VarKind, FEAS_TOL};
use crate::stl::{Formula, Predicate};

/// A leaf `sign * (a·x_t + b - margin(t))` as a sparse affine expression over the
/// program's variables (constant at fixed steps).
pub(crate) struct Leaf {
    /// `(variable, coefficient)` terms.
    pub terms: Vec<(usize, f64)>,
    /// Constant.
    pub constant: f64,
}

impl Encoder<'_> {
    /// The affine leaf of predicate `p` at step `t`, negated when `negated`.
    pub(crate) fn leaf_of(&self, p: &Predicate, t: usize, negated: bool) -> Leaf {
        let s = if negated { -1.0 } else { 1.0 };
        if t <= self.t0 {
            return Leaf {
                terms: Vec::new(),
                constant: s * p.value(&self.p.past[t], t),
            };
        }
        Leaf {
            terms: p
                .coeffs
                .iter()
                .map(|&(i, c)| (self.state_vars[t][i], s * c))
                .collect(),
            constant: s * (p.constant - p.margin_at(t)),
        }
    }

    /// Force `ind` to 0 (the guarded constraint can never hold).
    pub(crate) fn forbid(&mut self, ind: Ind) {
        match ind.var {
            Some(z) => self.prob.vars[z].upper = self.prob.vars[z].lower.min(0.0),
            None => self.mark_infeasible("specification cannot hold"),
        }
    }

    /// `ind = 1 ⇒ r <= f(t)`.
    pub(crate) fn imply(&mut self, f: &Formula, t: usize, ind: Ind) -> Result<(), MilpError> {
        let (lo, hi) = self.rho_bounds(f, t);
        if lo >= self.r.hi - FEAS_TOL {
            return Ok(());
        }
        if hi < self.r.lo - FEAS_TOL || matches!(f, Formula::False) {
            self.forbid(ind);
            return Ok(());
        }
        match f {
            Formula::True | Formula::False => Ok(()),
            Formula::Pred(p) => self.leaf(p, t, false, ind),
            Formula::NotPred(p) => self.leaf(p, t, true, ind),
            Formula::And(cs) => cs.iter().try_for_each(|c| self.imply(c, t, ind)),
            Formula::Always(iv, c) => (t + iv.a..=t + iv.b).try_for_each(|s| self.imply(c, s, ind)),
            Formula::Or(cs) => {
                let items: Vec<(&Formula, usize)> = cs.iter().map(|c| (c, t)).collect();
                self.choose(&items, ind, "or")
            }
            Formula::Eventually(iv, c) => {
                let items: Vec<(&Formula, usize)> =
                    (t + iv.a..=t + iv.b).map(|s| (&**c, s)).collect();
                self.choose(&items, ind, "ev")
            }
            Formula::Until(iv, l, r) => self.until(l, r, t, t + iv.a, t + iv.b, ind),
            Formula::Release(iv, l, r) => self.release(l, r, t, t + iv.a, t + iv.b, ind),
            Formula::Not(_) | Formula::Implies(_, _) => Err(MilpError::Encoding(
                "formula is not in negation normal form".into(),
            )),
        }
    }

    fn leaf(&mut self, p: &Predicate, t: usize, negated: bool, ind: Ind) -> Result<(), MilpError> {
        let (lo, _) = self.rho_bounds_leaf(p, t, negated);
        let leaf = self.leaf_of(p, t, negated);
        let mut coeffs = leaf.terms;
        if let Some(r) = self.r.var {
            coeffs.push((r, -1.0));
        }
        let name = format!("{}pred[{t}]", if negated { "not" } else { "" });
        match ind.var {
            None => {
                self.prob.add_ge(name, coeffs, -leaf.constant);
            }
            Some(z) => {
                // room of FEAS_TOL: a point interval (a determined state) still leaves
                // the disjunct's row slack at the solver's tolerance
                let big_m = (self.r.hi - lo).max(0.0) + FEAS_TOL;
                if !big_m.is_finite() || is_inf(big_m) {
                    return Err(MilpError::MissingBound(format!(
                        "predicate {} at step {t} under a disjunction needs a \
                         finite bound on its value: give state bounds or input bounds",
                        Formula::Pred(p.clone())
                    )));
                }
                coeffs.push((z, -big_m));
                self.prob.add_ge(name, coeffs, -leaf.constant - big_m);
            }
        }
        Ok(())
    }

    fn rho_bounds_leaf(&mut self, p: &Predicate, t: usize, negated: bool) -> (f64, f64) {
        let b = self
            .bounds
            .boxes
            .get(t)
            .map(|b| super::bounds::predicate_interval(p, b, t));
        let (l, h) = b.unwrap_or((f64::NEG_INFINITY, f64::INFINITY));
        if negated {
            (-h, -l)
        } else {
            (l, h)
        }
    }

    /// A new binary with the given valuation value.
    fn binary(&mut self, name: String, value: bool) -> usize {
        self.var(
            name,
            VarKind::Binary,
            0.0,
            1.0,
            if value { 1.0 } else { 0.0 },
        )
    }

    /// `Σ coeffs = ind` (`op = 0`) or `Σ coeffs <= ind` (`op = 1`).
    fn link(&mut self, name: String, mut coeffs: Vec<(usize, f64)>, ind: Ind, le: bool) {
        let rhs = match ind.var {
            Some(z) => {
                coeffs.push((z, -1.0));
                0.0
            }
            None => 1.0,
        };
        if le {
            self.prob.add_le(name, coeffs, rhs);
        } else {
            self.prob.add_eq(name, coeffs, rhs);
        }
    }

    /// Whether `f(t)` can still hold (its robustness may reach `r`).
    fn possible(&mut self, f: &Formula, t: usize) -> bool {
        let hi = self.rho_bounds(f, t).1;
        hi >= self.r.lo - FEAS_TOL && !matches!(f, Formula::False)
    }

    /// Whether `f(t)` holds on the valuation trace.
    fn holds_on_trace(&mut self, f: &Formula, t: usize) -> bool {
        self.value_rho(f, t) >= self.r.value - FEAS_TOL
    }

    /// `ind = 1 ⇒ ∨_k r <= items_k`.
    fn choose(
        &mut self,
        items: &[(&Formula, usize)],
        ind: Ind,
        tag: &str,
    ) -> Result<(), MilpError> {
        let live: Vec<(&Formula, usize)> = items
            .iter()
            .copied()
            .filter(|&(f, t)| self.possible(f, t))
            .collect();
        match live.len() {
            0 => {
                self.forbid(ind);
                return Ok(());
            }
            1 => return self.imply(live[0].0, live[0].1, ind),
            _ => {}
        }
        let multi_step = live.iter().any(|&(_, t)| t != live[0].1);
        let hull = match self.settings.disjunction {
            DisjunctionEncoding::BigM => false,
            DisjunctionEncoding::ConvexHull => true,
            DisjunctionEncoding::TrajectoryHull => multi_step,
        };
        if hull && self.r.var.is_none() && self.try_hull(&live, ind, tag)? {
            return Ok(());
        }
        let chosen = self.first_true(&live, ind);
        let mut sum = Vec::with_capacity(live.len());
        for (k, &(f, t)) in live.iter().enumerate() {
            let b = self.binary(format!("{tag}[{t}]#{k}"), chosen == Some(k));
            sum.push((b, 1.0));
            self.imply(
                f,
                t,
                Ind {
                    var: Some(b),
                    value: if chosen == Some(k) { 1.0 } else { 0.0 },
                },
            )?;
        }
        self.link(format!("{tag}-choose"), sum, ind, false);
        Ok(())
    }

    /// The first item holding on the valuation trace (when `ind` is 1 in the valuation).
    pub(crate) fn first_true(&mut self, live: &[(&Formula, usize)], ind: Ind) -> Option<usize> {
        if !self.valuing() || ind.value < 0.5 {
            return None;
        }
        (0..live.len())
            .find(|&k| self.holds_on_trace(live[k].0, live[k].1))
            .or(Some(0))
    }

    fn until(
        &mut self,
        phi: &Formula,
        psi: &Formula,
        t: usize,
        a: usize,
        b: usize,
        ind: Ind,
    ) -> Result<(), MilpError> {
        // φ must hold on [t, t']: candidates stop at the first step where φ cannot hold.
        let stop = (t..=b).find(|&s| !self.possible(phi, s)).unwrap_or(b + 1);
        let cands: Vec<usize> = (a..=b)
            .filter(|&s| s < stop && self.possible(psi, s))
            .collect();
        let Some(&last) = cands.last() else {
            self.forbid(ind);
            return Ok(());
        };
        if cands.len() == 1 {
            self.imply(psi, last, ind)?;
            return (t..=last).try_for_each(|s| self.imply(phi, s, ind));
        }
        let chosen = if self.valuing() && ind.value > 0.5 {
            let mut found = None;
            for (k, &s) in cands.iter().enumerate() {
                let prefix_ok = (t..=s).all(|q| self.holds_on_trace(phi, q));
                if prefix_ok && self.holds_on_trace(psi, s) {
                    found = Some(k);
                    break;
                }
            }
            found.or(Some(0))
        } else {
            None
        };
        let mut bs = Vec::with_capacity(cands.len());
        for (k, &s) in cands.iter().enumerate() {
            let on = chosen == Some(k);
            let bv = self.binary(format!("until[{t}]@{s}"), on);
            bs.push((bv, on));
            self.imply(
                psi,
                s,
                Ind {
                    var: Some(bv),
                    value: if on { 1.0 } else { 0.0 },
                },
            )?;
        }
        self.link(
            format!("until[{t}]-choose"),
            bs.iter().map(|&(v, _)| (v, 1.0)).collect(),
            ind,
            false,
        );
        for q in t..=last {
            let cover: Vec<(usize, bool)> = cands
                .iter()
                .zip(&bs)
                .filter(|(&s, _)| s >= q)
                .map(|(_, &b)| b)
                .collect();
            let sub = if cover.len() == cands.len() {
                ind
            } else if let [(v, on)] = cover[..] {
                Ind {
                    var: Some(v),
                    value: if on { 1.0 } else { 0.0 },
                }
            } else {
                let on = cover.iter().any(|&(_, on)| on);
                let y = self.var(
                    format!("until[{t}]:lhs@{q}"),
                    VarKind::Continuous,
                    0.0,
                    1.0,
                    if on { 1.0 } else { 0.0 },
                );
                let mut coeffs = vec![(y, 1.0)];
                coeffs.extend(cover.iter().map(|&(v, _)| (v, -1.0)));
                self.prob.add_ge(format!("until[{t}]:lhs@{q}"), coeffs, 0.0);
                Ind {
                    var: Some(y),
                    value: if on { 1.0 } else { 0.0 },
                }
            };
            self.imply(phi, q, sub)?;
        }
        Ok(())
    }

    fn release(
        &mut self,
        phi: &Formula,
        psi: &Formula,
        t: usize,
        a: usize,
        b: usize,
        ind: Ind,
    ) -> Result<(), MilpError> {
        let e_steps: Vec<usize> = (t..=b).filter(|&s| self.possible(phi, s)).collect();
        // The valuation marks the first step where φ holds.
        let first = if self.valuing() && ind.value > 0.5 {
            e_steps
                .iter()
                .copied()
                .find(|&s| self.holds_on_trace(phi, s))
        } else {
            None
        };
        let mut es: Vec<(usize, usize)> = Vec::with_capacity(e_steps.len());
        for &s in &e_steps {
            let on = first == Some(s);
            let e = self.binary(format!("release[{t}]:lhs@{s}"), on);
            es.push((s, e));
            self.imply(
                phi,
                s,
                Ind {
                    var: Some(e),
                    value: if on { 1.0 } else { 0.0 },
                },
            )?;
        }
        if !es.is_empty() {
            self.link(
                format!("release[{t}]-first"),
                es.iter().map(|&(_, e)| (e, 1.0)).collect(),
                ind,
                true,
            );
        }
        for s in a..=b {
            if self.rho_bounds(psi, s).0 >= self.r.hi - FEAS_TOL {
                continue;
            }
            let prefix: Vec<usize> = es
                .iter()
                .filter(|&&(q, _)| q <= s)
                .map(|&(_, e)| e)
                .collect();
            let sub = if prefix.is_empty() {
                ind
            } else {
                let covered = first.is_some_and(|q| q <= s);
                let val = if ind.value > 0.5 && !covered {
                    1.0
                } else {
                    0.0
                };
                let w = self.var(
                    format!("release[{t}]:rhs@{s}"),
                    VarKind::Continuous,
                    0.0,
                    1.0,
                    val,
                );
                let mut coeffs = vec![(w, 1.0)];
                coeffs.extend(prefix.iter().map(|&e| (e, 1.0)));
                let rhs = match ind.var {
                    Some(z) => {
                        coeffs.push((z, -1.0));
                        0.0
                    }
                    None => 1.0,
                };
                self.prob
                    .add_ge(format!("release[{t}]:rhs@{s}"), coeffs, rhs);
                Ind {
                    var: Some(w),
                    value: val,
                }
            };
            self.imply(psi, s, sub)?;
        }
        Ok(())
    }
}
