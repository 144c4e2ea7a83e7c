//! Preset systems and block-diagonal stacking of agents.
//!
//! * [`double_integrator_2d`]: states `[x, y, vx, vy]` (positions first, then
//!   velocities), inputs `[ax, ay]` (accelerations). Its ZOH discretisation is exact:
//!   `A = [[I, dt·I], [0, I]]`, `B = [[dt²/2·I], [dt·I]]`.
//! * [`single_integrator`]: `ẋ = u` in `dim` dimensions, `A = I`, `B = dt·I`.
//! * [`stack`]: several agents as one block-diagonal system, every name suffixed with the
//!   agent's suffix. The paper's experiment (Section VII) is
//!   `stack(&[("1", di), ("2", di)])` of two 2-D double integrators at `dt = 0.1`:
//!   states `x1, y1, vx1, vy1, x2, y2, vx2, vy2`, inputs `ax1, ay1, ax2, ay2`
//!   ([`paper_agents`]), with Student-t (ν = 3) noise of variance 0.005 on the four
//!   velocity states ([`paper_disturbance`]).
use super::disturbance::{Disturbance, NoiseModel};
use super::linear::{check_dt, LinearSystem, SystemError};
use nalgebra::DMatrix;

/// The 2-D double integrator, states `[x, y, vx, vy]`, inputs `[ax, ay]`, exact ZOH at `dt`.
///
/// # Errors
/// [`SystemError::Invalid`] when `dt` is not finite and positive.
///
/// # Example
/// ```
/// let di = riskstl::system::presets::double_integrator_2d(0.1).unwrap();
/// assert_eq!(di.variables(), ["x", "y", "vx", "vy"]);
/// assert_eq!(di.a_at(0)[(0, 2)], 0.1);
/// ```
pub fn double_integrator_2d(dt: f64) -> Result<LinearSystem, SystemError> {
    check_dt(dt)?;
    let mut a = DMatrix::identity(4, 4);
    a[(0, 2)] = dt;
    a[(1, 3)] = dt;
    let mut b = DMatrix::zeros(4, 2);
    b[(0, 0)] = dt * dt / 2.0;
    b[(1, 1)] = dt * dt / 2.0;
    b[(2, 0)] = dt;
    b[(3, 1)] = dt;
    LinearSystem::new(
        names(&["x", "y", "vx", "vy"]),
        names(&["ax", "ay"]),
        a,
        b,
        dt,
    )
}

/// The single integrator `ẋ = u` in `dim` dimensions: states `x`, `x, y` or `x, y, z`
/// with inputs `vx`, `vy`, `vz` for `dim ≤ 3`, else states `x1..x{dim}` and inputs
/// `u1..u{dim}`.
///
/// # Errors
/// [`SystemError::Invalid`] when `dim == 0` or `dt` is not finite and positive.
pub fn single_integrator(dim: usize, dt: f64) -> Result<LinearSystem, SystemError> {
    check_dt(dt)?;
    if dim == 0 {
        return Err(SystemError::Invalid(
            "single_integrator: dim must be at least 1".into(),
        ));
    }
    let (vars, inputs): (Vec<String>, Vec<String>) = if dim <= 3 {
        ["x", "y", "z"][..dim]
            .iter()
            .map(|s| (s.to_string(), format!("v{s}")))
            .unzip()
    } else {
        (1..=dim)
            .map(|i| (format!("x{i}"), format!("u{i}")))
            .unzip()
    };
    LinearSystem::new(
        vars,
        inputs,
        DMatrix::identity(dim, dim),
        DMatrix::identity(dim, dim) * dt,
        dt,
    )
}

fn names(list: &[&str]) -> Vec<String> {
    list.iter().map(|s| s.to_string()).collect()
}

