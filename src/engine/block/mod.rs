//! The block engine: variants in lanes.
//!
//! Jobs are sorted into blocks of `N` lanes (64 f64 lanes with AVX-512: eight `zmm` registers per
//! quantity) that share the time step, the output decimation, the observer layout and the
//! kernel profile; each block integrates all its lanes together with one instruction stream
//! ([`kernel`]), the road comes from rotation recurrences instead of `sin`/`cos` calls
//! ([`road`]), and the observers accumulate over lanes too ([`observe`]). Blocks run in
//! parallel with rayon.
//!
//! The results mean what the scalar reference ([`CpuEngine`]) computes: the same equations,
//! the same RK4, the same divergence rule and the same observer sums; they differ by rounding
//! only (fused multiply-adds, hinge forms of tables, the road's recurrences), about 1e-15
//! relative per step. Jobs the kernel does not model, the adjustable damper with its
//! control and recorded histories, run on the scalar engine in the same call: never a
//! different answer, only a slower one ([`BlockEngine::supports`]).

// Lanes are indexed together across parallel arrays (structure of arrays).
#![allow(clippy::needless_range_loop)]

pub mod isa;
mod kernel;
mod lanes;
mod observe;
pub mod params;
mod road;

pub use isa::Isa;

use super::cpu::CpuEngine;
use super::job::{Job, Outcome, Precision, VariantResult};
use crate::excitation::Excitation;
use crate::model::{Response, System};
use crate::observe::{Observers, SpectralObserver};
use isa::Target;
use kernel::{Fixed, Lanes, State, ANCHOR_STEPS, CHECK_SUBS, CHECK_SUBS_LONG};
#[cfg(target_arch = "x86_64")]
use lanes::{Avx2D, Avx2S, Avx512D, Avx512S};
use lanes::{PortableD, PortableS, Real, Simd, Vx, X2};
use observe::{LaneObservers, ObserverSetup};
use params::{Params, Profile};
use rayon::prelude::*;
use road::{RoadGen, StepRoad};

/// Multi-threaded CPU engine integrating blocks of variants in SIMD lanes.
#[derive(Debug, Clone, Copy)]
pub struct BlockEngine {
    /// Float type to integrate in.
    pub precision: Precision,
    isa: Isa,
    blocks: Blocks,
}

/// How many lanes a block has.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Blocks {
    /// [`Blocks::Full`], or [`Blocks::Register`] in f64 for a batch too small to give every
    /// thread a full block.
    #[default]
    Auto,
    /// [`BlockEngine::lanes`] lanes.
    Full,
    /// One register of lanes (f64 only; f32 keeps full blocks).
    Register,
}

impl BlockEngine {
    /// An engine integrating in `precision` with the best instruction set of this CPU.
    pub fn new(precision: Precision) -> Self {
        Self {
            precision,
            isa: Isa::detect(),
            blocks: Blocks::Auto,
        }
    }

    /// An engine integrating in `precision` on [`Isa::selected`]: the instruction set
    /// `FRFSWEEP_ISA` forces, else the best of this CPU.
    pub fn selected(precision: Precision) -> crate::Result<Self> {
        Ok(Self {
            precision,
            isa: Isa::selected()?,
            blocks: Blocks::Auto,
        })
    }

    /// The same engine with blocks of `blocks` lanes (for tests and benchmarks).
    pub fn with_blocks(self, blocks: Blocks) -> Self {
        Self { blocks, ..self }
    }

    /// An engine on instruction set `isa`, if this CPU supports it (for tests and benchmarks).
    pub fn with_isa(precision: Precision, isa: Isa) -> Option<Self> {
        isa.supported().then_some(Self {
            precision,
            isa,
            blocks: Blocks::Auto,
        })
    }

    /// The engine's name and its block size (`block-f64-avx512, 8-lane blocks`).
    pub fn label(&self) -> String {
        let lanes = match (self.blocks, self.precision, self.isa) {
            (Blocks::Register, Precision::F64, Isa::Avx512) => {
                format!("{LANES_REGISTER_AVX512_F64}-lane")
            }
            (Blocks::Register, Precision::F64, Isa::Avx2) => {
                format!("{LANES_REGISTER_AVX2_F64}-lane")
            }
            (Blocks::Register, Precision::F64, Isa::Portable) => {
                format!("{LANES_REGISTER_PORTABLE_F64}-lane")
            }
            (Blocks::Auto, ..) => "auto-size".to_string(),
            _ => format!("{}-lane", self.lanes()),
        };
        format!("{}, {lanes} blocks", super::Engine::name(self))
    }

