// Exact integer phase of the road inputs (see src/gpu/phase.rs for the host side).
//
// A phase is a fraction of a cycle in fixed point, so it wraps exactly modulo one cycle:
// φ (hi, lo) in units of 2^-64 cycle; its increment per half step d (d2, d1, d0) and the
// increment's change dd in units of 2^-96 cycle. A linear chirp φ(τ) = f_0 τ + r τ²/2 has the
// constant second difference r h² over half steps h, so
//
//     φ_{j+1} = φ_j + d_j,    d_{j+1} = d_j + dd,    dd = r h²
//
// is exact integer arithmetic modulo 2^64 (φ) and 2^96 (d): nothing drifts over any run length.
// φ takes the top 64 bits of d (truncation < 2^-64 cycle per half step); a sine is dd = 0.

// Phase state of one segment.
struct Phase {
    hi: u32,
    lo: u32,
    d2: u32,
    d1: u32,
    d0: u32,
}

// Advances a phase by one half step; (dd2, dd1, dd0) is dd in 2^-96 cycle, two's complement.
fn phase_step(p: Phase, dd2: u32, dd1: u32, dd0: u32) -> Phase {
    // φ += d >> 32
    let lo = p.lo + p.d1;
    let c = select(0u, 1u, lo < p.lo);
    let hi = p.hi + p.d2 + c;
    // d += dd (96-bit)
    let w0 = p.d0 + dd0;
    let c0 = select(0u, 1u, w0 < p.d0);
    let t1 = p.d1 + dd1;
    let c1a = select(0u, 1u, t1 < p.d1);
    let w1 = t1 + c0;
    let c1b = select(0u, 1u, w1 < t1);
    let w2 = p.d2 + dd2 + c1a + c1b;
    return Phase(hi, lo, w2, w1, w0);
}

// High 32 bits of the 64-bit product a·b (WGSL has no 64-bit integers): 16-bit limbs.
fn mul_hi(a: u32, b: u32) -> u32 {
    let a0 = a & 0xffffu;
    let a1 = a >> 16u;
    let b0 = b & 0xffffu;
    let b1 = b >> 16u;
    let lo = a0 * b0;
    let m1 = a1 * b0;
    let m2 = a0 * b1;
    let hi = a1 * b1;
    let t = (lo >> 16u) + (m1 & 0xffffu) + (m2 & 0xffffu);
    return hi + (m1 >> 16u) + (m2 >> 16u) + (t >> 16u);
}

// Top 32 bits of the phase φ_0 + j·inc (mod 2^64) of a constant-frequency component after
// j steps: an exact product, no accumulated state.
fn phase_at(j: u32, inc_hi: u32, inc_lo: u32, ph_hi: u32, ph_lo: u32) -> u32 {
    let plo = j * inc_lo;
    let lo = ph_lo + plo;
    let c = select(0u, 1u, lo < ph_lo);
    return ph_hi + j * inc_hi + mul_hi(j, inc_lo) + c;
}
