//! What the engine does differently per adapter: the driver's loop limit, how long a dispatch
//! runs, the batch and workgroup sizes. One [`Policy`] is derived from the adapter when the
//! engine opens it; `frfsweep devices` prints it with the reasons.
//!
//! - **Software rasterizers** (llvmpipe/lavapipe, SwiftShader: device type `Cpu`) run every
//!   invocation on the host's SIMD lanes and stop a shader's loops after 65,535 iterations per
//!   invocation, all loops counted together. Dispatches are sized from the batch's loop
//!   iterations per step ([`crate::gpu::pack::Schedule::software`]), a step that alone passes
//!   the limit is refused before anything runs, and batches are as large as the CPU engine's.
//! - **Hardware GPUs** have no such limit. A dispatch starts at
//!   [`HARDWARE_FIRST_DISPATCH_STEPS`] steps and the later ones are sized from the first one's
//!   measured time to about [`TARGET_DISPATCH_SECONDS`], far below the display watchdog (about
//!   2 s on desktop GPUs). The batch targets enough invocations in flight to fill the device.

use super::device::AdapterSummary;
use super::layout::WORKGROUP;

/// Loop iterations per invocation after which Mesa's llvmpipe silently ends a shader's loops.
pub const SOFTWARE_LOOP_LIMIT: u64 = 65_535;
/// Iterations per invocation and dispatch the software schedule aims below (a margin under
/// [`SOFTWARE_LOOP_LIMIT`] for the loops the count does not model exactly).
pub const SOFTWARE_LOOP_BUDGET: u64 = 48_000;
/// Steps of the first dispatch on a hardware GPU.
pub const HARDWARE_FIRST_DISPATCH_STEPS: u64 = 4_096;
/// Most steps of one dispatch on a hardware GPU.
pub const HARDWARE_MAX_DISPATCH_STEPS: u64 = 1 << 20;
/// Wall time (s) a dispatch on a hardware GPU is sized for.
pub const TARGET_DISPATCH_SECONDS: f64 = 0.25;
/// Variants per batch on a software rasterizer (the CPU engine's batch).
pub const SOFTWARE_BATCH: usize = 4_096;
/// Variants per batch on a discrete GPU: about 2,048 resident invocations per compute unit on
/// current GPUs (an H100 has 132 SMs: 270,336); wgpu reports no compute-unit count, so the
/// target is set for the large ones, and a smaller device splits the batch by memory.
pub const DISCRETE_BATCH: usize = 1 << 18;
/// Variants per batch on an integrated or virtual GPU.
pub const INTEGRATED_BATCH: usize = 1 << 16;

/// How the engine uses one adapter.
#[derive(Debug, Clone, PartialEq)]
pub struct Policy {
    /// Whether the adapter is a software rasterizer on the host's cores.
    pub software: bool,
    /// The driver's loop limit per invocation, where it has one.
    pub loop_limit: Option<u64>,
    /// Variants per batch when `--batch-size` is not given.
    pub batch: usize,
    /// Invocations per workgroup.
    pub workgroup: u32,
    /// Why these sizes, in a line (for `frfsweep devices`).
    pub reason: String,
}

/// Whether an adapter is a software rasterizer (by device type, or by a known driver name).
pub fn is_software(a: &AdapterSummary) -> bool {
    let name = a.name.to_ascii_lowercase();
    a.device_type.eq_ignore_ascii_case("cpu")
        || ["llvmpipe", "lavapipe", "swiftshader", "softpipe", "warp"]
            .iter()
            .any(|n| name.contains(n))
}

