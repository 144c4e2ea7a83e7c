//! Parser: text -> [`Spec`] (the grammar is in `docs/syntax.md`).
//!
//! A specification is a list of named definitions `let name [delta = d] = formula;`
//! followed by the main formula. Definitions are inlined, so [`Spec::formula`] is a plain
//! [`Formula`] of the paper's grammar (eq. stl_grammar) plus the derived operators; every
//! [`Predicate`] records the definition it came from (`origin`, the innermost one) and the
//! risk bound `delta` of the innermost enclosing *annotated* definition.
//!
//! Predicates are affine: both sides of a comparison are linear expressions and the
//! comparison is normalised to `alpha(x) = a^T x + b >= 0` (`lhs >= rhs` gives
//! `alpha = lhs - rhs`, `lhs <= rhs` gives `alpha = rhs - lhs`). Strict comparisons are
//! the same predicates as the non-strict ones: on a discrete-time trace the boundary
//! `alpha = 0` is where robustness is 0, which carries no sign guarantee either way, and
//! the paper's predicates are `alpha >= 0`.
//!
//! Interval endpoints are in time units and are divided by [`ParseOptions::dt`]; a
//! quotient `s` is accepted when it is within `1e-9 * max(1, |s|)` of an integer.
//!
//! Safety limits: every [`Formula`] the parser returns (with definitions inlined) has
//! [`Formula::depth`] `<= max_depth` and at most [`MAX_NODES`] nodes, and the parser
//! itself never recurses deeper than [`recursion_limit`]`(max_depth) = 2 * max_depth +
//! 8`: the printed form of a formula of depth `d` can need up to two parser levels per
//! formula level (an operand and a parenthesis) plus a few for a predicate, so this
//! slack is what makes `parse(print(f)) == f` hold up to the depth limit. The recursive
//! printer, NNF and evaluator recurse at most `max_depth` levels, which is why
//! `max_depth` is capped at [`MAX_DEPTH_LIMIT`].

use super::ast::{Definition, Formula, Interval, Predicate, Span, Spec};
use super::expr::{Item, Node, Val};
use super::lex::{tokenize, Tok, Token};
pub use super::parse_error::{ParseError, ParseErrorKind};
use serde::{Deserialize, Serialize};
use std::collections::HashMap;

/// Largest accepted interval endpoint in steps.
pub const MAX_STEPS: usize = 100_000_000;
/// Largest number of nodes of a parsed formula (after inlining definitions).
pub const MAX_NODES: usize = 1_000_000;
/// Largest accepted [`ParseOptions::max_depth`].
pub const MAX_DEPTH_LIMIT: usize = 256;
/// The parser's recursion limit for a formula depth limit `max_depth` (see the module
/// docs): `2 * max_depth + 8`.
pub const fn recursion_limit(max_depth: usize) -> usize {
    2 * max_depth + 8
}
/// Relative tolerance when checking that an endpoint is a multiple of `dt`.
pub const DT_TOLERANCE: f64 = 1e-9;

/// Options of [`parse`].
#[derive(Clone, Debug, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct ParseOptions {
    /// Sampling period: interval endpoints in time units are divided by it.
    pub dt: f64,
    /// When given, the allowed variable names in this order (unknown names are errors);
    /// otherwise variables are collected in order of first appearance.
    pub variables: Option<Vec<String>>,
    /// Maximum nesting depth of the resulting formula (the parser's own recursion is
    /// bounded by [`recursion_limit`] of it); at most [`MAX_DEPTH_LIMIT`].
    pub max_depth: usize,
}

impl Default for ParseOptions {
    fn default() -> Self {
        ParseOptions {
            dt: 1.0,
            variables: None,
            max_depth: 128,
        }
    }
}

/// Parse a specification.
///
/// ```
/// use riskstl::stl::{parse, Formula, ParseOptions};
/// let src = "let near [delta = 0.1] = x <= 1 & x >= -1;\nG[0, 0.3] near";
/// let opts = ParseOptions { dt: 0.1, ..ParseOptions::default() };
/// let spec = parse(src, &opts).unwrap();
/// assert_eq!(spec.variables, vec!["x".to_string()]);
/// assert_eq!(spec.formula.horizon(), 3);
/// let (p, _) = spec.formula.predicates()[0];
/// assert_eq!((p.delta, p.origin.as_deref()), (Some(0.1), Some("near")));
/// ```
///
/// # Errors
/// A [`ParseError`] pointing at the mistake (see [`ParseErrorKind`]).
pub fn parse(src: &str, opts: &ParseOptions) -> Result<Spec, ParseError> {
    check_options(src, opts)?;
    let tokens = tokenize(src)?;
    let mut p = Parser::new(src, tokens, opts);
    let formula = p.program().map_err(|e| *e)?;
    Ok(Spec {
        variables: p.vars,
        definitions: p
            .defs
            .into_iter()
            .map(|d| Definition {
                name: d.name,
                formula: d.node.f,
                delta: d.delta,
            })
            .collect(),
        formula,
        dt: opts.dt,
    })
}

