//! From jobs to the device's buffers: per-variant [`Params`], the shared tables, road segments
//! and random-road harmonics (deduplicated across variants), and the dispatch schedule. The
//! GPU engine and the CPU mirror both start from the same [`Batch`].

use super::hinge::HingeTable;
use super::layout::*;
use super::phase::{chirp_start, cycles_u64, split64, split96};
use super::policy::{HARDWARE_FIRST_DISPATCH_STEPS, SOFTWARE_LOOP_BUDGET, SOFTWARE_LOOP_LIMIT};
use crate::engine::Job;
use crate::excitation::{ChirpSegment, Excitation};
use crate::model::{DamperCurve, PiecewiseLinear, SpringCurve};
use crate::{Error, Result};
use std::collections::HashMap;

/// How a batch's steps are split into dispatches, per kind of adapter
/// ([`super::policy::Policy`]).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Schedule {
    /// Loop iterations per invocation and dispatch to stay below, where the driver limits
    /// them: sizes every dispatch from the batch's iterations per step.
    pub loop_budget: Option<u64>,
    /// The driver's limit itself: a batch one step of which would pass
    /// [`Self::loop_budget`] is refused (its loops would be cut short, silently).
    pub loop_limit: Option<u64>,
    /// Most steps of one dispatch (of the first one, where the engine sizes the later ones
    /// from its measured time).
    pub max_steps_per_dispatch: u64,
}

impl Schedule {
    /// A software rasterizer (llvmpipe): dispatches within the loop budget, a step that passes
    /// it refused.
    pub const SOFTWARE: Self = Self {
        loop_budget: Some(SOFTWARE_LOOP_BUDGET),
        loop_limit: Some(SOFTWARE_LOOP_LIMIT),
        max_steps_per_dispatch: 4096,
    };
    /// The CPU mirror: the software rasterizer's dispatches (so that it gives llvmpipe's
    /// partial sums op for op), without its limit.
    pub const MIRROR: Self = Self {
        loop_limit: None,
        ..Self::SOFTWARE
    };
    /// A hardware GPU: no loop limit; the first dispatch's length.
    pub const HARDWARE: Self = Self {
        loop_budget: None,
        loop_limit: None,
        max_steps_per_dispatch: HARDWARE_FIRST_DISPATCH_STEPS,
    };
}

/// Most steps of one variant (its half steps must fit a u32).
pub const MAX_STEPS: u64 = (u32::MAX as u64 - 8) / 2;

/// Everything the kernel reads, for a batch of jobs, and how to dispatch it.
#[derive(Debug, Clone)]
pub struct Batch {
    /// One per job, in order.
    pub params: Vec<Params>,
    /// Table points `(x, y, slope, 0)`.
    pub tables: Vec<[f32; 4]>,
    /// Road segments.
    pub segments: Vec<Segment>,
    /// Random-road harmonics.
    pub harmonics: Vec<Harmonic>,
    /// Job index of each record slot.
    pub record_slots: Vec<usize>,
    /// Harmonics `K` the shader is built for (the largest fitted; 1 when none is).
    pub shader_harmonics: usize,
    /// Whether any job fits harmonics.
    pub any_fit: bool,
    /// Words per variant of the accumulator.
    pub acc_stride: usize,
    /// Words per variant of the histogram (`bins + 2`, under- and overflow first).
    pub hist_stride: usize,
    /// Steps per dispatch.
    pub steps_per_dispatch: u64,
    /// Largest step count of the batch.
    pub max_steps: u64,
    /// Samples per record slot and chunk.
    pub rec_capacity: usize,
    /// The spring table, when every variant has the same one (the kernel's `SPRING_UNIFORM`).
    pub uniform_spring: Option<HingeTable>,
    /// The damper table, when every variant has a table damper and the same table.
    pub uniform_damper: Option<HingeTable>,
}

fn unsupported(what: impl std::fmt::Display) -> Error {
    Error::Gpu(format!("unsupported on GPU: {what}"))
}

/// Time (s) of half step `j` exactly as the CPU engine computes it: `n dt` for the start of a
/// step (the previous step's `t + dt`), `n dt + dt/2` for its middle.
pub fn half_step_time(j: u64, dt: f64) -> f64 {
    let n = j / 2;
    if j % 2 == 1 {
        n as f64 * dt + 0.5 * dt
    } else if n == 0 {
        0.0
    } else {
        (n - 1) as f64 * dt + dt
    }
}

