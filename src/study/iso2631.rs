//! ISO 2631-1 frequency weighting `W_k` (vertical whole-body vibration, seated, standing or
//! recumbent; comfort and health), as ISO 2631-1:1997 Annex A and ISO 8041 define it.
//!
//! # Analog definition (`s = jω`, `ω_i = 2π f_i`)
//!
//! ```text
//! band limiting    H_h(s) = s² / (s² + ω1 s / Q1 + ω1²)                    f1 = 0.4 Hz, Q1 = 1/√2
//!                  H_l(s) = ω2² / (s² + ω2 s / Q2 + ω2²)                   f2 = 100 Hz, Q2 = 1/√2
//! a-v transition   H_t(s) = (1 + s/ω3) / (1 + s/(Q4 ω4) + s²/ω4²)          f3 = f4 = 12.5 Hz, Q4 = 0.63
//! upward step      H_s(s) = (1 + s/(Q5 ω5) + s²/ω5²) / (1 + s/(Q6 ω6) + s²/ω6²) · (ω5/ω6)²
//!                                                 f5 = 2.37 Hz, Q5 = 0.91, f6 = 3.35 Hz, Q6 = 0.91
//! W_k(s) = H_h H_l H_t H_s                        (gain K = 1)
//! ```
//!
//! (`|W_k|` is 0.482 at 1 Hz, 1.054 at 6.3 Hz: the standard's Table 3 at the nominal
//! one-third-octave frequencies, reproduced to 0.3 %.)
//!
//! # Digital filter
//!
//! [`WkFilter`] is the cascade of the four sections, each mapped to a biquad by the bilinear
//! transform `s = K (1 - z⁻¹)/(1 + z⁻¹)` **prewarped** at the section's own frequency
//! (`K = ω0 / tan(ω0 / (2 fs))` with `ω0` = ω1, ω2, ω4 and √(ω5 ω6)), so each corner is exact
//! at any sample rate; it runs sample by sample in transposed direct form II, so filtering a
//! stream needs eight numbers of state whatever its duration. Keep `fs` at or above ~5× the
//! highest frequency of interest (at 500 Hz the gain stays within 1 % of `|W_k|` to 30 Hz).
//!
//! # Weighted RMS
//!
//! `a_w = sqrt(∫ |W_k(f)|² G_aa(f) df)` from a one-sided acceleration PSD `G_aa`
//! ((m/s²)²/Hz), the frequency-domain form of the weighted r.m.s. (ISO 2631-1 §6.4.2 / its
//! one-third-octave summation in the limit of narrow bands): [`weighted_rms_from_psd`].

use std::f64::consts::{PI, SQRT_2, TAU};

/// Parameters of the `W_k` weighting (Hz and quality factors).
pub mod wk {
    /// High-pass corner (Hz).
    pub const F1: f64 = 0.4;
    /// Low-pass corner (Hz).
    pub const F2: f64 = 100.0;
    /// a-v transition zero (Hz).
    pub const F3: f64 = 12.5;
    /// a-v transition pole (Hz).
    pub const F4: f64 = 12.5;
    /// a-v transition quality factor.
    pub const Q4: f64 = 0.63;
    /// Upward step zero (Hz).
    pub const F5: f64 = 2.37;
    /// Upward step zero quality factor.
    pub const Q5: f64 = 0.91;
    /// Upward step pole (Hz).
    pub const F6: f64 = 3.35;
    /// Upward step pole quality factor.
    pub const Q6: f64 = 0.91;
}

/// Complex number used here.
pub type C64 = nalgebra::Complex<f64>;

/// A second-order analog section `(b2 s² + b1 s + b0) / (a2 s² + a1 s + a0)` and its prewarp
/// frequency (rad/s).
#[derive(Debug, Clone, Copy, PartialEq)]
struct Analog {
    b: [f64; 3],
    a: [f64; 3],
    w0: f64,
}

impl Analog {
    fn eval(&self, s: C64) -> C64 {
        (s * s * self.b[2] + s * self.b[1] + self.b[0])
            / (s * s * self.a[2] + s * self.a[1] + self.a[0])
    }
}

fn sections() -> [Analog; 4] {
    use wk::*;
    let w = |f: f64| TAU * f;
    let (w1, w2, w3, w4, w5, w6) = (w(F1), w(F2), w(F3), w(F4), w(F5), w(F6));
    let q12 = 1.0 / SQRT_2;
    [
        Analog {
            b: [0.0, 0.0, 1.0],
            a: [w1 * w1, w1 / q12, 1.0],
            w0: w1,
        },
        Analog {
            b: [w2 * w2, 0.0, 0.0],
            a: [w2 * w2, w2 / q12, 1.0],
            w0: w2,
        },
        Analog {
            b: [1.0, 1.0 / w3, 0.0],
            a: [1.0, 1.0 / (Q4 * w4), 1.0 / (w4 * w4)],
            w0: w4,
        },
        Analog {
            b: [
                (w5 / w6).powi(2),
                (w5 / w6).powi(2) / (Q5 * w5),
                (w5 / w6).powi(2) / (w5 * w5),
            ],
            a: [1.0, 1.0 / (Q6 * w6), 1.0 / (w6 * w6)],
            w0: (w5 * w6).sqrt(),
        },
    ]
}

/// `W_k(j 2π f)` of the analog definition (1).
pub fn wk_response(f: f64) -> C64 {
    let s = C64::new(0.0, TAU * f);
    sections()
        .iter()
        .fold(C64::new(1.0, 0.0), |acc, sec| acc * sec.eval(s))
}

