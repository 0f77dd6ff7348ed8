// scratch: not committed
use frfsweep::engine::block::{BlockEngine, Isa};
use frfsweep::engine::{CpuEngine, Engine, Precision};
use frfsweep::sweep::SweepFile;
use std::time::Instant;

fn cpu_ns() -> u64 {
    let mut t = 0;
    for e in std::fs::read_dir("/proc/self/task").unwrap() {
        let p = e.unwrap().path().join("schedstat");
        if let Ok(s) = std::fs::read_to_string(p) {
            t += s.split_whitespace().next().unwrap().parse::<u64>().unwrap();
        }
    }
    t
}

fn ghz() -> f64 {
    let n: u64 = 60_000_000;
    let t = Instant::now();
    unsafe {
        std::arch::asm!("2:", "imul {x}, {x}", "imul {x}, {x}", "imul {x}, {x}", "imul {x}, {x}", "sub {n}, 4", "jnz 2b", n = inout(reg) n => _, x = inout(reg) 3u64 => _);
    }
    3.0 * n as f64 / t.elapsed().as_secs_f64() / 1e9
}

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let path = args
        .get(1)
        .map(|s| s.as_str())
        .unwrap_or("sweeps/bench-bilinear-map.toml");
    let threads: usize = args.get(2).and_then(|s| s.parse().ok()).unwrap_or(2);
    let isa = match args.get(3).map(|s| s.as_str()) {
        Some("avx2") => Isa::Avx2,
        Some("portable") => Isa::Portable,
        Some("cpu") => Isa::Portable,
        _ => Isa::Avx512,
    };
    let cpu = args.get(3).map(|s| s == "cpu").unwrap_or(false);
    let prec = if args.get(4).map(|s| s == "f32").unwrap_or(false) {
        Precision::F32
    } else {
        Precision::F64
    };
    let reps: usize = args.get(5).and_then(|s| s.parse().ok()).unwrap_or(3);
    let file = SweepFile::load(std::path::Path::new(path)).unwrap();
    let jobs: Vec<_> = (0..file.len())
        .map(|i| file.plan(i).unwrap().job(false).unwrap())
        .collect();
    let steps: u64 = jobs.iter().map(|j| j.steps).sum();
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()
        .unwrap();
    for _ in 0..reps {
        let g0 = ghz();
        let c0 = cpu_ns();
        let t = Instant::now();
        let r = pool.install(|| {
            if cpu {
                CpuEngine::new(prec).run(&jobs).unwrap()
            } else {
                BlockEngine::with_isa(prec, isa)
                    .unwrap()
                    .run(&jobs)
                    .unwrap()
            }
        });
        let dt = t.elapsed().as_secs_f64();
        let cpu = (cpu_ns() - c0) as f64 * 1e-9;
        let g1 = ghz();
        println!("{} jobs, {:.3e} steps, {:.3} s, {:.3e} variant-steps/s, cpu {:.3} s -> {:.3e} per cpu-s ({} results) clock {:.2}/{:.2} GHz -> {:.3} variant-steps per cycle", jobs.len(), steps as f64, dt, steps as f64 / dt, cpu, steps as f64 / cpu, r.len(), g0, g1, steps as f64 / cpu / (0.5 * (g0 + g1) * 1e9));
    }
}
