//! Linear (time-varying) systems (SKELETON).
use nalgebra::{DMatrix, DVector};

/// Errors of the system layer.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum SystemError {
    /// Matrix or vector dimensions do not agree.
    #[error("dimension mismatch: {0}")]
    Dimension(String),
    /// A NaN or infinite entry.
    #[error("non-finite value in {0}")]
    NonFinite(String),
    /// A covariance that is not symmetric positive semidefinite.
    #[error("covariance is not symmetric positive semidefinite: {0}")]
    NotPsd(String),
    /// Any other invalid parameter.
    #[error("invalid parameter: {0}")]
    Invalid(String),
}

/// A discrete-time linear system with named states and inputs.
#[derive(Clone, Debug, PartialEq)]
pub struct LinearSystem {
    /// State names (formula variables).
    pub variables: Vec<String>,
    /// Input names.
    pub inputs: Vec<String>,
    /// `A_t`; one entry means time-invariant, otherwise the last entry holds after the end.
    pub a: Vec<DMatrix<f64>>,
    /// `B_t`, same convention.
    pub b: Vec<DMatrix<f64>>,
    /// Step in seconds.
    pub dt: f64,
    /// Box bounds per state (may be infinite).
    pub state_bounds: Vec<(f64, f64)>,
    /// Box bounds per input (may be infinite).
    pub input_bounds: Vec<(f64, f64)>,
}

impl LinearSystem {
    /// A time-invariant system with infinite bounds.
    ///
    /// # Errors
    /// [`SystemError`] on mismatched dimensions or non-finite entries.
    pub fn new(
        _variables: Vec<String>,
        _inputs: Vec<String>,
        _a: DMatrix<f64>,
        _b: DMatrix<f64>,
        _dt: f64,
    ) -> Result<Self, SystemError> {
        todo!()
    }

    /// Number of states.
    pub fn n_states(&self) -> usize {
        self.variables.len()
    }

    /// Number of inputs.
    pub fn n_inputs(&self) -> usize {
        self.inputs.len()
    }

    /// `A_t`.
    pub fn a_at(&self, t: usize) -> &DMatrix<f64> {
        &self.a[t.min(self.a.len() - 1)]
    }

    /// `B_t`.
    pub fn b_at(&self, t: usize) -> &DMatrix<f64> {
        &self.b[t.min(self.b.len() - 1)]
    }

    /// One step `A_t x + B_t u + w`.
    pub fn step(
        &self,
        t: usize,
        x: &DVector<f64>,
        u: &DVector<f64>,
        w: &DVector<f64>,
    ) -> DVector<f64> {
        self.a_at(t) * x + self.b_at(t) * u + w
    }
}
