// The quarter car about static equilibrium (src/model/quarter_car.rs), integrated with fixed-step
// RK4 (src/engine/rk4.rs), one invocation per variant, a chunk of steps per dispatch.
// Concatenated after the generated prelude (src/gpu/layout.rs wgsl_prelude: the constants and
// structs shared with the host, and src/gpu/pipeline.rs KernelSpec: the batch's specialisation,
// HARMONICS, ANY_FLAGS, ALL_FLAGS, DAMPER_KINDS, SEGMENTS, TAPER, WORKGROUP), fmath.wgsl and
// phase.wgsl.
//
// State y = [z_M (m), ż_M (m/s), z_m (m), ż_m (m/s), F_v (N), u (1)];
//     M z̈_M = ΔF_s(z_m - z_M) + F_d,    m z̈_m = ΔF_t - ΔF_s - F_d,
//     F_d = F_v + F_c tanh(v / v_ε),    dF_v/dt = (F_s(v, u) - F_v) / τ (hysteresis),
//     du/dt = (u_cmd - u) / τ_r (adjustable damper),    ΔF_t = max(k_t Δz + c_t Δż, -W) (lift-off).
// Every output sample feeds the dispatch's f32 partial sums (statistics and the first-harmonic
// projections); at the end of the dispatch they are folded into the batch's accumulator on the
// device (compensated two-sum pairs), which the host reads once per batch; histograms count on
// the device. Every loop whose bound comes from the data checks that it ran to its bound: a
// driver that ends loops early (llvmpipe after 65,535 iterations) leaves STATUS_CUT, never a
// silently shortened sum.
// The structs Chunk, Params, Segment, Harmonic and State are generated from src/gpu/layout.rs.

// Basis functions of the fit: 1, cos kθ, sin kθ for k = 1..K.
const NB: u32 = 2u * HARMONICS + 1u;
// Every variant's road is one sine for the whole run: the road advances by rotation, re-anchored
// from the exact integer phase every SINE_ANCHOR_STEPS steps.
const SINE_ROAD: bool = (ALL_FLAGS & F_SINE_ROAD) != 0u;
// Some variant's road has random-road harmonics.
const ROAD_HARMONICS: bool = (ANY_FLAGS & F_ROAD_HARMONICS) != 0u;

struct Y {
    zs: f32,
    vs: f32,
    zu: f32,
    vu: f32,
    fh: f32,
    u: f32,
}

struct Forces {
    spring: f32,
    damper: f32,
    tire: f32,
    acc_s: f32,
    acc_u: f32,
}

@group(0) @binding(0) var<uniform> chunk: Chunk;
@group(0) @binding(1) var<storage, read> params: array<Params>;
@group(0) @binding(2) var<storage, read> tables: array<vec4<f32>>;
@group(0) @binding(3) var<storage, read> segments: array<Segment>;
@group(0) @binding(4) var<storage, read> road_harmonics: array<Harmonic>;
@group(0) @binding(5) var<storage, read_write> states: array<State>;
@group(0) @binding(6) var<storage, read_write> acc: array<u32>;
@group(0) @binding(7) var<storage, read_write> hist: array<u32>;
@group(0) @binding(8) var<storage, read_write> rec: array<u32>;

var<private> P: Params;
var<private> V: u32;
var<private> n_samples: u32;
var<private> n_lifted: u32;
var<private> n_bump: u32;
var<private> st_min: array<f32, 7>;
var<private> st_max: array<f32, 7>;
var<private> st_sum: array<f32, 7>;
var<private> st_sq: array<f32, 7>;
var<private> proj: array<f32, NB * CH>;
// Set when a loop ended before its bound (the driver cut it short).
var<private> cut: bool;

// Whether this variant uses feature f (constant false when no variant of the batch does).
fn has(f: u32) -> bool {
    return (ALL_FLAGS & f) != 0u || ((ANY_FLAGS & f) != 0u && (P.flags & f) != 0u);
}

