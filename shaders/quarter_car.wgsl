// The quarter car about static equilibrium (src/model/quarter_car.rs), integrated with fixed-step
// RK4 (src/engine/rk4.rs), one invocation per variant, a chunk of steps per dispatch.
// Concatenated after fmath.wgsl and phase.wgsl; the host replaces the HARMONICS line.
//
// State y = [z_M (m), ż_M (m/s), z_m (m), ż_m (m/s), F_v (N), u (1)];
//     M z̈_M = ΔF_s(z_m - z_M) + F_d,    m z̈_m = ΔF_t - ΔF_s - F_d,
//     F_d = F_v + F_c tanh(v / v_ε),    dF_v/dt = (F_s(v, u) - F_v) / τ (hysteresis),
//     du/dt = (u_cmd - u) / τ_r (adjustable damper),    ΔF_t = max(k_t Δz + c_t Δż, -W) (lift-off).
// Every output sample feeds per-chunk partial sums (statistics and the first-harmonic
// projections), which the host adds in f64; histograms count on the device.
// Struct layouts must match src/gpu/layout.rs (a unit test checks every offset).

// Harmonics K of the least-squares fit (replaced by the host: the batch's largest K).
const HARMONICS: u32 = 5u;
// Features some variant of the batch uses (replaced by the host, see pipeline.rs KernelSpec):
// OR of the feature flags, damper kinds present (bit kind >> 1), most segments of a variant,
// whether any segment tapers. Code for an absent feature is removed when the kernel compiles.
const ANY_FLAGS: u32 = 0xffffffffu;
// AND of the feature flags: features every variant of the batch uses (their tests fold away).
const ALL_FLAGS: u32 = 0u;
const DAMPER_KINDS: u32 = 15u;
const SEGMENTS: u32 = 4u;
const TAPER: bool = true;
// Basis functions of the fit: 1, cos kθ, sin kθ for k = 1..K.
const NB: u32 = 2u * HARMONICS + 1u;
// Channels of the fit on the device: road z_r, z_M, z_m, z̈_M, z̈_m, deflection, ΔF_t, F_d.
const CH: u32 = 8u;
const WORKGROUP: u32 = 64u;
const MAX_SEGMENTS: u32 = 4u;
// Words per segment phase state (Phase).
const SEG_WORDS: u32 = 5u;
// Accumulator words before the projections: steps, status, samples, lifted, bump, 7 × 4 stats.
const ACC_HEAD: u32 = 33u;
// Recorded words per sample: the 8 channels and the contact flags.
const REC_WORDS: u32 = 9u;
// Divergence limits (m, m/s), as in src/engine/cpu.rs.
const RUNAWAY_DISPLACEMENT: f32 = 10.0;
const RUNAWAY_VELOCITY: f32 = 1000.0;

const F_SPRING_TABLE: u32 = 1u;
const F_DAMPER_MASK: u32 = 6u;
const DAMPER_LINEAR: u32 = 0u;
const DAMPER_BILINEAR: u32 = 2u;
const DAMPER_TABLE: u32 = 4u;
const DAMPER_ADJUSTABLE: u32 = 6u;
const F_HYSTERESIS: u32 = 8u;
const F_FRICTION: u32 = 16u;
const F_CONTROL: u32 = 32u;
const F_LIFT_OFF: u32 = 64u;
const F_HARMONIC: u32 = 128u;
const F_HISTOGRAM: u32 = 256u;
const F_RECORD: u32 = 512u;

// Per-dispatch settings.
struct Chunk {
    // Last step (exclusive) of this chunk.
    step_end: u32,
    // 1 on the first chunk of a batch: initialise the state.
    first: u32,
    // Variants in the batch.
    n_variants: u32,
    // Workgroups along x (2-D dispatch beyond the per-dimension limit).
    groups_x: u32,
    // Words per variant in `acc`.
    acc_stride: u32,
    // Words per variant in `hist`.
    hist_stride: u32,
    // Samples per recorded variant in `rec`.
    rec_capacity: u32,
    pad: u32,
}

