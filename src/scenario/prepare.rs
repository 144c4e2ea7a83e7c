//! Validation of a [`Scenario`] into a [`Prepared`] problem: the system models, the parsed
//! and risk-annotated formula, and every setting converted from seconds to steps.

use super::build::{disturbance, stacked_system};
use super::format::Scenario;
use super::ScenarioError;
use crate::milp::encode::{EncodeSettings, GoalCost, StlCost};
use crate::milp::MilpError;
use crate::mpc::{build_step_problem, ControllerKind, MpcError, MpcProblem};
use crate::risk::TighteningSettings;
use crate::sim::violations::{collect_checks, reported_definitions};
use crate::sim::ClosedLoopProblem;
use crate::stl::{parse, ParseOptions, Predicate, Spec};
use crate::system::LinearSystem;
use std::collections::BTreeMap;

/// Relative tolerance when a time in seconds must be a multiple of a step.
pub const STEP_TOLERANCE: f64 = 1e-9;

/// The longest plan a scenario may ask for, in control steps: `len(φ)` and
/// `len(φ) + mpc.horizon` (the last plan's end) must not exceed it. A closed-loop run
/// solves `len(φ)` MILPs whose size grows with the plan length; at 1000 steps one LP
/// relaxation already has ~6000 variables per agent, and a run takes minutes on a
/// 2-core machine (docs/scenario.md, "Limits").
pub const MAX_PLAN_STEPS: usize = 1000;

/// A validated scenario, ready to simulate: the closed-loop problem (which contains the
/// controller's problem) and what the front ends and figures show about it.
#[derive(Clone, Debug)]
pub struct Prepared {
    /// The scenario as given.
    pub scenario: Scenario,
    /// The parsed specification (risk bounds applied to its predicates).
    pub spec: Spec,
    /// Position indices (into the stacked state) of each agent, for plots.
    pub positions: Vec<[usize; 2]>,
    /// The closed loop: the MPC problem (`problem.mpc`), the true system, the initial
    /// state, the seed and the risk checks.
    pub problem: ClosedLoopProblem,
}

fn err(field: impl Into<String>, message: impl Into<String>) -> ScenarioError {
    ScenarioError::new(field, message)
}

/// `seconds / step` as an integer, or an error naming `field`.
pub(crate) fn to_steps(seconds: f64, step: f64, field: &str) -> Result<usize, ScenarioError> {
    if !seconds.is_finite() || seconds < 0.0 {
        return Err(err(field, "must be a finite number of seconds >= 0"));
    }
    let k = (seconds / step).round();
    if (k * step - seconds).abs() > STEP_TOLERANCE * seconds.max(step) || k > 1e6 {
        return Err(err(
            field,
            format!("{seconds} s is not a multiple of the control period {step} s"),
        ));
    }
    Ok(k as usize)
}

fn check_delta(d: f64, field: &str) -> Result<(), ScenarioError> {
    if d.is_finite() && d > 0.0 && d < 1.0 {
        Ok(())
    } else {
        Err(err(field, format!("risk bound {d} is not in (0, 1)")))
    }
}

/// `len(φ)` and the last plan's end within [`MAX_PLAN_STEPS`].
fn check_plan_length(
    steps: usize,
    plan_steps: Option<usize>,
    cp: f64,
) -> Result<(), ScenarioError> {
    if steps > MAX_PLAN_STEPS {
        return Err(err(
            "formula",
            format!(
                "len(φ) is {steps} control steps ({} s at {cp} s); at most {MAX_PLAN_STEPS} \
                 are supported (shorten the time bounds or lengthen control_period)",
                steps as f64 * cp
            ),
        ));
    }
    let end = steps
        .saturating_sub(1)
        .saturating_add(plan_steps.unwrap_or(0));
    if end > MAX_PLAN_STEPS {
        return Err(err(
            "mpc.horizon",
            format!(
                "plans would end at step {end}; len(φ) - 1 + mpc.horizon must be at most \
                 {MAX_PLAN_STEPS} control steps"
            ),
        ));
    }
    Ok(())
}

/// Encode the first step's problem once (nominal controller, from the initial state):
/// a problem that can never be built (a big-M without a bound: a disjunction over
/// states with no state or input bounds) is an error here, not a run of zero-input
/// fallbacks.
fn check_buildable(mpc: &MpcProblem, x0: &[f64]) -> Result<(), ScenarioError> {
    match build_step_problem(mpc, ControllerKind::Nominal, 0, &[x0.to_vec()]) {
        Err(MpcError::Milp(e @ MilpError::MissingBound(_))) => Err(err(
            "agents",
            format!("the control problem cannot be built: {e}"),
        )),
        Err(MpcError::Milp(e @ MilpError::Encoding(_))) => Err(err(
            "formula",
            format!("the control problem cannot be built: {e}"),
        )),
        _ => Ok(()),
    }
}

