//! AVX-512 (F, DQ): [`Avx512D`] (8 f64 lanes) and [`Avx512S`] (16 f32 lanes). Sound for the
//! reason the parent module's docs give.

use super::{Avx512D, Avx512S};
use crate::engine::block::lanes::Simd;
use std::arch::x86_64::*;

impl Simd for Avx512D {
    type E = f64;
    type R = __m512d;
    type K = __mmask8;
    const W: usize = 8;
    const FMA: bool = true;
    #[inline(always)]
    unsafe fn load_ptr(p: *const f64) -> __m512d {
        // SAFETY: the caller guarantees `p .. p + W` is readable (the trait's contract); the CPU has AVX-512 (module docs).
        unsafe { _mm512_loadu_pd(p) }
    }
    #[inline(always)]
    unsafe fn store_ptr(p: *mut f64, v: __m512d) {
        // SAFETY: the caller guarantees `p .. p + W` is writable (the trait's contract); the CPU has AVX-512 (module docs).
        unsafe { _mm512_storeu_pd(p, v) }
    }
    #[inline(always)]
    unsafe fn kload_ptr(p: *const u64) -> __mmask8 {
        // SAFETY: the caller guarantees `p .. p + W` is readable (the trait's contract); the CPU has AVX-512 (module docs).
        unsafe {
            let v = _mm512_loadu_si512(p as *const _);
            _mm512_test_epi64_mask(v, v)
        }
    }
    arithmetic!(
        f64,
        __m512d,
        _mm512_set1_pd,
        _mm512_add_pd,
        _mm512_sub_pd,
        _mm512_mul_pd,
        _mm512_div_pd,
        _mm512_fmadd_pd,
        _mm512_max_pd,
        _mm512_min_pd
    );
    #[inline(always)]
    fn abs(a: __m512d) -> __m512d {
        // SAFETY: register operands only; the CPU has AVX-512 (module docs).
        unsafe { _mm512_abs_pd(a) }
    }
    #[inline(always)]
    fn neg(a: __m512d) -> __m512d {
        // SAFETY: register operands only; the CPU has AVX-512 (module docs).
        unsafe { _mm512_xor_pd(a, _mm512_set1_pd(-0.0)) }
    }
    #[inline(always)]
    fn copysign(a: __m512d, s: __m512d) -> __m512d {
        // SAFETY: register operands only; the CPU has AVX-512 (module docs).
        unsafe {
            // bitwise select: sign bit from s, the rest from a
            let m = _mm512_set1_epi64(i64::MIN);
            _mm512_castsi512_pd(_mm512_ternarylogic_epi64::<0xCA>(
                m,
                _mm512_castpd_si512(s),
                _mm512_castpd_si512(a),
            ))
        }
    }
    #[inline(always)]
    fn round(a: __m512d) -> __m512d {
        // SAFETY: register operands only; the CPU has AVX-512 (module docs).
        unsafe { _mm512_roundscale_pd::<{ _MM_FROUND_TO_NEAREST_INT | _MM_FROUND_NO_EXC }>(a) }
    }
    #[inline(always)]
    fn scale2(a: __m512d, k: __m512d) -> __m512d {
        // SAFETY: register operands only; the CPU has AVX-512 (module docs).
        unsafe { _mm512_scalef_pd(a, k) }
    }
    #[inline(always)]
    fn le(a: __m512d, b: __m512d) -> __mmask8 {
        // SAFETY: register operands only; the CPU has AVX-512 (module docs).
        unsafe { _mm512_cmp_pd_mask::<_CMP_LE_OQ>(a, b) }
    }
    #[inline(always)]
    fn gt(a: __m512d, b: __m512d) -> __mmask8 {
        // SAFETY: register operands only; the CPU has AVX-512 (module docs).
        unsafe { _mm512_cmp_pd_mask::<_CMP_GT_OQ>(a, b) }
    }
    #[inline(always)]
    fn select(k: __mmask8, a: __m512d, b: __m512d) -> __m512d {
        // SAFETY: register operands only; the CPU has AVX-512 (module docs).
        unsafe { _mm512_mask_blend_pd(k, b, a) }
    }
    #[inline(always)]
    fn ktrue() -> __mmask8 {
        0xff
    }
    #[inline(always)]
    fn kbits(k: __mmask8) -> u64 {
        k as u64
    }
    #[inline(always)]
    fn kand(a: __mmask8, b: __mmask8) -> __mmask8 {
        a & b
    }
    #[inline(always)]
    fn absmax(a: __m512d, b: __m512d) -> __m512d {
        // vrangepd, imm 0b1011: the larger magnitude, sign cleared
        // SAFETY: register operands only; the CPU has AVX-512 (module docs).
        unsafe { _mm512_range_pd::<0b1011>(a, b) }
    }
    #[inline(always)]
    unsafe fn load_f32_ptr(p: *const f32) -> __m512d {
        // SAFETY: the caller guarantees `p .. p + W` is readable (the trait's contract); the CPU has AVX-512 (module docs).
        unsafe { _mm512_cvtps_pd(_mm256_loadu_ps(p)) }
    }
    const TABLE16: bool = true;
    #[inline(always)]
    fn exp2_sixteenths(k_m: __m512d, k: __m512d) -> __m512d {
        let f = Self::lookup16(&crate::engine::block::lanes::EXP2_SIXTEENTHS, k_m);
        // vscalefpd multiplies by 2^floor(k/16) (k/16 is exact)
        // SAFETY: register operands only; the CPU has AVX-512 (module docs).
        unsafe { _mm512_scalef_pd(f, _mm512_mul_pd(k, _mm512_set1_pd(1.0 / 16.0))) }
    }
    #[inline(always)]
    fn lookup16(t: &[f64; 16], j_m: __m512d) -> __m512d {
        // SAFETY: register operands only; the CPU has AVX-512 (module docs).
        unsafe {
            // vpermt2pd: index bits 2..0 pick the element, bit 3 the half of the table
            let p = t.as_ptr();
            _mm512_permutex2var_pd(
                _mm512_loadu_pd(p),
                _mm512_castpd_si512(j_m),
                _mm512_loadu_pd(p.add(8)),
            )
        }
    }
    #[inline(always)]
    fn add_where(k: __mmask8, a: __m512d, b: __m512d) -> __m512d {
        // SAFETY: register operands only; the CPU has AVX-512 (module docs).
        unsafe { _mm512_mask_add_pd(a, k, a, b) }
    }
}

