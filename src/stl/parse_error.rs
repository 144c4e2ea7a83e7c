//! Parse errors: what went wrong ([`ParseErrorKind`]), where (byte [`Span`], 1-based line
//! and column) and a renderer that draws the offending line with a caret under the span.

use super::ast::Span;
use serde::{Deserialize, Serialize};

/// What went wrong. One variant per mistake; each shows an input that produces it.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[non_exhaustive]
pub enum ParseErrorKind {
    /// A character that is not part of the syntax: `x $ 1`.
    UnexpectedCharacter,
    /// A malformed number literal: `1.2.3 >= x`, `2x >= 0`, `1e >= x`.
    InvalidNumber,
    /// A number that does not fit a finite `f64`: `x >= 1e999`.
    NumberOutOfRange,
    /// A token where something else was expected: `x >= 0 )`, `G[0,1] & x >= 0`.
    UnexpectedToken,
    /// The input ended where more was expected: `x >= 0 &`.
    UnexpectedEnd,
    /// A `(` without its `)`: `(x >= 0 & y >= 0`.
    UnclosedParen,
    /// An interval `[` without its `]`: `G[0, 3 x >= 0`.
    UnclosedInterval,
    /// A temporal operator without an interval (all operators are bounded): `G x >= 0`.
    MissingInterval,
    /// A negative interval endpoint: `F[-1, 2] x >= 0`.
    NegativeBound,
    /// An interval whose lower end exceeds its upper end: `G[3, 1] x >= 0`.
    ReversedInterval,
    /// An endpoint that is not a multiple of `dt` (with `dt = 0.1`): `G[0, 0.15] x >= 0`.
    NotMultipleOfDt,
    /// An endpoint with more steps than [`super::parse::MAX_STEPS`]: `G[0, 1e12] x >= 0`.
    IntervalTooLarge,
    /// A product or quotient of two variables: `x * y >= 0`, `1 / x >= 0`.
    NonLinear,
    /// Division by zero: `x / 0 >= 1`.
    DivisionByZero,
    /// An arithmetic expression where a formula is expected: `G[0,1] (x + 1)`.
    ExpectedFormula,
    /// A formula where an arithmetic expression is expected: `(x >= 0) + 1 >= 0`.
    ExpectedExpression,
    /// Two comparisons in a row: `0 <= x <= 1` (write `0 <= x & x <= 1`).
    ChainedComparison,
    /// A name used as a formula that no earlier `let` defines: `G[0,1] reach`.
    UndefinedName,
    /// A variable not in [`super::ParseOptions::variables`] (with `["x"]`): `y >= 0`.
    UnknownVariable,
    /// A positional variable `x[i]` out of range or mixed with named variables
    /// (with `["x", "y"]`): `x[2] >= 0`.
    BadPositionalVariable,
    /// A second definition with the same name: `let a = x >= 0; let a = x <= 1; a`.
    DuplicateDefinition,
    /// A definition named like a variable of [`super::ParseOptions::variables`]
    /// (with `["x"]`): `let x = true; x`.
    NameClash,
    /// A definition that nothing uses: `let a = x >= 0; x <= 1`.
    UnusedDefinition,
    /// Definitions but no main formula: `let a = x >= 0;`.
    MissingFormula,
    /// A risk bound outside `(0, 1)`: `let a [delta = 1.5] = x >= 0; a`.
    InvalidDelta,
    /// A `margin[..]` suffix on something that is not a comparison: `(a & b) margin[0.1]`.
    MisplacedMargin,
    /// A formula nested deeper than [`super::ParseOptions::max_depth`] (`G[0,1] G[0,1]
    /// G[0,1] G[0,1] x >= 0` with `max_depth = 4`), or input that makes the parser recurse
    /// deeper than [`super::parse::recursion_limit`] of it (twenty `(` with
    /// `max_depth = 4`).
    TooDeep,
    /// A formula with more than [`super::parse::MAX_NODES`] nodes after inlining
    /// definitions: `let a = x >= 0 & x >= 0; let b = a & a; ...` doubling many times.
    TooLarge,
    /// Invalid [`super::ParseOptions`] (`dt` not positive and finite, `max_depth` 0 or above
    /// [`super::parse::MAX_DEPTH_LIMIT`], duplicate or non-identifier variable names).
    InvalidOptions,
}

