//! SIMD registers for the kernel: one trait, [`Simd`], implemented with explicit intrinsics
//! for AVX-512 (`zmm`, 8 f64 / 16 f32 lanes), AVX2 + FMA (`ymm`, 4 / 8) and the targets'
//! baselines, SSE2 on x86-64 and NEON on aarch64 (`xmm`/`v`, 2 / 4: the portable path), a
//! scalar fallback for every other target, and [`X2`], which pairs two registers so that two independent lane
//! chunks are interleaved instruction by instruction.
//!
//! Explicit intrinsics rather than element loops: with loops, LLVM's SLP vectorizer repacks the
//! unrolled scalar code as it sees fit (blends, extracts, a few scalar lanes), which in this
//! kernel cost a third of the throughput.
//!
//! `max`/`min` are the x86 forms `a > b ? a : b` / `a < b ? a : b` (one `vmaxpd`/`vminpd`); with
//! a NaN in `a` they return `b`, which is what `f64::max`/`min` return as well whenever only `a`
//! can be NaN (every use clamps a state-dependent value against a parameter).
//!
//! **Safety.** The AVX impls call target-feature intrinsics. They are only instantiated by the
//! engine inside functions compiled with those features, which it calls only after checking
//! the CPU ([`super::isa::Isa::supported`]); the types are private to the block engine.

use std::ops::{Add, Mul, Neg, Sub};

/// The float types the block engine integrates in.
pub trait Real:
    Copy
    + Default
    + PartialOrd
    + Send
    + Sync
    + std::fmt::Debug
    + 'static
    + Add<Output = Self>
    + Sub<Output = Self>
    + Mul<Output = Self>
    + std::ops::Div<Output = Self>
    + Neg<Output = Self>
{
    /// 0.
    const ZERO: Self;
    /// 1.
    const ONE: Self;
    /// +∞.
    const INFINITY: Self;
    /// `|x|` beyond which `tanh x` is 1 in this type.
    const TANH_CLAMP: Self;
    /// `log2 e`.
    const LOG2E: Self;
    /// `ln 2`, leading part (exact in a few bits short of the mantissa).
    const LN2_HI: Self;
    /// `ln 2 - LN2_HI`.
    const LN2_LO: Self;
    /// `1.5 · 2^p` (`p` the mantissa bits): `x + ROUND_MAGIC - ROUND_MAGIC` is `x` rounded to
    /// the nearest integer (ties to even) for `|x| < 2^(p-1)`.
    const ROUND_MAGIC: Self;
    /// Coefficients of a polynomial for `exp r` on `|r| <= ln2/2`, from the highest degree
    /// down to `1, 1` (f64: fitted at Chebyshev nodes; f32: Taylor).
    const EXP_POLY: &'static [Self];
    /// The table form of `exp` for [`Vx::tanh_scaled`] on registers with
    /// [`Simd::exp2_sixteenths`] (f64 only).
    const EXP_TABLE: Option<ExpTable<Self>>;
    /// Rounds an f64 to this type (the `as` conversion: to nearest).
    fn from_f64(x: f64) -> Self;
    /// Widens to f64 (exact).
    fn to_f64(self) -> f64;
    /// `self · a + b`, rounded once.
    fn mul_add(self, a: Self, b: Self) -> Self;
    /// `|self|`.
    fn abs(self) -> Self;
    /// Finite (not NaN, not ±∞).
    fn is_finite(self) -> bool;
    /// Nearest integer, ties to even.
    fn round_even(self) -> Self;
    /// `self · 2^k` for an integer-valued `k` that keeps the result normal.
    fn scale2(self, k: Self) -> Self;
    /// `|self|` with the sign of `s`.
    fn copysign(self, s: Self) -> Self;
    /// Lanes `u W ..` of `a`, widened to an f64 register of `D`.
    fn widen<D: Simd<E = f64>, const N: usize>(a: &[Self; N], u: usize) -> Vx<D>;
}