impl Policy {
    /// The policy for adapter `a`.
    pub fn for_adapter(a: &AdapterSummary) -> Self {
        if is_software(a) {
            return Self {
                software: true,
                loop_limit: Some(SOFTWARE_LOOP_LIMIT),
                batch: SOFTWARE_BATCH,
                workgroup: WORKGROUP,
                reason: format!(
                    "software rasterizer: loops end after {SOFTWARE_LOOP_LIMIT} iterations per \
                     invocation, so dispatches are sized below {SOFTWARE_LOOP_BUDGET} and a step \
                     past the limit is refused; batches of {SOFTWARE_BATCH} as on the CPU engine"
                ),
            };
        }
        let discrete = a.device_type.eq_ignore_ascii_case("discretegpu");
        let batch = if discrete {
            DISCRETE_BATCH
        } else {
            INTEGRATED_BATCH
        };
        // 128 invocations: 4 warps of 32 (NVIDIA), 2 waves of 64 (AMD); within every limit
        let workgroup = 128u32
            .min(a.max_compute_invocations_per_workgroup)
            .max(WORKGROUP);
        Self {
            software: false,
            loop_limit: None,
            batch,
            workgroup,
            reason: format!(
                "{} GPU: {batch} variants per batch (about 2,048 invocations in flight per \
                 compute unit on large GPUs), workgroups of {workgroup}; dispatches from \
                 {HARDWARE_FIRST_DISPATCH_STEPS} steps, then sized to {TARGET_DISPATCH_SECONDS} s \
                 from the first one's time",
                if discrete { "discrete" } else { "integrated" }
            ),
        }
    }

    /// Steps of the next dispatch on a hardware GPU, after one of `steps` took `seconds`:
    /// scaled to [`TARGET_DISPATCH_SECONDS`], never shorter than [`HARDWARE_FIRST_DISPATCH_STEPS`]
    /// nor longer than [`HARDWARE_MAX_DISPATCH_STEPS`].
    pub fn next_dispatch_steps(steps: u64, seconds: f64) -> u64 {
        let scaled = if seconds > 0.0 && seconds.is_finite() {
            (steps as f64 * TARGET_DISPATCH_SECONDS / seconds).floor()
        } else {
            HARDWARE_MAX_DISPATCH_STEPS as f64
        };
        (scaled as u64).clamp(HARDWARE_FIRST_DISPATCH_STEPS, HARDWARE_MAX_DISPATCH_STEPS)
    }
}

impl std::fmt::Display for Policy {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(
            f,
            "  batch / workgroup          {} variants / {} invocations\n  why                        {}",
            self.batch, self.workgroup, self.reason
        )
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn adapter(name: &str, kind: &str) -> AdapterSummary {
        AdapterSummary {
            name: name.into(),
            backend: "Vulkan".into(),
            device_type: kind.into(),
            driver: String::new(),
            max_storage_buffer_binding_size: 1 << 30,
            max_buffer_size: 1 << 30,
            max_compute_workgroups_per_dimension: 65_535,
            max_compute_invocations_per_workgroup: 1024,
            max_storage_buffers_per_shader_stage: 16,
            min_uniform_buffer_offset_alignment: 256,
            shader_f64: false,
            unusable: None,
        }
    }

    #[test]
    fn software_and_hardware_adapters_get_their_own_policy() {
        let sw = Policy::for_adapter(&adapter("llvmpipe (LLVM 15.0.6, 256 bits)", "Cpu"));
        assert!(sw.software);
        assert_eq!(sw.loop_limit, Some(SOFTWARE_LOOP_LIMIT));
        assert_eq!((sw.batch, sw.workgroup), (SOFTWARE_BATCH, WORKGROUP));
        // a driver that reports another type but is known to be software
        assert!(Policy::for_adapter(&adapter("SwiftShader Device", "Other")).software);
        let hw = Policy::for_adapter(&adapter("NVIDIA H100 80GB HBM3", "DiscreteGpu"));
        assert!(!hw.software);
        assert_eq!(hw.loop_limit, None);
        assert_eq!((hw.batch, hw.workgroup), (DISCRETE_BATCH, 128));
        let igpu = Policy::for_adapter(&adapter("Intel(R) Iris(R) Xe", "IntegratedGpu"));
        assert_eq!(igpu.batch, INTEGRATED_BATCH);
    }

    #[test]
    fn dispatches_are_sized_from_the_first_ones_time() {
        // 4,096 steps in 10 ms: 0.25 s takes 102,400
        assert_eq!(Policy::next_dispatch_steps(4096, 0.01), 102_400);
        // slow: never below the first dispatch's length
        assert_eq!(
            Policy::next_dispatch_steps(4096, 10.0),
            HARDWARE_FIRST_DISPATCH_STEPS
        );
        // unmeasurably fast: the cap
        assert_eq!(
            Policy::next_dispatch_steps(4096, 0.0),
            HARDWARE_MAX_DISPATCH_STEPS
        );
    }
}
