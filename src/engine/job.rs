//! What one variant's run is: the system, its input, the timing, the observers it feeds.

use crate::excitation::Excitation;
use crate::model::System;
use crate::observe::{ObserverConfig, Observers};
use serde::{Deserialize, Serialize};

/// Float type the engine integrates in.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, Default)]
#[serde(rename_all = "lowercase")]
pub enum Precision {
    /// Double precision: the reference.
    #[default]
    F64,
    /// Single precision, as the GPU computes.
    F32,
}

/// One variant to simulate.
#[derive(Debug, Clone)]
pub struct Job {
    /// The quarter car about static equilibrium.
    pub system: System<f64>,
    /// Road input.
    pub excitation: Excitation,
    /// Integration time step (s).
    pub dt: f64,
    /// Number of RK4 steps.
    pub steps: u64,
    /// Integration steps per output sample (output rate = 1 / (dt · decimation)).
    pub decimation: u32,
    /// Time (s) from which observers measure (samples before it are settling).
    pub measure_start: f64,
    /// Which observers to run.
    pub observers: ObserverConfig,
}

/// How a run ended.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Outcome {
    /// RK4 steps executed.
    pub steps: u64,
    /// Time (s) at which the state became non-finite or ran away, if it did.
    pub diverged_at: Option<f64>,
}

/// A variant's result: how it ended and what its observers saw.
#[derive(Debug)]
pub struct VariantResult {
    /// How the run ended.
    pub outcome: Outcome,
    /// The observers, finished.
    pub observers: Observers,
}
