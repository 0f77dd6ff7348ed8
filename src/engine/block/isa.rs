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

    /// Every instruction set, widest first.
    pub const ALL: [Isa; 3] = [Isa::Avx512, Isa::Avx2, Isa::Portable];

    /// The instruction set named `name` (`avx512`, `avx2`, `portable`).
    pub fn parse(name: &str) -> Option<Isa> {
        Isa::ALL.into_iter().find(|i| i.name() == name.trim())
    }

    /// The features of [`Isa::features`] this CPU lacks (empty when [`Isa::supported`]).
    pub fn missing(self) -> Vec<&'static str> {
        #[cfg(target_arch = "x86_64")]
        {
            self.features()
                .split(',')
                .map(str::trim)
                .filter(|f| !f.is_empty() && detected(f) != Some(true))
                .collect()
        }
        #[cfg(not(target_arch = "x86_64"))]
        {
            match self {
                Isa::Portable => vec![],
                _ => vec!["x86-64"],
            }
        }
    }

    /// The instruction set the block engine runs: the one [`ISA_ENV`] forces, else the best
    /// this CPU has ([`Isa::detect`]). A name that is not an instruction set, or one this CPU
    /// cannot run, is an error naming the variable and what the CPU lacks: never a silent
    /// fallback, so a measurement of the AVX2 path on an AVX-512 host measures AVX2.
    pub fn selected() -> crate::Result<Isa> {
        match std::env::var(ISA_ENV) {
            Ok(v) if !v.trim().is_empty() => Isa::forced(&v, ISA_ENV),
            _ => Ok(Isa::detect()),
        }
    }

    /// The instruction set `value` names, if this CPU runs it; errors name `option` (the
    /// variable [`ISA_ENV`] or the flag `--isa`).
    pub fn forced(value: &str, option: &str) -> crate::Result<Isa> {
        let option = option.to_string();
        let Some(isa) = Isa::parse(value) else {
            return Err(crate::Error::InvalidOption {
                option,
                reason: format!("unknown instruction set \"{value}\" (avx512, avx2, portable)"),
            });
        };
        if !isa.supported() {
            return Err(crate::Error::InvalidOption {
                option,
                reason: format!(
                    "this CPU cannot run the {} kernel: it lacks {} (it runs {})",
                    isa.name(),
                    isa.missing().join(", "),
                    Isa::runnable()
                        .iter()
                        .map(|i| i.name())
                        .collect::<Vec<_>>()
                        .join(", ")
                ),
            });
        }
        Ok(isa)
    }

    /// Every instruction set this CPU runs, widest first (always ends with portable).
    pub fn runnable() -> Vec<Isa> {
        Isa::ALL.into_iter().filter(|i| i.supported()).collect()
    }

    /// For tests of a kernel compiled for this instruction set: whether the host runs it.
    /// When it does not, the test says on stderr that it skipped and why, or panics when
    /// [`REQUIRE_ISA_ENV`] names this instruction set (or `all`), as `FRFSWEEP_REQUIRE_GPU`
    /// does for the GPU: a machine meant to test AVX-512 cannot pass by skipping it.
    pub fn testable(self, what: &str) -> bool {
        if self.supported() {
            return true;
        }
        let required = std::env::var(REQUIRE_ISA_ENV).unwrap_or_default();
        let why = format!(
            "{what}: the {} kernel is not tested on this host: the CPU lacks {}",
            self.name(),
            self.missing().join(", ")
        );
        if required
            .split(',')
            .any(|r| r.trim() == "all" || r.trim() == self.name())
        {
            panic!("{why} ({REQUIRE_ISA_ENV}={required})");
        }
        eprintln!(
            "skipped: {why} (set {REQUIRE_ISA_ENV}={} to fail instead)",
            self.name()
        );
        false
    }
}

/// The environment variable that forces the block engine's instruction set
/// (`avx512`, `avx2`, `portable`); the CLI's `--isa` sets it too.
pub const ISA_ENV: &str = "FRFSWEEP_ISA";

/// The environment variable that turns a skipped instruction-set test into a failure: a
/// comma-separated list of instruction sets (`avx512,avx2`) or `all`.
pub const REQUIRE_ISA_ENV: &str = "FRFSWEEP_REQUIRE_ISA";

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

/// The CPU's model name (from `/proc/cpuinfo` on Linux; `unknown CPU` elsewhere).
pub fn cpu_model() -> String {
    std::fs::read_to_string("/proc/cpuinfo")
        .ok()
        .and_then(|s| {
            s.lines()
                .find(|l| l.starts_with("model name"))
                .and_then(|l| l.split_once(':'))
                .map(|(_, v)| v.trim().to_string())
        })
        .unwrap_or_else(|| "unknown CPU".to_string())
}

/// What `frfsweep devices` says about the CPU: its model, the instruction sets the block
/// engine has kernels for and which of them this CPU runs, and the one a run will use (and
/// why: best of the CPU, or forced by [`ISA_ENV`]).
pub fn describe_cpu() -> String {
    let sets: Vec<String> = Isa::ALL
        .iter()
        .map(|i| {
            if i.supported() {
                i.name().to_string()
            } else {
                format!("{} (not here: lacks {})", i.name(), i.missing().join(", "))
            }
        })
        .collect();
    let chosen = match std::env::var(ISA_ENV) {
        Ok(v) if !v.trim().is_empty() => match Isa::forced(&v, ISA_ENV) {
            Ok(i) => format!("{} (forced by {ISA_ENV}={v})", i.name()),
            Err(e) => format!("none: {e}"),
        },
        _ => format!("{} (the best this CPU runs)", Isa::detect().name()),
    };
    format!(
        "CPU {} ({} threads)\n  instruction sets  {}\n  block engine      {chosen}\n",
        cpu_model(),
        rayon::current_num_threads(),
        sets.join(", "),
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
        let files = [
            ("kernel.rs", kernel),
            ("lanes/mod.rs", include_str!("lanes/mod.rs")),
            ("lanes/portable.rs", include_str!("lanes/portable.rs")),
            ("lanes/x86/mod.rs", include_str!("lanes/x86/mod.rs")),
            ("lanes/x86/avx512.rs", include_str!("lanes/x86/avx512.rs")),
            ("lanes/x86/avx2.rs", include_str!("lanes/x86/avx2.rs")),
            ("lanes/x86/sse2.rs", include_str!("lanes/x86/sse2.rs")),
            ("lanes/aarch64/mod.rs", include_str!("lanes/aarch64/mod.rs")),
            (
                "lanes/aarch64/neon.rs",
                include_str!("lanes/aarch64/neon.rs"),
            ),
        ];
        for (name, text) in files {
            assert!(!text.contains(attr), "{name} enables features of its own");
        }
    }
}
