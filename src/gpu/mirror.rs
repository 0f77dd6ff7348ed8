//! The CPU f32 engine that mirrors the GPU shader (`shaders/*.wgsl`) operation for operation:
//! the same f32 parameters ([`crate::gpu::pack`]), the same exact integer road phase
//! ([`crate::gpu::phase`]), the same polynomial `sin`/`cos`/`tanh`, the same chunked partial
//! sums and the same host reduction ([`crate::gpu::reduce`]). It is what the GPU engine is
//! tested against cell by cell, and a CPU engine of its own (`cpu-f32-mirror`).
//!
//! Differences that remain: a GPU compiler may fuse `a * b + c` into one FMA and may compute a
//! division with an approximate reciprocal (the one division is in `tanh`); both move results
//! by an ulp or so per operation.

// The polynomial constants are written exactly as in the shader, digits and all, so both sides
// round the same decimal to f32.
#![allow(clippy::excessive_precision, clippy::approx_constant)]

use crate::engine::{Job, VariantResult};
use crate::gpu::layout::*;
use crate::gpu::pack::Batch;
use crate::gpu::pack::Schedule;
use crate::gpu::phase::{phase_at, PhaseState};
use crate::gpu::reduce::{fold_chunk, Accumulator, ChunkPartial};
use rayon::prelude::*;

const TURN_RAD: f32 = 1.4629180792671596e-9;
const TAU: f32 = std::f32::consts::TAU;
const RUNAWAY_DISPLACEMENT: f32 = 10.0;
const RUNAWAY_VELOCITY: f32 = 1000.0;

/// `(sin θ, cos θ)` of `θ = 2π p / 2^32` (`sincos_turns` of `shaders/fmath.wgsl`).
#[inline]
pub fn sincos_turns(p: u32) -> (f32, f32) {
    let q = p.wrapping_add(0x2000_0000) >> 30;
    let r = p.wrapping_sub(q << 30) as i32;
    let x = r as f32 * TURN_RAD;
    let z = x * x;
    let s = ((-1.9515295891e-4 * z + 8.3321608736e-3) * z - 1.6666654611e-1) * z * x + x;
    let c = ((2.443315711809948e-5 * z - 1.388731625493765e-3) * z + 4.166664568298827e-2) * z * z
        - 0.5 * z
        + 1.0;
    match q {
        0 => (s, c),
        1 => (c, -s),
        2 => (-s, -c),
        _ => (-c, s),
    }
}

/// `(sin φ, cos φ)` of sine road `sg` at half step `j` from the exact phase (`sine_anchor`).
fn sine_anchor(j: u32, sg: &Segment) -> (f32, f32) {
    let inc = ((sg.d2 as u64) << 32) | sg.d1 as u64;
    let p0 = ((sg.phase_hi as u64) << 32) | sg.phase_lo as u64;
    sincos_turns(phase_at(j, inc, p0))
}

/// One half step on by the segment's rotation (`sine_rotate`).
fn sine_rotate((s, c): (f32, f32), sg: &Segment) -> (f32, f32) {
    (
        s * sg.rot_cos + c * sg.rot_sin,
        c * sg.rot_cos - s * sg.rot_sin,
    )
}

/// `(A sin φ, A 2π f cos φ)` (`sine_road`).
fn sine_road((s, c): (f32, f32), sg: &Segment) -> (f32, f32) {
    (
        sg.amplitude * s,
        sg.amplitude * ((TAU * sg.start_frequency) * c),
    )
}

/// `e^x` for `x` in [1, 20] (`exp_f`).
#[inline]
fn exp_f(x: f32) -> f32 {
    let n = (x * 1.4426950408889634 + 0.5).floor();
    let mut r = x - n * 0.693359375;
    r -= n * -2.12194440e-4;
    let z = r * r;
    let p = (((((1.9875691500e-4 * r + 1.3981999507e-3) * r + 8.3334519073e-3) * r
        + 4.1665795894e-2)
        * r
        + 1.6666665459e-1)
        * r
        + 5.0000001201e-1)
        * z
        + r
        + 1.0;
    p * 2f32.powi(n as i32)
}