// Whether damper kind k is present in the batch (a constant).
fn damper_kind_present(k: u32) -> bool {
    return (DAMPER_KINDS & (1u << (k >> 1u))) != 0u;
}

// Whether this variant's damper is of kind k (constant when the batch has one kind only).
fn damper_is(k: u32) -> bool {
    return damper_kind_present(k)
        && (DAMPER_KINDS == (1u << (k >> 1u)) || (P.flags & F_DAMPER_MASK) == k);
}

// ---- characteristics ----

// One step of the branch-free binary search: advance i by s while the point stays <= x.
fn probe(first: u32, last: u32, i: u32, s: u32, x: f32) -> u32 {
    let k = i + s;
    // the load is always in range; a select, not a branch around it
    let t = tables[first + min(k, last)].x;
    return select(i, k, k <= last && t <= x);
}

// y(x) of the piecewise-linear table at `first` with `len` points (x, y, slope): the segment is
// the last point x_i <= x among 0..len-2 (end segments extend), y = y_i + s_i (x - x_i).
// Unrolled (no loop: loops count against a driver's iteration limit); up to 129 points.
fn table_eval(first: u32, len: u32, x: f32) -> f32 {
    let last = len - 2u;
    var i = 0u;
    i = probe(first, last, i, 64u, x);
    i = probe(first, last, i, 32u, x);
    i = probe(first, last, i, 16u, x);
    i = probe(first, last, i, 8u, x);
    i = probe(first, last, i, 4u, x);
    i = probe(first, last, i, 2u, x);
    i = probe(first, last, i, 1u, x);
    let p = tables[first + i];
    return p.y + p.z * (x - p.x);
}

// Spring force change from static ΔF_s (N) at deflection δ = z_m - z_M (m): curve, bump stop
// k d + k3 d³ (d = max(0, δ - gap)), hard limit, rebound stop, less the static offset.
// Absent stops have zero stiffness and a gap out of reach.
fn spring_force(x: f32) -> f32 {
    var f: f32;
    if has(F_SPRING_TABLE) && SPRING_UNIFORM {
        f = spring_uniform(x);
    } else if has(F_SPRING_TABLE) {
        f = table_eval(P.spring_table, P.spring_table_len, x);
    } else {
        f = P.spring_rate * x;
    }
    if has(F_STOPS) {
        let d = max(x - P.bump_gap, 0.0);
        f = f + d * (P.bump_stiffness + P.bump_progression * d * d);
        f = f + P.hard_stiffness * max(x - P.hard_compression, 0.0);
        f = f - P.rebound_stiffness * max(P.rebound_compression - x, 0.0);
    }
    return f - P.spring_offset;
}

// Static damper characteristic F_s(v, u) (N) at compression velocity v (m/s), blend u (1).
fn damper_static(v: f32, u: f32) -> f32 {
    if damper_is(DAMPER_LINEAR) {
        return P.damper_c_low * v;
    }
    if damper_is(DAMPER_BILINEAR) {
        let vc = min(max(v, -P.damper_v_knee), P.damper_v_knee);
        return P.damper_c_high * v + (P.damper_c_low - P.damper_c_high) * vc;
    }
    if !damper_kind_present(DAMPER_TABLE) && !damper_kind_present(DAMPER_ADJUSTABLE) {
        return 0.0;
    }
    if DAMPER_UNIFORM {
        // every variant has this one table damper (pipeline.rs: hinge constants)
        return damper_uniform(v);
    }
    let fs = table_eval(P.damper_table, P.damper_table_len, v);
    if !damper_kind_present(DAMPER_ADJUSTABLE) || damper_is(DAMPER_TABLE) {
        return fs;
    }
    return fs + u * (table_eval(P.firm_table, P.firm_table_len, v) - fs);
}

// Dry friction F_c tanh(v / v_ε) (N).
fn friction(v: f32) -> f32 {
    if has(F_FRICTION) {
        return P.friction_force * tanh_f(v * P.inv_friction_velocity);
    }
    return 0.0;
}

