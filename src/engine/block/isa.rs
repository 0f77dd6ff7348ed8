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

    /// The target features its kernel is compiled with: the very string of its trampoline's
    /// `target_feature` attribute (both come from one literal in [`target!`]), so the
    /// run-time check below cannot miss one. Empty for [`Isa::Portable`].
    pub fn features(self) -> &'static str {
        match self {
            Isa::Portable => "",
            #[cfg(target_arch = "x86_64")]
            Isa::Avx2 => Avx2::FEATURES,
            #[cfg(target_arch = "x86_64")]
            Isa::Avx512 => Avx512::FEATURES,
            #[cfg(not(target_arch = "x86_64"))]
            _ => "",
        }
    }

    /// Whether this CPU can run it: every feature of [`Isa::features`] is detected (a feature
    /// [`detected`] does not know counts as missing).
    pub fn supported(self) -> bool {
        match self {
            Isa::Portable => true,
            #[cfg(target_arch = "x86_64")]
            _ => self
                .features()
                .split(',')
                .all(|f| detected(f.trim()) == Some(true)),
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

/// Whether this CPU has the target feature `name` (`None`: a name this function does not
/// know, which [`Isa::supported`] treats as missing; a test holds every enabled feature known).
#[cfg(target_arch = "x86_64")]
pub fn detected(name: &str) -> Option<bool> {
    macro_rules! known {
        ($($f:tt),* $(,)?) => {
            match name {
                $($f => Some(std::arch::is_x86_feature_detected!($f)),)*
                _ => None,
            }
        };
    }
    known!(
        "sse2", "sse3", "ssse3", "sse4.1", "sse4.2", "popcnt", "avx", "avx2", "fma", "f16c",
        "bmi1", "bmi2", "lzcnt", "avx512f", "avx512vl", "avx512dq", "avx512bw", "avx512cd",
    )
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
        impl $name {
            /// The features its trampoline enables (and [`Isa::supported`] checks).
            pub const FEATURES: &'static str = $features;
        }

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

#[cfg(all(test, target_arch = "x86_64"))]
mod tests {
    use super::*;

    #[test]
    fn every_enabled_feature_is_checked_at_run_time() {
        for isa in [Isa::Avx2, Isa::Avx512] {
            let features: Vec<&str> = isa.features().split(',').map(str::trim).collect();
            for f in ["bmi1", "bmi2", "lzcnt", "popcnt", "fma", "avx2"] {
                assert!(features.contains(&f), "{}: {f} missing", isa.name());
            }
            for f in &features {
                let d = detected(f);
                assert!(
                    d.is_some(),
                    "{}: {f} is enabled but never checked",
                    isa.name()
                );
            }
            let all = features.iter().all(|f| detected(f) == Some(true));
            assert_eq!(isa.supported(), all, "{}", isa.name());
        }
        assert!(Isa::Avx512.features().contains("avx512bw"));
        assert_eq!(detected("avx512-made-up"), None);
    }

    #[test]
    fn the_trampolines_enable_only_the_checked_list() {
        // Every `#[target_feature]` of this file is the one in `target!`, fed by the same
        // literal as `FEATURES`; a hand-written list elsewhere would drift from the check.
        let src = include_str!("isa.rs");
        let attr = concat!("#[target_", "feature(enable = ");
        let uses: Vec<&str> = src
            .match_indices(attr)
            .map(|(i, _)| src[i + attr.len()..].split(')').next().unwrap_or(""))
            .collect();
        assert_eq!(uses, vec!["$features"], "{uses:?}");
        let kernel = include_str!("kernel.rs");
        let lanes = include_str!("lanes.rs");
        for (name, text) in [("kernel.rs", kernel), ("lanes.rs", lanes)] {
            assert!(!text.contains(attr), "{name} enables features of its own");
        }
    }
}
