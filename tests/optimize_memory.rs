//! `frfsweep optimize` in bounded memory: each road condition runs its variants a batch at a
//! time and reduces every variant to its metrics before the next batch, so the peak heap does
//! not grow with the number of variants (it was every variant's finished Welch accumulator at
//! once: 474-491 MB for the 1,600 dampers of `sweeps/paper-optimize.toml`). Measured with a
//! counting allocator, no wall clock.
//!
//! A binary of its own, not a module of `tests/main`: the counting allocator is the process's
//! `#[global_allocator]`, and the peak it reads would count any test running beside it.

mod heap_support;

use frfsweep::study::optimize::{self, OptimizeOptions, RoadHolding};
use frfsweep::sweep::SweepFile;

#[global_allocator]
static ALLOCATOR: heap_support::Counting = heap_support::Counting;

/// `sweeps/paper-optimize.toml` with a `steps x steps` damper grid and a 4 s road (1 s
/// settling).
fn grid(steps: usize) -> SweepFile {
    let text = std::fs::read_to_string("sweeps/paper-optimize.toml")
        .unwrap()
        .replace("steps = 40", &format!("steps = {steps}"))
        .replace("duration = 35.0", "duration = 4.0")
        .replace("measure_start = 5.0", "measure_start = 1.0");
    SweepFile::parse("optimize-memory", &text).unwrap()
}

/// Peak heap (bytes) above the start of an optimisation of the `steps x steps` grid, batches
/// of 32 variants, without the EUSAMA test and figures.
fn peak_of(steps: usize, out: &std::path::Path) -> usize {
    let file = grid(steps);
    let o = OptimizeOptions {
        file,
        classes: vec![],
        speeds: vec![],
        amplitudes: vec![],
        weighting: true,
        eusama: false,
        road_holding: RoadHolding::Rms,
        max_deflection: None,
        max_bump_stop: None,
        resolution: 1.0,
        chunk: 32,
        batch: 32,
        out: out.to_path_buf(),
        formats: vec![],
    };
    let (r, peak) = heap_support::peak_during(|| optimize::run(&o).unwrap());
    assert_eq!(r.variants, steps * steps);
    assert!(
        r.metrics[0]
            .iter()
            .all(|m| m.a_w.is_finite() && m.a_w > 0.0),
        "every variant has its weighted comfort"
    );
    assert!(!r.fronts[0].is_empty());
    peak
}

#[test]
fn optimize_peak_heap_does_not_grow_with_the_variants() {
    let dir = tempfile::tempdir().unwrap();
    // once first: lazily built state (thread pools, FFT plans) is not counted
    peak_of(4, &dir.path().join("warm"));
    let small = peak_of(8, &dir.path().join("small"));
    let big = peak_of(16, &dir.path().join("big"));
    eprintln!(
        "peak heap: {:.2} MB for 64 variants, {:.2} MB for 256",
        small as f64 / 1e6,
        big as f64 / 1e6
    );
    // 4x the variants: what grows is each variant's metrics and table row, not its
    // accumulator (with every variant's accumulator kept, it was about 4x)
    assert!(
        big < small * 3 / 2,
        "peak heap {big} B for 256 variants against {small} B for 64"
    );
}
