//! STL -> MILP encoding of one receding-horizon problem (eq. mpc_prob with the
//! deterministic, possibly risk-tightened formula of Corollary 1 on the nominal
//! dynamics eq. x_det_sys).
//!
//! The program over the states `x_0..x_N` and inputs `u_{t0}..u_{N-1}` is
//!
//! ```text
//! min  input_l1 Σ|u| + Σ_goals w Σ_i |x_{s,i} - g_i| + input_quadratic Σ u² (- weight r)
//! s.t. x_t = past_t (t <= t0),  x_{t+1} = A_t x_t + B_t u_t + w̄ (t >= t0),
//!      x_t ∈ state box, u_t ∈ input box,
//!      r <= ρ(φ, 0)    (r ≡ 0 in satisfy mode; r >= 0 unless allowed negative)
//! ```
//!
//! where `r <= ρ(φ, 0)` is encoded with binaries only where a disjunction needs them
//! (Raman et al. 2014, stlpy's "fewer binaries"; see `logic`), big-M values from
//! interval bounds of the state box and the reachable set (see `bounds`), and
//! optionally the convex-hull formulation of disjunctions of polyhedra (see `hull`:
//! local hulls for disjunctions at one step, disaggregated trajectories with their
//! dynamics for disjunctions across steps such as `F[a,b]` of a region). On the paper's
//! first MPC step the root relaxation bound is 3.75 with big-M and 10.79 with the
//! trajectory hull, against an optimum of 13.06 (`cargo bench --bench encode`).
//! Predicates at the fixed steps `t <= t0` are constants and are folded, so the whole
//! formula is always encoded over its full length as BluSTL does.
//!
//! Conventions: the negated predicate `¬π` is encoded as `α(x_t) - margin(t) <= 0`
//! (the closure of the strict `< 0`); in robustness mode the optimum `r` equals
//! `ρ(φ, 0)` of the paper's robustness semantics.

mod bounds;
mod builder;
mod cost;
mod hull;
mod logic;

use super::model::{MilpError, MilpProblem, FEAS_TOL};
use crate::stl::Formula;
use crate::system::LinearSystem;
use builder::{Encoder, Ind, Plan};
use serde::{Deserialize, Serialize};

/// How disjunctions (∨, F, U) are encoded.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum DisjunctionEncoding {
    /// Big-M with per-constraint M from interval bounds.
    #[default]
    BigM,
    /// Convex-hull (extended) formulation of disjunctions of polyhedra: the local hull
    /// of the used state variables for disjunctions at one step (∨ of predicates), the
    /// hull of whole disaggregated trajectories with their dynamics for disjunctions
    /// across steps (F, U of polyhedra). Satisfy mode only (big-M in robustness mode).
    ConvexHull,
    /// The trajectory hull for disjunctions across steps, big-M for disjunctions at one
    /// step (a smaller LP with the same root bound on the paper's problem).
    TrajectoryHull,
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
    /// Robustness mode only: let `r` be negative (default `false`: `r >= 0` is
    /// required, so the program is infeasible when no plan satisfies the formula).
    pub allow_negative_robustness: bool,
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
    /// What was encoded (kept for [`StlMilp::warm_start`]).
    source: Box<Source>,
}

/// An owned copy of the encoded problem, to re-run the encoder as a valuation.
#[derive(Clone, Debug)]
struct Source {
    formula: Formula,
    system: LinearSystem,
    past: Vec<Vec<f64>>,
    horizon: usize,
    offset: Option<Vec<f64>>,
    cost: StlCost,
    settings: EncodeSettings,
}

