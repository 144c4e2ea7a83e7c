//! The STL abstract syntax used by every later stage.
//!
//! `Formula` is the semantic tree of the paper's grammar (eq. stl_grammar) plus the
//! derived operators (negation of any formula, implication, eventually, always) that the
//! parser accepts. Intervals are in *steps* of the sampling period `dt` (the parser maps
//! time units to steps). Predicates are affine: alpha(x) = a^T x + b >= 0 (the paper's pi),
//! with an optional per-step tightening margin (Definition 2): the predicate that is
//! actually checked at step t is alpha(x_t) - margin(t) >= 0.
//!
//! The tree is span-free so that `parse(print(f)) == f` can be compared structurally; the
//! parser keeps spans in its own parse tree and in errors.

use serde::{Deserialize, Serialize};

/// A byte range `[start, end)` in the source text.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash, Serialize, Deserialize)]
pub struct Span {
    /// First byte.
    pub start: usize,
    /// One past the last byte.
    pub end: usize,
}

impl Span {
    /// A span from `start` to `end`.
    pub fn new(start: usize, end: usize) -> Self {
        Span { start, end }
    }
}

/// A closed interval `[a, b]` of steps, `a <= b`.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Serialize, Deserialize)]
pub struct Interval {
    /// Lower end in steps.
    pub a: usize,
    /// Upper end in steps.
    pub b: usize,
}

/// An affine predicate `alpha(x) = sum_i coeffs[i].1 * x[coeffs[i].0] + constant >= 0`.
///
/// Variable indices refer to [`Spec::variables`] (and so to the columns of a
/// [`crate::stl::Trace`] built in that order). `coeffs` is sorted by index with no zero
/// coefficients and no repeated index.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Predicate {
    /// Sparse coefficient vector `a`.
    pub coeffs: Vec<(usize, f64)>,
    /// Constant `b`.
    pub constant: f64,
    /// Tightening margin per absolute step: the predicate checked at step `t` is
    /// `alpha(x_t) - margin[t] >= 0`; past the end the last entry holds; empty means 0.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub margin: Vec<f64>,
    /// Risk bound delta that applies to this predicate (from a `[delta = ..]` annotation
    /// on the enclosing definition), if any.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub delta: Option<f64>,
    /// Name of the innermost named definition the predicate came from, if any.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub origin: Option<String>,
}

impl Predicate {
    /// `alpha(x)` for a state slice `x` indexed like [`Spec::variables`] (no margin).
    pub fn alpha(&self, x: &[f64]) -> f64 {
        self.coeffs
            .iter()
            .fold(self.constant, |acc, &(i, c)| acc + c * x[i])
    }

    /// The margin in force at absolute step `t`.
    pub fn margin_at(&self, t: usize) -> f64 {
        match self.margin.len() {
            0 => 0.0,
            n => self.margin[t.min(n - 1)],
        }
    }

    /// `alpha(x_t) - margin(t)`: the value whose sign decides the (tightened) predicate.
    pub fn value(&self, x: &[f64], t: usize) -> f64 {
        self.alpha(x) - self.margin_at(t)
    }

    /// The dense coefficient vector `a` of length `n`.
    pub fn dense(&self, n: usize) -> Vec<f64> {
        let mut a = vec![0.0; n];
        for &(i, c) in &self.coeffs {
            if i < n {
                a[i] = c;
            }
        }
        a
    }
}

/// An STL formula. Conjunction and disjunction are n-ary (a chain `a | b | c` is one
/// `Or` with three children; parentheses keep nesting).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub enum Formula {
    /// ⊤
    True,
    /// ⊥
    False,
    /// pi = { alpha(x) >= 0 }
    Pred(Predicate),
    /// ¬pi, kept as its own node in negation normal form: its risk is rho(alpha(X)).
    NotPred(Predicate),
    /// Negation of an arbitrary formula (removed by NNF).
    Not(Box<Formula>),
    /// Conjunction.
    And(Vec<Formula>),
    /// Disjunction.
    Or(Vec<Formula>),
    /// Implication `lhs -> rhs` (removed by NNF).
    Implies(Box<Formula>, Box<Formula>),
    /// `lhs U[a,b] rhs`
    Until(Interval, Box<Formula>, Box<Formula>),
    /// `lhs R[a,b] rhs`
    Release(Interval, Box<Formula>, Box<Formula>),
    /// `F[a,b] f` = `⊤ U[a,b] f`
    Eventually(Interval, Box<Formula>),
    /// `G[a,b] f` = `⊥ R[a,b] f`
    Always(Interval, Box<Formula>),
}

/// A named definition `let name [delta = d] = body;`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Definition {
    /// The name as written.
    pub name: String,
    /// Its body with earlier definitions inlined.
    pub formula: Formula,
    /// Risk bound annotation, if given.
    pub delta: Option<f64>,
}

/// A parsed specification: variables, named definitions and the main formula (with all
/// definitions inlined).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Spec {
    /// State variable names; predicate indices refer to this list.
    pub variables: Vec<String>,
    /// The named definitions in source order.
    pub definitions: Vec<Definition>,
    /// The main formula.
    pub formula: Formula,
    /// The sampling period used to map interval endpoints to steps.
    pub dt: f64,
}
