//! Expression parsing (precedence climbing) for formulas and the linear arithmetic inside
//! predicates. Arithmetic and logic share one grammar; each parsed item is typed
//! (arithmetic, formula, or a bare name not yet resolved) and operators check the types.
//!
//! Binding powers, loosest first: `->` (right), `|`, `&`, `U`/`R` (right), prefix `!`,
//! `G`, `F`, comparisons (non-associative), `+ -`, `* /`, unary `-`.

use super::ast::{Formula, Interval, Span};
use super::lex::{Tok, Token};
use super::parse::{PResult, Parser, KEYWORDS, MAX_NODES};
use super::parse_error::ParseErrorKind;

/// A linear expression `sum coeffs + constant`, coefficients sorted by index, no zeros.
#[derive(Clone, Debug, PartialEq)]
pub(crate) struct Lin {
    pub coeffs: Vec<(usize, f64)>,
    pub constant: f64,
}

impl Lin {
    fn constant(c: f64) -> Self {
        Lin {
            coeffs: Vec::new(),
            constant: c,
        }
    }

    /// `self + sign * other`.
    fn add(mut self, other: &Lin, sign: f64) -> Lin {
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

    fn scale(mut self, s: f64) -> Lin {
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

/// A formula with its depth and size (checked against the limits when built).
#[derive(Clone, Debug, PartialEq)]
pub(crate) struct Node {
    pub f: Formula,
    pub depth: usize,
    pub size: usize,
}

/// What an item is.
#[derive(Clone, Debug, PartialEq)]
pub(crate) enum Val {
    Arith(Lin),
    Bool(Box<Node>),
    /// A bare identifier: a variable in arithmetic, an undefined name as a formula.
    Name(String),
}

/// A parsed item and its source span.
#[derive(Clone, Debug, PartialEq)]
pub(crate) struct Item {
    pub val: Val,
    pub span: Span,
}

/// Infix operators, see [`Parser::infix_op`].
#[derive(Clone, Copy)]
enum Infix {
    Implies,
    Or,
    And,
    Temporal,
    Compare,
    Margin,
    Add,
    Mul,
}

fn join(a: Span, b: Span) -> Span {
    Span::new(a.start.min(b.start), a.end.max(b.end))
}

impl Parser<'_> {
    /// Parse an expression whose operators bind at least as tightly as `min_bp`.
    pub(crate) fn expr(&mut self, min_bp: u8) -> PResult<Item> {
        self.depth += 1;
        if self.depth > self.max_depth {
            let span = self.peek().span;
            return self.err(
                ParseErrorKind::TooDeep,
                span,
                format!("nesting deeper than the limit of {}", self.max_depth),
                "simplify the formula or use definitions",
            );
        }
        let r = self.expr_inner(min_bp);
        self.depth -= 1;
        r
    }

    /// The loop of precedence climbing. The functions on the recursive path (this one,
    /// [`Self::prefix`], the `infix_*`/`prefix_*` ones) only hold small values across the
    /// recursive call; building the result happens in non-recursive helpers. This keeps
    /// the stack per nesting level small (the wasm stack is small).
    fn expr_inner(&mut self, min_bp: u8) -> PResult<Item> {
        let mut lhs = self.prefix()?;
        while let Some(op) = self.infix_op(min_bp) {
            lhs = match op {
                Infix::Implies => self.infix_implies(lhs)?,
                Infix::Or => self.chain(lhs, true)?,
                Infix::And => self.chain(lhs, false)?,
                Infix::Temporal => self.infix_temporal(lhs)?,
                Infix::Compare => self.comparison(lhs)?,
                Infix::Margin => self.margin(lhs)?,
                Infix::Add => self.infix_arith(lhs, 8)?,
                Infix::Mul => self.infix_arith(lhs, 9)?,
            };
        }
        Ok(lhs)
    }

    /// The infix operator at the current token, if it binds at least as tightly as
    /// `min_bp`.
    fn infix_op(&self, min_bp: u8) -> Option<Infix> {
        let tok = &self.peek().tok;
        let word = match tok {
            Tok::Word(w) => w.as_str(),
            _ => "",
        };
        let (op, bp) = match (tok, word) {
            (Tok::Implies, _) | (_, "implies") => (Infix::Implies, 1),
            (Tok::Or, _) | (_, "or") => (Infix::Or, 2),
            (Tok::And, _) | (_, "and") => (Infix::And, 3),
            (_, "U" | "until" | "R" | "release") => (Infix::Temporal, 4),
            (Tok::Ge | Tok::Gt | Tok::Le | Tok::Lt, _) => (Infix::Compare, 6),
            (_, "margin") => (Infix::Margin, 6),
            (Tok::Plus | Tok::Minus, _) => (Infix::Add, 7),
            (Tok::Star | Tok::Slash, _) => (Infix::Mul, 8),
            _ => return None,
        };
        (min_bp <= bp).then_some(op)
    }

    fn infix_implies(&mut self, lhs: Item) -> PResult<Item> {
        self.bump();
        let rhs = self.expr(1)?;
        self.binary(lhs, rhs, None)
    }

    fn infix_temporal(&mut self, lhs: Item) -> PResult<Item> {
        let t = self.bump();
        let until = matches!(&t.tok, Tok::Word(w) if w == "U" || w == "until");
        let iv = self.interval_after(&t)?;
        let rhs = self.expr(4)?;
        self.binary(lhs, rhs, Some((iv, until)))
    }

    /// `+ -` (rhs at `bp` 8) or `* /` (rhs at `bp` 9).
    fn infix_arith(&mut self, lhs: Item, bp: u8) -> PResult<Item> {
        let lhs = self.resolve(lhs)?;
        let t = self.bump();
        let rhs = self.expr(bp)?;
        self.arith_op(lhs, rhs, &t.tok, t.span)
    }

    /// Prefix operators and atoms.
    fn prefix(&mut self) -> PResult<Item> {
        let tok = &self.peek().tok;
        let word = match tok {
            Tok::Word(w) => w.as_str(),
            _ => "",
        };
        match (tok, word) {
            (Tok::Minus, _) => self.prefix_minus(),
            (Tok::LParen, _) => self.paren(),
            (Tok::Not, _) | (_, "not") => self.prefix_not(),
            (Tok::Box, _) | (_, "G" | "always" | "alw_") => self.unary_temporal(true),
            (Tok::Diamond, _) | (_, "F" | "eventually" | "ev_") => self.unary_temporal(false),
            _ => self.atom(),
        }
    }

    fn prefix_minus(&mut self) -> PResult<Item> {
        let op = self.bump().span;
        let inner = self.expr(9)?;
        self.negate_arith(op, inner)
    }

    fn prefix_not(&mut self) -> PResult<Item> {
        let op = self.bump().span;
        let inner = self.expr(5)?;
        self.negate_formula(op, inner)
    }

    /// `( expr )`
    fn paren(&mut self) -> PResult<Item> {
        let open = self.bump().span;
        let inner = self.expr(0)?;
        self.close_paren(open, inner)
    }

    /// `G[a,b] f` / `F[a,b] f`.
    fn unary_temporal(&mut self, always: bool) -> PResult<Item> {
        let t = self.bump();
        let iv = self.interval_after(&t)?;
        let inner = self.expr(5)?;
        self.temporal_node(t.span, iv, always, inner)
    }

    /// The interval after the operator token `t`.
    fn interval_after(&mut self, t: &Token) -> PResult<Interval> {
        let name = match &t.tok {
            Tok::Word(w) => w.clone(),
            Tok::Box => "□".to_string(),
            _ => "◇".to_string(),
        };
        self.interval(t.span, &name)
    }

    /// Numbers, constants and names (no recursion).
    fn atom(&mut self) -> PResult<Item> {
        let t = self.peek().clone();
        match &t.tok {
            Tok::Num(x) => {
                self.bump();
                Ok(Item {
                    val: Val::Arith(Lin::constant(*x)),
                    span: t.span,
                })
            }
            Tok::Top => self.leaf(Formula::True, t.span),
            Tok::Bottom => self.leaf(Formula::False, t.span),
            Tok::Word(w) if w == "true" => self.leaf(Formula::True, t.span),
            Tok::Word(w) if w == "false" => self.leaf(Formula::False, t.span),
            Tok::Word(w) if !KEYWORDS.contains(&w.as_str()) => self.name(w.clone(), t.span),
            _ => self.unexpected("a formula or an expression", ""),
        }
    }

    fn leaf(&mut self, f: Formula, span: Span) -> PResult<Item> {
        self.bump();
        self.node(f, 1, 1, span)
    }

    fn negate_arith(&mut self, op: Span, inner: Item) -> PResult<Item> {
        let span = join(op, inner.span);
        let lin = self.expect_arith(inner)?;
        Ok(Item {
            val: Val::Arith(lin.scale(-1.0)),
            span,
        })
    }

    fn negate_formula(&mut self, op: Span, inner: Item) -> PResult<Item> {
        let span = join(op, inner.span);
        let n = self.expect_bool(inner)?;
        let (f, depth) = match n.f {
            Formula::Pred(p) => (Formula::NotPred(p), 1),
            other => (Formula::Not(Box::new(other)), n.depth + 1),
        };
        self.node(f, depth, n.size + 1, span)
    }

    fn close_paren(&mut self, open: Span, inner: Item) -> PResult<Item> {
        if self.peek().tok != Tok::RParen {
            let found = self.peek().tok.describe();
            return self.err(
                ParseErrorKind::UnclosedParen,
                open,
                format!("unclosed parenthesis: expected ')', found {found}"),
                "expected ')' to close the parenthesis opened here",
            );
        }
        let close = self.bump().span;
        Ok(Item {
            val: inner.val,
            span: Span::new(open.start, close.end),
        })
    }

    fn temporal_node(
        &mut self,
        op: Span,
        iv: Interval,
        always: bool,
        inner: Item,
    ) -> PResult<Item> {
        let span = join(op, inner.span);
        let n = self.expect_bool(inner)?;
        let f = if always {
            Formula::Always(iv, Box::new(n.f))
        } else {
            Formula::Eventually(iv, Box::new(n.f))
        };
        self.node(f, n.depth + 1, n.size + 1, span)
    }

    /// A name: a definition (inlined), a positional `x[i]`, or a variable.
    fn name(&mut self, name: String, span: Span) -> PResult<Item> {
        self.bump();
        if let Some(&i) = self.def_index.get(&name) {
            let n = self.inline(i);
            return self.node(n.f, n.depth, n.size, span);
        }
        if name == "x" && *self.peek_tok() == Tok::LBracket {
            return self.positional(span);
        }
        Ok(Item {
            val: Val::Name(name),
            span,
        })
    }

    fn peek_tok(&self) -> &Tok {
        &self.peek().tok
    }

    /// `x[i]`: the variable with index `i`.
    fn positional(&mut self, start: Span) -> PResult<Item> {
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
                format!("x[{v}] needs a small non-negative integer index"),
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
            while self.vars.len() <= i {
                let k = self.vars.len();
                self.vars.push(format!("x[{k}]"));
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
    fn variable(&mut self, name: &str, span: Span) -> PResult<usize> {
        if let Some(i) = self.vars.iter().position(|v| v == name) {
            return Ok(i);
        }
        if self.fixed_vars {
            let known = self.vars.join(", ");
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
        self.vars.push(name.to_string());
        Ok(self.vars.len() - 1)
    }

    /// Resolve a bare name on the left of an arithmetic operator as a variable now, so
    /// that variables are numbered in order of first appearance.
    fn resolve(&mut self, item: Item) -> PResult<Item> {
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
    fn expect_arith(&mut self, item: Item) -> PResult<Lin> {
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

    /// Wrap a formula, checking the depth and size limits.
    fn node(&self, f: Formula, depth: usize, size: usize, span: Span) -> PResult<Item> {
        if depth > self.max_depth {
            return self.err(
                ParseErrorKind::TooDeep,
                span,
                format!(
                    "formula nesting {depth} exceeds the limit of {}",
                    self.max_depth
                ),
                "simplify the formula",
            );
        }
        if size > MAX_NODES {
            return self.err(
                ParseErrorKind::TooLarge,
                span,
                format!("formula has more than {MAX_NODES} nodes after inlining definitions"),
                "",
            );
        }
        Ok(Item {
            val: Val::Bool(Box::new(Node { f, depth, size })),
            span,
        })
    }

    /// `lhs -> rhs` (`temporal` is `None`) or `lhs U/R[iv] rhs` (`Some((iv, until))`).
    fn binary(
        &mut self,
        lhs: Item,
        rhs: Item,
        temporal: Option<(Interval, bool)>,
    ) -> PResult<Item> {
        let span = join(lhs.span, rhs.span);
        let a = self.expect_bool(lhs)?;
        let b = self.expect_bool(rhs)?;
        let depth = 1 + a.depth.max(b.depth);
        let size = 1 + a.size + b.size;
        let (a, b) = (Box::new(a.f), Box::new(b.f));
        let f = match temporal {
            None => Formula::Implies(a, b),
            Some((iv, true)) => Formula::Until(iv, a, b),
            Some((iv, false)) => Formula::Release(iv, a, b),
        };
        self.node(f, depth, size, span)
    }

    /// `lhs & b & c ...` (or `|`) as one n-ary node.
    fn chain(&mut self, lhs: Item, or: bool) -> PResult<Item> {
        let (bp, is_op): (u8, fn(&Tok) -> bool) = if or {
            (3, |t| {
                *t == Tok::Or || matches!(t, Tok::Word(w) if w == "or")
            })
        } else {
            (4, |t| {
                *t == Tok::And || matches!(t, Tok::Word(w) if w == "and")
            })
        };
        let mut span = lhs.span;
        let first = self.expect_bool(lhs)?;
        let (mut depth, mut size) = (first.depth, first.size + 1);
        let mut parts = vec![first.f];
        while is_op(&self.peek().tok) {
            self.bump();
            let rhs = self.expr(bp)?;
            span = join(span, rhs.span);
            let n = self.expect_bool(rhs)?;
            depth = depth.max(n.depth);
            size += n.size;
            if size > MAX_NODES {
                return self.node(Formula::True, 1, size, span);
            }
            parts.push(n.f);
        }
        let f = if or {
            Formula::Or(parts)
        } else {
            Formula::And(parts)
        };
        self.node(f, depth + 1, size, span)
    }

    fn arith(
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
    fn arith_op(&mut self, lhs: Item, rhs: Item, op: &Tok, span: Span) -> PResult<Item> {
        match op {
            Tok::Plus => self.arith(lhs, rhs, |a, b| Ok(a.add(&b, 1.0))),
            Tok::Minus => self.arith(lhs, rhs, |a, b| Ok(a.add(&b, -1.0))),
            _ => self.product(lhs, rhs, *op == Tok::Star, span),
        }
    }

    /// `lhs * rhs` or `lhs / rhs`: one side must be a constant (divisor: nonzero constant).
    fn product(&mut self, lhs: Item, rhs: Item, mul: bool, op: Span) -> PResult<Item> {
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
    fn comparison(&mut self, lhs: Item) -> PResult<Item> {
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
    fn margin(&mut self, lhs: Item) -> PResult<Item> {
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
