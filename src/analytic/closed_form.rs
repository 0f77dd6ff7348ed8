//! Closed-form transfer function of the paper, eq. (6), as an independent
//! cross-check of the state-space FRF.
//!
//! With no tire damping (ct = 0) and the paper's symbols `b_M = c`,
//! `k_M = k`, `k_m = kt`:
//!
//! ```text
//!                          (b_M s + k_M) k_m
//! H_zM(s) = ─────────────────────────────────────────────────────────────────────
//!           m M s⁴ + (m b_M + M b_M) s³ + (M k_M + m k_M + M k_m) s² + b_M k_m s + k_m k_M
//! ```
//!
//! evaluated at `s = j 2π f`. It follows from the determinant of the
//! dynamic-stiffness matrix
//! `[[M s² + c s + k, -(c s + k)], [-(c s + k), m s² + c s + k + kt]]`
//! and Cramer's rule for `z_M` with right-hand side `[0, kt z_r]`.

use nalgebra::Complex;

use super::linear_model::{AnalyticError, LinearQuarterCar};

/// Sprung-displacement FRF z_M / z_r (m/m) at `freq_hz` (Hz) from paper
/// eq. (6).
///
/// Eq. (6) has no tire damper: returns
/// [`AnalyticError::TireDampingNotSupported`] unless `tire_damping == 0`,
/// and the validation error of [`LinearQuarterCar::validate`] for an invalid
/// model.
pub fn sprung_displacement(
    model: &LinearQuarterCar,
    freq_hz: f64,
) -> Result<Complex<f64>, AnalyticError> {
    model.validate()?;
    if model.tire_damping != 0.0 {
        return Err(AnalyticError::TireDampingNotSupported {
            tire_damping: model.tire_damping,
        });
    }
    let big_m = model.sprung_mass;
    let m = model.unsprung_mass;
    let b_m = model.damping;
    let k_big = model.spring_rate;
    let k_m = model.tire_stiffness;

    let s = Complex::new(0.0, 2.0 * std::f64::consts::PI * freq_hz);
    let num = (s * b_m + k_big) * k_m;
    // Horner form of the quartic denominator.
    let a4 = m * big_m;
    let a3 = m * b_m + big_m * b_m;
    let a2 = big_m * k_big + m * k_big + big_m * k_m;
    let a1 = b_m * k_m;
    let a0 = k_m * k_big;
    let den = (((s * a4 + a3) * s + a2) * s + a1) * s + a0;
    Ok(num / den)
}
