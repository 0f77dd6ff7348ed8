//! GPU engine throughput (variant-steps per second) at 1k, 16k and 131k variants, for the
//! bilinear map's model and the full nonlinear default model, stepped sines with a 5-harmonic
//! fit. Run: `cargo bench --bench gpu_engine` (skips with a message when no adapter exists).
//! Steps per variant shrink as the batch grows so one iteration stays within seconds on a
//! software rasteriser; throughput is what is compared.

use criterion::{criterion_group, criterion_main, BenchmarkId, Criterion, Throughput};
use frfsweep::engine::{Engine, Job};
use frfsweep::excitation::{Excitation, Sine};
use frfsweep::gpu::GpuEngine;
use frfsweep::run;
use frfsweep::sweep::SweepFile;
use std::time::Duration;

// The helpers of the integration tests (`tests/main`), of which this bench uses a few.
#[allow(dead_code)]
#[path = "../tests/common/mod.rs"]
mod common;

/// The bilinear map's car with a stepped sine (1 s settling, 1 s fitted, 5 harmonics).
fn bilinear() -> String {
    format!(
        r#"name = "bench-bilinear"
{}
[excitation]
kind = "stepped-sine"
amplitude = 0.01
frequency = 1.0
settle_cycles = 0
settle_time = 1.0
measure_cycles = 0
measure_time = 1.0
harmonics = 5
[integration]
dt = 0.00025
output_rate = 1000.0
"#,
        common::bilinear_car("stiffness = 200000.0\ndamping = 0.0\nlift_off = true")
    )
}

/// `n` jobs of the file's one variant with amplitudes 1-50 mm and frequencies 0.5-30 Hz spread
/// over a grid, each `steps` steps long (half settling, half fitted).
fn jobs(text: &str, n: usize, steps: u64) -> Vec<Job> {
    let f = SweepFile::parse("bench", text).expect("bench sweep");
    let base = run::plans(&f).expect("plans")[0].job(false).expect("job");
    let side = (n as f64).sqrt().ceil() as usize;
    (0..n)
        .map(|i| {
            let (a, b) = (
                (i / side) as f64 / side as f64,
                (i % side) as f64 / side as f64,
            );
            let amplitude = 0.001 * 50f64.powf(a);
            let frequency = 0.5 * 60f64.powf(b);
            let mut j = base.clone();
            j.excitation = Excitation::Sine(Sine {
                amplitude,
                frequency,
                phase: 0.0,
            });
            j.steps = steps;
            j.measure_start = 0.5 * steps as f64 * j.dt;
            j.observers.harmonic = Some((frequency, 5));
            j
        })
        .collect()
}

fn default_model() -> String {
    let d = frfsweep::sweep::DEFAULT_SWEEP;
    let a = d.find("[[axis]]").expect("axis");
    d[..a].to_string()
}

fn bench(c: &mut Criterion) {
    if std::env::var_os("XDG_RUNTIME_DIR").is_none() {
        let dir = std::env::temp_dir().join("frfsweep-bench-xdg");
        let _ = std::fs::create_dir_all(&dir);
        std::env::set_var("XDG_RUNTIME_DIR", &dir);
    }
    let gpu = match GpuEngine::new() {
        Ok(g) => g,
        Err(e) => {
            eprintln!("SKIP gpu_engine bench: {e}");
            return;
        }
    };
    eprintln!("adapter: {}", gpu.adapter().name);
    let mut g = c.benchmark_group("gpu_engine");
    g.sample_size(10)
        .warm_up_time(Duration::from_millis(100))
        .measurement_time(Duration::from_secs(2));
    let models = [("bilinear", bilinear()), ("nonlinear", default_model())];
    for (name, text) in &models {
        for &(n, steps) in &[(1024usize, 4_000u64), (16_384, 400), (131_072, 64)] {
            let js = jobs(text, n, steps);
            g.throughput(Throughput::Elements(n as u64 * steps));
            g.bench_with_input(BenchmarkId::new(*name, n), &js, |b, js| {
                b.iter(|| gpu.run(js).expect("gpu run"))
            });
        }
    }
    g.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
