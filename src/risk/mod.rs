//! Risk: measures (Section II), STL risk semantics (Definition 1), push-down to atomic
//! predicates (Theorem 1), and risk-tightened predicates (Definition 2, Lemma 1).

pub mod gaussian;
pub mod measures;
pub mod pushdown;
pub mod semantics;
pub mod tighten;
pub mod walk;

pub use measures::{RiskError, RiskMeasure};
pub use tighten::{tighten, MarginEntry, Tightened, TighteningMethod, TighteningSettings};
