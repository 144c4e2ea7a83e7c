//! Signal Temporal Logic: text -> [`Spec`] (parse, with spans in errors), printing,
//! negation normal form, `len(φ)`, and boolean / robustness semantics on discrete-time
//! traces (Section III of the paper).

pub mod ast;
pub mod eval;
pub mod nnf;
pub mod parse;
pub mod print;
pub mod trace;

pub use ast::{Definition, Formula, Interval, Predicate, Span, Spec};
pub use eval::{robustness, robustness_signal, satisfied, EvalError};
pub use parse::{parse, ParseError, ParseErrorKind, ParseOptions};
pub use trace::Trace;
