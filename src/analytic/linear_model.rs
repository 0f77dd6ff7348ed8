//! Parameters of the linear 2-DOF quarter-car model and their validation.

use serde::{Deserialize, Serialize};
use thiserror::Error;

/// Linear quarter-car parameters, SI units.
///
/// ```text
///            z_M  ┌───────────┐
///             ↑   │  M (body) │
///                 └─┬───────┬─┘
///                   k       c        suspension spring / damper
///            z_m  ┌─┴───────┴─┐
///             ↑   │  m (wheel)│
///                 └─┬───────┬─┘
///                   kt      ct       tire stiffness / tire damping
///            z_r  ══╧═══════╧══      road displacement (input)
/// ```
///
/// Equations of motion about static equilibrium (gravity cancels against the
/// static spring preload):
///
/// ```text
/// M z_M'' =  k (z_m - z_M) + c (z_m' - z_M')
/// m z_m'' = -k (z_m - z_M) - c (z_m' - z_M') + kt (z_r - z_m) + ct (z_r' - z_m')
/// ```
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct LinearQuarterCar {
    /// Sprung (body) mass M, kg. Must be finite and > 0.
    pub sprung_mass: f64,
    /// Unsprung (wheel, hub, brake, part of the links) mass m, kg. Must be finite and > 0.
    pub unsprung_mass: f64,
    /// Suspension spring rate k, N/m. Must be finite and > 0.
    pub spring_rate: f64,
    /// Suspension damping coefficient c, N·s/m. Must be finite and >= 0.
    pub damping: f64,
    /// Tire vertical stiffness kt, N/m. Must be finite and > 0.
    pub tire_stiffness: f64,
    /// Tire vertical damping ct, N·s/m. Must be finite and >= 0 (often 0).
    pub tire_damping: f64,
}

/// Errors of the analytic quarter-car module.
///
/// Every parameter error names the offending field of [`LinearQuarterCar`]
/// exactly as spelled in the struct (e.g. `"sprung_mass"`).
#[derive(Debug, Clone, PartialEq, Error)]
pub enum AnalyticError {
    /// A mass or stiffness is zero or negative.
    #[error("{field} must be > 0, got {value}")]
    NonPositive {
        /// Name of the field.
        field: &'static str,
        /// Offending value (SI units of that field).
        value: f64,
    },
    /// A damping coefficient is negative.
    #[error("{field} must be >= 0, got {value}")]
    NegativeDamping {
        /// Name of the field.
        field: &'static str,
        /// Offending value, N·s/m.
        value: f64,
    },
    /// A parameter is NaN or infinite.
    #[error("{field} must be finite, got {value}")]
    NotFinite {
        /// Name of the field.
        field: &'static str,
        /// Offending value.
        value: f64,
    },
    /// Paper eq. (6) has no tire damping; the model given has ct != 0.
    #[error("closed form eq. (6) requires tire_damping = 0, got {tire_damping} N s/m")]
    TireDampingNotSupported {
        /// The model's tire damping ct, N·s/m.
        tire_damping: f64,
    },
}

impl AnalyticError {
    /// The name of the [`LinearQuarterCar`] field the error is about.
    pub fn field(&self) -> &'static str {
        match self {
            AnalyticError::NonPositive { field, .. }
            | AnalyticError::NegativeDamping { field, .. }
            | AnalyticError::NotFinite { field, .. } => field,
            AnalyticError::TireDampingNotSupported { .. } => "tire_damping",
        }
    }
}

impl LinearQuarterCar {
    /// Checks that the parameters describe a physical, well-posed model:
    /// masses and stiffnesses finite and strictly positive, dampings finite
    /// and non-negative. Fields are checked in declaration order; the first
    /// failure is returned.
    ///
    /// With these conditions `A` (see [`crate::analytic::state_space`]) is
    /// invertible (`det A = k kt / (M m) > 0`), so every FRF is finite at all
    /// frequencies including 0 Hz, and the system is asymptotically stable
    /// whenever `c > 0` or `ct > 0`.
    pub fn validate(&self) -> Result<(), AnalyticError> {
        let positive = [
            ("sprung_mass", self.sprung_mass),
            ("unsprung_mass", self.unsprung_mass),
            ("spring_rate", self.spring_rate),
        ];
        for (field, value) in positive {
            check_positive(field, value)?;
        }
        check_damping("damping", self.damping)?;
        check_positive("tire_stiffness", self.tire_stiffness)?;
        check_damping("tire_damping", self.tire_damping)?;
        Ok(())
    }

    /// Returns a copy with the suspension damping c (N·s/m) replaced.
    pub fn with_damping(mut self, damping: f64) -> Self {
        self.damping = damping;
        self
    }

    /// Returns a copy with the tire damping ct (N·s/m) replaced.
    pub fn with_tire_damping(mut self, tire_damping: f64) -> Self {
        self.tire_damping = tire_damping;
        self
    }
}

fn check_positive(field: &'static str, value: f64) -> Result<(), AnalyticError> {
    if !value.is_finite() {
        Err(AnalyticError::NotFinite { field, value })
    } else if value <= 0.0 {
        Err(AnalyticError::NonPositive { field, value })
    } else {
        Ok(())
    }
}

fn check_damping(field: &'static str, value: f64) -> Result<(), AnalyticError> {
    if !value.is_finite() {
        Err(AnalyticError::NotFinite { field, value })
    } else if value < 0.0 {
        Err(AnalyticError::NegativeDamping { field, value })
    } else {
        Ok(())
    }
}

impl LinearQuarterCar {
    /// The linear model of a quarter car that *is* linear: linear spring without stops, linear
    /// damper without hysteresis or friction, tire that cannot lift off. `None` otherwise (then
    /// no analytic FRF describes it exactly).
    pub fn from_car(car: &crate::model::QuarterCar) -> Option<Self> {
        use crate::model::{DamperCurve, SpringCurve};
        let s = &car.spring;
        let rate = match s.curve {
            SpringCurve::Linear { rate }
                if s.bump_stop.is_none() && s.hard_limit.is_none() && s.rebound_stop.is_none() =>
            {
                rate
            }
            _ => return None,
        };
        let d = &car.damper;
        let damping = match d.curve {
            DamperCurve::Linear { coefficient }
                if d.hysteresis.is_none() && d.friction.is_none() =>
            {
                coefficient
            }
            _ => return None,
        };
        if car.tire.lift_off {
            return None;
        }
        Some(Self {
            sprung_mass: car.sprung_mass,
            unsprung_mass: car.unsprung_mass,
            spring_rate: rate,
            damping,
            tire_stiffness: car.tire.stiffness,
            tire_damping: car.tire.damping,
        })
    }
}
