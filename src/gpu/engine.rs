//! [`GpuEngine`]: the [`Engine`] that integrates a batch of variants on the GPU.
//!
//! One run: pack the jobs ([`Batch`]) by the adapter's [`Policy`], split them into sub-batches
//! that fit the device's buffer and dispatch limits, and for each sub-batch dispatch the kernel
//! chunk by chunk (state and accumulators kept in storage buffers between chunks). The
//! accumulators stay on the device: each dispatch folds its partial sums into them, and the
//! host reads them once, after the last dispatch. Only variants whose samples are recorded (a
//! time history or Welch spectra) are read every chunk: their records go to one of two staging
//! buffers, and while the host streams chunk `c`'s samples into the observers, the device
//! integrates chunk `c + 1`. On a hardware GPU the dispatches after the first are sized from
//! its measured time. Pipelines (one per kernel specialisation) and buffers are created once
//! and reused by every later run of the engine.

use super::device::{AdapterSummary, GpuContext};
use super::layout::*;
use super::pack::{Batch, Schedule};
use super::phase::PhaseState;
use super::pipeline::{self, Pipeline};
use super::policy::Policy;
use super::reduce::Accumulator;
use crate::engine::{Engine, Job, VariantResult};
use crate::{Error, Result};
use rayon::prelude::*;
use std::collections::HashMap;
use std::sync::{mpsc, Mutex};

/// Settings that only lower what the device allows (tests use them to exercise batch splitting,
/// 2-D dispatch and truncation detection on a small device).
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct GpuOptions {
    /// Largest storage binding to use (bytes), if below the device's.
    pub max_binding_bytes: Option<u64>,
    /// Workgroups per dispatch dimension to use, if below the device's.
    pub max_workgroups_per_dimension: Option<u32>,
    /// Steps per dispatch instead of the schedule's (beyond the loop budget a driver like
    /// llvmpipe cuts the shader short: the engine must then report an error).
    pub steps_per_dispatch: Option<u64>,
}

/// How a batch is laid out on the device.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Plan {
    /// Variants per sub-batch.
    pub variants_per_batch: usize,
    /// Workgroups per dimension the dispatch may use.
    pub max_groups: u32,
}

#[derive(Default)]
struct Cache {
    pipelines: HashMap<pipeline::KernelSpec, Pipeline>,
    buffers: HashMap<&'static str, wgpu::Buffer>,
}

impl Cache {
    /// A buffer of at least `size` bytes for `role` (grown, never shrunk).
    fn buffer(
        &mut self,
        device: &wgpu::Device,
        role: &'static str,
        size: u64,
        usage: wgpu::BufferUsages,
    ) -> wgpu::Buffer {
        let size = size.max(256).next_multiple_of(16);
        if let Some(b) = self.buffers.get(role) {
            if b.size() >= size {
                return b.clone();
            }
        }
        let b = device.create_buffer(&wgpu::BufferDescriptor {
            label: Some(role),
            size,
            usage,
            mapped_at_creation: false,
        });
        self.buffers.insert(role, b.clone());
        b
    }
}

/// The GPU engine (f32 shader).
pub struct GpuEngine {
    ctx: GpuContext,
    opts: GpuOptions,
    policy: Policy,
    cache: Mutex<Cache>,
    /// Seconds the device spent in the kernel's dispatches so far, from timestamp queries;
    /// `None` once a dispatch went untimed (no `TIMESTAMP_QUERY`, or past the query set).
    kernel_seconds: Mutex<Option<f64>>,
}

impl std::fmt::Debug for GpuEngine {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("GpuEngine")
            .field("adapter", &self.ctx.adapter.name)
            .field("opts", &self.opts)
            .finish()
    }
}

/// One probe's reading after a dispatch of the phase probe.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ProbeReading {
    /// Exact phase state.
    pub state: PhaseState,
    /// The angle the road kernel uses (rad, in [-π, π)).
    pub angle: f32,
    /// Its sine.
    pub sin: f32,
    /// Its cosine.
    pub cos: f32,
}

