//! Integration engines. The CPU engine integrates [`crate::model`] with fixed-step RK4 over a
//! batch of variants, in f64 (the reference) or f32 (mirroring the GPU), feeding each output
//! sample to the variant's observers as it is produced: no time history is kept unless asked.

pub mod block;
pub mod cpu;
pub mod job;
pub mod rk4;

pub use cpu::CpuEngine;

/// An integration engine: takes a batch of jobs, returns their results in the same order.
/// Every engine integrates the model of [`crate::model`] with RK4 and feeds the same observers;
/// the CPU engine in f64 is the reference the others are tested against.
pub trait Engine: Sync {
    /// Name for manifests and logs (e.g. `cpu-f64`).
    fn name(&self) -> String;
    /// Runs a batch; an error means no result of the batch can be trusted.
    fn run(&self, jobs: &[Job]) -> crate::Result<Vec<VariantResult>>;
}
pub use job::{Job, Outcome, Precision, VariantResult};