// Per-variant parameters (SI units; see layout.rs for each field).
struct Params {
    inv_sprung_mass: f32,
    inv_unsprung_mass: f32,
    wheel_load: f32,
    flags: u32,
    spring_rate: f32,
    spring_offset: f32,
    spring_table: u32,
    spring_table_len: u32,
    bump_gap: f32,
    bump_stiffness: f32,
    bump_progression: f32,
    hard_compression: f32,
    hard_stiffness: f32,
    rebound_compression: f32,
    rebound_stiffness: f32,
    damper_c_low: f32,
    damper_c_high: f32,
    damper_v_knee: f32,
    damper_table: u32,
    damper_table_len: u32,
    firm_table: u32,
    firm_table_len: u32,
    inv_hysteresis_time: f32,
    friction_force: f32,
    inv_friction_velocity: f32,
    control_initial: f32,
    control_command: f32,
    control_half_step: u32,
    inv_response_time: f32,
    tire_stiffness: f32,
    tire_damping: f32,
    h: f32,
    half_h: f32,
    sixth_h: f32,
    steps: u32,
    segment_first: u32,
    segment_count: u32,
    harmonic_first: u32,
    harmonic_count: u32,
    sample_start: u32,
    decimation: u32,
    fit_inc_hi: u32,
    fit_inc_lo: u32,
    hist_bins: u32,
    hist_lo: f32,
    hist_hi: f32,
    hist_scale: f32,
    record_slot: u32,
}

// One chirp segment or sine of the road input.
struct Segment {
    amplitude: f32,
    start_frequency: f32,
    rate: f32,
    tau_start: f32,
    duration: f32,
    taper: f32,
    taper_turns: f32,
    taper_slope: f32,
    j_start: u32,
    j_end: u32,
    phase_hi: u32,
    phase_lo: u32,
    d2: u32,
    d1: u32,
    d0: u32,
    dd2: u32,
    dd1: u32,
    dd0: u32,
    tau_end: f32,
    pad1: u32,
}

// One harmonic of a random road (constant frequency).
struct Harmonic {
    amplitude: f32,
    amp_velocity: f32,
    inc_hi: u32,
    inc_lo: u32,
    phase_hi: u32,
    phase_lo: u32,
}

// Integration state kept on the device between chunks.
struct State {
    zs: f32,
    vs: f32,
    zu: f32,
    vu: f32,
    fh: f32,
    u: f32,
    road_z: f32,
    road_v: f32,
    steps_done: u32,
    status: u32,
    seg: array<u32, 20>,
}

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
    if has(F_SPRING_TABLE) {
        f = table_eval(P.spring_table, P.spring_table_len, x);
    } else {
        f = P.spring_rate * x;
    }
    let d = max(x - P.bump_gap, 0.0);
    f = f + d * (P.bump_stiffness + P.bump_progression * d * d);
    f = f + P.hard_stiffness * max(x - P.hard_compression, 0.0);
    f = f - P.rebound_stiffness * max(P.rebound_compression - x, 0.0);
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

fn axpy(y: Y, a: f32, k: Y) -> Y {
    return Y(y.zs + a * k.zs, y.vs + a * k.vs, y.zu + a * k.zu, y.vu + a * k.vu, y.fh + a * k.fh, y.u + a * k.u);
}

