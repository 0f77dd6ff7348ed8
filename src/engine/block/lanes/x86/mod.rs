//! The AVX-512, AVX2 and SSE2 registers. Every `unsafe` block below says why it is sound; the
//! "(module docs)" in them is the argument of the parent module's docs: these types are
//! reached only through a kernel trampoline that asserted `Isa::supported` (or, in tests,
//! after `Isa::testable`), so every intrinsic runs on a CPU that has it; SSE2 is in every
//! x86-64 CPU.

/// The element-wise operations of an impl: `splat`, `add`, `sub`, `mul`, `div`, `mad`, `max`,
/// `min`, each one intrinsic (element type, register type, then the intrinsics in that
/// order).
macro_rules! arithmetic {
    ($e:ty, $r:ty, $set1:ident, $add:ident, $sub:ident, $mul:ident, $div:ident, $fma:ident,
     $max:ident, $min:ident) => {
        #[inline(always)]
        fn splat(x: $e) -> $r {
            // SAFETY: register operands only; the CPU has the features of the impl that expands this (module docs).
            unsafe { $set1(x) }
        }
        #[inline(always)]
        fn add(a: $r, b: $r) -> $r {
            // SAFETY: register operands only; the CPU has the features of the impl that expands this (module docs).
            unsafe { $add(a, b) }
        }
        #[inline(always)]
        fn sub(a: $r, b: $r) -> $r {
            // SAFETY: register operands only; the CPU has the features of the impl that expands this (module docs).
            unsafe { $sub(a, b) }
        }
        #[inline(always)]
        fn mul(a: $r, b: $r) -> $r {
            // SAFETY: register operands only; the CPU has the features of the impl that expands this (module docs).
            unsafe { $mul(a, b) }
        }
        #[inline(always)]
        fn div(a: $r, b: $r) -> $r {
            // SAFETY: register operands only; the CPU has the features of the impl that expands this (module docs).
            unsafe { $div(a, b) }
        }
        #[inline(always)]
        fn mad(a: $r, b: $r, c: $r) -> $r {
            // SAFETY: register operands only; the CPU has the features of the impl that expands this (module docs).
            unsafe { $fma(a, b, c) }
        }
        #[inline(always)]
        fn max(a: $r, b: $r) -> $r {
            // SAFETY: register operands only; the CPU has the features of the impl that expands this (module docs).
            unsafe { $max(a, b) }
        }
        #[inline(always)]
        fn min(a: $r, b: $r) -> $r {
            // SAFETY: register operands only; the CPU has the features of the impl that expands this (module docs).
            unsafe { $min(a, b) }
        }
    };
}

/// AVX-512 (F, DQ), 8 f64 lanes.
#[derive(Clone, Copy, Debug, Default)]
pub struct Avx512D;
/// AVX-512 (F, DQ), 16 f32 lanes.
#[derive(Clone, Copy, Debug, Default)]
pub struct Avx512S;
/// AVX2 + FMA, 4 f64 lanes.
#[derive(Clone, Copy, Debug, Default)]
pub struct Avx2D;
/// AVX2 + FMA, 8 f32 lanes.
#[derive(Clone, Copy, Debug, Default)]
pub struct Avx2S;

/// SSE2 (the x86-64 baseline), 2 f64 lanes: the portable path's register.
#[derive(Clone, Copy, Debug, Default)]
pub struct Sse2D;
/// SSE2, 4 f32 lanes.
#[derive(Clone, Copy, Debug, Default)]
pub struct Sse2S;

mod avx2;
mod avx512;
mod sse2;