// Dynamic tire force ΔF_t (N) for Δz = z_r - z_m (m), Δż (m/s); never below -W with lift-off.
fn tire_force(dz: f32, dv: f32) -> f32 {
    let f = P.tire_stiffness * dz + P.tire_damping * dv;
    if has(F_LIFT_OFF) {
        return max(f, -P.wheel_load);
    }
    return f;
}

fn forces(y: Y, road: vec2<f32>) -> Forces {
    let defl = y.zu - y.zs;
    let vc = y.vu - y.vs;
    let fs = spring_force(defl);
    var fv: f32;
    if has(F_HYSTERESIS) {
        fv = y.fh;
    } else {
        fv = damper_static(vc, y.u);
    }
    let fd = fv + friction(vc);
    let ft = tire_force(road.x - y.zu, road.y - y.vu);
    return Forces(fs, fd, ft, (fs + fd) * P.inv_sprung_mass, (ft - fs - fd) * P.inv_unsprung_mass);
}

// dy/dt at half step j (the adjustable damper's command steps at half step control_half_step).
fn deriv(j: u32, y: Y, road: vec2<f32>) -> Y {
    let f = forces(y, road);
    var d = Y(y.vs, f.acc_s, y.vu, f.acc_u, 0.0, 0.0);
    if has(F_HYSTERESIS) {
        let vc = y.vu - y.vs;
        d.fh = (damper_static(vc, y.u) - y.fh) * P.inv_hysteresis_time;
    }
    if has(F_CONTROL) {
        let cmd = select(P.control_initial, P.control_command, j >= P.control_half_step);
        d.u = (cmd - y.u) * P.inv_response_time;
    }
    return d;
}

// y + a k; the lag and blend states only where a variant of the batch has them (else their
// derivative is 0 and they keep their value).
fn axpy(y: Y, a: f32, k: Y) -> Y {
    var r = Y(y.zs + a * k.zs, y.vs + a * k.vs, y.zu + a * k.zu, y.vu + a * k.vu, y.fh, y.u);
    if has(F_HYSTERESIS) {
        r.fh = y.fh + a * k.fh;
    }
    if has(F_CONTROL) {
        r.u = y.u + a * k.u;
    }
    return r;
}

// One classical RK4 step of h from half step j; roads at j, j + 1, j + 2.
fn rk4(j: u32, y: Y, r0: vec2<f32>, r1: vec2<f32>, r2: vec2<f32>) -> Y {
    let k1 = deriv(j, y, r0);
    let k2 = deriv(j + 1u, axpy(y, P.half_h, k1), r1);
    let k3 = deriv(j + 1u, axpy(y, P.half_h, k2), r1);
    let k4 = deriv(j + 2u, axpy(y, P.h, k3), r2);
    let s = P.sixth_h;
    var r = Y(
        y.zs + s * (k1.zs + 2.0 * (k2.zs + k3.zs) + k4.zs),
        y.vs + s * (k1.vs + 2.0 * (k2.vs + k3.vs) + k4.vs),
        y.zu + s * (k1.zu + 2.0 * (k2.zu + k3.zu) + k4.zu),
        y.vu + s * (k1.vu + 2.0 * (k2.vu + k3.vu) + k4.vu),
        y.fh,
        y.u,
    );
    if has(F_HYSTERESIS) {
        r.fh = y.fh + s * (k1.fh + 2.0 * (k2.fh + k3.fh) + k4.fh);
    }
    if has(F_CONTROL) {
        r.u = y.u + s * (k1.u + 2.0 * (k2.u + k3.u) + k4.u);
    }
    return r;
}

