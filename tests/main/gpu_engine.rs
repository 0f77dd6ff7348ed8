//! The GPU engine's mechanics: batch splitting and 2-D dispatch, truncated dispatches, divergence,
//! every model option and excitation against the CPU mirror, unsupported input, engine selection.

use crate::common;
use crate::gpu_support;
use common::{rel, ReplaceOnce};

use frfsweep::engine::{CpuEngine, Engine, Job, Precision, VariantResult};
use frfsweep::gpu::pack::{Batch, Schedule};
use frfsweep::gpu::MirrorF32Engine;
use frfsweep::gpu::{list_adapters, GpuEngine, GpuOptions};
use frfsweep::model::Response;
use frfsweep::run;
use frfsweep::select::{select, EngineChoice, FallbackEngine};
use frfsweep::sweep::SweepFile;

/// Jobs of a sweep file (`record` marks recorded variants).
fn jobs(text: &str, record: &[usize]) -> Vec<Job> {
    let f = SweepFile::parse("test", text).unwrap();
    run::plans(&f)
        .unwrap()
        .iter()
        .enumerate()
        .map(|(i, p)| p.job(record.contains(&i)).unwrap())
        .collect()
}

/// The default sweep, `amps × freqs`, settling 2 s and fitting 2 s.
fn default_small(amps: usize, freqs: usize) -> String {
    frfsweep::sweep::DEFAULT_SWEEP
        .replace_once("steps = 6 }", &format!("steps = {amps} }}"))
        .replace_once("steps = 40 }", &format!("steps = {freqs} }}"))
        .replace_once("settle_cycles = 20", "settle_cycles = 2")
        .replace_once("settle_time = 8.0", "settle_time = 2.0")
        .replace_once("measure_cycles = 10", "measure_cycles = 2")
        .replace_once("from = 0.5, to = 25.0", "from = 2.0, to = 25.0")
}

fn same(a: &[VariantResult], b: &[VariantResult]) {
    assert_eq!(a.len(), b.len());
    for (x, y) in a.iter().zip(b) {
        assert_eq!(x.outcome, y.outcome);
        let (hx, hy) = (
            x.observers.harmonic.as_ref().unwrap(),
            y.observers.harmonic.as_ref().unwrap(),
        );
        assert_eq!(hx.proj, hy.proj);
        assert_eq!(hx.gram, hy.gram);
        assert_eq!(x.observers.stats.channels, y.observers.stats.channels);
        assert_eq!(x.observers.histogram, y.observers.histogram);
    }
}

#[test]
fn split_batches_and_2d_dispatch_give_the_same_results() {
    let Some(gpu) = gpu_support::engine() else {
        return;
    };
    let js = jobs(&default_small(10, 20), &[]);
    let whole = gpu.run(&js).unwrap();
    // storage bindings of 16 KiB: about 33 variants per sub-batch
    let small = GpuEngine::with_options(GpuOptions {
        max_binding_bytes: Some(16 << 10),
        ..Default::default()
    })
    .unwrap();
    let batch = Batch::new(&js, &Schedule::SOFTWARE).unwrap();
    let plan = small.plan(&batch).unwrap();
    assert!(plan.variants_per_batch < js.len() / 4, "{plan:?}");
    same(&whole, &small.run(&js).unwrap());
    // 2 workgroups per dimension: 200 variants are 4 workgroups, dispatched as 2 × 2
    let two = GpuEngine::with_options(GpuOptions {
        max_workgroups_per_dimension: Some(2),
        ..Default::default()
    })
    .unwrap();
    let plan = two.plan(&batch).unwrap();
    assert_eq!(plan.max_groups, 2);
    assert_eq!(plan.variants_per_batch, 64 * 2 * 2);
    assert_eq!(js.len(), 200);
    same(&whole, &two.run(&js).unwrap());
    // and the device limits are read, not assumed
    assert!(gpu.limits().max_compute_workgroups_per_dimension >= 65_535);
}

#[test]
fn a_dispatch_cut_short_by_the_driver_is_an_error_not_a_result() {
    let Some(gpu) = gpu_support::engine() else {
        return;
    };
    if !gpu_support::is_llvmpipe(gpu) {
        eprintln!(
            "SKIP: only llvmpipe stops long shader loops (adapter {})",
            gpu.adapter().name
        );
        return;
    }
    let mut js = jobs(&default_small(1, 2), &[]);
    // 80,000 steps, 70,000 of them in one dispatch: beyond llvmpipe's 65,535 loop iterations
    // per invocation even for a kernel whose step loop is its only loop
    for j in &mut js {
        j.steps = j.steps.max(80_000);
    }
    let long = GpuEngine::with_options(GpuOptions {
        steps_per_dispatch: Some(70_000),
        ..Default::default()
    })
    .unwrap();
    let err = long.run(&js).unwrap_err().to_string();
    assert!(err.contains("stopped the shader early"), "{err}");
    // the schedule's own chunks stay below the limit
    assert!(gpu.run(&js).is_ok());
}

