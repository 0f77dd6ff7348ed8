//! A road as a sum of sines, `z(t) = Σ_i A_i sin(ω_i t + φ_i)`, `ż(t) = Σ_i A_i ω_i cos(ω_i t + φ_i)`:
//! the representation shared by the ISO 8608 random road and the random-phase multisine, and
//! the one every engine synthesises itself (the CPU engines through [`HarmonicSum::tabulate`],
//! the GPU engine from [`HarmonicSum::components`] with fixed-point phase increments).
//!
//! Phases are taken from elapsed cycles reduced to `[0, 1)` before the `sin_cos`
//! (`θ_i = 2π frac(f_i t) + φ_i`), so nothing drifts over a long run.

use crate::model::Road;
use std::f64::consts::TAU;

/// A sum of sines.
#[derive(Debug, Clone, PartialEq)]
pub struct HarmonicSum {
    /// Amplitudes `A_i` (m).
    amplitudes: Vec<f64>,
    /// Angular frequencies `ω_i` (rad/s).
    omegas: Vec<f64>,
    /// Phases `φ_i` (rad).
    phases: Vec<f64>,
}

impl HarmonicSum {
    /// A sum from amplitudes (m), angular frequencies (rad/s) and phases (rad), one per sine.
    ///
    /// # Panics
    /// When the three lengths differ (a programming error).
    pub fn new(amplitudes: Vec<f64>, omegas: Vec<f64>, phases: Vec<f64>) -> Self {
        assert!(amplitudes.len() == omegas.len() && omegas.len() == phases.len());
        Self {
            amplitudes,
            omegas,
            phases,
        }
    }

    /// Displacement (m) and velocity (m/s) at `t` (s).
    #[inline]
    pub fn eval(&self, t: f64) -> Road<f64> {
        let mut r = Road { z: 0.0, v: 0.0 };
        for i in 0..self.amplitudes.len() {
            let cycles = self.omegas[i] * t / TAU;
            let (s, c) = (TAU * (cycles - cycles.floor()) + self.phases[i]).sin_cos();
            r.z += self.amplitudes[i] * s;
            r.v += self.amplitudes[i] * self.omegas[i] * c;
        }
        r
    }

    /// Tabulates the sum at `n · spacing` for `n = 0..count` (s). Each sine's phasor is
    /// advanced by an exact rotation and re-anchored with a direct `sin_cos` every 256 samples,
    /// so the table equals [`HarmonicSum::eval`] to about 1e-14 of the amplitude.
    pub fn tabulate(&self, spacing: f64, count: usize) -> super::SampledRoad {
        use rayon::prelude::*;
        const BLOCK: usize = 256;
        let mut z = vec![0.0; count];
        let mut v = vec![0.0; count];
        z.par_chunks_mut(BLOCK)
            .zip(v.par_chunks_mut(BLOCK))
            .enumerate()
            .for_each(|(b, (zc, vc))| {
                let n0 = b * BLOCK;
                for i in 0..self.amplitudes.len() {
                    let (a, w) = (self.amplitudes[i], self.omegas[i]);
                    let t0 = n0 as f64 * spacing;
                    let cycles = w * t0 / TAU;
                    let (mut s, mut c) =
                        (TAU * (cycles - cycles.floor()) + self.phases[i]).sin_cos();
                    let (ds, dc) = (w * spacing).sin_cos();
                    for k in 0..zc.len() {
                        zc[k] += a * s;
                        vc[k] += a * w * c;
                        let s2 = s * dc + c * ds;
                        c = c * dc - s * ds;
                        s = s2;
                    }
                }
            });
        super::SampledRoad {
            spacing,
            z,
            v,
            max_frequency: self.max_frequency(),
            max_amplitude: self.max_amplitude(),
        }
    }

    /// Amplitudes `A_i` (m), angular frequencies `ω_i` (rad/s) and phases `φ_i` (rad) of
    /// `z = Σ A_i sin(ω_i t + φ_i)` (for engines that synthesise the road themselves).
    pub fn components(&self) -> (&[f64], &[f64], &[f64]) {
        (&self.amplitudes, &self.omegas, &self.phases)
    }

    /// Number of sines.
    pub fn len(&self) -> usize {
        self.amplitudes.len()
    }

    /// True without sines.
    pub fn is_empty(&self) -> bool {
        self.amplitudes.is_empty()
    }

    /// Variance of the displacement (m²): `Σ A_i² / 2`.
    pub fn variance(&self) -> f64 {
        self.amplitudes.iter().map(|a| 0.5 * a * a).sum()
    }

    /// Highest frequency (Hz).
    pub fn max_frequency(&self) -> f64 {
        self.omegas.iter().fold(0.0, |a, &w| a.max(w / TAU))
    }

    /// Sum of the amplitudes (m): a bound on `|z|`.
    pub fn max_amplitude(&self) -> f64 {
        self.amplitudes.iter().sum()
    }
}
