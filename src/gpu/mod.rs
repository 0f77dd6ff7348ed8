//! The GPU engine: the quarter car as a WGSL compute shader run through `wgpu` (Vulkan, Metal,
//! DX12 or GL), one invocation per variant, f32 arithmetic.
//!
//! - [`device`]: adapter selection, capability checks, [`list_adapters`].
//! - [`layout`]: the `bytemuck::Pod` structs that cross to the shader, checked against its layout.
//! - [`phase`]: the exact integer phase of the road inputs (no `sin(2π f t)` of an f32 `t`).
//! - [`pack`]: jobs to buffers and the dispatch schedule (chunks below the driver's loop limit).
//! - [`reduce`]: per-chunk partial sums to observers, in f64 (Gram matrix in closed form).
//! - [`pipeline`]: shader sources, naga validation, pipelines.
//! - [`engine`]: [`GpuEngine`], the [`crate::engine::Engine`].
//!
//! The CPU mirror of the shader is [`crate::engine::mirror_f32`]; engine selection with
//! fallback is [`crate::engine::select`].

pub mod device;
pub mod engine;
pub mod layout;
pub mod pack;
pub mod phase;
pub mod pipeline;
pub mod reduce;

pub use device::{list_adapters, AdapterSummary, GpuContext};
pub use engine::{GpuEngine, GpuOptions, ProbeReading};
