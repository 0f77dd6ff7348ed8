//! Static equilibrium of the nonlinear spring: every run starts at rest.

use super::quarter_car::QuarterCar;
use super::ModelError;
use serde::Serialize;

/// The static solution.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Equilibrium {
    /// Spring compression from free length at rest (m), where `F_s(x_0) = M g`.
    pub spring_compression: f64,
    /// Static tire deflection `W / k_t` (m).
    pub tire_deflection: f64,
    /// Static wheel load `W = (M + m) g` (N).
    pub wheel_load: f64,
    /// Sprung weight `M g` carried by the spring (N).
    pub spring_load: f64,
    /// Tangent spring stiffness at rest (N/m).
    pub spring_stiffness: f64,
    /// Whether the bump stop is already in contact at rest (a warning sign for the setup).
    pub on_bump_stop: bool,
}

/// Solves `F_s(x_0) = M g` by bracketing and bisection refined with the secant step (the
/// characteristic is monotonic, so the root is unique where it exists).
pub fn solve_static(car: &QuarterCar) -> Result<Equilibrium, ModelError> {
    let target = car.sprung_mass * car.gravity;
    let f = |x: f64| car.spring.force(x) - target;
    let (mut lo, mut hi) = (-1.0, 1.0);
    let mut grow = 0;
    while f(hi) < 0.0 {
        hi *= 2.0;
        grow += 1;
        if grow > 20 {
            return Err(ModelError::NoEquilibrium(format!(
                "the spring never carries the sprung weight {target:.1} N (force {:.1} N at {hi} m compression)",
                car.spring.force(hi)
            )));
        }
    }
    while f(lo) > 0.0 {
        lo *= 2.0;
        grow += 1;
        if grow > 40 {
            return Err(ModelError::NoEquilibrium(
                "the spring force is above the sprung weight at every extension".into(),
            ));
        }
    }
    for _ in 0..200 {
        let mid = 0.5 * (lo + hi);
        if f(mid) > 0.0 {
            hi = mid;
        } else {
            lo = mid;
        }
        if hi - lo < 1e-15 {
            break;
        }
    }
    let x0 = 0.5 * (lo + hi);
    Ok(Equilibrium {
        spring_compression: x0,
        tire_deflection: (car.sprung_mass + car.unsprung_mass) * car.gravity / car.tire.stiffness,
        wheel_load: (car.sprung_mass + car.unsprung_mass) * car.gravity,
        spring_load: target,
        spring_stiffness: car.spring.stiffness(x0),
        on_bump_stop: car.spring.bump_stop.map(|b| x0 > b.gap).unwrap_or(false),
    })
}