/// `|W_k(f)|` (1) at frequency `f` (Hz).
pub fn wk_gain(f: f64) -> f64 {
    wk_response(f).norm()
}

/// One biquad `y = (b0 + b1 z⁻¹ + b2 z⁻²)/(1 + a1 z⁻¹ + a2 z⁻²) x`, transposed direct form II.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Biquad {
    /// Numerator `b0, b1, b2`.
    pub b: [f64; 3],
    /// Denominator `a1, a2` (`a0 = 1`).
    pub a: [f64; 2],
    s1: f64,
    s2: f64,
}

impl Biquad {
    fn bilinear(sec: &Analog, fs: f64) -> Self {
        let k = sec.w0 / (sec.w0 / (2.0 * fs)).tan();
        let k2 = k * k;
        let [b0, b1, b2] = sec.b;
        let [a0, a1, a2] = sec.a;
        let d0 = a2 * k2 + a1 * k + a0;
        Self {
            b: [
                (b2 * k2 + b1 * k + b0) / d0,
                (2.0 * b0 - 2.0 * b2 * k2) / d0,
                (b2 * k2 - b1 * k + b0) / d0,
            ],
            a: [
                (2.0 * a0 - 2.0 * a2 * k2) / d0,
                (a2 * k2 - a1 * k + a0) / d0,
            ],
            s1: 0.0,
            s2: 0.0,
        }
    }

    /// Filters one sample.
    #[inline]
    pub fn process(&mut self, x: f64) -> f64 {
        let y = self.b[0] * x + self.s1;
        self.s1 = self.b[1] * x - self.a[0] * y + self.s2;
        self.s2 = self.b[2] * x - self.a[1] * y;
        y
    }

    fn response(&self, z1: C64) -> C64 {
        (z1 * z1 * self.b[2] + z1 * self.b[1] + self.b[0])
            / (z1 * z1 * self.a[1] + z1 * self.a[0] + 1.0)
    }
}

/// The `W_k` weighting as a streaming IIR filter at sample rate `fs` (Hz).
#[derive(Debug, Clone, PartialEq)]
pub struct WkFilter {
    /// Sample rate (Hz).
    pub fs: f64,
    /// The four sections: high pass, low pass, a-v transition, upward step.
    pub sections: [Biquad; 4],
}

impl WkFilter {
    /// The filter at `fs` (Hz); `None` unless `fs` exceeds twice the 100 Hz band limit.
    pub fn new(fs: f64) -> Option<Self> {
        if !(fs > 2.0 * wk::F2 && fs.is_finite()) {
            return None;
        }
        let s = sections();
        Some(Self {
            fs,
            sections: [
                Biquad::bilinear(&s[0], fs),
                Biquad::bilinear(&s[1], fs),
                Biquad::bilinear(&s[2], fs),
                Biquad::bilinear(&s[3], fs),
            ],
        })
    }

    /// Filters one acceleration sample (m/s²) into a weighted one (m/s²).
    #[inline]
    pub fn process(&mut self, x: f64) -> f64 {
        self.sections.iter_mut().fold(x, |v, s| s.process(v))
    }

    /// Zeroes the state.
    pub fn reset(&mut self) {
        for s in &mut self.sections {
            s.s1 = 0.0;
            s.s2 = 0.0;
        }
    }

    /// Gain of the digital filter at `f` (Hz).
    pub fn gain(&self, f: f64) -> f64 {
        let z1 = C64::from_polar(1.0, -2.0 * PI * f / self.fs);
        self.sections
            .iter()
            .fold(C64::new(1.0, 0.0), |acc, s| acc * s.response(z1))
            .norm()
    }
}

/// Weighted RMS of a stream: the running `sqrt(mean(a_w²))` of the filtered samples after the
/// first `skip` (the filter's start-up).
#[derive(Debug, Clone)]
pub struct WeightedRms {
    filter: WkFilter,
    skip: usize,
    seen: usize,
    sum_sq: f64,
    count: usize,
}

impl WeightedRms {
    /// At `fs` (Hz), ignoring the first `skip` samples in the mean.
    pub fn new(fs: f64, skip: usize) -> Option<Self> {
        Some(Self {
            filter: WkFilter::new(fs)?,
            skip,
            seen: 0,
            sum_sq: 0.0,
            count: 0,
        })
    }

    /// Takes one sample (m/s²).
    pub fn push(&mut self, x: f64) {
        let y = self.filter.process(x);
        self.seen += 1;
        if self.seen > self.skip {
            self.sum_sq += y * y;
            self.count += 1;
        }
    }

    /// The weighted RMS so far (m/s²); NaN before any counted sample.
    pub fn rms(&self) -> f64 {
        if self.count == 0 {
            f64::NAN
        } else {
            (self.sum_sq / self.count as f64).sqrt()
        }
    }
}

/// `sqrt(Σ_j w(f_j)² G(f_j) Δf)`: the RMS of a signal with one-sided PSD `psd` (unit²/Hz) on
/// the uniform grid `freqs` (Hz, spacing Δf), weighted by `weight` (1); bins with a non-finite
/// or negative PSD count as zero.
pub fn weighted_rms_from_psd(freqs: &[f64], psd: &[f64], weight: impl Fn(f64) -> f64) -> f64 {
    if freqs.len() < 2 {
        return f64::NAN;
    }
    let df = freqs[1] - freqs[0];
    let s: f64 = freqs
        .iter()
        .zip(psd)
        .filter(|(_, &p)| p.is_finite() && p >= 0.0)
        .map(|(&f, &p)| weight(f).powi(2) * p)
        .sum();
    (s * df).sqrt()
}
