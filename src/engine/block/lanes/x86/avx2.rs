//! AVX2 + FMA: [`Avx2D`] (4 f64 lanes) and [`Avx2S`] (8 f32 lanes). Sound for the reason the
//! parent module's docs give.

use super::{Avx2D, Avx2S};
use crate::engine::block::lanes::Simd;
use std::arch::x86_64::*;

impl Simd for Avx2D {
    type E = f64;
    type R = __m256d;
    type K = __m256d;
    const W: usize = 4;
    const FMA: bool = true;
    #[inline(always)]
    unsafe fn load_ptr(p: *const f64) -> __m256d {
        // SAFETY: the caller guarantees `p .. p + W` is readable (the trait's contract); the CPU has AVX2 and FMA (module docs).
        unsafe { _mm256_loadu_pd(p) }
    }
    #[inline(always)]
    unsafe fn store_ptr(p: *mut f64, v: __m256d) {
        // SAFETY: the caller guarantees `p .. p + W` is writable (the trait's contract); the CPU has AVX2 and FMA (module docs).
        unsafe { _mm256_storeu_pd(p, v) }
    }
    #[inline(always)]
    unsafe fn kload_ptr(p: *const u64) -> __m256d {
        // SAFETY: the caller guarantees `p .. p + W` is readable (the trait's contract); the CPU has AVX2 and FMA (module docs).
        unsafe {
            let v = _mm256_loadu_si256(p as *const _);
            let z = _mm256_cmpeq_epi64(v, _mm256_setzero_si256());
            _mm256_castsi256_pd(_mm256_xor_si256(z, _mm256_set1_epi64x(-1)))
        }
    }
    arithmetic!(
        f64,
        __m256d,
        _mm256_set1_pd,
        _mm256_add_pd,
        _mm256_sub_pd,
        _mm256_mul_pd,
        _mm256_div_pd,
        _mm256_fmadd_pd,
        _mm256_max_pd,
        _mm256_min_pd
    );
    #[inline(always)]
    fn abs(a: __m256d) -> __m256d {
        // SAFETY: register operands only; the CPU has AVX2 and FMA (module docs).
        unsafe { _mm256_andnot_pd(_mm256_set1_pd(-0.0), a) }
    }
    #[inline(always)]
    fn neg(a: __m256d) -> __m256d {
        // SAFETY: register operands only; the CPU has AVX2 and FMA (module docs).
        unsafe { _mm256_xor_pd(a, _mm256_set1_pd(-0.0)) }
    }
    #[inline(always)]
    fn copysign(a: __m256d, s: __m256d) -> __m256d {
        // SAFETY: register operands only; the CPU has AVX2 and FMA (module docs).
        unsafe {
            let m = _mm256_set1_pd(-0.0);
            _mm256_or_pd(_mm256_andnot_pd(m, a), _mm256_and_pd(m, s))
        }
    }
    #[inline(always)]
    fn round(a: __m256d) -> __m256d {
        // SAFETY: register operands only; the CPU has AVX2 and FMA (module docs).
        unsafe { _mm256_round_pd::<{ _MM_FROUND_TO_NEAREST_INT | _MM_FROUND_NO_EXC }>(a) }
    }
    #[inline(always)]
    fn scale2(a: __m256d, k: __m256d) -> __m256d {
        // SAFETY: register operands only; the CPU has AVX2 and FMA (module docs).
        unsafe {
            // k + 1.5 · 2^52 holds k in its low mantissa bits (two's complement)
            let shift = _mm256_set1_pd(6755399441055744.0);
            let t = _mm256_castpd_si256(_mm256_add_pd(k, shift));
            let ki = _mm256_sub_epi64(t, _mm256_castpd_si256(shift));
            _mm256_castsi256_pd(_mm256_add_epi64(
                _mm256_castpd_si256(a),
                _mm256_slli_epi64::<52>(ki),
            ))
        }
    }
    #[inline(always)]
    fn le(a: __m256d, b: __m256d) -> __m256d {
        // SAFETY: register operands only; the CPU has AVX2 and FMA (module docs).
        unsafe { _mm256_cmp_pd::<_CMP_LE_OQ>(a, b) }
    }
    #[inline(always)]
    fn gt(a: __m256d, b: __m256d) -> __m256d {
        // SAFETY: register operands only; the CPU has AVX2 and FMA (module docs).
        unsafe { _mm256_cmp_pd::<_CMP_GT_OQ>(a, b) }
    }
    #[inline(always)]
    fn select(k: __m256d, a: __m256d, b: __m256d) -> __m256d {
        // SAFETY: register operands only; the CPU has AVX2 and FMA (module docs).
        unsafe { _mm256_blendv_pd(b, a, k) }
    }
    #[inline(always)]
    fn ktrue() -> __m256d {
        // SAFETY: register operands only; the CPU has AVX2 and FMA (module docs).
        unsafe { _mm256_castsi256_pd(_mm256_set1_epi64x(-1)) }
    }
    #[inline(always)]
    fn kbits(k: __m256d) -> u64 {
        // SAFETY: register operands only; the CPU has AVX2 and FMA (module docs).
        unsafe { _mm256_movemask_pd(k) as u64 }
    }
    #[inline(always)]
    fn kand(a: __m256d, b: __m256d) -> __m256d {
        // SAFETY: register operands only; the CPU has AVX2 and FMA (module docs).
        unsafe { _mm256_and_pd(a, b) }
    }
    #[inline(always)]
    unsafe fn load_f32_ptr(p: *const f32) -> __m256d {
        // SAFETY: the caller guarantees `p .. p + W` is readable (the trait's contract); the CPU has AVX2 and FMA (module docs).
        unsafe { _mm256_cvtps_pd(_mm_loadu_ps(p)) }
    }
}

