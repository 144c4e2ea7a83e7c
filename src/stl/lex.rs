//! Tokenizer for the STL text syntax (see `docs/syntax.md`).
//!
//! Turns the source into a flat list of [`Token`]s with byte spans. Words (identifiers and
//! keywords) are ASCII `[A-Za-z_][A-Za-z0-9_]*`; the parser decides which words are
//! keywords. Unicode operator spellings (`¬ ∧ ∨ → ≥ ≤ □ ◇ ⊤ ⊥ δ −`) are mapped to the same
//! tokens as their ASCII forms. `#` starts a comment that runs to the end of the line.

use super::ast::Span;
use super::parse_error::{ParseError, ParseErrorKind};

/// What a token is.
#[derive(Clone, Debug, PartialEq)]
pub(crate) enum Tok {
    /// A number literal (already converted; always finite).
    Num(f64),
    /// An identifier or keyword.
    Word(String),
    LParen,
    RParen,
    LBracket,
    RBracket,
    Comma,
    Semi,
    Assign,
    Ge,
    Gt,
    Le,
    Lt,
    Plus,
    Minus,
    Star,
    Slash,
    Not,
    And,
    Or,
    Implies,
    /// `□`
    Box,
    /// `◇`
    Diamond,
    /// `⊤`
    Top,
    /// `⊥`
    Bottom,
    /// `δ`
    Delta,
    /// End of input.
    Eof,
}

impl Tok {
    /// How the token reads in messages.
    pub(crate) fn describe(&self) -> String {
        match self {
            Tok::Num(x) => format!("number '{}'", super::print::short(*x)),
            Tok::Word(w) => format!("'{}'", super::print::clip(w, 60)),
            Tok::Eof => "end of input".to_string(),
            other => format!("'{}'", other.symbol()),
        }
    }

    fn symbol(&self) -> &'static str {
        match self {
            Tok::LParen => "(",
            Tok::RParen => ")",
            Tok::LBracket => "[",
            Tok::RBracket => "]",
            Tok::Comma => ",",
            Tok::Semi => ";",
            Tok::Assign => "=",
            Tok::Ge => ">=",
            Tok::Gt => ">",
            Tok::Le => "<=",
            Tok::Lt => "<",
            Tok::Plus => "+",
            Tok::Minus => "-",
            Tok::Star => "*",
            Tok::Slash => "/",
            Tok::Not => "!",
            Tok::And => "&",
            Tok::Or => "|",
            Tok::Implies => "->",
            Tok::Box => "□",
            Tok::Diamond => "◇",
            Tok::Top => "⊤",
            Tok::Bottom => "⊥",
            Tok::Delta => "δ",
            _ => "?",
        }
    }
}

/// A token and where it is.
#[derive(Clone, Debug, PartialEq)]
pub(crate) struct Token {
    pub tok: Tok,
    pub span: Span,
}

