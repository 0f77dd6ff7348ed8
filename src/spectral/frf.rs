//! Frequency response function estimators from Welch spectra.
//!
//! For an input `x` (units `u_x`) and an output `y` (units `u_y`):
//!
//! ```text
//! H1 = Pxy / Pxx            (MATLAB tfestimate 'H1', the usual scipy recipe)
//! H2 = Pyy / Pyx,  Pyx = conj(Pxy)
//! C  = |Pxy|² / (Pxx Pyy)   (scipy.signal.coherence, MATLAB mscohere)
//! ```
//!
//! with `Pxy = E[conj(X) Y]`. `H1` and `H2` are in `u_y/u_x`; `C` is
//! dimensionless in `[0, 1]`. `H1` is unbiased by noise on `y`, `H2` by noise
//! on `x`; `H1 ≤ |H| ≤ H2` in magnitude and `|H1| / |H2| = C`.
//!
//! Bins where a denominator is exactly zero give IEEE infinities/NaN; with
//! constant or linear detrending, `Pxx` at DC is only rounding noise and `H`
//! there is meaningless.

use rustfft::num_complex::Complex64;

use super::error::SpectralError;
use super::welch::{cross_spectra, WelchOptions};

/// `H1[k] = Pxy[k] / Pxx[k]` (u_y/u_x).
pub fn h1(pxx: &[f64], pxy: &[Complex64]) -> Vec<Complex64> {
    pxx.iter().zip(pxy).map(|(p, c)| c / p).collect()
}

/// `H2[k] = Pyy[k] / conj(Pxy[k])` (u_y/u_x).
pub fn h2(pyy: &[f64], pxy: &[Complex64]) -> Vec<Complex64> {
    pyy.iter()
        .zip(pxy)
        .map(|(p, c)| Complex64::new(*p, 0.0) / c.conj())
        .collect()
}

/// Magnitude-squared coherence `|Pxy|² / Pxx / Pyy` (dimensionless), as
/// `scipy.signal.coherence` computes it.
pub fn coherence_from_spectra(pxx: &[f64], pyy: &[f64], pxy: &[Complex64]) -> Vec<f64> {
    pxx.iter()
        .zip(pyy)
        .zip(pxy)
        .map(|((a, b), c)| c.norm_sqr() / a / b)
        .collect()
}

/// Gain `|H|` (u_y/u_x).
pub fn gain(h: &[Complex64]) -> Vec<f64> {
    h.iter().map(|v| v.norm()).collect()
}

/// Gain in decibels, `20 log10 |H|` (dB re 1 u_y/u_x).
pub fn gain_db(h: &[Complex64]) -> Vec<f64> {
    h.iter().map(|v| 20.0 * v.norm().log10()).collect()
}

/// Phase `arg H` (rad) in `(-π, π]`.
pub fn phase(h: &[Complex64]) -> Vec<f64> {
    h.iter().map(|v| v.im.atan2(v.re)).collect()
}

/// Phase unwrapped along frequency (rad), as `numpy.unwrap`: jumps larger
/// than `π` between consecutive bins are removed by adding multiples of `2π`.
pub fn unwrap_phase(phase: &[f64]) -> Vec<f64> {
    let tau = std::f64::consts::TAU;
    let pi = std::f64::consts::PI;
    let mut out = Vec::with_capacity(phase.len());
    let mut offset = 0.0;
    for (i, &p) in phase.iter().enumerate() {
        if i > 0 {
            let d = p - phase[i - 1];
            // numpy: ddmod = mod(d + pi, 2pi) - pi, with ddmod = pi where
            // ddmod == -pi and d > 0.
            let mut dd = (d + pi).rem_euclid(tau) - pi;
            if dd == -pi && d > 0.0 {
                dd = pi;
            }
            if d.abs() >= pi {
                offset += dd - d;
            }
        }
        out.push(p + offset);
    }
    out
}

/// A frequency response estimate of one output relative to the input.
#[derive(Debug, Clone, PartialEq)]
pub struct Frf {
    /// Bin frequencies (Hz).
    pub freqs: Vec<f64>,
    /// `H1 = Pxy/Pxx` (u_y/u_x).
    pub h1: Vec<Complex64>,
    /// `H2 = Pyy/conj(Pxy)` (u_y/u_x).
    pub h2: Vec<Complex64>,
    /// Magnitude-squared coherence (dimensionless).
    pub coherence: Vec<f64>,
    /// Number of segments averaged.
    pub n_segments: usize,
}

impl Frf {
    /// Gain of `H1` (u_y/u_x).
    pub fn gain(&self) -> Vec<f64> {
        gain(&self.h1)
    }
    /// Phase of `H1` (rad, wrapped to `(-π, π]`).
    pub fn phase(&self) -> Vec<f64> {
        phase(&self.h1)
    }
}

impl super::welch::CrossSpectra {
    /// `H1`, `H2` and coherence of every output.
    pub fn frfs(&self) -> Vec<Frf> {
        (0..self.n_outputs())
            .map(|k| Frf {
                freqs: self.freqs.clone(),
                h1: h1(&self.pxx, &self.pxy[k]),
                h2: h2(&self.pyy[k], &self.pxy[k]),
                coherence: coherence_from_spectra(&self.pxx, &self.pyy[k], &self.pxy[k]),
                n_segments: self.n_segments,
            })
            .collect()
    }
}

/// FRFs of every output `ys[k]` relative to `x`, in one pass over the data.
pub fn estimate_frfs<Y: AsRef<[f64]>>(
    x: &[f64],
    ys: &[Y],
    opts: &WelchOptions,
) -> Result<Vec<Frf>, SpectralError> {
    Ok(cross_spectra(x, ys, opts)?.frfs())
}

/// FRF of `y` relative to `x`.
pub fn estimate_frf(x: &[f64], y: &[f64], opts: &WelchOptions) -> Result<Frf, SpectralError> {
    let mut v = estimate_frfs(x, &[y], opts)?;
    // One output in, one FRF out.
    Ok(v.swap_remove(0))
}

/// MATLAB-compatible `tfestimate(x, y, [], [], [], fs)`: the H1 estimate with
/// [`WelchOptions::tfestimate`] (symmetric Hamming, `⌊N/4.5⌋`-sample
/// segments, 50 % overlap, `nfft = max(256, nextpow2)`, no detrend).
/// `fs` in Hz.
pub fn tfestimate(x: &[f64], y: &[f64], fs: f64) -> Result<Frf, SpectralError> {
    let opts = WelchOptions::tfestimate(fs, x.len())?;
    estimate_frf(x, y, &opts)
}

/// Magnitude-squared coherence of `x` and `y` with its frequencies,
/// as `scipy.signal.coherence(x, y, …)`. Returns `(freqs (Hz), Cxy)`.
pub fn coherence(
    x: &[f64],
    y: &[f64],
    opts: &WelchOptions,
) -> Result<(Vec<f64>, Vec<f64>), SpectralError> {
    let r = cross_spectra(x, &[y], opts)?;
    let c = coherence_from_spectra(&r.pxx, &r.pyy[0], &r.pxy[0]);
    Ok((r.freqs, c))
}
