//! Road inputs of a block, step by step, without a transcendental call per step.
//!
//! RK4 needs the road at `t`, `t + h/2` and `t + h`; the value at `t` is the previous step's
//! end. For a sine `z_r = A sin θ`, `θ = 2π f t + φ`, the pair `(S, C) = A (sin θ, cos θ)` is
//! advanced by rotations:
//!
//! ```text
//! S(θ + δ) = S cos δ + C sin δ,   C(θ + δ) = C cos δ - S sin δ,   δ = 2π f h (or h/2)
//! ```
//!
//! and re-anchored exactly (the reference's own formula, `sin_cos(2π frac(f t) + φ)`) every
//! [`super::kernel::ANCHOR_STEPS`] steps, so rounding grows over at most that many rotations
//! (relative error below 1e-13, typically 1e-15). Road velocity is `ż_r = 2π f C`.
//!
//! Lanes that share frequency and phase (a stepped-sine map sorted by frequency: every
//! amplitude of one frequency) share one unit rotation, scaled per lane by `A`: two products
//! per step and lane instead of six. A block of many frequencies rotates a unit pair per lane
//! with the same operations in the same order (no fused multiply-add), so a lane's road, and
//! so its result, is the same to the bit whichever lanes share its block: a run's arrays do
//! not depend on its batch size or on how a sweep is sharded. Other excitations (chirps, random roads) are evaluated
//! exactly as the scalar engine evaluates them (`Excitation::eval`), once per block when all
//! lanes share the excitation, else once per lane.

use super::lanes::{Real, Simd, Vx};
use crate::excitation::Excitation;
use std::f64::consts::TAU;

/// The road values one step needs besides its start, for every lane of a block.
#[derive(Debug, Clone, Copy)]
pub struct StepRoad<E, const N: usize> {
    /// Displacement at `t + h/2` (m).
    pub z_mid: [E; N],
    /// Displacement at `t + h` (m).
    pub z_end: [E; N],
    /// Velocity at `t + h/2` (m/s), when the tire has damping.
    pub v_mid: [E; N],
    /// Velocity at `t + h` (m/s).
    pub v_end: [E; N],
}

impl<E: Real, const N: usize> StepRoad<E, N> {
    /// All zero.
    pub fn zero() -> Self {
        Self {
            z_mid: [E::ZERO; N],
            z_end: [E::ZERO; N],
            v_mid: [E::ZERO; N],
            v_end: [E::ZERO; N],
        }
    }
}

/// Exact sine road at time `t` (s): the reference's formula.
#[inline]
fn sine_at(frequency: f64, phase: f64, t: f64) -> (f64, f64) {
    let cycles = frequency * t;
    let ang = TAU * (cycles - cycles.floor()) + phase;
    ang.sin_cos()
}

/// Per-lane sine rotation state: the unit pair `(sin θ, cos θ)` of every lane, scaled by its
/// amplitude on the way out, as [`SharedSine`] does for a group.
#[derive(Debug, Clone)]
pub struct LaneSine<const N: usize> {
    amplitude: [f64; N],
    frequency: [f64; N],
    phase: [f64; N],
    /// `A · 2π · f`, as the reference multiplies (m/s).
    amplitude_velocity: [f64; N],
    s: [f64; N],
    c: [f64; N],
    half_cos: [f64; N],
    half_sin: [f64; N],
    full_cos: [f64; N],
    full_sin: [f64; N],
    /// Scratch: displacements at mid- and end-step, velocities at mid- and end-step.
    tmp: [[f64; N]; 4],
}

/// One unit rotation shared by a contiguous range of lanes (one frequency and phase).
#[derive(Debug, Clone)]
pub struct SineGroup {
    lanes: std::ops::Range<usize>,
    frequency: f64,
    phase: f64,
    s: f64,
    c: f64,
    half: (f64, f64),
    full: (f64, f64),
}

/// Lanes in groups that share frequency and phase, each lane with its amplitude.
#[derive(Debug, Clone)]
pub struct SharedSine<const N: usize> {
    amplitude: [f64; N],
    /// `A · 2π · f`, as the reference multiplies (m/s).
    amplitude_velocity: [f64; N],
    groups: Vec<SineGroup>,
}