/// `exp y = 2^(t/16) = 2^(k/16) 2^(u/16)`, `t = 16 y log2 e`, `k = round(t)`, `u = t - k`,
/// `|u| <= 1/2`: the reduction of [`Vx::tanh_scaled`] where the register looks up `2^(j/16)` in
/// a table of 16 ([`Simd::exp2_sixteenths`]). `u` is one fused multiply-add from `|x|`, and the
/// polynomial is 5 coefficients shorter than [`Real::EXP_POLY`], one multiply-add level less
/// deep, for the same accuracy.
#[derive(Clone, Copy, Debug)]
pub struct ExpTable<E: 'static> {
    /// `16 log2 e`.
    pub log2e_16: E,
    /// `2^(u/16)` on `|u| <= 1/2`, from the highest degree down to the constant 1.
    pub poly: &'static [E],
}

/// `2^(j/16)` for `j = 0..15`, rounded to nearest (`docs/exp_poly.py`, mpmath at 50 digits):
/// the table of the AVX-512 registers' `exp2_sixteenths`.
#[cfg(any(test, target_arch = "x86_64"))]
pub const EXP2_SIXTEENTHS: [f64; 16] = [
    1.0,
    1.0442737824274138,
    1.0905077326652577,
    1.1387886347566916,
    1.189207115002721,
    1.241857812073484,
    1.2968395546510096,
    1.3542555469368927,
    std::f64::consts::SQRT_2,
    1.4768261459394993,
    1.5422108254079407,
    1.6104903319492543,
    1.681792830507429,
    1.7562521603732995,
    1.8340080864093424,
    1.9152065613971474,
];

/// The largest friction scale `1 / v_ε` (s/m) the kernel uses: a smoothing velocity below
/// 1e-30 m/s is taken as 1e-30 m/s. The time-step check lets such a `v_ε` through only with a
/// friction force `F_c` below `v_ε` times the largest stable damping slope, far below a
/// nanonewton. The cap keeps `|v| / v_ε` below 1e33 for every velocity under the runaway
/// limit (1e3 m/s), where the unclamped table reduction of [`Vx::tanh_scaled`] stays finite
/// (its polynomial of a residual up to 1e19) and gives ±1.
pub const MAX_FRICTION_SCALE: f64 = 1e30;

impl Real for f64 {
    const ZERO: Self = 0.0;
    const ONE: Self = 1.0;
    const INFINITY: Self = f64::INFINITY;
    // tanh(19.1) = 1 - 5.1e-17, below half an ulp under 1 (5.55e-17): 1 to f64 precision, as
    // from 19.07 on; the lower the clamp, the more chunks skip the formula
    const TANH_CLAMP: Self = 19.1;
    const LOG2E: Self = std::f64::consts::LOG2_E;
    // fdlibm's split of ln 2 (the high part has 32 trailing zero bits)
    const LN2_HI: Self = 6.931_471_803_691_238e-1;
    const LN2_LO: Self = 1.908_214_929_270_587_7e-10;
    const ROUND_MAGIC: Self = 6_755_399_441_055_744.0;
    // `1 + r + r² q(r)`, `q` of degree 9 fitted to `(e^r - 1 - r) / r²` at Chebyshev nodes
    // on |r| <= ln2/2 (`docs/exp_poly.py`, mpmath at 50 digits): 1.7e-17 relative, two
    // coefficients fewer than the Taylor polynomial of the same accuracy (degree 13)
    const EXP_POLY: &'static [Self] = &[
        2.5100375832561234e-08,
        2.7620075879983367e-07,
        2.7557268480310024e-06,
        2.4801521322368692e-05,
        0.00019841269863040545,
        0.0013888888917196719,
        0.008333333333330065,
        0.041666666666624164,
        0.16666666666666669,
        0.5000000000000001,
        1.0,
        1.0,
    ];
    // degree 6, fitted at Chebyshev nodes on |u| <= 1/2 (`docs/exp_poly.py`): 7.8e-18 relative
    const EXP_TABLE: Option<ExpTable<Self>> = Some(ExpTable {
        log2e_16: 16.0 * std::f64::consts::LOG2_E,
        poly: &[
            9.181354192172116e-12,
            1.2716120543851127e-09,
            1.4676100321236697e-07,
            1.3550807776390032e-05,
            0.0009383847928089877,
            0.04332169878499668,
            1.0,
        ],
    });
    #[inline(always)]
    fn from_f64(x: f64) -> Self {
        x
    }
    #[inline(always)]
    fn to_f64(self) -> f64 {
        self
    }
    #[inline(always)]
    fn mul_add(self, a: Self, b: Self) -> Self {
        f64::mul_add(self, a, b)
    }
    #[inline(always)]
    fn abs(self) -> Self {
        f64::abs(self)
    }
    #[inline(always)]
    fn is_finite(self) -> bool {
        f64::is_finite(self)
    }
    #[inline(always)]
    fn round_even(self) -> Self {
        f64::round_ties_even(self)
    }
    #[inline(always)]
    fn scale2(self, k: Self) -> Self {
        f64::from_bits((self.to_bits() as i64).wrapping_add((k as i64) << 52) as u64)
    }
    #[inline(always)]
    fn copysign(self, s: Self) -> Self {
        f64::copysign(self, s)
    }
    #[inline(always)]
    fn widen<D: Simd<E = f64>, const N: usize>(a: &[f64; N], u: usize) -> Vx<D> {
        Vx::load(a, u)
    }
}