#[test]
fn divergence_stops_at_the_same_step_as_the_mirror() {
    let Some(gpu) = gpu_support::engine() else {
        return;
    };
    // dt = 50 ms: |λ| dt = 3.5 for the 200 kN/m tire on 40 kg, beyond RK4's 2.8: blows up
    let mut js = jobs(&default_small(2, 2), &[0]);
    for j in &mut js {
        j.dt = 0.05;
        j.steps = 2000;
        j.decimation = 1;
        j.measure_start = 0.0;
    }
    let g = gpu.run(&js).unwrap();
    let m = MirrorF32Engine.run(&js).unwrap();
    let c = CpuEngine::new(Precision::F64).run(&js).unwrap();
    for i in 0..js.len() {
        let t = g[i].outcome.diverged_at.expect("diverges");
        assert_eq!(g[i].outcome, m[i].outcome);
        assert!(g[i].outcome.steps < 2000);
        assert!((t - c[i].outcome.diverged_at.unwrap()).abs() <= 0.1, "{t}");
    }
    let h = g[0].observers.recorder.as_ref().unwrap();
    assert_eq!(h.samples.len() as u64, g[0].outcome.steps); // sample at 0, none at the last step
}

/// GPU against the mirror (and loosely f64) on stats and gains of every variant.
fn against_mirror(text: &str, tol_mirror: f64, tol_f64: f64) {
    let Some(gpu) = gpu_support::engine() else {
        return;
    };
    let js = jobs(text, &[0]);
    let g = gpu.run(&js).unwrap();
    let m = MirrorF32Engine.run(&js).unwrap();
    let c = CpuEngine::new(Precision::F64).run(&js).unwrap();
    for i in 0..js.len() {
        assert_eq!(g[i].outcome, m[i].outcome);
        assert!(g[i].outcome.diverged_at.is_none());
        for r in [
            Response::SprungAcceleration,
            Response::SuspensionDeflection,
            Response::DamperForce,
        ] {
            let (a, b, d) = (
                g[i].observers.stats.rms(r),
                m[i].observers.stats.rms(r),
                c[i].observers.stats.rms(r),
            );
            assert!(
                rel(a, b) < tol_mirror,
                "variant {i} {r:?}: rms {a} vs mirror {b}"
            );
            assert!(rel(a, d) < tol_f64, "variant {i} {r:?}: rms {a} vs f64 {d}");
        }
        assert_eq!(g[i].observers.stats.count, c[i].observers.stats.count);
    }
    let (hg, hc) = (
        &g[0].observers.recorder.as_ref().unwrap().samples,
        &c[0].observers.recorder.as_ref().unwrap().samples,
    );
    assert_eq!(hg.len(), hc.len());
    assert!(hg.iter().zip(hc).all(|(a, b)| a.t == b.t));
}

#[test]
fn iso8608_road_as_a_sum_of_harmonics() {
    let text = frfsweep::sweep::DEFAULT_SWEEP
        .replace_once(
            r#"kind = "stepped-sine"          # one sine per variant: settle, then fit the harmonics"#,
            "kind = \"iso8608\"\nclass = \"C\"\nspeed = 20.0\nduration = 4.0\nroad_harmonics = 60\nmeasure_start = 1.0",
        )
        .replace_once("amplitude = 0.01               # m (swept below)\n", "")
        .replace_once("frequency = 1.0                # Hz (swept below)\n", "")
        .replace_once("settle_cycles = 20             # periods before measuring ...\n", "")
        .replace_once("settle_time = 8.0              # s ... and at least this long (the body mode's transient decays)\n", "")
        .replace_once("measure_cycles = 10            # periods fitted\n", "")
        .replace_once("harmonics = 5                  # harmonics fitted (THD uses 2..5)\n", "");
    let a = text.find("[[axis]]").unwrap();
    let b = text.find("[outputs]").unwrap();
    let text = format!(
        "{}[[axis]]\nparameter = \"excitation.seed\"\nvalues = [1, 2, 3]\n\n{}",
        &text[..a],
        &text[b..]
    );
    against_mirror(&text, 1e-5, 1e-3);
}