/// The road generator of a block.
#[derive(Debug, Clone)]
pub enum RoadGen<const N: usize> {
    /// A sine per lane.
    LaneSine(Box<LaneSine<N>>),
    /// Sines shared by groups of lanes (at most `N / 8` groups).
    SharedSine(Box<SharedSine<N>>),
    /// One excitation of any kind for every lane, evaluated exactly.
    SharedEval(Box<Excitation>),
    /// Several excitations, each evaluated exactly once per road time and handed to the lanes
    /// of its class (`class[i]` indexes `distinct`; padding lanes repeat the last).
    LaneEval {
        /// The distinct excitations of the block.
        distinct: Vec<Excitation>,
        /// Lane `i` runs `distinct[class[i]]`.
        class: Box<[usize; N]>,
    },
}

/// Rotation by `δ = 2π f d` for a step of `d` seconds: `(cos δ, sin δ)`, reduced in cycles.
fn rotation(frequency: f64, d: f64) -> (f64, f64) {
    let cycles = frequency * d;
    let (s, c) = (TAU * (cycles - cycles.floor())).sin_cos();
    (c, s)
}

impl<const N: usize> RoadGen<N> {
    /// The generator for `excitations` (at most `N`, padded with the last), time step `dt` (s).
    pub fn new(excitations: &[&Excitation], dt: f64) -> Self {
        let lane = |i: usize| excitations[i.min(excitations.len() - 1)];
        let sines: Option<Vec<_>> = (0..N)
            .map(|i| match lane(i) {
                Excitation::Sine(s) => Some(*s),
                _ => None,
            })
            .collect();
        if let Some(s) = sines {
            // contiguous runs of one frequency and phase
            let mut groups: Vec<SineGroup> = vec![];
            for (i, x) in s.iter().enumerate() {
                let same = groups.last().is_some_and(|g| {
                    g.frequency.to_bits() == x.frequency.to_bits()
                        && g.phase.to_bits() == x.phase.to_bits()
                });
                if same {
                    groups.last_mut().expect("checked").lanes.end = i + 1;
                } else {
                    groups.push(SineGroup {
                        lanes: i..i + 1,
                        frequency: x.frequency,
                        phase: x.phase,
                        s: 0.0,
                        c: 1.0,
                        half: rotation(x.frequency, 0.5 * dt),
                        full: rotation(x.frequency, dt),
                    });
                }
            }
            if groups.len() <= (N / 8).max(1) {
                let mut g = SharedSine {
                    amplitude: [0.0; N],
                    amplitude_velocity: [0.0; N],
                    groups,
                };
                for i in 0..N {
                    g.amplitude[i] = s[i].amplitude;
                    g.amplitude_velocity[i] = s[i].amplitude * TAU * s[i].frequency;
                }
                return RoadGen::SharedSine(Box::new(g));
            }
            let mut g = LaneSine {
                amplitude: [0.0; N],
                frequency: [0.0; N],
                phase: [0.0; N],
                amplitude_velocity: [0.0; N],
                s: [0.0; N],
                c: [1.0; N],
                half_cos: [0.0; N],
                half_sin: [0.0; N],
                full_cos: [0.0; N],
                full_sin: [0.0; N],
                tmp: [[0.0; N]; 4],
            };
            for i in 0..N {
                g.amplitude[i] = s[i].amplitude;
                g.frequency[i] = s[i].frequency;
                g.phase[i] = s[i].phase;
                g.amplitude_velocity[i] = s[i].amplitude * TAU * s[i].frequency;
                (g.half_cos[i], g.half_sin[i]) = rotation(s[i].frequency, 0.5 * dt);
                (g.full_cos[i], g.full_sin[i]) = rotation(s[i].frequency, dt);
            }
            return RoadGen::LaneSine(Box::new(g));
        }
        if (1..N).all(|i| lane(i) == lane(0)) {
            RoadGen::SharedEval(Box::new(lane(0).clone()))
        } else {
            let mut distinct: Vec<Excitation> = vec![];
            let mut class = Box::new([0; N]);
            for (i, c) in class.iter_mut().enumerate() {
                *c = match distinct.iter().position(|e| e == lane(i)) {
                    Some(k) => k,
                    None => {
                        distinct.push(lane(i).clone());
                        distinct.len() - 1
                    }
                };
            }
            RoadGen::LaneEval { distinct, class }
        }
    }

