//! The exact integer phase scheme of the road inputs, host side (the shader side is
//! `shaders/phase.wgsl`; the CPU mirror uses these functions as they are).
//!
//! A phase is a fraction of one cycle in fixed point, so it wraps exactly: `φ` in units of
//! 2^-64 cycle (two u32 words), its per-half-step increment `d` and that increment's change
//! `dd` in units of 2^-96 cycle (three words). For a linear chirp
//! `φ(τ) = f_0 τ + r τ² / 2` (cycles) sampled every half step `h`:
//!
//! ```text
//! φ_{j+1} = φ_j + d_j,   d_{j+1} = d_j + dd,   d_0 = f_0 h + r h τ_0 + r h² / 2,   dd = r h²
//! ```
//!
//! All of it is integer arithmetic modulo one cycle: no rounding accumulates except the
//! truncation of `d` to 64 bits when it is added to `φ` (< 2^-64 cycle per half step, 3e-13
//! cycle after 600 s at h = 1/8000 s) and the rounding of the f64 start values. The angle the
//! shader takes the sine of is the top 32 bits, `2π φ_hi / 2^32` reduced to [-π, π), never
//! `sin(2π f t)` of an f32 `t`.

/// `2^64` as f64.
const TWO64: f64 = 18_446_744_073_709_551_616.0;
/// `2^96` as f64.
const TWO96: f64 = 79_228_162_514_264_337_593_543_950_336.0;

/// `x` cycles (any sign or size) in 64-bit fixed point modulo one cycle, rounded.
pub fn cycles_u64(x: f64) -> u64 {
    if x < 0.0 {
        return cycles_u64(-x).wrapping_neg();
    }
    let f = x - x.floor();
    ((f * TWO64).round() as u128 % (1u128 << 64)) as u64
}

/// `x` cycles (any sign or size) in 96-bit fixed point modulo one cycle, rounded.
pub fn cycles_u96(x: f64) -> u128 {
    let m = 1u128 << 96;
    if x < 0.0 {
        return (m - cycles_u96(-x)) % m;
    }
    let f = x - x.floor();
    (f * TWO96).round() as u128 % m
}

/// A 64-bit phase as (hi, lo) words.
pub fn split64(p: u64) -> (u32, u32) {
    ((p >> 32) as u32, p as u32)
}

/// A 96-bit value as (w2, w1, w0) words.
pub fn split96(d: u128) -> (u32, u32, u32) {
    ((d >> 64) as u32, (d >> 32) as u32, d as u32)
}

/// Phase state of one segment: `φ` (2^-64 cycle) and `d` (2^-96 cycle).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct PhaseState {
    /// Phase (2^-64 cycle).
    pub phase: u64,
    /// Increment per half step (2^-96 cycle, modulo 2^96).
    pub d: u128,
}

impl PhaseState {
    /// One half step: `φ += d >> 32`, `d += dd` (both modulo one cycle), as `phase_step` in
    /// the shader does with 32-bit words.
    #[inline]
    pub fn step(&mut self, dd: u128) {
        self.phase = self.phase.wrapping_add((self.d >> 32) as u64);
        self.d = (self.d + dd) & ((1u128 << 96) - 1);
    }

    /// The top 32 bits: the angle `2π hi / 2^32`.
    #[inline]
    pub fn hi(&self) -> u32 {
        (self.phase >> 32) as u32
    }

    /// From the shader's words.
    pub fn from_words(w: [u32; 5]) -> Self {
        Self {
            phase: ((w[0] as u64) << 32) | w[1] as u64,
            d: ((w[2] as u128) << 64) | ((w[3] as u128) << 32) | w[4] as u128,
        }
    }

    /// To the shader's words `(hi, lo, d2, d1, d0)`.
    pub fn words(&self) -> [u32; 5] {
        let (hi, lo) = split64(self.phase);
        let (d2, d1, d0) = split96(self.d);
        [hi, lo, d2, d1, d0]
    }
}

