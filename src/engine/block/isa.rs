//! Instruction sets: the hot loop ([`super::kernel::span`]) is compiled once per instruction set
//! inside a `#[target_feature]` function, and the one the CPU supports is picked at run time.
//! Every kernel function is `#[inline(always)]`, so all of it is compiled with the features of
//! the trampoline that calls it.

use super::kernel::{self, Fixed, Lanes};
use super::lanes::Simd;
use super::params::Profile;

/// An instruction set the kernel is compiled for.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub enum Isa {
    /// Whatever the target has without extra features (x86-64: SSE2; aarch64: NEON with FMA).
    Portable,
    /// x86-64 AVX2 and FMA: 4 f64 / 8 f32 per register.
    Avx2,
    /// x86-64 AVX-512 (F, VL, DQ, BW) and FMA: 8 f64 / 16 f32 per register.
    Avx512,
}

impl Isa {
    /// The best instruction set this CPU supports.
    pub fn detect() -> Isa {
        #[cfg(target_arch = "x86_64")]
        {
            if Isa::Avx512.supported() {
                return Isa::Avx512;
            }
            if Isa::Avx2.supported() {
                return Isa::Avx2;
            }
        }
        Isa::Portable
    }

    /// Whether this CPU can run it.
    pub fn supported(self) -> bool {
        match self {
            Isa::Portable => true,
            #[cfg(target_arch = "x86_64")]
            Isa::Avx2 => {
                std::arch::is_x86_feature_detected!("avx2")
                    && std::arch::is_x86_feature_detected!("fma")
            }
            #[cfg(target_arch = "x86_64")]
            Isa::Avx512 => {
                std::arch::is_x86_feature_detected!("avx512f")
                    && std::arch::is_x86_feature_detected!("avx512vl")
                    && std::arch::is_x86_feature_detected!("avx512dq")
                    && std::arch::is_x86_feature_detected!("avx512bw")
                    && std::arch::is_x86_feature_detected!("fma")
            }
            #[cfg(not(target_arch = "x86_64"))]
            _ => false,
        }
    }

    /// Short name (`avx512`, `avx2`, `portable`).
    pub fn name(self) -> &'static str {
        match self {
            Isa::Portable => "portable",
            Isa::Avx2 => "avx2",
            Isa::Avx512 => "avx512",
        }
    }
}

/// Compile-time face of an instruction set: the entry into the kernel compiled for it.
pub trait Target: Send + Sync + 'static {
    /// Runs [`kernel::span`] with registers `S` (lanes) and `D` (f64 observer sums), compiled
    /// for this target.
    ///
    /// The caller has checked [`Isa::supported`], and `S`, `D` are this target's registers.
    fn span<
        S: Simd,
        D: Simd<E = f64>,
        const N: usize,
        const GEN: bool,
        const HY: bool,
        const FR: bool,
        const TC: bool,
        const UNI: bool,
    >(
        fx: &Fixed<S::E, N>,
        ln: &mut Lanes<S::E, N>,
        n0: u64,
        n1: u64,
        exact: bool,
    );
}

/// [`Isa::Portable`].
pub struct Portable;

impl Target for Portable {
    fn span<
        S: Simd,
        D: Simd<E = f64>,
        const N: usize,
        const GEN: bool,
        const HY: bool,
        const FR: bool,
        const TC: bool,
        const UNI: bool,
    >(
        fx: &Fixed<S::E, N>,
        ln: &mut Lanes<S::E, N>,
        n0: u64,
        n1: u64,
        exact: bool,
    ) {
        kernel::span::<S, D, N, GEN, HY, FR, TC, UNI>(fx, ln, n0, n1, exact)
    }
}

macro_rules! target {
    ($name:ident, $tramp:ident, $isa:expr, $features:literal) => {
        #[cfg(target_arch = "x86_64")]
        #[doc = concat!("[`", stringify!($isa), "`].")]
        pub struct $name;

        #[cfg(target_arch = "x86_64")]
        #[target_feature(enable = $features)]
        unsafe fn $tramp<
            S: Simd,
            D: Simd<E = f64>,
            const N: usize,
            const GEN: bool,
            const HY: bool,
            const FR: bool,
            const TC: bool,
            const UNI: bool,
        >(
            fx: &Fixed<S::E, N>,
            ln: &mut Lanes<S::E, N>,
            n0: u64,
            n1: u64,
            exact: bool,
        ) {
            kernel::span::<S, D, N, GEN, HY, FR, TC, UNI>(fx, ln, n0, n1, exact)
        }

        #[cfg(target_arch = "x86_64")]
        impl Target for $name {
            fn span<
                S: Simd,
                D: Simd<E = f64>,
                const N: usize,
                const GEN: bool,
                const HY: bool,
                const FR: bool,
                const TC: bool,
                const UNI: bool,
            >(
                fx: &Fixed<S::E, N>,
                ln: &mut Lanes<S::E, N>,
                n0: u64,
                n1: u64,
                exact: bool,
            ) {
                assert!($isa.supported());
                // SAFETY: the CPU has the features (checked above).
                unsafe { $tramp::<S, D, N, GEN, HY, FR, TC, UNI>(fx, ln, n0, n1, exact) }
            }
        }
    };
}

target!(
    Avx2,
    span_avx2,
    Isa::Avx2,
    "avx2,fma,bmi1,bmi2,lzcnt,popcnt"
);
target!(
    Avx512,
    span_avx512,
    Isa::Avx512,
    "avx512f,avx512vl,avx512dq,avx512bw,avx2,fma,bmi1,bmi2,lzcnt,popcnt"
);

/// Runs steps `n0..n1` with the kernel of `profile` compiled for `T` (registers `S`, `D`);
/// `uniform`: every lane has the same parameters.
#[allow(clippy::too_many_arguments)]
pub fn span<T: Target, S: Simd, D: Simd<E = f64>, const N: usize>(
    profile: Profile,
    uniform: bool,
    fx: &Fixed<S::E, N>,
    ln: &mut Lanes<S::E, N>,
    n0: u64,
    n1: u64,
    exact: bool,
) {
    macro_rules! go {
        ($g:literal, $h:literal, $f:literal, $t:literal) => {
            if uniform {
                T::span::<S, D, N, $g, $h, $f, $t, true>(fx, ln, n0, n1, exact)
            } else {
                T::span::<S, D, N, $g, $h, $f, $t, false>(fx, ln, n0, n1, exact)
            }
        };
    }
    match (
        profile.general,
        profile.hysteresis,
        profile.friction,
        profile.tire_damping,
    ) {
        (false, _, _, false) => go!(false, false, false, false),
        (false, _, _, true) => go!(false, false, false, true),
        (true, false, false, _) => go!(true, false, false, true),
        (true, true, false, _) => go!(true, true, false, true),
        (true, false, true, _) => go!(true, false, true, true),
        (true, true, true, _) => go!(true, true, true, true),
    }
}
