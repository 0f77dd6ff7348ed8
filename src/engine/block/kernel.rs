//! The block kernel: RK4 over `N` lanes at once, the road, the divergence check and the
//! observers, without a branch per lane.
//!
//! Per lane the equations are those of [`crate::model::System::forces`] (about static
//! equilibrium, compression `x = z_m - z_M`, `v = ż_m - ż_M`):
//!
//! ```text
//! ΔF_t = max(k_t (z_r - z_m) + c_t (ż_r - ż_m), -W)          (-∞ instead of -W when bonded)
//! simple:  F_s + F_d = k x + c_h v + (c_l - c_h) clamp(v, -v_k, v_k)
//! general: F_s = hinges(x) + d (k_b + k_b3 d²) + k_h max(x - x_h, 0) - k_r max(x_r - x, 0) - F_0,
//!          d = max(x - gap, 0);  F_v = hinges(v) (or the lagged state F_h);
//!          F_d = F_v + F_c tanh(v / v_ε)
//! z̈_M = (F_s + F_d) / M,   z̈_m = (ΔF_t - F_s - F_d) / m,   Ḟ_h = (hinges(v) - F_h) / τ
//! ```
//!
//! and the step is the classical RK4 of [`crate::engine::rk4`] with `k = [ż, z̈, …]`, stages at
//! `t`, `t + h/2` (twice) and `t + h`, `s' = s + h/6 (k_1 + 2 (k_2 + k_3) + k_4)`.
//!
//! **Divergence.** The scalar engine stops a variant at the first step after which a
//! displacement reaches 10 m, a velocity 1e3 m/s, or a state is not finite. Here every step
//! compares `max(|z_M|, |z_m|)` and `max(|ż_M|, |ż_m|)` with the limits into a flag (no branch);
//! after each chunk of [`CHECK_SUBS_LONG`] × [`ANCHOR_STEPS`] steps ([`CHECK_SUBS`] × with
//! Welch observers) a lane whose maxima crossed the limits or whose state is not finite (NaN
//! and ∞ persist through the equations) makes the block run the chunk again from a snapshot
//! with the exact per-step check, so the step reported is the reference's.
//!
//! **Layout.** A block's lanes live in memory as structure of arrays (`[E; N]` per quantity);
//! every step walks them in register-wide chunks of `W` lanes (8 f64 with AVX-512). One chunk's
//! step keeps its whole state in registers, and the chunks of a step are independent, so the
//! out-of-order core overlaps them and hides the latency of the RK4 stages (the simple
//! profile's step, about 100 instructions; the general profile's, about 450, fills the
//! out-of-order window by itself: see `docs/cpu-engine.md`).

use super::lanes::{Real, Simd, Vx};
use super::observe::LaneObservers;
use super::params::{LaneHinges, Params, Segments};
use super::road::{RoadGen, StepRoad};
use crate::engine::cpu::{within_runaway_limits, RUNAWAY_DISPLACEMENT, RUNAWAY_VELOCITY};

/// Rotations are re-anchored exactly every this many steps (rounded up to a multiple of the
/// decimation).
pub const ANCHOR_STEPS: u64 = 256;
/// Sub-chunks per divergence check (and snapshot) of a block with Welch observers: their
/// samples are staged until the chunk is accepted, so its length bounds that memory.
pub const CHECK_SUBS: u64 = 4;
/// Sub-chunks per divergence check (and snapshot) of the other blocks: fewer snapshots (a
/// copy of the block's lanes and sums each), longer replays of a flagged chunk (rare).
pub const CHECK_SUBS_LONG: u64 = 16;

/// The lanes `u W .. (u + 1) W` of an array, as a register of `S`.
macro_rules! lanes {
    ($a:expr, $u:expr) => {
        Vx::<S>::load(&$a, $u)
    };
}

/// The state of one chunk: `[z_M (m), ż_M (m/s), z_m (m), ż_m (m/s), F_h (N)]`.
#[derive(Clone, Copy)]
pub struct St<S: Simd> {
    /// Sprung displacement (m).
    pub zs: Vx<S>,
    /// Sprung velocity (m/s).
    pub vs: Vx<S>,
    /// Unsprung displacement (m).
    pub zu: Vx<S>,
    /// Unsprung velocity (m/s).
    pub vu: Vx<S>,
    /// Lagged damper force (N), with hysteresis.
    pub fh: Vx<S>,
}

/// Forces and accelerations of one chunk, as [`crate::model::System::forces`] gives them.
#[derive(Clone, Copy)]
pub struct Forces<S: Simd> {
    /// Suspension deflection `x` (m).
    pub defl: Vx<S>,
    /// Damper force (N).
    pub fd: Vx<S>,
    /// Dynamic tire force (N).
    pub ft: Vx<S>,
    /// Sprung acceleration (m/s²).
    pub acc_s: Vx<S>,
    /// Unsprung acceleration (m/s²).
    pub acc_u: Vx<S>,
}

