//! Running a sweep file: expand the variants, integrate them in batches, reduce each to its
//! metrics as it finishes, write the run directory.

mod arrays;
pub mod bla;
pub mod calibrate;
pub mod error_bands;
pub mod figures;
pub mod launch;
pub mod names;
pub mod progress;
pub mod results;
pub mod rundir;
pub mod store;
pub mod summary;
pub mod validation;
pub mod writer;

pub use results::VariantMetrics;

use crate::engine::{Engine, Job};
use crate::error::{Error, Result};
use crate::model::Response;
use crate::sweep::{Plan, SweepFile};
use rayon::prelude::*;
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicBool, Ordering};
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
    /// Continue a run directory from its last finished batch.
    pub resume: bool,
    /// Run only shard `I` of `N`: variants `[I·V/N, (I+1)·V/N)` ([`store::shard_range`]).
    pub shard: (usize, usize),
    /// Replace an earlier run in the output directory (only the files frfsweep wrote are
    /// removed); without it such a directory is refused unless `resume`.
    pub overwrite: bool,
}

impl Default for RunOptions {
    fn default() -> Self {
        Self {
            out: None,
            quiet: false,
            batch_size: crate::engine::DEFAULT_BATCH,
            resume: false,
            shard: (0, 1),
            overwrite: false,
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
    /// Integration wall time (s) of every batch of the run, over every invocation (a resumed
    /// run) and every shard (a merged one).
    pub integrate_seconds: f64,
    /// RK4 steps integrated by this invocation (0 when it only assembled).
    pub variant_steps_this_invocation: u64,
    /// Integration wall time of this invocation (s).
    pub integrate_seconds_this_invocation: f64,
    /// Batches recomputed because their file failed verification.
    pub recomputed: Vec<PathBuf>,
    /// This invocation's wall time (s).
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

/// Replaces harmonic-sum roads (ISO 8608, multisine) by tables on the half-step grid, one table per distinct road
/// shared by every variant that drives it (a 300-harmonic road costs 600 `sin_cos` per step
/// evaluated directly).
pub fn tabulate_roads(plans: &mut [Plan], roads: &mut RoadCache) {
    use crate::excitation::Excitation;
    use std::sync::Arc;
    let cache = &mut roads.roads;
    for p in plans.iter_mut() {
        if let Some(r) = p.excitation.harmonic_sum() {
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

/// Integrates every variant of `file` on the CPU engine of the file's precision
/// ([`crate::select::cpu`]).
pub fn simulate(file: &SweepFile, opts: &RunOptions) -> Result<SweepResults> {
    let engine = crate::select::cpu(file.spec.integration.precision)?;
    simulate_on(engine.as_ref(), file, opts)
}

/// Integrates every variant of `file` on `engine`, batch by batch, keeping the results in
/// memory (for studies and tests; [`run_on`] writes a run directory instead).
pub fn simulate_on(
    engine: &dyn Engine,
    file: &SweepFile,
    opts: &RunOptions,
) -> Result<SweepResults> {
    let plans = plans(file)?;
    announce(&plans);
    simulate_planned(engine, file, opts, plans)
}

/// Tells the progress hook ([`crate::engine::progress`]) about the work of `plans`.
pub fn announce(plans: &[Plan]) {
    crate::engine::progress::expect(plans.len() as u64, plans.iter().map(|p| p.steps).sum());
}

/// [`simulate_on`] with the file's plans built (and announced, [`announce`]) by the caller.
pub fn simulate_planned(
    engine: &dyn Engine,
    file: &SweepFile,
    opts: &RunOptions,
    plans: Vec<Plan>,
) -> Result<SweepResults> {
    let mut variants = Vec::with_capacity(file.len());
    let start = Instant::now();
    each_batch(engine, file, opts.batch_size, |_, v| {
        variants.extend(v);
        Ok(())
    })?;
    let integrate_seconds = start.elapsed().as_secs_f64();
    Ok(SweepResults {
        responses: plans[0].responses.clone(),
        histogram_edges: plans[0]
            .histogram
            .map(|(n, lo, hi)| crate::observe::Histogram::new(n, lo, hi).edges()),
        engine: engine.name(),
        integrate_seconds,
        variants,
        plans,
    })
}

/// [`simulate`] for callers that keep less than every variant's results: integrates the
/// variants of `file` on the CPU engine `batch` at a time and hands each batch's results (with
/// the index of its first variant) to `each` before the next batch starts. Memory holds one
/// batch's observers and results (a Welch accumulator is a few segments per channel), plus
/// what `each` keeps; it does not grow with the number of variants or the simulated seconds.
/// The whole file's work is announced to the progress hook first.
pub fn simulate_batches(
    file: &SweepFile,
    batch: usize,
    each: impl FnMut(usize, Vec<VariantMetrics>) -> Result<()>,
) -> Result<()> {
    let engine = crate::select::cpu(file.spec.integration.precision)?;
    let steps: Vec<u64> = (0..file.len())
        .into_par_iter()
        .map(|i| file.plan(i).map(|p| p.steps))
        .collect::<Result<_>>()?;
    crate::engine::progress::expect(file.len() as u64, steps.iter().sum());
    each_batch(engine.as_ref(), file, batch, each)
}

/// Integrates the variants of `file` on `engine` `batch` at a time (roads shared through one
/// cache), handing each batch's results and the index of its first variant to `each` before
/// the next batch starts: the loop of [`simulate_planned`] and [`simulate_batches`].
fn each_batch(
    engine: &dyn Engine,
    file: &SweepFile,
    batch: usize,
    mut each: impl FnMut(usize, Vec<VariantMetrics>) -> Result<()>,
) -> Result<()> {
    let record: std::collections::HashSet<usize> =
        file.spec.outputs.record.iter().copied().collect();
    let mut roads = RoadCache::default();
    let batch = batch.max(1);
    for lo in (0..file.len()).step_by(batch) {
        let hi = (lo + batch).min(file.len());
        each(
            lo,
            integrate(engine, file, lo..hi, &record, &mut roads, false)?,
        )?;
    }
    Ok(())
}

/// Set by [`request_stop`]: the runner finishes the batch in flight, records it, and stops.
/// ([`request_abandon`] stops the batch in flight too.)
static STOP: AtomicBool = AtomicBool::new(false);

/// Asks a running sweep to stop after the batch in flight (what Ctrl-C does).
pub fn request_stop() {
    STOP.store(true, Ordering::SeqCst);
}

/// Asks a running sweep to stop now: the batch in flight is abandoned at the engines' next
/// progress point and not written; finished batches are kept, so `--resume` continues (what a
/// second Ctrl-C, or Ctrl-C in Python, does).
pub fn request_abandon() {
    request_stop();
    crate::engine::progress::abandon();
}

/// The row layout and Welch band frequencies of a file's variants.
pub fn layout(file: &SweepFile) -> Result<(store::Layout, Vec<f64>)> {
    let p = file.plan(0)?;
    let freqs: Vec<f64> = match &p.spectral {
        Some(s) => {
            let all = s.options.frequencies();
            s.keep(&all).into_iter().map(|i| all[i]).collect()
        }
        None => vec![],
    };
    Ok((
        store::Layout {
            responses: p.responses.len(),
            harmonic: p.harmonic.is_some(),
            bins: p.histogram.map(|h| h.0).unwrap_or(0),
            freqs: freqs.len(),
        },
        freqs,
    ))
}

/// Runs a sweep file on the CPU engine of its precision ([`crate::select::cpu`]) and
/// writes its run directory.
pub fn run(file: &SweepFile, opts: &RunOptions) -> Result<RunSummary> {
    let engine = crate::select::cpu(file.spec.integration.precision)?;
    run_on(engine.as_ref(), file, opts)
}

/// What one invocation computed: its share of a run's compute.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct Invocation {
    /// Batches computed.
    pub batches: usize,
    /// RK4 steps integrated.
    pub variant_steps: u64,
    /// Integration wall time (s).
    pub integrate_seconds: f64,
    /// Variants per batch.
    pub batch_size: usize,
    /// Seconds the device spent in the integration kernel, where the engine measures it
    /// ([`Engine::device_seconds`]: GPU timestamp queries).
    pub kernel_seconds: Option<f64>,
}

/// Runs a sweep file on `engine`: batch by batch, each finished batch written atomically and
/// recorded with its engine, precision and checksum (so `--resume` continues after a kill and
/// `--shard I/N` runs a share of the variants), then the run directory assembled from the
/// batch files. The directory is locked ([`rundir::lock`]) for the whole run.
pub fn run_on(engine: &dyn Engine, file: &SweepFile, opts: &RunOptions) -> Result<RunSummary> {
    run_on_observed(engine, file, opts, &mut |_, _| {})
}

/// [`run_on`], calling `on_batch(done, total)` (variants) after each finished batch and once
/// before the first: how the Python package reports progress and notices Ctrl-C (it calls
/// [`request_stop`]).
pub fn run_on_observed(
    engine: &dyn Engine,
    file: &SweepFile,
    opts: &RunOptions,
    on_batch: &mut dyn FnMut(usize, usize),
) -> Result<RunSummary> {
    let t0 = Instant::now();
    let started = std::time::SystemTime::now();
    let dir = out_dir(file, opts);
    let (layout, freqs) = layout(file)?;
    let (shard, of) = opts.shard;
    if of == 0 || shard >= of {
        return Err(Error::Other(format!(
            "--shard {shard}/{of}: need 0 <= I < N"
        )));
    }
    let _lock = rundir::lock(&dir)?;
    let fresh = store::Progress::new(
        file.spec_hash(),
        file.len(),
        opts.batch_size,
        opts.shard,
        layout,
    );
    let file_precision = match file.spec.integration.precision {
        crate::engine::Precision::F64 => "f64",
        crate::engine::Precision::F32 => "f32",
    };
    let (mut progress, recomputed) =
        resume_or_claim(&dir, fresh, opts, &engine.name(), file_precision, &freqs)?;
    let todo = progress.todo();
    if !todo.is_empty() {
        // The directory changes: it must not look complete until it is assembled again.
        let m = dir.join("manifest.json");
        if m.exists() {
            std::fs::remove_file(&m).map_err(|e| Error::io(&m, e))?;
        }
    }
    store::write_progress(&dir, &progress)?;
    let total_variants = progress.len();
    let mut done_variants = total_variants - todo.iter().map(|r| r.len()).sum::<usize>();
    let mut bar = progress::Bar::new(&file.spec.name, total_variants, done_variants, opts.quiet);
    let record: std::collections::HashSet<usize> =
        file.spec.outputs.record.iter().copied().collect();
    let mut roads = RoadCache::default();
    let mut this = Invocation {
        batch_size: opts.batch_size,
        ..Default::default()
    };
    let device_at_start = engine.device_seconds();
    STOP.store(false, Ordering::SeqCst);
    crate::engine::progress::clear_abandon();
    on_batch(done_variants, total_variants);
    for (k, range) in todo.iter().enumerate() {
        let interrupted = |progress: &store::Progress| Error::Interrupted {
            dir: dir.clone(),
            done: progress.finished.len(),
            total: progress.finished.len() + todo.len() - k,
        };
        if STOP.load(Ordering::SeqCst) {
            bar.finish();
            return Err(interrupted(&progress));
        }
        let t = Instant::now();
        bar.begin_batch(done_variants);
        let metrics = match run_batch(engine, file, range.clone(), &record, &mut roads) {
            Err(Error::Abandoned) => {
                bar.finish();
                return Err(interrupted(&progress));
            }
            other => other?,
        };
        let seconds = t.elapsed().as_secs_f64();
        // After the batch: an engine that falls back says so in its name from then on.
        let name = engine.name();
        let precision = rundir::precision_of(&name, file_precision);
        let steps = record_batch(
            &dir,
            range,
            &metrics,
            (name, precision),
            seconds,
            &mut progress,
        )?;
        this.batches += 1;
        this.variant_steps += steps;
        this.integrate_seconds += seconds;
        this.kernel_seconds = engine
            .device_seconds()
            .zip(device_at_start)
            .map(|(now, start)| now - start);
        done_variants += metrics.len();
        on_batch(done_variants, total_variants);
        bar.batch(
            done_variants,
            steps as f64 * file.spec.integration.dt,
            this.variant_steps,
            this.integrate_seconds,
        );
    }
    bar.finish();
    if of > 1 {
        writer::write_shard_manifest(&dir, file, &progress, this, started)?;
        let (seconds, steps) = progress.compute();
        return Ok(RunSummary {
            out_dir: dir,
            variants: total_variants,
            diverged: 0,
            variant_steps: steps,
            integrate_seconds: seconds,
            variant_steps_this_invocation: this.variant_steps,
            integrate_seconds_this_invocation: this.integrate_seconds,
            recomputed,
            total_seconds: t0.elapsed().as_secs_f64(),
            validation: None,
        });
    }
    let s = assemble(&dir, file, &progress, &freqs, this, started, t0)?;
    Ok(RunSummary { recomputed, ..s })
}

/// The progress to continue from: with `--resume`, the directory's (refused when it was
/// started otherwise or on another engine; batches whose files fail verification dropped and
/// their paths returned); else `fresh`, after claiming the directory.
fn resume_or_claim(
    dir: &Path,
    fresh: store::Progress,
    opts: &RunOptions,
    engine_now: &str,
    file_precision: &str,
    freqs: &[f64],
) -> Result<(store::Progress, Vec<PathBuf>)> {
    let precision_now = rundir::precision_of(engine_now, file_precision);
    let mut recomputed = vec![];
    let progress = match (opts.resume, store::read_progress(dir)?) {
        (true, Some(p)) => {
            let same = p.spec_hash == fresh.spec_hash
                && p.variants == fresh.variants
                && p.batch_size == fresh.batch_size
                && p.shard == fresh.shard
                && p.range == fresh.range
                && p.layout == fresh.layout;
            if !same {
                return Err(Error::Other(format!(
                    "{}: cannot resume: it was started with another sweep file (or table file), batch size or shard (spec {} batch {} shard {}/{}, now spec {} batch {} shard {}/{})",
                    dir.display(), p.spec_hash, p.batch_size, p.shard.0, p.shard.1,
                    fresh.spec_hash, fresh.batch_size, fresh.shard.0, fresh.shard.1
                )));
            }
            for b in &p.finished {
                rundir::check_engines(
                    &format!("{}: cannot resume on {engine_now}", dir.display()),
                    (&b.engine, &b.precision),
                    (engine_now, &precision_now),
                    "resume it",
                )?;
            }
            let mut p = p;
            let mut good = vec![];
            for b in std::mem::take(&mut p.finished) {
                match store::read_batch(dir, &b, &p.layout, freqs) {
                    Ok(_) => good.push(b),
                    Err(e) => {
                        if !opts.quiet {
                            eprintln!("{e}; recomputing variants {}..{}", b.start, b.end);
                        }
                        recomputed.push(store::batch_path(dir, b.start));
                    }
                }
            }
            p.finished = good;
            p
        }
        (resume, _) => {
            if resume && !opts.quiet {
                eprintln!("{}: nothing to resume, starting afresh", dir.display());
            }
            rundir::claim(dir, opts.overwrite, opts.quiet)?;
            fresh
        }
    };
    Ok((progress, recomputed))
}

/// Writes a finished batch (its recorded histories and its batch file) and records it, with
/// its engine and precision, in the progress file. Returns its RK4 steps.
fn record_batch(
    dir: &Path,
    range: &std::ops::Range<usize>,
    metrics: &[VariantMetrics],
    (engine, precision): (String, String),
    seconds: f64,
    progress: &mut store::Progress,
) -> Result<u64> {
    for (k, v) in metrics.iter().enumerate() {
        if let Some(h) = &v.history {
            writer::write_history(dir, range.start + k, h)?;
        }
    }
    let (bytes, crc32) = store::write_batch(dir, range.start, &progress.layout, metrics)?;
    let steps: u64 = metrics.iter().map(|v| v.steps).sum();
    progress.finished.push(store::BatchRecord {
        start: range.start,
        end: range.end,
        precision,
        engine,
        bytes,
        crc32,
        seconds,
        variant_steps: steps,
    });
    store::write_progress(dir, progress)?;
    Ok(steps)
}

/// Builds the run directory from the batch files of `progress` (every variant covered by a
/// verified batch); `this` is what the calling invocation computed.
pub fn assemble(
    dir: &Path,
    file: &SweepFile,
    progress: &store::Progress,
    freqs: &[f64],
    this: Invocation,
    started: std::time::SystemTime,
    t0: Instant,
) -> Result<RunSummary> {
    if !progress.complete() || progress.range != (0, progress.variants) {
        return Err(Error::Other(format!(
            "{}: the finished batches do not cover variants 0..{} exactly",
            dir.display(),
            progress.variants
        )));
    }
    let batches = progress.sorted();
    let mut variants = Vec::with_capacity(progress.variants);
    for b in &batches {
        variants.extend(store::read_batch(dir, b, &progress.layout, freqs)?);
    }
    let plans = plans(file)?;
    let mut engines: Vec<String> = vec![];
    for b in &batches {
        if !engines.contains(&b.engine) {
            engines.push(b.engine.clone());
        }
    }
    let (integrate_seconds, _) = progress.compute();
    let res = SweepResults {
        responses: plans[0].responses.clone(),
        histogram_edges: plans[0]
            .histogram
            .map(|(n, lo, hi)| crate::observe::Histogram::new(n, lo, hi).edges()),
        engine: engines.join(", "),
        integrate_seconds,
        variants,
        plans,
    };
    let summary = RunSummary {
        out_dir: dir.to_path_buf(),
        variants: res.variants.len(),
        diverged: res
            .variants
            .iter()
            .filter(|v| !v.diverged_at.is_nan())
            .count(),
        variant_steps: res.variants.iter().map(|v| v.steps).sum(),
        integrate_seconds,
        variant_steps_this_invocation: this.variant_steps,
        integrate_seconds_this_invocation: this.integrate_seconds,
        recomputed: vec![],
        total_seconds: 0.0,
        validation: validation::against_analytic(&res.plans, &res, file.spec.outputs.compare_band),
    };
    if summary.variants > 0 && summary.diverged == summary.variants {
        return Err(all_diverged(file, &res));
    }
    writer::write(
        dir,
        file,
        &res,
        summary.validation.as_ref(),
        &writer::Accounting {
            batches: &batches,
            this,
        },
        started,
        t0,
    )?;
    Ok(RunSummary {
        total_seconds: t0.elapsed().as_secs_f64(),
        ..summary
    })
}

/// The error of a run whose every variant diverged (the figures would have nothing to draw).
fn all_diverged(file: &SweepFile, res: &SweepResults) -> Error {
    let at = res.variants.iter().map(|v| v.diverged_at);
    Error::AllDiverged {
        file: file.source.name.clone(),
        line: crate::sweep::locate::line_of(&file.source.text, "integration.dt"),
        variants: res.variants.len(),
        first: at.clone().fold(f64::INFINITY, f64::min),
        last: at.fold(f64::NEG_INFINITY, f64::max),
        dt: res.plans[0].dt,
        limit: res.plans[0].solved.stiffest.dt_limit,
    }
}

/// Tabulated random roads, shared across variants and batches.
#[derive(Default)]
pub struct RoadCache {
    roads: Vec<(
        crate::excitation::HarmonicSum,
        f64,
        u64,
        std::sync::Arc<crate::excitation::SampledRoad>,
    )>,
}

/// Integrates variants `range` of `file` and reduces them to their metrics (announcing the
/// batch to the progress hook, [`crate::engine::progress::expect`]).
pub fn run_batch(
    engine: &dyn Engine,
    file: &SweepFile,
    range: std::ops::Range<usize>,
    record: &std::collections::HashSet<usize>,
    roads: &mut RoadCache,
) -> Result<Vec<VariantMetrics>> {
    integrate(engine, file, range, record, roads, true)
}

fn integrate(
    engine: &dyn Engine,
    file: &SweepFile,
    range: std::ops::Range<usize>,
    record: &std::collections::HashSet<usize>,
    roads: &mut RoadCache,
    announce_batch: bool,
) -> Result<Vec<VariantMetrics>> {
    let mut plans: Vec<Plan> = range
        .clone()
        .into_par_iter()
        .map(|i| file.plan(i))
        .collect::<Result<_>>()?;
    if announce_batch {
        announce(&plans);
    }
    if engine.tabulated_roads() {
        tabulate_roads(&mut plans, roads);
    }
    let responses = plans[0].responses.clone();
    let keep = plans[0]
        .spectral
        .as_ref()
        .map(|s| s.keep(&s.options.frequencies()))
        .unwrap_or_default();
    let jobs: Vec<Job> = plans
        .iter()
        .zip(range)
        .map(|(p, i)| p.job(record.contains(&i)))
        .collect::<Result<_>>()?;
    let results = engine.run(&jobs);
    // an abandoned batch's results are partial (the engines stop early): never use them
    if crate::engine::progress::abandoning() {
        return Err(Error::Abandoned);
    }
    Ok(results?
        .into_par_iter()
        .map(|r| VariantMetrics::from_result(r, &responses, &keep))
        .collect())
}

/// Estimated peak memory (bytes) of running `plans` in batches of `batch`. Integration holds
/// one batch: its plans, jobs and observers (a Welch accumulator is a few segments per channel),
/// plus recorded histories. Assembling the run directory holds every variant's row (the output
/// arrays themselves, 8 bytes a value) and plan. Neither depends on the simulated duration.
pub fn memory_estimate(file: &SweepFile, plans: &[Plan], batch: usize) -> usize {
    let (layout, _) = match layout(file) {
        Ok(l) => l,
        Err(_) => return 0,
    };
    let per_plan = std::mem::size_of::<Plan>() + 1024;
    let harmonic = plans[0].harmonic.map(|(_, k)| {
        let n = 2 * k + 1;
        (n * n + 10 * n) * 8
    });
    let welch = plans[0]
        .spectral
        .as_ref()
        .map(|s| {
            (layout.responses + 1) * (3 * s.options.nperseg + 4 * s.options.n_freqs()) * 8
                + layout.responses * s.options.n_freqs() * 32
        })
        .unwrap_or(0);
    let per_observer = 2048 + harmonic.unwrap_or(0) + layout.bins * 8 + welch;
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
    let integrate =
        batch.min(plans.len()) * (per_plan + per_observer + layout.width() * 8) + recorded;
    let assemble =
        plans.len() * (per_plan + layout.width() * 16 + std::mem::size_of::<VariantMetrics>());
    integrate.max(assemble)
}
