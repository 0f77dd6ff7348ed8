//! Per-segment detrending, as `scipy.signal.detrend`.
//!
//! The mean is taken in two passes and removed as two parts: `m₁ = Σx/N`, then
//! `m₂ = Σ(x - m₁)/N`, and `x - m₁ - m₂` (in that order). For a signal far
//! from zero (a static offset of 1e5 times the noise) `x - m₁` is exact and the
//! result is the exactly detrended segment to the rounding of the residual
//! itself (~1e-16 of its size), where one pass (`x - Σx/N`) is off by about
//! `√N ε |offset|` (1.2e-10 of the residual in the example) and scipy's
//! `x - mean(x)` by the rounding of the mean, `ε |offset|` (6e-12). The linear
//! detrend refines its line once on the residual in the same way.

use std::fmt;
use std::str::FromStr;

use super::error::SpectralError;

/// What is removed from each segment before it is windowed.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Detrend {
    /// Nothing (scipy `detrend=False`; MATLAB's `pwelch`/`tfestimate`).
    None,
    /// The mean, `x[n] - x̄` (scipy `'constant'`, its default).
    Constant,
    /// The least-squares straight line, `x[n] - (x̄ + b (n - n̄))` with
    /// `n̄ = (N-1)/2` and `b = Σ (n - n̄)(x[n] - x̄) / Σ (n - n̄)²`
    /// (scipy `'linear'`).
    Linear,
}

impl Detrend {
    /// The name used on the command line and in sweep files.
    pub fn name(self) -> &'static str {
        match self {
            Detrend::None => "none",
            Detrend::Constant => "constant",
            Detrend::Linear => "linear",
        }
    }

    /// The shortest segment (samples) this detrend leaves anything of: a
    /// constant removed from one sample, or a line through two, leaves zeros.
    pub fn min_segment(self) -> usize {
        match self {
            Detrend::None => 1,
            Detrend::Constant => 2,
            Detrend::Linear => 3,
        }
    }
}

impl fmt::Display for Detrend {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

impl FromStr for Detrend {
    type Err = SpectralError;
    fn from_str(s: &str) -> Result<Self, Self::Err> {
        match s {
            "none" => Ok(Detrend::None),
            "constant" => Ok(Detrend::Constant),
            "linear" => Ok(Detrend::Linear),
            _ => Err(SpectralError::UnknownName {
                what: "detrend",
                name: s.to_string(),
                known: "none, constant, linear",
            }),
        }
    }
}

/// The mean of `data` as two parts `(m₁, m₂)`: `m₁ = Σx/N`, `m₂ = Σ(x - m₁)/N`.
fn mean_parts(data: &[f64]) -> (f64, f64) {
    let n = data.len() as f64;
    let m1 = data.iter().sum::<f64>() / n;
    let m2 = data.iter().map(|v| v - m1).sum::<f64>() / n;
    (m1, m2)
}

/// Removes the least-squares line `m + b (i - tbar)` of `data` (already free of
/// its large mean): `(m, b)` from one pass.
fn remove_line(data: &mut [f64], tbar: f64, stt: f64) {
    let n = data.len() as f64;
    let mut s = 0.0;
    let mut sty = 0.0;
    for (i, &v) in data.iter().enumerate() {
        s += v;
        sty += (i as f64 - tbar) * v;
    }
    let mean = s / n;
    let slope = if stt > 0.0 { sty / stt } else { 0.0 };
    for (i, v) in data.iter_mut().enumerate() {
        *v -= mean + slope * (i as f64 - tbar);
    }
}

/// Remove the trend `kind` from `data` in place.
///
/// Units are those of `data`. A segment of one sample detrends to `0` for
/// [`Detrend::Constant`] and [`Detrend::Linear`] (two samples to `0` for
/// [`Detrend::Linear`]). See the module docs for the accuracy.
pub fn detrend_in_place(data: &mut [f64], kind: Detrend) {
    let n = data.len();
    if n == 0 {
        return;
    }
    match kind {
        Detrend::None => {}
        Detrend::Constant => {
            let (m1, m2) = mean_parts(data);
            data.iter_mut().for_each(|v| *v = (*v - m1) - m2);
        }
        Detrend::Linear => {
            let (m1, m2) = mean_parts(data);
            data.iter_mut().for_each(|v| *v = (*v - m1) - m2);
            let tbar = (n as f64 - 1.0) * 0.5;
            let stt: f64 = (0..n).map(|i| (i as f64 - tbar).powi(2)).sum();
            // The line of the mean-free data, then once more of what is left
            // (the first line's rounding when the trend is large).
            remove_line(data, tbar, stt);
            remove_line(data, tbar, stt);
        }
    }
}
