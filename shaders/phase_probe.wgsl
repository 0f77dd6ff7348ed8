// Test kernel: advances chirp phases by whole dispatches of half steps and reports the angle the
// road kernel would use, so the host can check the exact-phase scheme against f64 over a 600 s
// run. Concatenated after the generated prelude (ProbeConfig), fmath.wgsl and phase.wgsl.
//
// Per invocation, 11 words: the phase (hi, lo, d2, d1, d0), dd (dd2, dd1, dd0), then the outputs
// angle (rad, f32 bits, in [-π, π)), sin and cos.

@group(0) @binding(0) var<uniform> cfg: ProbeConfig;
@group(0) @binding(1) var<storage, read_write> probe: array<u32>;

@compute @workgroup_size(64)
fn probe_phase(@builtin(global_invocation_id) gid: vec3<u32>) {
    let i = gid.x;
    if i >= cfg.count {
        return;
    }
    let o = i * 11u;
    var p = Phase(probe[o], probe[o + 1u], probe[o + 2u], probe[o + 3u], probe[o + 4u]);
    let dd2 = probe[o + 5u];
    let dd1 = probe[o + 6u];
    let dd0 = probe[o + 7u];
    for (var k = 0u; k < cfg.half_steps; k++) {
        p = phase_step(p, dd2, dd1, dd0);
    }
    probe[o] = p.hi;
    probe[o + 1u] = p.lo;
    probe[o + 2u] = p.d2;
    probe[o + 3u] = p.d1;
    probe[o + 4u] = p.d0;
    let sc = sincos_turns(p.hi);
    probe[o + 8u] = bitcast<u32>(turns_to_angle(p.hi));
    probe[o + 9u] = bitcast<u32>(sc.x);
    probe[o + 10u] = bitcast<u32>(sc.y);
}