/// First half step in `0..=jmax` whose time is at least `t` (s); `jmax + 1` if none.
pub fn first_half_step_at(t: f64, dt: f64, jmax: u64) -> u64 {
    let guess = (t / (0.5 * dt)).floor();
    let mut j = if guess.is_finite() && guess > 0.0 {
        (guess as u64).min(jmax + 1)
    } else {
        0
    };
    while j > 0 && half_step_time(j - 1, dt) >= t {
        j -= 1;
    }
    while j <= jmax && half_step_time(j, dt) < t {
        j += 1;
    }
    j
}

/// The first sampled step: the smallest multiple `n` of `decimation` with `n dt >= start - 1e-12`
/// (the CPU engine's test), or `None` if it lies beyond `steps`.
pub fn first_sample_step(start: f64, dt: f64, decimation: u64, steps: u64) -> Option<u64> {
    let ok = |n: u64| n as f64 * dt >= start - 1e-12;
    let guess = ((start - 1e-12) / dt / decimation as f64).floor();
    let mut m = if guess.is_finite() && guess > 0.0 {
        guess as u64
    } else {
        0
    };
    while m > 0 && ok((m - 1) * decimation) {
        m -= 1;
    }
    while !ok(m * decimation) {
        m += 1;
        if m * decimation > steps {
            return None;
        }
    }
    (m * decimation <= steps).then_some(m * decimation)
}

#[derive(Default)]
struct Packer {
    tables: Vec<[f32; 4]>,
    table_index: HashMap<Vec<u64>, u32>,
    harmonics: Vec<Harmonic>,
    road_index: HashMap<Vec<u64>, u32>,
    segments: Vec<Segment>,
}

impl Packer {
    /// Adds (or finds) a table; returns (first point, points).
    fn table(&mut self, t: &PiecewiseLinear<f64>) -> Result<(u32, u32)> {
        let (x, y) = (t.x(), t.y());
        if x.len() > MAX_TABLE_POINTS {
            return Err(unsupported(format!(
                "a table of {} points (at most {MAX_TABLE_POINTS})",
                x.len()
            )));
        }
        let key: Vec<u64> = x.iter().chain(y).map(|v| v.to_bits()).collect();
        if let Some(&o) = self.table_index.get(&key) {
            return Ok((o, x.len() as u32));
        }
        let o = self.tables.len() as u32;
        for i in 0..x.len() {
            let slope = if i + 1 < x.len() {
                (y[i + 1] - y[i]) / (x[i + 1] - x[i])
            } else {
                0.0
            };
            self.tables
                .push([x[i] as f32, y[i] as f32, slope as f32, 0.0]);
        }
        self.table_index.insert(key, o);
        Ok((o, x.len() as u32))
    }

    fn segment(&mut self, s: &ChirpSegment, dt: f64, steps: u64) -> Option<Segment> {
        let jmax = 2 * steps;
        let j_start = first_half_step_at(s.start_time, dt, jmax);
        if j_start > jmax {
            return None;
        }
        // last half step at or before the end time
        let after = first_half_step_at(s.end_time, dt, jmax);
        let j_end = if after <= jmax && half_step_time(after, dt) <= s.end_time {
            after
        } else {
            after.checked_sub(1)?
        };
        if j_end < j_start {
            return None;
        }
        let dur = s.end_time - s.start_time;
        let rate = (s.end_frequency - s.start_frequency) / dur;
        let tau0 = half_step_time(j_start, dt) - s.start_time;
        let (ph, dd) = chirp_start(s.start_frequency, rate, tau0, 0.5 * dt, 0.0);
        let tau_end = (s.end_time - half_step_time(j_end, dt)) as f32;
        let mut seg = self.push_segment(
            s.amplitude,
            s.start_frequency,
            rate,
            tau0,
            dur,
            s.taper,
            (j_start as u32, j_end.min(u32::MAX as u64) as u32),
            ph.words(),
            dd,
        );
        seg.tau_end = tau_end;
        Some(seg)
    }