/// Dynamic tire force `ΔF_t = max(k_t (z_r - z_m) + c_t (ż_r - ż_m), -W)` (N) of chunk `u`
/// at state `s` and road `(z_r, ż_r)`, as [`forces`] gives it.
#[inline(always)]
pub fn tire_force<S: Simd, const N: usize, const TC: bool>(
    p: &Params<S::E, N>,
    u: usize,
    s: &St<S>,
    zr: Vx<S>,
    vr: Vx<S>,
) -> Vx<S> {
    let kdz = lanes!(p.tire_stiffness, u) * (zr - s.zu);
    let ft = if TC {
        lanes!(p.tire_damping, u).mad(vr - s.vu, kdz)
    } else {
        kdz
    };
    ft.max(lanes!(p.tire_floor, u))
}

/// `c + s_a x + Σ Δs max(x, x_k) + Σ Δs' min(x, x_k)` (see [`super::params`]) for chunk `u`,
/// in two partial sums.
#[inline(always)]
pub fn hinge_sum<S: Simd, const N: usize>(h: &LaneHinges<S::E, N>, u: usize, x: Vx<S>) -> Vx<S> {
    let mut a = lanes!(h.slope, u).mad(x, lanes!(h.constant, u));
    let mut b = Vx::splat(S::E::ZERO);
    let mut r = h.right.chunks_exact(2);
    for k in &mut r {
        a = lanes!(k[0].1, u).mad(x.max(lanes!(k[0].0, u)), a);
        b = lanes!(k[1].1, u).mad(x.max(lanes!(k[1].0, u)), b);
    }
    if let [k] = r.remainder() {
        b = lanes!(k.1, u).mad(x.max(lanes!(k.0, u)), b);
    }
    let mut l = h.left.chunks_exact(2);
    for k in &mut l {
        a = lanes!(k[0].1, u).mad(x.min(lanes!(k[0].0, u)), a);
        b = lanes!(k[1].1, u).mad(x.min(lanes!(k[1].0, u)), b);
    }
    if let [k] = l.remainder() {
        a = lanes!(k.1, u).mad(x.min(lanes!(k.0, u)), a);
    }
    a + b
}

/// [`hinge_sum`] by the curve's segments ([`Segments`]: a binary search of four table
/// look-ups, then one multiply-add), where the register has 16-entry look-ups.
#[inline(always)]
pub fn segment_sum<S: Simd>(t: &Segments<S::E>, x: Vx<S>) -> Vx<S> {
    // the index as `i + 1.5 · 2^52`, whose low bits the look-ups read
    let magic = Vx::<S>::splat(S::E::ROUND_MAGIC);
    let mut i: Vx<S> = Vx(S::add_where(
        x.gt(Vx::splat(t.b7)),
        magic.0,
        S::splat(S::E::from_f64(8.0)),
    ));
    for (b, s) in [(&t.b3, 4.0), (&t.b1, 2.0), (&t.b0, 1.0)] {
        let k = x.gt(Vx(S::lookup16(b, i.0)));
        i = Vx(S::add_where(k, i.0, S::splat(S::E::from_f64(s))));
    }
    let slope: Vx<S> = Vx(S::lookup16(&t.slope, i.0));
    slope.mad(x, Vx(S::lookup16(&t.intercept, i.0)))
}

/// The damper's static force (N) at relative velocity `v` (m/s): by segments where the block
/// has them and the register looks them up, else the hinge sum.
#[inline(always)]
pub fn damper_static<S: Simd, const N: usize>(p: &Params<S::E, N>, u: usize, v: Vx<S>) -> Vx<S> {
    match &p.damper.segments {
        Some(t) if S::TABLE16 => segment_sum::<S>(t, v),
        _ => hinge_sum::<S, N>(&p.damper, u, v),
    }
}

/// Spring force change from static (N) at deflection `x` (m), general profile, before the
/// offset that makes it zero at `x = 0`.
#[inline(always)]
pub fn spring_raw<S: Simd, const N: usize>(p: &Params<S::E, N>, u: usize, x: Vx<S>) -> Vx<S> {
    let zero = Vx::splat(S::E::ZERO);
    let t = hinge_sum::<S, N>(&p.spring, u, x);
    // no lane in a stop (above the bump stop's gap or the hard limit, below the rebound
    // stop's engagement): each stop's term below is an exact 0, so skip them
    if S::kbits(x.gt(lanes!(p.contact_threshold, u)))
        | S::kbits(lanes!(p.rebound_compression, u).gt(x))
        == 0
    {
        return t;
    }
    let d = (x - lanes!(p.bump_gap, u)).max(zero);
    let t = d.mad(
        lanes!(p.bump_progression, u).mad(d * d, lanes!(p.bump_stiffness, u)),
        t,
    );
    let t = lanes!(p.hard_stiffness, u).mad((x - lanes!(p.hard_compression, u)).max(zero), t);
    lanes!(p.rebound_stiffness_neg, u).mad((lanes!(p.rebound_compression, u) - x).max(zero), t)
}

