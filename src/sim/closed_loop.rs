//! One closed-loop run: the true system at the model step, the input held over each
//! control period, the disturbance drawn at every model step.

use super::first_step::FirstStepCache;
use super::problem::ClosedLoopProblem;
use super::violations::RiskCheck;
use super::SimError;
use crate::mpc::{ControllerKind, MpcController, StepRecord};
use crate::stl::{robustness, satisfied, Formula, Trace};
use crate::system::DisturbanceSampler;
use nalgebra::DVector;
use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;

/// The outcome of one closed-loop run.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct RunResult {
    /// Run index.
    pub run: usize,
    /// The seed of its disturbance sequence ([`run_seed`]; in JSON a number up to
    /// 2^53 − 1, else a decimal string, see [`super::seed`]).
    #[serde(with = "super::seed")]
    pub seed: u64,
    /// Controller type.
    pub controller: ControllerKind,
    /// Whether the realised trajectory satisfies the formula at step 0.
    pub satisfied: bool,
    /// Its robustness at step 0.
    pub robustness: f64,
    /// Satisfaction at step 0 of each named temporal definition.
    pub subformulas: BTreeMap<String, bool>,
    /// Per risk check (in [`ClosedLoopProblem::checks`] order): whether each unit was
    /// violated.
    pub violations: Vec<Vec<bool>>,
    /// Steps that used a fallback.
    pub fallbacks: usize,
    /// One record per control step.
    pub steps: Vec<StepRecord>,
    /// Realised states at the control steps `0..=len φ`.
    pub states: Vec<Vec<f64>>,
    /// Realised states at every model step (for plots).
    pub fine_states: Vec<Vec<f64>>,
}

/// The states observed by the controller and the records of a (possibly partial) run.
pub(crate) struct Simulated {
    pub states: Vec<Vec<f64>>,
    pub fine_states: Vec<Vec<f64>>,
    pub steps: Vec<StepRecord>,
}

fn splitmix64(mut z: u64) -> u64 {
    z = z.wrapping_add(0x9E37_79B9_7F4A_7C15);
    z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
    z ^ (z >> 31)
}

/// The disturbance seed of run `run`: `splitmix64(seed ⊕ splitmix64(run))`. Both
/// controller types use it (common random numbers).
///
/// ```
/// use riskstl::sim::run_seed;
/// assert_eq!(run_seed(1, 0), run_seed(1, 0));
/// assert_ne!(run_seed(1, 0), run_seed(1, 1));
/// ```
pub fn run_seed(seed: u64, run: usize) -> u64 {
    splitmix64(seed ^ splitmix64(run as u64))
}

/// The true system of run `run`: advances one control period at a time with the input
/// held, drawing the disturbance at every model step from the run's seed.
pub struct Plant<'a> {
    problem: &'a ClosedLoopProblem,
    sampler: Option<DisturbanceSampler>,
    x: DVector<f64>,
    model_step: usize,
    /// Realised states at every model step so far.
    pub fine_states: Vec<Vec<f64>>,
}

impl<'a> Plant<'a> {
    /// The plant of run `run` at the initial state.
    ///
    /// # Errors
    /// [`SimError::Disturbance`] when the disturbance cannot be sampled (a problem built
    /// by `Scenario::prepare` has been checked), [`SimError::Dimension`] when the
    /// initial state or the disturbance does not have one entry per state.
    pub fn new(p: &'a ClosedLoopProblem, run: usize) -> Result<Self, SimError> {
        let n = p.system.n_states();
        if p.x0.len() != n {
            return Err(SimError::dimension("the initial state", n, p.x0.len()));
        }
        let sampler = match &p.disturbance {
            None => None,
            Some(d) if d.mean().len() != n => {
                return Err(SimError::dimension("the disturbance", n, d.mean().len()))
            }
            Some(d) => Some(d.sampler(run_seed(p.seed, run))?),
        };
        Ok(Plant {
            problem: p,
            sampler,
            x: DVector::from_vec(p.x0.clone()),
            model_step: 0,
            fine_states: vec![p.x0.clone()],
        })
    }