impl Scenario {
    /// Validate and build the problem.
    ///
    /// # Errors
    /// A [`ScenarioError`] whose `field` is the path of the offending entry, e.g.
    /// `agents[1].initial_state` or `cost.goals[0].states[1]`.
    pub fn prepare(&self) -> Result<Prepared, ScenarioError> {
        let ms = self.model_step;
        if !ms.is_finite() || ms <= 0.0 {
            return Err(err("model_step", "must be a finite number of seconds > 0"));
        }
        let cp = self.control_period;
        if !cp.is_finite() || cp <= 0.0 {
            return Err(err(
                "control_period",
                "must be a finite number of seconds > 0",
            ));
        }
        let ratio = (cp / ms).round();
        if !(1.0..=1000.0).contains(&ratio) || (ratio * ms - cp).abs() > STEP_TOLERANCE * cp {
            return Err(err(
                "control_period",
                format!("{cp} s is not a positive multiple of model_step {ms} s"),
            ));
        }
        let ratio = ratio as usize;
        let (system, x0, positions) = stacked_system(&self.agents, ms)?;
        let dist = match &self.disturbance {
            None => None,
            Some(d) => Some(disturbance(d, &system)?),
        };
        if let Some(d) = &dist {
            d.sampler(0)
                .map_err(|e| err("disturbance", e.to_string()))?;
        }
        let control_system = system
            .coarsen(ratio)
            .map_err(|e| err("control_period", e.to_string()))?;
        let control_disturbance = match &dist {
            None => None,
            Some(d) => Some(
                d.coarsen(&system, ratio)
                    .map_err(|e| err("disturbance", e.to_string()))?,
            ),
        };
        let plan_steps = match self.mpc.horizon {
            None => None,
            Some(h) => Some(to_steps(h, cp, "mpc.horizon")?),
        };
        let cost = self.cost(&system, cp)?;
        self.check_solver()?;
        let tightening = self.tightening_settings(cp)?;
        if self.runs == 0 || self.runs > 1_000_000 {
            return Err(err("runs", "must be between 1 and 1000000"));
        }
        let spec = self.parse_formula(&system)?;
        let formula = spec.formula.nnf();
        let steps = formula.horizon();
        if steps == 0 {
            return Err(err("formula", "len(φ) is 0: there is nothing to control"));
        }
        check_plan_length(steps, plan_steps, cp)?;
        let checks = collect_checks(&formula);
        let subformulas = reported_definitions(&spec);
        let mpc = MpcProblem {
            system: control_system,
            disturbance: control_disturbance,
            formula,
            steps,
            plan_steps,
            cost,
            encode: EncodeSettings {
                disjunction: self.mpc.encoding,
                ..EncodeSettings::default()
            },
            tightening,
            solver: self.solver.clone(),
        };
        check_buildable(&mpc, &x0)?;
        Ok(Prepared {
            scenario: self.clone(),
            spec,
            positions,
            problem: ClosedLoopProblem {
                mpc,
                system,
                disturbance: dist,
                ratio,
                x0,
                seed: self.seed,
                subformulas,
                checks,
            },
        })
    }

    /// Parse the formula in the system's variables and apply the risk bounds.
    fn parse_formula(&self, system: &LinearSystem) -> Result<Spec, ScenarioError> {
        let opts = ParseOptions {
            dt: self.control_period,
            variables: Some(system.variables().to_vec()),
            ..ParseOptions::default()
        };
        let mut spec = parse(&self.formula, &opts).map_err(|e| err("formula", e.to_string()))?;
        let rb = &self.risk_bounds;
        if let Some(d) = rb.default {
            check_delta(d, "risk_bounds.default")?;
        }
        for (name, &d) in &rb.definitions {
            let field = format!("risk_bounds.definitions.{name}");
            if !spec.definitions.iter().any(|def| &def.name == name) {
                return Err(err(
                    field,
                    format!("no definition named '{name}' in the formula"),
                ));
            }
            check_delta(d, &field)?;
        }
        for def in &spec.definitions {
            if let Some(d) = def.delta {
                check_delta(d, "formula").map_err(|e| {
                    err(
                        "formula",
                        format!("definition '{}': {}", def.name, e.message),
                    )
                })?;
            }
        }
        let apply = |p: &mut Predicate| {
            let by_name = p.origin.as_ref().and_then(|o| rb.definitions.get(o));
            if let Some(&d) = by_name {
                p.delta = Some(d);
            } else if p.delta.is_none() {
                p.delta = rb.default;
            }
        };
        spec.formula.for_each_predicate_mut(apply);
        for def in &mut spec.definitions {
            def.formula.for_each_predicate_mut(apply);
        }
        Ok(spec)
    }

