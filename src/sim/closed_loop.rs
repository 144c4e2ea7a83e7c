//! One closed-loop run: the true system at the model step, the input held over each
//! control period, the disturbance drawn at every model step.

use super::violations::RiskCheck;
use crate::mpc::{ControllerKind, MpcController, StepRecord};
use crate::scenario::Prepared;
use crate::stl::{robustness, satisfied, Trace};
use crate::system::Disturbance;
use nalgebra::DVector;
use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;

/// The outcome of one closed-loop run.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct RunResult {
    /// Run index.
    pub run: usize,
    /// The seed of its disturbance sequence ([`run_seed`]).
    pub seed: u64,
    /// Controller type.
    pub controller: ControllerKind,
    /// Whether the realised trajectory satisfies the formula at step 0.
    pub satisfied: bool,
    /// Its robustness at step 0.
    pub robustness: f64,
    /// Satisfaction at step 0 of each named definition.
    pub subformulas: BTreeMap<String, bool>,
    /// Per risk check (in [`Prepared::checks`] order): whether each unit was violated.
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

/// A source of disturbance samples (zero when the scenario is deterministic).
fn noise(d: Option<&Disturbance>, seed: u64, n: usize) -> Box<dyn FnMut() -> DVector<f64>> {
    match d {
        None => Box::new(move || DVector::zeros(n)),
        // validated by Scenario::prepare, so the sampler exists
        Some(d) => match d.sampler(seed) {
            Ok(mut sampler) => Box::new(move || sampler.sample()),
            Err(_) => Box::new(move || DVector::zeros(n)),
        },
    }
}

/// The true system of run `run`: advances one control period at a time with the input
/// held, drawing the disturbance at every model step from the run's seed.
pub struct Plant<'a> {
    prepared: &'a Prepared,
    draw: Box<dyn FnMut() -> DVector<f64>>,
    x: DVector<f64>,
    model_step: usize,
    /// Realised states at every model step so far.
    pub fine_states: Vec<Vec<f64>>,
}

impl<'a> Plant<'a> {
    /// The plant of run `run` at the initial state.
    pub fn new(p: &'a Prepared, run: usize) -> Self {
        Plant {
            prepared: p,
            draw: noise(
                p.disturbance.as_ref(),
                run_seed(p.scenario.seed, run),
                p.system.n_states(),
            ),
            x: DVector::from_vec(p.x0.clone()),
            model_step: 0,
            fine_states: vec![p.x0.clone()],
        }
    }

    /// Apply `u` (padded with zeros / truncated to the input count) for one control
    /// period; returns the state at the next control step.
    pub fn advance(&mut self, u: &[f64]) -> Vec<f64> {
        let p = self.prepared;
        let m = p.system.n_inputs();
        let u = DVector::from_iterator(m, (0..m).map(|j| u.get(j).copied().unwrap_or(0.0)));
        for _ in 0..p.ratio {
            let w = (self.draw)();
            self.x = p.system.step(self.model_step, &self.x, &u, &w);
            self.model_step += 1;
            self.fine_states.push(self.x.iter().copied().collect());
        }
        self.x.iter().copied().collect()
    }
}

/// Simulate run `run` for control steps `0..until` (all steps when `until >= len φ`).
pub(crate) fn simulate(p: &Prepared, kind: ControllerKind, run: usize, until: usize) -> Simulated {
    let mut plant = Plant::new(p, run);
    let mut ctrl = MpcController::new(p, kind);
    let mut states = vec![p.x0.clone()];
    let mut steps = Vec::new();
    for t in 0..p.steps.min(until) {
        let record = ctrl.step(t, &states);
        states.push(plant.advance(&record.input));
        steps.push(record);
    }
    Simulated {
        states,
        fine_states: plant.fine_states,
        steps,
    }
}

/// Run one closed loop and evaluate it. Never fails: solver trouble becomes counted
/// fallbacks, and an evaluation error (impossible for a full run) counts as violation.
pub fn run_closed_loop(p: &Prepared, kind: ControllerKind, run: usize) -> RunResult {
    let sim = simulate(p, kind, run, usize::MAX);
    let trace = Trace {
        variables: p.system.variables.clone(),
        data: sim.states.iter().flatten().copied().collect(),
    };
    let subformulas = p
        .spec
        .definitions
        .iter()
        .map(|d| {
            let ok = satisfied(&d.formula.nnf(), &trace, 0).unwrap_or(false);
            (d.name.clone(), ok)
        })
        .collect();
    RunResult {
        run,
        seed: run_seed(p.scenario.seed, run),
        controller: kind,
        satisfied: satisfied(&p.formula, &trace, 0).unwrap_or(false),
        robustness: robustness(&p.formula, &trace, 0).unwrap_or(f64::NEG_INFINITY),
        subformulas,
        violations: p.checks.iter().map(|c| violated(c, &trace)).collect(),
        fallbacks: sim.steps.iter().filter(|s| s.fallback.is_some()).count(),
        steps: sim.steps,
        states: sim.states,
        fine_states: sim.fine_states,
    }
}

fn violated(check: &RiskCheck, trace: &Trace) -> Vec<bool> {
    check
        .units
        .iter()
        .map(|(f, t)| !satisfied(f, trace, *t).unwrap_or(false))
        .collect()
}
