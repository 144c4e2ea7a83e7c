//! Signal Temporal Logic: text -> [`Spec`] (parse, with spans in errors), printing,
//! negation normal form, `len(φ)`, and boolean / robustness semantics on discrete-time
//! traces (Section III of the paper, eq. stl_grammar).
//!
//! ```
//! use riskstl::stl::{parse, robustness, satisfied, ParseOptions, Trace};
//! let spec = parse("G[0,2] x >= 0 & F[0,2] x >= 2", &ParseOptions::default()).unwrap();
//! let trace = Trace::new(vec!["x".into()], vec![1.0, 3.0, 0.5]).unwrap();
//! assert_eq!(robustness(&spec.formula, &trace, 0).unwrap(), 0.5);
//! assert!(satisfied(&spec.formula, &trace, 0).unwrap());
//! ```

mod arith;
pub mod ast;
pub mod eval;
mod expr;
mod lex;
pub mod nnf;
pub mod parse;
mod parse_error;
pub mod print;
pub mod trace;
mod visit;
mod window;

pub use ast::{Definition, Formula, Interval, Predicate, Span, Spec};
pub use eval::{robustness, robustness_signal, satisfied, satisfied_signal, EvalError};
pub use parse::{parse, ParseError, ParseErrorKind, ParseOptions};
pub use print::FormulaDisplay;
pub use trace::{Trace, TraceError};
