//! CPU engine throughput (variant-steps per second) on the reference map of issue 7
//! (`sweeps/bench-bilinear-map.toml`: 32 amplitudes x 128 frequencies, RK4 at 4 kHz, first
//! harmonic of sprung displacement over the second half, observers every 4th step), for three
//! models, f64 and f32, on 1, 2, 4, ... threads up to every core of the machine (the scaling
//! of `docs/cpu-engine.md`, "Beyond two cores"), and in f64 on every instruction set this CPU
//! runs (AVX-512, AVX2, portable side by side):
//!
//! - `linear`: the map's car with a linear damper (2000 N s/m);
//! - `bilinear`: the map itself;
//! - `nonlinear`: `sweeps/bench-nonlinear-map.toml`, the paper's nonlinear corner (table spring
//!   with bump stop, hard limit and rebound stop; table damper with hysteresis and friction;
//!   tire damping and lift-off) on the same grid.
//!
//! plus the scalar reference engine (one variant at a time, rayon across variants) on the
//! bilinear map. Each iteration integrates all 4,096 variants for [`STEPS`] steps (the fit
//! over the last half); throughput is what is compared. Run: `cargo bench --bench cpu_engine`
//! (about 3 minutes on 2 cores). The whole-process figure (start, parse, integrate, write) is
//! `frfsweep run sweeps/bench-bilinear-map.toml` (BENCHMARKS.md).

use criterion::{criterion_group, criterion_main, BenchmarkId, Criterion, Throughput};
use frfsweep::engine::block::{BlockEngine, Isa};
use frfsweep::engine::{CpuEngine, Engine, Job, Precision};
use frfsweep::sweep::SweepFile;
use std::time::Duration;

/// Steps per variant and iteration (the map runs 100,000; throughput does not depend on it).
const STEPS: u64 = 20_000;

/// A sweep file of `sweeps/`.
fn sweep(name: &str) -> String {
    let path = format!("{}/sweeps/{name}", env!("CARGO_MANIFEST_DIR"));
    std::fs::read_to_string(&path).unwrap_or_else(|e| panic!("{path}: {e}"))
}

fn workload(model: &str) -> Vec<Job> {
    let text = match model {
        "bilinear" => sweep("bench-bilinear-map.toml"),
        "linear" => sweep("bench-bilinear-map.toml").replace(
            "kind = \"bilinear\"\nc_low = 2800.0                 # N s/m below the knee\nc_high = 1440.0                # N s/m above the knee\nknee_velocity = 0.2            # m/s",
            "kind = \"linear\"\ncoefficient = 2000.0",
        ),
        "nonlinear" => sweep("bench-nonlinear-map.toml"),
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

/// 1, 2, 4, ... threads, and every core of this machine.
fn thread_counts() -> Vec<usize> {
    let all = std::thread::available_parallelism().map_or(1, |n| n.get());
    let mut t: Vec<usize> = std::iter::successors(Some(1), |&n| Some(n * 2))
        .take_while(|&n| n < all)
        .collect();
    t.push(all);
    t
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
            for threads in thread_counts() {
                let p = pool(threads);
                let id = BenchmarkId::new(model, format!("{}-{threads}t", engine.name()));
                g.bench_function(id, |b| {
                    b.iter(|| p.install(|| engine.run(&jobs).expect("run")))
                });
            }
        }
        // the narrower instruction sets of this CPU, f64, on every core
        if model != "linear" {
            let all = *thread_counts().last().expect("one count");
            let p = pool(all);
            for isa in Isa::runnable().into_iter().skip(1) {
                let engine = BlockEngine::with_isa(Precision::F64, isa).expect("runnable");
                let id = BenchmarkId::new(model, format!("{}-{all}t", engine.name()));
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
    let mut ends = vec![1, *thread_counts().last().expect("one count")];
    ends.dedup();
    for threads in ends {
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
