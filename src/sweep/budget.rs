//! Sizes, limits and the cost of a sweep, computed without building every variant's plan.
//!
//! Every size a sweep implies (variants, RK4 steps, output samples, harmonics, histogram bins,
//! Welch segments, bytes) is computed in checked or 128-bit arithmetic, so a hostile file gets
//! an error naming its field instead of a wrapped count, a failed allocation or a run that never
//! ends. Two kinds of limit:
//!
//! - **hard** limits (the `MAX_*` constants below, applied while a file is parsed and each plan
//!   is built): what the engine cannot represent or that is certainly a mistake; never
//!   overridable;
//! - **soft** limits ([`Estimate::refuse`]): more memory than the machine has, more RK4 steps in
//!   all than [`MAX_TOTAL_STEPS`]; `check` and `run` refuse them unless given `--allow-large`.
//!
//! The estimate is exact for up to [`EXACT_VARIANTS`] variants (every plan is built and checked,
//! only its step count kept); above that it builds the plans of the grid's corners (the axes
//! increase strictly, so with step counts monotonic in each parameter, as they are, the corners
//! hold the shortest and longest variants) and of [`RANDOM_VARIANTS`] variants drawn at random,
//! and extrapolates the total from their mean.

use super::{Plan, SweepFile};
use crate::error::{Error, Result};
use rayon::prelude::*;

/// Most values one axis may hold (8 MB of f64: the values are materialised; a grid of 10^9
/// variants is three axes of 1000).
pub const MAX_AXIS_VALUES: u64 = 1_000_000;
/// Most harmonics a stepped-sine fit takes (`excitation.harmonics`); the fit costs
/// `(2K + 1)²` operations per sample and `8 (2K + 1)²` bytes per variant.
pub const MAX_HARMONICS: usize = 100;
/// Most bins of the deflection histogram (`outputs.histogram.bins`).
pub const MAX_HISTOGRAM_BINS: usize = 1_000_000;
/// Most harmonics synthesising an ISO 8608 road (`excitation.road_harmonics`).
pub const MAX_ROAD_HARMONICS: usize = 100_000;
/// Longest Welch FFT (`spectral.nfft`, samples).
pub const MAX_NFFT: usize = 1 << 26;
/// Most RK4 steps of one variant: step indices and times stay exact in f64 below 2^53.
pub const MAX_STEPS_PER_VARIANT: u64 = 1 << 53;
/// Most RK4 steps of a whole sweep without `--allow-large` (about six days at 2e8
/// variant-steps/s, the README's two-core figure).
pub const MAX_TOTAL_STEPS: f64 = 1e14;
/// Variants up to which the estimate builds and checks every plan.
pub const EXACT_VARIANTS: usize = 1 << 14;
/// Variants drawn at random (besides the grid's corners) above [`EXACT_VARIANTS`].
pub const RANDOM_VARIANTS: usize = 256;
/// Corners of the grid whose plans are built, at most.
pub const MAX_CORNERS: usize = 1024;
/// Throughput assumed for the time estimate (variant-steps/s per thread): the nonlinear bench
/// map runs at about 1e8 per core (`BENCHMARKS.md`).
pub const ASSUMED_STEPS_PER_THREAD: f64 = 1.0e8;

/// What a sweep will take.
#[derive(Debug, Clone, PartialEq)]
pub struct Estimate {
    /// Number of variants.
    pub variants: u64,
    /// Fewest RK4 steps of a variant.
    pub steps_min: u64,
    /// Most RK4 steps of a variant.
    pub steps_max: u64,
    /// RK4 steps of the whole sweep (exact when [`Estimate::exact`]).
    pub steps_total: f64,
    /// Whether every plan was built (else the figures are extrapolated from a sample).
    pub exact: bool,
    /// Plans built for the estimate.
    pub plans_built: usize,
    /// Variants per batch.
    pub batch: usize,
    /// Peak memory while integrating one batch (bytes).
    pub integrate_bytes: u128,
    /// Peak memory while assembling the run directory (bytes).
    pub assemble_bytes: u128,
    /// The field that dominates the peak memory, for messages.
    pub memory_field: &'static str,
    /// Why that field costs what it does.
    pub memory_reason: String,
    /// Estimated integration time (s) on `threads` threads.
    pub seconds: f64,
    /// Threads assumed.
    pub threads: usize,
}

/// What a run may take before it is refused.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Limits {
    /// Bytes available (`None`: unknown, not checked).
    pub memory: Option<u64>,
    /// Most RK4 steps in all.
    pub total_steps: f64,
    /// `--allow-large`: report the soft limits but do not refuse.
    pub allow_large: bool,
}

impl Limits {
    /// This machine's available memory and the default step limit.
    pub fn here(allow_large: bool) -> Self {
        Self {
            memory: available_memory(),
            total_steps: MAX_TOTAL_STEPS,
            allow_large,
        }
    }
}

