//! First-harmonic (describing-function) estimation by streaming least squares.
//!
//! Over the measurement window every channel `y(t)` is fitted by
//!
//! ```text
//! y(t) ≈ c_0 + Σ_{k=1..K} (a_k cos kθ + b_k sin kθ),   θ = 2π f t
//! ```
//!
//! accumulating the Gram matrix `G = Σ φ φᵀ` of the basis `φ = [1, cos θ, sin θ, …]` (shared by all
//! channels) and the projections `Σ φ y` per channel. The fit is exact for any window length, so
//! a window that is not an integer number of periods (a fixed step count) leaks nothing between
//! the mean, the fundamental and the harmonics. The complex amplitude of harmonic `k` is
//! `Y_k = b_k + i a_k`, so that `y_k = Im(Y_k e^{ikθ})`: a sine input `A sin θ` has `Y_1 = A`,
//! and the FRF is `H = Y_1(response) / Y_1(road)`.

use super::Observer;
use crate::model::ResponseSample;
use nalgebra::{DMatrix, DVector};
/// Complex amplitude (channel unit).
pub type Complex64 = nalgebra::Complex<f64>;
use std::f64::consts::TAU;

/// Channels fitted: the road, then each response of [`crate::model::Response::ALL`].
pub const CHANNELS: usize = 9;

/// Streaming least-squares fit of harmonics `0..=K` at a known frequency.
#[derive(Debug, Clone)]
pub struct FirstHarmonic {
    /// Fundamental frequency `f` (Hz).
    pub frequency: f64,
    /// Highest harmonic `K`.
    pub harmonics: usize,
    /// Upper triangle (row-major, `n × n`, `n = 2K + 1`) of the Gram matrix `Σ φ φᵀ` over
    /// the basis `[1, cos θ, sin θ, cos 2θ, sin 2θ, …]`; another engine may fill it.
    pub gram: Vec<f64>,
    /// Projections `Σ φ_i y_c` per basis function `i` and channel `c` (road first).
    pub proj: Vec<[f64; CHANNELS]>,
    basis: Vec<f64>,
    /// Samples accumulated.
    pub count: u64,
}

/// The fitted complex amplitudes of one channel.
#[derive(Debug, Clone, PartialEq)]
pub struct HarmonicFit {
    /// Mean `c_0` (channel unit).
    pub mean: f64,
    /// `Y_k` for `k = 1..=K` (channel unit).
    pub harmonics: Vec<Complex64>,
}

impl HarmonicFit {
    /// Total harmonic distortion `sqrt(Σ_{k>=2} |Y_k|²) / |Y_1|` (1).
    pub fn thd(&self) -> f64 {
        let h1 = self.harmonics.first().map(|h| h.norm()).unwrap_or(f64::NAN);
        let rest: f64 = self.harmonics.iter().skip(1).map(|h| h.norm_sqr()).sum();
        rest.sqrt() / h1
    }
}

impl FirstHarmonic {
    /// A fit at `frequency` (Hz) with harmonics 1..=`harmonics` (at least 1).
    pub fn new(frequency: f64, harmonics: usize) -> Self {
        let k = harmonics.max(1);
        let n = 2 * k + 1;
        Self {
            frequency,
            harmonics: k,
            gram: vec![0.0; n * n],
            proj: vec![[0.0; CHANNELS]; n],
            basis: vec![0.0; n],
            count: 0,
        }
    }

    /// Samples taken.
    pub fn count(&self) -> u64 {
        self.count
    }

    /// Solves the normal equations: one fit per channel (road first), or `None` when the window
    /// is too short to separate the harmonics.
    pub fn solve(&self) -> Option<Vec<HarmonicFit>> {
        let n = 2 * self.harmonics + 1;
        if self.count < 2 * n as u64 {
            return None;
        }
        // Only the upper triangle is accumulated.
        let g = DMatrix::from_fn(n, n, |i, j| self.gram[i.min(j) * n + i.max(j)]);
        let chol = g.cholesky()?;
        let mut out = Vec::with_capacity(CHANNELS);
        for c in 0..CHANNELS {
            let rhs = DVector::from_iterator(n, self.proj.iter().map(|p| p[c]));
            let x = chol.solve(&rhs);
            out.push(HarmonicFit {
                mean: x[0],
                harmonics: (0..self.harmonics)
                    .map(|k| Complex64::new(x[2 + 2 * k], x[1 + 2 * k]))
                    .collect(),
            });
        }
        Some(out)
    }
}

impl Observer for FirstHarmonic {
    fn observe(&mut self, s: &ResponseSample) {
        let n = self.basis.len();
        let cycles = self.frequency * s.t;
        let (s1, c1) = (TAU * (cycles - cycles.floor())).sin_cos();
        self.basis[0] = 1.0;
        let (mut ck, mut sk) = (c1, s1);
        for k in 0..self.harmonics {
            self.basis[1 + 2 * k] = ck;
            self.basis[2 + 2 * k] = sk;
            // angle addition: (k+1)θ from kθ and θ
            let c = ck * c1 - sk * s1;
            sk = sk * c1 + ck * s1;
            ck = c;
        }
        for i in 0..n {
            let bi = self.basis[i];
            for j in i..n {
                self.gram[i * n + j] += bi * self.basis[j];
            }
            let p = &mut self.proj[i];
            p[0] += bi * s.road;
            for (c, &v) in s.values.iter().enumerate() {
                p[c + 1] += bi * v;
            }
        }
        self.count += 1;
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn recovers_harmonics_from_a_non_integer_window() {
        let f = 3.7;
        let mut h = FirstHarmonic::new(f, 3);
        for i in 0..1234 {
            let t = 10.0 + i as f64 * 1e-3;
            let th = TAU * f * t;
            let mut s = ResponseSample {
                t,
                road: 0.02 * th.sin(),
                ..Default::default()
            };
            s.values[0] = 0.5 + 0.03 * (th + 0.4).sin() + 0.001 * (3.0 * th).cos();
            h.observe(&s);
        }
        let fits = h.solve().unwrap();
        assert!((fits[0].harmonics[0] - Complex64::new(0.02, 0.0)).norm() < 1e-12);
        let y = &fits[1];
        assert!((y.mean - 0.5).abs() < 1e-12);
        let want = Complex64::from_polar(0.03, 0.4);
        assert!((y.harmonics[0] - want).norm() < 1e-12);
        assert!((y.harmonics[2] - Complex64::new(0.0, 0.001)).norm() < 1e-12);
        assert!((y.thd() - 0.001 / 0.03).abs() < 1e-9);
    }
}
