//! Random road profiles after ISO 8608, driven at constant speed.
//!
//! The displacement PSD of the road over spatial frequency `n` (cycles/m) is
//! `G_d(n) = G_d(n_0) (n / n_0)^-w` with `n_0 = 0.1` cycles/m and waviness `w = 2`; the class
//! sets `G_d(n_0)` (geometric mean of the class, m³): A 16e-6, B 64e-6, C 256e-6, D 1024e-6,
//! E 4096e-6, F 16384e-6, G 65536e-6, H 262144e-6. The profile is synthesised as a sum of `N`
//! harmonics on log-spaced spatial-frequency bands `[n_i, n_i+1]` with amplitudes
//! `sqrt(2 G_d(n̄_i) Δn_i)` and seeded random phases (ChaCha8, so a seed gives the same road on
//! every machine); at speed `V` (m/s) the temporal frequency is `f = n V`.

use super::HarmonicSum;
use crate::model::Road;
use rand_chacha::rand_core::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use std::f64::consts::TAU;

/// Reference spatial frequency `n_0` (cycles/m).
pub const N0: f64 = 0.1;

/// ISO 8608 road class.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum RoadClass {
    /// Very good.
    A,
    /// Good.
    B,
    /// Average.
    C,
    /// Poor.
    D,
    /// Very poor.
    E,
    /// F.
    F,
    /// G.
    G,
    /// H.
    H,
}

impl RoadClass {
    /// Parses "A".."H".
    pub fn from_letter(s: &str) -> Option<Self> {
        Some(match s {
            "A" => Self::A,
            "B" => Self::B,
            "C" => Self::C,
            "D" => Self::D,
            "E" => Self::E,
            "F" => Self::F,
            "G" => Self::G,
            "H" => Self::H,
            _ => return None,
        })
    }

    /// Index 0 (A) to 7 (H).
    pub fn index(self) -> u32 {
        self as u32
    }

    /// `G_d(n_0)` (m³): geometric mean of the class.
    pub fn gd_n0(self) -> f64 {
        16.0e-6 * 4f64.powi(self.index() as i32)
    }
}

/// A synthesised random road.
#[derive(Debug, Clone, PartialEq)]
pub struct RandomRoad {
    /// Vehicle speed (m/s).
    pub speed: f64,
    sum: HarmonicSum,
}

impl RandomRoad {
    /// Synthesises a road of `class` at `speed` (m/s) from `harmonics` bands between spatial
    /// frequencies `n_min` and `n_max` (cycles/m), phases from `seed`.
    pub fn new(
        class: RoadClass,
        speed: f64,
        n_min: f64,
        n_max: f64,
        harmonics: usize,
        seed: u64,
    ) -> Self {
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        let ratio = (n_max / n_min).powf(1.0 / harmonics as f64);
        let gd0 = class.gd_n0();
        let mut amplitudes = Vec::with_capacity(harmonics);
        let mut omegas = Vec::with_capacity(harmonics);
        let mut phases = Vec::with_capacity(harmonics);
        for i in 0..harmonics {
            let lo = n_min * ratio.powi(i as i32);
            let hi = lo * ratio;
            let n = (lo * hi).sqrt();
            let gd = gd0 * (n / N0).powi(-2);
            amplitudes.push((2.0 * gd * (hi - lo)).sqrt());
            omegas.push(TAU * n * speed);
            let u = (rng.next_u64() >> 11) as f64 * (1.0 / (1u64 << 53) as f64);
            phases.push(TAU * u);
        }
        Self {
            speed,
            sum: HarmonicSum::new(amplitudes, omegas, phases),
        }
    }

    /// Displacement (m) and velocity (m/s) at `t` (s).
    #[inline]
    pub fn eval(&self, t: f64) -> Road<f64> {
        self.sum.eval(t)
    }

    /// Tabulates the road at `n · spacing` for `n = 0..count` (s) ([`HarmonicSum::tabulate`]).
    pub fn tabulate(&self, spacing: f64, count: usize) -> super::SampledRoad {
        self.sum.tabulate(spacing, count)
    }

    /// The road as a sum of sines.
    pub fn harmonics(&self) -> &HarmonicSum {
        &self.sum
    }

    /// The harmonics: amplitudes `A_i` (m), angular frequencies `ω_i` (rad/s) and phases
    /// `φ_i` (rad) of `z = Σ A_i sin(ω_i t + φ_i)` (for engines that synthesise the road themselves).
    pub fn components(&self) -> (&[f64], &[f64], &[f64]) {
        self.sum.components()
    }

    /// Variance of the displacement (m²): `Σ A_i² / 2`.
    pub fn variance(&self) -> f64 {
        self.sum.variance()
    }

    /// Highest temporal frequency (Hz).
    pub fn max_frequency(&self) -> f64 {
        self.sum.max_frequency()
    }

    /// Sum of the harmonic amplitudes (m).
    pub fn max_amplitude(&self) -> f64 {
        self.sum.max_amplitude()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn variance_matches_the_psd_integral() {
        // ∫ G_d(n0) (n/n0)^-2 dn from a to b = G_d(n0) n0² (1/a - 1/b)
        let r = RandomRoad::new(RoadClass::C, 20.0, 0.011, 2.83, 400, 7);
        let want = RoadClass::C.gd_n0() * N0 * N0 * (1.0 / 0.011 - 1.0 / 2.83);
        assert!(
            (r.variance() - want).abs() / want < 2e-3,
            "{} vs {want}",
            r.variance()
        );
        let again = RandomRoad::new(RoadClass::C, 20.0, 0.011, 2.83, 400, 7);
        assert_eq!(r.eval(3.21), again.eval(3.21));
        let table = r.tabulate(1.25e-4, 50_000);
        for &n in &[0usize, 1, 255, 256, 1000, 49_999] {
            let want = r.eval(n as f64 * 1.25e-4);
            assert!((table.z[n] - want.z).abs() < 1e-12, "z at {n}");
            assert!((table.v[n] - want.v).abs() < 1e-10, "v at {n}");
            assert_eq!(table.eval(n as f64 * 1.25e-4).z, table.z[n]);
        }
        let other = RandomRoad::new(RoadClass::C, 20.0, 0.011, 2.83, 400, 8);
        assert_ne!(r.eval(3.21), other.eval(3.21));
    }
}