    /// The instruction set in use.
    pub fn isa(&self) -> Isa {
        self.isa
    }

    /// Lanes per block.
    pub fn lanes(&self) -> usize {
        match (self.precision, self.isa) {
            (Precision::F64, Isa::Avx512) => LANES_AVX512_F64,
            (Precision::F32, Isa::Avx512) => LANES_AVX512_F32,
            (Precision::F64, Isa::Avx2) => LANES_AVX2_F64,
            (Precision::F32, Isa::Avx2) => LANES_AVX2_F32,
            (Precision::F64, Isa::Portable) => LANES_PORTABLE_F64,
            (Precision::F32, Isa::Portable) => LANES_PORTABLE_F32,
        }
    }

    /// Whether the block kernel runs `job`; if not it runs on the scalar [`CpuEngine`].
    pub fn supports(job: &Job) -> bool {
        key(job).is_some()
    }
}

/// Lanes per block, AVX-512, f64 (four registers per quantity: enough independent work to
/// hide the latency of one RK4 stage).
pub const LANES_AVX512_F64: usize = 64;
/// Lanes per block, AVX-512, f32.
pub const LANES_AVX512_F32: usize = 64;
/// Lanes per block, AVX2, f64.
pub const LANES_AVX2_F64: usize = 16;
/// Lanes per block, AVX2, f32.
pub const LANES_AVX2_F32: usize = 32;
/// Lanes per block, portable, f64.
pub const LANES_PORTABLE_F64: usize = 8;
/// Lanes per block, portable, f32.
pub const LANES_PORTABLE_F32: usize = 16;
/// Lanes of a one-register block ([`Blocks::Register`]), AVX-512, f64.
pub const LANES_REGISTER_AVX512_F64: usize = 8;
/// Lanes of a one-register block, AVX2, f64.
pub const LANES_REGISTER_AVX2_F64: usize = 4;
/// Lanes of a one-register block, portable, f64 (one SSE2 or NEON register).
pub const LANES_REGISTER_PORTABLE_F64: usize = 2;

impl super::Engine for BlockEngine {
    fn name(&self) -> String {
        let p = match self.precision {
            Precision::F64 => "f64",
            Precision::F32 => "f32",
        };
        format!("block-{p}-{}", self.isa.name())
    }

    /// Runs a batch; results are in the order of `jobs`. A batch too small to give every
    /// thread a full block runs in f64 in blocks of one register (8 lanes with AVX-512), so
    /// that few variants still spread over the threads and padding lanes cost little.
    fn run(&self, jobs: &[Job]) -> crate::Result<Vec<VariantResult>> {
        let p = self.precision;
        let small = match self.blocks {
            Blocks::Auto => jobs.len() < rayon::current_num_threads() * self.lanes(),
            Blocks::Full => false,
            Blocks::Register => true,
        };
        Ok(match (p, self.isa) {
            #[cfg(target_arch = "x86_64")]
            (Precision::F64, Isa::Avx512) if small => {
                run_with::<Avx512D, Avx512D, LANES_REGISTER_AVX512_F64, isa::Avx512>(jobs, p)
            }
            #[cfg(target_arch = "x86_64")]
            (Precision::F64, Isa::Avx2) if small => {
                run_with::<Avx2D, Avx2D, LANES_REGISTER_AVX2_F64, isa::Avx2>(jobs, p)
            }
            (Precision::F64, Isa::Portable) if small => {
                run_with::<PortableD, PortableD, LANES_REGISTER_PORTABLE_F64, isa::Portable>(
                    jobs, p,
                )
            }
            #[cfg(target_arch = "x86_64")]
            (Precision::F64, Isa::Avx512) => {
                run_with::<Avx512D, Avx512D, LANES_AVX512_F64, isa::Avx512>(jobs, p)
            }
            #[cfg(target_arch = "x86_64")]
            (Precision::F32, Isa::Avx512) => {
                run_with::<X2<Avx512S>, Avx512D, LANES_AVX512_F32, isa::Avx512>(jobs, p)
            }
            #[cfg(target_arch = "x86_64")]
            (Precision::F64, Isa::Avx2) => {
                run_with::<Avx2D, Avx2D, LANES_AVX2_F64, isa::Avx2>(jobs, p)
            }
            #[cfg(target_arch = "x86_64")]
            (Precision::F32, Isa::Avx2) => {
                run_with::<X2<Avx2S>, Avx2D, LANES_AVX2_F32, isa::Avx2>(jobs, p)
            }
            (Precision::F64, _) => {
                run_with::<PortableD, PortableD, LANES_PORTABLE_F64, isa::Portable>(jobs, p)
            }
            (Precision::F32, _) => {
                run_with::<X2<PortableS>, PortableD, LANES_PORTABLE_F32, isa::Portable>(jobs, p)
            }
        })
    }
}