/// The friction's `tanh(v / v_ε)` of chunk `u` at relative velocity `v` (m/s).
#[inline(always)]
pub fn friction_tanh<S: Simd, const N: usize>(p: &Params<S::E, N>, u: usize, v: Vx<S>) -> Vx<S> {
    v.tanh_scaled(
        lanes!(p.inv_smoothing_velocity, u),
        lanes!(p.friction_saturation, u),
    )
}

/// Forces of chunk `u` at state `s` and road `(z_r, ż_r)`, in the reference's form: the output
/// samples.
#[inline(always)]
pub fn forces<
    S: Simd,
    const N: usize,
    const GEN: bool,
    const HY: bool,
    const FR: bool,
    const TC: bool,
>(
    p: &Params<S::E, N>,
    u: usize,
    s: &St<S>,
    zr: Vx<S>,
    vr: Vx<S>,
) -> Forces<S> {
    let defl = s.zu - s.zs;
    let vc = s.vu - s.vs;
    let ft = tire_force::<S, N, TC>(p, u, s, zr, vr);
    let (fs, fd) = if !GEN {
        let vcl = vc
            .max(lanes!(p.damper_knee_neg, u))
            .min(lanes!(p.damper_knee, u));
        let fd = lanes!(p.damper_delta, u).mad(vcl, lanes!(p.damper_high, u) * vc);
        (lanes!(p.spring_rate, u) * defl, fd)
    } else {
        let fs = spring_raw::<S, N>(p, u, defl) - lanes!(p.spring_offset, u);
        let fv = if HY {
            s.fh
        } else {
            damper_static::<S, N>(p, u, vc)
        };
        let fd = if FR {
            lanes!(p.friction_force, u).mad(friction_tanh::<S, N>(p, u, vc), fv)
        } else {
            fv
        };
        (fs, fd)
    };
    let fsd = fs + fd;
    Forces {
        defl,
        fd,
        ft,
        acc_s: fsd * lanes!(p.inv_sprung_mass, u),
        acc_u: (ft - fsd) * lanes!(p.inv_unsprung_mass, u),
    }
}

/// The step's constants: `h`, `h/2`, `h/6`, `h²/6` (s, s, s, s²) and 2.
#[derive(Clone, Copy)]
struct Steps<S: Simd> {
    h: Vx<S>,
    hh: Vx<S>,
    h6: Vx<S>,
    h26: Vx<S>,
    two: Vx<S>,
}

impl<S: Simd> Steps<S> {
    #[inline(always)]
    fn new(h: &[S::E; 3]) -> Self {
        Self {
            h: Vx::splat(h[0]),
            hh: Vx::splat(h[1]),
            h6: Vx::splat(h[2]),
            h26: Vx::splat(h[0] * h[2]),
            two: Vx::splat(S::E::ONE + S::E::ONE),
        }
    }
}

/// `x + h/6 (k_1 + 2 (k_2 + k_3) + k_4)` with `k_2 + k_3` given, the reference's association.
#[inline(always)]
fn rk4_sum<S: Simd>(c: &Steps<S>, k1: Vx<S>, k23: Vx<S>, k4: Vx<S>, x: Vx<S>) -> Vx<S> {
    rk4_scaled(c, c.h6, k1, k23, k4, x)
}

/// `x + a (k_1 + 2 (k_2 + k_3) + k_4)`: [`rk4_sum`] of stage values `k_i` that are the
/// derivatives' `a / (h/6)` multiples (forces, with `a = h / (6 M)`, …).
#[inline(always)]
fn rk4_scaled<S: Simd>(
    c: &Steps<S>,
    a: Vx<S>,
    k1: Vx<S>,
    k23: Vx<S>,
    k4: Vx<S>,
    x: Vx<S>,
) -> Vx<S> {
    a.mad(k23.mad(c.two, k1) + k4, x)
}

/// The simple profile's coefficients of one chunk (see [`step_simple`]).
#[derive(Clone, Copy)]
struct SimpleCoef<S: Simd> {
    knee: Vx<S>,
    knee_neg: Vx<S>,
    rate: Vx<S>,
    high: Vx<S>,
    delta: Vx<S>,
    tire_neg: Vx<S>,
    damp_neg: Vx<S>,
    floor: Vx<S>,
    ratio: Vx<S>,
    half_ratio_m1: Vx<S>,
    full_ratio_m1: Vx<S>,
}

impl<S: Simd> SimpleCoef<S> {
    #[inline(always)]
    fn load<const N: usize>(p: &Params<S::E, N>, u: usize) -> Self {
        Self {
            knee: lanes!(p.damper_knee, u),
            knee_neg: lanes!(p.damper_knee_neg, u),
            rate: lanes!(p.s_rate, u),
            high: lanes!(p.s_high, u),
            delta: lanes!(p.s_delta, u),
            tire_neg: lanes!(p.u_tire_neg, u),
            damp_neg: lanes!(p.u_damping_neg, u),
            floor: lanes!(p.u_floor, u),
            ratio: lanes!(p.mass_ratio_neg, u),
            half_ratio_m1: lanes!(p.half_mass_ratio_neg_m1, u),
            full_ratio_m1: lanes!(p.full_mass_ratio_neg_m1, u),
        }
    }