// One classical RK4 step of h from half step j; roads at j, j + 1, j + 2.
fn rk4(j: u32, y: Y, r0: vec2<f32>, r1: vec2<f32>, r2: vec2<f32>) -> Y {
    let k1 = deriv(j, y, r0);
    let k2 = deriv(j + 1u, axpy(y, P.half_h, k1), r1);
    let k3 = deriv(j + 1u, axpy(y, P.half_h, k2), r1);
    let k4 = deriv(j + 2u, axpy(y, P.h, k3), r2);
    let s = P.sixth_h;
    return Y(
        y.zs + s * (k1.zs + 2.0 * (k2.zs + k3.zs) + k4.zs),
        y.vs + s * (k1.vs + 2.0 * (k2.vs + k3.vs) + k4.vs),
        y.zu + s * (k1.zu + 2.0 * (k2.zu + k3.zu) + k4.zu),
        y.vu + s * (k1.vu + 2.0 * (k2.vu + k3.vu) + k4.vu),
        y.fh + s * (k1.fh + 2.0 * (k2.fh + k3.fh) + k4.fh),
        y.u + s * (k1.u + 2.0 * (k2.u + k3.u) + k4.u),
    );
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
    var z = zv.x;
    var v = zv.y;
    for (var i = 0u; i < P.harmonic_count; i++) {
        let hm = road_harmonics[P.harmonic_first + i];
        let sc = sincos_turns(phase_at(j, hm.inc_hi, hm.inc_lo, hm.phase_hi, hm.phase_lo));
        z = z + hm.amplitude * sc.x;
        v = v + hm.amp_velocity * sc.y;
    }
    return vec2<f32>(z, v);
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

@compute @workgroup_size(64)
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
    if chunk.first != 0u {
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
    var n = st.steps_done;
    var status = st.status;
    let end = min(chunk.step_end, P.steps);
    // the first output step after n: sample_start, then every decimation-th step (a counter
    // instead of a remainder per step)
    let m0 = n + 1u;
    var next = P.sample_start;
    if m0 > P.sample_start {
        let r = (m0 - P.sample_start) % P.decimation;
        next = m0 + select(P.decimation - r, 0u, r == 0u);
    }
    // steps in runs up to the next output sample, so that a SIMD driver (llvmpipe, which runs
    // both sides of every branch) evaluates the observers once per sample, not once per step
    loop {
        if n >= end || status != 0u {
            break;
        }
        let stop = min(end, next);
        loop {
            if n >= stop {
                break;
            }
            let j = 2u * n;
            if SEGMENTS > 0u && nseg > 0u { h0 = seg_advance(j, g0, h0); }
            if SEGMENTS > 1u && nseg > 1u { h1 = seg_advance(j, g1, h1); }
            if SEGMENTS > 2u && nseg > 2u { h2 = seg_advance(j, g2, h2); }
            if SEGMENTS > 3u && nseg > 3u { h3 = seg_advance(j, g3, h3); }
            var zv = vec2<f32>(0.0, 0.0);
            if SEGMENTS > 0u && nseg > 0u { zv = seg_road(j + 1u, g0, h0, zv); }
            if SEGMENTS > 1u && nseg > 1u { zv = seg_road(j + 1u, g1, h1, zv); }
            if SEGMENTS > 2u && nseg > 2u { zv = seg_road(j + 1u, g2, h2, zv); }
            if SEGMENTS > 3u && nseg > 3u { zv = seg_road(j + 1u, g3, h3, zv); }
            let r1 = harmonics_road(j + 1u, zv);
            if SEGMENTS > 0u && nseg > 0u { h0 = seg_advance(j + 1u, g0, h0); }
            if SEGMENTS > 1u && nseg > 1u { h1 = seg_advance(j + 1u, g1, h1); }
            if SEGMENTS > 2u && nseg > 2u { h2 = seg_advance(j + 1u, g2, h2); }
            if SEGMENTS > 3u && nseg > 3u { h3 = seg_advance(j + 1u, g3, h3); }
            zv = vec2<f32>(0.0, 0.0);
            if SEGMENTS > 0u && nseg > 0u { zv = seg_road(j + 2u, g0, h0, zv); }
            if SEGMENTS > 1u && nseg > 1u { zv = seg_road(j + 2u, g1, h1, zv); }
            if SEGMENTS > 2u && nseg > 2u { zv = seg_road(j + 2u, g2, h2, zv); }
            if SEGMENTS > 3u && nseg > 3u { zv = seg_road(j + 2u, g3, h3, zv); }
            let r2 = harmonics_road(j + 2u, zv);
            y = rk4(j, y, road, r1, r2);
            road = r2;
            n = n + 1u;
            if !healthy(y) {
                status = 1u;
                break;
            }
        }
        if status == 0u && n == next {
            observe(n, y, road);
            next = next + P.decimation;
        }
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
    if SEGMENTS > 0u && nseg > 0u { save_phase(&st, 0u, h0); }
    if SEGMENTS > 1u && nseg > 1u { save_phase(&st, 1u, h1); }
    if SEGMENTS > 2u && nseg > 2u { save_phase(&st, 2u, h2); }
    if SEGMENTS > 3u && nseg > 3u { save_phase(&st, 3u, h3); }
    states[v] = st;
    let a = v * chunk.acc_stride;
    acc[a] = n;
    acc[a + 1u] = status;
    acc[a + 2u] = n_samples;
    acc[a + 3u] = n_lifted;
    acc[a + 4u] = n_bump;
    for (var c = 0u; c < 7u; c++) {
        let o = a + 5u + 4u * c;
        acc[o] = bitcast<u32>(st_min[c]);
        acc[o + 1u] = bitcast<u32>(st_max[c]);
        acc[o + 2u] = bitcast<u32>(st_sum[c]);
        acc[o + 3u] = bitcast<u32>(st_sq[c]);
    }
    if has(F_HARMONIC) {
        for (var r = 0u; r < NB; r++) {
            let o = r * CH;
            let b = a + ACC_HEAD + o;
            acc[b] = bitcast<u32>(proj[o]);
            acc[b + 1u] = bitcast<u32>(proj[o + 1u]);
            acc[b + 2u] = bitcast<u32>(proj[o + 2u]);
            acc[b + 3u] = bitcast<u32>(proj[o + 3u]);
            acc[b + 4u] = bitcast<u32>(proj[o + 4u]);
            acc[b + 5u] = bitcast<u32>(proj[o + 5u]);
            acc[b + 6u] = bitcast<u32>(proj[o + 6u]);
            acc[b + 7u] = bitcast<u32>(proj[o + 7u]);
        }
    }
}