impl Estimate {
    /// Peak memory (bytes).
    pub fn memory(&self) -> u128 {
        self.integrate_bytes.max(self.assemble_bytes)
    }

    /// The soft limits this sweep exceeds, as errors naming the field (empty: it fits).
    pub fn exceeded(&self, file: &SweepFile, limits: &Limits) -> Vec<Error> {
        let mut out = Vec::new();
        let src = &file.source;
        if let Some(avail) = limits.memory {
            if self.memory() > avail as u128 {
                out.push(src.invalid(
                    self.memory_field,
                    format!(
                        "the run needs about {} of memory ({}), more than the {} available; {}, or pass --allow-large to run anyway",
                        bytes(self.memory()),
                        self.memory_reason,
                        bytes(avail as u128),
                        if self.memory_field == "axis" {
                            "use fewer variants or split the sweep into files"
                        } else {
                            "lower it or use a smaller --batch-size"
                        }
                    ),
                ));
            }
        }
        if self.steps_total > limits.total_steps {
            out.push(src.invalid(
                "integration.dt",
                format!(
                    "{:.3e} RK4 steps in all ({} variants, {:.3e} to {:.3e} steps each: the excitation's duration over dt) exceed the limit of {:.0e} (about {} at {:.0e} variant-steps/s on {} threads); check dt and the excitation, or pass --allow-large to run anyway",
                    self.steps_total,
                    self.variants,
                    self.steps_min as f64,
                    self.steps_max as f64,
                    limits.total_steps,
                    duration(self.seconds),
                    ASSUMED_STEPS_PER_THREAD * self.threads as f64,
                    self.threads
                ),
            ));
        }
        out
    }

    /// `Err` with the first soft limit exceeded, unless `limits.allow_large`.
    pub fn refuse(&self, file: &SweepFile, limits: &Limits) -> Result<()> {
        if limits.allow_large {
            return Ok(());
        }
        match self.exceeded(file, limits).into_iter().next() {
            Some(e) => Err(e),
            None => Ok(()),
        }
    }
}

/// Bytes available to this process: the smaller of `MemAvailable` and the cgroup's limit
/// (Linux); `None` elsewhere.
pub fn available_memory() -> Option<u64> {
    let meminfo = std::fs::read_to_string("/proc/meminfo").ok()?;
    let kib = meminfo.lines().find_map(|l| {
        l.strip_prefix("MemAvailable:")?
            .trim()
            .trim_end_matches("kB")
            .trim()
            .parse::<u64>()
            .ok()
    })?;
    let mut avail = kib.saturating_mul(1024);
    if let Ok(s) = std::fs::read_to_string("/sys/fs/cgroup/memory.max") {
        if let Ok(limit) = s.trim().parse::<u64>() {
            avail = avail.min(limit);
        }
    }
    Some(avail)
}

/// `1.5 GiB`, `26.0 MiB`.
pub fn bytes(b: u128) -> String {
    let b = b as f64;
    const UNITS: [&str; 6] = ["B", "KiB", "MiB", "GiB", "TiB", "PiB"];
    let mut v = b;
    let mut u = 0;
    while v >= 1024.0 && u + 1 < UNITS.len() {
        v /= 1024.0;
        u += 1;
    }
    if u == UNITS.len() - 1 && v >= 1024.0 {
        return format!("{b:.3e} B");
    }
    format!("{v:.1} {}", UNITS[u])
}

/// `0.4 s`, `3.2 h`, `6.1 days`.
pub fn duration(s: f64) -> String {
    if !s.is_finite() {
        return "forever".into();
    }
    if s < 120.0 {
        format!("{s:.2} s")
    } else if s < 7200.0 {
        format!("{:.1} min", s / 60.0)
    } else if s < 2.0 * 86400.0 {
        format!("{:.1} h", s / 3600.0)
    } else if s < 3.0e9 {
        format!("{:.1} days", s / 86400.0)
    } else {
        format!("{:.1e} years", s / 3.156e7)
    }
}