const STORAGE: wgpu::BufferUsages = wgpu::BufferUsages::STORAGE
    .union(wgpu::BufferUsages::COPY_DST)
    .union(wgpu::BufferUsages::COPY_SRC);
const READBACK: wgpu::BufferUsages =
    wgpu::BufferUsages::MAP_READ.union(wgpu::BufferUsages::COPY_DST);
const UNIFORM: wgpu::BufferUsages = wgpu::BufferUsages::UNIFORM.union(wgpu::BufferUsages::COPY_DST);

fn bytes<T: bytemuck::Pod>(v: &[T]) -> &[u8] {
    bytemuck::cast_slice(v)
}

impl GpuEngine {
    /// Opens the default adapter (see [`GpuContext::new`]).
    pub fn new() -> Result<Self> {
        Self::with_options(GpuOptions::default())
    }

    /// Opens the default adapter with `opts`.
    pub fn with_options(opts: GpuOptions) -> Result<Self> {
        let ctx = GpuContext::new()?;
        let policy = Policy::for_adapter(&ctx.adapter);
        Ok(Self {
            ctx,
            opts,
            policy,
            cache: Mutex::new(Cache::default()),
            kernel_seconds: Mutex::new(Some(0.0)),
        })
    }

    /// Seconds the device spent executing the kernel in every run so far (the sum of each
    /// dispatch's timestamps), where the adapter writes timestamps.
    pub fn kernel_seconds(&self) -> Option<f64> {
        self.kernel_seconds.lock().ok().and_then(|g| *g)
    }

    /// Adds one sub-batch's kernel time (`None`: untimed).
    fn add_kernel_seconds(&self, s: Option<f64>) {
        if let Ok(mut g) = self.kernel_seconds.lock() {
            *g = match (*g, s) {
                (Some(a), Some(b)) => Some(a + b),
                _ => None,
            };
        }
    }

    /// How the engine uses its adapter (batch and workgroup sizes, loop limit).
    pub fn policy(&self) -> &Policy {
        &self.policy
    }

    /// The dispatch schedule of the adapter.
    fn schedule(&self) -> Schedule {
        if self.policy.software {
            Schedule::SOFTWARE
        } else {
            Schedule::HARDWARE
        }
    }

    /// The adapter in use.
    pub fn adapter(&self) -> &AdapterSummary {
        &self.ctx.adapter
    }

    /// The device's limits.
    pub fn limits(&self) -> &wgpu::Limits {
        &self.ctx.limits
    }

    /// How `batch` is split: every per-variant buffer of a sub-batch within the storage binding
    /// and buffer limits, its workgroups within the 2-D dispatch limit.
    pub fn plan(&self, batch: &Batch) -> Result<Plan> {
        let l = &self.ctx.limits;
        let mut lim = l.max_storage_buffer_binding_size.min(l.max_buffer_size);
        if let Some(b) = self.opts.max_binding_bytes {
            lim = lim.min(b);
        }
        let per_variant = [
            std::mem::size_of::<Params>(),
            std::mem::size_of::<State>(),
            batch.acc_stride * 4,
            batch.hist_stride * 4,
        ]
        .into_iter()
        .max()
        .unwrap_or(1) as u64;
        let rec_bytes = (batch.record_slots.len() * batch.rec_capacity * REC_WORDS * 4) as u64;
        if rec_bytes > lim / 2 {
            return Err(Error::Gpu(format!(
                "unsupported on GPU: {} recorded variants need {} MiB of record buffer per chunk",
                batch.record_slots.len(),
                rec_bytes >> 20
            )));
        }
        // the staging buffer holds the accumulators and the records
        let acc_lim = lim.min(l.max_buffer_size.saturating_sub(rec_bytes));
        let by_memory = (acc_lim / per_variant).min((lim / per_variant).max(1));
        let mut max_groups = l.max_compute_workgroups_per_dimension;
        if let Some(g) = self.opts.max_workgroups_per_dimension {
            max_groups = max_groups.min(g);
        }
        let by_dispatch = self.policy.workgroup as u64 * max_groups as u64 * max_groups as u64;
        let n = by_memory.min(by_dispatch) as usize;
        if n == 0 {
            return Err(Error::Gpu(format!(
                "one variant needs {per_variant} bytes per buffer, the device binds {lim}"
            )));
        }
        Ok(Plan {
            variants_per_batch: n,
            max_groups: max_groups.max(1),
        })
    }