/// What jobs must share to run in one block.
#[derive(Debug, Clone, PartialEq, Eq, PartialOrd, Ord)]
struct Key {
    profile: Profile,
    dt: u64,
    decimation: u32,
    harmonics: Option<usize>,
    histogram_bins: Option<usize>,
    /// Bit `r`: response `Response::ALL[r]` is observed.
    responses: u8,
    sine: bool,
}

fn key(job: &Job) -> Option<Key> {
    if job.observers.record
        || job.steps == 0
        || job.decimation == 0
        || !(job.dt > 0.0 && job.dt.is_finite())
        || job.observers.histogram.is_some_and(|h| h.0 == 0)
    {
        return None;
    }
    Some(Key {
        profile: Profile::of(&job.system)?,
        dt: job.dt.to_bits(),
        decimation: job.decimation,
        harmonics: job.observers.harmonic.map(|(_, k)| k.max(1)),
        histogram_bins: job.observers.histogram.map(|h| h.0),
        responses: Response::ALL
            .iter()
            .enumerate()
            .filter(|(_, &r)| job.observers.wants(r))
            .fold(0, |m, (i, _)| m | 1 << i),
        sine: matches!(job.excitation, Excitation::Sine(_)),
    })
}

/// Blocks (profile and job indices, at most `n` each) and the jobs left to the scalar engine.
fn plan(jobs: &[Job], n: usize) -> (Vec<(Profile, Vec<usize>)>, Vec<usize>) {
    let mut groups: std::collections::BTreeMap<Key, Vec<usize>> = Default::default();
    let mut scalar = vec![];
    for (i, j) in jobs.iter().enumerate() {
        match key(j) {
            Some(k) => groups.entry(k).or_default().push(i),
            None => scalar.push(i),
        }
    }
    let mut blocks = vec![];
    for (k, mut idx) in groups {
        if k.sine {
            // lanes of one frequency and phase together: they share one road rotation
            let sine = |i: usize| match &jobs[i].excitation {
                Excitation::Sine(s) => *s,
                _ => unreachable!("keyed as a sine"),
            };
            idx.sort_by(|&a, &b| {
                let (x, y) = (sine(a), sine(b));
                x.frequency
                    .total_cmp(&y.frequency)
                    .then(x.phase.total_cmp(&y.phase))
                    .then(jobs[a].steps.cmp(&jobs[b].steps))
                    .then(x.amplitude.total_cmp(&y.amplitude))
            });
        } else {
            // identical excitations together: they share one exact evaluation per step
            let mut reps: Vec<usize> = vec![];
            let mut class = vec![0usize; jobs.len()];
            for &i in &idx {
                let c = reps
                    .iter()
                    .position(|&r| jobs[r].excitation == jobs[i].excitation);
                class[i] = match c {
                    Some(c) => c,
                    None if reps.len() < 64 => {
                        reps.push(i);
                        reps.len() - 1
                    }
                    None => 64 + i,
                };
            }
            idx.sort_by_key(|&i| (class[i], jobs[i].steps));
        }
        for c in idx.chunks(n) {
            blocks.push((k.profile, c.to_vec()));
        }
    }
    (blocks, scalar)
}

