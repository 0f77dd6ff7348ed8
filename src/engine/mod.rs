//! Integration engines. The CPU engine integrates [`crate::model`] with fixed-step RK4 over a
//! batch of variants, in f64 (the reference) or f32 (mirroring the GPU), feeding each output
//! sample to the variant's observers as it is produced: no time history is kept unless asked.

pub mod cpu;
pub mod job;
pub mod rk4;

pub use cpu::CpuEngine;
pub use job::{Job, Outcome, Precision, VariantResult};