    fn pipeline_for(&self, cache: &mut Cache, k: pipeline::KernelSpec) -> Result<()> {
        if let std::collections::hash_map::Entry::Vacant(e) = cache.pipelines.entry(k) {
            let p = pipeline::kernel(&self.ctx.device, e.key())?;
            self.ctx.check()?;
            e.insert(p);
        }
        Ok(())
    }

    fn run_batch(&self, jobs: &[Job]) -> Result<Vec<VariantResult>> {
        // longest runs first: the invocations of a workgroup (of a SIMD group on a software
        // rasterizer) then run the same number of steps and finish together
        let mut order: Vec<usize> = (0..jobs.len()).collect();
        order.sort_by_key(|&i| std::cmp::Reverse(jobs[i].steps));
        let sorted: Vec<&Job> = order.iter().map(|&i| &jobs[i]).collect();
        let results = self.run_sorted(&sorted, &order)?;
        let mut out: Vec<Option<VariantResult>> = (0..jobs.len()).map(|_| None).collect();
        for (r, &i) in results.into_iter().zip(&order) {
            out[i] = Some(r);
        }
        out.into_iter()
            .map(|r| r.ok_or_else(|| Error::Gpu("a variant of the batch has no result".into())))
            .collect()
    }

    /// Runs `jobs` (the batch's jobs by `index`, longest first).
    fn run_sorted(&self, jobs: &[&Job], index: &[usize]) -> Result<Vec<VariantResult>> {
        let mut batch = Batch::from_refs(jobs, &self.schedule())?;
        if let Some(s) = self.opts.steps_per_dispatch {
            batch.steps_per_dispatch = s.max(1);
            if !batch.record_slots.is_empty() {
                batch.rec_capacity = (s / batch
                    .params
                    .iter()
                    .map(|p| p.decimation as u64)
                    .min()
                    .unwrap_or(1)) as usize
                    + 2;
            }
        }
        let plan = self.plan(&batch)?;
        let mut guard = self
            .cache
            .lock()
            .map_err(|_| Error::Gpu("engine state poisoned by an earlier failure".into()))?;
        let cache = &mut *guard;
        let result = self.run_planned(cache, &batch, jobs, index, plan);
        if result.is_err() {
            // buffers may be left mapped: start afresh next time
            cache.buffers.clear();
        }
        result
    }