fn run_with<S: Simd, D: Simd<E = f64>, const N: usize, T: Target>(
    jobs: &[Job],
    precision: Precision,
) -> Vec<VariantResult> {
    let (blocks, scalar) = plan(jobs, N);
    let cpu = CpuEngine::new(precision);
    enum Work<'a> {
        Block(Profile, &'a [usize]),
        One(usize),
    }
    let work: Vec<Work> = blocks
        .iter()
        .map(|(p, b)| Work::Block(*p, b))
        .chain(scalar.iter().map(|&i| Work::One(i)))
        .collect();
    let done: Vec<Vec<(usize, VariantResult)>> = work
        .par_iter()
        .with_max_len(1)
        .map(|w| match w {
            Work::Block(p, idx) => run_block::<S, D, N, T>(jobs, idx, *p),
            Work::One(i) => vec![(*i, cpu.run_one(&jobs[*i]))],
        })
        .collect();
    let mut out: Vec<Option<VariantResult>> = (0..jobs.len()).map(|_| None).collect();
    for (i, r) in done.into_iter().flatten() {
        out[i] = Some(r);
    }
    out.into_iter()
        .map(|r| r.expect("every job runs in a block or on the scalar engine"))
        .collect()
}

/// The first output sample (`done` count, a multiple of `dec`) the reference observes: the
/// first with `done · dt >= measure_start - 1e-12`.
fn first_observed(measure_start: f64, dt: f64, dec: u64) -> u64 {
    let thr = measure_start - 1e-12;
    if thr.is_nan() || thr == f64::INFINITY {
        return u64::MAX;
    }
    let ok = |j: u64| (j.saturating_mul(dec)) as f64 * dt >= thr;
    let mut j = if thr <= 0.0 {
        0
    } else {
        ((thr / (dt * dec as f64)).floor() as u64).saturating_sub(2)
    };
    while j > 0 && ok(j - 1) {
        j -= 1;
    }
    while !ok(j) {
        j += 1;
    }
    j.saturating_mul(dec)
}

/// Integrates the jobs `idx` (at most `N`) as one block.
fn run_block<S: Simd, D: Simd<E = f64>, const N: usize, T: Target>(
    jobs: &[Job],
    idx: &[usize],
    profile: Profile,
) -> Vec<(usize, VariantResult)> {
    const { assert!(N.is_multiple_of(S::W) && N.is_multiple_of(D::W)) };
    let fx = block_fixed::<S, N>(jobs, idx, profile);
    // Welch observers of the block's jobs, fed after each accepted chunk
    let mut spectral: Vec<Option<SpectralObserver>> = idx
        .iter()
        .map(|&i| {
            let (o, r) = jobs[i].observers.spectral.as_ref()?;
            Some(
                SpectralObserver::new(o.clone(), r.clone())
                    .expect("Welch options are validated when the plan is built"),
            )
        })
        .collect();
    let welch: [bool; N] = std::array::from_fn(|i| spectral.get(i).is_some_and(Option::is_some));
    let mut ln = block_lanes::<S, N>(jobs, idx, profile, &fx, welch);
    integrate::<S, D, N, T>(jobs, idx, profile, &fx, &mut ln, &mut spectral);
    spectral
        .into_iter()
        .enumerate()
        .map(|(i, welch)| {
            let outcome = match ln.diverged[i] {
                Some(d) => Outcome {
                    steps: d,
                    diverged_at: Some(d as f64 * fx.dt),
                },
                None => Outcome {
                    steps: fx.steps[i],
                    diverged_at: None,
                },
            };
            (
                idx[i],
                VariantResult {
                    outcome,
                    observers: Observers {
                        spectral: welch,
                        ..ln.obs.extract(i)
                    },
                },
            )
        })
        .collect()
}

/// Job `idx[i]` of a block, the last one for the padding lanes past `idx.len()`.
fn block_lane<'a>(jobs: &'a [Job], idx: &[usize], i: usize) -> &'a Job {
    &jobs[idx[i.min(idx.len() - 1)]]
}