/// Encode one horizon problem.
///
/// # Errors
/// [`MilpError::MissingBound`] when a big-M needs a bound that neither the state box nor
/// the reachable-set propagation gives; [`MilpError::Encoding`] for a formula not in NNF,
/// nested deeper than 200, a horizon shorter than `len(φ)`, mismatched dimensions or
/// non-finite data. An unsatisfiable specification is not an error: the program is
/// infeasible.
///
/// # Example
/// ```
/// use riskstl::milp::encode::{encode, EncodeSettings, HorizonProblem, StlCost};
/// use riskstl::stl::{Formula, Interval, Predicate};
/// use riskstl::system::LinearSystem;
/// use nalgebra::DMatrix;
/// // x_{t+1} = x_t + u_t, |u| <= 1, x in [-10, 10]; eventually within 3 steps x >= 2.
/// let sys = LinearSystem::new(
///     vec!["x".into()], vec!["u".into()], DMatrix::identity(1, 1), DMatrix::identity(1, 1), 1.0,
/// )?
/// .with_state_bounds(vec![(-10.0, 10.0)])?
/// .with_input_bounds(vec![(-1.0, 1.0)])?;
/// let reach = Formula::Pred(Predicate {
///     coeffs: vec![(0, 1.0)], constant: -2.0, margin: vec![], delta: None, origin: None,
/// });
/// let f = Formula::Eventually(Interval { a: 0, b: 3 }, Box::new(reach));
/// let past = vec![vec![0.0]];
/// let p = HorizonProblem { formula: &f, system: &sys, past: &past, horizon: 3, offset: None };
/// let cost = StlCost { input_l1: 1.0, ..Default::default() };
/// let milp = encode(&p, &cost, &EncodeSettings::default())?;
/// assert_eq!(milp.state_vars.len(), 4);
/// assert_eq!(milp.input_vars.len(), 3);
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
pub fn encode(
    p: &HorizonProblem<'_>,
    cost: &StlCost,
    settings: &EncodeSettings,
) -> Result<StlMilp, MilpError> {
    let enc = run(p, cost, settings, None)?;
    Ok(StlMilp {
        problem: enc.prob,
        state_vars: enc.state_vars,
        input_vars: enc.input_vars,
        robustness_var: enc.robustness_var,
        t0: enc.t0,
        source: Box::new(Source {
            formula: p.formula.clone(),
            system: p.system.clone(),
            past: p.past.to_vec(),
            horizon: p.horizon,
            offset: p.offset.map(|o| o.to_vec()),
            cost: cost.clone(),
            settings: settings.clone(),
        }),
    })
}

/// Build the program; with `plan`, also the value of every variable for that plan.
fn run<'p>(
    p: &'p HorizonProblem<'p>,
    cost: &StlCost,
    settings: &'p EncodeSettings,
    plan: Option<Plan<'_>>,
) -> Result<Encoder<'p>, MilpError> {
    let mut enc = Encoder::new(p, settings, plan)?;
    enc.add_robustness_target()?;
    enc.imply(p.formula, 0, Ind::ONE)?;
    enc.add_cost(cost)?;
    enc.prob.name = "stl-horizon".into();
    Ok(enc)
}

impl StlMilp {
    /// The states `x_t`, `t = 0..=horizon`, of a solution vector `x` (entries missing
    /// from a too-short `x` read as NaN).
    pub fn states(&self, x: &[f64]) -> Vec<Vec<f64>> {
        pick(&self.state_vars, x)
    }

    /// The inputs `u_t`, `t = t0..horizon`, of a solution vector `x`.
    pub fn inputs(&self, x: &[f64]) -> Vec<Vec<f64>> {
        pick(&self.input_vars, x)
    }

    /// A full variable vector for the plan (`states` for steps `0..=horizon`, `inputs`
    /// for steps `t0..horizon`): every auxiliary, indicator and binary is set to the
    /// value the encoding intends (the first satisfied disjunct is chosen). Returns
    /// `None` when the vector is not feasible (within tolerance), e.g. because the plan
    /// violates the formula, the dynamics or a bound, or has the wrong shape. The check
    /// is relative, `FEAS_TOL · (1 + max |value|)`, as the encoder's folds (docs/milp.md,
    /// "Tolerance policy").
    pub fn warm_start(&self, states: &[Vec<f64>], inputs: &[Vec<f64>]) -> Option<Vec<f64>> {
        let s = &self.source;
        let p = HorizonProblem {
            formula: &s.formula,
            system: &s.system,
            past: &s.past,
            horizon: s.horizon,
            offset: s.offset.as_deref(),
        };
        let enc = run(&p, &s.cost, &s.settings, Some((states, inputs))).ok()?;
        let values = enc.values?;
        let tol = FEAS_TOL * (1.0 + values.iter().fold(0.0_f64, |m, v| m.max(v.abs())));
        (values.len() == self.problem.vars.len() && self.problem.max_violation(&values) <= tol)
            .then_some(values)
    }

    /// Number of binary variables.
    pub fn n_binaries(&self) -> usize {
        self.problem.n_integer()
    }
}

fn pick(vars: &[Vec<usize>], x: &[f64]) -> Vec<Vec<f64>> {
    vars.iter()
        .map(|row| {
            row.iter()
                .map(|&j| x.get(j).copied().unwrap_or(f64::NAN))
                .collect()
        })
        .collect()
}