    fn run_planned(
        &self,
        cache: &mut Cache,
        batch: &Batch,
        jobs: &[&Job],
        index: &[usize],
        plan: Plan,
    ) -> Result<Vec<VariantResult>> {
        let dev = &self.ctx.device;
        let queue = &self.ctx.queue;
        let spec = pipeline::KernelSpec::of(batch, self.policy.workgroup);
        self.pipeline_for(cache, spec.clone())?;
        let nmax = plan.variants_per_batch.min(jobs.len()).max(1);
        let acc_bytes = (nmax * batch.acc_stride * 4) as u64;
        let rec_bytes = (batch.record_slots.len() * batch.rec_capacity * REC_WORDS * 4) as u64;
        let hist_bytes = (nmax * batch.hist_stride * 4) as u64;
        let chunk_buf = cache.buffer(dev, "chunk", std::mem::size_of::<Chunk>() as u64, UNIFORM);
        let params = cache.buffer(
            dev,
            "params",
            (nmax * std::mem::size_of::<Params>()) as u64,
            STORAGE,
        );
        let tables = cache.buffer(dev, "tables", (batch.tables.len() * 16) as u64, STORAGE);
        let segments = cache.buffer(
            dev,
            "segments",
            (batch.segments.len() * std::mem::size_of::<Segment>()) as u64,
            STORAGE,
        );
        let harmonics = cache.buffer(
            dev,
            "harmonics",
            (batch.harmonics.len() * std::mem::size_of::<Harmonic>()) as u64,
            STORAGE,
        );
        let states = cache.buffer(
            dev,
            "states",
            (nmax * std::mem::size_of::<State>()) as u64,
            STORAGE,
        );
        let acc = cache.buffer(dev, "acc", acc_bytes, STORAGE);
        let hist = cache.buffer(dev, "hist", hist_bytes, STORAGE);
        let rec = cache.buffer(dev, "rec", rec_bytes, STORAGE);
        let staging = [
            cache.buffer(dev, "staging0", acc_bytes + rec_bytes, READBACK),
            cache.buffer(dev, "staging1", acc_bytes + rec_bytes, READBACK),
        ];
        let hist_staging = cache.buffer(dev, "hist_staging", hist_bytes, READBACK);
        queue.write_buffer(&tables, 0, bytes(&batch.tables));
        queue.write_buffer(&segments, 0, bytes(&batch.segments));
        queue.write_buffer(&harmonics, 0, bytes(&batch.harmonics));
        let pipe = &cache.pipelines[&spec];
        let entries: Vec<wgpu::BindGroupEntry> = [
            &chunk_buf, &params, &tables, &segments, &harmonics, &states, &acc, &hist, &rec,
        ]
        .iter()
        .enumerate()
        .map(|(i, b)| wgpu::BindGroupEntry {
            binding: i as u32,
            resource: b.as_entire_binding(),
        })
        .collect();
        let bind = dev.create_bind_group(&wgpu::BindGroupDescriptor {
            label: Some("quarter_car"),
            layout: &pipe.layout,
            entries: &entries,
        });
        self.ctx.check()?;
        let mut out = Vec::with_capacity(jobs.len());
        for start in (0..jobs.len()).step_by(nmax) {
            let end = (start + nmax).min(jobs.len());
            let res = self.run_sub_batch(
                batch,
                jobs,
                index,
                start..end,
                plan,
                &pipe.pipeline,
                &bind,
                &chunk_buf,
                &params,
                &acc,
                &rec,
                &hist,
                &staging,
                &hist_staging,
            )?;
            // progress: once per sub-batch, when its results are on the host
            crate::engine::progress::stepped(jobs[start..end].iter().map(|j| j.steps).sum());
            crate::engine::progress::finished((end - start) as u64);
            out.extend(res);
        }
        Ok(out)
    }

    /// Maps `buf[..bytes]` after submission `idx`, copies its words out and unmaps it.
    fn read_words(
        &self,
        buf: &wgpu::Buffer,
        bytes: u64,
        idx: Option<wgpu::SubmissionIndex>,
        what: &str,
    ) -> Result<Vec<u32>> {
        if bytes == 0 {
            return Ok(Vec::new());
        }
        let (tx, rx) = mpsc::channel();
        buf.slice(0..bytes)
            .map_async(wgpu::MapMode::Read, move |r| {
                let _ = tx.send(r.is_ok());
            });
        self.ctx.wait(idx)?;
        if !rx.recv().unwrap_or(false) {
            return Err(Error::Gpu(format!("mapping the {what} for reading failed")));
        }
        let w = {
            let view = buf
                .slice(0..bytes)
                .get_mapped_range()
                .map_err(|e| Error::Gpu(format!("reading the {what}: {e}")))?;
            view.chunks_exact(4)
                .map(|b| u32::from_le_bytes([b[0], b[1], b[2], b[3]]))
                .collect()
        };
        buf.unmap();
        Ok(w)
    }