    #[allow(clippy::too_many_arguments)]
    fn push_segment(
        &mut self,
        amplitude: f64,
        f0: f64,
        rate: f64,
        tau0: f64,
        dur: f64,
        taper: f64,
        (j_start, j_end): (u32, u32),
        w: [u32; 5],
        dd: u128,
    ) -> Segment {
        let (dd2, dd1, dd0) = split96(dd);
        let (taper_turns, taper_slope) = if taper > 0.0 {
            (
                (4_294_967_296.0 / (2.0 * taper)) as f32,
                (0.5 * std::f64::consts::PI / taper) as f32,
            )
        } else {
            (0.0, 0.0)
        };
        Segment {
            amplitude: amplitude as f32,
            start_frequency: f0 as f32,
            rate: rate as f32,
            tau_start: tau0 as f32,
            duration: dur as f32,
            taper: taper as f32,
            taper_turns,
            taper_slope,
            j_start,
            j_end,
            phase_hi: w[0],
            phase_lo: w[1],
            d2: w[2],
            d1: w[3],
            d0: w[4],
            dd2,
            dd1,
            dd0,
            tau_end: 0.0,
            rot_sin: 0.0,
            rot_cos: 1.0,
        }
    }
}

/// Loop iterations one step may cost in the kernel (every loop counted, unrolled or not).
pub fn iterations_per_step(segments: u64, harmonics: u64, fit_k: u64, decimation: u64) -> u64 {
    // main loop, 2 × (advance + evaluate) over segments, 2 evaluations over harmonics,
    // and per sample: record (8), statistics (7) and the fit (K) loops.
    1 + 4 * segments + 2 * harmonics + (16 + fit_k).div_ceil(decimation.max(1)) + 1
}

impl Batch {
    /// Packs `jobs` for dispatches by `schedule`; errors name what the GPU cannot run.
    pub fn new(jobs: &[Job], schedule: &Schedule) -> Result<Self> {
        Self::from_refs(&jobs.iter().collect::<Vec<_>>(), schedule)
    }

    /// [`Self::new`] for jobs in the order given (variant `i` of the batch is `jobs[i]`).
    pub fn from_refs(jobs: &[&Job], schedule: &Schedule) -> Result<Self> {
        let mut pk = Packer::default();
        let mut params = Vec::with_capacity(jobs.len());
        let mut record_slots = Vec::new();
        let mut max_fit = 0usize;
        let mut any_fit = false;
        let mut max_bins = 0usize;
        let (mut max_seg, mut max_harm, mut min_dec) = (0u64, 0u64, u64::MAX);
        let mut max_steps = 0u64;
        for (i, &job) in jobs.iter().enumerate() {
            if job.steps > MAX_STEPS {
                return Err(unsupported(format!(
                    "{} steps in one variant (at most {MAX_STEPS})",
                    job.steps
                )));
            }
            let p = pack_job(&mut pk, job, i, &mut record_slots)?;
            max_seg = max_seg.max(p.segment_count as u64);
            max_harm = max_harm.max(p.harmonic_count as u64);
            min_dec = min_dec.min(job.decimation.max(1) as u64);
            max_steps = max_steps.max(job.steps);
            if let Some((_, k)) = job.observers.harmonic {
                any_fit = true;
                max_fit = max_fit.max(k.max(1));
            }
            if let Some((b, _, _)) = job.observers.histogram {
                max_bins = max_bins.max(b);
            }
            params.push(p);
        }
        let shader_harmonics = max_fit.max(1);
        let per_step = iterations_per_step(max_seg, max_harm, shader_harmonics as u64, min_dec);
        if let (Some(budget), Some(limit)) = (schedule.loop_budget, schedule.loop_limit) {
            if per_step > budget {
                let rest = iterations_per_step(max_seg, 0, shader_harmonics as u64, min_dec);
                return Err(unsupported(format!(
                    "excitation.road_harmonics = {max_harm} (or a multisine of as many lines): one RK4 step runs {per_step} shader loop \
                     iterations, and this adapter (a software rasterizer) ends an invocation's \
                     loops after {limit} without a word; at most {} road harmonics run on it \
                     (--engine cpu runs any number)",
                    budget.saturating_sub(rest) / 2
                )));
            }
        }
        let steps_per_dispatch = match schedule.loop_budget {
            Some(budget) => budget / per_step,
            None => schedule.max_steps_per_dispatch,
        }
        .clamp(1, schedule.max_steps_per_dispatch.max(1));
        let uniform = |flag: u32, table: fn(&Params) -> Option<(u32, u32)>| {
            let first = table(params.first()?)?;
            let all = params
                .iter()
                .all(|p| p.flags & flag == flag && table(p) == Some(first));
            let (o, len) = (first.0 as usize, first.1 as usize);
            all.then(|| HingeTable::new(&pk.tables[o..o + len]))
        };
        let uniform_spring = uniform(F_SPRING_TABLE, |p| {
            (p.flags & F_SPRING_TABLE != 0).then_some((p.spring_table, p.spring_table_len))
        });
        let uniform_damper = uniform(0, |p| {
            (p.flags & F_DAMPER_MASK == DAMPER_TABLE)
                .then_some((p.damper_table, p.damper_table_len))
        });
        Ok(Self {
            uniform_spring,
            uniform_damper,
            params,
            tables: pk.tables,
            segments: pk.segments,
            harmonics: pk.harmonics,
            rec_capacity: if record_slots.is_empty() {
                0
            } else {
                (steps_per_dispatch / min_dec) as usize + 2
            },
            record_slots,
            shader_harmonics,
            any_fit,
            acc_stride: acc_stride(any_fit.then_some(shader_harmonics)),
            hist_stride: if max_bins > 0 { max_bins + 2 } else { 0 },
            steps_per_dispatch,
            max_steps,
        })
    }

