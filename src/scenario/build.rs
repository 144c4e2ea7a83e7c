//! Building the stacked system and its disturbance from a [`Scenario`](super::Scenario),
//! with every error naming its field path.
//!
//! The agents' models are stacked block-diagonally (states of agent 1, then agent 2, ...).
//! The control model over `n` model steps with the input held (`A_c = Aⁿ`,
//! `B_c = Σ_{i<n} Aⁱ B`) and the aggregated disturbance (`Σ_{i<n} A^{n−1−i} W_i`, mean
//! `Σ Aⁱ W̄`, covariance `Σ Aⁱ Σ_W (Aⁱ)ᵀ`) come from `LinearSystem::coarsen` and
//! `Disturbance::coarsen`.

use super::format::{Agent, Distribution, DisturbanceSpec, Dynamics};
use super::ScenarioError;
use crate::system::{presets, Disturbance, LinearSystem, NoiseModel};
use nalgebra::{DMatrix, DVector};

/// An agent's model before stacking.
pub(crate) struct AgentModel {
    pub states: Vec<String>,
    pub inputs: Vec<String>,
    pub a: DMatrix<f64>,
    pub b: DMatrix<f64>,
}

fn err(field: impl Into<String>, message: impl Into<String>) -> ScenarioError {
    ScenarioError::new(field, message)
}

fn preset_model(dynamics: &Dynamics, dt: f64, field: &str) -> Result<AgentModel, ScenarioError> {
    let preset = |sys: Result<LinearSystem, crate::system::SystemError>| {
        let sys = sys.map_err(|e| err(field, e.to_string()))?;
        Ok(AgentModel {
            a: sys.a_at(0).clone(),
            b: sys.b_at(0).clone(),
            states: sys.variables().to_vec(),
            inputs: sys.inputs().to_vec(),
        })
    };
    match dynamics {
        // states [x, y, vx, vy], inputs [ax, ay]
        Dynamics::DoubleIntegrator2d => preset(presets::double_integrator_2d(dt)),
        // states [x, y], inputs [vx, vy]
        Dynamics::SingleIntegrator => preset(presets::single_integrator(2, dt)),
        Dynamics::Matrices(m) => {
            let n = m.states.len();
            let k = m.inputs.len();
            if n == 0 {
                return Err(err(
                    format!("{field}.states"),
                    "at least one state is needed",
                ));
            }
            let a = matrix(&m.a, n, n, &format!("{field}.a"))?;
            let b = matrix(&m.b, n, k, &format!("{field}.b"))?;
            Ok(AgentModel {
                states: m.states.clone(),
                inputs: m.inputs.clone(),
                a,
                b,
            })
        }
    }
}

/// A row-major matrix of the given shape with finite entries.
pub(crate) fn matrix(
    rows: &[Vec<f64>],
    n: usize,
    m: usize,
    field: &str,
) -> Result<DMatrix<f64>, ScenarioError> {
    if rows.len() != n {
        return Err(err(field, format!("has {} rows, expected {n}", rows.len())));
    }
    let mut out = DMatrix::zeros(n, m);
    for (i, row) in rows.iter().enumerate() {
        if row.len() != m {
            return Err(err(
                format!("{field}[{i}]"),
                format!("has {} entries, expected {m}", row.len()),
            ));
        }
        for (j, &v) in row.iter().enumerate() {
            if !v.is_finite() {
                return Err(err(format!("{field}[{i}][{j}]"), "is not a finite number"));
            }
            out[(i, j)] = v;
        }
    }
    Ok(out)
}

fn bounds(
    given: &Option<Vec<(Option<f64>, Option<f64>)>>,
    n: usize,
    field: &str,
) -> Result<Vec<(f64, f64)>, ScenarioError> {
    let Some(list) = given else {
        return Ok(vec![(f64::NEG_INFINITY, f64::INFINITY); n]);
    };
    if list.len() != n {
        return Err(err(
            field,
            format!("has {} entries, expected {n}", list.len()),
        ));
    }
    let mut out = Vec::with_capacity(n);
    for (i, &(lo, hi)) in list.iter().enumerate() {
        let lo = lo.unwrap_or(f64::NEG_INFINITY);
        let hi = hi.unwrap_or(f64::INFINITY);
        if lo.is_nan() || hi.is_nan() || lo > hi || lo == f64::INFINITY || hi == f64::NEG_INFINITY {
            return Err(err(
                format!("{field}[{i}]"),
                format!("[{lo}, {hi}] is not an interval lower <= upper"),
            ));
        }
        out.push((lo, hi));
    }
    Ok(out)
}

/// The stacked system, its initial state and the agents' position indices.
pub(crate) type Stacked = (LinearSystem, Vec<f64>, Vec<[usize; 2]>);

