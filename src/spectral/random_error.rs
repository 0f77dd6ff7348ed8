//! Error bands of Welch H1 estimates (Bendat and Piersol, *Random Data*, 4th ed., sec. 9.2).
//!
//! The normalized random error of `|Ĥ1|` at a bin of coherence `γ²` from `n_d` independent
//! averages is
//!
//! ```text
//! ε[|Ĥ1|] = sqrt(1 - γ²) / (|γ| sqrt(2 n_d)).
//! ```
//!
//! Overlapping segments are not independent; Welch's equivalent number of averages of `K`
//! segments of window `w` hopped by `S` samples (Welch 1967; Percival and Walden, eq. 292b) is
//!
//! ```text
//! n_d = K / (1 + 2 Σ_{j=1}^{K-1} (1 - j/K) ρ²(j S)),   ρ(s) = Σ_n w_n w_{n+s} / Σ_n w_n²,
//! ```
//!
//! so 50 % overlapped Hann segments count 0.947 each (of 2K - 1 in the record of K disjoint
//! ones: 1.9 times the averages for the same data), and disjoint segments count 1 each.
//!
//! The resolution bias of a peak of half-power bandwidth `B_r = 2 ζ f_n` seen through a window
//! of effective bandwidth `B_e` (the window's equivalent noise bandwidth `ENBW · f_s / N`) is
//! `ε_b ≈ -(B_e / B_r)² / 3` (Bendat and Piersol, eq. 8.141): the estimate is low at the peak.

use super::WelchOptions;

/// Welch's equivalent number of independent averages (1) of `segments` segments under `o`.
pub fn effective_averages(o: &WelchOptions, segments: usize) -> f64 {
    if segments == 0 {
        return 0.0;
    }
    let w = o.window.values(o.nperseg);
    let norm: f64 = w.iter().map(|x| x * x).sum();
    let hop = o.hop().max(1);
    let k = segments as f64;
    let mut sum = 0.0;
    for j in 1..segments {
        let s = j * hop;
        if s >= w.len() {
            break;
        }
        let rho: f64 = (0..w.len() - s).map(|n| w[n] * w[n + s]).sum::<f64>() / norm;
        sum += (1.0 - j as f64 / k) * rho * rho;
    }
    k / (1.0 + 2.0 * sum)
}

/// Normalized random error of `|Ĥ1|` (1) at coherence `gamma2` (1) from `n_d` averages (1).
pub fn h1_random_error(gamma2: f64, n_d: f64) -> f64 {
    (1.0 - gamma2).max(0.0).sqrt() / (gamma2.sqrt() * (2.0 * n_d).sqrt())
}

/// Equivalent noise bandwidth of `o`'s window (Hz): `ENBW · f_s / N` with
/// `ENBW = N Σ w² / (Σ w)²` (1.5 bins for Hann, 1 for the rectangle).
pub fn window_bandwidth(o: &WelchOptions) -> f64 {
    let w = o.window.values(o.nperseg);
    let s1: f64 = w.iter().sum();
    let s2: f64 = w.iter().map(|x| x * x).sum();
    o.fs * s2 / (s1 * s1)
}

/// Resolution bias (1, negative: low) of the peak of a mode of natural frequency `f_n` (Hz) and
/// damping ratio `zeta` (1) under `o`: `-(B_e / B_r)² / 3`, `B_r = 2 ζ f_n`.
pub fn resolution_bias(o: &WelchOptions, f_n: f64, zeta: f64) -> f64 {
    let b = window_bandwidth(o) / (2.0 * zeta * f_n);
    -b * b / 3.0
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::spectral::{Symmetry, WindowKind};

    #[test]
    fn effective_averages_of_hann_and_boxcar() {
        let o = WelchOptions::scipy(100.0, 256);
        // 50 % overlapped Hann: ρ(N/2) = 1/6 for the periodic window, so each segment counts
        // 1 / (1 + 2 (1 - 1/K) / 36)
        let k = 39;
        let want = k as f64 / (1.0 + 2.0 * (1.0 - 1.0 / k as f64) / 36.0);
        assert!((effective_averages(&o, k) - want).abs() < 1e-9 * want);
        let b = o
            .clone()
            .with_window(WindowKind::Boxcar, Symmetry::Periodic)
            .with_noverlap(0);
        assert_eq!(effective_averages(&b, 7), 7.0);
        assert!((window_bandwidth(&o) - 1.5 * 100.0 / 256.0).abs() < 1e-12);
        assert!((h1_random_error(0.5, 8.0) - 0.25).abs() < 1e-15);
    }
}
