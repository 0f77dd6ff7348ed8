//! The portable registers: [`Scalar`] (one lane, the fallback on targets without SSE2 or NEON
//! and the reference for the SIMD impls' semantics) and [`X2`] (two registers issued back to back).

use super::Simd;

/// One lane: the portable fallback (and the reference for the SIMD impls' semantics). Built
/// where it runs: in tests, and on targets without a baseline SIMD register (x86-64 and
/// aarch64 have SSE2 and NEON, [`super::PortableD`]).
#[cfg(any(test, not(any(target_arch = "x86_64", target_arch = "aarch64"))))]
#[derive(Clone, Copy, Debug, Default)]
pub struct Scalar<E>(std::marker::PhantomData<E>);

#[cfg(any(test, not(any(target_arch = "x86_64", target_arch = "aarch64"))))]
impl<E: super::Real> Simd for Scalar<E> {
    type E = E;
    type R = E;
    type K = bool;
    const W: usize = 1;
    // aarch64 rounds `a · b + c` once in its scalar unit as in NEON; x86-64 without FMA twice
    const FMA: bool = cfg!(target_arch = "aarch64");
    #[inline(always)]
    unsafe fn load_ptr(p: *const E) -> E {
        // SAFETY: the caller guarantees `p .. p + W` is readable (the trait's contract).
        unsafe { *p }
    }
    #[inline(always)]
    unsafe fn store_ptr(p: *mut E, v: E) {
        // SAFETY: the caller guarantees `p .. p + W` is writable (the trait's contract).
        unsafe { *p = v }
    }
    #[inline(always)]
    unsafe fn kload_ptr(p: *const u64) -> bool {
        // SAFETY: the caller guarantees `p .. p + W` is readable (the trait's contract).
        unsafe { *p != 0 }
    }
    #[inline(always)]
    fn splat(x: E) -> E {
        x
    }
    #[inline(always)]
    fn add(a: E, b: E) -> E {
        a + b
    }
    #[inline(always)]
    fn sub(a: E, b: E) -> E {
        a - b
    }
    #[inline(always)]
    fn mul(a: E, b: E) -> E {
        a * b
    }
    #[inline(always)]
    fn div(a: E, b: E) -> E {
        a / b
    }
    #[inline(always)]
    fn mad(a: E, b: E, c: E) -> E {
        if Self::FMA {
            a.mul_add(b, c)
        } else {
            a * b + c
        }
    }
    #[inline(always)]
    fn max(a: E, b: E) -> E {
        if a > b {
            a
        } else {
            b
        }
    }
    #[inline(always)]
    fn min(a: E, b: E) -> E {
        if a < b {
            a
        } else {
            b
        }
    }
    #[inline(always)]
    fn abs(a: E) -> E {
        a.abs()
    }
    #[inline(always)]
    fn neg(a: E) -> E {
        -a
    }
    #[inline(always)]
    fn copysign(a: E, s: E) -> E {
        a.copysign(s)
    }
    #[inline(always)]
    fn round(a: E) -> E {
        a.round_even()
    }
    #[inline(always)]
    fn scale2(a: E, k: E) -> E {
        a.scale2(k)
    }
    #[inline(always)]
    fn le(a: E, b: E) -> bool {
        a <= b
    }
    #[inline(always)]
    fn gt(a: E, b: E) -> bool {
        a > b
    }
    #[inline(always)]
    fn select(k: bool, a: E, b: E) -> E {
        if k {
            a
        } else {
            b
        }
    }
    #[inline(always)]
    fn ktrue() -> bool {
        true
    }
    #[inline(always)]
    fn kbits(k: bool) -> u64 {
        k as u64
    }
    #[inline(always)]
    fn kand(a: bool, b: bool) -> bool {
        a & b
    }
    #[inline(always)]
    unsafe fn load_f32_ptr(p: *const f32) -> E {
        // SAFETY: the caller guarantees `p .. p + W` is readable (the trait's contract).
        unsafe { E::from_f64(*p as f64) }
    }
}