    /// `(z̈_M, z̈_m, T)` at deflection `x`, its rate `w`, unsprung `z_m`, `ż_m`, road term
    /// `rr`, with `T = max(R - k_t' z_m - c_t' ż_m, -W/m)` the tire's part of `z̈_m`, so that
    /// `z̈_m - z̈_M = T - (M/m + 1) z̈_M`. Associated for a short dependency chain from `w` (the
    /// clamp is the only part that waits for it): `z̈_M = (c_l - c_h)' clamp(w) + (k' x + c_h' w)`.
    #[inline(always)]
    fn acc<const TC: bool>(
        &self,
        x: Vx<S>,
        w: Vx<S>,
        zu: Vx<S>,
        vu: Vx<S>,
        rr: Vx<S>,
    ) -> (Vx<S>, Vx<S>, Vx<S>) {
        let wl = w.max(self.knee_neg).min(self.knee);
        let a_s = self.delta.mad(wl, self.rate.mad(x, self.high * w));
        let t = self.tire_neg.mad(zu, rr);
        let t = if TC { self.damp_neg.mad(vu, t) } else { t };
        let t = t.max(self.floor);
        (a_s, self.ratio.mad(a_s, t), t)
    }
}

/// One RK4 step of a chunk, simple profile, from road term `r0` at its start; returns the
/// new state and the road term at its end.
///
/// With `x = z_m - z_M`, `w = ż_m - ż_M` and coefficients per unit mass (`k' = k/M`, …), a
/// stage is
///
/// ```text
/// z̈_M = k' x + c_h' w + (c_l - c_h)' clamp(w, ±v_k)
/// z̈_m = max(R - k_t' z_m - c_t' ż_m, -W/m) - (M/m) z̈_M,     R = k_t' z_r + c_t' ż_r
/// ```
///
/// and the stage inputs follow from the step's start by the same RK4 increments the
/// reference applies to each coordinate: `x_k = x + c_k w_{k-1}`,
/// `w_k = w + c_k (z̈_m - z̈_M)_{k-1}`, `z_m,k = z_m + c_k ż_m,k-1`, `ż_m,k = ż_m + c_k z̈_m,k-1`
/// (`c = h/2, h/2, h`). The end is `ż' = ż + h/6 (a_1 + 2 a_2 + 2 a_3 + a_4)`,
/// `z' = z + h ż + h²/6 (a_1 + a_2 + a_3)`, which is `z + h/6 (k_1 + 2 k_2 + 2 k_3 + k_4)` with
/// `k_i` the stage velocities. Same RK4, same equations; about 70 vector operations per step.
#[inline(always)]
#[allow(clippy::too_many_arguments)]
fn step_simple<S: Simd, const N: usize, const TC: bool>(
    p: &Params<S::E, N>,
    c: &Steps<S>,
    pu: usize,
    u: usize,
    s: &St<S>,
    r0: Vx<S>,
    r: &StepRoad<S::E, N>,
) -> (St<S>, Vx<S>) {
    let k = SimpleCoef::<S>::load(p, pu);
    let x0 = s.zu - s.zs;
    let w0 = s.vu - s.vs;
    let (as1, au1, t1) = k.acc::<TC>(x0, w0, s.zu, s.vu, r0);
    let r_mid = road_term::<S, N, false, TC>(p, pu, u, &r.z_mid, &r.v_mid);
    let vu2 = c.hh.mad(au1, s.vu);
    let w2 = k.half_ratio_m1.mad(as1, c.hh.mad(t1, w0));
    let (as2, au2, t2) = k.acc::<TC>(c.hh.mad(w0, x0), w2, c.hh.mad(s.vu, s.zu), vu2, r_mid);
    let vu3 = c.hh.mad(au2, s.vu);
    let w3 = k.half_ratio_m1.mad(as2, c.hh.mad(t2, w0));
    let (as3, au3, t3) = k.acc::<TC>(c.hh.mad(w2, x0), w3, c.hh.mad(vu2, s.zu), vu3, r_mid);
    let r_end = road_term::<S, N, false, TC>(p, pu, u, &r.z_end, &r.v_end);
    let vu4 = if TC { c.h.mad(au3, s.vu) } else { s.vu };
    let (as4, au4, _) = k.acc::<TC>(
        c.h.mad(w3, x0),
        k.full_ratio_m1.mad(as3, c.h.mad(t3, w0)),
        c.h.mad(vu3, s.zu),
        vu4,
        r_end,
    );
    let sa23 = as2 + as3;
    let ua23 = au2 + au3;
    let out = St {
        zs: c.h26.mad(as1 + sa23, c.h.mad(s.vs, s.zs)),
        vs: rk4_sum(c, as1, sa23, as4, s.vs),
        zu: c.h26.mad(au1 + ua23, c.h.mad(s.vu, s.zu)),
        vu: rk4_sum(c, au1, ua23, au4, s.vu),
        fh: s.fh,
    };
    (out, r_end)
}

