//! Choosing the engine (above both the CPU engines of [`crate::engine`] and the GPU engine of
//! `crate::gpu`, so that neither imports the other): `--engine auto|cpu|cpu-reference|gpu`.
//!
//! - `cpu`: the block engine (variants in SIMD lanes, [`crate::engine::block`]) in the sweep's
//!   precision.
//! - `cpu-reference`: the scalar reference engine ([`CpuEngine`]), one variant at a time: the
//!   definition the others are tested against, 30-70x slower.
//! - `gpu`: the GPU engine; no usable adapter is an error.
//! - `auto`: the GPU engine when a usable adapter exists, else the CPU engine; and if the GPU
//!   fails on a batch (unsupported input, lost device, failed map), that batch and the rest run
//!   on the CPU: in f32 on the shader's op-for-op mirror (`MirrorF32Engine`), so that the
//!   batches moved off the GPU give the GPU's numbers. Every choice comes with a one-line notice saying which engine and why.
//!
//! The GPU half lives in `gpu.rs` (feature `gpu`, on by default); a build without it compiles
//! `cpu_only.rs` instead, where `gpu` is an [`crate::Error::FeatureMissing`] error naming the
//! feature and `auto` is the CPU engine.

use crate::engine::block::BlockEngine;
use crate::engine::cpu::CpuEngine;
use crate::engine::job::Precision;
use crate::engine::Engine;
use crate::Result;

#[cfg(feature = "gpu")]
mod gpu;
#[cfg(feature = "gpu")]
use gpu as backend;
#[cfg(feature = "gpu")]
pub use gpu::FallbackEngine;

#[cfg(not(feature = "gpu"))]
mod cpu_only;
#[cfg(not(feature = "gpu"))]
use cpu_only as backend;

/// The engine the user asks for.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum EngineChoice {
    /// GPU when available, else CPU.
    #[default]
    Auto,
    /// The CPU engine (the block engine in the sweep's precision).
    Cpu,
    /// The scalar reference CPU engine.
    CpuReference,
    /// The GPU engine (an error without a usable adapter).
    Gpu,
}

impl std::str::FromStr for EngineChoice {
    type Err = String;
    fn from_str(s: &str) -> std::result::Result<Self, String> {
        match s {
            "auto" => Ok(Self::Auto),
            "cpu" => Ok(Self::Cpu),
            "cpu-reference" => Ok(Self::CpuReference),
            "gpu" => Ok(Self::Gpu),
            _ => Err(format!(
                "unknown engine \"{s}\" (auto, cpu, cpu-reference, gpu)"
            )),
        }
    }
}

/// The CPU engine of `precision` that `--engine cpu` runs: the block engine, on the
/// instruction set `FRFSWEEP_ISA` forces or the best this CPU has ([`crate::engine::block::Isa::selected`]; a
/// forced one this CPU lacks is an error).
pub fn cpu(precision: Precision) -> Result<Box<dyn Engine>> {
    Ok(Box::new(BlockEngine::selected(precision)?))
}

fn reference(precision: Precision) -> Box<dyn Engine> {
    Box::new(CpuEngine::new(precision))
}

/// The engine for `choice` and the sweep's `precision`, and a one-line notice.
pub fn select(choice: EngineChoice, precision: Precision) -> Result<(Box<dyn Engine>, String)> {
    match choice {
        EngineChoice::Cpu => {
            let e = cpu(precision)?;
            let n = format!("engine: {} (--engine cpu)", e.name());
            Ok((e, n))
        }
        EngineChoice::CpuReference => {
            let e = reference(precision);
            let n = format!("engine: {} (--engine cpu-reference)", e.name());
            Ok((e, n))
        }
        EngineChoice::Gpu => backend::gpu(precision),
        EngineChoice::Auto => backend::auto(precision),
    }
}

/// What `frfsweep devices` prints: the CPU's instruction sets, then each GPU adapter with its
/// policy (or, in a build without the `gpu` feature, a line saying so).
pub fn devices() -> String {
    let mut out = crate::engine::block::isa::describe_cpu();
    out.push_str(&backend::devices());
    out
}
