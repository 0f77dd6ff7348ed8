//! The GPU half of engine selection (feature `gpu`): `--engine gpu`, `auto` with a GPU, the
//! [`FallbackEngine`] that moves batches to the CPU when the GPU fails, and the adapter list of
//! `frfsweep devices`.

use super::cpu;
use crate::engine::job::{Job, Precision, VariantResult};
use crate::engine::Engine;
use crate::gpu::mirror::MirrorF32Engine;
use crate::gpu::GpuEngine;
use crate::Result;
use std::sync::Mutex;

/// The CPU engine behind a GPU (`auto`): the block engine in f64 (the sweep's precision
/// applies on the CPU); in f32 the shader's mirror, whose numbers are the GPU's op for op.
fn behind_gpu(precision: Precision) -> Result<Box<dyn Engine>> {
    match precision {
        Precision::F64 => cpu(precision),
        Precision::F32 => Ok(Box::new(MirrorF32Engine::new())),
    }
}

fn precision_note(precision: Precision) -> &'static str {
    match precision {
        Precision::F64 => "; f32 on the GPU",
        Precision::F32 => "",
    }
}

/// `--engine gpu`: the GPU engine (no usable adapter is an error) and its notice.
pub(super) fn gpu(precision: Precision) -> Result<(Box<dyn Engine>, String)> {
    let g = GpuEngine::new()?;
    let n = format!(
        "engine: {} (--engine gpu){}",
        g.name(),
        precision_note(precision)
    );
    Ok((Box::new(g), n))
}

/// `--engine auto`: the GPU engine with the CPU behind it where a usable hardware adapter
/// exists, else the CPU engine; and the notice saying which and why.
pub(super) fn auto(precision: Precision) -> Result<(Box<dyn Engine>, String)> {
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

/// The adapter lines of `frfsweep devices`: each adapter wgpu finds (honours `WGPU_BACKEND`)
/// and, when usable, the loop and dispatch policy it gets.
pub(super) fn devices() -> String {
    let all = crate::gpu::list_adapters();
    if all.is_empty() {
        return "no GPU adapter (the CPU engine will be used)\n".into();
    }
    let mut out = String::new();
    for a in all {
        out.push_str(&format!("{a}\n"));
        if a.unusable.is_none() {
            out.push_str(&format!(
                "{}\n",
                crate::gpu::policy::Policy::for_adapter(&a)
            ));
        }
    }
    out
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