fn healthy(y: Y) -> bool {
    return abs(y.zs) < RUNAWAY_DISPLACEMENT && abs(y.zu) < RUNAWAY_DISPLACEMENT
        && abs(y.vs) < RUNAWAY_VELOCITY && abs(y.vu) < RUNAWAY_VELOCITY
        && is_finite_f(y.zs) && is_finite_f(y.vs) && is_finite_f(y.zu)
        && is_finite_f(y.vu) && is_finite_f(y.fh) && is_finite_f(y.u);
}

// ---- road ----

// Moves one segment's phase from half step j to j + 1 when the segment has started.
fn seg_advance(j: u32, sg: Segment, ph: Phase) -> Phase {
    if j >= sg.j_start {
        return phase_step(ph, sg.dd2, sg.dd1, sg.dd0);
    }
    return ph;
}

// Adds one segment's road displacement and velocity at half step j to zv = (z_r, ż_r):
// A w(τ) sin φ and A (w' sin φ + w 2π f(τ) cos φ) while the segment is active, f(τ) = f_0 + r τ.
fn seg_road(j: u32, sg: Segment, ph: Phase, zv: vec2<f32>) -> vec2<f32> {
    var z = zv.x;
    var v = zv.y;
    if j >= sg.j_start && j <= sg.j_end {
        let sc = sincos_turns(ph.hi);
        let tau = f32(j - sg.j_start) * P.half_h + sg.tau_start;
        var w = 1.0;
        var dw = 0.0;
        if TAPER && sg.taper > 0.0 {
            // distance to the nearer end (s), each from its own end so that it stays exact
            let to_end = f32(sg.j_end - j) * P.half_h + sg.tau_end;
            let rising = tau < sg.taper;
            if rising || to_end < sg.taper {
                let edge = select(to_end, tau, rising);
                let tc = sincos_turns(u32(max(edge, 0.0) * sg.taper_turns));
                w = 0.5 * (1.0 - tc.y);
                dw = select(-sg.taper_slope, sg.taper_slope, rising) * tc.x;
            }
        }
        let f = sg.start_frequency + sg.rate * tau;
        z = z + sg.amplitude * w * sc.x;
        v = v + sg.amplitude * (dw * sc.x + w * (TAU * f) * sc.y);
    }
    return vec2<f32>(z, v);
}

// Adds the random-road harmonics Σ A_i sin θ_i, Σ A_i ω_i cos θ_i at half step j to zv.
fn harmonics_road(j: u32, zv: vec2<f32>) -> vec2<f32> {
    if !ROAD_HARMONICS {
        return zv;
    }
    var z = zv.x;
    var v = zv.y;
    var i = 0u;
    for (; i < P.harmonic_count; i++) {
        let hm = road_harmonics[P.harmonic_first + i];
        let sc = sincos_turns(phase_at(j, hm.inc_hi, hm.inc_lo, hm.phase_hi, hm.phase_lo));
        z = z + hm.amplitude * sc.x;
        v = v + hm.amp_velocity * sc.y;
    }
    if i < P.harmonic_count {
        cut = true;
    }
    return vec2<f32>(z, v);
}

// (sin φ, cos φ) of the sine road sg at half step j, from the exact integer phase.
fn sine_anchor(j: u32, sg: Segment) -> vec2<f32> {
    return sincos_turns(phase_at(j, sg.d2, sg.d1, sg.phase_hi, sg.phase_lo));
}

// (sin, cos) one half step on: the rotation by the segment's increment.
fn sine_rotate(sc: vec2<f32>, sg: Segment) -> vec2<f32> {
    return vec2<f32>(sc.x * sg.rot_cos + sc.y * sg.rot_sin, sc.y * sg.rot_cos - sc.x * sg.rot_sin);
}

// The sine road (z_r, ż_r) = (A sin φ, A 2π f cos φ) at (sin φ, cos φ) = sc.
fn sine_road(sc: vec2<f32>, sg: Segment) -> vec2<f32> {
    return vec2<f32>(sg.amplitude * sc.x, sg.amplitude * ((TAU * sg.start_frequency) * sc.y));
}

// ---- observers ----

