//! Discrete-time traces (SKELETON).
use serde::{Deserialize, Serialize};

/// A discrete-time trace: `data[t * variables.len() + i]` is variable `i` at step `t`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Trace {
    /// Column names.
    pub variables: Vec<String>,
    /// Row-major samples.
    pub data: Vec<f64>,
}

impl Trace {
    /// Number of steps.
    pub fn len(&self) -> usize {
        if self.variables.is_empty() {
            0
        } else {
            self.data.len() / self.variables.len()
        }
    }
    /// True when there are no steps.
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }
    /// The state at step `t`.
    pub fn row(&self, t: usize) -> &[f64] {
        let n = self.variables.len();
        &self.data[t * n..(t + 1) * n]
    }
}
