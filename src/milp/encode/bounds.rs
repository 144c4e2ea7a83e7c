//! Interval arithmetic for the encoder: per-step state boxes and robustness bounds.
//!
//! The state box at step `t` is the exact observed state for `t <= t0`; for `t > t0`
//! it is the reachable-set interval `A_{t-1} [x_{t-1}] + B_{t-1} [u] + w̄` (interval
//! matrix-vector products from the fixed `x_{t0}` through the dynamics of
//! eq. (x_det_sys) with the input box) intersected with the state bounds. A predicate
//! value `a·x_t + b - margin(t)` then lies in `Σ_i a_i [x_{t,i}] + b - margin(t)`, and
//! the robustness `ρ(φ, t)` of any formula lies in the interval obtained by pushing
//! these through the min/max structure of the robustness semantics. Those intervals
//! give every big-M (`M = r̄ - ρ_lo`) and decide subformulas that are constant.

use crate::milp::model::FEAS_TOL;
use crate::stl::{Formula, Predicate};
use std::collections::HashMap;

/// A closed interval `(lo, hi)`; bounds may be infinite.
pub(crate) type Iv = (f64, f64);

/// `Σ_j m_j [x_j]` for one matrix row `m` (zero entries skipped, so `0 * inf` never
/// occurs).
fn dot_interval(row: impl Iterator<Item = f64>, x: &[Iv]) -> Iv {
    let (mut lo, mut hi) = (0.0, 0.0);
    for (m, &(xl, xh)) in row.zip(x) {
        if m > 0.0 {
            lo += m * xl;
            hi += m * xh;
        } else if m < 0.0 {
            lo += m * xh;
            hi += m * xl;
        }
    }
    (lo, hi)
}

/// One step of the reachable-set interval propagation, intersected with `state_box`.
///
/// Returns the box and whether the intersection was empty (then the box is the
/// reachable interval alone, and the program is infeasible). An intersection empty by
/// at most [`FEAS_TOL`] (a reachable point a rounding error outside a bound, e.g.
/// `px = 0 - 3e-37` against `px >= 0`) is not empty: the box is the hull of both
/// ends, which the solver accepts at its tolerance (docs/milp.md, "Tolerance policy").
pub(crate) fn propagate(
    a: &nalgebra::DMatrix<f64>,
    b: &nalgebra::DMatrix<f64>,
    prev: &[Iv],
    input_box: &[Iv],
    offset: Option<&[f64]>,
    state_box: &[Iv],
) -> (Vec<Iv>, bool) {
    let mut empty = false;
    let next = (0..a.nrows())
        .map(|i| {
            let ax = dot_interval(a.row(i).iter().copied(), prev);
            let bu = dot_interval(b.row(i).iter().copied(), input_box);
            let w = offset.and_then(|o| o.get(i)).copied().unwrap_or(0.0);
            let (rl, rh) = (ax.0 + bu.0 + w, ax.1 + bu.1 + w);
            let (sl, sh) = state_box
                .get(i)
                .copied()
                .unwrap_or((f64::NEG_INFINITY, f64::INFINITY));
            let (l, h) = (rl.max(sl), rh.min(sh));
            if l <= h {
                (l, h)
            } else if l - h <= FEAS_TOL {
                (h, l)
            } else {
                empty = true;
                (rl, rh)
            }
        })
        .collect();
    (next, empty)
}

/// Interval of `alpha(x_t) - margin(t)` over the box `x` (evaluated in the same order
/// as [`Predicate::value`], so a point box gives exactly the same number).
pub(crate) fn predicate_interval(p: &Predicate, x: &[Iv], t: usize) -> Iv {
    let (mut lo, mut hi) = (p.constant, p.constant);
    for &(i, c) in &p.coeffs {
        let (xl, xh) = x
            .get(i)
            .copied()
            .unwrap_or((f64::NEG_INFINITY, f64::INFINITY));
        if c > 0.0 {
            lo += c * xl;
            hi += c * xh;
        } else if c < 0.0 {
            lo += c * xh;
            hi += c * xl;
        }
    }
    let m = p.margin_at(t);
    (lo - m, hi - m)
}