fn check_options(src: &str, opts: &ParseOptions) -> Result<(), ParseError> {
    let bad = |msg: String| {
        Err(ParseError::new(
            src,
            ParseErrorKind::InvalidOptions,
            Span::new(0, 0),
            msg,
            "",
        ))
    };
    if !(opts.dt.is_finite() && opts.dt > 0.0) {
        return bad(format!(
            "dt must be positive and finite, got {}",
            super::print::short(opts.dt)
        ));
    }
    if opts.max_depth == 0 || opts.max_depth > MAX_DEPTH_LIMIT {
        return bad(format!(
            "max_depth must be in 1..={MAX_DEPTH_LIMIT}, got {}",
            opts.max_depth
        ));
    }
    if let Some(vars) = &opts.variables {
        let mut seen = std::collections::HashSet::with_capacity(vars.len());
        for v in vars {
            if !seen.insert(v.as_str()) {
                return bad(format!("variable '{v}' is listed twice"));
            }
        }
    }
    Ok(())
}

/// Words with a meaning of their own (never variable or definition names).
pub(crate) const KEYWORDS: &[&str] = &[
    "G",
    "F",
    "U",
    "R",
    "always",
    "eventually",
    "until",
    "release",
    "alw_",
    "ev_",
    "not",
    "and",
    "or",
    "implies",
    "true",
    "false",
    "let",
    "margin",
];

/// Internal result: errors are boxed to keep the recursive parser's frames small.
pub(crate) type PResult<T> = Result<T, Box<ParseError>>;

/// A definition while parsing.
pub(crate) struct Def {
    pub name: String,
    pub node: Node,
    pub delta: Option<f64>,
    pub span: Span,
    pub used: bool,
}

/// Parser state shared by the program level (here) and expressions (`expr.rs`).
pub(crate) struct Parser<'s> {
    pub src: &'s str,
    pub tokens: Vec<Token>,
    pub pos: usize,
    pub dt: f64,
    pub max_depth: usize,
    /// [`recursion_limit`] of `max_depth`.
    pub max_recursion: usize,
    pub depth: usize,
    pub vars: Vec<String>,
    /// Index of each name in `vars` (lookups in O(1): no quadratic cost in the number of
    /// variables).
    pub var_index: HashMap<String, usize>,
    pub fixed_vars: bool,
    pub positional: bool,
    pub named: bool,
    pub defs: Vec<Def>,
    pub def_index: HashMap<String, usize>,
    /// The definition being parsed: its name and risk bound.
    pub ctx: Option<(String, Option<f64>)>,
}

impl<'s> Parser<'s> {
    fn new(src: &'s str, tokens: Vec<Token>, opts: &ParseOptions) -> Self {
        Parser {
            src,
            tokens,
            pos: 0,
            dt: opts.dt,
            max_depth: opts.max_depth,
            max_recursion: recursion_limit(opts.max_depth),
            depth: 0,
            vars: opts.variables.clone().unwrap_or_default(),
            var_index: opts
                .variables
                .iter()
                .flatten()
                .enumerate()
                .map(|(i, v)| (v.clone(), i))
                .collect(),
            fixed_vars: opts.variables.is_some(),
            positional: false,
            named: false,
            defs: Vec::new(),
            def_index: HashMap::new(),
            ctx: None,
        }
    }

    /// The current token.
    pub fn peek(&self) -> &Token {
        let last = self.tokens.len().saturating_sub(1);
        &self.tokens[self.pos.min(last)]
    }

    /// Consume and return the current token.
    pub fn bump(&mut self) -> Token {
        let t = self.peek().clone();
        if self.pos + 1 < self.tokens.len() {
            self.pos += 1;
        }
        t
    }

    /// Whether the current token is the word `w`.
    pub fn at_word(&self, w: &str) -> bool {
        matches!(&self.peek().tok, Tok::Word(x) if x == w)
    }

    /// An error of `kind` at `span`.
    pub fn err<T>(
        &self,
        kind: ParseErrorKind,
        span: Span,
        message: impl Into<String>,
        hint: impl Into<String>,
    ) -> PResult<T> {
        Err(Box::new(ParseError::new(
            self.src, kind, span, message, hint,
        )))
    }