/// What a stage of the general profile gives, in forces (N): `F_s + F_d` (on the sprung
/// mass), `ΔF_t - F_s - F_d` (on the unsprung mass), `F_s + F_v` (without friction), `ΔF_t`,
/// the hysteresis lag's drive `hinges(w) - F_h` (0 without hysteresis) and the friction's
/// `tanh(w / v_ε)` (0 without friction). The step scales the forces by `1/M`, `1/m`, `1/τ`
/// once, folded into its increments' coefficients, rather than once per stage.
#[derive(Clone, Copy)]
struct Stage<S: Simd> {
    fsd: Vx<S>,
    fu: Vx<S>,
    lag: Vx<S>,
    fsv: Vx<S>,
    ft: Vx<S>,
    th: Vx<S>,
}

impl<S: Simd> Stage<S> {
    /// The next stage's relative velocity `w + c (z̈_m - z̈_M)`, written as
    /// `w + (c/m) ΔF_t - c (1/m + 1/M)(F_s + F_v) - c (1/m + 1/M) F_c tanh(w / v_ε)` so that
    /// the friction's `tanh`, where the longest chain ends, reaches it in one multiply-add
    /// (`c = h/2`: the `half` coefficients, `c = h`: `full`).
    #[inline(always)]
    fn w_next<const N: usize, const FR: bool>(
        &self,
        p: &Params<S::E, N>,
        u: usize,
        full: bool,
        w0: Vx<S>,
    ) -> Vx<S> {
        let (kt, ks, kf) = if full {
            (
                lanes!(p.w_tire_full, u),
                lanes!(p.w_susp_full, u),
                lanes!(p.w_fric_full, u),
            )
        } else {
            (
                lanes!(p.w_tire_half, u),
                lanes!(p.w_susp_half, u),
                lanes!(p.w_fric_half, u),
            )
        };
        if FR {
            kf.mad(self.th, ks.mad(self.fsv, kt.mad(self.ft, w0)))
        } else {
            ks.mad(self.fsd, kt.mad(self.ft, w0))
        }
    }
}

/// The general profile at deflection `x`, its rate `w`, unsprung `z_m`, `ż_m`, lag state
/// `f_h` and road term `rr` (N): the forces of [`forces`], with the friction force added last
/// (`F_s + F_d = F_c tanh(w / v_ε) + (F_s + F_v)`), where the longest chain ends.
#[inline(always)]
#[allow(clippy::too_many_arguments)]
fn acc_general<S: Simd, const N: usize, const HY: bool, const FR: bool>(
    p: &Params<S::E, N>,
    u: usize,
    x: Vx<S>,
    w: Vx<S>,
    zu: Vx<S>,
    vu: Vx<S>,
    fh: Vx<S>,
    rr: Vx<S>,
) -> Stage<S> {
    let fs = spring_raw::<S, N>(p, u, x) - lanes!(p.spring_offset, u);
    let fstatic = damper_static::<S, N>(p, u, w);
    let fv = if HY { fh } else { fstatic };
    let fsv = fs + fv;
    let th = if FR {
        friction_tanh::<S, N>(p, u, w)
    } else {
        Vx::splat(S::E::ZERO)
    };
    let fsd = if FR {
        lanes!(p.friction_force, u).mad(th, fsv)
    } else {
        fsv
    };
    let ft = lanes!(p.tire_damping_neg, u)
        .mad(vu, lanes!(p.tire_stiffness_neg, u).mad(zu, rr))
        .max(lanes!(p.tire_floor, u));
    let lag = if HY {
        fstatic - fh
    } else {
        Vx::splat(S::E::ZERO)
    };
    Stage {
        fsd,
        fu: ft - fsd,
        lag,
        fsv,
        ft,
        th,
    }
}