fn add_proj(row: u32, b: f32, vals: array<f32, 8>) {
    let o = row * CH;
    proj[o] = proj[o] + b * vals[0];
    proj[o + 1u] = proj[o + 1u] + b * vals[1];
    proj[o + 2u] = proj[o + 2u] + b * vals[2];
    proj[o + 3u] = proj[o + 3u] + b * vals[3];
    proj[o + 4u] = proj[o + 4u] + b * vals[4];
    proj[o + 5u] = proj[o + 5u] + b * vals[5];
    proj[o + 6u] = proj[o + 6u] + b * vals[6];
    proj[o + 7u] = proj[o + 7u] + b * vals[7];
}

// One output sample after step n (t = n dt) of state y with road r.
fn observe(n: u32, y: Y, road: vec2<f32>) {
    let f = forces(y, road);
    let defl = y.zu - y.zs;
    let vals = array<f32, 8>(road.x, y.zs, y.zu, f.acc_s, f.acc_u, defl, f.tire, f.damper);
    let lifted = has(F_LIFT_OFF) && f.tire <= -P.wheel_load;
    let bump = defl > P.bump_gap || defl > P.hard_compression;
    if has(F_RECORD) && n_samples < chunk.rec_capacity {
        let o = (P.record_slot * chunk.rec_capacity + n_samples) * REC_WORDS;
        for (var c = 0u; c < 8u; c++) {
            rec[o + c] = bitcast<u32>(vals[c]);
        }
        rec[o + 8u] = select(0u, 1u, lifted) | select(0u, 2u, bump);
    }
    n_samples = n_samples + 1u;
    n_lifted = n_lifted + select(0u, 1u, lifted);
    n_bump = n_bump + select(0u, 1u, bump);
    for (var c = 0u; c < 7u; c++) {
        let x = vals[c + 1u];
        st_min[c] = min(st_min[c], x);
        st_max[c] = max(st_max[c], x);
        st_sum[c] = st_sum[c] + x;
        st_sq[c] = st_sq[c] + x * x;
    }
    if has(F_HARMONIC) {
        // basis 1, cos kθ, sin kθ at θ = 2π f n dt, by angle addition from the exact phase
        let sc1 = sincos_turns(phase_at(n, P.fit_inc_hi, P.fit_inc_lo, 0u, 0u));
        add_proj(0u, 1.0, vals);
        var ck = sc1.y;
        var sk = sc1.x;
        for (var k = 0u; k < HARMONICS; k++) {
            add_proj(1u + 2u * k, ck, vals);
            add_proj(2u + 2u * k, sk, vals);
            let cn = ck * sc1.y - sk * sc1.x;
            sk = sk * sc1.y + ck * sc1.x;
            ck = cn;
        }
    }
    if has(F_HISTOGRAM) {
        let o = V * chunk.hist_stride;
        if defl < P.hist_lo {
            hist[o] = hist[o] + 1u;
        } else if defl >= P.hist_hi {
            hist[o + 1u] = hist[o + 1u] + 1u;
        } else {
            let b = min(u32((defl - P.hist_lo) * P.hist_scale), P.hist_bins - 1u);
            hist[o + 2u + b] = hist[o + 2u + b] + 1u;
        }
    }
}

// Segment i of this variant (a zero segment beyond its count: never evaluated).
fn load_segment(i: u32) -> Segment {
    var sg: Segment;
    if i < P.segment_count {
        sg = segments[P.segment_first + i];
    }
    return sg;
}

// Phase of segment i at the start of the chunk: from the segment on the first chunk, else from
// the saved state.
fn load_phase(i: u32, sg: Segment, st: State) -> Phase {
    if chunk.first != 0u {
        return Phase(sg.phase_hi, sg.phase_lo, sg.d2, sg.d1, sg.d0);
    }
    let o = i * SEG_WORDS;
    return Phase(st.seg[o], st.seg[o + 1u], st.seg[o + 2u], st.seg[o + 3u], st.seg[o + 4u]);
}

