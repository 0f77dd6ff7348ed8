//! The responses every run can report.

use super::quarter_car::{idx, Forces, Road, State, System};
use num_traits::Float;
use serde::{Deserialize, Serialize};

/// A response channel of the quarter car.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize, PartialOrd, Ord)]
#[serde(rename_all = "snake_case")]
pub enum Response {
    /// Sprung-mass displacement `z_M` (m).
    SprungDisplacement,
    /// Unsprung-mass displacement `z_m` (m).
    UnsprungDisplacement,
    /// Sprung-mass acceleration `z̈_M` (m/s²).
    SprungAcceleration,
    /// Unsprung-mass acceleration `z̈_m` (m/s²).
    UnsprungAcceleration,
    /// Suspension deflection `z_m - z_M` (m, compression positive; the paper's `z_M - z_m` with
    /// the opposite sign).
    SuspensionDeflection,
    /// Dynamic tire force `ΔF_t` (N).
    TireForce,
    /// Total tire contact force `W + ΔF_t` (N, never negative with lift-off).
    TotalTireForce,
    /// Damper force (N).
    DamperForce,
}

impl Response {
    /// Every response, in output order.
    pub const ALL: [Response; 8] = [
        Response::SprungDisplacement,
        Response::UnsprungDisplacement,
        Response::SprungAcceleration,
        Response::UnsprungAcceleration,
        Response::SuspensionDeflection,
        Response::TireForce,
        Response::TotalTireForce,
        Response::DamperForce,
    ];

    /// The paper's five FRF responses.
    pub const PAPER: [Response; 5] = [
        Response::SprungDisplacement,
        Response::UnsprungDisplacement,
        Response::SprungAcceleration,
        Response::SuspensionDeflection,
        Response::TireForce,
    ];

    /// Name as used in sweep files and output file names.
    pub fn name(self) -> &'static str {
        match self {
            Response::SprungDisplacement => "sprung_displacement",
            Response::UnsprungDisplacement => "unsprung_displacement",
            Response::SprungAcceleration => "sprung_acceleration",
            Response::UnsprungAcceleration => "unsprung_acceleration",
            Response::SuspensionDeflection => "suspension_deflection",
            Response::TireForce => "tire_force",
            Response::TotalTireForce => "total_tire_force",
            Response::DamperForce => "damper_force",
        }
    }

    /// Unit of the response.
    pub fn unit(self) -> &'static str {
        match self {
            Response::SprungDisplacement
            | Response::UnsprungDisplacement
            | Response::SuspensionDeflection => "m",
            Response::SprungAcceleration | Response::UnsprungAcceleration => "m/s^2",
            Response::TireForce | Response::TotalTireForce | Response::DamperForce => "N",
        }
    }

    /// Unit of the FRF of this response per metre of road displacement.
    pub fn frf_unit(self) -> &'static str {
        match self {
            Response::SprungDisplacement
            | Response::UnsprungDisplacement
            | Response::SuspensionDeflection => "m/m",
            Response::SprungAcceleration | Response::UnsprungAcceleration => "(m/s^2)/m",
            Response::TireForce | Response::TotalTireForce | Response::DamperForce => "N/m",
        }
    }

    /// Parses a name.
    pub fn from_name(s: &str) -> Option<Response> {
        Self::ALL.iter().copied().find(|r| r.name() == s)
    }
}

/// Every response at one output instant (f64, whatever the engine integrates in).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct ResponseSample {
    /// Time (s).
    pub t: f64,
    /// Road displacement (m).
    pub road: f64,
    /// Values indexed like [`Response::ALL`].
    pub values: [f64; 8],
    /// Whether the tire is off the road.
    pub lifted_off: bool,
    /// Whether the bump stop or hard limit is in contact.
    pub on_bump_stop: bool,
}

impl ResponseSample {
    /// Value of one response.
    pub fn get(&self, r: Response) -> f64 {
        self.values[r as usize]
    }

    /// Computes the sample from state and road.
    pub fn from_state<T: Float>(sys: &System<T>, t: f64, s: &State<T>, r: Road<T>) -> Self {
        let f: Forces<T> = sys.forces(s, r);
        let c = |v: T| v.to_f64().unwrap_or(f64::NAN);
        let w = c(sys.static_wheel_load);
        let ft = c(f.tire);
        let defl = s[idx::ZU] - s[idx::ZS];
        Self {
            t,
            road: c(r.z),
            values: [
                c(s[idx::ZS]),
                c(s[idx::ZU]),
                c(f.sprung_acceleration),
                c(f.unsprung_acceleration),
                c(defl),
                ft,
                w + ft,
                c(f.damper),
            ],
            lifted_off: sys.tire.lift_off && w + ft <= 0.0,
            on_bump_stop: sys.spring.in_bump_stop(defl),
        }
    }
}