impl Simd for Avx2S {
    type E = f32;
    type R = __m256;
    type K = __m256;
    const W: usize = 8;
    const FMA: bool = true;
    #[inline(always)]
    unsafe fn load_ptr(p: *const f32) -> __m256 {
        // SAFETY: the caller guarantees `p .. p + W` is readable (the trait's contract); the CPU has AVX2 and FMA (module docs).
        unsafe { _mm256_loadu_ps(p) }
    }
    #[inline(always)]
    unsafe fn store_ptr(p: *mut f32, v: __m256) {
        // SAFETY: the caller guarantees `p .. p + W` is writable (the trait's contract); the CPU has AVX2 and FMA (module docs).
        unsafe { _mm256_storeu_ps(p, v) }
    }
    #[inline(always)]
    unsafe fn kload_ptr(p: *const u64) -> __m256 {
        // SAFETY: the caller guarantees `p .. p + W` is readable (the trait's contract); the CPU has AVX2 and FMA (module docs).
        unsafe {
            let mut m = [0i32; 8];
            for (k, x) in m.iter_mut().enumerate() {
                *x = -((*p.add(k) != 0) as i32);
            }
            _mm256_castsi256_ps(_mm256_loadu_si256(m.as_ptr() as *const _))
        }
    }
    arithmetic!(
        f32,
        __m256,
        _mm256_set1_ps,
        _mm256_add_ps,
        _mm256_sub_ps,
        _mm256_mul_ps,
        _mm256_div_ps,
        _mm256_fmadd_ps,
        _mm256_max_ps,
        _mm256_min_ps
    );
    #[inline(always)]
    fn abs(a: __m256) -> __m256 {
        // SAFETY: register operands only; the CPU has AVX2 and FMA (module docs).
        unsafe { _mm256_andnot_ps(_mm256_set1_ps(-0.0), a) }
    }
    #[inline(always)]
    fn neg(a: __m256) -> __m256 {
        // SAFETY: register operands only; the CPU has AVX2 and FMA (module docs).
        unsafe { _mm256_xor_ps(a, _mm256_set1_ps(-0.0)) }
    }
    #[inline(always)]
    fn copysign(a: __m256, s: __m256) -> __m256 {
        // SAFETY: register operands only; the CPU has AVX2 and FMA (module docs).
        unsafe {
            let m = _mm256_set1_ps(-0.0);
            _mm256_or_ps(_mm256_andnot_ps(m, a), _mm256_and_ps(m, s))
        }
    }
    #[inline(always)]
    fn round(a: __m256) -> __m256 {
        // SAFETY: register operands only; the CPU has AVX2 and FMA (module docs).
        unsafe { _mm256_round_ps::<{ _MM_FROUND_TO_NEAREST_INT | _MM_FROUND_NO_EXC }>(a) }
    }
    #[inline(always)]
    fn scale2(a: __m256, k: __m256) -> __m256 {
        // SAFETY: register operands only; the CPU has AVX2 and FMA (module docs).
        unsafe {
            let ki = _mm256_cvtps_epi32(k);
            _mm256_castsi256_ps(_mm256_add_epi32(
                _mm256_castps_si256(a),
                _mm256_slli_epi32::<23>(ki),
            ))
        }
    }
    #[inline(always)]
    fn le(a: __m256, b: __m256) -> __m256 {
        // SAFETY: register operands only; the CPU has AVX2 and FMA (module docs).
        unsafe { _mm256_cmp_ps::<_CMP_LE_OQ>(a, b) }
    }
    #[inline(always)]
    fn gt(a: __m256, b: __m256) -> __m256 {
        // SAFETY: register operands only; the CPU has AVX2 and FMA (module docs).
        unsafe { _mm256_cmp_ps::<_CMP_GT_OQ>(a, b) }
    }
    #[inline(always)]
    fn select(k: __m256, a: __m256, b: __m256) -> __m256 {
        // SAFETY: register operands only; the CPU has AVX2 and FMA (module docs).
        unsafe { _mm256_blendv_ps(b, a, k) }
    }
    #[inline(always)]
    fn ktrue() -> __m256 {
        // SAFETY: register operands only; the CPU has AVX2 and FMA (module docs).
        unsafe { _mm256_castsi256_ps(_mm256_set1_epi32(-1)) }
    }
    #[inline(always)]
    fn kbits(k: __m256) -> u64 {
        // SAFETY: register operands only; the CPU has AVX2 and FMA (module docs).
        unsafe { _mm256_movemask_ps(k) as u64 }
    }
    #[inline(always)]
    fn kand(a: __m256, b: __m256) -> __m256 {
        // SAFETY: register operands only; the CPU has AVX2 and FMA (module docs).
        unsafe { _mm256_and_ps(a, b) }
    }
}