impl Real for f32 {
    const ZERO: Self = 0.0;
    const ONE: Self = 1.0;
    const INFINITY: Self = f32::INFINITY;
    const TANH_CLAMP: Self = 9.0;
    const LOG2E: Self = std::f32::consts::LOG2_E;
    const LN2_HI: Self = 0.693_145_75;
    const LN2_LO: Self = 1.428_606_8e-6;
    const ROUND_MAGIC: Self = 12_582_912.0;
    const EXP_POLY: &'static [Self] = &[
        1.0 / 40320.0,
        1.0 / 5040.0,
        1.0 / 720.0,
        1.0 / 120.0,
        1.0 / 24.0,
        1.0 / 6.0,
        0.5,
        1.0,
        1.0,
    ];
    const EXP_TABLE: Option<ExpTable<Self>> = None;
    #[inline(always)]
    fn from_f64(x: f64) -> Self {
        x as f32
    }
    #[inline(always)]
    fn to_f64(self) -> f64 {
        self as f64
    }
    #[inline(always)]
    fn mul_add(self, a: Self, b: Self) -> Self {
        f32::mul_add(self, a, b)
    }
    #[inline(always)]
    fn abs(self) -> Self {
        f32::abs(self)
    }
    #[inline(always)]
    fn is_finite(self) -> bool {
        f32::is_finite(self)
    }
    #[inline(always)]
    fn round_even(self) -> Self {
        f32::round_ties_even(self)
    }
    #[inline(always)]
    fn scale2(self, k: Self) -> Self {
        f32::from_bits((self.to_bits() as i32).wrapping_add((k as i32) << 23) as u32)
    }
    #[inline(always)]
    fn copysign(self, s: Self) -> Self {
        f32::copysign(self, s)
    }
    #[inline(always)]
    fn widen<D: Simd<E = f64>, const N: usize>(a: &[f32; N], u: usize) -> Vx<D> {
        assert!(u < N / D::W);
        // SAFETY: (u + 1) W <= N.
        Vx(unsafe { D::load_f32_ptr(a.as_ptr().add(u * D::W)) })
    }
}