    fn cost(&self, system: &LinearSystem, cp: f64) -> Result<StlCost, ScenarioError> {
        let c = &self.cost;
        for (v, f) in [
            (c.input_l1, "cost.input_l1"),
            (c.input_quadratic, "cost.input_quadratic"),
        ] {
            if !v.is_finite() || v < 0.0 {
                return Err(err(f, "must be a finite number >= 0"));
            }
        }
        let mut goals = Vec::new();
        for (g, goal) in c.goals.iter().enumerate() {
            let field = format!("cost.goals[{g}]");
            let mut variables = Vec::new();
            for (k, name) in goal.states.iter().enumerate() {
                let i = system.state_index(name).ok_or_else(|| {
                    err(
                        format!("{field}.states[{k}]"),
                        format!("unknown state '{name}'"),
                    )
                })?;
                variables.push(i);
            }
            if goal.point.len() != variables.len() {
                return Err(err(
                    format!("{field}.point"),
                    format!(
                        "has {} entries, expected {}",
                        goal.point.len(),
                        variables.len()
                    ),
                ));
            }
            if goal.point.iter().any(|v| !v.is_finite()) {
                return Err(err(format!("{field}.point"), "entries must be finite"));
            }
            if !goal.weight.is_finite() || goal.weight < 0.0 {
                return Err(err(
                    format!("{field}.weight"),
                    "must be a finite number >= 0",
                ));
            }
            let step = match goal.at {
                None => None,
                Some(s) => Some(to_steps(s, cp, &format!("{field}.at"))?),
            };
            goals.push(GoalCost {
                variables,
                point: goal.point.clone(),
                weight: goal.weight,
                step,
            });
        }
        Ok(StlCost {
            input_l1: c.input_l1,
            goals,
            input_quadratic: c.input_quadratic,
        })
    }

    fn check_solver(&self) -> Result<(), ScenarioError> {
        let s = &self.solver;
        if s.node_limit == 0 {
            return Err(err("solver.node_limit", "must be >= 1"));
        }
        if s.time_limit.is_nan() || s.time_limit <= 0.0 {
            return Err(err("solver.time_limit", "must be > 0 seconds"));
        }
        for (v, f) in [(s.abs_gap, "solver.abs_gap"), (s.rel_gap, "solver.rel_gap")] {
            if !v.is_finite() || v < 0.0 {
                return Err(err(f, "must be a finite number >= 0"));
            }
        }
        if !(s.int_tol > 0.0 && s.int_tol < 0.5) {
            return Err(err("solver.int_tol", "must be in (0, 0.5)"));
        }
        Ok(())
    }

    fn tightening_settings(&self, cp: f64) -> Result<TighteningSettings, ScenarioError> {
        let t = &self.tightening;
        let saturate_after_steps = match t.saturate_after {
            None => None,
            Some(s) => Some(to_steps(s, cp, "tightening.saturate_after")?),
        };
        if t.samples == 0 || t.samples > 10_000_000 {
            return Err(err("tightening.samples", "must be between 1 and 10000000"));
        }
        Ok(TighteningSettings {
            method: t.method.clone(),
            default_delta: self
                .risk_bounds
                .default
                .unwrap_or(TighteningSettings::default().default_delta),
            saturate_after_steps,
            seed: self.seed,
            samples: t.samples,
        })
    }
}

/// The risk bound δ of each definition after [`Scenario::risk_bounds`] is applied
/// (`None`: the definition's predicates carry different or no bounds).
pub fn definition_deltas(spec: &Spec) -> BTreeMap<String, Option<f64>> {
    let mut out = BTreeMap::new();
    for def in &spec.definitions {
        let seen: Vec<Option<f64>> = def
            .formula
            .predicates()
            .iter()
            .map(|(p, _)| p.delta)
            .collect();
        let first = seen.first().copied().flatten();
        let same = seen.windows(2).all(|w| w[0] == w[1]);
        out.insert(def.name.clone(), if same { first } else { None });
    }
    out
}
