//! The serialisable scenario description (the JSON format of `docs/scenario.md`).
//!
//! Every struct rejects unknown fields so that a typo is an error rather than a silently
//! ignored setting. Times are in seconds; they are converted to steps by
//! [`Scenario::prepare`](super::Scenario::prepare).

use crate::milp::encode::DisjunctionEncoding;
use crate::milp::BnbSettings;
use crate::risk::TighteningMethod;
use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;

/// A closed-loop control problem: agents, disturbance, specification, controller, cost,
/// solver limits and the Monte Carlo set-up.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Scenario {
    /// Short name.
    pub name: String,
    /// Free text (every modelling choice of a preset is documented here).
    #[serde(default)]
    pub description: String,
    /// Step of the true (simulated) system in seconds (0.1 in the paper).
    pub model_step: f64,
    /// Control period in seconds, an integer multiple of `model_step` (0.2 in the paper).
    /// The formula's time bounds are divided by it.
    pub control_period: f64,
    /// The agents; their states are stacked in this order.
    pub agents: Vec<Agent>,
    /// Additive disturbance on the true system (`null`: deterministic).
    #[serde(default)]
    pub disturbance: Option<DisturbanceSpec>,
    /// The specification text (with its `let` definitions), in the variables of the agents.
    pub formula: String,
    /// Risk bounds δ per definition name and a default.
    #[serde(default)]
    pub risk_bounds: RiskBounds,
    /// How the risk-tightened controller computes its margins.
    #[serde(default)]
    pub tightening: TighteningSpec,
    /// Receding-horizon settings.
    #[serde(default)]
    pub mpc: MpcSpec,
    /// The MPC objective.
    pub cost: CostSpec,
    /// Branch-and-bound limits.
    #[serde(default)]
    pub solver: BnbSettings,
    /// Monte Carlo runs per controller type.
    #[serde(default = "default_runs")]
    pub runs: usize,
    /// Seed of the Monte Carlo experiment (run `i` uses a seed derived from it and `i`):
    /// a number, or a decimal string for seeds beyond 2^53 − 1 ([`crate::sim::seed`]).
    #[serde(default, with = "crate::sim::seed")]
    pub seed: u64,
}

fn default_runs() -> usize {
    100
}

/// One agent: dynamics, initial state, bounds.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Agent {
    /// Suffix appended to the state and input names ("1" gives `x1, y1, vx1, vy1`).
    #[serde(default)]
    pub name: String,
    /// The dynamics, discrete-time at `model_step`.
    pub dynamics: Dynamics,
    /// Initial state, one entry per state of the dynamics.
    pub initial_state: Vec<f64>,
    /// `[lower, upper]` per input, `null` for an unbounded side (default: unbounded).
    #[serde(default)]
    pub input_bounds: Option<Vec<(Option<f64>, Option<f64>)>>,
    /// `[lower, upper]` per state, `null` for an unbounded side (default: unbounded).
    #[serde(default)]
    pub state_bounds: Option<Vec<(Option<f64>, Option<f64>)>>,
    /// Indices (within this agent's states) of the planar position used by plots
    /// (default `[0, 1]`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub position: Option<[usize; 2]>,
}

/// Agent dynamics: a preset or explicit discrete-time matrices.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, rename_all = "kebab-case")]
pub enum Dynamics {
    /// States `x, y, vx, vy`, inputs `ax, ay`; exact zero-order-hold discretisation:
    /// `p+ = p + dt v + dt²/2 a`, `v+ = v + dt a`. (kebab-case would write `2d` unseparated.)
    #[serde(rename = "double-integrator-2d")]
    DoubleIntegrator2d,
    /// States `x, y`, inputs `vx, vy`: `p+ = p + dt v`.
    SingleIntegrator,
    /// Explicit matrices.
    Matrices(MatrixDynamics),
}

