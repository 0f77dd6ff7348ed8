//! Is the time step stable? The quarter car is linearised at its stiffest (every stop engaged,
//! the steepest damper slope) and RK4's stability bound is checked on the largest eigenvalue.

use crate::analytic::{modes::max_eigen_magnitude, LinearQuarterCar};
use crate::model::{QuarterCar, System};

/// RK4 is stable for `|λ| dt` below about 2.61 whatever the damping ratio of the mode (the
/// boundary is 2.83 on the imaginary axis, 2.79 on the negative real axis and dips to 2.62 near
/// ζ ≈ 0.54).
pub const RK4_MARGIN: f64 = 2.6;

/// Fewer output samples than this per period of the fastest mode earns a warning on accuracy.
pub const STEPS_PER_PERIOD_WARN: f64 = 20.0;

/// The stiffest configuration of a plan.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Stiffest {
    /// Largest eigenvalue magnitude (rad/s).
    pub lambda: f64,
    /// Largest stable time step (s).
    pub dt_limit: f64,
    /// Largest spring tangent stiffness in the working range (N/m).
    pub spring_stiffness: f64,
    /// Largest damper slope (N s/m).
    pub damper_slope: f64,
}

/// Computes the stiffest linearisation of a car (about its static equilibrium `system`): spring
/// stiffness over compressions from 0.3 m below to 0.3 m above static (covering every stop a car
/// reaches), the damper's steepest slope (friction's `F_c / v_ε` included), and the first-order
/// lags (hysteresis, valve response).
pub fn stiffest(car: &QuarterCar, system: &System<f64>) -> Stiffest {
    let x0 = system.equilibrium.spring_compression;
    let k = car.spring.max_stiffness(x0 - 0.3, x0 + 0.3);
    let c = car.damper.max_slope();
    let lin = LinearQuarterCar {
        sprung_mass: car.sprung_mass,
        unsprung_mass: car.unsprung_mass,
        spring_rate: k,
        damping: c,
        tire_stiffness: car.tire.stiffness,
        tire_damping: car.tire.damping,
    };
    let mut lambda = max_eigen_magnitude(&lin);
    if let Some(h) = &car.damper.hysteresis {
        lambda = lambda.max(1.0 / h.time_constant);
    }
    if let Some(ctl) = &car.damper.control {
        lambda = lambda.max(1.0 / ctl.response_time);
    }
    Stiffest {
        lambda,
        dt_limit: RK4_MARGIN / lambda,
        spring_stiffness: k,
        damper_slope: c,
    }
}
