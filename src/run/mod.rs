//! Running a sweep file: expand the variants, integrate them in batches, reduce each to its
//! metrics as it finishes, write the run directory.

pub mod figures;
pub mod results;
pub mod validation;
pub mod writer;

pub use results::VariantMetrics;

use crate::engine::{CpuEngine, Engine, Job};
use crate::error::Result;
use crate::model::Response;
use crate::sweep::{Plan, SweepFile};
use rayon::prelude::*;
use std::path::{Path, PathBuf};
use std::time::Instant;

/// How to run.
#[derive(Debug, Clone)]
pub struct RunOptions {
    /// Output directory (overrides the file's `output`).
    pub out: Option<PathBuf>,
    /// No progress lines.
    pub quiet: bool,
    /// Variants integrated per batch (memory is proportional to it).
    pub batch_size: usize,
}

impl Default for RunOptions {
    fn default() -> Self {
        Self {
            out: None,
            quiet: false,
            batch_size: 4096,
        }
    }
}

/// A finished run.
#[derive(Debug, Clone)]
pub struct RunSummary {
    /// Where it was written.
    pub out_dir: PathBuf,
    /// Variants run.
    pub variants: usize,
    /// Variants that diverged.
    pub diverged: usize,
    /// RK4 steps over all variants.
    pub variant_steps: u64,
    /// Integration wall time (s).
    pub integrate_seconds: f64,
    /// Whole run wall time (s).
    pub total_seconds: f64,
    /// Agreement with the analytic FRF, when the model is linear.
    pub validation: Option<validation::Validation>,
}

/// The sweep's results in memory.
#[derive(Debug, Clone)]
pub struct SweepResults {
    /// Reported responses.
    pub responses: Vec<Response>,
    /// One per variant, in index order.
    pub variants: Vec<VariantMetrics>,
    /// Histogram bin edges (m), when histograms were taken.
    pub histogram_edges: Option<Vec<f64>>,
    /// Engine name.
    pub engine: String,
    /// Integration wall time (s).
    pub integrate_seconds: f64,
    /// The plans the variants ran (index order).
    pub plans: Vec<Plan>,
}

/// Output directory of a run: `--out`, else the file's `output`, else `out/<name>`.
pub fn out_dir(file: &SweepFile, opts: &RunOptions) -> PathBuf {
    opts.out
        .clone()
        .or_else(|| file.spec.output.as_ref().map(PathBuf::from))
        .unwrap_or_else(|| Path::new("out").join(&file.spec.name))
}

/// Builds every variant's plan (checked), in index order.
pub fn plans(file: &SweepFile) -> Result<Vec<Plan>> {
    (0..file.len())
        .into_par_iter()
        .map(|i| file.plan(i))
        .collect()
}

/// Replaces random-road inputs by tables on the half-step grid, one table per distinct road
/// shared by every variant that drives it (a 300-harmonic road costs 600 `sin_cos` per step
/// evaluated directly).
pub fn tabulate_roads(plans: &mut [Plan]) {
    use crate::excitation::{Excitation, RandomRoad, SampledRoad};
    use std::sync::Arc;
    let mut cache: Vec<(RandomRoad, f64, u64, Arc<SampledRoad>)> = Vec::new();
    for p in plans.iter_mut() {
        if let Excitation::Random(r) = &p.excitation {
            let found = cache
                .iter()
                .find(|(c, dt, n, _)| c == r && *dt == p.dt && *n == p.steps)
                .map(|e| e.3.clone());
            let table = found.unwrap_or_else(|| {
                let t = Arc::new(r.tabulate(0.5 * p.dt, 2 * p.steps as usize + 1));
                cache.push((r.clone(), p.dt, p.steps, t.clone()));
                t
            });
            p.excitation = Excitation::Sampled(table);
        }
    }
}

/// Integrates every variant of `file` on the CPU engine of the file's precision.
pub fn simulate(file: &SweepFile, opts: &RunOptions) -> Result<SweepResults> {
    let engine = CpuEngine::new(file.spec.integration.precision);
    simulate_on(&engine, file, opts)
}