#[test]
fn adjustable_damper_with_control_and_a_tapered_composite_chirp() {
    let text = r#"name = "adjustable"
[vehicle]
sprung_mass = 300.0
unsprung_mass = 40.0
[spring]
kind = "linear"
rate = 25000.0
rebound_stop = { compression = -0.02, stiffness = 50000.0 }
[damper]
kind = "adjustable"
soft = { compression = { velocity = [0.1, 1.0], force = [150.0, 900.0] }, rebound = { velocity = [0.1, 1.0], force = [200.0, 1200.0] } }
firm = { compression = { velocity = [0.1, 1.0], force = [400.0, 2000.0] }, rebound = { velocity = [0.1, 1.0], force = [500.0, 2600.0] } }
control = { initial = 0.0, command = 1.0, step_time = 3.0, response_time = 0.02 }
friction = { force = 30.0, smoothing_velocity = 0.01 }
[tire]
stiffness = 200000.0
damping = 80.0
lift_off = true
[excitation]
kind = "composite-chirp"
segments = [
  { amplitude = 0.004, start_time = 0.0, end_time = 4.0, start_frequency = 0.5, end_frequency = 8.0, taper = 0.5 },
  { amplitude = 0.002, start_time = 2.0, end_time = 6.0, start_frequency = 20.0, end_frequency = 3.0, taper = 0.3 },
]
[integration]
dt = 0.00025
output_rate = 1000.0
[[axis]]
parameter = "damper.scale"
values = [0.5, 1.0, 2.0]
[outputs]
responses = ["sprung_acceleration"]
"#;
    against_mirror(text, 1e-5, 1e-4);
}

#[test]
fn unsupported_input_is_a_clear_error_and_auto_falls_back() {
    let Some(_) = gpu_support::engine() else {
        return;
    };
    let seg = "{ amplitude = 0.001, start_time = 0.0, end_time = 1.0, start_frequency = 1.0, end_frequency = 2.0 }";
    let text = gpu_support_text(&[seg; 5].join(",\n"));
    let js = jobs(&text, &[]);
    let gpu = GpuEngine::new().unwrap();
    let err = gpu.run(&js).unwrap_err().to_string();
    assert!(
        err.contains("unsupported on GPU") && err.contains("5 chirp segments"),
        "{err}"
    );
    let fb = FallbackEngine::new(gpu, Box::new(CpuEngine::new(Precision::F64)));
    let r = fb.run(&js).unwrap();
    assert_eq!(r.len(), 1);
    assert!(
        fb.name().starts_with("cpu-f64 (fell back from gpu-f32"),
        "{}",
        fb.name()
    );
    assert!(fb.fallback_reason().unwrap().contains("5 chirp segments"));
}

fn gpu_support_text(segments: &str) -> String {
    let car = common::car(
        "kind = \"linear\"\ncoefficient = 1500.0",
        "stiffness = 200000.0\ndamping = 0.0",
    );
    format!(
        r#"name = "many-segments"
{car}
[excitation]
kind = "composite-chirp"
segments = [{segments}]
[integration]
dt = 0.00025
output_rate = 1000.0
"#
    )
}

#[test]
fn select_names_the_engine_and_why() {
    let (e, n) = select(EngineChoice::Cpu, Precision::F64).unwrap();
    assert!(e.name().starts_with("block-f64-"), "{}", e.name());
    assert!(n.contains(&e.name()) && n.contains("--engine cpu"), "{n}");
    let (e, n) = select(EngineChoice::CpuReference, Precision::F64).unwrap();
    assert_eq!(e.name(), "cpu-f64");
    assert!(n.contains("--engine cpu-reference"), "{n}");
    assert_eq!(
        "cpu-reference".parse::<EngineChoice>(),
        Ok(EngineChoice::CpuReference)
    );
    let (e, _) = select(EngineChoice::Cpu, Precision::F32).unwrap();
    assert!(e.name().starts_with("block-f32-"), "{}", e.name());
    assert_eq!("gpu".parse::<EngineChoice>(), Ok(EngineChoice::Gpu));
    assert!("fast".parse::<EngineChoice>().is_err());
    let Some(gpu) = gpu_support::engine() else {
        return;
    };
    let (e, n) = select(EngineChoice::Auto, Precision::F64).unwrap();
    if gpu.adapter().device_type == "Cpu" {
        // a software rasterizer is slower than the CPU engine: auto keeps the CPU
        assert!(e.name().starts_with("block-f64-"), "{}", e.name());
        assert!(
            n.contains("is software") && n.contains(&gpu.adapter().name),
            "{n}"
        );
    } else {
        assert!(e.name().starts_with("gpu-f32"), "{}", e.name());
        assert!(n.contains("GPU found") && n.contains("f32"), "{n}");
    }
    // one short line (issue 19: it was 250 characters)
    assert!(
        !n.contains('\n') && n.chars().count() <= 130,
        "{} chars: {n}",
        n.len()
    );
    let (e, n) = select(EngineChoice::Gpu, Precision::F32).unwrap();
    assert!(e.name().contains(&gpu.adapter().name));
    assert!(n.contains("--engine gpu"), "{n}");
    let all = list_adapters();
    assert!(all
        .iter()
        .any(|a| a.name == gpu.adapter().name && a.unusable.is_none()));
    let text = gpu.adapter().to_string();
    assert!(text.contains("workgroups per dimension") && text.contains(&gpu.adapter().backend));
}

