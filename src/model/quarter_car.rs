//! The 2-DOF quarter car: parameters as specified, and the system about static equilibrium
//! that the engines integrate.
//!
//! Positions `z_M` (sprung) and `z_m` (unsprung) are measured upward from static equilibrium
//! (m). Spring compression is `x = x_0 + z_m - z_M` and compression velocity `v = ż_m - ż_M`.
//! With gravity `g` included through the static loads:
//!
//! ```text
//! M z̈_M = ΔF_s(z_m - z_M) + F_d
//! m z̈_m = ΔF_t - ΔF_s(z_m - z_M) - F_d
//! ```
//!
//! where `ΔF_s(δ) = F_s(x_0 + δ) - M g` is the spring force change from static, `F_d` the damper
//! force and `ΔF_t >= -(M + m) g` the dynamic tire force. Writing the forces as changes from
//! static keeps f32 precise and places lift-off (`ΔF_t = -W`) and bump-stop contact exactly where
//! the full equations with gravity put them.

use super::damper::Damper;
use super::equilibrium::{solve_static, Equilibrium};
use super::spring::Spring;
use super::tire::Tire;
use super::ModelError;
use num_traits::Float;

/// Standard gravity (m/s²).
pub const STANDARD_GRAVITY: f64 = 9.80665;

/// A quarter car as specified: spring in free-length coordinates.
#[derive(Debug, Clone, PartialEq)]
pub struct QuarterCar {
    /// Sprung mass `M` (kg), the corner's share of the body.
    pub sprung_mass: f64,
    /// Unsprung mass `m` (kg): wheel, tire, hub, brake, part of the links.
    pub unsprung_mass: f64,
    /// Gravitational acceleration `g` (m/s²).
    pub gravity: f64,
    /// Suspension spring (compression from free length).
    pub spring: Spring<f64>,
    /// Shock absorber.
    pub damper: Damper<f64>,
    /// Tire.
    pub tire: Tire<f64>,
}

/// Number of state variables: `z_M, ż_M, z_m, ż_m, F_v, u`.
pub const STATE_LEN: usize = 6;

/// Integration state: `[z_M (m), ż_M (m/s), z_m (m), ż_m (m/s), F_v (N, lagged viscous damper
/// force; used with hysteresis), u (1, adjustable damper blend)]`.
pub type State<T> = [T; STATE_LEN];

/// Index of each state variable.
pub mod idx {
    /// Sprung displacement (m).
    pub const ZS: usize = 0;
    /// Sprung velocity (m/s).
    pub const VS: usize = 1;
    /// Unsprung displacement (m).
    pub const ZU: usize = 2;
    /// Unsprung velocity (m/s).
    pub const VU: usize = 3;
    /// Lagged damper force (N).
    pub const FH: usize = 4;
    /// Adjustable damper blend (1).
    pub const U: usize = 5;
}

/// Road input at one instant.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Road<T> {
    /// Road displacement `z_r` (m, upward).
    pub z: T,
    /// Road velocity `ż_r` (m/s).
    pub v: T,
}

/// Everything the equations produce at one instant, beyond the state derivative.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Forces<T> {
    /// Spring force change from static `ΔF_s` (N).
    pub spring: T,
    /// Damper force `F_d` (N, positive resisting compression).
    pub damper: T,
    /// Dynamic tire force `ΔF_t` (N).
    pub tire: T,
    /// Sprung acceleration `z̈_M` (m/s²).
    pub sprung_acceleration: T,
    /// Unsprung acceleration `z̈_m` (m/s²).
    pub unsprung_acceleration: T,
}

/// The quarter car about static equilibrium, in the float type the engine integrates.
#[derive(Debug, Clone, PartialEq)]
pub struct System<T> {
    /// `1 / M` (1/kg).
    pub inv_sprung_mass: T,
    /// `1 / m` (1/kg).
    pub inv_unsprung_mass: T,
    /// Static wheel load `W = (M + m) g` (N).
    pub static_wheel_load: T,
    /// Spring about the static compression.
    pub spring: Spring<T>,
    /// Damper.
    pub damper: Damper<T>,
    /// Tire.
    pub tire: Tire<T>,
    /// The static solution the system is written about (always f64).
    pub equilibrium: Equilibrium,
}

impl QuarterCar {
    /// Solves static equilibrium and writes the system about it, in f64.
    pub fn system(&self) -> Result<System<f64>, ModelError> {
        let eq = solve_static(self)?;
        Ok(System {
            inv_sprung_mass: 1.0 / self.sprung_mass,
            inv_unsprung_mass: 1.0 / self.unsprung_mass,
            static_wheel_load: eq.wheel_load,
            spring: self.spring.about(eq.spring_compression),
            damper: self.damper.clone(),
            tire: self.tire,
            equilibrium: eq,
        })
    }
}

impl<T: Float> System<T> {
    /// Initial state: at rest in static equilibrium (adjustable blend at its initial command).
    pub fn initial_state(&self) -> State<T> {
        let mut s = [T::zero(); STATE_LEN];
        if let Some(c) = &self.damper.control {
            s[idx::U] = c.initial;
        }
        s
    }

    /// Forces and accelerations at state `s`, road `r`, time `t` (s).
    #[inline]
    pub fn forces(&self, s: &State<T>, r: Road<T>) -> Forces<T> {
        let defl = s[idx::ZU] - s[idx::ZS];
        let vc = s[idx::VU] - s[idx::VS];
        let fs = self.spring.force(defl);
        let fv = if self.damper.hysteresis.is_some() {
            s[idx::FH]
        } else {
            self.damper.static_force(vc, s[idx::U])
        };
        let fd = fv + self.damper.friction_force(vc);
        let ft =
            self.tire
                .dynamic_force(r.z - s[idx::ZU], r.v - s[idx::VU], self.static_wheel_load);
        Forces {
            spring: fs,
            damper: fd,
            tire: ft,
            sprung_acceleration: (fs + fd) * self.inv_sprung_mass,
            unsprung_acceleration: (ft - fs - fd) * self.inv_unsprung_mass,
        }
    }

    /// State derivative `ds/dt` at time `t` (s).
    #[inline]
    pub fn derivative(&self, t: T, s: &State<T>, r: Road<T>) -> State<T> {
        let f = self.forces(s, r);
        let mut d = [T::zero(); STATE_LEN];
        d[idx::ZS] = s[idx::VS];
        d[idx::VS] = f.sprung_acceleration;
        d[idx::ZU] = s[idx::VU];
        d[idx::VU] = f.unsprung_acceleration;
        if let Some(h) = &self.damper.hysteresis {
            let vc = s[idx::VU] - s[idx::VS];
            d[idx::FH] = (self.damper.static_force(vc, s[idx::U]) - s[idx::FH]) / h.time_constant;
        }
        if let Some(c) = &self.damper.control {
            d[idx::U] = (c.command_at(t) - s[idx::U]) / c.response_time;
        }
        d
    }

    /// Converts the system to another float type (the equilibrium stays f64).
    pub fn cast<U: Float>(&self) -> System<U> {
        let c = |v: T| U::from(v).unwrap();
        System {
            inv_sprung_mass: c(self.inv_sprung_mass),
            inv_unsprung_mass: c(self.inv_unsprung_mass),
            static_wheel_load: c(self.static_wheel_load),
            spring: self.spring.cast(),
            damper: self.damper.cast(),
            tire: self.tire.cast(),
            equilibrium: self.equilibrium,
        }
    }
}
