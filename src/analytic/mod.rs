//! Analytic (exact) frequency response of the linear 2-DOF quarter car.
//!
//! # Model
//!
//! Positions about static equilibrium, SI units, road displacement `z_r` (m)
//! as input (see [`LinearQuarterCar`] for the parameters):
//!
//! ```text
//! M z_M'' =  k (z_m - z_M) + c (z_m' - z_M')
//! m z_m'' = -k (z_m - z_M) - c (z_m' - z_M') + kt (z_r - z_m) + ct (z_r' - z_m')
//! ```
//!
//! # Responses (per metre of road displacement, see [`Response`])
//!
//! ```text
//! sprung_displacement     H_zM   = z_M / z_r                       m/m
//! unsprung_displacement   H_zm   = z_m / z_r                       m/m
//! sprung_acceleration     (jω)² H_zM                               (m/s²)/m
//! unsprung_acceleration   (jω)² H_zm                               (m/s²)/m
//! suspension_deflection   H_zm - H_zM   (compression positive)     m/m
//! tire_force              (kt + jω ct)(1 - H_zm), dynamic part     N/m
//! ```
//!
//! The paper's suspension deflection is `z_M - z_m`: same magnitude, phase
//! shifted by π.
//!
//! Equivalently, with the dynamic-stiffness determinant
//! `Δ(s) = (M s² + c s + k)(m s² + c s + k + kt + ct s) - (c s + k)²`:
//! `H_zM = (c s + k)(ct s + kt) / Δ` and `H_zm = (M s² + c s + k)(ct s + kt) / Δ`.
//!
//! # Parts
//!
//! * [`state_space`]: `A, B0, B1, C, D0, D1` and the exact FRF by a complex LU
//!   solve per frequency ([`frf`], [`frf_all`]).
//! * [`closed_form`]: paper eq. (6) for `H_zM` (ct = 0), a cross-check.
//! * [`modes`]: natural frequencies, damping ratios, spectral radius of `A`.

pub mod closed_form;
pub mod linear_model;
pub mod modes;
pub mod state_space;

pub use linear_model::{AnalyticError, LinearQuarterCar};
pub use modes::{max_eigen_magnitude, natural_modes, Mode};
pub use state_space::{
    frf, frf_all, unwrap_phase, AnalyticFrf, Response, StateSpace, UnknownResponse,
};