/// What stays fixed while the block of jobs `idx` runs: the lanes' parameters (for the
/// general profile with the spring and damper offsets that make the forces zero at static
/// equilibrium exactly, in the kernel's own arithmetic), steps, observed windows, step sizes.
fn block_fixed<S: Simd, const N: usize>(
    jobs: &[Job],
    idx: &[usize],
    profile: Profile,
) -> Fixed<S::E, N> {
    let lane = |i: usize| block_lane(jobs, idx, i);
    let dt = lane(0).dt;
    let dec = lane(0).decimation as u64;
    let systems: Vec<&System<f64>> = (0..N).map(|i| &lane(i).system).collect();
    type E<S> = <S as Simd>::E;
    let mut p = Params::<E<S>, N>::new(&systems[..N.min(idx.len())], dt);
    if profile.general {
        // Zero force at static, exactly, in the kernel's own arithmetic.
        let zero = Vx::<S>::splat(E::<S>::ZERO);
        for u in 0..N / S::W {
            kernel::spring_raw::<S, N>(&p, u, zero).store(&mut p.spring_offset, u);
            let res = kernel::hinge_sum::<S, N>(&p.damper, u, zero);
            let c = Vx::<S>::load(&p.damper.constant, u);
            (c - res).store(&mut p.damper.constant, u);
        }
        // segments of the curve as adjusted, for a uniform block of a long table, where the
        // registers look them up
        if S::TABLE16 {
            p.damper.segments = params::Segments::of(&p.damper).map(Box::new);
        }
    }
    let h = E::<S>::from_f64(dt);
    let mut steps = [0u64; N];
    let mut first_obs = [0u64; N];
    for i in 0..N {
        let j = lane(i);
        steps[i] = j.steps;
        first_obs[i] = first_observed(j.measure_start, dt, dec);
    }
    let sub = dec * ANCHOR_STEPS.div_ceil(dec);
    let (obs_all, obs_any) = Fixed::<E<S>, N>::observed_ranges(&steps, &first_obs);
    Fixed {
        obs_all,
        obs_any,
        p,
        steps,
        first_obs,
        dt,
        h: [h, h * E::<S>::from_f64(0.5), h / E::<S>::from_f64(6.0)],
        dec,
        sub,
    }
}

/// The block's lanes at `t = 0`: at rest on the road's start, with the road term and the
/// observers of every lane (`welch`: the lanes with a Welch observer).
fn block_lanes<S: Simd, const N: usize>(
    jobs: &[Job],
    idx: &[usize],
    profile: Profile,
    fx: &Fixed<S::E, N>,
    welch: [bool; N],
) -> Lanes<S::E, N> {
    let lane = |i: usize| block_lane(jobs, idx, i);
    let excitations: Vec<&Excitation> = (0..N).map(|i| &lane(i).excitation).collect();
    let road = RoadGen::<N>::new(&excitations, fx.dt);
    let (z0, v0) = road.exact(0.0);
    let harmonic = lane(0).observers.harmonic.map(|(_, k)| {
        let mut f = [0.0; N];
        for (i, x) in f.iter_mut().enumerate() {
            *x = lane(i).observers.harmonic.map(|h| h.0).unwrap_or(0.0);
        }
        (f, k)
    });
    let histogram = lane(0).observers.histogram.map(|(bins, _, _)| {
        let mut lo = [0.0; N];
        let mut hi = [0.0; N];
        for i in 0..N {
            let (_, l, u) = lane(i).observers.histogram.unwrap_or((bins, 0.0, 1.0));
            lo[i] = l;
            hi[i] = u;
        }
        (bins, lo, hi)
    });
    let zero = [S::E::ZERO; N];
    let mut ln = Lanes {
        st: State {
            zs: zero,
            vs: zero,
            zu: zero,
            vu: zero,
            fh: zero,
        },
        road_z: z0.map(S::E::from_f64),
        road_v: v0.map(S::E::from_f64),
        road_term: zero,
        step: StepRoad::zero(),
        road,
        obs: LaneObservers::new(ObserverSetup {
            harmonic,
            interval: fx.dec as f64 * fx.dt,
            histogram,
            lift_off: std::array::from_fn(|i| lane(i).system.tire.lift_off as u64),
            wheel_load: fx.p.wheel_load.map(Real::to_f64),
            contact: fx.p.contact_threshold.map(Real::to_f64),
            active: Response::ALL.map(|r| lane(0).observers.wants(r)),
            spectral: welch,
        }),
        tripped: false,
        alive: [true; N],
        all_alive: true,
        diverged: [None; N],
    };
    for u in 0..N / S::W {
        let (z, v) = (&ln.road_z, &ln.road_v);
        let r: Vx<S> = match (profile.general, profile.tire_damping) {
            (true, _) => kernel::road_term::<S, N, true, true>(&fx.p, u, u, z, v),
            (false, true) => kernel::road_term::<S, N, false, true>(&fx.p, u, u, z, v),
            (false, false) => kernel::road_term::<S, N, false, false>(&fx.p, u, u, z, v),
        };
        r.store(&mut ln.road_term, u);
    }
    ln
}