/// One RK4 step of a chunk, general profile, from road term `r0 = k_t z_r + c_t ż_r` (N) at
/// its start; returns the new state and the road term at its end. The stage inputs follow by
/// the same increments as in [`step_simple`] (the relative velocity by [`Stage::w_next`]); the
/// forces are those of [`forces`].
#[inline(always)]
#[allow(clippy::too_many_arguments)]
fn step_general<S: Simd, const N: usize, const HY: bool, const FR: bool>(
    p: &Params<S::E, N>,
    c: &Steps<S>,
    pu: usize,
    u: usize,
    s: &St<S>,
    r0: Vx<S>,
    r: &StepRoad<S::E, N>,
) -> (St<S>, Vx<S>) {
    let zero = Vx::splat(S::E::ZERO);
    let lag_half = lanes!(p.lag_half, pu);
    let x0 = s.zu - s.zs;
    let w0 = s.vu - s.vs;
    let k1 = acc_general::<S, N, HY, FR>(p, pu, x0, w0, s.zu, s.vu, s.fh, r0);
    let r_mid = road_term::<S, N, true, true>(p, pu, u, &r.z_mid, &r.v_mid);
    let vu2 = lanes!(p.w_tire_half, pu).mad(k1.fu, s.vu);
    let w2 = k1.w_next::<N, FR>(p, pu, false, w0);
    let fh2 = if HY { lag_half.mad(k1.lag, s.fh) } else { zero };
    let k2 = acc_general::<S, N, HY, FR>(
        p,
        pu,
        c.hh.mad(w0, x0),
        w2,
        c.hh.mad(s.vu, s.zu),
        vu2,
        fh2,
        r_mid,
    );
    let vu3 = lanes!(p.w_tire_half, pu).mad(k2.fu, s.vu);
    let w3 = k2.w_next::<N, FR>(p, pu, false, w0);
    let fh3 = if HY { lag_half.mad(k2.lag, s.fh) } else { zero };
    let k3 = acc_general::<S, N, HY, FR>(
        p,
        pu,
        c.hh.mad(w2, x0),
        w3,
        c.hh.mad(vu2, s.zu),
        vu3,
        fh3,
        r_mid,
    );
    let r_end = road_term::<S, N, true, true>(p, pu, u, &r.z_end, &r.v_end);
    let fh4 = if HY {
        lanes!(p.lag_full, pu).mad(k3.lag, s.fh)
    } else {
        zero
    };
    let k4 = acc_general::<S, N, HY, FR>(
        p,
        pu,
        c.h.mad(w3, x0),
        k3.w_next::<N, FR>(p, pu, true, w0),
        c.h.mad(vu3, s.zu),
        lanes!(p.w_tire_full, pu).mad(k3.fu, s.vu),
        fh4,
        r_end,
    );
    let s23 = k2.fsd + k3.fsd;
    let u23 = k2.fu + k3.fu;
    let out = St {
        zs: lanes!(p.rk4_zs, pu).mad(k1.fsd + s23, c.h.mad(s.vs, s.zs)),
        vs: rk4_scaled(c, lanes!(p.rk4_vs, pu), k1.fsd, s23, k4.fsd, s.vs),
        zu: lanes!(p.rk4_zu, pu).mad(k1.fu + u23, c.h.mad(s.vu, s.zu)),
        vu: rk4_scaled(c, lanes!(p.rk4_vu, pu), k1.fu, u23, k4.fu, s.vu),
        fh: if HY {
            rk4_scaled(
                c,
                lanes!(p.rk4_fh, pu),
                k1.lag,
                k2.lag + k3.lag,
                k4.lag,
                s.fh,
            )
        } else {
            s.fh
        },
    };
    (out, r_end)
}

/// The kernel's road term at a road state (`z_r`, `ż_r`) of chunk `u`: `k_t' z_r + c_t' ż_r`
/// (per unit unsprung mass, simple profile; `k_t' z_r` without tire damping, `TC` false) or
/// `k_t z_r + c_t ż_r` (N, general).
#[inline(always)]
pub fn road_term<S: Simd, const N: usize, const GEN: bool, const TC: bool>(
    p: &Params<S::E, N>,
    pu: usize,
    u: usize,
    z: &[S::E; N],
    v: &[S::E; N],
) -> Vx<S> {
    if GEN {
        lanes!(p.tire_damping, pu).mad(lanes!(*v, u), lanes!(p.tire_stiffness, pu) * lanes!(*z, u))
    } else if TC {
        lanes!(p.u_damping, pu).mad(lanes!(*v, u), lanes!(p.u_tire, pu) * lanes!(*z, u))
    } else {
        lanes!(p.u_tire, pu) * lanes!(*z, u)
    }
}

/// What stays fixed while a block runs.
#[derive(Debug, Clone)]
pub struct Fixed<E, const N: usize> {
    /// Parameters.
    pub p: Params<E, N>,
    /// Steps of each lane.
    pub steps: [u64; N],
    /// First observed sample (`done` count) of each lane.
    pub first_obs: [u64; N],
    /// Time step (s).
    pub dt: f64,
    /// `h`, `h/2`, `h/6` in the lane type (s).
    pub h: [E; 3],
    /// Steps per output sample.
    pub dec: u64,
    /// Steps per anchor (a multiple of `dec`).
    pub sub: u64,
    /// Samples (`done` counts) `from ..= to` that every lane still running observes:
    /// `(max first_obs, min steps)`.
    pub obs_all: (u64, u64),
    /// Samples outside `from ..= to` no lane observes: `(min first_obs, max steps)`.
    pub obs_any: (u64, u64),
}

impl<E, const N: usize> Fixed<E, N> {
    /// [`Fixed::obs_all`] and [`Fixed::obs_any`] of lanes with these steps and first
    /// observed samples.
    pub fn observed_ranges(steps: &[u64; N], first_obs: &[u64; N]) -> ((u64, u64), (u64, u64)) {
        let all = (
            first_obs.iter().copied().max().unwrap_or(0),
            steps.iter().copied().min().unwrap_or(0),
        );
        let any = (
            first_obs.iter().copied().min().unwrap_or(0),
            steps.iter().copied().max().unwrap_or(0),
        );
        (all, any)
    }
}