    /// "expected X, found Y" at the current token (`UnexpectedEnd` at the end).
    pub fn unexpected<T>(&self, expected: &str, hint: &str) -> PResult<T> {
        let t = self.peek();
        let (kind, hint) = match (&t.tok, hint) {
            (Tok::Eof, "") => (ParseErrorKind::UnexpectedEnd, "the input ends here"),
            (Tok::Eof, h) => (ParseErrorKind::UnexpectedEnd, h),
            (_, h) => (ParseErrorKind::UnexpectedToken, h),
        };
        self.err(
            kind,
            t.span,
            format!("expected {expected}, found {}", t.tok.describe()),
            hint,
        )
    }

    /// `let`* formula EOF, then the unused-definition check.
    fn program(&mut self) -> PResult<Formula> {
        while self.at_word("let") {
            self.definition()?;
        }
        if self.peek().tok == Tok::Eof {
            let what = if self.defs.is_empty() {
                "the input is empty"
            } else {
                "definitions need a main formula after them"
            };
            return self.err(
                ParseErrorKind::MissingFormula,
                self.peek().span,
                format!("expected a formula: {what}"),
                "write the formula to check here",
            );
        }
        self.ctx = None;
        let item = self.expr(0)?;
        let main = self.expect_bool(item)?;
        if self.peek().tok == Tok::Semi {
            self.bump();
        }
        if self.peek().tok != Tok::Eof {
            let t = self.peek();
            return self.err(
                ParseErrorKind::UnexpectedToken,
                t.span,
                format!("unexpected {} after the formula", t.tok.describe()),
                "the formula ends before this",
            );
        }
        if let Some(d) = self.defs.iter().find(|d| !d.used) {
            return self.err(
                ParseErrorKind::UnusedDefinition,
                d.span,
                format!("definition '{}' is never used", d.name),
                "remove it or use it in the formula",
            );
        }
        Ok(main.f)
    }

    /// `let name [ [delta = d] ] = formula ;`
    fn definition(&mut self) -> PResult<()> {
        self.bump(); // let
        let t = self.peek().clone();
        let name = match &t.tok {
            Tok::Word(w) if !KEYWORDS.contains(&w.as_str()) => w.clone(),
            _ => return self.unexpected("a name after 'let'", "e.g. let reach = x >= 1;"),
        };
        self.bump();
        if let Some(&i) = self.def_index.get(&name) {
            let first = ParseError::new(
                self.src,
                ParseErrorKind::DuplicateDefinition,
                self.defs[i].span,
                "",
                "",
            );
            return self.err(
                ParseErrorKind::DuplicateDefinition,
                t.span,
                format!("'{name}' is already defined on line {}", first.line),
                "choose another name",
            );
        }
        if self.fixed_vars && self.var_index.contains_key(&name) {
            return self.err(
                ParseErrorKind::NameClash,
                t.span,
                format!("definition '{name}' has the name of a state variable"),
                "choose another name",
            );
        }
        let delta = if self.peek().tok == Tok::LBracket {
            Some(self.delta_annotation()?)
        } else {
            None
        };
        if self.peek().tok != Tok::Assign {
            return self.unexpected("'=' after the definition name", "e.g. let a = x >= 0;");
        }
        self.bump();
        self.ctx = Some((name.clone(), delta));
        let item = self.expr(0)?;
        let node = self.expect_bool(item)?;
        if self.peek().tok != Tok::Semi {
            return self.unexpected(
                &format!("';' to end the definition of '{name}'"),
                "definitions end with ';'",
            );
        }
        self.bump();
        self.def_index.insert(name.clone(), self.defs.len());
        self.defs.push(Def {
            name,
            node,
            delta,
            span: t.span,
            used: false,
        });
        Ok(())
    }

    /// `[ delta = d ]` or `[ δ = d ]` with `0 < d < 1`.
    fn delta_annotation(&mut self) -> PResult<f64> {
        let open = self.bump().span;
        let is_delta = self.at_word("delta") || self.peek().tok == Tok::Delta;
        if !is_delta {
            return self.unexpected(
                "'delta' in the annotation",
                "e.g. let a [delta = 0.1] = ...",
            );
        }
        self.bump();
        if self.peek().tok != Tok::Assign {
            return self.unexpected("'=' after delta", "e.g. [delta = 0.1]");
        }
        self.bump();
        let (value, span) = self.signed_number("the risk bound")?;
        if !(value > 0.0 && value < 1.0) {
            return self.err(
                ParseErrorKind::InvalidDelta,
                span,
                format!(
                    "risk bound delta = {} is not in (0, 1)",
                    super::print::short(value)
                ),
                "a risk bound is a probability level strictly between 0 and 1",
            );
        }
        if self.peek().tok != Tok::RBracket {
            return self.err(
                ParseErrorKind::UnexpectedToken,
                open,
                format!(
                    "unclosed annotation: expected ']', found {}",
                    self.peek().tok.describe()
                ),
                "expected ']' to close the annotation opened here",
            );
        }
        self.bump();
        Ok(value)
    }

