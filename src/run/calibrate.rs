//! The time estimate of `check`, from a rate measured on this machine: a short calibration run
//! of the sweep's own variants on the engine `run --engine cpu` would use.
//!
//! Up to one run batch of consecutive variants from the middle of the sweep are integrated as
//! one batch, so the block engine groups lanes as the run does (measured on the amplitude x
//! frequency map: in batches of 256 the same map runs at 6.9e7 variant-steps/s, in its one
//! batch of 2,400 at 1.6e8); each is cut to at most [`STEPS_BUDGET`] / variants steps so that
//! the calibration stays near half a second. The rate is their variant-steps over the wall
//! time; the estimate is the sweep's RK4 steps over that rate. Cutting the variants short skips
//! some of their observed samples, so the estimate leans low by the observers' share of the
//! cost (stepped-sine fits observe only after the settling cycles).

use crate::engine::Engine;
use crate::error::Result;
use crate::sweep::SweepFile;
use std::time::Instant;

/// Variant-steps of the calibration, at most (about 0.5 s at 2e8 variant-steps/s).
pub const STEPS_BUDGET: u64 = 100_000_000;

/// A measured rate.
#[derive(Debug, Clone, PartialEq)]
pub struct Calibration {
    /// Engine it ran on.
    pub engine: String,
    /// Variants integrated.
    pub variants: usize,
    /// Variant-steps integrated.
    pub steps: u64,
    /// Wall time (s).
    pub seconds: f64,
}

impl Calibration {
    /// Variant-steps per second.
    pub fn rate(&self) -> f64 {
        self.steps as f64 / self.seconds.max(1e-9)
    }
}

/// Runs the calibration batch of `file` on `engine`: at most `batch` variants, the run's batch
/// size.
pub fn calibrate(engine: &dyn Engine, file: &SweepFile, batch: usize) -> Result<Calibration> {
    let n = file.len();
    let k = n.clamp(1, batch.max(1));
    let n = n.max(k);
    // a contiguous window from the middle: neighbours share the road (a stepped sine's
    // frequency) as a run's blocks do
    let lo = (n - k) / 2;
    let idx: Vec<usize> = (lo..lo + k).collect();
    let cap = (STEPS_BUDGET / idx.len() as u64).max(1000);
    let mut jobs = Vec::with_capacity(idx.len());
    for &i in &idx {
        let mut j = file.plan(i)?.job(false)?;
        j.steps = j.steps.min(cap);
        jobs.push(j);
    }
    let steps = jobs.iter().map(|j| j.steps).sum();
    let t = Instant::now();
    engine.run(&jobs)?;
    Ok(Calibration {
        engine: engine.name(),
        variants: jobs.len(),
        steps,
        seconds: t.elapsed().as_secs_f64(),
    })
}
