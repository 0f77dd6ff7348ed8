//! CPU engine throughput (variant-steps per second) on the reference map of issue 7
//! (`sweeps/bench-bilinear-map.toml`: 32 amplitudes x 128 frequencies, RK4 at 4 kHz, first
//! harmonic of sprung displacement over the second half, observers every 4th step), for three
//! models, f64 and f32, on 1 and 2 threads:
//!
//! - `linear`: the map's car with a linear damper (2000 N s/m);
//! - `bilinear`: the map itself;
//! - `nonlinear`: the paper's nonlinear corner (table spring with bump stop, hard limit and
//!   rebound stop; table damper with hysteresis and friction; tire damping and lift-off).
//!
//! plus the scalar reference engine (one variant at a time, rayon across variants) on the
//! bilinear map. Each iteration integrates all 4,096 variants for [`STEPS`] steps (the fit
//! over the last half); throughput is what is compared. Run: `cargo bench --bench cpu_engine`
//! (about 3 minutes on 2 cores). The whole-process figure (start, parse, integrate, write) is
//! `frfsweep run sweeps/bench-bilinear-map.toml` (BENCHMARKS.md).

use criterion::{criterion_group, criterion_main, BenchmarkId, Criterion, Throughput};
use frfsweep::engine::block::BlockEngine;
use frfsweep::engine::{CpuEngine, Engine, Job, Precision};
use frfsweep::sweep::SweepFile;
use std::time::Duration;

/// Steps per variant and iteration (the map runs 100,000; throughput does not depend on it).
const STEPS: u64 = 20_000;

const NONLINEAR: &str = r#"
[spring]
kind = "table"
compression = [0.0, 0.05, 0.10, 0.15, 0.20]
force = [0.0, 1230.0, 2480.0, 3760.0, 5060.0]
bump_stop = { gap = 0.178, stiffness = 30000.0, progression = 2.0e7 }
hard_limit = { compression = 0.228, stiffness = 1.0e7 }
rebound_stop = { compression = 0.038, stiffness = 50000.0 }

[damper]
kind = "table"
compression = { velocity = [0.05, 0.1, 0.2, 0.3, 0.5, 1.0], force = [115.0, 230.0, 460.0, 578.0, 814.0, 1404.0] }
rebound = { velocity = [0.05, 0.1, 0.2, 0.3, 0.5, 1.0], force = [165.0, 330.0, 660.0, 830.0, 1170.0, 2020.0] }
hysteresis = { time_constant = 0.004 }
friction = { force = 40.0, smoothing_velocity = 0.005 }

[tire]
stiffness = 200000.0
damping = 50.0
lift_off = true
"#;

/// The map's sweep text with the car section `[spring]` .. `[excitation]` replaced.
fn with_car(map: &str, car: &str) -> String {
    let (a, rest) = map.split_once("[spring]").expect("map has [spring]");
    let (_, b) = rest
        .split_once("[excitation]")
        .expect("map has [excitation]");
    format!("{a}{car}\n[excitation]{b}")
}

fn workload(model: &str) -> Vec<Job> {
    let map = std::fs::read_to_string(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/sweeps/bench-bilinear-map.toml"
    ))
    .expect("sweeps/bench-bilinear-map.toml");
    let text = match model {
        "bilinear" => map,
        "linear" => map.replace(
            "kind = \"bilinear\"\nc_low = 2800.0                 # N s/m below the knee\nc_high = 1440.0                # N s/m above the knee\nknee_velocity = 0.2            # m/s",
            "kind = \"linear\"\ncoefficient = 2000.0",
        ),
        "nonlinear" => with_car(&map, NONLINEAR),
        _ => unreachable!(),
    };
    assert!(model != "linear" || text.contains("coefficient = 2000.0"));
    let file = SweepFile::parse("bench-cpu", &text).expect("bench sweep");
    (0..file.len())
        .map(|i| {
            let mut j = file.plan(i).expect("plan").job(false).expect("job");
            j.steps = STEPS;
            j.measure_start = 0.5 * STEPS as f64 * j.dt;
            j
        })
        .collect()
}

fn pool(threads: usize) -> rayon::ThreadPool {
    rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()
        .expect("thread pool")
}

fn cpu_engine(c: &mut Criterion) {
    let mut g = c.benchmark_group("cpu_engine");
    g.sample_size(10)
        .warm_up_time(Duration::from_secs(1))
        .measurement_time(Duration::from_secs(4));
    for model in ["linear", "bilinear", "nonlinear"] {
        let jobs = workload(model);
        let steps: u64 = jobs.iter().map(|j| j.steps).sum();
        g.throughput(Throughput::Elements(steps));
        for precision in [Precision::F64, Precision::F32] {
            let engine = BlockEngine::new(precision);
            for threads in [1, 2] {
                let p = pool(threads);
                let id = BenchmarkId::new(model, format!("{}-{threads}t", engine.name()));
                g.bench_function(id, |b| {
                    b.iter(|| p.install(|| engine.run(&jobs).expect("run")))
                });
            }
        }
    }
    // the scalar reference, one variant at a time: a tenth of the map keeps it short
    let jobs: Vec<Job> = workload("bilinear").into_iter().step_by(10).collect();
    let steps: u64 = jobs.iter().map(|j| j.steps).sum();
    g.throughput(Throughput::Elements(steps));
    let engine = CpuEngine::new(Precision::F64);
    for threads in [1, 2] {
        let p = pool(threads);
        let id = BenchmarkId::new("bilinear", format!("{}-{threads}t", engine.name()));
        g.bench_function(id, |b| {
            b.iter(|| p.install(|| engine.run(&jobs).expect("run")))
        });
    }
    g.finish();
}

criterion_group! {
    name = benches;
    config = Criterion::default().without_plots();
    targets = cpu_engine
}
criterion_main!(benches);
