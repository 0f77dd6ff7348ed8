//! Adapter selection, device creation and capability checks.
//!
//! The instance reads `WGPU_BACKEND` (e.g. `vulkan`, `gl`) and the other `WGPU_*` variables, so a
//! run can be steered to one backend; without them every backend is tried. Errors never panic:
//! wgpu's uncaptured-error handler is replaced by one that records the message, and a lost
//! device is recorded too; [`GpuContext::check`] turns either into an [`Error::Gpu`].

use crate::{Error, Result};
use std::sync::{Arc, Mutex};

/// What matters about an adapter for this engine.
#[derive(Debug, Clone, PartialEq)]
pub struct AdapterSummary {
    /// Adapter name, e.g. `llvmpipe (LLVM 15.0.6, 256 bits)`.
    pub name: String,
    /// Backend: Vulkan, Metal, Dx12, Gl.
    pub backend: String,
    /// Device type: DiscreteGpu, IntegratedGpu, VirtualGpu, Cpu, Other.
    pub device_type: String,
    /// Driver and its version, as the adapter reports them.
    pub driver: String,
    /// Largest storage-buffer binding (bytes).
    pub max_storage_buffer_binding_size: u64,
    /// Largest buffer (bytes).
    pub max_buffer_size: u64,
    /// Workgroups per dispatch dimension.
    pub max_compute_workgroups_per_dimension: u32,
    /// Invocations per workgroup.
    pub max_compute_invocations_per_workgroup: u32,
    /// Storage buffers per shader stage.
    pub max_storage_buffers_per_shader_stage: u32,
    /// Alignment of dynamic uniform offsets (bytes).
    pub min_uniform_buffer_offset_alignment: u32,
    /// Whether the adapter offers `SHADER_F64` (not used: the f32 shader is the main path; f64
    /// transcendental functions are wrong on some drivers, silently).
    pub shader_f64: bool,
    /// `None` when the engine can run on it, else why not.
    pub unusable: Option<String>,
}

impl std::fmt::Display for AdapterSummary {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        writeln!(f, "{} ({}, {})", self.name, self.backend, self.device_type)?;
        writeln!(f, "  driver                     {}", self.driver)?;
        writeln!(
            f,
            "  storage binding / buffer   {} MiB / {} MiB",
            self.max_storage_buffer_binding_size >> 20,
            self.max_buffer_size >> 20
        )?;
        writeln!(
            f,
            "  workgroups per dimension   {}",
            self.max_compute_workgroups_per_dimension
        )?;
        writeln!(
            f,
            "  invocations per workgroup  {}",
            self.max_compute_invocations_per_workgroup
        )?;
        writeln!(
            f,
            "  storage buffers per stage  {}",
            self.max_storage_buffers_per_shader_stage
        )?;
        writeln!(
            f,
            "  uniform offset alignment   {} B",
            self.min_uniform_buffer_offset_alignment
        )?;
        writeln!(
            f,
            "  shader f64                 {}",
            if self.shader_f64 {
                "offered (unused)"
            } else {
                "no"
            }
        )?;
        match &self.unusable {
            None => write!(f, "  usable                     yes"),
            Some(why) => write!(f, "  usable                     no: {why}"),
        }
    }
}

/// Storage buffers the kernel binds.
pub const STORAGE_BUFFERS: u32 = 8;

/// Why the engine cannot use an adapter with these limits and capabilities, if it cannot.
pub fn unusable(limits: &wgpu::Limits, downlevel: &wgpu::DownlevelCapabilities) -> Option<String> {
    if !downlevel
        .flags
        .contains(wgpu::DownlevelFlags::COMPUTE_SHADERS)
    {
        return Some("no compute shaders".into());
    }
    if limits.max_storage_buffers_per_shader_stage < STORAGE_BUFFERS {
        return Some(format!(
            "{} storage buffers per stage, the kernel needs {STORAGE_BUFFERS}",
            limits.max_storage_buffers_per_shader_stage
        ));
    }
    if limits.max_compute_invocations_per_workgroup < super::layout::WORKGROUP
        || limits.max_compute_workgroup_size_x < super::layout::WORKGROUP
    {
        return Some(format!(
            "workgroups of {} invocations, the kernel needs {}",
            limits.max_compute_invocations_per_workgroup,
            super::layout::WORKGROUP
        ));
    }
    None
}

fn summary(a: &wgpu::Adapter) -> AdapterSummary {
    let info = a.get_info();
    let l = a.limits();
    AdapterSummary {
        name: info.name.clone(),
        backend: format!("{:?}", info.backend),
        device_type: format!("{:?}", info.device_type),
        driver: format!("{} {}", info.driver, info.driver_info)
            .trim()
            .to_string(),
        max_storage_buffer_binding_size: l.max_storage_buffer_binding_size,
        max_buffer_size: l.max_buffer_size,
        max_compute_workgroups_per_dimension: l.max_compute_workgroups_per_dimension,
        max_compute_invocations_per_workgroup: l.max_compute_invocations_per_workgroup,
        max_storage_buffers_per_shader_stage: l.max_storage_buffers_per_shader_stage,
        min_uniform_buffer_offset_alignment: l.min_uniform_buffer_offset_alignment,
        shader_f64: a.features().contains(wgpu::Features::SHADER_F64),
        unusable: unusable(&l, &a.get_downlevel_capabilities()),
    }
}