/// Top 32 bits of `φ_0 + j · inc` (mod 2^64): the phase of a constant-frequency component after
/// `j` steps, exactly (`phase_at` in the shader).
#[inline]
pub fn phase_at(j: u32, inc: u64, phase0: u64) -> u32 {
    (phase0.wrapping_add((j as u64).wrapping_mul(inc)) >> 32) as u32
}

/// The start of a linear chirp `φ(τ) = f_0 τ + r τ² / 2` (cycles) at `τ_0` (s), sampled every
/// `h` (s), plus a constant phase `phase0` (cycles): the state at `τ_0` and `dd = r h²`.
pub fn chirp_start(f0: f64, rate: f64, tau0: f64, h: f64, phase0: f64) -> (PhaseState, u128) {
    let phi = f0 * tau0 + 0.5 * rate * tau0 * tau0 + phase0;
    let d = f0 * h + rate * h * tau0 + 0.5 * rate * h * h;
    (
        PhaseState {
            phase: cycles_u64(phi),
            d: cycles_u96(d),
        },
        cycles_u96(rate * h * h),
    )
}

/// The angle of a 32-bit turn reduced to [-π, π) (rad), in f64 (reference for tests).
pub fn turns_to_angle_f64(p: u32) -> f64 {
    p as i32 as f64 * (std::f64::consts::TAU / 4_294_967_296.0)
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::f64::consts::TAU;

    fn wrap(a: f64) -> f64 {
        (a + std::f64::consts::PI).rem_euclid(TAU) - std::f64::consts::PI
    }

    #[test]
    fn fixed_point_conversions_round_trip_and_negate() {
        assert_eq!(cycles_u64(0.25), 1u64 << 62);
        assert_eq!(cycles_u64(-0.25), 3u64 << 62);
        assert_eq!(cycles_u64(7.5), 1u64 << 63);
        assert_eq!(cycles_u96(0.5), 1u128 << 95);
        assert_eq!(cycles_u96(-1e-30), 0); // below the resolution: rounds to 0
        let tiny = -3.9e-10;
        let v = cycles_u96(tiny);
        let back = -(((1u128 << 96) - v) as f64) / TWO96;
        assert!((back - tiny).abs() < 1e-24, "{back}");
        let s = PhaseState {
            phase: 0x0123_4567_89ab_cdef,
            d: 0x89ab_cdef_0123_4567_89ab_cdef,
        };
        assert_eq!(PhaseState::from_words(s.words()), s);
    }

    #[test]
    fn chirp_recurrence_tracks_the_quadratic_phase_for_600_s() {
        // 10 → 35 Hz over 280 s starting at 300 s, h = 1/8000 s: the paper chirp's top part.
        let (f0, f1, t0, t1) = (10.0, 35.0, 300.0, 580.0);
        let rate = (f1 - f0) / (t1 - t0);
        let h = 0.5 / 4000.0;
        let (mut s, dd) = chirp_start(f0, rate, 0.0, h, 0.0);
        let n = (600.0 / h) as u64;
        let mut worst: f64 = 0.0;
        for j in 1..=n {
            s.step(dd);
            if j % 100_003 == 0 || j == n {
                let tau = j as f64 * h;
                let cycles = f0 * tau + 0.5 * rate * tau * tau;
                let exact = wrap(TAU * (cycles - cycles.floor()));
                worst = worst.max(wrap(turns_to_angle_f64(s.hi()) - exact).abs());
            }
        }
        // 2^-32 turn = 1.5e-9 rad of resolution; the scheme adds essentially nothing.
        assert!(worst < 1e-8, "worst phase error {worst:e} rad");
    }

    #[test]
    fn products_give_the_constant_frequency_phase() {
        let f = 17.3;
        let h = 1.0 / 8000.0;
        let inc = cycles_u64(f * h);
        let p0 = cycles_u64(0.1);
        for &j in &[0u32, 1, 12345, 4_800_000] {
            let c = f * h * j as f64 + 0.1;
            let exact = wrap(TAU * (c - c.floor()));
            let got = turns_to_angle_f64(phase_at(j, inc, p0));
            assert!(wrap(got - exact).abs() < 1e-8, "j {j}: {got} vs {exact}");
        }
    }
}