    /// Timestamp queries around every dispatch of a batch, resolved once at the end: the
    /// query set, its resolve buffer and its readback buffer. `None` without timestamps or
    /// when the schedule has more dispatches than a query set holds
    /// (`QUERY_SET_MAX_QUERIES`: a longer schedule goes untimed).
    fn kernel_timer(&self, batch: &Batch) -> Option<KernelTimer> {
        let dev = &self.ctx.device;
        let most_chunks = batch
            .max_steps
            .div_ceil(batch.steps_per_dispatch.max(1))
            .max(1);
        (self.ctx.timestamps && 2 * most_chunks <= wgpu::QUERY_SET_MAX_QUERIES as u64).then(|| {
            let count = 2 * most_chunks as u32;
            let set = dev.create_query_set(&wgpu::QuerySetDescriptor {
                label: Some("kernel time"),
                ty: wgpu::QueryType::Timestamp,
                count,
            });
            let size = count as u64 * wgpu::QUERY_SIZE as u64;
            let resolve = dev.create_buffer(&wgpu::BufferDescriptor {
                label: Some("kernel time resolve"),
                size,
                usage: wgpu::BufferUsages::QUERY_RESOLVE | wgpu::BufferUsages::COPY_SRC,
                mapped_at_creation: false,
            });
            let read = dev.create_buffer(&wgpu::BufferDescriptor {
                label: Some("kernel time read"),
                size,
                usage: READBACK,
                mapped_at_creation: false,
            });
            (set, resolve, read)
        })
    }

    /// Copies the accumulators (`acc` through `staging`) out once per batch, resolving the
    /// `dispatches` timestamps pairs of `timer` in the same submission.
    fn read_accumulators(
        &self,
        (acc, staging): (&wgpu::Buffer, &wgpu::Buffer),
        acc_bytes: u64,
        timer: Option<&KernelTimer>,
        dispatches: usize,
    ) -> Result<Vec<u32>> {
        let mut enc = self
            .ctx
            .device
            .create_command_encoder(&wgpu::CommandEncoderDescriptor {
                label: Some("accumulators"),
            });
        enc.copy_buffer_to_buffer(acc, 0, staging, 0, acc_bytes);
        if let Some((set, resolve, read)) = timer {
            let used = 2 * dispatches as u32;
            enc.resolve_query_set(set, 0..used, resolve, 0);
            enc.copy_buffer_to_buffer(resolve, 0, read, 0, used as u64 * 8);
        }
        let idx = self.ctx.queue.submit([enc.finish()]);
        self.read_words(staging, acc_bytes, Some(idx), "accumulators")
    }

    /// The kernel's time (s) over `dispatches` dispatches from the resolved timestamps.
    fn kernel_seconds_of(
        &self,
        timer: Option<&KernelTimer>,
        dispatches: usize,
    ) -> Result<Option<f64>> {
        let Some((_, _, read)) = timer else {
            return Ok(None);
        };
        let c = dispatches;
        let t = self.read_words(read, 2 * c as u64 * 8, None, "timestamps")?;
        let tick = self.ctx.queue.get_timestamp_period() as f64 * 1e-9;
        let at = |i: usize| t[2 * i] as u64 | (t[2 * i + 1] as u64) << 32;
        Ok(Some(
            (0..c)
                .map(|k| at(2 * k + 1).saturating_sub(at(2 * k)) as f64 * tick)
                .sum(),
        ))
    }

