//! The plain-data structs that cross to the shader (`bytemuck::Pod`), field for field the WGSL
//! structs of `shaders/quarter_car.wgsl` and `shaders/phase_probe.wgsl`. Every field is a 4-byte
//! scalar (or an array of them), so the WGSL layout is the C layout; a unit test checks the size,
//! alignment and offset of every field against naga's layout of the parsed shader.
//!
//! Also the word layout of the per-chunk accumulator and record buffers.

/// Defines a `#[repr(C)]` Pod struct, `FIELDS` (name, offset, size of every field) and `WGSL`
/// (the struct's WGSL definition, field docs as comments), so the shader's structs are
/// generated from these definitions rather than written twice.
macro_rules! gpu_struct {
    ($(#[doc = $d:literal])* pub struct $name:ident { $($(#[doc = $fd:literal])* pub $f:ident : $t:ty,)* }) => {
        $(#[doc = $d])*
        #[repr(C)]
        #[derive(Clone, Copy, Debug, Default, PartialEq, bytemuck::Pod, bytemuck::Zeroable)]
        pub struct $name { $($(#[doc = $fd])* pub $f: $t,)* }
        impl $name {
            /// Every field: name, byte offset, byte size (as the WGSL struct must have them).
            pub const FIELDS: &'static [(&'static str, usize, usize)] = &[
                $((stringify!($f), std::mem::offset_of!($name, $f), std::mem::size_of::<$t>()),)*
            ];
            /// The struct in WGSL: (name, Rust type, doc lines) of every field.
            const WGSL_FIELDS: &'static [(&'static str, &'static str, &'static [&'static str])] = &[
                $((stringify!($f), stringify!($t), &[$($fd),*]),)*
            ];
            /// The WGSL definition of the struct.
            pub fn wgsl() -> String {
                wgsl_struct(stringify!($name), &[$($d),*], Self::WGSL_FIELDS)
            }
        }
    };
}

/// WGSL type of a Rust field type of [`gpu_struct!`]: `f32`, `u32`, `[u32; N]`.
fn wgsl_type(rust: &str) -> String {
    let t: String = rust.chars().filter(|c| !c.is_whitespace()).collect();
    match t.strip_prefix('[').and_then(|r| r.strip_suffix(']')) {
        Some(inner) => {
            let (elem, n) = inner.split_once(';').expect("array type [T; N]");
            format!("array<{}, {n}>", wgsl_type(elem))
        }
        None => t,
    }
}

fn wgsl_struct(name: &str, docs: &[&str], fields: &[(&str, &str, &[&str])]) -> String {
    let mut s = String::new();
    for d in docs {
        s += &format!("//{d}\n");
    }
    s += &format!("struct {name} {{\n");
    for (f, t, fd) in fields {
        for d in *fd {
            s += &format!("    //{d}\n");
        }
        s += &format!("    {f}: {},\n", wgsl_type(t));
    }
    s + "}\n"
}

/// Most chirp segments (or sines) one variant's road may have on the GPU.
pub const MAX_SEGMENTS: usize = 4;
/// Most points of one piecewise-linear table on the GPU (the unrolled search covers 129).
pub const MAX_TABLE_POINTS: usize = 129;
/// Invocations per workgroup the engine needs at least, and uses on a software rasterizer (the
/// kernel's `@workgroup_size` is [`crate::gpu::pipeline::KernelSpec::workgroup`]).
pub const WORKGROUP: u32 = 64;
/// Device channels of the fit: road `z_r`, `z_M`, `z_m`, `z̈_M`, `z̈_m`, deflection, `ΔF_t`, `F_d`.
pub const CHANNELS: usize = 8;
/// Accumulator words before the projections: steps, status, samples, lifted-off samples,
/// bump-stop samples, samples of the last chunk, then (min, max, sum, sum of squares) of 7
/// responses, each sum as a compensated pair (hi, lo) of f32: [`ACC_STAT_WORDS`] words each.
///
/// The accumulator stays on the device for the whole batch: each dispatch folds its own f32
/// partial sums into it (min/max, counts, and the two-sum `s = hi + x`, `lo += (hi - (s - b)) +
/// (x - b)` with `b = s - hi`, so that `hi + lo` carries about 48 bits), and the host reads it
/// once, after the last dispatch.
pub const ACC_HEAD: usize = ACC_STATS + 7 * ACC_STAT_WORDS;
/// Accumulator word: steps executed so far.
pub const ACC_STEPS: usize = 0;
/// Accumulator word: [`STATUS_DIVERGED`], [`STATUS_CUT`] or 0.
pub const ACC_STATUS: usize = 1;
/// Accumulator word: samples observed so far.
pub const ACC_SAMPLES: usize = 2;
/// Accumulator word: samples with the tire off the road.
pub const ACC_LIFTED: usize = 3;
/// Accumulator word: samples on the bump stop or hard limit.
pub const ACC_BUMP: usize = 4;
/// Accumulator word: samples of the last dispatch (the records it wrote).
pub const ACC_CHUNK_SAMPLES: usize = 5;
/// First statistics word.
pub const ACC_STATS: usize = 6;
/// Words per response of the statistics: min, max, (sum hi, sum lo), (sum of squares hi, lo).
pub const ACC_STAT_WORDS: usize = 6;
/// Words per projection: its compensated pair (hi, lo).
pub const ACC_PROJ_WORDS: usize = 2;
/// [`ACC_STATUS`]: the variant diverged (its state left the runaway limits or went non-finite).
pub const STATUS_DIVERGED: u32 = 1;
/// [`ACC_STATUS`]: a loop of the invocation ended before its bound (a driver's loop limit cut
/// the shader short): the batch has no trustworthy result.
pub const STATUS_CUT: u32 = 2;
/// Words per recorded sample: 8 channels (f32 bits) and flags (1 lifted off, 2 bump stop).
pub const REC_WORDS: usize = 9;
/// Words of segment phase state in [`State::seg`] per segment.
pub const SEG_WORDS: usize = 5;

/// [`Params::flags`]: spring is a table (else linear).
pub const F_SPRING_TABLE: u32 = 1;
/// Damper kind bits.
pub const F_DAMPER_MASK: u32 = 6;
/// Damper kind: linear.
pub const DAMPER_LINEAR: u32 = 0;
/// Damper kind: bilinear.
pub const DAMPER_BILINEAR: u32 = 2;
/// Damper kind: table.
pub const DAMPER_TABLE: u32 = 4;
/// Damper kind: adjustable (two tables).
pub const DAMPER_ADJUSTABLE: u32 = 6;
/// Hysteresis lag on.
pub const F_HYSTERESIS: u32 = 8;
/// Dry friction on.
pub const F_FRICTION: u32 = 16;
/// Adjustable-damper control on.
pub const F_CONTROL: u32 = 32;
/// Tire may lift off.
pub const F_LIFT_OFF: u32 = 64;
/// First-harmonic fit on.
pub const F_HARMONIC: u32 = 128;
/// Deflection histogram on.
pub const F_HISTOGRAM: u32 = 256;
/// Time history recorded.
pub const F_RECORD: u32 = 512;
/// The spring has a stop (bump stop, hard limit or rebound stop).
pub const F_STOPS: u32 = 1024;
/// The road is one sine for the whole run (advanced by rotation, see [`SINE_ANCHOR_STEPS`]).
pub const F_SINE_ROAD: u32 = 2048;
/// The road has random-road harmonics.
pub const F_ROAD_HARMONICS: u32 = 4096;
/// Steps between two exact anchors of a sine road: in between, its `(sin φ, cos φ)` advance by
/// the rotation ([`Segment::rot_sin`], [`Segment::rot_cos`]) of one half step, 2 multiplies and
/// 2 multiply-adds instead of a polynomial `sin`/`cos` and a 96-bit phase step. The rotation's
/// f32 rounding (about 6e-8 per half step) grows to at most about 1e-6 before the next anchor
/// (from the exact integer phase, [`crate::gpu::phase`]) puts it back.
pub const SINE_ANCHOR_STEPS: u32 = 8;

/// Gap (m) and compression (m) standing for an absent stop: never reached.
pub const UNREACHABLE: f32 = 1.0e30;

gpu_struct! {
    /// Per-dispatch settings (uniform).
    pub struct Chunk {
        /// Last step (exclusive) of this chunk.
        pub step_end: u32,
        /// 1 on the first chunk of a batch (initialises the state).
        pub first: u32,
        /// Variants in the batch.
        pub n_variants: u32,
        /// Workgroups along x; the variant index is `(y · groups_x + x) · 64 + local`.
        pub groups_x: u32,
        /// Words per variant in the accumulator buffer.
        pub acc_stride: u32,
        /// Words per variant in the histogram buffer.
        pub hist_stride: u32,
        /// Samples per recorded variant and chunk in the record buffer.
        pub rec_capacity: u32,
        /// Padding.
        pub pad: u32,
    }
}

gpu_struct! {
    /// One variant's parameters, f32 (from the f64 system about static equilibrium).
    pub struct Params {
        /// `1 / M` (1/kg).
        pub inv_sprung_mass: f32,
        /// `1 / m` (1/kg).
        pub inv_unsprung_mass: f32,
        /// Static wheel load `W` (N).
        pub wheel_load: f32,
        /// `F_*` bits and the damper kind.
        pub flags: u32,
        /// Linear spring rate (N/m).
        pub spring_rate: f32,
        /// Static force subtracted from the spring sum (N).
        pub spring_offset: f32,
        /// First point of the spring table.
        pub spring_table: u32,
        /// Points of the spring table.
        pub spring_table_len: u32,
        /// Bump-stop gap from static (m).
        pub bump_gap: f32,
        /// Bump-stop stiffness (N/m).
        pub bump_stiffness: f32,
        /// Bump-stop cubic progression (N/m³).
        pub bump_progression: f32,
        /// Hard-limit engagement from static (m).
        pub hard_compression: f32,
        /// Hard-limit stiffness (N/m).
        pub hard_stiffness: f32,
        /// Rebound-stop engagement from static (m).
        pub rebound_compression: f32,
        /// Rebound-stop stiffness (N/m).
        pub rebound_stiffness: f32,
        /// Linear coefficient or bilinear low-speed coefficient (N s/m).
        pub damper_c_low: f32,
        /// Bilinear high-speed coefficient (N s/m).
        pub damper_c_high: f32,
        /// Bilinear knee velocity (m/s).
        pub damper_v_knee: f32,
        /// First point of the damper (or soft) table.
        pub damper_table: u32,
        /// Points of the damper (or soft) table.
        pub damper_table_len: u32,
        /// First point of the firm table.
        pub firm_table: u32,
        /// Points of the firm table.
        pub firm_table_len: u32,
        /// `1 / τ` of the hysteresis lag (1/s).
        pub inv_hysteresis_time: f32,
        /// Friction force `F_c` (N).
        pub friction_force: f32,
        /// `1 / v_ε` (s/m).
        pub inv_friction_velocity: f32,
        /// Control command before the step (1).
        pub control_initial: f32,
        /// Control command after the step (1).
        pub control_command: f32,
        /// First half step at or after the command step time.
        pub control_half_step: u32,
        /// `1 / τ_r` of the valve (1/s).
        pub inv_response_time: f32,
        /// Tire stiffness (N/m).
        pub tire_stiffness: f32,
        /// Tire damping (N s/m).
        pub tire_damping: f32,
        /// Time step `h` (s).
        pub h: f32,
        /// `h / 2` (s).
        pub half_h: f32,
        /// `h / 6` (s).
        pub sixth_h: f32,
        /// Steps of the run.
        pub steps: u32,
        /// First road segment.
        pub segment_first: u32,
        /// Road segments.
        pub segment_count: u32,
        /// First random-road harmonic.
        pub harmonic_first: u32,
        /// Random-road harmonics.
        pub harmonic_count: u32,
        /// First step that is sampled (a multiple of the decimation).
        pub sample_start: u32,
        /// Steps per sample.
        pub decimation: u32,
        /// Fit basis phase per step, high word (2^-32 cycle).
        pub fit_inc_hi: u32,
        /// Fit basis phase per step, low word (2^-64 cycle).
        pub fit_inc_lo: u32,
        /// Histogram bins.
        pub hist_bins: u32,
        /// Histogram lower edge (m).
        pub hist_lo: f32,
        /// Histogram upper edge (m).
        pub hist_hi: f32,
        /// Bins per metre (1/m).
        pub hist_scale: f32,
        /// Slot in the record buffer.
        pub record_slot: u32,
    }
}

gpu_struct! {
    /// A chirp segment or sine of the road: `z = A w(τ) sin φ(τ)`,
    /// `φ = 2π (f_0 τ + r τ² / 2) + φ_0`, active on half steps `j_start..=j_end`.
    pub struct Segment {
        /// Amplitude `A` (m).
        pub amplitude: f32,
        /// Frequency at `τ = 0` (Hz).
        pub start_frequency: f32,
        /// Sweep rate `r` (Hz/s).
        pub rate: f32,
        /// `τ` at half step `j_start` (s).
        pub tau_start: f32,
        /// Segment length `T` (s).
        pub duration: f32,
        /// Taper length `T_w` (s); 0 for none.
        pub taper: f32,
        /// `2^32 / (2 T_w)`: taper angle `π e / T_w` in 32-bit turns per second of edge `e`.
        pub taper_turns: f32,
        /// `π / (2 T_w)` (1/s): the taper slope scale.
        pub taper_slope: f32,
        /// First active half step.
        pub j_start: u32,
        /// Last active half step.
        pub j_end: u32,
        /// Phase at `j_start`, high word (2^-32 cycle).
        pub phase_hi: u32,
        /// Phase at `j_start`, low word (2^-64 cycle).
        pub phase_lo: u32,
        /// Phase increment per half step at `j_start` (2^-96 cycle), top word.
        pub d2: u32,
        /// Middle word.
        pub d1: u32,
        /// Low word.
        pub d0: u32,
        /// Change of the increment per half step `r h²` (2^-96 cycle), top word.
        pub dd2: u32,
        /// Middle word.
        pub dd1: u32,
        /// Low word.
        pub dd0: u32,
        /// Time from half step `j_end` to the segment's end `t_1` (s).
        pub tau_end: f32,
        /// `sin δ` of a sine's phase increment `δ` per half step (rad), f32 of the f64 value.
        pub rot_sin: f32,
        /// `cos δ`.
        pub rot_cos: f32,
    }
}

gpu_struct! {
    /// A random-road harmonic `A sin(2π F t + φ_i)` of constant frequency `F`.
    pub struct Harmonic {
        /// Amplitude `A` (m).
        pub amplitude: f32,
        /// `A ω` (m/s).
        pub amp_velocity: f32,
        /// Phase per half step, high word (2^-32 cycle).
        pub inc_hi: u32,
        /// Phase per half step, low word (2^-64 cycle).
        pub inc_lo: u32,
        /// Phase at `t = 0`, high word.
        pub phase_hi: u32,
        /// Phase at `t = 0`, low word.
        pub phase_lo: u32,
    }
}

gpu_struct! {
    /// Integration state kept on the device between chunks.
    pub struct State {
        /// `z_M` (m).
        pub zs: f32,
        /// `ż_M` (m/s).
        pub vs: f32,
        /// `z_m` (m).
        pub zu: f32,
        /// `ż_m` (m/s).
        pub vu: f32,
        /// Lagged damper force `F_v` (N).
        pub fh: f32,
        /// Adjustable damper blend `u` (1).
        pub u: f32,
        /// Road displacement at the current step (m).
        pub road_z: f32,
        /// Road velocity at the current step (m/s).
        pub road_v: f32,
        /// Steps done.
        pub steps_done: u32,
        /// 1 once diverged.
        pub status: u32,
        /// Segment phases: (hi, lo, d2, d1, d0) per segment.
        pub seg: [u32; 20],
    }
}

gpu_struct! {
    /// Phase-probe settings (uniform of `phase_probe.wgsl`).
    pub struct ProbeConfig {
        /// Half steps per dispatch.
        pub half_steps: u32,
        /// Probes.
        pub count: u32,
        /// Padding.
        pub pad0: u32,
        /// Padding.
        pub pad1: u32,
    }
}

/// Words per variant of the accumulator with `harmonics` fitted (0: no fit in the batch).
pub fn acc_stride(harmonics: Option<usize>) -> usize {
    ACC_HEAD
        + harmonics
            .map(|k| (2 * k + 1) * CHANNELS * ACC_PROJ_WORDS)
            .unwrap_or(0)
}

/// The constants and structs the shaders share with the host, in WGSL, generated from this
/// module (and the divergence limits of [`crate::engine::cpu`]): prepended to every shader
/// source by [`crate::gpu::pipeline`], so a value changed here is the shader's value too.
pub fn wgsl_prelude() -> String {
    use crate::engine::cpu::{RUNAWAY_DISPLACEMENT, RUNAWAY_VELOCITY};
    let u = |name: &str, v: u64| format!("const {name}: u32 = {v}u;\n");
    let f = |name: &str, v: f64| format!("const {name}: f32 = {v:?};\n");
    let mut s = String::from(
        "// ---- generated from src/gpu/layout.rs (layout::wgsl_prelude): do not edit ----\n",
    );
    for (name, v) in [
        ("MAX_SEGMENTS", MAX_SEGMENTS as u64),
        ("CH", CHANNELS as u64),
        ("ACC_STEPS", ACC_STEPS as u64),
        ("ACC_STATUS", ACC_STATUS as u64),
        ("ACC_SAMPLES", ACC_SAMPLES as u64),
        ("ACC_LIFTED", ACC_LIFTED as u64),
        ("ACC_BUMP", ACC_BUMP as u64),
        ("ACC_CHUNK_SAMPLES", ACC_CHUNK_SAMPLES as u64),
        ("ACC_STATS", ACC_STATS as u64),
        ("ACC_STAT_WORDS", ACC_STAT_WORDS as u64),
        ("ACC_PROJ_WORDS", ACC_PROJ_WORDS as u64),
        ("ACC_HEAD", ACC_HEAD as u64),
        ("REC_WORDS", REC_WORDS as u64),
        ("SEG_WORDS", SEG_WORDS as u64),
        ("STATUS_DIVERGED", STATUS_DIVERGED as u64),
        ("STATUS_CUT", STATUS_CUT as u64),
        ("F_SPRING_TABLE", F_SPRING_TABLE as u64),
        ("F_DAMPER_MASK", F_DAMPER_MASK as u64),
        ("DAMPER_LINEAR", DAMPER_LINEAR as u64),
        ("DAMPER_BILINEAR", DAMPER_BILINEAR as u64),
        ("DAMPER_TABLE", DAMPER_TABLE as u64),
        ("DAMPER_ADJUSTABLE", DAMPER_ADJUSTABLE as u64),
        ("F_HYSTERESIS", F_HYSTERESIS as u64),
        ("F_FRICTION", F_FRICTION as u64),
        ("F_CONTROL", F_CONTROL as u64),
        ("F_LIFT_OFF", F_LIFT_OFF as u64),
        ("F_HARMONIC", F_HARMONIC as u64),
        ("F_HISTOGRAM", F_HISTOGRAM as u64),
        ("F_RECORD", F_RECORD as u64),
        ("F_STOPS", F_STOPS as u64),
        ("F_SINE_ROAD", F_SINE_ROAD as u64),
        ("F_ROAD_HARMONICS", F_ROAD_HARMONICS as u64),
        ("SINE_ANCHOR_STEPS", SINE_ANCHOR_STEPS as u64),
    ] {
        s += &u(name, v);
    }
    s += &f("RUNAWAY_DISPLACEMENT", RUNAWAY_DISPLACEMENT);
    s += &f("RUNAWAY_VELOCITY", RUNAWAY_VELOCITY);
    for st in [
        Chunk::wgsl(),
        Params::wgsl(),
        Segment::wgsl(),
        Harmonic::wgsl(),
        State::wgsl(),
        ProbeConfig::wgsl(),
    ] {
        s += "\n";
        s += &st;
    }
    s + "// ---- end of generated code ----\n"
}

#[cfg(test)]
mod tests {
    use super::*;
    use naga::proc::Layouter;
    use naga::TypeInner;

    fn check(
        module: &naga::Module,
        layouter: &Layouter,
        name: &str,
        fields: &[(&str, usize, usize)],
        size: usize,
    ) {
        let (handle, ty) = module
            .types
            .iter()
            .find(|(_, t)| t.name.as_deref() == Some(name))
            .unwrap_or_else(|| panic!("struct {name} not in the shader"));
        let TypeInner::Struct { members, span } = &ty.inner else {
            panic!("{name} is not a struct");
        };
        assert_eq!(*span as usize, size, "{name}: size");
        assert_eq!(
            layouter[handle].to_stride() as usize,
            size,
            "{name}: array stride"
        );
        // every field is a 4-byte scalar: WGSL aligns the struct to 4, as repr(C) does
        assert_eq!(
            layouter[handle].alignment.round_up(1),
            4,
            "{name}: alignment"
        );
        assert_eq!(members.len(), fields.len(), "{name}: field count");
        for (m, &(fname, off, fsize)) in members.iter().zip(fields) {
            assert_eq!(m.name.as_deref(), Some(fname), "{name}: field order");
            assert_eq!(m.offset as usize, off, "{name}.{fname}: offset");
            assert_eq!(layouter[m.ty].size as usize, fsize, "{name}.{fname}: size");
        }
    }

    #[test]
    fn rust_structs_match_the_wgsl_layout_field_by_field() {
        for k in [1, 5] {
            let src = crate::gpu::pipeline::kernel_source(k);
            let module = naga::front::wgsl::parse_str(&src).expect("kernel parses");
            let mut layouter = Layouter::default();
            layouter.update(module.to_ctx()).expect("layout");
            check(
                &module,
                &layouter,
                "Chunk",
                Chunk::FIELDS,
                std::mem::size_of::<Chunk>(),
            );
            check(
                &module,
                &layouter,
                "Params",
                Params::FIELDS,
                std::mem::size_of::<Params>(),
            );
            check(
                &module,
                &layouter,
                "Segment",
                Segment::FIELDS,
                std::mem::size_of::<Segment>(),
            );
            check(
                &module,
                &layouter,
                "Harmonic",
                Harmonic::FIELDS,
                std::mem::size_of::<Harmonic>(),
            );
            check(
                &module,
                &layouter,
                "State",
                State::FIELDS,
                std::mem::size_of::<State>(),
            );
        }
        let src = crate::gpu::pipeline::probe_source();
        let module = naga::front::wgsl::parse_str(&src).expect("probe parses");
        let mut layouter = Layouter::default();
        layouter.update(module.to_ctx()).expect("layout");
        check(
            &module,
            &layouter,
            "ProbeConfig",
            ProbeConfig::FIELDS,
            std::mem::size_of::<ProbeConfig>(),
        );
        assert_eq!(
            State::FIELDS.last().map(|f| f.2),
            Some(MAX_SEGMENTS * SEG_WORDS * 4)
        );
    }
}