/// A parse error with its position.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, thiserror::Error)]
#[error("{message} at line {line}, column {column}")]
pub struct ParseError {
    /// The kind.
    pub kind: ParseErrorKind,
    /// Byte span of the offending text.
    pub span: Span,
    /// 1-based line.
    pub line: usize,
    /// 1-based column (in characters).
    pub column: usize,
    /// Human-readable message.
    pub message: String,
    /// A short hint shown next to the caret (may be empty), e.g. "expected ']' to close
    /// the interval opened here".
    #[serde(default)]
    pub hint: String,
}

impl ParseError {
    /// An error of `kind` at `span` of `src`; line and column are computed from `src`.
    pub fn new(
        src: &str,
        kind: ParseErrorKind,
        span: Span,
        message: impl Into<String>,
        hint: impl Into<String>,
    ) -> Self {
        let start = clamp_to_char(src, span.start);
        let end = clamp_to_char(src, span.end.max(start));
        let before = &src[..start];
        let line = before.matches('\n').count() + 1;
        let line_start = before.rfind('\n').map_or(0, |p| p + 1);
        let column = src[line_start..start].chars().count() + 1;
        ParseError {
            kind,
            span: Span::new(start, end),
            line,
            column,
            message: message.into(),
            hint: hint.into(),
        }
    }

    /// Render the error for a terminal: the message, the position, the source line and a
    /// caret under the span followed by the hint.
    ///
    /// ```
    /// use riskstl::stl::{parse, ParseOptions};
    /// let src = "G[0, 3 x >= 0";
    /// let err = parse(src, &ParseOptions::default()).unwrap_err();
    /// assert_eq!(
    ///     err.render(src),
    ///     "error: unclosed interval: expected ']', found 'x'\n \
    ///      --> line 1, column 2\n  \
    ///      |\n\
    ///      1 | G[0, 3 x >= 0\n  \
    ///      |  ^ expected ']' to close the interval opened here"
    /// );
    /// ```
    pub fn render(&self, src: &str) -> String {
        let start = clamp_to_char(src, self.span.start);
        let end = clamp_to_char(src, self.span.end.max(start));
        let line_start = src[..start].rfind('\n').map_or(0, |p| p + 1);
        let line_end = src[start..].find('\n').map_or(src.len(), |p| start + p);
        // A long line is cut to WINDOW characters either side of the span (a 10 MB
        // one-line input does not come back whole).
        const WINDOW: usize = 60;
        let from = src[line_start..start]
            .char_indices()
            .rev()
            .nth(WINDOW - 1)
            .map_or(line_start, |(i, _)| line_start + i);
        let span_end = end.min(line_end).max(start);
        let to = src[span_end..line_end]
            .char_indices()
            .nth(WINDOW)
            .map_or(line_end, |(i, _)| span_end + i);
        let to = if src[start..to].chars().count() > 3 * WINDOW {
            src[start..to]
                .char_indices()
                .nth(3 * WINDOW)
                .map_or(to, |(i, _)| start + i)
        } else {
            to
        };
        let (open, close) = (
            if from > line_start { "..." } else { "" },
            if to < line_end { "..." } else { "" },
        );
        let text = format!("{open}{}{close}", src[from..to].trim_end_matches('\r'));
        let num = self.line.to_string();
        let pad = " ".repeat(num.len());
        // Keep tabs so the caret lines up with the source line.
        let lead: String = " ".repeat(open.len())
            + &src[from..start]
                .chars()
                .map(|c| if c == '\t' { '\t' } else { ' ' })
                .collect::<String>();
        let width = src[start..span_end.min(to).max(start)]
            .chars()
            .count()
            .max(1);
        let mut caret = format!("{lead}{}", "^".repeat(width));
        if !self.hint.is_empty() {
            caret.push(' ');
            caret.push_str(&self.hint);
        }
        format!(
            "error: {}\n{pad}--> line {}, column {}\n{pad} |\n{num} | {text}\n{pad} | {caret}",
            super::print::clip(&self.message, 300),
            self.line,
            self.column
        )
    }
}

/// The largest char boundary `<= i` (and `<= src.len()`).
fn clamp_to_char(src: &str, i: usize) -> usize {
    let mut i = i.min(src.len());
    while !src.is_char_boundary(i) {
        i -= 1;
    }
    i
}
