//! SIMD registers for the kernel: one trait, [`Simd`], implemented with explicit intrinsics
//! for AVX-512 (`zmm`, 8 f64 / 16 f32 lanes) and AVX2 + FMA (`ymm`, 4 / 8), a scalar fallback
//! for every other target, and [`X2`], which pairs two registers so that two independent lane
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

/// `2^(j/16)` for `j = 0..15`, rounded to nearest (`docs/exp_poly.py`, mpmath at 50 digits).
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

/// One lane: the portable fallback (and the reference for the SIMD impls' semantics).
#[derive(Clone, Copy, Debug, Default)]
pub struct Scalar<E>(std::marker::PhantomData<E>);

#[cfg(target_arch = "aarch64")]
const SCALAR_FMA: bool = true;
#[cfg(not(target_arch = "aarch64"))]
const SCALAR_FMA: bool = false;

impl<E: Real> Simd for Scalar<E> {
    type E = E;
    type R = E;
    type K = bool;
    const W: usize = 1;
    const FMA: bool = SCALAR_FMA;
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
        if SCALAR_FMA {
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

#[cfg(target_arch = "x86_64")]
pub use x86::{Avx2D, Avx2S, Avx512D, Avx512S};

#[cfg(target_arch = "x86_64")]
mod x86 {
    //! The AVX-512 and AVX2 registers. Every `unsafe` block below says why it is sound; the
    //! "(module docs)" in them is the argument of the parent module's docs: these types are
    //! reached only through a kernel trampoline that asserted `Isa::supported` (or, in tests,
    //! after `Isa::testable`), so every intrinsic runs on a CPU that has it.
    use super::Simd;
    use std::arch::x86_64::*;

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
            let f = Self::lookup16(&super::EXP2_SIXTEENTHS, k_m);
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
}

#[cfg(test)]
mod tests {
    use super::*;

    /// `$err::<S>()` below `$bound` for every f64 register type this machine runs.
    macro_rules! assert_f64_isas {
        ($err:ident, $bound:expr) => {{
            #[allow(unused_mut)]
            let mut errs = vec![
                ("scalar", $err::<Scalar<f64>>()),
                ("x2", $err::<X2<Scalar<f64>>>()),
            ];
            #[cfg(target_arch = "x86_64")]
            {
                if super::super::isa::Isa::Avx512.testable(stringify!($err)) {
                    errs.push(("avx512", $err::<Avx512D>()));
                }
                if super::super::isa::Isa::Avx2.testable(stringify!($err)) {
                    errs.push(("avx2", $err::<Avx2D>()));
                }
            }
            for (isa, e) in errs {
                assert!(e < $bound, "{isa} {}: {e:e}", stringify!($err));
            }
        }};
    }

    impl<S: Simd> Vx<S> {
        /// `tanh x`: [`Vx::tanh_scaled`] with scale 1 (the kernel always scales).
        fn tanh(self) -> Self {
            self.tanh_scaled(Vx::splat(S::E::ONE), Vx::splat(S::E::TANH_CLAMP))
        }
    }

    fn tanh_error<S: Simd<E = f64>>() -> f64 {
        let mut worst: f64 = 0.0;
        let mut buf = [0.0f64; 16];
        for j in -4000..=4000 {
            let x = j as f64 * 0.006 + 1e-4;
            for (k, b) in buf.iter_mut().enumerate() {
                *b = x * [1.0, -1.0, 1e-3, 3.0][k % 4] * (1.0 + k as f64 * 1e-3);
            }
            let mut out = [0.0f64; 16];
            for u in 0..16 / S::W {
                Vx::<S>::load(&buf, u).tanh().store(&mut out, u);
            }
            for k in 0..16 {
                worst = worst.max((out[k] - buf[k].tanh()).abs());
            }
        }
        worst
    }

    /// `tanh(x / v_ε)` the friction's way (`v_ε` = 5 mm/s and 0.37 mm/s): scale and clamp
    /// inside, against libm's `tanh` of the scaled argument, across the clamp. This grid is
    /// finer than [`tanh_error`]'s around `tanh ≈ 0.75`, where the formula's three roundings
    /// (`1 - e`, `1 + e`, the quotient) reach 3.3e-16 (3 ulp), in [`Vx::tanh`] as here.
    fn tanh_scaled_error<S: Simd<E = f64>>() -> f64 {
        let mut worst: f64 = 0.0;
        for v_eps in [0.005, 3.7e-4] {
            let s = 1.0 / v_eps;
            let x_max = f64::TANH_CLAMP * v_eps;
            let mut buf = [0.0f64; 16];
            for j in -3000..=3000 {
                let x = j as f64 * (30.0 * v_eps / 3000.0) + 1e-7;
                for (k, b) in buf.iter_mut().enumerate() {
                    *b = x * [1.0, -1.0, 1e-3, 0.7][k % 4] * (1.0 + k as f64 * 1e-3);
                }
                let out = tanh_registers::<S>(&buf, s, x_max);
                for k in 0..16 {
                    worst = worst.max((out[k] - (buf[k] * s).tanh()).abs());
                }
            }
        }
        worst
    }

    /// [`Vx::tanh_scaled`] of 16 lanes, a register of `S` at a time.
    fn tanh_registers<S: Simd<E = f64>>(x: &[f64; 16], s: f64, x_max: f64) -> [f64; 16] {
        let mut out = [0.0f64; 16];
        for u in 0..16 / S::W {
            Vx::<S>::load(x, u)
                .tanh_scaled(Vx::splat(s), Vx::splat(x_max))
                .store(&mut out, u);
        }
        out
    }

    /// Worst error of [`Vx::tanh_scaled`] on registers that mix lanes inside and past the clamp
    /// (so that the chunk does not skip the formula), up to the largest friction scale and the
    /// runaway velocity: past `x_max` a lane must give ±1 exactly (else the error is 1).
    fn tanh_past_clamp_error<S: Simd<E = f64>>() -> f64 {
        let mut worst: f64 = 0.0;
        for s in [200.0, 2.7e3, super::MAX_FRICTION_SCALE] {
            let x_max = f64::TANH_CLAMP / s;
            let inside = [0.3 / s, -7.0 / s, 19.0 / s, 1e-3 / s];
            let past = [20.0 / s, -20.5 / s, 40.0 / s, 1.0, -1e3, 1e3, 1e-3, -1e-12];
            for k in 0..16 / S::W {
                let mut buf = [0.0f64; 16];
                for (i, b) in buf.iter_mut().enumerate() {
                    // one inside lane per register, the rest past the clamp
                    *b = if i % S::W == k % S::W {
                        inside[i % 4]
                    } else {
                        past[(i + k) % 8]
                    };
                }
                let out = tanh_registers::<S>(&buf, s, x_max);
                for i in 0..16 {
                    if buf[i].abs() >= x_max {
                        if out[i] != buf[i].signum() {
                            return 1.0;
                        }
                    } else {
                        worst = worst.max((out[i] - (buf[i] * s).tanh()).abs());
                    }
                }
            }
        }
        worst
    }

    #[test]
    fn exp2_sixteenths_are_the_rounded_powers() {
        // libm's exp2 is within an ulp; the entries are rounded to nearest from 50 digits
        for (j, &t) in super::EXP2_SIXTEENTHS.iter().enumerate() {
            let libm = (j as f64 / 16.0).exp2();
            assert!(
                (t - libm).abs() <= f64::EPSILON * libm,
                "2^({j}/16): {t} {libm}"
            );
        }
    }

    #[test]
    fn tanh_scaled_is_one_past_the_clamp() {
        assert_f64_isas!(tanh_past_clamp_error, 4e-16);
    }

    #[test]
    fn tanh_scaled_matches_libm() {
        assert_f64_isas!(tanh_scaled_error, 4e-16);
        let mut worst32: f64 = 0.0;
        let (s, x_max) = (200.0f32, f32::TANH_CLAMP * 0.005);
        for j in -3000..=3000 {
            let x = (j as f64 * 5e-5) as f32;
            let t = Vx::<Scalar<f32>>::splat(x)
                .tanh_scaled(Vx::splat(s), Vx::splat(x_max))
                .0;
            worst32 = worst32.max((t as f64 - ((x * s) as f64).tanh()).abs());
        }
        assert!(worst32 < 3e-7, "f32 tanh_scaled error {worst32:e}");
        // no friction: a zero scale and clamp give tanh = ±1 times a zero force, never NaN
        let z = Vx::<Scalar<f64>>::splat(f64::INFINITY)
            .tanh_scaled(Vx::splat(0.0), Vx::splat(0.0))
            .0;
        assert_eq!(z, 1.0);
    }

    #[test]
    fn tanh_matches_libm() {
        assert_f64_isas!(tanh_error, 4e-16);
        let mut worst32: f64 = 0.0;
        for j in -3000..=3000 {
            let x = (j as f64 * 0.004) as f32;
            let t = Vx::<Scalar<f32>>::splat(x).tanh().0;
            worst32 = worst32.max((t as f64 - (x as f64).tanh()).abs());
        }
        assert!(worst32 < 3e-7, "f32 tanh error {worst32:e}");
        let big = Vx::<Scalar<f64>>::splat(-1e300).tanh().0;
        assert_eq!(big, -1.0);
    }

    /// At and beyond the clamp the formula gives ±1 exactly, so the shortcut taken when every
    /// lane is there changes no bit.
    fn saturated_lanes_are_exact<S: Simd>() {
        let c = S::E::TANH_CLAMP.to_f64();
        let xs = [
            c,
            -c,
            1.5 * c,
            -40.0 * c,
            1e30,
            c * (1.0 + 1e-6),
            -c * 1.001,
            3.0 * c,
        ];
        let mut mixed = [S::E::ZERO; 16];
        let mut sat = [S::E::ZERO; 16];
        for k in 0..16 {
            // mixed: lane 0 of every register below the clamp (the formula runs for all)
            let x = S::E::from_f64(xs[k % 8]);
            sat[k] = x;
            mixed[k] = if k % S::W == 0 {
                S::E::from_f64(0.3)
            } else {
                x
            };
        }
        let (mut a, mut b) = ([S::E::ZERO; 16], [S::E::ZERO; 16]);
        for u in 0..16 / S::W {
            Vx::<S>::load(&mixed, u).tanh().store(&mut a, u);
            Vx::<S>::load(&sat, u).tanh().store(&mut b, u);
        }
        for k in 0..16 {
            let one = if sat[k].to_f64() < 0.0 { -1.0 } else { 1.0 };
            assert_eq!(b[k].to_f64(), one, "shortcut, lane {k}");
            if k % S::W != 0 {
                assert_eq!(a[k].to_f64(), one, "formula, lane {k}");
            }
        }
    }

    #[test]
    fn tanh_shortcut_at_the_clamp_changes_no_bit() {
        saturated_lanes_are_exact::<X2<Scalar<f64>>>();
        saturated_lanes_are_exact::<X2<Scalar<f32>>>();
        #[cfg(target_arch = "x86_64")]
        {
            if super::super::isa::Isa::Avx512.testable("tanh_shortcut_at_the_clamp") {
                saturated_lanes_are_exact::<Avx512D>();
                saturated_lanes_are_exact::<Avx512S>();
            }
            if super::super::isa::Isa::Avx2.testable("tanh_shortcut_at_the_clamp") {
                saturated_lanes_are_exact::<Avx2D>();
                saturated_lanes_are_exact::<Avx2S>();
            }
        }
    }

    #[test]
    fn max_min_are_the_x86_forms() {
        type S = Scalar<f64>;
        assert_eq!(S::max(f64::NAN, 3.0), 3.0);
        assert_eq!(S::min(f64::NAN, 3.0), 3.0);
        assert_eq!(S::max(1.0, 0.5), 1.0);
        #[cfg(target_arch = "x86_64")]
        if super::super::isa::Isa::Avx512.testable("max_min_are_the_x86_forms") {
            let a = [f64::NAN, 1.0, -2.0, 0.0, 5.0, -1.0, 2.0, 3.0];
            let b = [3.0; 8];
            let mut o = [0.0; 8];
            Vx::<Avx512D>::load(&a, 0)
                .max(Vx::load(&b, 0))
                .store(&mut o, 0);
            assert_eq!(o, [3.0, 3.0, 3.0, 3.0, 5.0, 3.0, 3.0, 3.0]);
        }
    }
}
