//! The linear arithmetic inside predicates: affine expressions over the state
//! variables, comparisons normalised to `alpha(x) = a^T x + b >= 0`, variable resolution
//! (named, or positional `x[i]`) and the `margin[..]` suffix.

use super::ast::{Formula, Span};
use super::expr::{join, Item, Val};
use super::lex::Tok;
use super::parse::{PResult, Parser};
use super::parse_error::ParseErrorKind;

/// A linear expression `sum coeffs + constant`, coefficients sorted by index, no zeros.
#[derive(Clone, Debug, PartialEq)]
pub(crate) struct Lin {
    pub coeffs: Vec<(usize, f64)>,
    pub constant: f64,
}

impl Lin {
    pub(crate) fn constant(c: f64) -> Self {
        Lin {
            coeffs: Vec::new(),
            constant: c,
        }
    }

    /// `self + sign * other`.
    pub(crate) fn add(mut self, other: &Lin, sign: f64) -> Lin {
        for &(i, c) in &other.coeffs {
            match self.coeffs.binary_search_by_key(&i, |&(j, _)| j) {
                Ok(k) => self.coeffs[k].1 += sign * c,
                Err(k) => self.coeffs.insert(k, (i, sign * c)),
            }
        }
        self.coeffs.retain(|&(_, c)| c != 0.0);
        self.constant += sign * other.constant;
        self
    }

    pub(crate) fn scale(mut self, s: f64) -> Lin {
        for c in &mut self.coeffs {
            c.1 *= s;
        }
        self.coeffs.retain(|&(_, c)| c != 0.0);
        self.constant *= s;
        self
    }

    fn is_finite(&self) -> bool {
        self.constant.is_finite() && self.coeffs.iter().all(|c| c.1.is_finite())
    }
}

