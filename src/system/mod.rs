//! Stochastic linear systems `X_{t+1} = A_t X_t + B_t u_t + W_t` (eq. (dts_lin_sys)).
//!
//! * [`linear`]: [`LinearSystem`] (time-invariant or time-varying, named states and
//!   inputs, box bounds) and coarsening to a multiple of the step.
//! * [`discretise`]: zero-order hold `(A_d, B_d)` from `(A_c, B_c)` via the matrix
//!   exponential of `[[A_c, B_c], [0, 0]]·dt`.
//! * [`presets`]: 2-D double integrator `[x, y, vx, vy]`, single integrator, block-diagonal
//!   stacking of agents, and the paper's two-agent system and disturbance.
//! * [`propagation`]: `Φ(τ, t)` (eq. (state_trans_mat)), `G, H, L` (eq. (X_reform)), the
//!   mean system (eq. (x_det_sys)) and prediction-error covariances `L Σ_{W_{0:t−1}} Lᵀ`.
//! * [`disturbance`], [`sampler`], [`linalg`]: disturbance models with validation, seeded
//!   samplers (Gaussian, Student-t, uniform, empirical) and PSD square roots.
//! * [`spec`]: the serde `system.json` format ([`SystemSpec`], `docs/system-json.md`).
//!
//! # Example
//! ```
//! use nalgebra::DVector;
//! use riskstl::system::presets::{paper_agents, paper_disturbance};
//! let sys = paper_agents().unwrap();
//! let w = paper_disturbance().unwrap();
//! // Position variance one step after a known state is zero, velocity variance 0.005.
//! let p = sys.prediction_covariance(w.cov(), 0, 1).unwrap();
//! assert_eq!((p[(0, 0)], p[(2, 2)]), (0.0, 0.005));
//! let xs = sys.mean_trajectory(&DVector::zeros(8), &[DVector::from_element(4, 1.0)], w.mean())
//!     .unwrap();
//! assert!((xs[1][0] - 0.005).abs() < 1e-15); // x1 = a dt^2 / 2
//! ```

pub mod discretise;
pub mod disturbance;
pub mod linalg;
pub mod linear;
pub mod presets;
pub mod propagation;
pub mod sampler;
pub mod spec;

pub use discretise::{discretise_zoh, expm};
pub use disturbance::{Disturbance, NoiseModel};
pub use linalg::{check_covariance, congruence, matmul, matvec, psd_factor, COV_TOLERANCE};
pub use linear::{LinearSystem, SystemError};
pub use sampler::DisturbanceSampler;
pub use spec::{BoundSpec, DistributionSpec, DisturbanceSpec, SystemSpec};