/// The variant indices whose plans the estimate builds when it does not build them all: every
/// corner of the grid (capped at [`MAX_CORNERS`], drawn at random beyond) and
/// [`RANDOM_VARIANTS`] random variants (seeded, so the estimate is reproducible).
fn sample_indices(file: &SweepFile) -> Vec<usize> {
    use rand_chacha::rand_core::{Rng, SeedableRng};
    let shape = file.shape();
    let n = file.len();
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(0x5eed);
    let mut below = |m: usize| (rng.next_u64() % m as u64) as usize;
    // Candidates per dimension: both ends of a grid axis; for the sampled dimension, the
    // samples holding each sampled axis's smallest and largest value.
    let candidates: Vec<Vec<usize>> = (0..shape.len())
        .map(|d| {
            let mut c: Vec<usize> = Vec::new();
            for a in file.axes.iter().filter(|a| a.dim == d) {
                let (lo, hi) = a
                    .values
                    .iter()
                    .enumerate()
                    .fold((0, 0), |(lo, hi), (i, &v)| {
                        (
                            if v < a.values[lo] { i } else { lo },
                            if v > a.values[hi] { i } else { hi },
                        )
                    });
                c.push(lo);
                c.push(hi);
            }
            c.sort_unstable();
            c.dedup();
            c
        })
        .collect();
    let corners: f64 = candidates.iter().map(|c| c.len() as f64).product();
    let index = |pick: &[usize]| pick.iter().zip(&shape).fold(0, |acc, (&c, &s)| acc * s + c);
    let mut out = Vec::new();
    if corners <= MAX_CORNERS as f64 {
        let mut pick = vec![0usize; candidates.len()];
        loop {
            let coords: Vec<usize> = pick.iter().zip(&candidates).map(|(&k, c)| c[k]).collect();
            out.push(index(&coords));
            let mut d = candidates.len();
            loop {
                if d == 0 {
                    break;
                }
                d -= 1;
                pick[d] += 1;
                if pick[d] < candidates[d].len() {
                    break;
                }
                pick[d] = 0;
            }
            if pick.iter().all(|&k| k == 0) {
                break;
            }
        }
    } else {
        for _ in 0..MAX_CORNERS {
            let coords: Vec<usize> = candidates.iter().map(|c| c[below(c.len())]).collect();
            out.push(index(&coords));
        }
    }
    for _ in 0..RANDOM_VARIANTS {
        out.push(below(n));
    }
    out
}

/// Estimates what `file` takes in batches of `batch` variants on `threads` threads, checking
/// every plan it builds (so an invalid variant is an error here, before any compute).
pub fn estimate(file: &SweepFile, batch: usize, threads: usize) -> Result<Estimate> {
    let n = file.len();
    let batch = batch.max(1);
    let (steps, exact, plans_built, mean) = if n <= EXACT_VARIANTS {
        let steps: Vec<u64> = (0..n)
            .into_par_iter()
            .map(|i| file.plan(i).map(|p| p.steps))
            .collect::<Result<_>>()?;
        let total: f64 = steps.iter().map(|&s| s as f64).sum();
        (steps, true, n, total / n as f64)
    } else {
        let idx = sample_indices(file);
        let steps: Vec<u64> = idx
            .par_iter()
            .map(|&i| file.plan(i).map(|p| p.steps))
            .collect::<Result<_>>()?;
        let random = &steps[steps.len() - RANDOM_VARIANTS..];
        let mean = random.iter().map(|&s| s as f64).sum::<f64>() / random.len() as f64;
        (steps, false, idx.len(), mean)
    };
    let steps_min = steps.iter().copied().min().unwrap_or(0);
    let steps_max = steps.iter().copied().max().unwrap_or(0);
    let steps_total = if exact {
        steps.iter().map(|&s| s as f64).sum()
    } else {
        (mean * n as f64).clamp(steps_min as f64 * n as f64, steps_max as f64 * n as f64)
    };
    let p0 = file.plan(0)?;
    let threads = threads.max(1);
    let (integrate_bytes, assemble_bytes, memory_field, memory_reason) =
        memory(file, &p0, batch, steps_max)?;
    Ok(Estimate {
        variants: n as u64,
        steps_min,
        steps_max,
        steps_total,
        exact,
        plans_built,
        batch,
        integrate_bytes,
        assemble_bytes,
        memory_field,
        memory_reason,
        seconds: steps_total / (ASSUMED_STEPS_PER_THREAD * threads as f64),
        threads,
    })
}