/// Two registers of `S` as one of `2 W` lanes: every operation is issued for both halves
/// back to back, so two independent chunks of lanes are in flight in one instruction stream.
#[derive(Clone, Copy, Debug, Default)]
pub struct X2<S>(std::marker::PhantomData<S>);

macro_rules! pair {
    ($f:ident($($a:ident),*)) => {
        #[inline(always)]
        fn $f($($a: Self::R),*) -> Self::R {
            (S::$f($($a.0),*), S::$f($($a.1),*))
        }
    };
}

impl<S: Simd> Simd for X2<S> {
    type E = S::E;
    type R = (S::R, S::R);
    type K = (S::K, S::K);
    const W: usize = 2 * S::W;
    const FMA: bool = S::FMA;
    #[inline(always)]
    unsafe fn load_ptr(p: *const S::E) -> Self::R {
        // SAFETY: the caller guarantees `p .. p + W` is readable (the trait's contract).
        unsafe { (S::load_ptr(p), S::load_ptr(p.add(S::W))) }
    }
    #[inline(always)]
    unsafe fn store_ptr(p: *mut S::E, v: Self::R) {
        // SAFETY: the caller guarantees `p .. p + W` is writable (the trait's contract).
        unsafe {
            S::store_ptr(p, v.0);
            S::store_ptr(p.add(S::W), v.1);
        }
    }
    #[inline(always)]
    unsafe fn kload_ptr(p: *const u64) -> Self::K {
        // SAFETY: the caller guarantees `p .. p + W` is readable (the trait's contract).
        unsafe { (S::kload_ptr(p), S::kload_ptr(p.add(S::W))) }
    }
    #[inline(always)]
    fn splat(x: S::E) -> Self::R {
        let r = S::splat(x);
        (r, r)
    }
    pair!(add(a, b));
    pair!(sub(a, b));
    pair!(mul(a, b));
    pair!(div(a, b));
    pair!(mad(a, b, c));
    pair!(max(a, b));
    pair!(min(a, b));
    pair!(abs(a));
    pair!(neg(a));
    pair!(copysign(a, s));
    pair!(round(a));
    pair!(scale2(a, k));
    #[inline(always)]
    fn le(a: Self::R, b: Self::R) -> Self::K {
        (S::le(a.0, b.0), S::le(a.1, b.1))
    }
    #[inline(always)]
    fn gt(a: Self::R, b: Self::R) -> Self::K {
        (S::gt(a.0, b.0), S::gt(a.1, b.1))
    }
    #[inline(always)]
    fn select(k: Self::K, a: Self::R, b: Self::R) -> Self::R {
        (S::select(k.0, a.0, b.0), S::select(k.1, a.1, b.1))
    }
    #[inline(always)]
    fn ktrue() -> Self::K {
        (S::ktrue(), S::ktrue())
    }
    #[inline(always)]
    fn kbits(k: Self::K) -> u64 {
        S::kbits(k.0) | (S::kbits(k.1) << S::W)
    }
    #[inline(always)]
    fn kand(a: Self::K, b: Self::K) -> Self::K {
        (S::kand(a.0, b.0), S::kand(a.1, b.1))
    }
    pair!(absmax(a, b));
    const TABLE16: bool = S::TABLE16;
    pair!(exp2_sixteenths(k_m, k));
    #[inline(always)]
    fn lookup16(t: &[S::E; 16], j_m: Self::R) -> Self::R {
        (S::lookup16(t, j_m.0), S::lookup16(t, j_m.1))
    }
    #[inline(always)]
    fn add_where(k: Self::K, a: Self::R, b: Self::R) -> Self::R {
        (S::add_where(k.0, a.0, b.0), S::add_where(k.1, a.1, b.1))
    }
    #[inline(always)]
    unsafe fn load_f32_ptr(p: *const f32) -> Self::R {
        // SAFETY: the caller guarantees `p .. p + W` is readable (the trait's contract).
        unsafe { (S::load_f32_ptr(p), S::load_f32_ptr(p.add(S::W))) }
    }
}