/// Integrates every variant of `file` on `engine`, batch by batch.
pub fn simulate_on(
    engine: &dyn Engine,
    file: &SweepFile,
    opts: &RunOptions,
) -> Result<SweepResults> {
    let mut plans = plans(file)?;
    tabulate_roads(&mut plans);
    let responses = plans[0].responses.clone();
    let band = plans[0]
        .spectral
        .as_ref()
        .map(|s| s.band)
        .unwrap_or((0.0, 0.0));
    let record: std::collections::HashSet<usize> =
        file.spec.outputs.record.iter().copied().collect();
    let mut variants = Vec::with_capacity(plans.len());
    let start = Instant::now();
    let batch = opts.batch_size.max(1);
    for (b, chunk) in plans.chunks(batch).enumerate() {
        let base = b * batch;
        let jobs: Vec<Job> = chunk
            .iter()
            .enumerate()
            .map(|(k, p)| p.job(record.contains(&(base + k))))
            .collect::<Result<_>>()?;
        let out: Vec<VariantMetrics> = engine
            .run(&jobs)?
            .into_par_iter()
            .map(|r| VariantMetrics::from_result(r, &responses, band))
            .collect();
        variants.extend(out);
        if !opts.quiet {
            let el = start.elapsed().as_secs_f64();
            eprintln!(
                "{}: {}/{} variants, {:.1} s",
                file.spec.name,
                variants.len(),
                plans.len(),
                el
            );
        }
    }
    let histogram_edges = plans[0]
        .histogram
        .map(|(n, lo, hi)| crate::observe::Histogram::new(n, lo, hi).edges());
    Ok(SweepResults {
        responses,
        variants,
        histogram_edges,
        engine: engine.name(),
        integrate_seconds: start.elapsed().as_secs_f64(),
        plans,
    })
}

/// Runs a sweep file and writes its run directory.
pub fn run(file: &SweepFile, opts: &RunOptions) -> Result<RunSummary> {
    let t0 = Instant::now();
    let dir = out_dir(file, opts);
    writer::prepare(&dir)?;
    let started = std::time::SystemTime::now();
    let res = simulate(file, opts)?;
    let summary = RunSummary {
        out_dir: dir.clone(),
        variants: res.variants.len(),
        diverged: res
            .variants
            .iter()
            .filter(|v| !v.diverged_at.is_nan())
            .count(),
        variant_steps: res.variants.iter().map(|v| v.steps).sum(),
        integrate_seconds: res.integrate_seconds,
        total_seconds: 0.0,
        validation: validation::against_analytic(&res.plans, &res, file.spec.outputs.compare_band),
    };
    writer::write(&dir, file, &res, summary.validation.as_ref(), started, t0)?;
    Ok(RunSummary {
        total_seconds: t0.elapsed().as_secs_f64(),
        ..summary
    })
}

/// Estimated peak memory (bytes) of running `plans` in batches of `batch`: the plans and
/// results of every variant (kept for the output arrays), plus the observers of one batch and
/// the recorded histories.
pub fn memory_estimate(file: &SweepFile, plans: &[Plan], batch: usize) -> usize {
    let responses = plans[0].responses.len();
    let per_result = std::mem::size_of::<VariantMetrics>() + responses * (16 + 3 * 8);
    let per_plan = std::mem::size_of::<Plan>() + 512;
    let harmonic = plans[0].harmonic.map(|(_, k)| {
        let n = 2 * k + 1;
        (n * n + 10 * n) * 8
    });
    let hist = plans[0].histogram.map(|(b, _, _)| b * 8).unwrap_or(0);
    let per_observer = 1024 + harmonic.unwrap_or(0) + hist;
    let recorded: usize = file
        .spec
        .outputs
        .record
        .iter()
        .filter_map(|&i| plans.get(i))
        .map(|p| {
            (p.steps / p.decimation as u64) as usize
                * std::mem::size_of::<crate::model::ResponseSample>()
        })
        .sum();
    plans.len() * (per_result + per_plan + hist) + batch.min(plans.len()) * per_observer + recorded
}
