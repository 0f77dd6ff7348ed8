//! NEON: [`NeonD`] (2 f64 lanes) and [`NeonS`] (4 f32 lanes), the portable path's registers on
//! aarch64 (Apple Silicon, Graviton, Ampere). NEON and its fused multiply-add are part of the
//! aarch64 baseline, so nothing here needs a feature check.
//!
//! `max`/`min` are written `a > b ? a : b` with a compare and a bit select, not NEON's
//! `fmax`/`fmin` (which return NaN for a NaN operand), so that they are the x86 forms the
//! other registers implement (parent module docs of `lanes`).

use super::{NeonD, NeonS};
use crate::engine::block::lanes::Simd;
use std::arch::aarch64::*;

impl Simd for NeonD {
    type E = f64;
    type R = float64x2_t;
    type K = uint64x2_t;
    const W: usize = 2;
    const FMA: bool = true;
    #[inline(always)]
    unsafe fn load_ptr(p: *const f64) -> float64x2_t {
        // SAFETY: the caller guarantees `p .. p + W` is readable (the trait's contract); NEON is in every aarch64 CPU.
        unsafe { vld1q_f64(p) }
    }
    #[inline(always)]
    unsafe fn store_ptr(p: *mut f64, v: float64x2_t) {
        // SAFETY: the caller guarantees `p .. p + W` is writable (the trait's contract); NEON is in every aarch64 CPU.
        unsafe { vst1q_f64(p, v) }
    }
    #[inline(always)]
    unsafe fn kload_ptr(p: *const u64) -> uint64x2_t {
        // SAFETY: the caller guarantees `p .. p + W` is readable (the trait's contract); NEON is in every aarch64 CPU.
        unsafe { vtstq_u64(vld1q_u64(p), vld1q_u64(p)) }
    }
    #[inline(always)]
    fn splat(x: f64) -> float64x2_t {
        // SAFETY: register operands only; NEON is in every aarch64 CPU.
        unsafe { vdupq_n_f64(x) }
    }
    #[inline(always)]
    fn add(a: float64x2_t, b: float64x2_t) -> float64x2_t {
        // SAFETY: register operands only; NEON is in every aarch64 CPU.
        unsafe { vaddq_f64(a, b) }
    }
    #[inline(always)]
    fn sub(a: float64x2_t, b: float64x2_t) -> float64x2_t {
        // SAFETY: register operands only; NEON is in every aarch64 CPU.
        unsafe { vsubq_f64(a, b) }
    }
    #[inline(always)]
    fn mul(a: float64x2_t, b: float64x2_t) -> float64x2_t {
        // SAFETY: register operands only; NEON is in every aarch64 CPU.
        unsafe { vmulq_f64(a, b) }
    }
    #[inline(always)]
    fn div(a: float64x2_t, b: float64x2_t) -> float64x2_t {
        // SAFETY: register operands only; NEON is in every aarch64 CPU.
        unsafe { vdivq_f64(a, b) }
    }
    #[inline(always)]
    fn mad(a: float64x2_t, b: float64x2_t, c: float64x2_t) -> float64x2_t {
        // SAFETY: register operands only; NEON is in every aarch64 CPU.
        unsafe { vfmaq_f64(c, a, b) }
    }
    #[inline(always)]
    fn max(a: float64x2_t, b: float64x2_t) -> float64x2_t {
        // SAFETY: register operands only; NEON is in every aarch64 CPU.
        unsafe { vbslq_f64(vcgtq_f64(a, b), a, b) }
    }
    #[inline(always)]
    fn min(a: float64x2_t, b: float64x2_t) -> float64x2_t {
        // SAFETY: register operands only; NEON is in every aarch64 CPU.
        unsafe { vbslq_f64(vcltq_f64(a, b), a, b) }
    }
    #[inline(always)]
    fn abs(a: float64x2_t) -> float64x2_t {
        // SAFETY: register operands only; NEON is in every aarch64 CPU.
        unsafe { vabsq_f64(a) }
    }
    #[inline(always)]
    fn neg(a: float64x2_t) -> float64x2_t {
        // SAFETY: register operands only; NEON is in every aarch64 CPU.
        unsafe { vnegq_f64(a) }
    }
    #[inline(always)]
    fn copysign(a: float64x2_t, s: float64x2_t) -> float64x2_t {
        // SAFETY: register operands only; NEON is in every aarch64 CPU.
        unsafe { vbslq_f64(vdupq_n_u64(1 << 63), s, a) }
    }
    #[inline(always)]
    fn round(a: float64x2_t) -> float64x2_t {
        // SAFETY: register operands only; NEON is in every aarch64 CPU.
        unsafe { vrndnq_f64(a) }
    }
    #[inline(always)]
    fn scale2(a: float64x2_t, k: float64x2_t) -> float64x2_t {
        // SAFETY: register operands only; NEON is in every aarch64 CPU.
        unsafe {
            let ki = vcvtq_s64_f64(k);
            vreinterpretq_f64_s64(vaddq_s64(vreinterpretq_s64_f64(a), vshlq_n_s64::<52>(ki)))
        }
    }
    #[inline(always)]
    fn le(a: float64x2_t, b: float64x2_t) -> uint64x2_t {
        // SAFETY: register operands only; NEON is in every aarch64 CPU.
        unsafe { vcleq_f64(a, b) }
    }
    #[inline(always)]
    fn gt(a: float64x2_t, b: float64x2_t) -> uint64x2_t {
        // SAFETY: register operands only; NEON is in every aarch64 CPU.
        unsafe { vcgtq_f64(a, b) }
    }
    #[inline(always)]
    fn select(k: uint64x2_t, a: float64x2_t, b: float64x2_t) -> float64x2_t {
        // SAFETY: register operands only; NEON is in every aarch64 CPU.
        unsafe { vbslq_f64(k, a, b) }
    }
    #[inline(always)]
    fn ktrue() -> uint64x2_t {
        // SAFETY: register operands only; NEON is in every aarch64 CPU.
        unsafe { vdupq_n_u64(u64::MAX) }
    }
    #[inline(always)]
    fn kbits(k: uint64x2_t) -> u64 {
        // SAFETY: register operands only; NEON is in every aarch64 CPU.
        unsafe { vaddvq_u64(vandq_u64(k, vld1q_u64([1u64, 2].as_ptr()))) }
    }
    #[inline(always)]
    fn kand(a: uint64x2_t, b: uint64x2_t) -> uint64x2_t {
        // SAFETY: register operands only; NEON is in every aarch64 CPU.
        unsafe { vandq_u64(a, b) }
    }
    #[inline(always)]
    unsafe fn load_f32_ptr(p: *const f32) -> float64x2_t {
        // SAFETY: the caller guarantees `p .. p + W` is readable (the trait's contract); NEON is in every aarch64 CPU.
        unsafe { vcvt_f64_f32(vld1_f32(p)) }
    }
}

