//! Shader sources, their validation with naga (no adapter needed), and the compute pipelines.

use crate::{Error, Result};

/// f32 elementary functions.
pub const FMATH_WGSL: &str = include_str!("../../shaders/fmath.wgsl");
/// Exact integer phase.
pub const PHASE_WGSL: &str = include_str!("../../shaders/phase.wgsl");
/// The quarter-car kernel.
pub const KERNEL_WGSL: &str = include_str!("../../shaders/quarter_car.wgsl");
/// The phase-probe test kernel.
pub const PROBE_WGSL: &str = include_str!("../../shaders/phase_probe.wgsl");

/// What one compiled kernel supports: the batch's fit size and the union of its variants'
/// features. A software rasteriser (llvmpipe) runs both sides of every branch under a lane mask,
/// so code a batch never needs is removed at compile time instead of skipped at run time.
#[derive(Debug, Clone, PartialEq, Eq, Hash)]
pub struct KernelSpec {
    /// Harmonics of the fit (at least 1).
    pub harmonics: usize,
    /// OR of the variants' feature flags, damper kind bits excluded (`layout::F_*`).
    pub any_flags: u32,
    /// AND of the variants' feature flags, damper kind bits excluded.
    pub all_flags: u32,
    /// Damper kinds present: bit `kind >> 1` for each kind (`layout::DAMPER_*`).
    pub damper_kinds: u32,
    /// Most road segments of one variant (at most 4).
    pub segments: u32,
    /// Whether any segment has a taper.
    pub taper: bool,
    /// Invocations per workgroup (the adapter's [`super::policy::Policy::workgroup`]).
    pub workgroup: u32,
    /// The spring table every variant shares, written into the kernel as hinges.
    pub spring: Option<crate::gpu::hinge::HingeTable>,
    /// The damper table every variant shares.
    pub damper: Option<crate::gpu::hinge::HingeTable>,
}

impl KernelSpec {
    /// The kernel with every feature, for `harmonics` fitted harmonics.
    pub fn all(harmonics: usize) -> Self {
        Self {
            harmonics: harmonics.max(1),
            any_flags: u32::MAX,
            all_flags: 0,
            damper_kinds: 15,
            segments: 4,
            taper: true,
            workgroup: crate::gpu::layout::WORKGROUP,
            spring: None,
            damper: None,
        }
    }

    /// The smallest kernel that runs every variant of `batch`, in workgroups of `workgroup`.
    pub fn of(batch: &crate::gpu::pack::Batch, workgroup: u32) -> Self {
        use crate::gpu::layout::F_DAMPER_MASK;
        let mut s = Self {
            harmonics: batch.shader_harmonics.max(1),
            any_flags: 0,
            all_flags: if batch.params.is_empty() { 0 } else { u32::MAX },
            damper_kinds: 0,
            segments: 0,
            taper: batch.segments.iter().any(|g| g.taper > 0.0),
            workgroup,
            spring: batch.uniform_spring.clone(),
            damper: batch.uniform_damper.clone(),
        };
        for p in &batch.params {
            s.any_flags |= p.flags & !F_DAMPER_MASK;
            s.all_flags &= p.flags & !F_DAMPER_MASK;
            s.damper_kinds |= 1 << ((p.flags & F_DAMPER_MASK) >> 1);
            s.segments = s.segments.max(p.segment_count);
        }
        s
    }
}

/// The kernel's full source for a fit of `harmonics` harmonics (at least 1), every feature.
pub fn kernel_source(harmonics: usize) -> String {
    kernel_source_for(&KernelSpec::all(harmonics))
}

