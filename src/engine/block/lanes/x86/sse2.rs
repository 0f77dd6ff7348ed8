//! SSE2, the x86-64 baseline: [`Sse2D`] (2 f64 lanes) and [`Sse2S`] (4 f32 lanes), the portable
//! path's registers on x86-64. Every x86-64 CPU has SSE2, so these need no feature check and no
//! trampoline features; they use nothing later (no SSE4.1 `round`/`blendv`/`cmpeq_epi64`, no
//! FMA), so `mad` is a multiply and an add, as in the scalar fallback.

use super::{Sse2D, Sse2S};
use crate::engine::block::lanes::Simd;
use std::arch::x86_64::*;

/// `a · b + c`, two roundings (SSE2 has no fused multiply-add).
#[inline(always)]
unsafe fn mad_pd(a: __m128d, b: __m128d, c: __m128d) -> __m128d {
    // SAFETY: register operands only; SSE2 is in every x86-64 CPU.
    unsafe { _mm_add_pd(_mm_mul_pd(a, b), c) }
}

/// `a · b + c`, two roundings.
#[inline(always)]
unsafe fn mad_ps(a: __m128, b: __m128, c: __m128) -> __m128 {
    // SAFETY: register operands only; SSE2 is in every x86-64 CPU.
    unsafe { _mm_add_ps(_mm_mul_ps(a, b), c) }
}