/// The ISO 8608 road of `sweeps/iso8608-road.toml` with `harmonics` road harmonics, 0.5 s, one
/// variant per entry of `road_harmonics` (an axis over the harmonic count).
fn iso_road(harmonics: &[usize]) -> String {
    let text = std::fs::read_to_string(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/sweeps/iso8608-road.toml"
    ))
    .unwrap();
    let axes = text.find("[[axis]]").unwrap();
    let outputs = text.find("[outputs]").unwrap();
    let values: Vec<String> = harmonics.iter().map(|h| h.to_string()).collect();
    let edited = format!(
        "{}[[axis]]\nparameter = \"excitation.road_harmonics\"\nvalues = [{}]\n\n{}",
        &text[..axes],
        values.join(", "),
        &text[outputs..]
    )
    .replace_once("duration = 60.0", "duration = 0.5")
    .replace_once("measure_start = 5.0", "measure_start = 0.1");
    assert!(edited.contains("duration = 0.5") && edited.contains("measure_start = 0.1"));
    edited
}

#[test]
fn a_step_past_the_software_loop_limit_is_refused_naming_road_harmonics() {
    // no adapter needed: the schedule decides before anything is dispatched
    let js = jobs(&iso_road(&[40_000]), &[]);
    let err = Batch::new(&js, &Schedule::SOFTWARE)
        .unwrap_err()
        .to_string();
    assert!(err.contains("excitation.road_harmonics = 40000"), "{err}");
    assert!(err.contains("at most 23"), "{err}");
    // a batch holding one such variant is refused whole: its 300-harmonic neighbour never
    // shares a SIMD group with a cut loop
    let mixed = jobs(&iso_road(&[300, 40_000]), &[]);
    assert!(Batch::new(&mixed, &Schedule::SOFTWARE).is_err());
    // the limit is the software rasterizer's: the mirror and a hardware GPU take the batch
    assert!(Batch::new(&js, &Schedule::MIRROR).is_ok());
    assert!(Batch::new(&js, &Schedule::HARDWARE).is_ok());
    // and 20,000 harmonics fit (1 step per dispatch)
    let fits = jobs(&iso_road(&[20_000]), &[]);
    assert_eq!(
        Batch::new(&fits, &Schedule::SOFTWARE)
            .unwrap()
            .steps_per_dispatch,
        1
    );
}

#[test]
fn forty_thousand_road_harmonics_on_the_gpu_give_the_cpu_answer_or_name_the_field() {
    let Some(gpu) = gpu_support::engine() else {
        return;
    };
    let js = jobs(&iso_road(&[40_000]), &[]);
    match gpu.run(&js) {
        Err(e) => {
            let e = e.to_string();
            assert!(gpu.policy().software, "refused on a hardware GPU: {e}");
            assert!(e.contains("excitation.road_harmonics"), "{e}");
        }
        Ok(g) => {
            let c = CpuEngine::new(Precision::F64).run(&js).unwrap();
            let (a, b) = (&g[0].observers.stats, &c[0].observers.stats);
            for r in [Response::SprungAcceleration, Response::TireForce] {
                let (x, y) = (a.rms(r), b.rms(r));
                assert!(rel(x, y) < 1e-3, "{r:?}: {x} vs {y}");
            }
        }
    }
}

#[test]
fn a_loop_cut_inside_a_step_is_detected_not_summed() {
    let Some(gpu) = gpu_support::engine() else {
        return;
    };
    if !gpu_support::is_llvmpipe(gpu) {
        eprintln!(
            "SKIP: only llvmpipe cuts long shader loops (adapter {})",
            gpu.adapter().name
        );
        return;
    }
    // 20,000 harmonics fit one step per dispatch; 3 steps per dispatch run 120,000 harmonic
    // iterations: the cut happens inside the road sum, and the kernel must say so
    let js = jobs(&iso_road(&[20_000]), &[]);
    let forced = GpuEngine::with_options(GpuOptions {
        steps_per_dispatch: Some(3),
        ..Default::default()
    })
    .unwrap();
    let err = forced.run(&js[..1]).unwrap_err().to_string();
    assert!(err.contains("stopped the shader early"), "{err}");
}