/// A SIMD register of `W` lanes of `E`, and the operations the kernel needs.
pub trait Simd: Copy + Send + Sync + 'static {
    /// Lane type.
    type E: Real;
    /// The register.
    type R: Copy;
    /// A per-lane condition.
    type K: Copy;
    /// Lanes.
    const W: usize;
    /// `mad` is one fused instruction.
    const FMA: bool;

    /// `W` lanes from `p`.
    ///
    /// # Safety
    /// `p .. p + W` must be readable.
    unsafe fn load_ptr(p: *const Self::E) -> Self::R;
    /// Stores `W` lanes at `p`.
    ///
    /// # Safety
    /// `p .. p + W` must be writable.
    unsafe fn store_ptr(p: *mut Self::E, v: Self::R);
    /// Lanes of `p .. p + W` that are non-zero.
    ///
    /// # Safety
    /// `p .. p + W` must be readable.
    unsafe fn kload_ptr(p: *const u64) -> Self::K;
    /// Every lane `x`.
    fn splat(x: Self::E) -> Self::R;
    /// `a + b`.
    fn add(a: Self::R, b: Self::R) -> Self::R;
    /// `a - b`.
    fn sub(a: Self::R, b: Self::R) -> Self::R;
    /// `a · b`.
    fn mul(a: Self::R, b: Self::R) -> Self::R;
    /// `a / b`.
    fn div(a: Self::R, b: Self::R) -> Self::R;
    /// `a · b + c` (one rounding where [`Simd::FMA`]).
    fn mad(a: Self::R, b: Self::R, c: Self::R) -> Self::R;
    /// `a > b ? a : b`.
    fn max(a: Self::R, b: Self::R) -> Self::R;
    /// `a < b ? a : b`.
    fn min(a: Self::R, b: Self::R) -> Self::R;
    /// `|a|`.
    fn abs(a: Self::R) -> Self::R;
    /// `-a`.
    fn neg(a: Self::R) -> Self::R;
    /// `|a|` with the sign of `s`.
    fn copysign(a: Self::R, s: Self::R) -> Self::R;
    /// Nearest integer, ties to even.
    fn round(a: Self::R) -> Self::R;
    /// `a · 2^k`, `k` integer-valued, the result normal.
    fn scale2(a: Self::R, k: Self::R) -> Self::R;
    /// `a <= b`.
    fn le(a: Self::R, b: Self::R) -> Self::K;
    /// `a > b`.
    fn gt(a: Self::R, b: Self::R) -> Self::K;
    /// `k ? a : b`.
    fn select(k: Self::K, a: Self::R, b: Self::R) -> Self::R;
    /// Every lane set.
    fn ktrue() -> Self::K;
    /// Lane `i` of `k` as bit `i`.
    fn kbits(k: Self::K) -> u64;
    /// `a && b`.
    fn kand(a: Self::K, b: Self::K) -> Self::K;
    /// Whether [`Simd::exp2_sixteenths`] and [`Simd::lookup16`] are one table look-up here.
    const TABLE16: bool = false;
    /// `t[j]` per lane, `j` the low 4 bits of the lane (an integer-valued `j + ROUND_MAGIC`
    /// has them). Only where [`Simd::TABLE16`].
    #[inline(always)]
    fn lookup16(t: &[Self::E; 16], j_m: Self::R) -> Self::R {
        let _ = (t, j_m);
        unimplemented!("a 16-entry table lookup exists for AVX-512 f64 registers only")
    }
    /// `k ? a + b : a`.
    #[inline(always)]
    fn add_where(k: Self::K, a: Self::R, b: Self::R) -> Self::R {
        Self::select(k, Self::add(a, b), a)
    }
    /// `2^(k/16)` per lane for integer-valued `k` (`|k| < 2^51`), given `k` and `k_m`, the
    /// sum `k + ROUND_MAGIC` that rounded it, whose low 4 bits are `j = k mod 16`:
    /// `2^floor(k/16)` times [`EXP2_SIXTEENTHS`]`[j]`. Only where [`Simd::TABLE16`].
    #[inline(always)]
    fn exp2_sixteenths(k_m: Self::R, k: Self::R) -> Self::R {
        let _ = (k_m, k);
        unimplemented!("a 16-entry table lookup exists for AVX-512 f64 registers only")
    }
    /// `max(|a|, |b|)`.
    #[inline(always)]
    fn absmax(a: Self::R, b: Self::R) -> Self::R {
        Self::max(Self::abs(a), Self::abs(b))
    }
    /// `W` f32 lanes from `p`, widened (f64 registers only).
    ///
    /// # Safety
    /// `p .. p + W` must be readable.
    unsafe fn load_f32_ptr(p: *const f32) -> Self::R {
        let _ = p;
        unimplemented!("widening loads exist for f64 registers only")
    }

    /// Lanes `u W .. (u + 1) W` of `a`.
    #[inline(always)]
    fn load<const N: usize>(a: &[Self::E; N], u: usize) -> Self::R {
        assert!(u < N / Self::W);
        // SAFETY: (u + 1) W <= N.
        unsafe { Self::load_ptr(a.as_ptr().add(u * Self::W)) }
    }
    /// Stores into lanes `u W .. (u + 1) W` of `a`.
    #[inline(always)]
    fn store<const N: usize>(a: &mut [Self::E; N], u: usize, v: Self::R) {
        assert!(u < N / Self::W);
        // SAFETY: (u + 1) W <= N.
        unsafe { Self::store_ptr(a.as_mut_ptr().add(u * Self::W), v) }
    }
    /// Lanes `u W .. (u + 1) W` of `a` that are non-zero.
    #[inline(always)]
    fn kload<const N: usize>(a: &[u64; N], u: usize) -> Self::K {
        assert!(u < N / Self::W);
        // SAFETY: (u + 1) W <= N.
        unsafe { Self::kload_ptr(a.as_ptr().add(u * Self::W)) }
    }
}