impl Simd for Sse2D {
    type E = f64;
    type R = __m128d;
    type K = __m128d;
    const W: usize = 2;
    const FMA: bool = false;
    #[inline(always)]
    unsafe fn load_ptr(p: *const f64) -> __m128d {
        // SAFETY: the caller guarantees `p .. p + W` is readable (the trait's contract); SSE2 is in every x86-64 CPU.
        unsafe { _mm_loadu_pd(p) }
    }
    #[inline(always)]
    unsafe fn store_ptr(p: *mut f64, v: __m128d) {
        // SAFETY: the caller guarantees `p .. p + W` is writable (the trait's contract); SSE2 is in every x86-64 CPU.
        unsafe { _mm_storeu_pd(p, v) }
    }
    #[inline(always)]
    unsafe fn kload_ptr(p: *const u64) -> __m128d {
        // SAFETY: the caller guarantees `p .. p + W` is readable (the trait's contract); SSE2 is in every x86-64 CPU.
        unsafe {
            let lane = |k: usize| -((*p.add(k) != 0) as i64);
            _mm_castsi128_pd(_mm_set_epi64x(lane(1), lane(0)))
        }
    }
    arithmetic!(
        f64,
        __m128d,
        _mm_set1_pd,
        _mm_add_pd,
        _mm_sub_pd,
        _mm_mul_pd,
        _mm_div_pd,
        mad_pd,
        _mm_max_pd,
        _mm_min_pd
    );
    #[inline(always)]
    fn abs(a: __m128d) -> __m128d {
        // SAFETY: register operands only; SSE2 is in every x86-64 CPU.
        unsafe { _mm_andnot_pd(_mm_set1_pd(-0.0), a) }
    }
    #[inline(always)]
    fn neg(a: __m128d) -> __m128d {
        // SAFETY: register operands only; SSE2 is in every x86-64 CPU.
        unsafe { _mm_xor_pd(a, _mm_set1_pd(-0.0)) }
    }
    #[inline(always)]
    fn copysign(a: __m128d, s: __m128d) -> __m128d {
        // SAFETY: register operands only; SSE2 is in every x86-64 CPU.
        unsafe {
            let m = _mm_set1_pd(-0.0);
            _mm_or_pd(_mm_andnot_pd(m, a), _mm_and_pd(m, s))
        }
    }
    /// `|a| + 2^52 - 2^52` with `a`'s sign where `|a| < 2^52`, else `a` (already an integer,
    /// or NaN): in `[2^52, 2^53)` the spacing is 1, so the sum is `|a|` rounded to the
    /// nearest integer, ties to even, exactly as SSE4.1's `roundpd` would.
    #[inline(always)]
    fn round(a: __m128d) -> __m128d {
        // SAFETY: register operands only; SSE2 is in every x86-64 CPU.
        unsafe {
            let two52 = _mm_set1_pd(4503599627370496.0);
            let x = Self::abs(a);
            let r = Self::copysign(_mm_sub_pd(_mm_add_pd(x, two52), two52), a);
            Self::select(_mm_cmplt_pd(x, two52), r, a)
        }
    }
    #[inline(always)]
    fn scale2(a: __m128d, k: __m128d) -> __m128d {
        // SAFETY: register operands only; SSE2 is in every x86-64 CPU.
        unsafe {
            // k + 1.5 · 2^52 holds k in its low mantissa bits (two's complement)
            let shift = _mm_set1_pd(6755399441055744.0);
            let t = _mm_castpd_si128(_mm_add_pd(k, shift));
            let ki = _mm_sub_epi64(t, _mm_castpd_si128(shift));
            _mm_castsi128_pd(_mm_add_epi64(_mm_castpd_si128(a), _mm_slli_epi64::<52>(ki)))
        }
    }
    #[inline(always)]
    fn le(a: __m128d, b: __m128d) -> __m128d {
        // SAFETY: register operands only; SSE2 is in every x86-64 CPU.
        unsafe { _mm_cmple_pd(a, b) }
    }
    #[inline(always)]
    fn gt(a: __m128d, b: __m128d) -> __m128d {
        // SAFETY: register operands only; SSE2 is in every x86-64 CPU.
        unsafe { _mm_cmpgt_pd(a, b) }
    }
    #[inline(always)]
    fn select(k: __m128d, a: __m128d, b: __m128d) -> __m128d {
        // SAFETY: register operands only; SSE2 is in every x86-64 CPU.
        unsafe { _mm_or_pd(_mm_and_pd(k, a), _mm_andnot_pd(k, b)) }
    }
    #[inline(always)]
    fn ktrue() -> __m128d {
        // SAFETY: register operands only; SSE2 is in every x86-64 CPU.
        unsafe { _mm_castsi128_pd(_mm_set1_epi64x(-1)) }
    }
    #[inline(always)]
    fn kbits(k: __m128d) -> u64 {
        // SAFETY: register operands only; SSE2 is in every x86-64 CPU.
        unsafe { _mm_movemask_pd(k) as u64 }
    }
    #[inline(always)]
    fn kand(a: __m128d, b: __m128d) -> __m128d {
        // SAFETY: register operands only; SSE2 is in every x86-64 CPU.
        unsafe { _mm_and_pd(a, b) }
    }
    #[inline(always)]
    unsafe fn load_f32_ptr(p: *const f32) -> __m128d {
        // SAFETY: the caller guarantees `p .. p + W` (8 bytes) is readable (the trait's contract); SSE2 is in every x86-64 CPU.
        unsafe { _mm_cvtps_pd(_mm_castpd_ps(_mm_load_sd(p as *const f64))) }
    }
}

