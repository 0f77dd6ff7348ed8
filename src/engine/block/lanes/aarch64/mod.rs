//! The aarch64 registers: NEON (Advanced SIMD), which every aarch64 CPU has, so they need no
//! feature check and no trampoline features. Every `unsafe` block below says why it is sound.

/// NEON, 2 f64 lanes.
#[derive(Clone, Copy, Debug, Default)]
pub struct NeonD;
/// NEON, 4 f32 lanes.
#[derive(Clone, Copy, Debug, Default)]
pub struct NeonS;

mod neon;