fn min_iv(a: Iv, b: Iv) -> Iv {
    (a.0.min(b.0), a.1.min(b.1))
}

fn max_iv(a: Iv, b: Iv) -> Iv {
    (a.0.max(b.0), a.1.max(b.1))
}

const TOP: Iv = (f64::INFINITY, f64::INFINITY);
const BOTTOM: Iv = (f64::NEG_INFINITY, f64::NEG_INFINITY);

/// Memoised robustness intervals `ρ(φ, t) ∈ [lo, hi]` over given per-step boxes.
///
/// With point boxes (a concrete trace) this is the robustness value itself, with the
/// paper's semantics: `ρ(π) = α - margin`, `ρ(¬π) = -(α - margin)`, `∧ = min`,
/// `∨ = max`, `ρ(φ U[a,b] ψ, t) = max_{t'∈[t+a,t+b]} min(ρ(ψ,t'), min_{t''∈[t,t']} ρ(φ,t''))`
/// and `R` its dual. Callers guarantee that the formula was validated (NNF, indices in
/// range, depth bounded) and that every step visited has a box.
pub(crate) struct RhoBounds {
    pub(crate) boxes: Vec<Vec<Iv>>,
    memo: HashMap<(usize, usize), Iv>,
}

impl RhoBounds {
    /// Over the given boxes (`boxes[t]` for every step `t`).
    pub(crate) fn new(boxes: Vec<Vec<Iv>>) -> Self {
        RhoBounds {
            boxes,
            memo: HashMap::new(),
        }
    }

    fn pred(&self, p: &Predicate, t: usize) -> Iv {
        match self.boxes.get(t) {
            Some(b) => predicate_interval(p, b, t),
            None => (f64::NEG_INFINITY, f64::INFINITY),
        }
    }

    /// The interval of `ρ(f, t)`.
    pub(crate) fn get(&mut self, f: &Formula, t: usize) -> Iv {
        let key = (f as *const Formula as usize, t);
        if let Some(&v) = self.memo.get(&key) {
            return v;
        }
        let v = self.compute(f, t);
        self.memo.insert(key, v);
        v
    }

    fn compute(&mut self, f: &Formula, t: usize) -> Iv {
        match f {
            Formula::True => TOP,
            Formula::False => BOTTOM,
            Formula::Pred(p) => self.pred(p, t),
            Formula::NotPred(p) => {
                let (l, h) = self.pred(p, t);
                (-h, -l)
            }
            Formula::And(cs) => cs.iter().fold(TOP, |acc, c| min_iv(acc, self.get(c, t))),
            Formula::Or(cs) => cs.iter().fold(BOTTOM, |acc, c| max_iv(acc, self.get(c, t))),
            Formula::Always(iv, c) => {
                (t + iv.a..=t + iv.b).fold(TOP, |acc, s| min_iv(acc, self.get(c, s)))
            }
            Formula::Eventually(iv, c) => {
                (t + iv.a..=t + iv.b).fold(BOTTOM, |acc, s| max_iv(acc, self.get(c, s)))
            }
            Formula::Until(iv, l, r) => {
                let mut prefix = TOP;
                let mut out = BOTTOM;
                for s in t..=t + iv.b {
                    prefix = min_iv(prefix, self.get(l, s));
                    if s >= t + iv.a {
                        out = max_iv(out, min_iv(self.get(r, s), prefix));
                    }
                }
                out
            }
            Formula::Release(iv, l, r) => {
                let mut prefix = BOTTOM;
                let mut out = TOP;
                for s in t..=t + iv.b {
                    prefix = max_iv(prefix, self.get(l, s));
                    if s >= t + iv.a {
                        out = min_iv(out, max_iv(self.get(r, s), prefix));
                    }
                }
                out
            }
            // Rejected by validation; the widest interval keeps this total.
            Formula::Not(_) | Formula::Implies(_, _) => (f64::NEG_INFINITY, f64::INFINITY),
        }
    }
}