/// A register of `S` with arithmetic operators.
#[derive(Clone, Copy)]
pub struct Vx<S: Simd>(pub S::R);

impl<S: Simd> Vx<S> {
    /// Every lane `x`.
    #[inline(always)]
    pub fn splat(x: S::E) -> Self {
        Vx(S::splat(x))
    }
    /// Lanes `u W ..` of `a`.
    #[inline(always)]
    pub fn load<const N: usize>(a: &[S::E; N], u: usize) -> Self {
        Vx(S::load(a, u))
    }
    /// Stores into lanes `u W ..` of `a`.
    #[inline(always)]
    pub fn store<const N: usize>(self, a: &mut [S::E; N], u: usize) {
        S::store(a, u, self.0)
    }
    /// `self · a + b`.
    #[inline(always)]
    pub fn mad(self, a: Self, b: Self) -> Self {
        Vx(S::mad(self.0, a.0, b.0))
    }
    /// `self > o ? self : o`.
    #[inline(always)]
    pub fn max(self, o: Self) -> Self {
        Vx(S::max(self.0, o.0))
    }
    /// `self < o ? self : o`.
    #[inline(always)]
    pub fn min(self, o: Self) -> Self {
        Vx(S::min(self.0, o.0))
    }
    /// `|self|`.
    #[inline(always)]
    pub fn abs(self) -> Self {
        Vx(S::abs(self.0))
    }
    /// `self / o`.
    #[inline(always)]
    pub fn div(self, o: Self) -> Self {
        Vx(S::div(self.0, o.0))
    }
    /// `self <= o`.
    #[inline(always)]
    pub fn le(self, o: Self) -> S::K {
        S::le(self.0, o.0)
    }
    /// `self > o`.
    #[inline(always)]
    pub fn gt(self, o: Self) -> S::K {
        S::gt(self.0, o.0)
    }
    /// `k ? a : b`.
    #[inline(always)]
    pub fn select(k: S::K, a: Self, b: Self) -> Self {
        Vx(S::select(k, a.0, b.0))
    }