    /// Road displacement (m) and velocity (m/s) of every lane at `t` (s), exactly as the
    /// scalar engine evaluates it.
    pub fn exact(&self, t: f64) -> ([f64; N], [f64; N]) {
        let mut z = [0.0; N];
        let mut v = [0.0; N];
        match self {
            RoadGen::LaneSine(g) => {
                for i in 0..N {
                    let (s, c) = sine_at(g.frequency[i], g.phase[i], t);
                    z[i] = g.amplitude[i] * s;
                    v[i] = g.amplitude[i] * TAU * g.frequency[i] * c;
                }
            }
            RoadGen::SharedSine(g) => {
                for grp in &g.groups {
                    let (s, c) = sine_at(grp.frequency, grp.phase, t);
                    for i in grp.lanes.clone() {
                        z[i] = g.amplitude[i] * s;
                        v[i] = g.amplitude_velocity[i] * c;
                    }
                }
            }
            RoadGen::SharedEval(e) => {
                let r = e.eval(t);
                z = [r.z; N];
                v = [r.v; N];
            }
            RoadGen::LaneEval { distinct, class } => {
                let r: Vec<_> = distinct.iter().map(|e| e.eval(t)).collect();
                for i in 0..N {
                    z[i] = r[class[i]].z;
                    v[i] = r[class[i]].v;
                }
            }
        }
        (z, v)
    }

    /// Re-anchors the rotations at step `n` (`t = n dt`).
    pub fn anchor(&mut self, n: u64, dt: f64) {
        let t = n as f64 * dt;
        match self {
            RoadGen::LaneSine(g) => {
                for i in 0..N {
                    (g.s[i], g.c[i]) = sine_at(g.frequency[i], g.phase[i], t);
                }
            }
            RoadGen::SharedSine(g) => {
                for grp in &mut g.groups {
                    (grp.s, grp.c) = sine_at(grp.frequency, grp.phase, t);
                }
            }
            RoadGen::SharedEval(_) | RoadGen::LaneEval { .. } => {}
        }
    }

    /// Road at the middle and end of step `n` (from `t = n dt`) into `out`; advances the
    /// rotations (`D`: the f64 register they run in). `TC`: velocities are needed (tire
    /// damping).
    #[inline(always)]
    pub fn step<E: Real, D: Simd<E = f64>, const TC: bool>(
        &mut self,
        n: u64,
        dt: f64,
        out: &mut StepRoad<E, N>,
    ) {
        match self {
            RoadGen::SharedSine(g) => {
                for grp in &mut g.groups {
                    let (hc, hs) = grp.half;
                    let (fc, fs) = grp.full;
                    let (s, c) = (grp.s, grp.c);
                    let s_mid = s * hc + c * hs;
                    let s_end = s * fc + c * fs;
                    let c_end = c * fc - s * fs;
                    // slices rather than indices: no bounds checks, one vector loop
                    let r = grp.lanes.clone();
                    let amp = &g.amplitude[r.clone()];
                    for ((m, e), &a) in out.z_mid[r.clone()]
                        .iter_mut()
                        .zip(&mut out.z_end[r.clone()])
                        .zip(amp)
                    {
                        *m = E::from_f64(a * s_mid);
                        *e = E::from_f64(a * s_end);
                    }
                    if TC {
                        let c_mid = c * hc - s * hs;
                        let amp = &g.amplitude_velocity[r.clone()];
                        for ((m, e), &a) in out.v_mid[r.clone()]
                            .iter_mut()
                            .zip(&mut out.v_end[r])
                            .zip(amp)
                        {
                            *m = E::from_f64(a * c_mid);
                            *e = E::from_f64(a * c_end);
                        }
                    }
                    grp.s = s_end;
                    grp.c = c_end;
                }
            }
            RoadGen::LaneSine(g) => {
                // the shared rotation's operations, lane by lane: products and sums, no
                // fused multiply-add (see the module's doc)
                for u in 0..N / D::W {
                    let (s, c) = (Vx::<D>::load(&g.s, u), Vx::<D>::load(&g.c, u));
                    let (hc, hs) = (Vx::<D>::load(&g.half_cos, u), Vx::<D>::load(&g.half_sin, u));
                    let (fc, fs) = (Vx::<D>::load(&g.full_cos, u), Vx::<D>::load(&g.full_sin, u));
                    let s_mid = s * hc + c * hs;
                    let s_end = s * fc + c * fs;
                    let c_end = c * fc - s * fs;
                    let a = Vx::<D>::load(&g.amplitude, u);
                    (a * s_mid).store(&mut g.tmp[0], u);
                    (a * s_end).store(&mut g.tmp[1], u);
                    if TC {
                        let av = Vx::<D>::load(&g.amplitude_velocity, u);
                        (av * (c * hc - s * hs)).store(&mut g.tmp[2], u);
                        (av * c_end).store(&mut g.tmp[3], u);
                    }
                    s_end.store(&mut g.s, u);
                    c_end.store(&mut g.c, u);
                }
                for i in 0..N {
                    out.z_mid[i] = E::from_f64(g.tmp[0][i]);
                    out.z_end[i] = E::from_f64(g.tmp[1][i]);
                }
                if TC {
                    for i in 0..N {
                        out.v_mid[i] = E::from_f64(g.tmp[2][i]);
                        out.v_end[i] = E::from_f64(g.tmp[3][i]);
                    }
                }
            }
            RoadGen::SharedEval(e) => {
                let t = n as f64 * dt;
                let m = e.eval(t + 0.5 * dt);
                let d = e.eval(t + dt);
                out.z_mid = [E::from_f64(m.z); N];
                out.z_end = [E::from_f64(d.z); N];
                out.v_mid = [E::from_f64(m.v); N];
                out.v_end = [E::from_f64(d.v); N];
            }
            RoadGen::LaneEval { distinct, class } => {
                let t = n as f64 * dt;
                let r: Vec<_> = distinct
                    .iter()
                    .map(|e| (e.eval(t + 0.5 * dt), e.eval(t + dt)))
                    .collect();
                for i in 0..N {
                    let (m, d) = r[class[i]];
                    out.z_mid[i] = E::from_f64(m.z);
                    out.z_end[i] = E::from_f64(d.z);
                    out.v_mid[i] = E::from_f64(m.v);
                    out.v_end[i] = E::from_f64(d.v);
                }
            }
        }
    }
}

