//! Negation normal form and `len(φ)` (Section III of the paper).
//!
//! NNF pushes negations down to the predicates using the dualities of the grammar
//! (eq. stl_grammar): `¬(a ∧ b) = ¬a ∨ ¬b`, `¬(a U[a,b] b) = ¬a R[a,b] ¬b` and back,
//! `¬F = G¬`, `¬G = F¬`, `¬⊤ = ⊥`, and rewrites `a → b` as `¬a ∨ b`. A negated predicate
//! stays a [`Formula::NotPred`] node (its risk is `ρ(α(X))`, not `ρ(−α(X))`, Definition
//! STL Risk Semantics); predicates keep their `delta`, `origin` and `margin`.
//!
//! `len(φ)`: 0 for `⊤`, `π`, `¬π`; the maximum over the operands for `∧`, `∨`; `b` plus
//! the maximum over the operands for `U[a,b]` and `R[a,b]` (and so for `F = ⊤ U` and
//! `G = ⊥ R`). NNF recurses once per nesting level (parsed formulas are at most
//! [`super::ParseOptions::max_depth`] deep); `len(φ)` is a fold of the stack-free visitor
//! (`super::visit`).

use super::ast::Formula;

impl Formula {
    /// Negation normal form: no `Not` or `Implies` nodes are left.
    ///
    /// ```
    /// use riskstl::stl::{parse, ParseOptions};
    /// let spec = parse("!(G[0,2] x >= 1 -> y >= 0)", &ParseOptions::default()).unwrap();
    /// assert_eq!(spec.formula.nnf().to_string(), "G[0, 2] x[0] - 1 >= 0 & !(x[1] >= 0)");
    /// ```
    pub fn nnf(&self) -> Formula {
        match self {
            Formula::True | Formula::False | Formula::Pred(_) | Formula::NotPred(_) => self.clone(),
            Formula::Not(f) => f.negated_nnf(),
            Formula::And(v) => Formula::And(v.iter().map(Formula::nnf).collect()),
            Formula::Or(v) => Formula::Or(v.iter().map(Formula::nnf).collect()),
            Formula::Implies(a, b) => Formula::Or(vec![a.negated_nnf(), b.nnf()]),
            Formula::Until(iv, a, b) => Formula::Until(*iv, bx(a.nnf()), bx(b.nnf())),
            Formula::Release(iv, a, b) => Formula::Release(*iv, bx(a.nnf()), bx(b.nnf())),
            Formula::Eventually(iv, f) => Formula::Eventually(*iv, bx(f.nnf())),
            Formula::Always(iv, f) => Formula::Always(*iv, bx(f.nnf())),
        }
    }

    /// The NNF of `¬self`.
    fn negated_nnf(&self) -> Formula {
        match self {
            Formula::True => Formula::False,
            Formula::False => Formula::True,
            Formula::Pred(p) => Formula::NotPred(p.clone()),
            Formula::NotPred(p) => Formula::Pred(p.clone()),
            Formula::Not(f) => f.nnf(),
            Formula::And(v) => Formula::Or(v.iter().map(Formula::negated_nnf).collect()),
            Formula::Or(v) => Formula::And(v.iter().map(Formula::negated_nnf).collect()),
            Formula::Implies(a, b) => Formula::And(vec![a.nnf(), b.negated_nnf()]),
            Formula::Until(iv, a, b) => {
                Formula::Release(*iv, bx(a.negated_nnf()), bx(b.negated_nnf()))
            }
            Formula::Release(iv, a, b) => {
                Formula::Until(*iv, bx(a.negated_nnf()), bx(b.negated_nnf()))
            }
            Formula::Eventually(iv, f) => Formula::Always(*iv, bx(f.negated_nnf())),
            Formula::Always(iv, f) => Formula::Eventually(*iv, bx(f.negated_nnf())),
        }
    }

    /// `len(φ)` of the paper, in steps: the number of steps after `t` the formula looks at.
    /// Saturates at `usize::MAX` instead of overflowing.
    ///
    /// ```
    /// use riskstl::stl::{parse, ParseOptions};
    /// let spec = parse("G[0,3] (x >= 0 U[1,2] F[0,4] y >= 0) | F[0,1] x >= 2",
    ///                  &ParseOptions::default()).unwrap();
    /// assert_eq!(spec.formula.horizon(), 3 + 2 + 4);
    /// ```
    pub fn horizon(&self) -> usize {
        self.fold(|f, kids: Vec<usize>| {
            let longest = kids.into_iter().max().unwrap_or(0);
            match f {
                Formula::Until(iv, ..)
                | Formula::Release(iv, ..)
                | Formula::Eventually(iv, _)
                | Formula::Always(iv, _) => iv.b.saturating_add(longest),
                _ => longest,
            }
        })
    }

    /// Whether the formula is in negation normal form (no `Not`, no `Implies`).
    pub fn is_nnf(&self) -> bool {
        let mut stack = vec![self];
        while let Some(f) = stack.pop() {
            if matches!(f, Formula::Not(_) | Formula::Implies(..)) {
                return false;
            }
            stack.extend(f.children());
        }
        true
    }
}

fn bx(f: Formula) -> Box<Formula> {
    Box::new(f)
}