impl Parser<'_> {
    /// `x[i]`: the variable with index `i`.
    pub(crate) fn positional(&mut self, start: Span) -> PResult<Item> {
        self.bump(); // [
        let (v, vs) = self.signed_number("the variable index")?;
        if self.peek().tok != Tok::RBracket {
            return self.unexpected("']' after the variable index", "write x[0], x[1], ...");
        }
        let span = join(start, self.bump().span);
        let bad =
            |p: &Self, msg: String| p.err(ParseErrorKind::BadPositionalVariable, span, msg, "");
        if v < 0.0 || v.fract() != 0.0 || v > 1e6 {
            return bad(
                self,
                format!(
                    "x[{}] needs a small non-negative integer index",
                    super::print::short(v)
                ),
            );
        }
        let i = v as usize;
        let _ = vs;
        if self.fixed_vars {
            if i >= self.vars.len() {
                return bad(
                    self,
                    format!(
                        "x[{i}] is out of range: there are {} variables",
                        self.vars.len()
                    ),
                );
            }
        } else {
            if self.named {
                return bad(self, format!("x[{i}] cannot be mixed with named variables"));
            }
            self.positional = true;
            // No `var_index` entries: a bare name cannot be `x[k]` (brackets are
            // tokens), and named variables are rejected once positional ones appear, so
            // the map is never asked for these names.
            if self.vars.len() <= i {
                self.vars.reserve(i + 1 - self.vars.len());
                for k in self.vars.len()..=i {
                    self.vars.push(format!("x[{k}]"));
                }
            }
        }
        Ok(Item {
            val: Val::Arith(Lin {
                coeffs: vec![(i, 1.0)],
                constant: 0.0,
            }),
            span,
        })
    }

    /// Resolve a bare name as a state variable.
    pub(crate) fn variable(&mut self, name: &str, span: Span) -> PResult<usize> {
        if let Some(&i) = self.var_index.get(name) {
            return Ok(i);
        }
        if self.fixed_vars {
            let known = list_some(&self.vars);
            return self.err(
                ParseErrorKind::UnknownVariable,
                span,
                format!("unknown variable '{name}'"),
                format!("the variables are: {known}"),
            );
        }
        if self.positional {
            return self.err(
                ParseErrorKind::BadPositionalVariable,
                span,
                format!("named variable '{name}' cannot be mixed with positional x[i]"),
                "",
            );
        }
        self.named = true;
        self.var_index.insert(name.to_string(), self.vars.len());
        self.vars.push(name.to_string());
        Ok(self.vars.len() - 1)
    }

    /// Resolve a bare name on the left of an arithmetic operator as a variable now, so
    /// that variables are numbered in order of first appearance.
    pub(crate) fn resolve(&mut self, item: Item) -> PResult<Item> {
        match item.val {
            Val::Name(_) => {
                let span = item.span;
                Ok(Item {
                    val: Val::Arith(self.expect_arith(item)?),
                    span,
                })
            }
            _ => Ok(item),
        }
    }

    /// Convert an item to a linear expression or explain why it is not one.
    pub(crate) fn expect_arith(&mut self, item: Item) -> PResult<Lin> {
        match item.val {
            Val::Arith(l) => Ok(l),
            Val::Name(n) => {
                let i = self.variable(&n, item.span)?;
                Ok(Lin {
                    coeffs: vec![(i, 1.0)],
                    constant: 0.0,
                })
            }
            Val::Bool(_) => self.err(
                ParseErrorKind::ExpectedExpression,
                item.span,
                "expected an arithmetic expression, found a formula",
                "only numbers and variables can be added, multiplied or compared",
            ),
        }
    }

    pub(crate) fn arith(
        &mut self,
        lhs: Item,
        rhs: Item,
        op: impl FnOnce(Lin, Lin) -> Result<Lin, (ParseErrorKind, String)>,
    ) -> PResult<Item> {
        let span = join(lhs.span, rhs.span);
        let a = self.expect_arith(lhs)?;
        let b = self.expect_arith(rhs)?;
        match op(a, b) {
            Ok(l) if l.is_finite() => Ok(Item {
                val: Val::Arith(l),
                span,
            }),
            Ok(_) => self.err(
                ParseErrorKind::NumberOutOfRange,
                span,
                "arithmetic overflows to infinity",
                "",
            ),
            Err((kind, msg)) => self.err(kind, span, msg, ""),
        }
    }

    /// `lhs (+|-|*|/) rhs`.
    pub(crate) fn arith_op(&mut self, lhs: Item, rhs: Item, op: &Tok, span: Span) -> PResult<Item> {
        match op {
            Tok::Plus => self.arith(lhs, rhs, |a, b| Ok(a.add(&b, 1.0))),
            Tok::Minus => self.arith(lhs, rhs, |a, b| Ok(a.add(&b, -1.0))),
            _ => self.product(lhs, rhs, *op == Tok::Star, span),
        }
    }

    /// `lhs * rhs` or `lhs / rhs`: one side must be a constant (divisor: nonzero constant).
    pub(crate) fn product(&mut self, lhs: Item, rhs: Item, mul: bool, op: Span) -> PResult<Item> {
        let rhs_span = rhs.span;
        let r = self.arith(lhs, rhs, |a, b| {
            let nonlinear = (ParseErrorKind::NonLinear, String::new());
            if mul {
                if b.coeffs.is_empty() {
                    Ok(a.scale(b.constant))
                } else if a.coeffs.is_empty() {
                    Ok(b.scale(a.constant))
                } else {
                    Err(nonlinear)
                }
            } else if !b.coeffs.is_empty() {
                Err(nonlinear)
            } else if b.constant == 0.0 {
                Err((ParseErrorKind::DivisionByZero, String::new()))
            } else {
                Ok(a.scale(1.0 / b.constant))
            }
        });
        match r {
            Err(e) if e.kind == ParseErrorKind::NonLinear => self.err(
                e.kind,
                op,
                "predicates must be affine: this multiplies or divides by a variable",
                "one side of '*' and the divisor of '/' must be a constant",
            ),
            Err(e) if e.kind == ParseErrorKind::DivisionByZero => self.err(
                e.kind,
                rhs_span,
                "division by zero",
                "the divisor evaluates to 0",
            ),
            other => other,
        }
    }

    /// `lhs (>=|>|<=|<) rhs` normalised to `alpha >= 0`.
    pub(crate) fn comparison(&mut self, lhs: Item) -> PResult<Item> {
        let lhs = self.resolve(lhs)?;
        let op = self.bump();
        let rhs = self.expr(7)?;
        let span = join(lhs.span, rhs.span);
        let a = self.expect_arith(lhs)?;
        let b = self.expect_arith(rhs)?;
        let alpha = match op.tok {
            Tok::Ge | Tok::Gt => a.add(&b, -1.0),
            _ => b.add(&a, -1.0),
        };
        if !alpha.is_finite() {
            return self.err(
                ParseErrorKind::NumberOutOfRange,
                span,
                "arithmetic overflows to infinity",
                "",
            );
        }
        if matches!(self.peek().tok, Tok::Ge | Tok::Gt | Tok::Le | Tok::Lt) {
            let t = self.peek();
            return self.err(
                ParseErrorKind::ChainedComparison,
                t.span,
                "comparisons cannot be chained",
                "write `a <= x & x <= b`",
            );
        }
        let p = self.predicate(alpha.coeffs, alpha.constant);
        self.node(Formula::Pred(p), 1, 1, span)
    }

    /// `pred margin[m0, m1, ...]`.
    pub(crate) fn margin(&mut self, lhs: Item) -> PResult<Item> {
        let kw = self.bump().span;
        let mut node = match lhs.val {
            Val::Bool(n) if matches!(&n.f, Formula::Pred(p) if p.margin.is_empty()) => *n,
            _ => {
                return self.err(
                    ParseErrorKind::MisplacedMargin,
                    kw,
                    "'margin' must follow a comparison",
                    "write e.g. x >= 0 margin[0.1, 0.2]",
                )
            }
        };
        if self.peek().tok != Tok::LBracket {
            return self.unexpected("'[' after margin", "write e.g. margin[0.1, 0.2]");
        }
        let open = self.bump().span;
        if self.peek().tok == Tok::RBracket {
            // `margin[]` would silently mean "no margin".
            return self.unexpected(
                "a margin value: the list is empty",
                "write e.g. margin[0.1, 0.2], or leave the suffix out",
            );
        }
        let mut values = Vec::new();
        while self.peek().tok != Tok::RBracket {
            if !values.is_empty() {
                if self.peek().tok != Tok::Comma {
                    return self.err(
                        ParseErrorKind::UnclosedInterval,
                        open,
                        format!(
                            "unclosed margin list: expected ']', found {}",
                            self.peek().tok.describe()
                        ),
                        "expected ']' to close the margin list opened here",
                    );
                }
                self.bump();
            }
            values.push(self.signed_number("a margin")?.0);
        }
        let close = self.bump().span;
        if let Formula::Pred(p) = &mut node.f {
            p.margin = values;
        }
        let span = Span::new(lhs.span.start, close.end);
        self.node(node.f, node.depth, node.size, span)
    }
}

/// At most the first 20 names, then how many there are in all (an error message stays
/// short however many variables there are).
fn list_some(names: &[String]) -> String {
    const SHOWN: usize = 20;
    let mut out = names[..names.len().min(SHOWN)].join(", ");
    if names.len() > SHOWN {
        out.push_str(&format!(", ... ({} in all)", names.len()));
    }
    out
}