/// The harmonic observers' `(cos θ, sin θ)`, `θ = 2π f t`, at successive output samples
/// `t = j D h`, by rotation through `2π f D h`, re-anchored with the reference's
/// `sin_cos(2π frac(f t))`.
#[derive(Debug, Clone)]
pub struct Basis<const N: usize> {
    frequency: [f64; N],
    /// `(cos, sin)` at the next sample.
    pub c: [f64; N],
    /// See `c`.
    pub s: [f64; N],
    rot_c: [f64; N],
    rot_s: [f64; N],
}

impl<const N: usize> Basis<N> {
    /// Basis at frequencies `f` (Hz) sampled every `interval` s.
    pub fn new(frequency: [f64; N], interval: f64) -> Self {
        let mut b = Self {
            frequency,
            c: [1.0; N],
            s: [0.0; N],
            rot_c: [1.0; N],
            rot_s: [0.0; N],
        };
        for i in 0..N {
            (b.rot_c[i], b.rot_s[i]) = rotation(frequency[i], interval);
        }
        b
    }

    /// Sets the next sample to time `t` (s) exactly.
    pub fn anchor(&mut self, t: f64) {
        for i in 0..N {
            if i > 0 && self.frequency[i].to_bits() == self.frequency[i - 1].to_bits() {
                // lanes of one frequency (a stepped-sine map sorted by frequency): one sin_cos
                (self.s[i], self.c[i]) = (self.s[i - 1], self.c[i - 1]);
                continue;
            }
            let cycles = self.frequency[i] * t;
            let (s, c) = (TAU * (cycles - cycles.floor())).sin_cos();
            self.s[i] = s;
            self.c[i] = c;
        }
    }

    /// The current `(cos, sin)` of lanes `u W ..`.
    #[inline(always)]
    pub fn current<D: Simd<E = f64>>(&self, u: usize) -> (Vx<D>, Vx<D>) {
        (Vx::load(&self.c, u), Vx::load(&self.s, u))
    }

    /// Advances to the next sample.
    #[inline(always)]
    pub fn next<D: Simd<E = f64>>(&mut self) {
        for u in 0..N / D::W {
            let (c, s) = self.current::<D>(u);
            let (rc, rs) = (Vx::<D>::load(&self.rot_c, u), Vx::<D>::load(&self.rot_s, u));
            c.mad(rc, -(s * rs)).store(&mut self.c, u);
            s.mad(rc, c * rs).store(&mut self.s, u);
        }
    }
}