    /// An optionally negated number literal.
    pub fn signed_number(&mut self, what: &str) -> PResult<(f64, Span)> {
        let start = self.peek().span.start;
        let neg = self.peek().tok == Tok::Minus;
        if neg {
            self.bump();
        }
        match self.peek().tok {
            Tok::Num(x) => {
                let end = self.bump().span.end;
                Ok((if neg { -x } else { x }, Span::new(start, end)))
            }
            _ => self.unexpected(&format!("a number for {what}"), ""),
        }
    }

    /// `[a, b]` in time units after a temporal operator at `op`, converted to steps.
    pub fn interval(&mut self, op: Span, name: &str) -> PResult<Interval> {
        if self.peek().tok != Tok::LBracket {
            return self.err(
                ParseErrorKind::MissingInterval,
                op,
                format!("'{name}' needs an interval"),
                format!("write e.g. {name}[0, 2]; all temporal operators are bounded"),
            );
        }
        let open = self.bump().span;
        let (a, sa) = self.signed_number("the interval start")?;
        if self.peek().tok != Tok::Comma {
            return self.unexpected("',' between the interval ends", "write [a, b]");
        }
        self.bump();
        let (b, sb) = self.signed_number("the interval end")?;
        if self.peek().tok != Tok::RBracket {
            return self.err(
                ParseErrorKind::UnclosedInterval,
                open,
                format!(
                    "unclosed interval: expected ']', found {}",
                    self.peek().tok.describe()
                ),
                "expected ']' to close the interval opened here",
            );
        }
        let close = self.bump().span;
        let whole = Span::new(open.start, close.end);
        for (v, s) in [(a, sa), (b, sb)] {
            if v < 0.0 {
                return self.err(
                    ParseErrorKind::NegativeBound,
                    s,
                    format!("interval endpoint {} is negative", super::print::short(v)),
                    "temporal operators look into the future: use endpoints >= 0",
                );
            }
        }
        if a > b {
            return self.err(
                ParseErrorKind::ReversedInterval,
                whole,
                {
                    let (a, b) = (super::print::short(a), super::print::short(b));
                    format!("interval [{a}, {b}] is empty: {a} > {b}")
                },
                "write the smaller endpoint first",
            );
        }
        Ok(Interval {
            a: self.steps(a, sa)?,
            b: self.steps(b, sb)?,
        })
    }

    /// Time `v` (>= 0) in steps of `dt`.
    fn steps(&self, v: f64, span: Span) -> PResult<usize> {
        let s = v / self.dt;
        let r = s.round();
        if (s - r).abs() > DT_TOLERANCE * s.abs().max(1.0) {
            return self.err(
                ParseErrorKind::NotMultipleOfDt,
                span,
                format!(
                    "interval endpoint {v} is not a multiple of dt = {}",
                    self.dt
                ),
                "intervals are in time units and must fall on sampling steps",
            );
        }
        if r > MAX_STEPS as f64 {
            return self.err(
                ParseErrorKind::IntervalTooLarge,
                span,
                format!(
                    "interval endpoint {} is {} steps, more than {MAX_STEPS}",
                    super::print::short(v),
                    super::print::short(r)
                ),
                "",
            );
        }
        Ok(r as usize)
    }

    /// Inline the definition `i` (marks it used); predicates without a risk bound get the
    /// bound of the definition being parsed.
    pub fn inline(&mut self, i: usize) -> Node {
        self.defs[i].used = true;
        let mut node = self.defs[i].node.clone();
        if let Some((_, Some(d))) = &self.ctx {
            let d = *d;
            node.f.for_each_predicate_mut(|p| {
                if p.delta.is_none() {
                    p.delta = Some(d);
                }
            });
        }
        node
    }

    /// A fresh predicate with the current definition's origin and risk bound.
    pub fn predicate(&self, coeffs: Vec<(usize, f64)>, constant: f64) -> Predicate {
        let (origin, delta) = match &self.ctx {
            Some((n, d)) => (Some(n.clone()), *d),
            None => (None, None),
        };
        Predicate {
            coeffs,
            constant,
            margin: Vec::new(),
            delta,
            origin,
        }
    }

    /// Convert an item to a formula or explain why it is not one.
    pub fn expect_bool(&self, item: Item) -> PResult<Node> {
        match item.val {
            Val::Bool(n) => Ok(*n),
            Val::Name(name) => self.err(
                ParseErrorKind::UndefinedName,
                item.span,
                format!("'{name}' is not defined"),
                "define it before use with `let name = ...;` or compare it, e.g. name >= 0",
            ),
            Val::Arith(_) => self.err(
                ParseErrorKind::ExpectedFormula,
                item.span,
                "expected a formula, found an arithmetic expression",
                "compare it, e.g. `... >= 0`",
            ),
        }
    }
}