    #[allow(clippy::too_many_arguments)]
    fn run_sub_batch(
        &self,
        batch: &Batch,
        jobs: &[&Job],
        index: &[usize],
        range: std::ops::Range<usize>,
        plan: Plan,
        pipeline: &wgpu::ComputePipeline,
        bind: &wgpu::BindGroup,
        chunk_buf: &wgpu::Buffer,
        params: &wgpu::Buffer,
        acc: &wgpu::Buffer,
        rec: &wgpu::Buffer,
        hist: &wgpu::Buffer,
        staging: &[wgpu::Buffer; 2],
        hist_staging: &wgpu::Buffer,
    ) -> Result<Vec<VariantResult>> {
        let dev = &self.ctx.device;
        let queue = &self.ctx.queue;
        let n = range.len();
        let ps = &batch.params[range.clone()];
        queue.write_buffer(params, 0, bytes(ps));
        let groups = (n as u32).div_ceil(self.policy.workgroup);
        let gx = groups.min(plan.max_groups).max(1);
        let gy = groups.div_ceil(gx).max(1);
        let acc_bytes = (n * batch.acc_stride * 4) as u64;
        let rec_bytes = (batch.record_slots.len() * batch.rec_capacity * REC_WORDS * 4) as u64;
        let hist_bytes = (n * batch.hist_stride * 4) as u64;
        let stride = batch.acc_stride;
        // record slots of this sub-batch: (local variant, slot)
        let slots = record_slots(batch, &range);
        let recording = !slots.is_empty();
        let mut accs: Vec<Accumulator> = jobs[range.clone()]
            .iter()
            .map(|j| Accumulator::new(j))
            .collect::<Result<_>>()?;
        // a recording chunk's staging holds its records then its accumulator words (for the
        // samples each variant recorded in it)
        let rec_region = if recording { rec_bytes } else { 0 };
        let chunk_bytes = rec_region + if recording { acc_bytes } else { 0 };
        if recording {
            for st in staging {
                if st.size() < chunk_bytes {
                    return Err(Error::Gpu("staging buffer smaller than a chunk".into()));
                }
            }
        }
        let mut pending: std::collections::VecDeque<(usize, wgpu::SubmissionIndex)> =
            Default::default();
        let process = |accs: &mut Vec<Accumulator>,
                       (slot, idx): (usize, wgpu::SubmissionIndex)|
         -> Result<()> {
            let words = self.read_words(&staging[slot], chunk_bytes, Some(idx), "records")?;
            let (rw, aw) = words.split_at(rec_region as usize / 4);
            let cap = batch.rec_capacity * REC_WORDS;
            for &(v, s) in &slots {
                let samples = aw[v * stride + ACC_CHUNK_SAMPLES];
                let j = jobs[range.start + v];
                accs[v].add_records(
                    index[range.start + v],
                    &ps[v],
                    j.dt,
                    samples,
                    &rw[s * cap..(s + 1) * cap],
                )?;
            }
            Ok(())
        };
        // timestamps around every dispatch, resolved once at the end (a query set holds at most
        // QUERY_SET_MAX_QUERIES: a longer schedule goes untimed)
        let timer = self.kernel_timer(batch);
        let adaptive = !self.policy.software
            && !recording
            && self.opts.steps_per_dispatch.is_none()
            && batch.max_steps > batch.steps_per_dispatch;
        let mut steps_per_dispatch = batch.steps_per_dispatch;
        let mut start = 0u64;
        let mut c = 0usize;
        while start < batch.max_steps || c == 0 {
            let end = (start + steps_per_dispatch).min(batch.max_steps);
            let last = end >= batch.max_steps;
            let ch = chunk_uniform(batch, end, c, n, gx);
            queue.write_buffer(chunk_buf, 0, bytemuck::bytes_of(&ch));
            let mut enc = dev.create_command_encoder(&wgpu::CommandEncoderDescriptor {
                label: Some("chunk"),
            });
            if c == 0 && hist_bytes > 0 {
                enc.clear_buffer(hist, 0, None);
            }
            dispatch(&mut enc, (pipeline, bind), timer.as_ref(), c, (gx, gy));
            let slot = c % 2;
            if recording {
                enc.copy_buffer_to_buffer(rec, 0, &staging[slot], 0, rec_bytes);
                enc.copy_buffer_to_buffer(acc, 0, &staging[slot], rec_region, acc_bytes);
            }
            if last && hist_bytes > 0 {
                enc.copy_buffer_to_buffer(hist, 0, hist_staging, 0, hist_bytes);
            }
            let t0 = std::time::Instant::now();
            let idx = queue.submit([enc.finish()]);
            self.ctx.check()?;
            if recording {
                pending.push_back((slot, idx));
                if pending.len() == 2 {
                    if let Some(p) = pending.pop_front() {
                        process(&mut accs, p)?;
                    }
                }
            } else if adaptive && c == 0 {
                // the first dispatch alone, timed: the later ones are sized from it
                self.ctx.wait(Some(idx))?;
                steps_per_dispatch =
                    Policy::next_dispatch_steps(end - start, t0.elapsed().as_secs_f64());
            }
            start = end;
            c += 1;
            if last {
                break;
            }
            // an abandoned batch submits no further dispatch (its results are discarded)
            if crate::engine::progress::abandoning() {
                break;
            }
        }
        while let Some(p) = pending.pop_front() {
            process(&mut accs, p)?;
        }
        // the accumulators, once per batch
        let words = self.read_accumulators((acc, &staging[0]), acc_bytes, timer.as_ref(), c)?;
        let hist_words = self.read_words(hist_staging, hist_bytes, None, "histograms")?;
        let seconds = self.kernel_seconds_of(timer.as_ref(), c)?;
        self.add_kernel_seconds(seconds);
        let hs = batch.hist_stride;
        accs.into_par_iter()
            .enumerate()
            .map(|(v, a)| {
                let h = (hs > 0).then(|| &hist_words[v * hs..(v + 1) * hs]);
                let w = &words[v * stride..(v + 1) * stride];
                a.finish(index[range.start + v], jobs[range.start + v], &ps[v], w, h)
            })
            .collect()
    }

