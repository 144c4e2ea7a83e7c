//! STL -> MILP encoding (SKELETON).
use super::model::{MilpError, MilpProblem};
use crate::stl::Formula;
use crate::system::LinearSystem;
use serde::{Deserialize, Serialize};

/// How disjunctions (∨, F, U) are encoded.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum DisjunctionEncoding {
    /// Big-M with per-constraint M from interval bounds.
    #[default]
    BigM,
    /// Convex-hull (extended) formulation.
    ConvexHull,
}

/// Satisfaction constraints only, or robustness maximisation.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum EncodeMode {
    /// The formula must hold (boolean encoding).
    #[default]
    Satisfy,
    /// A robustness variable r (r >= 0 required) with `-weight * r` added to the objective.
    Robustness {
        /// Objective weight of the robustness.
        weight: f64,
    },
}

/// Encoder settings.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct EncodeSettings {
    /// Disjunction encoding.
    pub disjunction: DisjunctionEncoding,
    /// Mode.
    pub mode: EncodeMode,
}

/// 1-norm distance of some states to a goal point.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct GoalCost {
    /// State indices.
    pub variables: Vec<usize>,
    /// Goal coordinates, one per state index.
    pub point: Vec<f64>,
    /// Weight.
    pub weight: f64,
    /// Absolute step at which the distance is charged (`None`: the last step).
    pub step: Option<usize>,
}

/// Cost `input_l1 * Σ_t |u_t|_1 + goal terms + input_quadratic * Σ_t |u_t|^2`.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct StlCost {
    /// Weight of the input 1-norm.
    pub input_l1: f64,
    /// Goal distance terms.
    pub goals: Vec<GoalCost>,
    /// Weight of a quadratic input cost (0 for a pure MILP).
    pub input_quadratic: f64,
}

/// One receding-horizon problem: the formula over absolute steps `0..=horizon`, the
/// states of steps `0..=t0` fixed to `past` (the last being the observed state), the
/// inputs of steps `t0..horizon` free.
#[derive(Clone, Debug)]
pub struct HorizonProblem<'a> {
    /// The (NNF, possibly tightened) formula.
    pub formula: &'a Formula,
    /// The nominal model (states and inputs bounds are used for big-M).
    pub system: &'a LinearSystem,
    /// Observed states of steps `0..=t0`.
    pub past: &'a [Vec<f64>],
    /// Last step of the plan (at least `formula.horizon()`).
    pub horizon: usize,
    /// Additive constant per step in the nominal dynamics (the disturbance mean), if any.
    pub offset: Option<&'a [f64]>,
}

/// An encoded program and where its states and inputs live.
#[derive(Clone, Debug)]
pub struct StlMilp {
    /// The program.
    pub problem: MilpProblem,
    /// `state_vars[t][i]`: variable of state `i` at absolute step `t`, `t = 0..=horizon`.
    pub state_vars: Vec<Vec<usize>>,
    /// `input_vars[k][j]`: variable of input `j` at absolute step `t0 + k`.
    pub input_vars: Vec<Vec<usize>>,
    /// The robustness variable in robustness mode.
    pub robustness_var: Option<usize>,
    /// First free step `t0`.
    pub t0: usize,
}

/// Encode one horizon problem.
///
/// # Errors
/// [`MilpError::MissingBound`] when big-M needs a bound that is not given, or
/// [`MilpError::Encoding`].
pub fn encode(
    _p: &HorizonProblem<'_>,
    _cost: &StlCost,
    _settings: &EncodeSettings,
) -> Result<StlMilp, MilpError> {
    todo!("encode")
}