/// The specialisation constants of `spec` in WGSL: the batch's fit size and features, which
/// the kernel tests as constants so that code for an absent feature folds away.
fn spec_constants(spec: &KernelSpec) -> String {
    format!(
        "// ---- the batch's specialisation (pipeline::KernelSpec) ----\n\
         // Harmonics K of the least-squares fit (the batch's largest K).\n\
         const HARMONICS: u32 = {}u;\n\
         // OR of the feature flags: features some variant of the batch uses.\n\
         const ANY_FLAGS: u32 = {:#x}u;\n\
         // AND of the feature flags: features every variant of the batch uses.\n\
         const ALL_FLAGS: u32 = {:#x}u;\n\
         // Damper kinds present (bit kind >> 1).\n\
         const DAMPER_KINDS: u32 = {}u;\n\
         // Most road segments of one variant; whether any segment tapers.\n\
         const SEGMENTS: u32 = {}u;\n\
         const TAPER: bool = {};\n\
         // Invocations per workgroup.\n\
         const WORKGROUP: u32 = {}u;\n",
        spec.harmonics.max(1),
        spec.any_flags,
        spec.all_flags & spec.any_flags,
        spec.damper_kinds & 15,
        spec.segments.min(crate::gpu::layout::MAX_SEGMENTS as u32),
        spec.taper,
        spec.workgroup.max(1),
    )
}

/// The shared tables' functions: `spring_uniform` and `damper_uniform` as hinge sums, and
/// whether each is used (a table no variant shares gets a stub the kernel never calls).
fn table_functions(spec: &KernelSpec) -> String {
    let mut s = String::new();
    for (flag, name, t) in [
        ("SPRING_UNIFORM", "spring_uniform", &spec.spring),
        ("DAMPER_UNIFORM", "damper_uniform", &spec.damper),
    ] {
        match t {
            Some(t) => s += &format!("const {flag}: bool = true;\n{}", t.wgsl(name)),
            None => {
                s += &format!(
                    "const {flag}: bool = false;\nfn {name}(x: f32) -> f32 {{\n    return x;\n}}\n"
                )
            }
        }
    }
    s
}

/// The kernel's full source for `spec`: the generated prelude ([`layout::wgsl_prelude`]), the
/// specialisation constants, the math and phase libraries and the kernel.
///
/// [`layout::wgsl_prelude`]: crate::gpu::layout::wgsl_prelude
pub fn kernel_source_for(spec: &KernelSpec) -> String {
    format!(
        "{}{}{}\n{FMATH_WGSL}\n{PHASE_WGSL}\n{KERNEL_WGSL}",
        crate::gpu::layout::wgsl_prelude(),
        spec_constants(spec),
        table_functions(spec)
    )
}

/// The phase probe's full source.
pub fn probe_source() -> String {
    format!(
        "{}\n{FMATH_WGSL}\n{PHASE_WGSL}\n{PROBE_WGSL}",
        crate::gpu::layout::wgsl_prelude()
    )
}

/// Parses and validates WGSL with naga, as wgpu will; errors carry naga's report.
pub fn validate(name: &str, source: &str) -> Result<naga::Module> {
    let module = naga::front::wgsl::parse_str(source)
        .map_err(|e| Error::Gpu(format!("{name}: {}", e.emit_to_string(source))))?;
    naga::valid::Validator::new(
        naga::valid::ValidationFlags::all(),
        naga::valid::Capabilities::default(),
    )
    .validate(&module)
    .map_err(|e| Error::Gpu(format!("{name}: {}", e.emit_to_string(source))))?;
    Ok(module)
}

/// The storage/uniform bindings of the kernel, in binding order: (binding, read-only storage?
/// or uniform when `None`).
const KERNEL_BINDINGS: [Option<bool>; 9] = [
    None,
    Some(true),
    Some(true),
    Some(true),
    Some(true),
    Some(false),
    Some(false),
    Some(false),
    Some(false),
];

fn layout_entries(kinds: &[Option<bool>]) -> Vec<wgpu::BindGroupLayoutEntry> {
    kinds
        .iter()
        .enumerate()
        .map(|(i, k)| wgpu::BindGroupLayoutEntry {
            binding: i as u32,
            visibility: wgpu::ShaderStages::COMPUTE,
            ty: wgpu::BindingType::Buffer {
                ty: match k {
                    None => wgpu::BufferBindingType::Uniform,
                    Some(ro) => wgpu::BufferBindingType::Storage { read_only: *ro },
                },
                has_dynamic_offset: false,
                min_binding_size: None,
            },
            count: None,
        })
        .collect()
}

