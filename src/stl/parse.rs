//! Parser (SKELETON: to be implemented).
use super::ast::{Span, Spec};
use serde::{Deserialize, Serialize};

/// Options of [`parse`].
#[derive(Clone, Debug, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct ParseOptions {
    /// Sampling period: interval endpoints in time units are divided by it.
    pub dt: f64,
    /// When given, the allowed variable names in this order (unknown names are errors);
    /// otherwise variables are collected in order of first appearance.
    pub variables: Option<Vec<String>>,
    /// Maximum nesting depth.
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

/// What went wrong.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[non_exhaustive]
pub enum ParseErrorKind {
    /// Placeholder.
    Unexpected,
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
}

/// Parse a specification.
///
/// # Errors
/// A [`ParseError`] pointing at the mistake.
pub fn parse(_src: &str, _opts: &ParseOptions) -> Result<Spec, ParseError> {
    todo!("parser")
}
