//! The GPU engine: the quarter car as a WGSL compute shader run through `wgpu` (Vulkan, Metal,
//! DX12 or GL), one invocation per variant, f32 arithmetic.
//!
//! - [`device`]: adapter selection, capability checks, [`list_adapters`].
//! - [`layout`]: the `bytemuck::Pod` structs that cross to the shader, checked against its layout.
//! - [`phase`]: the exact integer phase of the road inputs (no `sin(2π f t)` of an f32 `t`).
//! - [`pack`]: jobs to buffers and the dispatch [`pack::Schedule`].
//! - [`reduce`]: the device's accumulators (folded on the device, read once per batch) and
//!   streamed records to observers, in f64 (Gram matrix in closed form, Welch spectra).
//! - [`pipeline`]: shader sources (the generated prelude, the specialisation), naga validation,
//!   pipelines.
//! - [`policy`]: per-adapter loop limits, dispatch lengths, batch and workgroup sizes.
//! - [`hinge`]: a table every variant of a batch shares, as hinge constants in the kernel.
//! - [`engine`]: [`GpuEngine`], the [`crate::engine::Engine`].
//! - [`mirror`]: [`MirrorF32Engine`], the shader's op-for-op CPU twin (f32).
//!
//! Engine selection with fallback is [`crate::select`], above this module and [`crate::engine`].

pub mod device;
pub mod engine;
pub mod hinge;
pub mod layout;
pub mod mirror;
pub mod pack;
pub mod phase;
pub mod pipeline;
pub mod policy;
pub mod reduce;

pub use device::{list_adapters, AdapterSummary, GpuContext};
pub use engine::{GpuEngine, GpuOptions, ProbeReading};
pub use mirror::MirrorF32Engine;