fn save_phase(st: ptr<function, State>, i: u32, ph: Phase) {
    let o = i * SEG_WORDS;
    (*st).seg[o] = ph.hi;
    (*st).seg[o + 1u] = ph.lo;
    (*st).seg[o + 2u] = ph.d2;
    (*st).seg[o + 3u] = ph.d1;
    (*st).seg[o + 4u] = ph.d0;
}

// ---- kernel ----

@compute @workgroup_size(WORKGROUP)
fn integrate(@builtin(workgroup_id) wg: vec3<u32>, @builtin(local_invocation_index) li: u32) {
    let v = (wg.y * chunk.groups_x + wg.x) * WORKGROUP + li;
    if v >= chunk.n_variants {
        return;
    }
    V = v;
    P = params[v];
    var st = states[v];
    if chunk.first != 0u {
        st.zs = 0.0;
        st.vs = 0.0;
        st.zu = 0.0;
        st.vu = 0.0;
        st.fh = 0.0;
        st.u = select(0.0, P.control_initial, has(F_CONTROL));
        st.steps_done = 0u;
        st.status = 0u;
    }
    // up to MAX_SEGMENTS segments, each in its own variables (no indexed array in the loop)
    let nseg = P.segment_count;
    let g0 = load_segment(0u);
    let g1 = load_segment(1u);
    let g2 = load_segment(2u);
    let g3 = load_segment(3u);
    var h0 = load_phase(0u, g0, st);
    var h1 = load_phase(1u, g1, st);
    var h2 = load_phase(2u, g2, st);
    var h3 = load_phase(3u, g3, st);
    n_samples = 0u;
    n_lifted = 0u;
    n_bump = 0u;
    cut = false;
    for (var c = 0u; c < 7u; c++) {
        st_min[c] = 3.0e38;
        st_max[c] = -3.0e38;
        st_sum[c] = 0.0;
        st_sq[c] = 0.0;
    }
    // by rows of 8, so that the compiler unrolls the loop and every index into proj is a
    // constant (a dynamically indexed private array lives in slow scratch memory on llvmpipe)
    for (var r = 0u; r < NB; r++) {
        let o = r * CH;
        proj[o] = 0.0;
        proj[o + 1u] = 0.0;
        proj[o + 2u] = 0.0;
        proj[o + 3u] = 0.0;
        proj[o + 4u] = 0.0;
        proj[o + 5u] = 0.0;
        proj[o + 6u] = 0.0;
        proj[o + 7u] = 0.0;
    }
    var y = Y(st.zs, st.vs, st.zu, st.vu, st.fh, st.u);
    var road = vec2<f32>(st.road_z, st.road_v);
    var n = st.steps_done;
    var status = st.status;
    // the sine road's (sin φ, cos φ) at the step's start
    // (at the run's start, then carried in the state, so that the road does not depend on how
    // the run is cut into dispatches)
    var sc = vec2<f32>(0.0, 1.0);
    if SINE_ROAD && chunk.first != 0u {
        sc = sine_anchor(0u, g0);
    } else if SINE_ROAD {
        sc = vec2<f32>(bitcast<f32>(st.seg[0]), bitcast<f32>(st.seg[1]));
    }
    if chunk.first != 0u && SINE_ROAD {
        road = sine_road(sc, g0);
        if P.sample_start == 0u {
            observe(0u, y, road);
        }
    } else if chunk.first != 0u {
        var zv = vec2<f32>(0.0, 0.0);
        if SEGMENTS > 0u && nseg > 0u { zv = seg_road(0u, g0, h0, zv); }
        if SEGMENTS > 1u && nseg > 1u { zv = seg_road(0u, g1, h1, zv); }
        if SEGMENTS > 2u && nseg > 2u { zv = seg_road(0u, g2, h2, zv); }
        if SEGMENTS > 3u && nseg > 3u { zv = seg_road(0u, g3, h3, zv); }
        road = harmonics_road(0u, zv);
        if P.sample_start == 0u {
            observe(0u, y, road);
        }
    }
    let end = min(chunk.step_end, P.steps);
    // the first output step after n: sample_start, then every decimation-th step (a counter
    // instead of a remainder per step)
    let m0 = n + 1u;
    // the next step at which a sine road is re-anchored: the next multiple of the interval
    var anchor = (n / SINE_ANCHOR_STEPS + 1u) * SINE_ANCHOR_STEPS;
    var next = P.sample_start;
    if m0 > P.sample_start {
        let r = (m0 - P.sample_start) % P.decimation;
        next = m0 + select(P.decimation - r, 0u, r == 0u);
    }
    // steps in runs up to the next output sample, so that a SIMD driver (llvmpipe, which runs
    // both sides of every branch) evaluates the observers and the divergence check once per
    // sample, not once per step (a state that runs away stays beyond the limits, or non-finite,
    // until the sample: divergence is reported at the first sample at or after it)
    loop {
        if n >= end || status != 0u {
            break;
        }
        var stop = min(end, next);
        if SINE_ROAD {
            stop = min(stop, anchor);
        }
        loop {
            if n >= stop {
                break;
            }
            let j = 2u * n;
            var r1: vec2<f32>;
            var r2: vec2<f32>;
            if SINE_ROAD {
                let s1 = sine_rotate(sc, g0);
                r1 = sine_road(s1, g0);
                sc = sine_rotate(s1, g0);
                r2 = sine_road(sc, g0);
            } else {
                if SEGMENTS > 0u && nseg > 0u { h0 = seg_advance(j, g0, h0); }
                if SEGMENTS > 1u && nseg > 1u { h1 = seg_advance(j, g1, h1); }
                if SEGMENTS > 2u && nseg > 2u { h2 = seg_advance(j, g2, h2); }
                if SEGMENTS > 3u && nseg > 3u { h3 = seg_advance(j, g3, h3); }
                var zv = vec2<f32>(0.0, 0.0);
                if SEGMENTS > 0u && nseg > 0u { zv = seg_road(j + 1u, g0, h0, zv); }
                if SEGMENTS > 1u && nseg > 1u { zv = seg_road(j + 1u, g1, h1, zv); }
                if SEGMENTS > 2u && nseg > 2u { zv = seg_road(j + 1u, g2, h2, zv); }
                if SEGMENTS > 3u && nseg > 3u { zv = seg_road(j + 1u, g3, h3, zv); }
                r1 = harmonics_road(j + 1u, zv);
                if SEGMENTS > 0u && nseg > 0u { h0 = seg_advance(j + 1u, g0, h0); }
                if SEGMENTS > 1u && nseg > 1u { h1 = seg_advance(j + 1u, g1, h1); }
                if SEGMENTS > 2u && nseg > 2u { h2 = seg_advance(j + 1u, g2, h2); }
                if SEGMENTS > 3u && nseg > 3u { h3 = seg_advance(j + 1u, g3, h3); }
                zv = vec2<f32>(0.0, 0.0);
                if SEGMENTS > 0u && nseg > 0u { zv = seg_road(j + 2u, g0, h0, zv); }
                if SEGMENTS > 1u && nseg > 1u { zv = seg_road(j + 2u, g1, h1, zv); }
                if SEGMENTS > 2u && nseg > 2u { zv = seg_road(j + 2u, g2, h2, zv); }
                if SEGMENTS > 3u && nseg > 3u { zv = seg_road(j + 2u, g3, h3, zv); }
                r2 = harmonics_road(j + 2u, zv);
            }
            y = rk4(j, y, road, r1, r2);
            road = r2;
            n = n + 1u;
        }
        if SINE_ROAD && n == anchor {
            // the rotation's rounding put back: the exact phase, outside the step loop
            sc = sine_anchor(2u * n, g0);
            road = sine_road(sc, g0);
            anchor = anchor + SINE_ANCHOR_STEPS;
        }
        if !healthy(y) {
            status = STATUS_DIVERGED;
        } else if n == next {
            observe(n, y, road);
            next = next + P.decimation;
        }
    }
    if cut || (status == 0u && n < end) {
        status = STATUS_CUT;
    }
    st.zs = y.zs;
    st.vs = y.vs;
    st.zu = y.zu;
    st.vu = y.vu;
    st.fh = y.fh;
    st.u = y.u;
    st.road_z = road.x;
    st.road_v = road.y;
    st.steps_done = n;
    st.status = status;
    if SINE_ROAD {
        st.seg[0] = bitcast<u32>(sc.x);
        st.seg[1] = bitcast<u32>(sc.y);
    } else {
        if SEGMENTS > 0u && nseg > 0u { save_phase(&st, 0u, h0); }
        if SEGMENTS > 1u && nseg > 1u { save_phase(&st, 1u, h1); }
        if SEGMENTS > 2u && nseg > 2u { save_phase(&st, 2u, h2); }
        if SEGMENTS > 3u && nseg > 3u { save_phase(&st, 3u, h3); }
    }
    states[v] = st;
    fold_accumulator(v * chunk.acc_stride, n, status);
}