impl Simd for Sse2S {
    type E = f32;
    type R = __m128;
    type K = __m128;
    const W: usize = 4;
    const FMA: bool = false;
    #[inline(always)]
    unsafe fn load_ptr(p: *const f32) -> __m128 {
        // SAFETY: the caller guarantees `p .. p + W` is readable (the trait's contract); SSE2 is in every x86-64 CPU.
        unsafe { _mm_loadu_ps(p) }
    }
    #[inline(always)]
    unsafe fn store_ptr(p: *mut f32, v: __m128) {
        // SAFETY: the caller guarantees `p .. p + W` is writable (the trait's contract); SSE2 is in every x86-64 CPU.
        unsafe { _mm_storeu_ps(p, v) }
    }
    #[inline(always)]
    unsafe fn kload_ptr(p: *const u64) -> __m128 {
        // SAFETY: the caller guarantees `p .. p + W` is readable (the trait's contract); SSE2 is in every x86-64 CPU.
        unsafe {
            let lane = |k: usize| -((*p.add(k) != 0) as i32);
            _mm_castsi128_ps(_mm_set_epi32(lane(3), lane(2), lane(1), lane(0)))
        }
    }
    arithmetic!(
        f32,
        __m128,
        _mm_set1_ps,
        _mm_add_ps,
        _mm_sub_ps,
        _mm_mul_ps,
        _mm_div_ps,
        mad_ps,
        _mm_max_ps,
        _mm_min_ps
    );
    #[inline(always)]
    fn abs(a: __m128) -> __m128 {
        // SAFETY: register operands only; SSE2 is in every x86-64 CPU.
        unsafe { _mm_andnot_ps(_mm_set1_ps(-0.0), a) }
    }
    #[inline(always)]
    fn neg(a: __m128) -> __m128 {
        // SAFETY: register operands only; SSE2 is in every x86-64 CPU.
        unsafe { _mm_xor_ps(a, _mm_set1_ps(-0.0)) }
    }
    #[inline(always)]
    fn copysign(a: __m128, s: __m128) -> __m128 {
        // SAFETY: register operands only; SSE2 is in every x86-64 CPU.
        unsafe {
            let m = _mm_set1_ps(-0.0);
            _mm_or_ps(_mm_andnot_ps(m, a), _mm_and_ps(m, s))
        }
    }
    /// As [`Sse2D`]'s, with `2^23`.
    #[inline(always)]
    fn round(a: __m128) -> __m128 {
        // SAFETY: register operands only; SSE2 is in every x86-64 CPU.
        unsafe {
            let two23 = _mm_set1_ps(8388608.0);
            let x = Self::abs(a);
            let r = Self::copysign(_mm_sub_ps(_mm_add_ps(x, two23), two23), a);
            Self::select(_mm_cmplt_ps(x, two23), r, a)
        }
    }
    #[inline(always)]
    fn scale2(a: __m128, k: __m128) -> __m128 {
        // SAFETY: register operands only; SSE2 is in every x86-64 CPU.
        unsafe {
            let ki = _mm_cvtps_epi32(k);
            _mm_castsi128_ps(_mm_add_epi32(_mm_castps_si128(a), _mm_slli_epi32::<23>(ki)))
        }
    }
    #[inline(always)]
    fn le(a: __m128, b: __m128) -> __m128 {
        // SAFETY: register operands only; SSE2 is in every x86-64 CPU.
        unsafe { _mm_cmple_ps(a, b) }
    }
    #[inline(always)]
    fn gt(a: __m128, b: __m128) -> __m128 {
        // SAFETY: register operands only; SSE2 is in every x86-64 CPU.
        unsafe { _mm_cmpgt_ps(a, b) }
    }
    #[inline(always)]
    fn select(k: __m128, a: __m128, b: __m128) -> __m128 {
        // SAFETY: register operands only; SSE2 is in every x86-64 CPU.
        unsafe { _mm_or_ps(_mm_and_ps(k, a), _mm_andnot_ps(k, b)) }
    }
    #[inline(always)]
    fn ktrue() -> __m128 {
        // SAFETY: register operands only; SSE2 is in every x86-64 CPU.
        unsafe { _mm_castsi128_ps(_mm_set1_epi32(-1)) }
    }
    #[inline(always)]
    fn kbits(k: __m128) -> u64 {
        // SAFETY: register operands only; SSE2 is in every x86-64 CPU.
        unsafe { _mm_movemask_ps(k) as u64 }
    }
    #[inline(always)]
    fn kand(a: __m128, b: __m128) -> __m128 {
        // SAFETY: register operands only; SSE2 is in every x86-64 CPU.
        unsafe { _mm_and_ps(a, b) }
    }
}
