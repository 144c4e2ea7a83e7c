//! Expression parsing (precedence climbing) for formulas; the linear arithmetic inside
//! predicates is in `arith.rs`. Arithmetic and logic share one grammar; each parsed item is typed
//! (arithmetic, formula, or a bare name not yet resolved) and operators check the types.
//!
//! Binding powers, loosest first: `->` (right), `|`, `&`, `U`/`R` (right), prefix `!`,
//! `G`, `F`, comparisons (non-associative), `+ -`, `* /`, unary `-`.

use super::arith::Lin;
use super::ast::{Formula, Interval, Span};
use super::lex::{Tok, Token};
use super::parse::{PResult, Parser, KEYWORDS, MAX_NODES};
use super::parse_error::ParseErrorKind;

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

pub(crate) fn join(a: Span, b: Span) -> Span {
    Span::new(a.start.min(b.start), a.end.max(b.end))
}

impl Parser<'_> {
    /// Parse an expression whose operators bind at least as tightly as `min_bp`.
    pub(crate) fn expr(&mut self, min_bp: u8) -> PResult<Item> {
        self.depth += 1;
        if self.depth > self.max_recursion {
            let span = self.peek().span;
            return self.err(
                ParseErrorKind::TooDeep,
                span,
                format!(
                    "nesting deeper than the parser's limit of {} (max_depth = {})",
                    self.max_recursion, self.max_depth
                ),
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

    /// Wrap a formula, checking the depth and size limits.
    pub(crate) fn node(&self, f: Formula, depth: usize, size: usize, span: Span) -> PResult<Item> {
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
}