/// Peak memory of integrating a batch and of assembling the run directory (bytes), the field
/// that dominates it and why. 128-bit arithmetic throughout (saturating: a product beyond 2^128
/// reads as more than any machine has).
fn memory(
    file: &SweepFile,
    p0: &Plan,
    batch: usize,
    steps_max: u64,
) -> Result<(u128, u128, &'static str, String)> {
    let n = file.len() as u128;
    let in_batch = (batch as u128).min(n);
    let mul = |a: u128, b: u128| a.saturating_mul(b);
    let r = p0.responses.len() as u128;
    // the excitation's own heap (a random road's harmonics; chirp segments are few)
    let road_heap = match p0.excitation.harmonic_sum() {
        Some(h) => mul(h.len() as u128, 24),
        None => 0,
    };
    let per_plan = std::mem::size_of::<Plan>() as u128 + 1024 + road_heap;
    let harmonic = p0.harmonic.map(|(_, k)| {
        let m = 2 * k as u128 + 1;
        mul(m * m + 10 * m, 8)
    });
    let bins = p0.histogram.map(|h| h.0 as u128).unwrap_or(0);
    let (welch, freqs) = match &p0.spectral {
        Some(s) => {
            let nf = s.options.n_freqs() as u128;
            let seg = s.options.nperseg as u128;
            let nfft = s.options.nfft as u128;
            (
                mul((r + 1) * (3 * seg + 2 * nfft + 4 * nf) + r * nf * 4, 8),
                nf,
            )
        }
        None => (0, 0),
    };
    // a row of a batch file / results: gains, phases, THD, peaks, RMS, histogram, spectra
    let width = 8 * r + 8 + bins + 4 * r * freqs;
    let per_observer = 2048 + harmonic.unwrap_or(0) + mul(bins, 8) + welch;
    let sample = std::mem::size_of::<crate::model::ResponseSample>() as u128;
    let mut record: Vec<usize> = file.spec.outputs.record.clone();
    record.sort_unstable();
    record.dedup();
    let recorded: u128 = if record.len() <= 64 {
        let mut sum = 0u128;
        for &i in &record {
            let p = file.plan(i)?;
            sum = sum.saturating_add(mul((p.steps / p.decimation as u64) as u128 + 1, sample));
        }
        sum
    } else {
        mul(
            record.len() as u128,
            mul((steps_max / p0.decimation as u64) as u128 + 1, sample),
        )
    };
    // tabulated random roads: z and v on the half-step grid, cached for every distinct road
    let roads: u128 = if p0.excitation.harmonic_sum().is_some() {
        let distinct: u128 = {
            let mut dims: Vec<usize> = file
                .axes
                .iter()
                .filter(|a| {
                    a.parameter.starts_with("excitation.")
                        || a.parameter.starts_with("integration.")
                })
                .map(|a| a.dim)
                .collect();
            dims.dedup();
            let shape = file.shape();
            dims.iter()
                .map(|&d| shape[d] as u128)
                .product::<u128>()
                .max(1)
        };
        mul(distinct, mul(2 * steps_max as u128 + 1, 16))
    } else {
        0
    };
    let per_variant = per_plan + per_observer + mul(width, 8);
    let integrate = mul(in_batch, per_variant)
        .saturating_add(recorded)
        .saturating_add(roads);
    let per_row = per_plan
        + mul(width, 16)
        + std::mem::size_of::<super::super::run::VariantMetrics>() as u128;
    let assemble = mul(n, per_row).saturating_add(roads);
    // name the field that dominates
    let parts: [(&'static str, u128, String); 6] = [
        (
            "axis",
            mul(n, per_row),
            format!("{n} variants, {} each to assemble the run directory", bytes(per_row)),
        ),
        (
            "excitation.harmonics",
            mul(in_batch, harmonic.unwrap_or(0)),
            format!(
                "a {}-harmonic fit holds {} per variant, {in_batch} variants a batch",
                p0.harmonic.map(|h| h.1).unwrap_or(0),
                bytes(harmonic.unwrap_or(0))
            ),
        ),
        (
            "outputs.histogram.bins",
            mul(in_batch, mul(bins, 24)),
            format!("{bins} histogram bins per variant, {in_batch} variants a batch"),
        ),
        (
            "spectral",
            mul(in_batch, welch + mul(r * freqs, 32)),
            format!(
                "Welch segments of {} samples and {freqs} frequencies per variant, {in_batch} variants a batch",
                p0.spectral.as_ref().map(|s| s.options.nperseg).unwrap_or(0)
            ),
        ),
        (
            "outputs.record",
            recorded,
            format!("{} recorded time histories of up to {} samples", record.len(), steps_max / p0.decimation.max(1) as u64 + 1),
        ),
        (
            "integration.dt",
            roads,
            format!("random-road tables of {} samples", 2 * steps_max as u128 + 1),
        ),
    ];
    let (field, _, why) = parts.into_iter().max_by_key(|p| p.1).expect("non-empty");
    Ok((integrate, assemble, field, why))
}

/// The product of the grid's dimension sizes in checked arithmetic: the number of variants, or
/// an error naming the axis where the product overflows.
pub fn checked_variants(axes: &[super::Axis], file: &super::Source) -> Result<usize> {
    let shape = super::axis::shape(axes);
    let mut total: u64 = 1;
    for (d, &n) in shape.iter().enumerate() {
        total = total
            .checked_mul(n as u64)
            .filter(|&t| t <= usize::MAX as u64)
            .ok_or_else(|| {
                let i = axes
                    .iter()
                    .find(|a| a.dim == d)
                    .map(|a| a.source)
                    .unwrap_or(0);
                file.invalid(
                    &format!("axis[{i}]"),
                    format!(
                    "the grid's size overflows: {} variants so far times {n} values is beyond 2^64",
                    total
                ),
                )
            })?;
    }
    Ok(total as usize)
}
