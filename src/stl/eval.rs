//! Boolean and robustness semantics (SKELETON).
use super::ast::Formula;
use super::trace::Trace;

/// Evaluation error.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum EvalError {
    /// The trace is shorter than the formula needs.
    #[error("trace has {have} steps but the formula needs {need}")]
    TraceTooShort {
        /// needed
        need: usize,
        /// available
        have: usize,
    },
}

/// Robustness at step `t`.
///
/// # Errors
/// [`EvalError::TraceTooShort`].
pub fn robustness(_f: &Formula, _trace: &Trace, _t: usize) -> Result<f64, EvalError> {
    todo!()
}

/// Robustness at every step where it is defined.
///
/// # Errors
/// [`EvalError::TraceTooShort`].
pub fn robustness_signal(_f: &Formula, _trace: &Trace) -> Result<Vec<f64>, EvalError> {
    todo!()
}

/// Boolean satisfaction at step `t`.
///
/// # Errors
/// [`EvalError::TraceTooShort`].
pub fn satisfied(_f: &Formula, _trace: &Trace, _t: usize) -> Result<bool, EvalError> {
    todo!()
}