// acc[o], acc[o + 1] (a compensated pair hi + lo) += x; (x, 0) on the first dispatch.
fn fold_sum(o: u32, x: f32) {
    if chunk.first != 0u {
        acc[o] = bitcast<u32>(x);
        acc[o + 1u] = 0u;
        return;
    }
    let hi = bitcast<f32>(acc[o]);
    let s = hi + x;
    let b = s - hi;
    let e = (hi - (s - b)) + (x - b);
    acc[o] = bitcast<u32>(s);
    acc[o + 1u] = bitcast<u32>(bitcast<f32>(acc[o + 1u]) + e);
}

// Folds this dispatch's counts and partial sums into the variant's accumulator at word a.
fn fold_accumulator(a: u32, n: u32, status: u32) {
    let first = chunk.first != 0u;
    acc[a + ACC_STEPS] = n;
    acc[a + ACC_STATUS] = status;
    acc[a + ACC_CHUNK_SAMPLES] = n_samples;
    acc[a + ACC_SAMPLES] = select(acc[a + ACC_SAMPLES], 0u, first) + n_samples;
    acc[a + ACC_LIFTED] = select(acc[a + ACC_LIFTED], 0u, first) + n_lifted;
    acc[a + ACC_BUMP] = select(acc[a + ACC_BUMP], 0u, first) + n_bump;
    for (var c = 0u; c < 7u; c++) {
        let o = a + ACC_STATS + ACC_STAT_WORDS * c;
        if first {
            acc[o] = bitcast<u32>(st_min[c]);
            acc[o + 1u] = bitcast<u32>(st_max[c]);
        } else {
            acc[o] = bitcast<u32>(min(bitcast<f32>(acc[o]), st_min[c]));
            acc[o + 1u] = bitcast<u32>(max(bitcast<f32>(acc[o + 1u]), st_max[c]));
        }
        fold_sum(o + 2u, st_sum[c]);
        fold_sum(o + 4u, st_sq[c]);
    }
    if has(F_HARMONIC) {
        for (var r = 0u; r < NB; r++) {
            let o = r * CH;
            let b = a + ACC_HEAD + ACC_PROJ_WORDS * o;
            fold_sum(b, proj[o]);
            fold_sum(b + 2u, proj[o + 1u]);
            fold_sum(b + 4u, proj[o + 2u]);
            fold_sum(b + 6u, proj[o + 3u]);
            fold_sum(b + 8u, proj[o + 4u]);
            fold_sum(b + 10u, proj[o + 5u]);
            fold_sum(b + 12u, proj[o + 6u]);
            fold_sum(b + 14u, proj[o + 7u]);
        }
    }
}
