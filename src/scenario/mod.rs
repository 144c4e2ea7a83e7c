//! Serialisable problem descriptions and the built-in presets (the paper's experiment).
//!
//! A [`Scenario`] (JSON, documented in `docs/scenario.md`) describes agents with linear
//! dynamics `X_{t+1} = A X_t + B u_t + W_t` (eq. dts_lin_sys) simulated at `model_step`,
//! an STL specification with risk bounds δ per named part, the receding-horizon
//! controller of eq. mpc_prob run every `control_period`, its cost, solver limits and the
//! Monte Carlo set-up. [`Scenario::prepare`] validates everything once and returns a
//! [`Prepared`] problem: the stacked true system, the control model over one control
//! period (`A^n`, `Σ A^i B`, with the disturbance aggregated the same way), the formula in
//! negation normal form with its risk bounds, and all times converted to steps. Every
//! error names the offending field by its path (`agents[1].initial_state`).
//!
//! ```
//! use riskstl::scenario::{preset, PRESETS};
//! assert!(PRESETS.contains(&"paper"));
//! let paper = preset("paper").unwrap();
//! assert_eq!(paper.agents.len(), 2);
//! ```

pub mod build;
pub mod format;
pub mod prepare;
pub mod presets;

pub use format::{
    Agent, CostSpec, Distribution, DisturbanceSpec, Dynamics, GoalSpec, MatrixDynamics, MpcSpec,
    RiskBounds, Scenario, TighteningSpec,
};
pub use prepare::{definition_deltas, Prepared, MAX_PLAN_STEPS, STEP_TOLERANCE};
pub use presets::{preset, preset_json, PRESETS};

use serde::{Deserialize, Serialize};

/// A scenario that cannot be used, with the path of the offending field.
#[derive(Clone, Debug, PartialEq, Eq, Serialize, Deserialize, thiserror::Error)]
#[error("{field}: {message}")]
pub struct ScenarioError {
    /// Path of the field, e.g. `agents[1].initial_state` (empty for the whole document).
    pub field: String,
    /// What is wrong.
    pub message: String,
}

impl ScenarioError {
    /// An error at `field`.
    pub fn new(field: impl Into<String>, message: impl Into<String>) -> Self {
        ScenarioError {
            field: field.into(),
            message: message.into(),
        }
    }
}

impl Scenario {
    /// Read a scenario from JSON text (unknown fields are errors).
    ///
    /// # Errors
    /// A [`ScenarioError`] whose `field` is the JSON path where reading stopped
    /// (`mpc.horizon_steps` for an unknown field, `agents[0].initial_state[1]` for a
    /// wrong type; empty for malformed JSON or a problem with the whole document), with
    /// the line and column in the message.
    pub fn from_json(text: &str) -> Result<Scenario, ScenarioError> {
        let de = &mut serde_json::Deserializer::from_str(text);
        serde_path_to_error::deserialize(de).map_err(|e| {
            let path = e.path().to_string();
            // a map key in the path can be as long as the input
            let field = if path == "." {
                String::new()
            } else {
                crate::stl::print::clip(&path, 200)
            };
            // a serde message quotes the offending value, which may be megabytes long
            let message = crate::stl::print::clip(&e.into_inner().to_string(), 300);
            ScenarioError::new(field, message)
        })
    }

    /// Pretty JSON text of the scenario.
    ///
    /// # Errors
    /// Never in practice (all fields are serialisable); kept as a `Result` for the
    /// JSON layer.
    pub fn to_json(&self) -> Result<String, ScenarioError> {
        serde_json::to_string_pretty(self).map_err(|e| ScenarioError::new("", e.to_string()))
    }
}