/// Explicit discrete-time dynamics `x+ = A x + B u` at the model step.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct MatrixDynamics {
    /// State names (before the agent suffix).
    pub states: Vec<String>,
    /// Input names (before the agent suffix).
    pub inputs: Vec<String>,
    /// `A`, row-major (`n` rows of `n` entries).
    pub a: Vec<Vec<f64>>,
    /// `B`, row-major (`n` rows of `m` entries).
    pub b: Vec<Vec<f64>>,
}

/// The distribution family of the disturbance.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, rename_all = "kebab-case")]
pub enum Distribution {
    /// Gaussian.
    Gaussian,
    /// Student-t scaled to the given covariance.
    StudentT {
        /// Degrees of freedom, > 2.
        nu: f64,
    },
    /// Uniform scaled to the given covariance.
    Uniform,
}

/// An i.i.d. additive disturbance drawn at every model step.
///
/// Give either `variance` (with `states`: a diagonal covariance on those states, zero
/// elsewhere) or a full `covariance` over all stacked states.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct DisturbanceSpec {
    /// Family.
    pub distribution: Distribution,
    /// Variance per disturbed state (with `states`).
    #[serde(default)]
    pub variance: Option<f64>,
    /// Names of the disturbed states (default: all states).
    #[serde(default)]
    pub states: Option<Vec<String>>,
    /// Full covariance (`n × n`, all stacked states), instead of `variance`.
    #[serde(default)]
    pub covariance: Option<Vec<Vec<f64>>>,
    /// Mean over all stacked states (default zero).
    #[serde(default)]
    pub mean: Option<Vec<f64>>,
}

/// Risk bounds: `definitions` maps a `let` name to δ; predicates whose innermost definition
/// has an entry take it (overriding a `[delta = ..]` annotation in the text); other
/// predicates keep their annotation, else take `default`.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RiskBounds {
    /// δ for predicates without any other bound (default 0.1, the tightening default).
    #[serde(default)]
    pub default: Option<f64>,
    /// δ per definition name.
    #[serde(default)]
    pub definitions: BTreeMap<String, f64>,
}

/// Tightening of the risk-aware (Type 2) controller.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct TighteningSpec {
    /// Margin formula (default `dr-var`, Lemma 1).
    #[serde(default)]
    pub method: TighteningMethod,
    /// Prediction time in seconds after which margins stop growing (`null`: never).
    #[serde(default)]
    pub saturate_after: Option<f64>,
    /// Samples of the `empirical` method.
    #[serde(default = "default_samples")]
    pub samples: usize,
}

fn default_samples() -> usize {
    10_000
}

impl Default for TighteningSpec {
    fn default() -> Self {
        TighteningSpec {
            method: TighteningMethod::DrVar,
            saturate_after: None,
            samples: default_samples(),
        }
    }
}

/// Receding-horizon settings.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct MpcSpec {
    /// Plan length in seconds beyond the current step; the plan always reaches at least
    /// the end of the formula, `len(φ)` (`null`: exactly to `len(φ)`, a shrinking horizon).
    #[serde(default)]
    pub horizon: Option<f64>,
    /// Encoding of disjunctions.
    #[serde(default)]
    pub encoding: DisjunctionEncoding,
}

/// `input_l1 Σ_t ‖u_t‖₁ + Σ goals + input_quadratic Σ_t ‖u_t‖²`.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct CostSpec {
    /// Weight of the input 1-norm.
    #[serde(default)]
    pub input_l1: f64,
    /// Goal distance terms.
    #[serde(default)]
    pub goals: Vec<GoalSpec>,
    /// Weight of the quadratic input cost (0 keeps the problem a MILP).
    #[serde(default)]
    pub input_quadratic: f64,
}

/// `weight · Σ_i |x_i(t) − point_i|` at one step.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct GoalSpec {
    /// State names.
    pub states: Vec<String>,
    /// Goal coordinates, one per state.
    pub point: Vec<f64>,
    /// Weight (>= 0).
    pub weight: f64,
    /// Time in seconds at which the distance is charged (`null`: the plan's last step).
    #[serde(default)]
    pub at: Option<f64>,
}