    /// `tanh(x s)` per lane, branch-free: `tanh y = sign(y) (1 - e) / (1 + e)`, `e = exp(-2|y|)`;
    /// beyond `x_max` (`Real::TANH_CLAMP / s`, rounded, or 0 where `s = 0`) `tanh` is ±1 to
    /// the lane type's precision, and a chunk with every lane there skips the formula. The
    /// plain reduction below clamps `|x|` at `x_max`; the table reduction needs no clamp (one
    /// `min` fewer on the chain).
    ///
    /// `exp z` is `2^k exp(r)`, `k = round(z / ln 2)`, `r = z - k ln 2` (one fused
    /// multiply-add, or Cody-Waite's two-part `ln 2` without fused multiply-adds), `exp r` by
    /// [`Real::EXP_POLY`] (f64: degree 11, 1.7e-17 relative), `2^k` by exponent scaling. On
    /// registers with a 16-entry table lookup ([`Simd::TABLE16`], AVX-512 f64) it is
    /// `2^(k/16) 2^(u/16)` instead, `k = round(16 z log2 e)`, `u = 16 z log2 e - k` in one
    /// fused multiply-add, `2^(u/16)` by [`ExpTable::poly`] (degree 6, 7.8e-18), and `2^(k/16)`
    /// ([`Simd::exp2_sixteenths`]) comes while the polynomial runs, so that `1 ∓ e` are one
    /// multiply-add each after it: on the friction's chain, 12 cycles and 6 operations fewer
    /// than the plain reduction.
    ///
    /// Absolute error below 4e-16 in f64 (the tests' worst: 3.3e-16, 3 ulp near
    /// `tanh = 0.75`, from the roundings of `1 - e`, `1 + e` and the quotient; a few 1e-8 in
    /// f32): the friction force `F_c tanh(v / v_ε)` is within 1.6e-14 N of the scalar
    /// reference's libm `tanh` for `F_c` = 40 N.
    ///
    /// Scaling inside saves the chain a multiply: `k` comes from `|x|` by one multiply-add
    /// that rounds to an integer (adding and subtracting `1.5 · 2^p`, `p` the mantissa bits),
    /// instead of a multiply, the clamp, a multiply and a rounding.
    #[inline(always)]
    pub fn tanh_scaled(self, s: Self, x_max: Self) -> Self {
        let e = S::E::ONE;
        let a = self.abs();
        if S::kbits(x_max.gt(a)) == 0 {
            // Every lane at the clamp, where the formula below gives ±1 to the last bit
            // (tested): skip it. Friction's tanh(v / v_ε) sits there most of the time.
            return Vx(S::copysign(Vx::<S>::splat(e).0, self.0));
        }
        let magic = Vx::splat(S::E::ROUND_MAGIC);
        let one = Vx::splat(e);
        let th = match S::E::EXP_TABLE {
            Some(t) if S::TABLE16 && S::FMA => {
                // t = -32 |x| s log2 e, k = round(t), e = 2^(k/16) 2^(u/16), u = t - k exactly
                // (one fused multiply-add): with `2^(k/16)` looked up while the polynomial
                // runs, `1 ∓ e` are one multiply-add each after it. No clamp: past `x_max` the
                // formula gives ±1 to the last bit, and `2^(k/16)` is 0 wherever `k` is below
                // the range (`vscalefpd`).
                let st = s * Vx::splat(-(e + e) * t.log2e_16);
                let km = a.mad(st, magic);
                let kf = km - magic;
                let u = a.mad(st, -kf);
                let p2 = Vx::<S>(S::exp2_sixteenths(km.0, kf.0));
                let p = poly_estrin(t.poly, u);
                (-p).mad(p2, one).div(p.mad(p2, one))
            }
            _ => {
                // the clamp keeps `2^k` normal (`scale2` adds to the exponent bits)
                let a = a.min(x_max);
                // -2 |x| s (the factor -2 is exact)
                let s2 = s * Vx::splat(-(e + e));
                let y = a * s2;
                let kf = a.mad(s * Vx::splat(-(e + e) * S::E::LOG2E), magic) - magic;
                let r = if S::FMA {
                    // one fused multiply-add with `ln 2` rounded (2.3e-17 off in f64): `r` is
                    // off by `|k| 2.3e-17`, `tanh` by at most `2 e |k| 2.3e-17 < 3.3e-17`
                    // (`e < 2^(k+1/2)`)
                    kf.mad(Vx::splat(-(S::E::LN2_HI + S::E::LN2_LO)), y)
                } else {
                    // Cody-Waite: `k LN2_HI` is exact, so is `y - k LN2_HI`
                    let r = kf.mad(Vx::splat(-S::E::LN2_HI), y);
                    kf.mad(Vx::splat(-S::E::LN2_LO), r)
                };
                let p = poly_estrin(S::E::EXP_POLY, r);
                let ex = Vx::<S>(S::scale2(p.0, kf.0));
                (one - ex).div(one + ex)
            }
        };
        Vx(S::copysign(th.0, self.0))
    }
}