/// Runs the block to its last lane's end in checked chunks: a chunk whose divergence flag
/// trips is replayed from its snapshot with the reference's exact per-step test. Feeds the
/// Welch observers after each accepted chunk and the progress hook as it goes; stops early
/// when every lane diverged or the batch is abandoned.
fn integrate<S: Simd, D: Simd<E = f64>, const N: usize, T: Target>(
    jobs: &[Job],
    idx: &[usize],
    profile: Profile,
    fx: &Fixed<S::E, N>,
    ln: &mut Lanes<S::E, N>,
    spectral: &mut [Option<SpectralObserver>],
) {
    // one set of parameters for every lane (a map over the excitation only)?
    let uniform = (1..idx.len()).all(|i| jobs[idx[i]].system == jobs[idx[0]].system);
    let last = fx.steps.iter().copied().max().unwrap_or(0);
    let welch = spectral.iter().any(Option::is_some);
    let chunk = fx.sub * if welch { CHECK_SUBS } else { CHECK_SUBS_LONG };
    let mut n = 0;
    // variant-steps this block has reported to the progress hook
    let mut reported = 0u64;
    let planned: u64 = idx.iter().map(|&i| jobs[i].steps).sum();
    while n < last {
        let n1 = (n + chunk).min(last);
        let snapshot = ln.clone();
        ln.tripped = false;
        isa::span::<T, S, D, N>(profile, uniform, fx, ln, n, n1, false);
        if kernel::flagged(fx, ln, n) {
            *ln = snapshot;
            isa::span::<T, S, D, N>(profile, uniform, fx, ln, n, n1, true);
        }
        n = n1;
        ln.obs.drain_spectra(spectral);
        kernel::retire(fx, ln, n);
        let now: u64 = idx.iter().map(|&i| jobs[i].steps.min(n)).sum();
        super::progress::stepped(now - reported);
        reported = now;
        // every lane diverged, or the batch is abandoned (its results are discarded)
        if !ln.alive.iter().any(|&a| a) || super::progress::abandoning() {
            break;
        }
    }
    // diverged lanes end early: their planned steps count as done
    super::progress::stepped(planned - reported);
    super::progress::finished(idx.len() as u64);
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn segment_sum_is_the_hinge_sum_on_avx512() {
        #[cfg(target_arch = "x86_64")]
        if Isa::Avx512.testable("segment_sum_is_the_hinge_sum_on_avx512") {
            // the kernel's search against the scalar mirror of params' tests, on registers of
            // 8 lanes, across every segment and beyond both ends
            let h = params::Hinges::table(&params::tests::DISTINCT_V, &params::tests::DISTINCT_F);
            let t = params::tests::segments(&h).unwrap();
            let lanes = params::LaneHinges::<f64, 8>::new(&vec![h.clone(); 8]);
            for j in 0..2000 {
                let x: [f64; 8] =
                    std::array::from_fn(|k| -1.6 + 3.2 * (8 * j + k) as f64 / 16_000.0);
                let mut seg = [0.0; 8];
                let mut hin = [0.0; 8];
                // SAFETY of the intrinsics: the CPU has AVX-512 (checked above)
                kernel::segment_sum::<Avx512D>(&t, Vx::load(&x, 0)).store(&mut seg, 0);
                kernel::hinge_sum::<Avx512D, 8>(&lanes, 0, Vx::load(&x, 0)).store(&mut hin, 0);
                for k in 0..8 {
                    assert_eq!(
                        seg[k],
                        params::tests::segment_eval(&t, x[k]),
                        "x = {}",
                        x[k]
                    );
                    assert!((seg[k] - hin[k]).abs() < 1e-14 * 2000.0, "x = {}", x[k]);
                }
            }
        }
    }

    #[test]
    fn first_observed_sample_is_the_references() {
        // the reference: t = done · dt >= measure_start - 1e-12, done a multiple of dec
        let dt = 0.00025;
        for &(ms, dec) in &[(0.0, 4u64), (12.5, 4), (12.5, 1), (3.3333, 7), (1e-13, 3)] {
            let got = first_observed(ms, dt, dec);
            let want = (0..)
                .map(|j: u64| j * dec)
                .find(|&d| d as f64 * dt >= ms - 1e-12)
                .unwrap();
            assert_eq!(got, want, "measure_start {ms}, decimation {dec}");
        }
        assert_eq!(first_observed(12.5, dt, 4), 50_000);
        assert_eq!(first_observed(f64::NAN, dt, 4), u64::MAX);
    }
}