/// A compute pipeline and its bind-group layout.
#[derive(Debug)]
pub struct Pipeline {
    /// The pipeline.
    pub pipeline: wgpu::ComputePipeline,
    /// Layout of its one bind group.
    pub layout: wgpu::BindGroupLayout,
}

fn build(
    device: &wgpu::Device,
    name: &str,
    source: &str,
    entry: &str,
    kinds: &[Option<bool>],
) -> Result<Pipeline> {
    validate(name, source)?;
    let module = device.create_shader_module(wgpu::ShaderModuleDescriptor {
        label: Some(name),
        source: wgpu::ShaderSource::Wgsl(source.into()),
    });
    let layout = device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
        label: Some(name),
        entries: &layout_entries(kinds),
    });
    let pl = device.create_pipeline_layout(&wgpu::PipelineLayoutDescriptor {
        label: Some(name),
        bind_group_layouts: &[Some(&layout)],
        immediate_size: 0,
    });
    let pipeline = device.create_compute_pipeline(&wgpu::ComputePipelineDescriptor {
        label: Some(name),
        layout: Some(&pl),
        module: &module,
        entry_point: Some(entry),
        compilation_options: Default::default(),
        cache: None,
    });
    Ok(Pipeline { pipeline, layout })
}

/// The quarter-car kernel for `spec`.
pub fn kernel(device: &wgpu::Device, spec: &KernelSpec) -> Result<Pipeline> {
    build(
        device,
        "quarter_car",
        &kernel_source_for(spec),
        "integrate",
        &KERNEL_BINDINGS,
    )
}

/// The phase probe.
pub fn probe(device: &wgpu::Device) -> Result<Pipeline> {
    build(
        device,
        "phase_probe",
        &probe_source(),
        "probe_phase",
        &[None, Some(false)],
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_shader_parses_and_validates_with_naga() {
        for k in [1, 2, 5, 10] {
            let m = validate("quarter_car", &kernel_source(k)).unwrap_or_else(|e| panic!("{e}"));
            assert!(m.entry_points.iter().any(|e| e.name == "integrate"));
            assert!(kernel_source(k).contains(&format!("const HARMONICS: u32 = {k}u;")));
        }
        // every specialisation is valid too
        for segments in 0..=4 {
            for damper_kinds in [1, 2, 4, 8, 6, 15] {
                for any_flags in [0, crate::gpu::layout::F_HARMONIC, u32::MAX] {
                    let spec = KernelSpec {
                        harmonics: 3,
                        any_flags,
                        all_flags: any_flags & 0x55,
                        damper_kinds,
                        segments,
                        taper: segments % 2 == 0,
                        workgroup: [64, 128, 256][segments as usize % 3],
                        spring: None,
                        damper: None,
                    };
                    validate("quarter_car", &kernel_source_for(&spec))
                        .unwrap_or_else(|e| panic!("{spec:?}: {e}"));
                }
            }
        }
        let m = validate("phase_probe", &probe_source()).unwrap_or_else(|e| panic!("{e}"));
        assert!(m.entry_points.iter().any(|e| e.name == "probe_phase"));
        // the pieces on their own: the prelude, the math and phase libraries are valid modules
        validate("prelude", &crate::gpu::layout::wgsl_prelude()).unwrap_or_else(|e| panic!("{e}"));
        validate("fmath", FMATH_WGSL).unwrap_or_else(|e| panic!("{e}"));
        validate("phase", PHASE_WGSL).unwrap_or_else(|e| panic!("{e}"));
        // and a broken shader is reported, not accepted
        let broken = kernel_source(5).replace("fn rk4(", "fn rk4 (y: Y,");
        assert!(validate("broken", &broken).is_err());
    }

    #[test]
    fn the_kernel_binds_the_buffers_the_device_check_counts() {
        let storage = KERNEL_BINDINGS.iter().filter(|k| k.is_some()).count() as u32;
        assert_eq!(storage, super::super::device::STORAGE_BUFFERS);
        let src = kernel_source(5);
        for i in 0..KERNEL_BINDINGS.len() {
            assert!(src.contains(&format!("@binding({i})")), "binding {i}");
        }
    }
}