    /// Whether every variant's road is one sine for the whole run (the kernel's `SINE_ROAD`).
    pub fn sine_road(&self) -> bool {
        !self.params.is_empty() && self.params.iter().all(|p| p.flags & F_SINE_ROAD != 0)
    }

    /// Number of chunks (dispatches) the batch takes.
    pub fn chunks(&self) -> u64 {
        self.max_steps.div_ceil(self.steps_per_dispatch).max(1)
    }

    /// Last step (exclusive) of chunk `c`.
    pub fn chunk_end(&self, c: u64) -> u64 {
        ((c + 1) * self.steps_per_dispatch).min(self.max_steps)
    }
}

fn f(v: f64) -> f32 {
    v as f32
}

/// The parameters of variant `index` of a batch: its car, road and observers; tables,
/// segments and harmonics go into `pk`, a recorded variant's index into `slots`.
fn pack_job(pk: &mut Packer, job: &Job, index: usize, slots: &mut Vec<usize>) -> Result<Params> {
    let sys = &job.system;
    let mut p = Params {
        inv_sprung_mass: f(sys.inv_sprung_mass),
        inv_unsprung_mass: f(sys.inv_unsprung_mass),
        wheel_load: f(sys.static_wheel_load),
        bump_gap: UNREACHABLE,
        hard_compression: UNREACHABLE,
        rebound_compression: -UNREACHABLE,
        control_half_step: u32::MAX,
        ..Default::default()
    };
    let mut flags = pack_spring(pk, job, &mut p)?;
    flags |= pack_damper(pk, job, &mut p)?;
    // tire
    p.tire_stiffness = f(sys.tire.stiffness);
    p.tire_damping = f(sys.tire.damping);
    if sys.tire.lift_off {
        flags |= F_LIFT_OFF;
    }
    // integration (f32 arithmetic, as the CPU f32 engine forms h/2 and h/6)
    p.h = job.dt as f32;
    p.half_h = p.h * 0.5;
    p.sixth_h = p.h / 6.0;
    p.steps = job.steps as u32;
    flags |= pack_road(pk, job, &mut p)?;
    flags |= pack_observers(job, index, slots, &mut p)?;
    p.flags = flags;
    Ok(p)
}