/// `tanh x` (`tanh_f`).
#[inline]
pub fn tanh_f(x: f32) -> f32 {
    let a = x.abs();
    if a < 0.625 {
        let z = x * x;
        return ((((-5.70498872745e-3 * z + 2.06390887954e-2) * z - 5.37397155531e-2) * z
            + 1.33314422036e-1)
            * z
            - 3.33332819422e-1)
            * z
            * x
            + x;
    }
    if a > 9.0 {
        return x.signum();
    }
    let e = exp_f(2.0 * a);
    let t = 1.0 - 2.0 / (e + 1.0);
    if x < 0.0 {
        -t
    } else {
        t
    }
}

#[derive(Clone, Copy)]
struct Y {
    zs: f32,
    vs: f32,
    zu: f32,
    vu: f32,
    fh: f32,
    u: f32,
}

struct Forces {
    damper: f32,
    tire: f32,
    acc_s: f32,
    acc_u: f32,
}

/// One invocation of the kernel: a variant's parameters and private state.
struct Kernel<'a> {
    p: &'a Params,
    b: &'a Batch,
    seg: [PhaseState; MAX_SEGMENTS],
    n_samples: u32,
    n_lifted: u32,
    n_bump: u32,
    st_min: [f32; 7],
    st_max: [f32; 7],
    st_sum: [f32; 7],
    st_sq: [f32; 7],
    proj: Vec<f32>,
    rec: Vec<u32>,
    hist: Vec<u32>,
}

