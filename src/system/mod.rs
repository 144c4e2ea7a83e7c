//! Stochastic linear systems `X_{t+1} = A_t X_t + B_t u_t + W_t` (eq. dts_lin_sys):
//! discretisation, presets, G/H/L (eq. X_reform), mean propagation (eq. x_det_sys),
//! prediction-error covariances, and seeded disturbance samplers.
//! (SKELETON: signatures fixed, bodies to be implemented.)

pub mod disturbance;
pub mod linear;

pub use disturbance::{Disturbance, DisturbanceSampler, NoiseModel};
pub use linear::{LinearSystem, SystemError};