/// The stacked system at the model step, the initial state and each agent's position
/// indices (in the stacked state).
pub(crate) fn stacked_system(agents: &[Agent], dt: f64) -> Result<Stacked, ScenarioError> {
    if agents.is_empty() {
        return Err(err("agents", "at least one agent is needed"));
    }
    let mut models = Vec::new();
    let (mut variables, mut inputs) = (Vec::new(), Vec::new());
    let (mut state_bounds, mut input_bounds) = (Vec::new(), Vec::new());
    let (mut x0, mut positions) = (Vec::new(), Vec::new());
    for (i, agent) in agents.iter().enumerate() {
        let field = format!("agents[{i}]");
        let model = preset_model(&agent.dynamics, dt, &format!("{field}.dynamics.matrices"))?;
        let (n, m) = (model.states.len(), model.inputs.len());
        if agent.initial_state.len() != n {
            return Err(err(
                format!("{field}.initial_state"),
                format!("has {} entries, expected {n}", agent.initial_state.len()),
            ));
        }
        if let Some(j) = agent.initial_state.iter().position(|v| !v.is_finite()) {
            return Err(err(format!("{field}.initial_state[{j}]"), "is not finite"));
        }
        let pos = agent.position.unwrap_or([0, 1]);
        if pos.iter().any(|&p| p >= n) {
            return Err(err(
                format!("{field}.position"),
                format!("indices must be < {n}"),
            ));
        }
        positions.push([pos[0] + variables.len(), pos[1] + variables.len()]);
        state_bounds.extend(bounds(
            &agent.state_bounds,
            n,
            &format!("{field}.state_bounds"),
        )?);
        input_bounds.extend(bounds(
            &agent.input_bounds,
            m,
            &format!("{field}.input_bounds"),
        )?);
        x0.extend_from_slice(&agent.initial_state);
        for s in &model.states {
            let name = format!("{s}{}", agent.name);
            if variables.contains(&name) {
                return Err(err(
                    format!("{field}.name"),
                    format!("state name '{name}' repeats"),
                ));
            }
            variables.push(name);
        }
        for s in &model.inputs {
            let name = format!("{s}{}", agent.name);
            if inputs.contains(&name) {
                return Err(err(
                    format!("{field}.name"),
                    format!("input name '{name}' repeats"),
                ));
            }
            inputs.push(name);
        }
        models.push(model);
    }
    let (n, m) = (variables.len(), inputs.len());
    let (mut a, mut b) = (DMatrix::zeros(n, n), DMatrix::zeros(n, m));
    let (mut r, mut c) = (0, 0);
    for model in &models {
        let (ni, mi) = (model.states.len(), model.inputs.len());
        a.view_mut((r, r), (ni, ni)).copy_from(&model.a);
        b.view_mut((r, c), (ni, mi)).copy_from(&model.b);
        r += ni;
        c += mi;
    }
    // names and bounds were checked per agent above, with their JSON paths
    let system = LinearSystem::new(variables, inputs, a, b, dt)
        .and_then(|s| s.with_state_bounds(state_bounds))
        .and_then(|s| s.with_input_bounds(input_bounds))
        .map_err(|e| err("agents", e.to_string()))?;
    Ok((system, x0, positions))
}

/// The disturbance over all stacked states.
pub(crate) fn disturbance(
    spec: &DisturbanceSpec,
    system: &LinearSystem,
) -> Result<Disturbance, ScenarioError> {
    let n = system.n_states();
    let cov = match (&spec.variance, &spec.covariance) {
        (Some(_), Some(_)) => {
            return Err(err(
                "disturbance",
                "give either variance or covariance, not both",
            ))
        }
        (None, None) => return Err(err("disturbance", "variance or covariance is required")),
        (Some(v), None) => {
            if !v.is_finite() || *v < 0.0 {
                return Err(err("disturbance.variance", "must be a finite number >= 0"));
            }
            let mut cov = DMatrix::zeros(n, n);
            match &spec.states {
                None => cov.fill_diagonal(*v),
                Some(names) => {
                    for (k, name) in names.iter().enumerate() {
                        let i = system.state_index(name).ok_or_else(|| {
                            err(
                                format!("disturbance.states[{k}]"),
                                format!("unknown state '{name}'"),
                            )
                        })?;
                        if names[..k].contains(name) {
                            return Err(err(
                                format!("disturbance.states[{k}]"),
                                format!("state '{name}' is listed twice"),
                            ));
                        }
                        cov[(i, i)] = *v;
                    }
                }
            }
            cov
        }
        (None, Some(rows)) => {
            if spec.states.is_some() {
                return Err(err(
                    "disturbance.states",
                    "only used together with variance",
                ));
            }
            let cov = matrix(rows, n, n, "disturbance.covariance")?;
            check_psd(&cov)?;
            cov
        }
    };
    let mean = match &spec.mean {
        None => DVector::zeros(n),
        Some(m) => {
            let mm = matrix(std::slice::from_ref(m), 1, n, "disturbance.mean")?;
            DVector::from_iterator(n, mm.iter().copied())
        }
    };
    let model = match spec.distribution {
        Distribution::Gaussian => NoiseModel::Gaussian,
        Distribution::Uniform => NoiseModel::Uniform,
        Distribution::StudentT { nu } => {
            if !nu.is_finite() || nu <= 2.0 {
                return Err(err(
                    "disturbance.distribution.student-t.nu",
                    "must be > 2 (finite variance)",
                ));
            }
            NoiseModel::StudentT { nu }
        }
    };
    Disturbance::new(mean, cov, model).map_err(|e| err("disturbance", e.to_string()))
}

fn check_psd(cov: &DMatrix<f64>) -> Result<(), ScenarioError> {
    let scale = cov.amax().max(1.0);
    let asym = (cov - cov.transpose()).amax();
    if asym > 1e-9 * scale {
        return Err(err("disturbance.covariance", "is not symmetric"));
    }
    let eig = cov.clone().symmetric_eigen();
    let min = eig
        .eigenvalues
        .iter()
        .copied()
        .fold(f64::INFINITY, f64::min);
    if min < -1e-9 * scale {
        return Err(err(
            "disturbance.covariance",
            format!("is not positive semidefinite (eigenvalue {min:e})"),
        ));
    }
    Ok(())
}