impl Kernel<'_> {
    fn has(&self, f: u32) -> bool {
        self.p.flags & f != 0
    }

    fn table_eval(&self, first: u32, len: u32, x: f32) -> f32 {
        let t = &self.b.tables;
        let last = len - 2;
        let mut i = 0u32;
        for s in [64u32, 32, 16, 8, 4, 2, 1] {
            let k = i + s;
            if k <= last && t[(first + k.min(last)) as usize][0] <= x {
                i = k;
            }
        }
        let p = t[(first + i) as usize];
        p[1] + p[2] * (x - p[0])
    }

    fn spring_force(&self, x: f32) -> f32 {
        let p = self.p;
        let mut f = if let (true, Some(t)) = (self.has(F_SPRING_TABLE), &self.b.uniform_spring) {
            t.eval(x)
        } else if self.has(F_SPRING_TABLE) {
            self.table_eval(p.spring_table, p.spring_table_len, x)
        } else {
            p.spring_rate * x
        };
        let d = (x - p.bump_gap).max(0.0);
        f += d * (p.bump_stiffness + p.bump_progression * d * d);
        f += p.hard_stiffness * (x - p.hard_compression).max(0.0);
        f -= p.rebound_stiffness * (p.rebound_compression - x).max(0.0);
        f - p.spring_offset
    }

    fn damper_static(&self, v: f32, u: f32) -> f32 {
        let p = self.p;
        match p.flags & F_DAMPER_MASK {
            DAMPER_LINEAR => p.damper_c_low * v,
            DAMPER_BILINEAR => {
                let vc = v.max(-p.damper_v_knee).min(p.damper_v_knee);
                p.damper_c_high * v + (p.damper_c_low - p.damper_c_high) * vc
            }
            DAMPER_TABLE if self.b.uniform_damper.is_some() => {
                self.b.uniform_damper.as_ref().map_or(0.0, |t| t.eval(v))
            }
            kind => {
                let fs = self.table_eval(p.damper_table, p.damper_table_len, v);
                if kind == DAMPER_TABLE {
                    fs
                } else {
                    fs + u * (self.table_eval(p.firm_table, p.firm_table_len, v) - fs)
                }
            }
        }
    }

    fn friction(&self, v: f32) -> f32 {
        if self.has(F_FRICTION) {
            self.p.friction_force * tanh_f(v * self.p.inv_friction_velocity)
        } else {
            0.0
        }
    }

    fn tire_force(&self, dz: f32, dv: f32) -> f32 {
        let f = self.p.tire_stiffness * dz + self.p.tire_damping * dv;
        if self.has(F_LIFT_OFF) {
            f.max(-self.p.wheel_load)
        } else {
            f
        }
    }

    fn forces(&self, y: &Y, road: (f32, f32)) -> Forces {
        let defl = y.zu - y.zs;
        let vc = y.vu - y.vs;
        let fs = self.spring_force(defl);
        let fv = if self.has(F_HYSTERESIS) {
            y.fh
        } else {
            self.damper_static(vc, y.u)
        };
        let fd = fv + self.friction(vc);
        let ft = self.tire_force(road.0 - y.zu, road.1 - y.vu);
        Forces {
            damper: fd,
            tire: ft,
            acc_s: (fs + fd) * self.p.inv_sprung_mass,
            acc_u: (ft - fs - fd) * self.p.inv_unsprung_mass,
        }
    }

    fn deriv(&self, j: u32, y: &Y, road: (f32, f32)) -> Y {
        let f = self.forces(y, road);
        let mut d = Y {
            zs: y.vs,
            vs: f.acc_s,
            zu: y.vu,
            vu: f.acc_u,
            fh: 0.0,
            u: 0.0,
        };
        if self.has(F_HYSTERESIS) {
            let vc = y.vu - y.vs;
            d.fh = (self.damper_static(vc, y.u) - y.fh) * self.p.inv_hysteresis_time;
        }
        if self.has(F_CONTROL) {
            let cmd = if j >= self.p.control_half_step {
                self.p.control_command
            } else {
                self.p.control_initial
            };
            d.u = (cmd - y.u) * self.p.inv_response_time;
        }
        d
    }

    fn rk4(&self, j: u32, y: &Y, r0: (f32, f32), r1: (f32, f32), r2: (f32, f32)) -> Y {
        let axpy = |y: &Y, a: f32, k: &Y| Y {
            zs: y.zs + a * k.zs,
            vs: y.vs + a * k.vs,
            zu: y.zu + a * k.zu,
            vu: y.vu + a * k.vu,
            fh: y.fh + a * k.fh,
            u: y.u + a * k.u,
        };
        let k1 = self.deriv(j, y, r0);
        let k2 = self.deriv(j + 1, &axpy(y, self.p.half_h, &k1), r1);
        let k3 = self.deriv(j + 1, &axpy(y, self.p.half_h, &k2), r1);
        let k4 = self.deriv(j + 2, &axpy(y, self.p.h, &k3), r2);
        let s = self.p.sixth_h;
        let c = |y: f32, a: f32, b: f32, c: f32, d: f32| y + s * (a + 2.0 * (b + c) + d);
        Y {
            zs: c(y.zs, k1.zs, k2.zs, k3.zs, k4.zs),
            vs: c(y.vs, k1.vs, k2.vs, k3.vs, k4.vs),
            zu: c(y.zu, k1.zu, k2.zu, k3.zu, k4.zu),
            vu: c(y.vu, k1.vu, k2.vu, k3.vu, k4.vu),
            fh: c(y.fh, k1.fh, k2.fh, k3.fh, k4.fh),
            u: c(y.u, k1.u, k2.u, k3.u, k4.u),
        }
    }

    fn segments(&self) -> &[Segment] {
        let a = self.p.segment_first as usize;
        &self.b.segments[a..a + self.p.segment_count as usize]
    }

    fn advance_segments(&mut self, j: u32) {
        let a = self.p.segment_first as usize;
        for i in 0..self.p.segment_count as usize {
            let sg = &self.b.segments[a + i];
            if j >= sg.j_start {
                let dd = ((sg.dd2 as u128) << 64) | ((sg.dd1 as u128) << 32) | sg.dd0 as u128;
                self.seg[i].step(dd);
            }
        }
    }

    fn road_at(&self, j: u32) -> (f32, f32) {
        let (mut z, mut v) = (0.0f32, 0.0f32);
        for (i, sg) in self.segments().iter().enumerate() {
            if j >= sg.j_start && j <= sg.j_end {
                let (s, c) = sincos_turns(self.seg[i].hi());
                let tau = (j - sg.j_start) as f32 * self.p.half_h + sg.tau_start;
                let (mut w, mut dw) = (1.0f32, 0.0f32);
                if sg.taper > 0.0 {
                    let to_end = (sg.j_end - j) as f32 * self.p.half_h + sg.tau_end;
                    let rising = tau < sg.taper;
                    if rising || to_end < sg.taper {
                        let edge = if rising { tau } else { to_end };
                        let (ts, tc) = sincos_turns((edge.max(0.0) * sg.taper_turns) as u32);
                        w = 0.5 * (1.0 - tc);
                        dw = if rising {
                            sg.taper_slope
                        } else {
                            -sg.taper_slope
                        } * ts;
                    }
                }
                let f = sg.start_frequency + sg.rate * tau;
                z += sg.amplitude * w * s;
                v += sg.amplitude * (dw * s + w * (TAU * f) * c);
            }
        }
        let a = self.p.harmonic_first as usize;
        for hm in &self.b.harmonics[a..a + self.p.harmonic_count as usize] {
            let inc = ((hm.inc_hi as u64) << 32) | hm.inc_lo as u64;
            let p0 = ((hm.phase_hi as u64) << 32) | hm.phase_lo as u64;
            let (s, c) = sincos_turns(phase_at(j, inc, p0));
            z += hm.amplitude * s;
            v += hm.amp_velocity * c;
        }
        (z, v)
    }

    fn add_proj(&mut self, row: usize, b: f32, vals: &[f32; 8]) {
        let o = row * CHANNELS;
        for (p, v) in self.proj[o..o + 8].iter_mut().zip(vals) {
            *p += b * v;
        }
    }

    fn observe(&mut self, n: u32, y: &Y, road: (f32, f32)) {
        let f = self.forces(y, road);
        let defl = y.zu - y.zs;
        let vals = [road.0, y.zs, y.zu, f.acc_s, f.acc_u, defl, f.tire, f.damper];
        let lifted = self.has(F_LIFT_OFF) && f.tire <= -self.p.wheel_load;
        let bump = defl > self.p.bump_gap || defl > self.p.hard_compression;
        if self.has(F_RECORD) && (self.n_samples as usize) < self.b.rec_capacity {
            for v in vals {
                self.rec.push(v.to_bits());
            }
            self.rec.push(lifted as u32 | (bump as u32) << 1);
        }
        self.n_samples += 1;
        self.n_lifted += lifted as u32;
        self.n_bump += bump as u32;
        for c in 0..7 {
            let x = vals[c + 1];
            self.st_min[c] = self.st_min[c].min(x);
            self.st_max[c] = self.st_max[c].max(x);
            self.st_sum[c] += x;
            self.st_sq[c] += x * x;
        }
        if self.has(F_HARMONIC) {
            let (s1, c1) = sincos_turns(phase_at(
                n,
                ((self.p.fit_inc_hi as u64) << 32) | self.p.fit_inc_lo as u64,
                0,
            ));
            self.add_proj(0, 1.0, &vals);
            let (mut ck, mut sk) = (c1, s1);
            for k in 0..self.b.shader_harmonics {
                self.add_proj(1 + 2 * k, ck, &vals);
                self.add_proj(2 + 2 * k, sk, &vals);
                let cn = ck * c1 - sk * s1;
                sk = sk * c1 + ck * s1;
                ck = cn;
            }
        }
        if self.has(F_HISTOGRAM) {
            let p = self.p;
            if defl < p.hist_lo {
                self.hist[0] += 1;
            } else if defl >= p.hist_hi {
                self.hist[1] += 1;
            } else {
                let b = (((defl - p.hist_lo) * p.hist_scale) as u32).min(p.hist_bins - 1);
                self.hist[2 + b as usize] += 1;
            }
        }
    }

    fn reset_chunk(&mut self) {
        self.n_samples = 0;
        self.n_lifted = 0;
        self.n_bump = 0;
        self.st_min = [3.0e38; 7];
        self.st_max = [-3.0e38; 7];
        self.st_sum = [0.0; 7];
        self.st_sq = [0.0; 7];
        self.proj.iter_mut().for_each(|v| *v = 0.0);
        self.rec.clear();
    }

    /// This dispatch's partial sums, as the kernel hands them to `fold_accumulator`.
    fn partial(&self, n: u32, status: u32) -> ChunkPartial {
        ChunkPartial {
            steps: n,
            status,
            samples: self.n_samples,
            lifted: self.n_lifted,
            bump: self.n_bump,
            min: self.st_min,
            max: self.st_max,
            sum: self.st_sum,
            sq: self.st_sq,
            proj: if self.has(F_HARMONIC) {
                self.proj.clone()
            } else {
                Vec::new()
            },
        }
    }
}

