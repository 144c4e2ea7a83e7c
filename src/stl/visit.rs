//! Stack-free traversals of a [`Formula`]: children, depth, size and the predicates.
//!
//! These use an explicit work list instead of recursion, so they are safe on any tree
//! (the recursive printer, NNF and evaluator rely on the depth bound the parser enforces,
//! see [`super::ParseOptions::max_depth`]).

use super::ast::{Formula, Predicate};

impl Formula {
    /// The direct subformulas, left to right.
    pub fn children(&self) -> Vec<&Formula> {
        match self {
            Formula::True | Formula::False | Formula::Pred(_) | Formula::NotPred(_) => vec![],
            Formula::Not(f) | Formula::Eventually(_, f) | Formula::Always(_, f) => vec![f],
            Formula::And(fs) | Formula::Or(fs) => fs.iter().collect(),
            Formula::Implies(a, b) | Formula::Until(_, a, b) | Formula::Release(_, a, b) => {
                vec![a, b]
            }
        }
    }

    /// Nesting depth: 1 for a leaf, 1 + the deepest child otherwise.
    ///
    /// ```
    /// use riskstl::stl::{parse, ParseOptions};
    /// let spec = parse("G[0,1] (x >= 0 & !(y >= 0))", &ParseOptions::default()).unwrap();
    /// assert_eq!(spec.formula.depth(), 3);
    /// ```
    pub fn depth(&self) -> usize {
        let mut best = 0;
        let mut stack = vec![(self, 1usize)];
        while let Some((f, d)) = stack.pop() {
            best = best.max(d);
            stack.extend(f.children().into_iter().map(|c| (c, d + 1)));
        }
        best
    }

    /// Number of nodes.
    pub fn size(&self) -> usize {
        let mut n = 0;
        let mut stack = vec![self];
        while let Some(f) = stack.pop() {
            n += 1;
            stack.extend(f.children());
        }
        n
    }

    /// All predicates (of `Pred` and `NotPred` nodes) in left-to-right order, each with
    /// `true` when it sits under a `NotPred`.
    pub fn predicates(&self) -> Vec<(&Predicate, bool)> {
        let mut out = Vec::new();
        let mut stack = vec![self];
        while let Some(f) = stack.pop() {
            match f {
                Formula::Pred(p) => out.push((p, false)),
                Formula::NotPred(p) => out.push((p, true)),
                _ => stack.extend(f.children().into_iter().rev()),
            }
        }
        out
    }

    /// Apply `visit` to every predicate (e.g. to set tightening margins).
    pub fn for_each_predicate_mut(&mut self, mut visit: impl FnMut(&mut Predicate)) {
        let mut stack = vec![self];
        while let Some(f) = stack.pop() {
            match f {
                Formula::True | Formula::False => {}
                Formula::Pred(p) | Formula::NotPred(p) => visit(p),
                Formula::Not(g) | Formula::Eventually(_, g) | Formula::Always(_, g) => {
                    stack.push(g)
                }
                Formula::And(fs) | Formula::Or(fs) => stack.extend(fs.iter_mut()),
                Formula::Implies(a, b) | Formula::Until(_, a, b) | Formula::Release(_, a, b) => {
                    stack.push(a);
                    stack.push(b);
                }
            }
        }
    }

    /// One more than the largest variable index used, i.e. the state dimension the
    /// formula needs (0 if it uses no variable).
    pub fn variable_count(&self) -> usize {
        self.predicates()
            .iter()
            .flat_map(|(p, _)| p.coeffs.iter().map(|&(i, _)| i + 1))
            .max()
            .unwrap_or(0)
    }
}
