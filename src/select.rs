//! Choosing the engine (above both the CPU engines of [`crate::engine`] and the GPU engine of
//! [`crate::gpu`], so that neither imports the other): `--engine auto|cpu|cpu-reference|gpu`.
//!
//! - `cpu`: the block engine (variants in SIMD lanes, [`crate::engine::block`]) in the sweep's
//!   precision.
//! - `cpu-reference`: the scalar reference engine ([`CpuEngine`]), one variant at a time: the
//!   definition the others are tested against, 30-70x slower.
//! - `gpu`: the GPU engine; no usable adapter is an error.
//! - `auto`: the GPU engine when a usable adapter exists, else the CPU engine; and if the GPU
//!   fails on a batch (unsupported input, lost device, failed map), that batch and the rest run
//!   on the CPU: in f32 on the shader's op-for-op mirror ([`MirrorF32Engine`]), so that the
//!   batches moved off the GPU give the GPU's numbers. Every choice comes with a one-line notice saying which engine and why.

use crate::engine::block::BlockEngine;
use crate::engine::cpu::CpuEngine;
use crate::engine::job::{Job, Precision, VariantResult};
use crate::engine::Engine;
use crate::gpu::mirror::MirrorF32Engine;
use crate::gpu::GpuEngine;
use crate::Result;
use std::sync::Mutex;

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

/// The CPU engine behind a GPU (`auto`): the block engine in f64 (the sweep's precision
/// applies on the CPU); in f32 the shader's mirror, whose numbers are the GPU's op for op.
fn behind_gpu(precision: Precision) -> Result<Box<dyn Engine>> {
    match precision {
        Precision::F64 => cpu(precision),
        Precision::F32 => Ok(Box::new(MirrorF32Engine::new())),
    }
}

fn reference(precision: Precision) -> Box<dyn Engine> {
    Box::new(CpuEngine::new(precision))
}

fn precision_note(precision: Precision) -> &'static str {
    match precision {
        Precision::F64 => "; f32 on the GPU",
        Precision::F32 => "",
    }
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
        EngineChoice::Gpu => {
            let g = GpuEngine::new()?;
            let n = format!(
                "engine: {} (--engine gpu){}",
                g.name(),
                precision_note(precision)
            );
            Ok((Box::new(g), n))
        }
        EngineChoice::Auto => {
            // A software rasterizer (llvmpipe/lavapipe) runs the f32 shader on the same cores as
            // the CPU engine: auto keeps the CPU engine (and the sweep's precision) there;
            // --engine gpu picks it (on the bilinear bench map it ran at 4e7 variant-steps/s in
            // f32, the block CPU engine at 6e8 in f64: BENCHMARKS.md). The adapter is looked at
            // before a device is opened, so that choosing the CPU costs no device or pipeline.
            match crate::gpu::device::preferred_adapter() {
                None => {
                    let c = cpu(precision)?;
                    let n = format!("engine: {} (auto: no GPU adapter)", c.name());
                    return Ok((c, n));
                }
                Some(a) if a.device_type.eq_ignore_ascii_case("cpu") => {
                    let c = cpu(precision)?;
                    let n = format!(
                        "engine: {} (auto: the only GPU, {}, is software; --engine gpu to use it)",
                        c.name(),
                        short(&a.name)
                    );
                    return Ok((c, n));
                }
                Some(_) => {}
            }
            match GpuEngine::new() {
                Ok(g) => {
                    let n = format!(
                        "engine: {} (auto: GPU found){}",
                        g.name(),
                        precision_note(precision)
                    );
                    Ok((Box::new(FallbackEngine::new(g, behind_gpu(precision)?)), n))
                }
                Err(e) => {
                    let c = cpu(precision)?;
                    let n = format!(
                        "engine: {} (auto: GPU unusable: {})",
                        c.name(),
                        short(&e.to_string())
                    );
                    Ok((c, n))
                }
            }
        }
    }
}

/// The first 60 characters of `s` (adapter names and driver errors run long).
fn short(s: &str) -> String {
    let first = s.lines().next().unwrap_or("");
    if first.chars().count() <= 60 {
        first.to_string()
    } else {
        format!("{}...", first.chars().take(57).collect::<String>())
    }
}

/// The GPU engine with a CPU engine behind it: the first GPU error moves that batch and every
/// later one to the CPU, with a notice on stderr; [`Engine::name`] says which engines ran.
pub struct FallbackEngine {
    gpu: GpuEngine,
    cpu: Box<dyn Engine>,
    failed: Mutex<Option<String>>,
}

impl FallbackEngine {
    /// `gpu` first, `cpu` after a GPU failure.
    pub fn new(gpu: GpuEngine, cpu: Box<dyn Engine>) -> Self {
        Self {
            gpu,
            cpu,
            failed: Mutex::new(None),
        }
    }

    /// Why the GPU was given up, if it was.
    pub fn fallback_reason(&self) -> Option<String> {
        self.failed.lock().ok().and_then(|g| g.clone())
    }
}

impl Engine for FallbackEngine {
    fn name(&self) -> String {
        match self.fallback_reason() {
            None => self.gpu.name(),
            Some(why) => format!(
                "{} (fell back from {}: {why})",
                self.cpu.name(),
                self.gpu.name()
            ),
        }
    }

    fn run(&self, jobs: &[Job]) -> Result<Vec<VariantResult>> {
        if self.fallback_reason().is_none() {
            match self.gpu.run(jobs) {
                Ok(r) => return Ok(r),
                // abandoned (Ctrl-C), not failed: no fallback
                Err(crate::Error::Abandoned) => return Err(crate::Error::Abandoned),
                Err(e) => {
                    eprintln!(
                        "engine: {} failed ({e}); this and later batches run on {}",
                        self.gpu.name(),
                        self.cpu.name()
                    );
                    if let Ok(mut g) = self.failed.lock() {
                        *g = Some(e.to_string());
                    }
                }
            }
        }
        self.cpu.run(jobs)
    }

    fn preferred_batch_size(&self) -> usize {
        self.gpu.preferred_batch_size()
    }

    fn device_seconds(&self) -> Option<f64> {
        // the CPU batches after a fallback are not device time
        self.fallback_reason()
            .is_none()
            .then(|| self.gpu.device_seconds())
            .flatten()
    }

    fn tabulated_roads(&self) -> bool {
        // while the GPU runs, roads go to it as harmonics; after a fallback the CPU evaluates
        // the harmonics directly (slower, same values)
        self.fallback_reason().is_some()
    }
}