/// Runs variant `index` of `batch` through the kernel's chunks, as the device would.
fn simulate(batch: &Batch, index: usize, job: &Job) -> crate::Result<VariantResult> {
    let p = &batch.params[index];
    let nb = 2 * batch.shader_harmonics + 1;
    let mut k = Kernel {
        p,
        b: batch,
        seg: [PhaseState::default(); MAX_SEGMENTS],
        n_samples: 0,
        n_lifted: 0,
        n_bump: 0,
        st_min: [0.0; 7],
        st_max: [0.0; 7],
        st_sum: [0.0; 7],
        st_sq: [0.0; 7],
        proj: vec![0.0; nb * CHANNELS],
        rec: Vec::new(),
        hist: vec![0; batch.hist_stride],
    };
    let first = p.segment_first as usize;
    for (i, sg) in batch.segments[first..first + p.segment_count as usize]
        .iter()
        .enumerate()
    {
        k.seg[i] = PhaseState::from_words([sg.phase_hi, sg.phase_lo, sg.d2, sg.d1, sg.d0]);
    }
    let mut acc = Accumulator::new(job)?;
    // the variant's accumulator words, as they stay in device memory across dispatches
    let mut words = vec![0u32; batch.acc_stride];
    let mut y = Y {
        zs: 0.0,
        vs: 0.0,
        zu: 0.0,
        vu: 0.0,
        fh: 0.0,
        u: if k.has(F_CONTROL) {
            p.control_initial
        } else {
            0.0
        },
    };
    let mut n = 0u32;
    let mut status = 0u32;
    let mut road = (0.0, 0.0);
    // the sine road of a batch whose every road is one sine: (sin φ, cos φ) by rotation,
    // re-anchored from the exact phase every SINE_ANCHOR_STEPS steps (the kernel's SINE_ROAD)
    let sine = batch
        .sine_road()
        .then(|| batch.segments[p.segment_first as usize]);
    let mut sc = (0.0f32, 1.0f32);
    for c in 0..batch.chunks() {
        k.reset_chunk();
        if c == 0 {
            road = match &sine {
                Some(sg) => {
                    sc = sine_anchor(0, sg);
                    sine_road(sc, sg)
                }
                None => k.road_at(0),
            };
            if p.sample_start == 0 {
                k.observe(0, &y, road);
            }
        }
        let end = (batch.chunk_end(c) as u32).min(p.steps);
        while n < end && status == 0 {
            let j = 2 * n;
            let (r1, r2) = match &sine {
                Some(sg) => {
                    let s1 = sine_rotate(sc, sg);
                    sc = sine_rotate(s1, sg);
                    (sine_road(s1, sg), sine_road(sc, sg))
                }
                None => {
                    k.advance_segments(j);
                    let r1 = k.road_at(j + 1);
                    k.advance_segments(j + 1);
                    (r1, k.road_at(j + 2))
                }
            };
            y = k.rk4(j, &y, road, r1, r2);
            road = r2;
            n += 1;
            if let (Some(sg), true) = (&sine, n.is_multiple_of(SINE_ANCHOR_STEPS)) {
                // the rotation's rounding put back from the exact phase (the kernel does it
                // after its run of steps, before the state check and the sample)
                sc = sine_anchor(2 * n, sg);
                road = sine_road(sc, sg);
            }
            // the kernel checks the state where a run of steps ends: at a sample, at the
            // dispatch's end
            let sample = n >= p.sample_start && (n - p.sample_start).is_multiple_of(p.decimation);
            let anchored = sine.is_some() && n.is_multiple_of(SINE_ANCHOR_STEPS);
            if sample || n == end || anchored {
                let ok = y.zs.abs() < RUNAWAY_DISPLACEMENT
                    && y.zu.abs() < RUNAWAY_DISPLACEMENT
                    && y.vs.abs() < RUNAWAY_VELOCITY
                    && y.vu.abs() < RUNAWAY_VELOCITY
                    && [y.zs, y.vs, y.zu, y.vu, y.fh, y.u]
                        .iter()
                        .all(|v| v.is_finite());
                if !ok {
                    status = STATUS_DIVERGED;
                    break;
                }
                if sample {
                    k.observe(n, &y, road);
                }
            }
        }
        fold_chunk(&mut words, c == 0, &k.partial(n, status));
        if k.has(F_RECORD) {
            acc.add_records(index, p, job.dt, k.n_samples, &k.rec)?;
        }
        if status != 0 || n >= p.steps {
            break;
        }
    }
    let hist = (batch.hist_stride > 0).then_some(&k.hist[..]);
    acc.finish(index, job, p, &words, hist)
}

