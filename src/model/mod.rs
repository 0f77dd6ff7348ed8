//! The quarter-car physics, defined once: components, equations of motion, static equilibrium.
//! Nothing here knows about engines or files.

pub mod damper;
pub mod defaults;
pub mod equilibrium;
pub mod quarter_car;
pub mod response;
pub mod spring;
pub mod table;
pub mod tire;

pub use damper::{Control, Damper, DamperCurve, Friction, Hysteresis};
pub use equilibrium::Equilibrium;
pub use quarter_car::{idx, Forces, QuarterCar, Road, State, System, STANDARD_GRAVITY, STATE_LEN};
pub use response::{Response, ResponseSample};
pub use spring::{BumpStop, HardLimit, ReboundStop, Spring, SpringCurve};
pub use table::PiecewiseLinear;
pub use tire::Tire;

/// What can go wrong in the physics itself.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum ModelError {
    /// The spring cannot carry the sprung weight anywhere.
    #[error("no static equilibrium: {0}")]
    NoEquilibrium(String),
}