/// The spring: its curve (a table into `pk`), offset and stops; returns its flags.
fn pack_spring(pk: &mut Packer, job: &Job, p: &mut Params) -> Result<u32> {
    let sys = &job.system;
    let mut flags = 0;
    match &sys.spring.curve {
        SpringCurve::Linear { rate } => p.spring_rate = f(*rate),
        SpringCurve::Table(t) => {
            flags |= F_SPRING_TABLE;
            (p.spring_table, p.spring_table_len) = pk.table(t)?;
        }
    }
    p.spring_offset = f(sys.spring.offset);
    if let Some(b) = &sys.spring.bump_stop {
        p.bump_gap = f(b.gap);
        p.bump_stiffness = f(b.stiffness);
        p.bump_progression = f(b.progression);
    }
    if let Some(h) = &sys.spring.hard_limit {
        p.hard_compression = f(h.compression);
        p.hard_stiffness = f(h.stiffness);
    }
    if let Some(r) = &sys.spring.rebound_stop {
        p.rebound_compression = f(r.compression);
        p.rebound_stiffness = f(r.stiffness);
    }
    let s = &sys.spring;
    if s.bump_stop.is_some() || s.hard_limit.is_some() || s.rebound_stop.is_some() {
        flags |= F_STOPS;
    }
    Ok(flags)
}

/// The damper: its curve (tables into `pk`), hysteresis, friction and control; returns its
/// flags.
fn pack_damper(pk: &mut Packer, job: &Job, p: &mut Params) -> Result<u32> {
    let sys = &job.system;
    let mut flags = 0;
    let d = &sys.damper;
    match &d.curve {
        DamperCurve::Linear { coefficient } => {
            flags |= DAMPER_LINEAR;
            p.damper_c_low = f(*coefficient);
        }
        DamperCurve::Bilinear {
            c_low,
            c_high,
            v_knee,
        } => {
            flags |= DAMPER_BILINEAR;
            p.damper_c_low = f(*c_low);
            p.damper_c_high = f(*c_high);
            p.damper_v_knee = f(*v_knee);
        }
        DamperCurve::Table(t) => {
            flags |= DAMPER_TABLE;
            (p.damper_table, p.damper_table_len) = pk.table(t)?;
        }
        DamperCurve::Adjustable { soft, firm } => {
            flags |= DAMPER_ADJUSTABLE;
            (p.damper_table, p.damper_table_len) = pk.table(soft)?;
            (p.firm_table, p.firm_table_len) = pk.table(firm)?;
        }
    }
    if let Some(h) = &d.hysteresis {
        flags |= F_HYSTERESIS;
        p.inv_hysteresis_time = f(1.0 / h.time_constant);
    }
    if let Some(fr) = &d.friction {
        flags |= F_FRICTION;
        p.friction_force = f(fr.force);
        p.inv_friction_velocity = f(1.0 / fr.smoothing_velocity);
    }
    if let Some(c) = &d.control {
        // integrated whenever present, as the CPU model does (only the adjustable curve reads u)
        flags |= F_CONTROL;
        p.control_initial = f(c.initial);
        p.control_command = f(c.command);
        p.inv_response_time = f(1.0 / c.response_time);
        let j = first_half_step_at(c.step_time, job.dt, 2 * job.steps);
        p.control_half_step = j.min(u32::MAX as u64) as u32;
    }
    Ok(flags)
}