/// The state of a block's lanes, `[z_M, ż_M, z_m, ż_m, F_h]` (SI units as in [`St`]).
#[derive(Debug, Clone)]
pub struct State<E, const N: usize> {
    /// Sprung displacement (m).
    pub zs: [E; N],
    /// Sprung velocity (m/s).
    pub vs: [E; N],
    /// Unsprung displacement (m).
    pub zu: [E; N],
    /// Unsprung velocity (m/s).
    pub vu: [E; N],
    /// Lagged damper force (N).
    pub fh: [E; N],
}

impl<E: Real, const N: usize> State<E, N> {
    #[inline(always)]
    fn load<S: Simd<E = E>>(&self, u: usize) -> St<S> {
        St {
            zs: lanes!(self.zs, u),
            vs: lanes!(self.vs, u),
            zu: lanes!(self.zu, u),
            vu: lanes!(self.vu, u),
            fh: lanes!(self.fh, u),
        }
    }

    #[inline(always)]
    fn store<S: Simd<E = E>, const HY: bool>(&mut self, u: usize, s: &St<S>) {
        s.zs.store(&mut self.zs, u);
        s.vs.store(&mut self.vs, u);
        s.zu.store(&mut self.zu, u);
        s.vu.store(&mut self.vu, u);
        if HY {
            s.fh.store(&mut self.fh, u);
        }
    }

    fn lane_ok(&self, i: usize) -> bool {
        within_runaway_limits(
            self.zs[i].to_f64(),
            self.zu[i].to_f64(),
            self.vs[i].to_f64(),
            self.vu[i].to_f64(),
        ) && [self.zs[i], self.vs[i], self.zu[i], self.vu[i], self.fh[i]]
            .iter()
            .all(|v| v.is_finite())
    }

    fn zero_lane(&mut self, i: usize) {
        for a in [
            &mut self.zs,
            &mut self.vs,
            &mut self.zu,
            &mut self.vu,
            &mut self.fh,
        ] {
            a[i] = E::ZERO;
        }
    }
}

/// Everything of a block that changes while it runs (the unit of a snapshot).
#[derive(Debug, Clone)]
pub struct Lanes<E, const N: usize> {
    /// State.
    pub st: State<E, N>,
    /// Road displacement at `t = 0` (m).
    pub road_z: [E; N],
    /// Road velocity at `t = 0` (m/s).
    pub road_v: [E; N],
    /// The kernel's road term at the start of the next step (see [`road_term`]).
    pub road_term: [E; N],
    /// The current step's road.
    pub step: StepRoad<E, N>,
    /// Road generator.
    pub road: RoadGen<N>,
    /// Observers.
    pub obs: LaneObservers<E, N>,
    /// A lane reached the runaway limits in the chunk (then it is run again exactly).
    pub tripped: bool,
    /// Not diverged.
    pub alive: [bool; N],
    /// Every lane of `alive` (none diverged yet).
    pub all_alive: bool,
    /// Steps done when the lane diverged.
    pub diverged: [Option<u64>; N],
}

/// The lanes observing the sample after `done` steps (1) or not (0).
#[inline(always)]
fn observing<E: Real, const N: usize>(fx: &Fixed<E, N>, ln: &Lanes<E, N>, done: u64) -> [u64; N] {
    std::array::from_fn(|i| (ln.alive[i] && done >= fx.first_obs[i] && done <= fx.steps[i]) as u64)
}

/// Steps `n0..n1` of every lane: the hot loop, a register of `S` at a time (`D`: the f64
/// register of the observer sums). With `exact`, every step runs the reference's divergence
/// test lane by lane (the replay of a flagged chunk); otherwise the limits only raise a flag.
/// `UNI`: every lane has the same parameters (a map over the excitation), so that they are
/// loaded once per step rather than once per chunk.
#[inline(always)]
pub fn span<
    S: Simd,
    D: Simd<E = f64>,
    const N: usize,
    const GEN: bool,
    const HY: bool,
    const FR: bool,
    const TC: bool,
    const UNI: bool,
