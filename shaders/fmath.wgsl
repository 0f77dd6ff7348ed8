// f32 elementary functions written with + and * only (plus one division in tanh), so that every
// GPU computes the same values and the CPU mirror (src/gpu/mirror.rs) reproduces them op
// for op. WGSL's own sin/cos only promise 2^-11 absolute error; these are within ~1 ulp.

// 2π (rad).
const TAU: f32 = 6.283185307179586;
// One unit of a 32-bit turn in radians: 2π / 2^32 (rad).
const TURN_RAD: f32 = 1.4629180792671596e-9;

// (sin θ, cos θ) of the angle θ = 2π p / 2^32 (rad), p a fraction of a turn in 32-bit fixed
// point. The top two bits (rounded) pick the quadrant q, the rest is the remainder
// r in [-2^29, 2^29), i.e. x = r·2π/2^32 in [-π/4, π/4): the angle never leaves [-π, π) and never
// passes through a large f32 argument. Cephes minimax polynomials for sin and cos on [-π/4, π/4].
fn sincos_turns(p: u32) -> vec2<f32> {
    let q = (p + 0x20000000u) >> 30u;
    let r = bitcast<i32>(p - (q << 30u));
    let x = f32(r) * TURN_RAD;
    let z = x * x;
    let s = ((-1.9515295891e-4 * z + 8.3321608736e-3) * z - 1.6666654611e-1) * z * x + x;
    let c = ((2.443315711809948e-5 * z - 1.388731625493765e-3) * z + 4.166664568298827e-2) * z * z - 0.5 * z + 1.0;
    // quadrant q: (s, c), (c, -s), (-s, -c), (-c, s), by selects (no switch: a SIMD driver
    // would run every case under a mask); negation is exact, so the values are the same
    let r1 = select(vec2<f32>(s, c), vec2<f32>(c, -s), (q & 1u) != 0u);
    return select(r1, -r1, (q & 2u) != 0u);
}

// The angle 2π p / 2^32 reduced to [-π, π) (rad).
fn turns_to_angle(p: u32) -> f32 {
    return f32(bitcast<i32>(p)) * TURN_RAD;
}

// e^x (1) for x in [1, 20]: Cody-Waite reduction by ln 2, Cephes polynomial, exact scaling.
fn exp_f(x: f32) -> f32 {
    let n = floor(x * 1.4426950408889634 + 0.5);
    var r = x - n * 0.693359375;
    r = r - n * -2.12194440e-4;
    let z = r * r;
    let p = (((((1.9875691500e-4 * r + 1.3981999507e-3) * r + 8.3334519073e-3) * r + 4.1665795894e-2) * r + 1.6666665459e-1) * r + 5.0000001201e-1) * z + r + 1.0;
    return ldexp(p, i32(n));
}

// tanh x (1): odd polynomial for |x| < 0.625 (Cephes), 1 - 2/(e^{2|x|} + 1) above, ±1 beyond 9.
fn tanh_f(x: f32) -> f32 {
    let a = abs(x);
    if a < 0.625 {
        let z = x * x;
        return ((((-5.70498872745e-3 * z + 2.06390887954e-2) * z - 5.37397155531e-2) * z + 1.33314422036e-1) * z - 3.33332819422e-1) * z * x + x;
    }
    if a > 9.0 {
        return sign(x);
    }
    let e = exp_f(2.0 * a);
    let t = 1.0 - 2.0 / (e + 1.0);
    return select(t, -t, x < 0.0);
}

// True when x is neither NaN nor ±∞ (bit test: immune to fast-math folding of x == x).
fn is_finite_f(x: f32) -> bool {
    return (bitcast<u32>(x) & 0x7f800000u) != 0x7f800000u;
}