/// Split `src` into tokens; the last one is always [`Tok::Eof`].
pub(crate) fn tokenize(src: &str) -> Result<Vec<Token>, ParseError> {
    let mut out = Vec::new();
    let bytes = src.as_bytes();
    let mut i = 0;
    while i < src.len() {
        let c = match src[i..].chars().next() {
            Some(c) => c,
            None => break,
        };
        if c.is_whitespace() {
            i += c.len_utf8();
            continue;
        }
        if c == '#' {
            while i < src.len() && bytes[i] != b'\n' {
                i += 1;
            }
            continue;
        }
        let start = i;
        if c.is_ascii_digit() || (c == '.' && bytes.get(i + 1).is_some_and(u8::is_ascii_digit)) {
            let (tok, end) = number(src, start)?;
            out.push(Token {
                tok,
                span: Span::new(start, end),
            });
            i = end;
            continue;
        }
        if c.is_ascii_alphabetic() || c == '_' {
            let mut end = i;
            while end < src.len() && (bytes[end].is_ascii_alphanumeric() || bytes[end] == b'_') {
                end += 1;
            }
            out.push(Token {
                tok: Tok::Word(src[start..end].to_string()),
                span: Span::new(start, end),
            });
            i = end;
            continue;
        }
        let next = src[i + c.len_utf8()..].chars().next();
        let (tok, len) = match (c, next) {
            ('>', Some('=')) => (Tok::Ge, 2),
            ('<', Some('=')) => (Tok::Le, 2),
            ('-', Some('>')) => (Tok::Implies, 2),
            ('=', Some('>')) => (Tok::Implies, 2),
            ('&', Some('&')) => (Tok::And, 2),
            ('|', Some('|')) => (Tok::Or, 2),
            ('>', _) => (Tok::Gt, 1),
            ('<', _) => (Tok::Lt, 1),
            ('=', _) => (Tok::Assign, 1),
            ('-' | '−', _) => (Tok::Minus, c.len_utf8()),
            ('+', _) => (Tok::Plus, 1),
            ('*' | '·', _) => (Tok::Star, c.len_utf8()),
            ('/', _) => (Tok::Slash, 1),
            ('(', _) => (Tok::LParen, 1),
            (')', _) => (Tok::RParen, 1),
            ('[', _) => (Tok::LBracket, 1),
            (']', _) => (Tok::RBracket, 1),
            (',', _) => (Tok::Comma, 1),
            (';', _) => (Tok::Semi, 1),
            ('!' | '¬', _) => (Tok::Not, c.len_utf8()),
            ('&' | '∧', _) => (Tok::And, c.len_utf8()),
            ('|' | '∨', _) => (Tok::Or, c.len_utf8()),
            ('→' | '⇒', _) => (Tok::Implies, c.len_utf8()),
            ('≥', _) => (Tok::Ge, c.len_utf8()),
            ('≤', _) => (Tok::Le, c.len_utf8()),
            ('□' | '◻' | '■', _) => (Tok::Box, c.len_utf8()),
            ('◇' | '◊' | '⋄', _) => (Tok::Diamond, c.len_utf8()),
            ('⊤', _) => (Tok::Top, c.len_utf8()),
            ('⊥', _) => (Tok::Bottom, c.len_utf8()),
            ('δ', _) => (Tok::Delta, c.len_utf8()),
            _ => {
                return Err(ParseError::new(
                    src,
                    ParseErrorKind::UnexpectedCharacter,
                    Span::new(start, start + c.len_utf8()),
                    format!("unexpected character '{c}'"),
                    "this character is not part of the STL syntax",
                ))
            }
        };
        out.push(Token {
            tok,
            span: Span::new(start, start + len),
        });
        i += len;
    }
    // The end sits right after the last token, so "expected more" errors point there
    // rather than at trailing comments or blank lines.
    let end = out.last().map_or(0, |t| t.span.end);
    out.push(Token {
        tok: Tok::Eof,
        span: Span::new(end, end),
    });
    Ok(out)
}

/// Lex a number literal `digits [. digits] [(e|E) [+-] digits]` starting at `start`.
fn number(src: &str, start: usize) -> Result<(Tok, usize), ParseError> {
    let bytes = src.as_bytes();
    let digits = |mut j: usize| {
        while j < bytes.len() && bytes[j].is_ascii_digit() {
            j += 1;
        }
        j
    };
    let mut end = digits(start);
    if end < bytes.len() && bytes[end] == b'.' {
        end = digits(end + 1);
    }
    if end < bytes.len() && (bytes[end] == b'e' || bytes[end] == b'E') {
        let mut j = end + 1;
        if j < bytes.len() && (bytes[j] == b'+' || bytes[j] == b'-') {
            j += 1;
        }
        let k = digits(j);
        if k == j {
            return Err(ParseError::new(
                src,
                ParseErrorKind::InvalidNumber,
                Span::new(start, k),
                format!(
                    "invalid number '{}'",
                    super::print::clip(&src[start..k], 60)
                ),
                "an exponent needs digits, e.g. 1e-3",
            ));
        }
        end = k;
    }
    // A second '.' or a letter glued to the number is a malformed literal.
    let mut bad = end;
    while bad < bytes.len() && (bytes[bad].is_ascii_alphanumeric() || bytes[bad] == b'.') {
        bad += 1;
    }
    if bad > end {
        return Err(ParseError::new(
            src,
            ParseErrorKind::InvalidNumber,
            Span::new(start, bad),
            format!(
                "invalid number '{}'",
                super::print::clip(&src[start..bad], 60)
            ),
            "write a product with '*', e.g. 2*x",
        ));
    }
    let text = &src[start..end];
    match text.parse::<f64>() {
        Ok(x) if x.is_finite() => Ok((Tok::Num(x), end)),
        _ => Err(ParseError::new(
            src,
            ParseErrorKind::NumberOutOfRange,
            Span::new(start, end),
            format!("number '{text}' is too large"),
            "numbers must be finite 64-bit floats",
        )),
    }
}