>(
    fx: &Fixed<S::E, N>,
    ln: &mut Lanes<S::E, N>,
    n0: u64,
    n1: u64,
    exact: bool,
) {
    let c = Steps::<S>::new(&fx.h);
    if n0 == 0 {
        // the reference's sample at t = 0
        if let Some(h) = &mut ln.obs.harmonic {
            h.basis.anchor(0.0);
        }
        take_sample::<S, D, N, GEN, HY, FR, TC>(fx, ln, 0);
    }
    // a lane at or beyond the runaway limits (NaN and ∞ are caught at the chunk's end)
    let limit_z = Vx::<S>::splat(S::E::from_f64(RUNAWAY_DISPLACEMENT));
    let limit_v = Vx::<S>::splat(S::E::from_f64(RUNAWAY_VELOCITY));
    let mut trip = 0u64;
    // countdowns instead of a division per step
    let mut to_anchor = (fx.sub - n0 % fx.sub) % fx.sub;
    let mut to_sample = fx.dec - n0 % fx.dec;
    for n in n0..n1 {
        let done = n + 1;
        if to_anchor == 0 {
            ln.road.anchor(n, fx.dt);
            // the basis only where a sample up to the next anchor may be observed (the
            // samples before are skipped; the first anchor of the window sets it exactly)
            if let Some(h) = &mut ln.obs.harmonic {
                if n + fx.sub >= fx.obs_any.0 {
                    h.basis.anchor((n + to_sample) as f64 * fx.dt);
                }
            }
            to_anchor = fx.sub;
        }
        to_anchor -= 1;
        ln.road.step::<S::E, D, TC>(n, fx.dt, &mut ln.step);
        for u in 0..N / S::W {
            // every lane has the same parameters: one load of each, outside this loop
            let pu = if UNI { 0 } else { u };
            let s = ln.st.load::<S>(u);
            let r0 = lanes!(ln.road_term, u);
            let (s, r1) = if GEN {
                step_general::<S, N, HY, FR>(&fx.p, &c, pu, u, &s, r0, &ln.step)
            } else {
                step_simple::<S, N, TC>(&fx.p, &c, pu, u, &s, r0, &ln.step)
            };
            ln.st.store::<S, HY>(u, &s);
            r1.store(&mut ln.road_term, u);
            if !exact {
                let mz = Vx::<S>(S::absmax(s.zs.0, s.zu.0));
                let mv = Vx::<S>(S::absmax(s.vs.0, s.vu.0));
                trip |= S::kbits(limit_z.le(mz)) | S::kbits(limit_v.le(mv));
            }
        }
        if exact {
            for i in 0..N {
                if ln.alive[i] && done <= fx.steps[i] && !ln.st.lane_ok(i) {
                    ln.alive[i] = false;
                    ln.all_alive = false;
                    ln.diverged[i] = Some(done);
                    ln.st.zero_lane(i);
                }
            }
        }
        to_sample -= 1;
        if to_sample == 0 {
            to_sample = fx.dec;
            take_sample::<S, D, N, GEN, HY, FR, TC>(fx, ln, done);
        }
    }
    ln.obs.flush::<D>();
    ln.tripped |= trip != 0;
}

/// The output sample after `done` steps (the state, road and forces now).
#[inline(always)]
fn take_sample<
    S: Simd,
    D: Simd<E = f64>,
    const N: usize,
    const GEN: bool,
    const HY: bool,
    const FR: bool,
    const TC: bool,
>(
    fx: &Fixed<S::E, N>,
    ln: &mut Lanes<S::E, N>,
    done: u64,
) {
    // every lane observes (the common case: one window for the whole block), or some, or none
    let every = ln.all_alive && (fx.obs_all.0..=fx.obs_all.1).contains(&done);
    let m = if every {
        None
    } else {
        let m = (fx.obs_any.0..=fx.obs_any.1)
            .contains(&done)
            .then(|| observing(fx, ln, done))
            .filter(|m| m.iter().any(|&b| b != 0));
        if m.is_none() {
            ln.obs.skip_sample::<D>();
            return;
        }
        m
    };
    // the road now: the end of the last step (or the start at t = 0)
    let (z, v) = if done == 0 {
        (&ln.road_z, &ln.road_v)
    } else {
        (&ln.step.z_end, &ln.step.v_end)
    };
    // only the values some sum reads (the damper only for the accelerations and its force)
    let need = ln.obs.need;
    let damper = need[3] || need[4] || need[7];
    for u in 0..N / S::W {
        let s = ln.st.load::<S>(u);
        let zr = lanes!(*z, u);
        let vr = if TC {
            lanes!(*v, u)
        } else {
            Vx::splat(S::E::ZERO)
        };
        let v = if damper {
            let f = forces::<S, N, GEN, HY, FR, TC>(&fx.p, u, &s, zr, vr);
            [zr, s.zs, s.zu, f.acc_s, f.acc_u, f.defl, f.ft, f.fd]
        } else {
            let ft = tire_force::<S, N, TC>(&fx.p, u, &s, zr, vr);
            let zero = Vx::splat(S::E::ZERO);
            [zr, s.zs, s.zu, zero, zero, s.zu - s.zs, ft, zero]
        };
        let slot = ln.obs.slot();
        for (k, x) in v.into_iter().enumerate() {
            if need[k] {
                x.store(&mut slot[k], u);
            }
        }
    }
    ln.obs.commit::<D>(m.as_ref());
}

/// After a chunk that started at step `n0`: does a lane still running need the exact replay?
/// (A lane reached the limits in a step, or a lane's state is not finite now: NaN and ∞
/// persist through the equations.)
pub fn flagged<E: Real, const N: usize>(fx: &Fixed<E, N>, ln: &Lanes<E, N>, n0: u64) -> bool {
    ln.tripped || (0..N).any(|i| ln.alive[i] && fx.steps[i] > n0 && !ln.st.lane_ok(i))
}

/// Lanes whose steps are all done by `n` are set at rest: their results are final and they
/// must not trip the divergence check while the block runs on.
pub fn retire<E: Real, const N: usize>(fx: &Fixed<E, N>, ln: &mut Lanes<E, N>, n: u64) {
    for i in 0..N {
        if fx.steps[i] <= n {
            ln.st.zero_lane(i);
        }
    }
}
