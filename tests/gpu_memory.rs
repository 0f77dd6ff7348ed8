//! Welch spectra on the GPU path in bounded memory: each chunk's decimated samples stream into
//! the observers and are dropped, so the peak heap of a run does not grow with the simulated
//! seconds. Measured with a counting allocator on the CPU mirror, which shares the GPU engine's
//! host path (`gpu::reduce::Accumulator`) and runs on every machine; the GPU engine itself where
//! an adapter exists.
//!
//! A binary of its own, not a module of `tests/main`: the counting allocator is the process's
//! `#[global_allocator]`, and the peak it reads would count any test running beside it (its two
//! tests take turns, [`SERIAL`]).

// The helpers of `tests/main`, of which this binary uses a few.
#[allow(dead_code)]
mod common;
use common::ReplaceOnce;
#[allow(dead_code)]
mod gpu_support;
mod heap_support;

use frfsweep::engine::Engine;
use frfsweep::gpu::MirrorF32Engine;
use frfsweep::run;
use frfsweep::sweep::SweepFile;
use std::sync::Mutex;

#[global_allocator]
static ALLOCATOR: heap_support::Counting = heap_support::Counting;

/// One measurement at a time (the counters are process-wide).
static SERIAL: Mutex<()> = Mutex::new(());

/// A linear chirp of `seconds` with Welch spectra (2 s segments), 4 amplitudes.
fn welch_chirp(seconds: f64) -> String {
    common::linear_sweep(
        &format!(
            "kind = \"chirp\"\namplitude = 0.005\nstart_frequency = 0.5\nend_frequency = 20.0\n\
             duration = {seconds}"
        ),
        "[spectral]\nresolution = 0.5\noverlap = 0.5\nband = [0.5, 20.0]\n\n\
         [[axis]]\nparameter = \"excitation.amplitude\"\nvalues = [0.002, 0.004, 0.006, 0.008]\n\n\
         [outputs]\nresponses = [\"sprung_displacement\", \"tire_force\"]\n",
    )
    .replace_once("output_rate = 1000.0", "output_rate = 250.0")
}

/// Peak heap (bytes) above the start while `engine` runs the chirp of `seconds`.
fn peak_of(engine: &dyn Engine, seconds: f64) -> usize {
    let file = SweepFile::parse("welch-memory", &welch_chirp(seconds)).unwrap();
    let _guard = SERIAL.lock().unwrap_or_else(|e| e.into_inner());
    let (r, peak) =
        heap_support::peak_during(|| run::simulate_on(engine, &file, &common::quiet()).unwrap());
    assert_eq!(r.variants.len(), 4);
    assert!(r.variants.iter().all(|v| v.spectra.is_some()));
    peak
}

fn bounded(engine: &dyn Engine, name: &str) {
    // once first: pipelines and driver state are built on the first run
    peak_of(engine, 2.0);
    let short = peak_of(engine, 15.0);
    let long = peak_of(engine, 60.0);
    eprintln!(
        "{name}: peak heap {:.2} MiB for 15 s, {:.2} MiB for 60 s",
        short as f64 / 1048576.0,
        long as f64 / 1048576.0
    );
    // the 45 s more, kept as a history, would be 4 variants x 11,250 samples of 88 bytes:
    // 3.8 MiB; streamed, the peak grows by far less than that
    let history = 4 * 11_250 * std::mem::size_of::<frfsweep::model::ResponseSample>();
    assert!(history > 3 << 20);
    assert!(
        long < short + history / 4,
        "{name}: {long} bytes at 60 s against {short} at 15 s"
    );
}

#[test]
fn welch_on_the_mirror_keeps_no_history() {
    bounded(&MirrorF32Engine, "mirror");
}

#[test]
fn welch_on_the_gpu_keeps_no_history() {
    let Some(gpu) = gpu_support::engine() else {
        return;
    };
    bounded(gpu, "gpu");
}