/// The road: a sine, chirp segments or harmonics (shared between variants with one road)
/// into `pk`; returns its flags.
fn pack_road(pk: &mut Packer, job: &Job, p: &mut Params) -> Result<u32> {
    let mut flags = 0;
    p.segment_first = pk.segments.len() as u32;
    match &job.excitation {
        Excitation::Sine(s) => {
            let (ph, dd) = chirp_start(
                s.frequency,
                0.0,
                0.0,
                0.5 * job.dt,
                s.phase / std::f64::consts::TAU,
            );
            let mut seg = pk.push_segment(
                s.amplitude,
                s.frequency,
                0.0,
                0.0,
                3.0e38,
                0.0,
                (0, u32::MAX),
                ph.words(),
                dd,
            );
            // the rotation by one half step's phase, for the sine road's recurrence
            let delta = std::f64::consts::TAU * s.frequency * 0.5 * job.dt;
            (seg.rot_sin, seg.rot_cos) = (f(delta.sin()), f(delta.cos()));
            pk.segments.push(seg);
            flags |= F_SINE_ROAD;
        }
        Excitation::Chirp(c) => {
            let segs: Vec<Segment> = c
                .segments
                .iter()
                .filter_map(|s| pk.segment(s, job.dt, job.steps))
                .collect();
            if segs.len() > MAX_SEGMENTS {
                return Err(unsupported(format!(
                    "a road of {} chirp segments (at most {MAX_SEGMENTS})",
                    segs.len()
                )));
            }
            pk.segments.extend(segs);
        }
        Excitation::Sampled(_) => {
            return Err(unsupported(
                "a tabulated road (give the GPU the ISO 8608 harmonics, not a table)",
            ))
        }
        Excitation::Random(_) | Excitation::Multisine(_) => {
            let sum = job.excitation.harmonic_sum().expect("a harmonic road");
            let (amps, omegas, phases) = sum.components();
            let key: Vec<u64> = amps
                .iter()
                .chain(omegas)
                .chain(phases)
                .map(|v| v.to_bits())
                .chain([job.dt.to_bits()])
                .collect();
            let first = match pk.road_index.get(&key) {
                Some(&o) => o,
                None => {
                    let o = pk.harmonics.len() as u32;
                    let h = 0.5 * job.dt;
                    for i in 0..amps.len() {
                        let tau = std::f64::consts::TAU;
                        let (inc_hi, inc_lo) = split64(cycles_u64(omegas[i] / tau * h));
                        let (phase_hi, phase_lo) = split64(cycles_u64(phases[i] / tau));
                        pk.harmonics.push(Harmonic {
                            amplitude: f(amps[i]),
                            amp_velocity: f(amps[i] * omegas[i]),
                            inc_hi,
                            inc_lo,
                            phase_hi,
                            phase_lo,
                        });
                    }
                    pk.road_index.insert(key, o);
                    o
                }
            };
            p.harmonic_first = first;
            p.harmonic_count = amps.len() as u32;
            if !amps.is_empty() {
                flags |= F_ROAD_HARMONICS;
            }
        }
    }
    p.segment_count = pk.segments.len() as u32 - p.segment_first;
    Ok(flags)
}

/// The observers: decimation, measurement start, harmonic fit, histogram and recording;
/// returns their flags.
fn pack_observers(job: &Job, index: usize, slots: &mut Vec<usize>, p: &mut Params) -> Result<u32> {
    let mut flags = 0;
    let dec = job.decimation.max(1) as u64;
    p.decimation = dec as u32;
    p.sample_start = first_sample_step(job.measure_start, job.dt, dec, job.steps)
        .map(|n| n as u32)
        .unwrap_or(u32::MAX);
    if let Some((freq, _)) = job.observers.harmonic {
        flags |= F_HARMONIC;
        (p.fit_inc_hi, p.fit_inc_lo) = split64(cycles_u64(freq * job.dt));
    }
    if let Some((bins, lo, hi)) = job.observers.histogram {
        if bins == 0 {
            return Err(Error::Gpu("a histogram needs at least one bin".into()));
        }
        flags |= F_HISTOGRAM;
        p.hist_bins = bins as u32;
        p.hist_lo = f(lo);
        p.hist_hi = f(hi);
        p.hist_scale = f(bins as f64 / (hi - lo));
    }
    if super::reduce::records(job) {
        flags |= F_RECORD;
        p.record_slot = slots.len() as u32;
        slots.push(index);
    }
    Ok(flags)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn half_step_times_and_their_inverse() {
        let dt = 0.00025;
        assert_eq!(half_step_time(0, dt), 0.0);
        assert_eq!(half_step_time(1, dt), 0.5 * dt);
        assert_eq!(half_step_time(4, dt), dt + dt);
        for &t in &[0.0, 1e-9, 0.000125, 3.0, 300.0, 299.99999] {
            let j = first_half_step_at(t, dt, 10_000_000);
            assert!(half_step_time(j, dt) >= t);
            assert!(j == 0 || half_step_time(j - 1, dt) < t, "t {t} j {j}");
        }
        assert_eq!(first_half_step_at(10.0, dt, 100), 101);
    }

    #[test]
    fn first_sample_matches_the_cpu_rule() {
        let dt = 0.00025;
        for &(start, dec) in &[(0.0, 4u64), (8.0, 4), (12.5, 4), (1.23456, 1), (3.0, 7)] {
            let n = first_sample_step(start, dt, dec, 10_000_000).unwrap();
            assert_eq!(n % dec, 0);
            assert!(n as f64 * dt >= start - 1e-12);
            assert!(n == 0 || ((n - dec) as f64 * dt) < start - 1e-12);
        }
        assert_eq!(first_sample_step(1.0, dt, 4, 100), None);
    }
}