    /// Apply `u` (one entry per input) for one control period; returns the state at the
    /// next control step.
    ///
    /// # Errors
    /// [`SimError::Dimension`] when `u` does not have one entry per input.
    pub fn advance(&mut self, u: &[f64]) -> Result<Vec<f64>, SimError> {
        let p = self.problem;
        let m = p.system.n_inputs();
        if u.len() != m {
            return Err(SimError::dimension("the input", m, u.len()));
        }
        let u = DVector::from_column_slice(u);
        let n = p.system.n_states();
        for _ in 0..p.ratio {
            let w = match &mut self.sampler {
                Some(s) => s.sample(),
                None => DVector::zeros(n),
            };
            self.x = p.system.step(self.model_step, &self.x, &u, &w);
            self.model_step += 1;
            self.fine_states.push(self.x.iter().copied().collect());
        }
        Ok(self.x.iter().copied().collect())
    }
}

/// Simulate run `run` for control steps `0..until` (all steps when `until >= len φ`),
/// step 0 through the runner's shared first step.
pub(crate) fn simulate(
    p: &ClosedLoopProblem,
    cache: &FirstStepCache,
    kind: ControllerKind,
    run: usize,
    until: usize,
) -> Result<Simulated, SimError> {
    let mut plant = Plant::new(p, run)?;
    let mut ctrl = MpcController::new(&p.mpc, kind);
    let mut states = vec![p.x0.clone()];
    let mut steps = Vec::new();
    for t in 0..p.mpc.steps.min(until) {
        let record = if t == 0 {
            cache.first_step(&p.mpc, kind, &p.x0, &mut ctrl)
        } else {
            ctrl.step(t, &states)
        };
        states.push(plant.advance(&record.input)?);
        steps.push(record);
    }
    Ok(Simulated {
        states,
        fine_states: plant.fine_states,
        steps,
    })
}

/// Run one closed loop and evaluate it (solving the first step itself; a Monte Carlo
/// batch shares it, see [`super::MonteCarlo`]). Solver trouble does not fail a run: it
/// becomes counted fallbacks.
///
/// # Errors
/// As [`Plant::new`] and [`Plant::advance`].
pub fn run_closed_loop(
    p: &ClosedLoopProblem,
    kind: ControllerKind,
    run: usize,
) -> Result<RunResult, SimError> {
    run_with(p, &FirstStepCache::default(), kind, run)
}

/// [`run_closed_loop`] with the runner's first-step cache.
pub(crate) fn run_with(
    p: &ClosedLoopProblem,
    cache: &FirstStepCache,
    kind: ControllerKind,
    run: usize,
) -> Result<RunResult, SimError> {
    let sim = simulate(p, cache, kind, run, usize::MAX)?;
    let trace = Trace::from_rows(p.system.variables().to_vec(), &sim.states)?;
    // A full run has len(φ) + 1 states: enough for every checked part of φ at its step
    // and for every reported definition (the parser rejects unused definitions, so each
    // is part of φ and looks at most len(φ) steps ahead).
    let holds = |f: &Formula, t: usize| {
        let ok = satisfied(f, &trace, t);
        debug_assert!(ok.is_ok(), "a full run evaluates: {ok:?}");
        ok.unwrap_or(false)
    };
    let subformulas = p
        .subformulas
        .iter()
        .map(|d| (d.name.clone(), holds(&d.formula, 0)))
        .collect();
    let rob = robustness(&p.mpc.formula, &trace, 0);
    debug_assert!(rob.is_ok(), "a full run evaluates: {rob:?}");
    Ok(RunResult {
        run,
        seed: run_seed(p.seed, run),
        controller: kind,
        satisfied: holds(&p.mpc.formula, 0),
        robustness: rob.unwrap_or(f64::NEG_INFINITY),
        subformulas,
        violations: p.checks.iter().map(|c| violated(c, &holds)).collect(),
        fallbacks: sim.steps.iter().filter(|s| s.fallback.is_some()).count(),
        steps: sim.steps,
        states: sim.states,
        fine_states: sim.fine_states,
    })
}

fn violated(check: &RiskCheck, holds: &impl Fn(&Formula, usize) -> bool) -> Vec<bool> {
    check.units.iter().map(|(f, t)| !holds(f, *t)).collect()
}