    /// Advances chirp phases on the device: `starts` are (state, dd) pairs; each of `dispatches`
    /// dispatches runs `half_steps` half steps (keep it below the driver's loop limit) and is
    /// read back. Returns the readings per dispatch and probe.
    pub fn probe_phases(
        &self,
        starts: &[(PhaseState, u128)],
        half_steps: u32,
        dispatches: u32,
    ) -> Result<Vec<Vec<ProbeReading>>> {
        let dev = &self.ctx.device;
        let queue = &self.ctx.queue;
        let pipe = pipeline::probe(dev)?;
        let n = starts.len();
        let mut words = Vec::with_capacity(n * 11);
        for (s, dd) in starts {
            words.extend_from_slice(&s.words());
            let (a, b, c) = super::phase::split96(*dd);
            words.extend_from_slice(&[a, b, c, 0, 0, 0]);
        }
        let size = (words.len() * 4).max(16) as u64;
        let buf = dev.create_buffer(&wgpu::BufferDescriptor {
            label: Some("probe"),
            size,
            usage: STORAGE,
            mapped_at_creation: false,
        });
        let read = dev.create_buffer(&wgpu::BufferDescriptor {
            label: Some("probe_read"),
            size,
            usage: READBACK,
            mapped_at_creation: false,
        });
        let cfg = dev.create_buffer(&wgpu::BufferDescriptor {
            label: Some("probe_cfg"),
            size: 16,
            usage: UNIFORM,
            mapped_at_creation: false,
        });
        queue.write_buffer(&buf, 0, bytes(&words));
        queue.write_buffer(
            &cfg,
            0,
            bytemuck::bytes_of(&ProbeConfig {
                half_steps,
                count: n as u32,
                pad0: 0,
                pad1: 0,
            }),
        );
        let bind = dev.create_bind_group(&wgpu::BindGroupDescriptor {
            label: Some("probe"),
            layout: &pipe.layout,
            entries: &[
                wgpu::BindGroupEntry {
                    binding: 0,
                    resource: cfg.as_entire_binding(),
                },
                wgpu::BindGroupEntry {
                    binding: 1,
                    resource: buf.as_entire_binding(),
                },
            ],
        });
        let mut out = Vec::with_capacity(dispatches as usize);
        for _ in 0..dispatches {
            let mut enc = dev.create_command_encoder(&Default::default());
            {
                let mut pass = enc.begin_compute_pass(&Default::default());
                pass.set_pipeline(&pipe.pipeline);
                pass.set_bind_group(0, &bind, &[]);
                pass.dispatch_workgroups((n as u32).div_ceil(64).max(1), 1, 1);
            }
            enc.copy_buffer_to_buffer(&buf, 0, &read, 0, size);
            let idx = queue.submit([enc.finish()]);
            let w = self.read_words(&read, size, Some(idx), "probe")?;
            out.push(
                (0..n)
                    .map(|i| {
                        let o = &w[i * 11..(i + 1) * 11];
                        ProbeReading {
                            state: PhaseState::from_words([o[0], o[1], o[2], o[3], o[4]]),
                            angle: f32::from_bits(o[8]),
                            sin: f32::from_bits(o[9]),
                            cos: f32::from_bits(o[10]),
                        }
                    })
                    .collect(),
            );
        }
        Ok(out)
    }
}

