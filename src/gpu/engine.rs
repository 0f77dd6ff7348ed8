//! [`GpuEngine`]: the [`Engine`] that integrates a batch of variants on the GPU.
//!
//! One run: pack the jobs ([`Batch`]), split them into sub-batches that fit the device's buffer
//! and dispatch limits, and for each sub-batch dispatch the kernel chunk by chunk (a few
//! thousand steps each, state kept in storage buffers between chunks). After every chunk the
//! accumulator words are copied into one of two staging buffers: while the host maps and adds
//! chunk `c` (in f64), the device integrates chunk `c + 1`. Pipelines (one per fitted harmonic
//! count) and buffers are created once and reused by every later run of the engine.

use super::device::{AdapterSummary, GpuContext};
use super::layout::*;
use super::pack::Batch;
use super::phase::PhaseState;
use super::pipeline::{self, Pipeline};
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
    cache: Mutex<Cache>,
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
        Ok(Self {
            ctx: GpuContext::new()?,
            opts,
            cache: Mutex::new(Cache::default()),
        })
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
        let by_dispatch = WORKGROUP as u64 * max_groups as u64 * max_groups as u64;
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
            let p = pipeline::kernel(&self.ctx.device, &k)?;
            self.ctx.check()?;
            e.insert(p);
        }
        Ok(())
    }

    fn run_batch(&self, jobs: &[Job]) -> Result<Vec<VariantResult>> {
        let mut batch = Batch::new(jobs)?;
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
        let result = self.run_planned(cache, &batch, jobs, plan);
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
        jobs: &[Job],
        plan: Plan,
    ) -> Result<Vec<VariantResult>> {
        let dev = &self.ctx.device;
        let queue = &self.ctx.queue;
        let spec = pipeline::KernelSpec::of(batch);
        self.pipeline_for(cache, spec)?;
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
            out.extend(res);
        }
        Ok(out)
    }

    #[allow(clippy::too_many_arguments)]
    fn run_sub_batch(
        &self,
        batch: &Batch,
        jobs: &[Job],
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
        let groups = (n as u32).div_ceil(WORKGROUP);
        let gx = groups.min(plan.max_groups).max(1);
        let gy = groups.div_ceil(gx).max(1);
        let acc_bytes = (n * batch.acc_stride * 4) as u64;
        let rec_bytes = (batch.record_slots.len() * batch.rec_capacity * REC_WORDS * 4) as u64;
        let hist_bytes = (n * batch.hist_stride * 4) as u64;
        // record slots of this sub-batch: (local variant, slot)
        let slots: HashMap<usize, usize> = batch
            .record_slots
            .iter()
            .enumerate()
            .filter(|(_, &v)| range.contains(&v))
            .map(|(s, &v)| (v - range.start, s))
            .collect();
        let mut accs: Vec<Accumulator> = ps
            .iter()
            .map(|p| Accumulator::new(p, batch.shader_harmonics))
            .collect();
        let chunks = batch.chunks();
        let mut pending: std::collections::VecDeque<(
            u64,
            usize,
            wgpu::SubmissionIndex,
            mpsc::Receiver<bool>,
        )> = Default::default();
        let process =
            |accs: &mut Vec<Accumulator>,
             (c, slot, idx, rx): (u64, usize, wgpu::SubmissionIndex, mpsc::Receiver<bool>)|
             -> Result<()> {
                self.ctx.wait(Some(idx))?;
                if !rx.recv().unwrap_or(false) {
                    return Err(Error::Gpu("mapping the results for reading failed".into()));
                }
                let buf = &staging[slot];
                let r = {
                    let view = buf
                        .slice(0..acc_bytes + rec_bytes)
                        .get_mapped_range()
                        .map_err(|e| Error::Gpu(format!("reading the results: {e}")))?;
                    let owned;
                    let words: &[u32] = match bytemuck::try_cast_slice(&view) {
                        Ok(w) => w,
                        Err(_) => {
                            owned = view
                                .chunks_exact(4)
                                .map(|b| u32::from_le_bytes([b[0], b[1], b[2], b[3]]))
                                .collect::<Vec<u32>>();
                            &owned
                        }
                    };
                    let (aw, rw) = words.split_at(acc_bytes as usize / 4);
                    let end = batch.chunk_end(c);
                    let stride = batch.acc_stride;
                    let cap = batch.rec_capacity * REC_WORDS;
                    accs.par_iter_mut().enumerate().try_for_each(|(v, a)| {
                        let w = &aw[v * stride..(v + 1) * stride];
                        let r = slots.get(&v).map(|&s| &rw[s * cap..(s + 1) * cap]);
                        a.add_chunk(range.start + v, &ps[v], jobs[range.start + v].dt, w, r, end)
                    })
                };
                buf.unmap();
                r
            };
        for c in 0..chunks {
            let slot = (c % 2) as usize;
            let ch = Chunk {
                step_end: batch.chunk_end(c) as u32,
                first: (c == 0) as u32,
                n_variants: n as u32,
                groups_x: gx,
                acc_stride: batch.acc_stride as u32,
                hist_stride: batch.hist_stride as u32,
                rec_capacity: batch.rec_capacity as u32,
                pad: 0,
            };
            queue.write_buffer(chunk_buf, 0, bytemuck::bytes_of(&ch));
            let mut enc = dev.create_command_encoder(&wgpu::CommandEncoderDescriptor {
                label: Some("chunk"),
            });
            if c == 0 && hist_bytes > 0 {
                enc.clear_buffer(hist, 0, None);
            }
            {
                let mut pass = enc.begin_compute_pass(&wgpu::ComputePassDescriptor {
                    label: Some("integrate"),
                    timestamp_writes: None,
                });
                pass.set_pipeline(pipeline);
                pass.set_bind_group(0, bind, &[]);
                pass.dispatch_workgroups(gx, gy, 1);
            }
            enc.copy_buffer_to_buffer(acc, 0, &staging[slot], 0, acc_bytes);
            if rec_bytes > 0 {
                enc.copy_buffer_to_buffer(rec, 0, &staging[slot], acc_bytes, rec_bytes);
            }
            if c + 1 == chunks && hist_bytes > 0 {
                enc.copy_buffer_to_buffer(hist, 0, hist_staging, 0, hist_bytes);
            }
            let idx = queue.submit([enc.finish()]);
            self.ctx.check()?;
            let (tx, rx) = mpsc::channel();
            staging[slot].slice(0..acc_bytes + rec_bytes).map_async(
                wgpu::MapMode::Read,
                move |r| {
                    let _ = tx.send(r.is_ok());
                },
            );
            pending.push_back((c, slot, idx, rx));
            if pending.len() == 2 {
                if let Some(p) = pending.pop_front() {
                    process(&mut accs, p)?;
                }
            }
        }
        while let Some(p) = pending.pop_front() {
            process(&mut accs, p)?;
        }
        let hist_words: Vec<u32> = if hist_bytes > 0 {
            let (tx, rx) = mpsc::channel();
            hist_staging
                .slice(0..hist_bytes)
                .map_async(wgpu::MapMode::Read, move |r| {
                    let _ = tx.send(r.is_ok());
                });
            self.ctx.wait(None)?;
            if !rx.recv().unwrap_or(false) {
                return Err(Error::Gpu(
                    "mapping the histograms for reading failed".into(),
                ));
            }
            let w = {
                let view = hist_staging
                    .slice(0..hist_bytes)
                    .get_mapped_range()
                    .map_err(|e| Error::Gpu(format!("reading the histograms: {e}")))?;
                view.chunks_exact(4)
                    .map(|b| u32::from_le_bytes([b[0], b[1], b[2], b[3]]))
                    .collect()
            };
            hist_staging.unmap();
            w
        } else {
            Vec::new()
        };
        for (v, a) in accs.iter().enumerate() {
            if !a.done(&ps[v]) {
                return Err(Error::Gpu(format!(
                    "variant {}: the run ended before its last step",
                    range.start + v
                )));
            }
        }
        let hs = batch.hist_stride;
        Ok(accs
            .into_par_iter()
            .enumerate()
            .map(|(v, a)| {
                let h = (hs > 0).then(|| &hist_words[v * hs..(v + 1) * hs]);
                a.finish(&jobs[range.start + v], &ps[v], h)
            })
            .collect())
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
            queue.submit([enc.finish()]);
            let (tx, rx) = mpsc::channel();
            read.slice(..).map_async(wgpu::MapMode::Read, move |r| {
                let _ = tx.send(r.is_ok());
            });
            self.ctx.wait(None)?;
            if !rx.recv().unwrap_or(false) {
                return Err(Error::Gpu("mapping the probe for reading failed".into()));
            }
            let w: Vec<u32> = {
                let view = read
                    .slice(..)
                    .get_mapped_range()
                    .map_err(|e| Error::Gpu(format!("reading the probe: {e}")))?;
                view.chunks_exact(4)
                    .map(|b| u32::from_le_bytes([b[0], b[1], b[2], b[3]]))
                    .collect()
            };
            read.unmap();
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
        // Welch spectra are accumulated on the host from the decimated samples.
        crate::engine::with_host_spectra(jobs, |j| self.run_batch(j))
    }

    fn tabulated_roads(&self) -> bool {
        false
    }
}
