//! Integration engines. The CPU engine integrates [`crate::model`] with fixed-step RK4 over a
//! batch of variants, in f64 (the reference) or f32 (mirroring the GPU), feeding each output
//! sample to the variant's observers as it is produced: no time history is kept unless asked.

pub mod block;
pub mod cpu;
pub mod job;
pub mod progress;
pub mod rk4;

pub use cpu::CpuEngine;

/// Variants per batch of the CPU engines (and of `--batch-size` when no engine says otherwise).
pub const DEFAULT_BATCH: usize = 4096;

/// An integration engine: takes a batch of jobs, returns their results in the same order.
/// Every engine integrates the model of [`crate::model`] with RK4 and feeds the same observers;
/// the CPU engine in f64 is the reference the others are tested against.
pub trait Engine: Sync {
    /// Name for manifests and logs (e.g. `cpu-f64`).
    fn name(&self) -> String;
    /// Runs a batch; an error means no result of the batch can be trusted.
    fn run(&self, jobs: &[Job]) -> crate::Result<Vec<VariantResult>>;

    /// Variants per batch when the user gives none: what fills the engine without holding
    /// more than a few tens of MiB of observers ([`DEFAULT_BATCH`] on the CPU).
    fn preferred_batch_size(&self) -> usize {
        DEFAULT_BATCH
    }

    /// Seconds a device spent executing the integration kernel in all runs so far, where the
    /// engine can measure it apart from the host (GPU timestamp queries); `None` otherwise.
    fn device_seconds(&self) -> Option<f64> {
        None
    }

    /// Whether random roads should reach this engine tabulated on the half-step grid
    /// ([`crate::excitation::SampledRoad`]) rather than as harmonics: true for CPU engines,
    /// false for the GPU, which synthesises the harmonics itself.
    fn tabulated_roads(&self) -> bool {
        true
    }
}

pub use job::{Job, Outcome, Precision, VariantResult};
