//! The documented default vehicle: the front corner of a mid-size passenger car.
//!
//! | quantity | value | where it comes from |
//! |---|---|---|
//! | sprung mass `M` | 300 kg | 1250 kg car, 55 % on the front axle: 344 kg per front wheel, less the unsprung 40 kg, rounded (the set used throughout the quarter-car literature) |
//! | unsprung mass `m` | 40 kg | wheel 10 kg, tire 9 kg, knuckle, hub and brake 14 kg, half of the strut and links 7 kg |
//! | spring | table, ~25 kN/m wheel rate, slightly progressive | a MacPherson front coil spring (the paper's Fig. 8 shape): static compression 0.118 m |
//! | bump stop | contact 6 cm above static, 30 kN/m rising with 2e7 N/m³ | polyurethane jounce bumper |
//! | hard limit | 11 cm above static, 1e7 N/m | the "completely compressed" point of the paper's Fig. 8 |
//! | rebound stop | 8 cm below static, 50 kN/m | top-out spring |
//! | tire | 200 kN/m, 50 N s/m, lifts off | a 205/55 R16 at 2.3 bar |
//! | damper | asymmetric table, low speed ~2800 N s/m, high speed ~1440 N s/m (mean of rebound and compression) | the paper's reference front damper (its static bilinear fit: 2815 / 1440 N s/m), rebound stronger than compression |
//! | hysteresis | τ = 4 ms | valve and oil compliance lag |
//! | friction | 40 N, smoothed over 5 mm/s | rod seal and strut bearing friction |
//!
//! Linearised about static equilibrium (`frfsweep analytic`: tangent spring rate 25.6 kN/m,
//! damper slope 2800 N s/m at zero velocity, no friction or hysteresis): body mode |λ|/2π = 1.46 Hz
//! with ζ = 0.44, wheel hop 11.3 Hz with ζ = 0.51.

use super::damper::{signed_table, Damper, DamperCurve, Friction, Hysteresis};
use super::quarter_car::{QuarterCar, STANDARD_GRAVITY};
use super::spring::{BumpStop, HardLimit, ReboundStop, Spring, SpringCurve};
use super::table::PiecewiseLinear;
use super::tire::Tire;

/// Default sprung mass (kg).
pub const SPRUNG_MASS: f64 = 300.0;
/// Default unsprung mass (kg).
pub const UNSPRUNG_MASS: f64 = 40.0;
/// Default tire stiffness (N/m).
pub const TIRE_STIFFNESS: f64 = 200_000.0;
/// Default tire damping (N s/m).
pub const TIRE_DAMPING: f64 = 50.0;

/// Default spring table: compression from free length (m).
pub const SPRING_COMPRESSION: [f64; 5] = [0.0, 0.05, 0.10, 0.15, 0.20];
/// Default spring table: force (N).
pub const SPRING_FORCE: [f64; 5] = [0.0, 1230.0, 2480.0, 3760.0, 5060.0];

/// Default damper, compression branch: velocity (m/s).
pub const DAMPER_COMPRESSION_VELOCITY: [f64; 6] = [0.05, 0.1, 0.2, 0.3, 0.5, 1.0];
/// Default damper, compression branch: force (N). Slope 2300 N s/m to 0.2 m/s, ~1180 above.
pub const DAMPER_COMPRESSION_FORCE: [f64; 6] = [115.0, 230.0, 460.0, 578.0, 814.0, 1404.0];
/// Default damper, rebound branch: velocity (m/s).
pub const DAMPER_REBOUND_VELOCITY: [f64; 6] = [0.05, 0.1, 0.2, 0.3, 0.5, 1.0];
/// Default damper, rebound branch: force magnitude (N). Slope 3300 N s/m to 0.2 m/s, ~1700 above.
pub const DAMPER_REBOUND_FORCE: [f64; 6] = [165.0, 330.0, 660.0, 830.0, 1170.0, 2020.0];

/// The default spring with its stops (free-length coordinates).
pub fn spring() -> Spring<f64> {
    Spring {
        curve: SpringCurve::Table(PiecewiseLinear::new(
            SPRING_COMPRESSION.to_vec(),
            SPRING_FORCE.to_vec(),
        )),
        bump_stop: Some(BumpStop {
            gap: 0.178,
            stiffness: 30_000.0,
            progression: 2.0e7,
        }),
        hard_limit: Some(HardLimit {
            compression: 0.228,
            stiffness: 1.0e7,
        }),
        rebound_stop: Some(ReboundStop {
            compression: 0.038,
            stiffness: 50_000.0,
        }),
        offset: 0.0,
    }
}

/// The default nonlinear damper (static table, with hysteresis and friction on).
pub fn damper() -> Damper<f64> {
    Damper {
        curve: DamperCurve::Table(signed_table(
            &DAMPER_COMPRESSION_VELOCITY,
            &DAMPER_COMPRESSION_FORCE,
            &DAMPER_REBOUND_VELOCITY,
            &DAMPER_REBOUND_FORCE,
        )),
        hysteresis: Some(Hysteresis {
            time_constant: 0.004,
        }),
        friction: Some(Friction {
            force: 40.0,
            smoothing_velocity: 0.005,
        }),
        control: None,
    }
}

/// The default vehicle: nonlinear spring, nonlinear damper, tire that lifts off.
pub fn vehicle() -> QuarterCar {
    QuarterCar {
        sprung_mass: SPRUNG_MASS,
        unsprung_mass: UNSPRUNG_MASS,
        gravity: STANDARD_GRAVITY,
        spring: spring(),
        damper: damper(),
        tire: Tire {
            stiffness: TIRE_STIFFNESS,
            damping: TIRE_DAMPING,
            lift_off: true,
        },
    }
}

/// A fully linear quarter car (bonded tire, linear spring and damper): the model of eq. (6).
pub fn linear_vehicle(spring_rate: f64, damping: f64) -> QuarterCar {
    QuarterCar {
        sprung_mass: SPRUNG_MASS,
        unsprung_mass: UNSPRUNG_MASS,
        gravity: STANDARD_GRAVITY,
        spring: Spring::linear(spring_rate),
        damper: Damper::linear(damping),
        tire: Tire {
            stiffness: TIRE_STIFFNESS,
            damping: 0.0,
            lift_off: false,
        },
    }
}