impl Simd for NeonS {
    type E = f32;
    type R = float32x4_t;
    type K = uint32x4_t;
    const W: usize = 4;
    const FMA: bool = true;
    #[inline(always)]
    unsafe fn load_ptr(p: *const f32) -> float32x4_t {
        // SAFETY: the caller guarantees `p .. p + W` is readable (the trait's contract); NEON is in every aarch64 CPU.
        unsafe { vld1q_f32(p) }
    }
    #[inline(always)]
    unsafe fn store_ptr(p: *mut f32, v: float32x4_t) {
        // SAFETY: the caller guarantees `p .. p + W` is writable (the trait's contract); NEON is in every aarch64 CPU.
        unsafe { vst1q_f32(p, v) }
    }
    #[inline(always)]
    unsafe fn kload_ptr(p: *const u64) -> uint32x4_t {
        // SAFETY: the caller guarantees `p .. p + W` is readable (the trait's contract); NEON is in every aarch64 CPU.
        unsafe {
            // each u64 lane's "non-zero" mask, narrowed to 32 bits
            let lo = vld1q_u64(p);
            let hi = vld1q_u64(p.add(2));
            vcombine_u32(vmovn_u64(vtstq_u64(lo, lo)), vmovn_u64(vtstq_u64(hi, hi)))
        }
    }
    #[inline(always)]
    fn splat(x: f32) -> float32x4_t {
        // SAFETY: register operands only; NEON is in every aarch64 CPU.
        unsafe { vdupq_n_f32(x) }
    }
    #[inline(always)]
    fn add(a: float32x4_t, b: float32x4_t) -> float32x4_t {
        // SAFETY: register operands only; NEON is in every aarch64 CPU.
        unsafe { vaddq_f32(a, b) }
    }
    #[inline(always)]
    fn sub(a: float32x4_t, b: float32x4_t) -> float32x4_t {
        // SAFETY: register operands only; NEON is in every aarch64 CPU.
        unsafe { vsubq_f32(a, b) }
    }
    #[inline(always)]
    fn mul(a: float32x4_t, b: float32x4_t) -> float32x4_t {
        // SAFETY: register operands only; NEON is in every aarch64 CPU.
        unsafe { vmulq_f32(a, b) }
    }
    #[inline(always)]
    fn div(a: float32x4_t, b: float32x4_t) -> float32x4_t {
        // SAFETY: register operands only; NEON is in every aarch64 CPU.
        unsafe { vdivq_f32(a, b) }
    }
    #[inline(always)]
    fn mad(a: float32x4_t, b: float32x4_t, c: float32x4_t) -> float32x4_t {
        // SAFETY: register operands only; NEON is in every aarch64 CPU.
        unsafe { vfmaq_f32(c, a, b) }
    }
    #[inline(always)]
    fn max(a: float32x4_t, b: float32x4_t) -> float32x4_t {
        // SAFETY: register operands only; NEON is in every aarch64 CPU.
        unsafe { vbslq_f32(vcgtq_f32(a, b), a, b) }
    }
    #[inline(always)]
    fn min(a: float32x4_t, b: float32x4_t) -> float32x4_t {
        // SAFETY: register operands only; NEON is in every aarch64 CPU.
        unsafe { vbslq_f32(vcltq_f32(a, b), a, b) }
    }
    #[inline(always)]
    fn abs(a: float32x4_t) -> float32x4_t {
        // SAFETY: register operands only; NEON is in every aarch64 CPU.
        unsafe { vabsq_f32(a) }
    }
    #[inline(always)]
    fn neg(a: float32x4_t) -> float32x4_t {
        // SAFETY: register operands only; NEON is in every aarch64 CPU.
        unsafe { vnegq_f32(a) }
    }
    #[inline(always)]
    fn copysign(a: float32x4_t, s: float32x4_t) -> float32x4_t {
        // SAFETY: register operands only; NEON is in every aarch64 CPU.
        unsafe { vbslq_f32(vdupq_n_u32(1 << 31), s, a) }
    }
    #[inline(always)]
    fn round(a: float32x4_t) -> float32x4_t {
        // SAFETY: register operands only; NEON is in every aarch64 CPU.
        unsafe { vrndnq_f32(a) }
    }
    #[inline(always)]
    fn scale2(a: float32x4_t, k: float32x4_t) -> float32x4_t {
        // SAFETY: register operands only; NEON is in every aarch64 CPU.
        unsafe {
            let ki = vcvtq_s32_f32(k);
            vreinterpretq_f32_s32(vaddq_s32(vreinterpretq_s32_f32(a), vshlq_n_s32::<23>(ki)))
        }
    }
    #[inline(always)]
    fn le(a: float32x4_t, b: float32x4_t) -> uint32x4_t {
        // SAFETY: register operands only; NEON is in every aarch64 CPU.
        unsafe { vcleq_f32(a, b) }
    }
    #[inline(always)]
    fn gt(a: float32x4_t, b: float32x4_t) -> uint32x4_t {
        // SAFETY: register operands only; NEON is in every aarch64 CPU.
        unsafe { vcgtq_f32(a, b) }
    }
    #[inline(always)]
    fn select(k: uint32x4_t, a: float32x4_t, b: float32x4_t) -> float32x4_t {
        // SAFETY: register operands only; NEON is in every aarch64 CPU.
        unsafe { vbslq_f32(k, a, b) }
    }
    #[inline(always)]
    fn ktrue() -> uint32x4_t {
        // SAFETY: register operands only; NEON is in every aarch64 CPU.
        unsafe { vdupq_n_u32(u32::MAX) }
    }
    #[inline(always)]
    fn kbits(k: uint32x4_t) -> u64 {
        // SAFETY: register operands only; NEON is in every aarch64 CPU.
        unsafe { vaddvq_u32(vandq_u32(k, vld1q_u32([1u32, 2, 4, 8].as_ptr()))) as u64 }
    }
    #[inline(always)]
    fn kand(a: uint32x4_t, b: uint32x4_t) -> uint32x4_t {
        // SAFETY: register operands only; NEON is in every aarch64 CPU.
        unsafe { vandq_u32(a, b) }
    }
}