impl Simd for Avx512S {
    type E = f32;
    type R = __m512;
    type K = __mmask16;
    const W: usize = 16;
    const FMA: bool = true;
    #[inline(always)]
    unsafe fn load_ptr(p: *const f32) -> __m512 {
        // SAFETY: the caller guarantees `p .. p + W` is readable (the trait's contract); the CPU has AVX-512 (module docs).
        unsafe { _mm512_loadu_ps(p) }
    }
    #[inline(always)]
    unsafe fn store_ptr(p: *mut f32, v: __m512) {
        // SAFETY: the caller guarantees `p .. p + W` is writable (the trait's contract); the CPU has AVX-512 (module docs).
        unsafe { _mm512_storeu_ps(p, v) }
    }
    #[inline(always)]
    unsafe fn kload_ptr(p: *const u64) -> __mmask16 {
        // SAFETY: the caller guarantees `p .. p + W` is readable (the trait's contract); the CPU has AVX-512 (module docs).
        unsafe {
            let a = _mm512_loadu_si512(p as *const _);
            let b = _mm512_loadu_si512(p.add(8) as *const _);
            (_mm512_test_epi64_mask(a, a) as u16) | ((_mm512_test_epi64_mask(b, b) as u16) << 8)
        }
    }
    arithmetic!(
        f32,
        __m512,
        _mm512_set1_ps,
        _mm512_add_ps,
        _mm512_sub_ps,
        _mm512_mul_ps,
        _mm512_div_ps,
        _mm512_fmadd_ps,
        _mm512_max_ps,
        _mm512_min_ps
    );
    #[inline(always)]
    fn abs(a: __m512) -> __m512 {
        // SAFETY: register operands only; the CPU has AVX-512 (module docs).
        unsafe { _mm512_abs_ps(a) }
    }
    #[inline(always)]
    fn neg(a: __m512) -> __m512 {
        // SAFETY: register operands only; the CPU has AVX-512 (module docs).
        unsafe { _mm512_xor_ps(a, _mm512_set1_ps(-0.0)) }
    }
    #[inline(always)]
    fn copysign(a: __m512, s: __m512) -> __m512 {
        // SAFETY: register operands only; the CPU has AVX-512 (module docs).
        unsafe {
            let m = _mm512_set1_epi32(i32::MIN);
            _mm512_castsi512_ps(_mm512_ternarylogic_epi32::<0xCA>(
                m,
                _mm512_castps_si512(s),
                _mm512_castps_si512(a),
            ))
        }
    }
    #[inline(always)]
    fn round(a: __m512) -> __m512 {
        // SAFETY: register operands only; the CPU has AVX-512 (module docs).
        unsafe { _mm512_roundscale_ps::<{ _MM_FROUND_TO_NEAREST_INT | _MM_FROUND_NO_EXC }>(a) }
    }
    #[inline(always)]
    fn scale2(a: __m512, k: __m512) -> __m512 {
        // SAFETY: register operands only; the CPU has AVX-512 (module docs).
        unsafe { _mm512_scalef_ps(a, k) }
    }
    #[inline(always)]
    fn le(a: __m512, b: __m512) -> __mmask16 {
        // SAFETY: register operands only; the CPU has AVX-512 (module docs).
        unsafe { _mm512_cmp_ps_mask::<_CMP_LE_OQ>(a, b) }
    }
    #[inline(always)]
    fn gt(a: __m512, b: __m512) -> __mmask16 {
        // SAFETY: register operands only; the CPU has AVX-512 (module docs).
        unsafe { _mm512_cmp_ps_mask::<_CMP_GT_OQ>(a, b) }
    }
    #[inline(always)]
    fn select(k: __mmask16, a: __m512, b: __m512) -> __m512 {
        // SAFETY: register operands only; the CPU has AVX-512 (module docs).
        unsafe { _mm512_mask_blend_ps(k, b, a) }
    }
    #[inline(always)]
    fn ktrue() -> __mmask16 {
        0xffff
    }
    #[inline(always)]
    fn kbits(k: __mmask16) -> u64 {
        k as u64
    }
    #[inline(always)]
    fn kand(a: __mmask16, b: __mmask16) -> __mmask16 {
        a & b
    }
}
