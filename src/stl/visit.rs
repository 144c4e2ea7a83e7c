//! The formula visitor: every walk over a [`Formula`] tree is one of these.
//!
//! * [`Formula::children`]: the direct subformulas, left to right.
//! * [`Formula::fold`]: a post-order fold (each node sees its children's results), used
//!   for `len(φ)`, depth, size and the "no temporal operator" test.
//! * [`Formula::predicates`] / [`Formula::predicates_mut`]: the atoms π and ¬π in
//!   left-to-right order, each with its sign, for reading or rewriting predicates (risk
//!   bounds, tightening margins, numerical back-off).
//!
//! All of them use an explicit work list instead of recursion, so they are safe on a tree
//! of any depth (a JSON AST or a programmatically built formula is not bounded by the
//! parser's [`super::ParseOptions::max_depth`]).

use super::ast::{Formula, Predicate};

/// One entry of the fold's work list.
enum Visit<'a> {
    /// Schedule the node's children, then the node itself.
    Enter(&'a Formula),
    /// The node's `children` results are the last values on the value stack.
    Exit(&'a Formula, usize),
}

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

    /// Post-order fold: `visit(node, results of its children, left to right)`, bottom up,
    /// without recursion.
    ///
    /// ```
    /// use riskstl::stl::{parse, Formula, ParseOptions};
    /// let spec = parse("G[0,1] (x >= 0 & y >= 0)", &ParseOptions::default()).unwrap();
    /// let leaves = spec.formula.fold(|f: &Formula, kids: Vec<usize>| {
    ///     if kids.is_empty() { 1 } else { kids.iter().sum() }
    /// });
    /// assert_eq!(leaves, 2);
    /// ```
    pub fn fold<T>(&self, mut visit: impl FnMut(&Formula, Vec<T>) -> T) -> T {
        let mut work = vec![Visit::Enter(self)];
        let mut values: Vec<T> = Vec::new();
        while let Some(step) = work.pop() {
            match step {
                Visit::Enter(f) => {
                    let children = f.children();
                    work.push(Visit::Exit(f, children.len()));
                    work.extend(children.into_iter().rev().map(Visit::Enter));
                }
                Visit::Exit(f, n) => {
                    // the n children pushed their values since this node was entered
                    let args = values.split_off(values.len() - n);
                    values.push(visit(f, args));
                }
            }
        }
        debug_assert_eq!(values.len(), 1);
        values
            .pop()
            .unwrap_or_else(|| unreachable!("the root leaves exactly one value"))
    }

    /// Nesting depth: 1 for a leaf, 1 + the deepest child otherwise.
    ///
    /// ```
    /// use riskstl::stl::{parse, ParseOptions};
    /// let spec = parse("G[0,1] (x >= 0 & !(y >= 0))", &ParseOptions::default()).unwrap();
    /// assert_eq!(spec.formula.depth(), 3);
    /// ```
    pub fn depth(&self) -> usize {
        self.fold(|_, kids: Vec<usize>| 1 + kids.into_iter().max().unwrap_or(0))
    }

    /// Number of nodes.
    pub fn size(&self) -> usize {
        self.fold(|_, kids: Vec<usize>| 1 + kids.into_iter().sum::<usize>())
    }

    /// Whether no node is a temporal operator (U, R, F, G): a *state formula*, whose
    /// truth at step `t` depends on `x_t` only.
    ///
    /// ```
    /// use riskstl::stl::{parse, ParseOptions};
    /// let f = |s| parse(s, &ParseOptions::default()).unwrap().formula;
    /// assert!(f("x >= 0 | !(y <= 1)").is_state_formula());
    /// assert!(!f("x >= 0 & F[0,1] y >= 0").is_state_formula());
    /// ```
    pub fn is_state_formula(&self) -> bool {
        let mut stack = vec![self];
        while let Some(f) = stack.pop() {
            match f {
                Formula::Until(..)
                | Formula::Release(..)
                | Formula::Eventually(..)
                | Formula::Always(..) => return false,
                _ => stack.extend(f.children()),
            }
        }
        true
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

    /// All predicates for rewriting, in left-to-right order, each with `true` when it
    /// sits under a `NotPred`.
    ///
    /// ```
    /// use riskstl::stl::{parse, ParseOptions};
    /// let mut f = parse("x >= 0 & !(x >= 1)", &ParseOptions::default()).unwrap().formula.nnf();
    /// for (p, negated) in f.predicates_mut() {
    ///     p.margin = vec![if negated { -0.5 } else { 0.5 }];
    /// }
    /// let margins: Vec<f64> = f.predicates().iter().map(|(p, _)| p.margin[0]).collect();
    /// assert_eq!(margins, [0.5, -0.5]);
    /// ```
    pub fn predicates_mut(&mut self) -> Vec<(&mut Predicate, bool)> {
        let mut out = Vec::new();
        let mut stack = vec![self];
        while let Some(f) = stack.pop() {
            match f {
                Formula::True | Formula::False => {}
                Formula::Pred(p) => out.push((p, false)),
                Formula::NotPred(p) => out.push((p, true)),
                Formula::Not(g) | Formula::Eventually(_, g) | Formula::Always(_, g) => {
                    stack.push(g)
                }
                Formula::And(fs) | Formula::Or(fs) => stack.extend(fs.iter_mut().rev()),
                Formula::Implies(a, b) | Formula::Until(_, a, b) | Formula::Release(_, a, b) => {
                    stack.push(b);
                    stack.push(a);
                }
            }
        }
        out
    }

    /// Apply `visit` to every predicate (e.g. to set tightening margins).
    pub fn for_each_predicate_mut(&mut self, mut visit: impl FnMut(&mut Predicate)) {
        for (p, _) in self.predicates_mut() {
            visit(p);
        }
    }

    /// One more than the largest variable index used, i.e. the state dimension the
    /// formula needs (0 if it uses no variable).
    pub fn variable_count(&self) -> usize {
        self.predicates()
            .iter()
            .flat_map(|(p, _)| p.coeffs.iter().map(|&(i, _)| i.saturating_add(1)))
            .max()
            .unwrap_or(0)
    }
}