impl Engine for GpuEngine {
    fn name(&self) -> String {
        format!(
            "gpu-f32 ({}, {})",
            self.ctx.adapter.name, self.ctx.adapter.backend
        )
    }

    /// Runs a batch on the device; results in the order of `jobs`. Any device failure, a failed
    /// map or a truncated dispatch is an error for the whole batch.
    fn run(&self, jobs: &[Job]) -> Result<Vec<VariantResult>> {
        if jobs.is_empty() {
            return Ok(Vec::new());
        }
        // Welch spectra stream from each chunk's decimated samples (reduce::Accumulator).
        self.run_batch(jobs)
    }

    fn preferred_batch_size(&self) -> usize {
        self.policy.batch
    }

    fn device_seconds(&self) -> Option<f64> {
        self.kernel_seconds()
    }

    fn tabulated_roads(&self) -> bool {
        false
    }
}

/// A batch's timestamp queries: the query set, its resolve buffer, its readback buffer.
type KernelTimer = (wgpu::QuerySet, wgpu::Buffer, wgpu::Buffer);

/// The record slots of the sub-batch `range`: (variant within it, slot).
fn record_slots(batch: &Batch, range: &std::ops::Range<usize>) -> Vec<(usize, usize)> {
    batch
        .record_slots
        .iter()
        .enumerate()
        .filter(|(_, &v)| range.contains(&v))
        .map(|(s, &v)| (v - range.start, s))
        .collect()
}

/// The uniform of dispatch `c` of a sub-batch of `n` variants in `gx` columns of groups, up
/// to step `end`.
fn chunk_uniform(batch: &Batch, end: u64, c: usize, n: usize, gx: u32) -> Chunk {
    Chunk {
        step_end: end as u32,
        first: (c == 0) as u32,
        n_variants: n as u32,
        groups_x: gx,
        acc_stride: batch.acc_stride as u32,
        hist_stride: batch.hist_stride as u32,
        rec_capacity: batch.rec_capacity as u32,
        pad: 0,
    }
}

/// Encodes dispatch `c`: the integration pass over `(gx, gy)` groups, timed into `timer`'s
/// queries `2c` and `2c + 1`.
fn dispatch(
    enc: &mut wgpu::CommandEncoder,
    (pipeline, bind): (&wgpu::ComputePipeline, &wgpu::BindGroup),
    timer: Option<&KernelTimer>,
    c: usize,
    (gx, gy): (u32, u32),
) {
    let writes = timer.map(|(set, ..)| wgpu::ComputePassTimestampWrites {
        query_set: set,
        beginning_of_pass_write_index: Some(2 * c as u32),
        end_of_pass_write_index: Some(2 * c as u32 + 1),
    });
    let mut pass = enc.begin_compute_pass(&wgpu::ComputePassDescriptor {
        label: Some("integrate"),
        timestamp_writes: writes,
    });
    pass.set_pipeline(pipeline);
    pass.set_bind_group(0, bind, &[]);
    pass.dispatch_workgroups(gx, gy, 1);
}