/// `Σ c_i r^(n-1-i)` (coefficients from the highest degree down) by Estrin's scheme: pairs
/// `c_{2j} r + c_{2j+1}`, then pairs of those with `r²`, with `r⁴`, …: the dependency chain is
/// `log2 n` multiply-adds deep instead of `n` (the polynomial sits on the critical path of the
/// friction force).
#[inline(always)]
fn poly_estrin<S: Simd>(c: &[S::E], r: Vx<S>) -> Vx<S> {
    // level 0: coefficients in increasing degree
    let n = c.len();
    let mut terms: [Vx<S>; 16] = [Vx::splat(S::E::ZERO); 16];
    assert!(n <= 16);
    for (i, t) in terms.iter_mut().enumerate().take(n) {
        *t = Vx::splat(c[n - 1 - i]);
    }
    let mut len = n;
    let mut x = r;
    while len > 1 {
        let half = len.div_ceil(2);
        for j in 0..half {
            terms[j] = if 2 * j + 1 < len {
                terms[2 * j + 1].mad(x, terms[2 * j])
            } else {
                terms[2 * j]
            };
        }
        len = half;
        x = x * x;
    }
    terms[0]
}

impl<S: Simd> Add for Vx<S> {
    type Output = Self;
    #[inline(always)]
    fn add(self, o: Self) -> Self {
        Vx(S::add(self.0, o.0))
    }
}
impl<S: Simd> Sub for Vx<S> {
    type Output = Self;
    #[inline(always)]
    fn sub(self, o: Self) -> Self {
        Vx(S::sub(self.0, o.0))
    }
}
impl<S: Simd> Mul for Vx<S> {
    type Output = Self;
    #[inline(always)]
    fn mul(self, o: Self) -> Self {
        Vx(S::mul(self.0, o.0))
    }
}
impl<S: Simd> Neg for Vx<S> {
    type Output = Self;
    #[inline(always)]
    fn neg(self) -> Self {
        Vx(S::neg(self.0))
    }
}

mod portable;
#[cfg(any(test, not(any(target_arch = "x86_64", target_arch = "aarch64"))))]
pub use portable::Scalar;
pub use portable::X2;

#[cfg(target_arch = "x86_64")]
mod x86;
#[cfg(target_arch = "x86_64")]
pub use x86::{Avx2D, Avx2S, Avx512D, Avx512S, Sse2D, Sse2S};

#[cfg(target_arch = "aarch64")]
mod aarch64;
#[cfg(target_arch = "aarch64")]
pub use aarch64::{NeonD, NeonS};

/// The portable path's f64 register: the target's baseline SIMD, which needs no feature check
/// (x86-64: SSE2, 2 lanes; aarch64: NEON, 2 lanes), else two scalars back to back.
#[cfg(target_arch = "x86_64")]
pub type PortableD = Sse2D;
/// The portable path's f64 register (NEON, 2 lanes).
#[cfg(target_arch = "aarch64")]
pub type PortableD = NeonD;
/// The portable path's f64 register (two scalars back to back).
#[cfg(not(any(target_arch = "x86_64", target_arch = "aarch64")))]
pub type PortableD = X2<Scalar<f64>>;
/// The portable path's f32 register (x86-64: SSE2, 4 lanes).
#[cfg(target_arch = "x86_64")]
pub type PortableS = Sse2S;
/// The portable path's f32 register (NEON, 4 lanes).
#[cfg(target_arch = "aarch64")]
pub type PortableS = NeonS;
/// The portable path's f32 register (two scalars back to back).
#[cfg(not(any(target_arch = "x86_64", target_arch = "aarch64")))]
pub type PortableS = X2<Scalar<f32>>;

#[cfg(test)]
mod tests;