fn instance() -> wgpu::Instance {
    wgpu::Instance::new(wgpu::InstanceDescriptor::new_without_display_handle_from_env())
}

/// Every adapter the instance finds (honouring `WGPU_BACKEND`), for `frfsweep devices`.
pub fn list_adapters() -> Vec<AdapterSummary> {
    let inst = instance();
    pollster::block_on(inst.enumerate_adapters(wgpu::Backends::all()))
        .iter()
        .map(summary)
        .collect()
}

/// The adapter [`GpuContext::new`] would open, without opening it (no device, no pipeline):
/// what `--engine auto` looks at before it decides. `None` without an adapter.
pub fn preferred_adapter() -> Option<AdapterSummary> {
    let inst = instance();
    pollster::block_on(inst.request_adapter(&wgpu::RequestAdapterOptions {
        power_preference: wgpu::PowerPreference::HighPerformance,
        force_fallback_adapter: false,
        compatible_surface: None,
        apply_limit_buckets: false,
    }))
    .ok()
    .map(|a| summary(&a))
}

/// Device-side failures recorded by wgpu's callbacks.
#[derive(Debug, Default)]
struct Failures {
    error: Option<String>,
    lost: Option<String>,
}

/// An open device and queue with the adapter's limits.
pub struct GpuContext {
    /// The device.
    pub device: wgpu::Device,
    /// Its queue.
    pub queue: wgpu::Queue,
    /// The adapter it runs on.
    pub adapter: AdapterSummary,
    /// The device's limits (the adapter's, requested in full).
    pub limits: wgpu::Limits,
    /// Whether the device writes timestamps (`TIMESTAMP_QUERY`): the kernel's own time.
    pub timestamps: bool,
    failures: Arc<Mutex<Failures>>,
}

impl std::fmt::Debug for GpuContext {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("GpuContext")
            .field("adapter", &self.adapter.name)
            .field("backend", &self.adapter.backend)
            .finish()
    }
}

impl GpuContext {
    /// Picks the high-performance adapter (any backend `WGPU_BACKEND` allows) and opens it with
    /// its full limits. No adapter, an unusable one or a failed device request is an error.
    pub fn new() -> Result<Self> {
        let inst = instance();
        let adapter = pollster::block_on(inst.request_adapter(&wgpu::RequestAdapterOptions {
            power_preference: wgpu::PowerPreference::HighPerformance,
            force_fallback_adapter: false,
            compatible_surface: None,
            apply_limit_buckets: false,
        }))
        .map_err(|e| Error::Gpu(format!("no GPU adapter: {e}")))?;
        let summary = summary(&adapter);
        if let Some(why) = &summary.unusable {
            return Err(Error::Gpu(format!(
                "adapter {} ({}) cannot run the engine: {why}",
                summary.name, summary.backend
            )));
        }
        let limits = adapter.limits();
        let timestamps = adapter.features().contains(wgpu::Features::TIMESTAMP_QUERY);
        let features = if timestamps {
            wgpu::Features::TIMESTAMP_QUERY
        } else {
            wgpu::Features::empty()
        };
        let (device, queue) = pollster::block_on(adapter.request_device(&wgpu::DeviceDescriptor {
            label: Some("frfsweep"),
            required_features: features,
            required_limits: limits.clone(),
            experimental_features: wgpu::ExperimentalFeatures::disabled(),
            memory_hints: wgpu::MemoryHints::Performance,
            trace: wgpu::Trace::Off,
        }))
        .map_err(|e| Error::Gpu(format!("cannot open {}: {e}", summary.name)))?;
        let failures = Arc::new(Mutex::new(Failures::default()));
        let f = failures.clone();
        device.on_uncaptured_error(Arc::new(move |e: wgpu::Error| {
            if let Ok(mut g) = f.lock() {
                g.error.get_or_insert_with(|| e.to_string());
            }
        }));
        let f = failures.clone();
        device.set_device_lost_callback(move |reason, msg| {
            if let Ok(mut g) = f.lock() {
                g.lost.get_or_insert_with(|| format!("{reason:?}: {msg}"));
            }
        });
        Ok(Self {
            device,
            queue,
            limits,
            timestamps,
            adapter: summary,
            failures,
        })
    }

    /// An error if the device reported one (validation, out of memory) or was lost.
    pub fn check(&self) -> Result<()> {
        let g = self
            .failures
            .lock()
            .map_err(|_| Error::Gpu("device error state poisoned".into()))?;
        if let Some(l) = &g.lost {
            return Err(Error::Gpu(format!(
                "device {} lost: {l}",
                self.adapter.name
            )));
        }
        if let Some(e) = &g.error {
            return Err(Error::Gpu(format!("device {}: {e}", self.adapter.name)));
        }
        Ok(())
    }

    /// Waits for submission `index` (all when `None`); errors as [`Self::check`].
    pub fn wait(&self, index: Option<wgpu::SubmissionIndex>) -> Result<()> {
        self.check()?;
        self.device
            .poll(wgpu::PollType::Wait {
                submission_index: index,
                timeout: None,
            })
            .map_err(|e| Error::Gpu(format!("waiting for the device: {e}")))?;
        self.check()
    }
}