/// Block-diagonal stacking: agent `i`'s states and inputs get the suffix `parts[i].0`
/// appended (`x` → `x1`), its matrices sit on the diagonal, and its bounds are kept.
/// Time-varying agents give a time-varying result.
///
/// # Errors
/// [`SystemError`] when `parts` is empty, the steps `dt` differ, or the suffixed names
/// collide.
///
/// # Example
/// ```
/// use riskstl::system::presets::{double_integrator_2d, stack};
/// let di = double_integrator_2d(0.1).unwrap();
/// let sys = stack(&[("1", di.clone()), ("2", di)]).unwrap();
/// assert_eq!(sys.variables(), ["x1", "y1", "vx1", "vy1", "x2", "y2", "vx2", "vy2"]);
/// assert_eq!(sys.inputs(), ["ax1", "ay1", "ax2", "ay2"]);
/// ```
pub fn stack(parts: &[(&str, LinearSystem)]) -> Result<LinearSystem, SystemError> {
    let Some((_, first)) = parts.first() else {
        return Err(SystemError::Invalid("stack: no systems".into()));
    };
    let dt = first.dt();
    let (mut vars, mut inputs) = (Vec::new(), Vec::new());
    let (mut sb, mut ib) = (Vec::new(), Vec::new());
    for (suffix, sys) in parts {
        if sys.dt() != dt {
            return Err(SystemError::Invalid(format!(
                "stack: agent \"{suffix}\" has dt = {}, the first has {dt}",
                sys.dt()
            )));
        }
        vars.extend(sys.variables().iter().map(|v| format!("{v}{suffix}")));
        inputs.extend(sys.inputs().iter().map(|v| format!("{v}{suffix}")));
        sb.extend_from_slice(sys.state_bounds());
        ib.extend_from_slice(sys.input_bounds());
    }
    let len_a = parts
        .iter()
        .map(|(_, s)| s.a_matrices().len())
        .max()
        .unwrap_or(1);
    let len_b = parts
        .iter()
        .map(|(_, s)| s.b_matrices().len())
        .max()
        .unwrap_or(1);
    let a = (0..len_a)
        .map(|t| block_diag(parts.iter().map(|(_, s)| s.a_at(t))))
        .collect();
    let b = (0..len_b)
        .map(|t| block_diag(parts.iter().map(|(_, s)| s.b_at(t))))
        .collect();
    LinearSystem::time_varying(vars, inputs, a, b, dt)?
        .with_state_bounds(sb)?
        .with_input_bounds(ib)
}

/// Block-diagonal matrix of the given blocks.
pub fn block_diag<'a>(blocks: impl Iterator<Item = &'a DMatrix<f64>> + Clone) -> DMatrix<f64> {
    let rows = blocks.clone().map(|m| m.nrows()).sum();
    let cols = blocks.clone().map(|m| m.ncols()).sum();
    let mut out = DMatrix::zeros(rows, cols);
    let (mut r, mut c) = (0, 0);
    for m in blocks {
        out.view_mut((r, c), m.shape()).copy_from(m);
        r += m.nrows();
        c += m.ncols();
    }
    out
}

/// The paper's two agents: `stack(&[("1", di), ("2", di)])` of 2-D double integrators at
/// `dt = 0.1` s (states `x1, y1, vx1, vy1, x2, y2, vx2, vy2`; inputs `ax1, ay1, ax2, ay2`).
///
/// # Errors
/// Never in practice (the parameters are fixed); kept a `Result` for uniformity.
pub fn paper_agents() -> Result<LinearSystem, SystemError> {
    let di = double_integrator_2d(0.1)?;
    stack(&[("1", di.clone()), ("2", di)])
}

/// The paper's disturbance: zero mean, Student-t with ν = 3 scaled to variance 0.005 on
/// the velocity states `vx1, vy1, vx2, vy2` (indices 2, 3, 6, 7 of [`paper_agents`]),
/// zero on the positions.
///
/// # Errors
/// Never in practice; kept a `Result` for uniformity.
pub fn paper_disturbance() -> Result<Disturbance, SystemError> {
    Disturbance::on_states(8, &[2, 3, 6, 7], 0.005, NoiseModel::StudentT { nu: 3.0 })
}