/// The CPU engine that reproduces the GPU shader's f32 arithmetic (multi-threaded).
#[derive(Debug, Clone, Copy, Default)]
pub struct MirrorF32Engine;

impl MirrorF32Engine {
    /// The engine.
    pub fn new() -> Self {
        Self
    }
}

impl crate::engine::Engine for MirrorF32Engine {
    fn name(&self) -> String {
        "cpu-f32-mirror".into()
    }

    /// Runs a batch in parallel; results in the order of `jobs`.
    fn run(&self, jobs: &[Job]) -> crate::Result<Vec<VariantResult>> {
        // Welch spectra stream from each chunk's samples, as for the GPU (reduce::Accumulator).
        let batch = Batch::new(jobs, &Schedule::MIRROR)?;
        jobs.par_iter()
            .enumerate()
            .map(|(i, j)| {
                // an abandoned batch stops before its next variant (its results are discarded)
                if crate::engine::progress::abandoning() {
                    return Err(crate::Error::Abandoned);
                }
                let r = simulate(&batch, i, j);
                crate::engine::progress::stepped(j.steps);
                crate::engine::progress::finished(1);
                r
            })
            .collect()
    }

    fn tabulated_roads(&self) -> bool {
        false
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn polynomial_sin_cos_tanh_are_accurate() {
        let mut worst: f64 = 0.0;
        for i in 0..100_000u64 {
            let p = (i.wrapping_mul(2_654_435_761) % (1u64 << 32)) as u32;
            let a = p as f64 * std::f64::consts::TAU / 4_294_967_296.0;
            let (s, c) = sincos_turns(p);
            worst = worst
                .max((s as f64 - a.sin()).abs())
                .max((c as f64 - a.cos()).abs());
        }
        assert!(worst < 2.5e-7, "sin/cos worst error {worst:e}");
        let mut worst: f64 = 0.0;
        for i in -20_000..20_000 {
            let x = i as f32 * 6e-4;
            worst = worst.max((tanh_f(x) as f64 - (x as f64).tanh()).abs());
        }
        assert!(worst < 3e-7, "tanh worst error {worst:e}");
        assert_eq!(tanh_f(12.0), 1.0);
        assert_eq!(tanh_f(-12.0), -1.0);
    }

    /// Every decimal constant of the shader's math library (`shaders/fmath.wgsl`) is written,
    /// digits and all, in this mirror: a coefficient changed on one side fails here.
    #[test]
    fn the_mirror_has_every_constant_of_the_shaders_math() {
        let mirror = include_str!("mirror.rs");
        let code = |src: &'static str| -> String {
            src.lines()
                .map(|l| l.split("//").next().unwrap_or(""))
                .collect::<Vec<_>>()
                .join("\n")
        };
        let wgsl = code(crate::gpu::pipeline::FMATH_WGSL);
        let literals: Vec<&str> = wgsl
            .split(|c: char| !(c.is_ascii_digit() || c == '.' || c == 'e' || c == '-'))
            .map(|t| t.trim_start_matches('-'))
            .filter(|t| t.contains('.') && t.starts_with(|c: char| c.is_ascii_digit()))
            .collect();
        assert!(literals.len() >= 20, "{literals:?}");
        for lit in literals {
            // 2π is std's TAU in the mirror
            if lit == "6.283185307179586" {
                continue;
            }
            assert!(
                mirror.contains(lit),
                "{lit} of fmath.wgsl is not in the mirror"
            );
        }
    }
}
