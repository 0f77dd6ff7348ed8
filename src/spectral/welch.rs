//! Welch power and cross spectral densities, with `scipy.signal.welch` /
//! `scipy.signal.csd` semantics.
//!
//! # Definition
//!
//! The signal (length `N`, sample rate `fs` in Hz) is cut into
//! `K = ⌊(N - noverlap) / hop⌋` segments of `nperseg` samples that start every
//! `hop = nperseg - noverlap` samples (trailing samples that do not fill a
//! segment are ignored). Each segment `s` of `x` is detrended, multiplied by
//! the window `w`, zero-padded to `nfft` and transformed,
//!
//! ```text
//! X_s[k] = Σ_{n=0}^{nperseg-1} w[n] x_s[n] e^{-2πi k n / nfft}
//! ```
//!
//! and the cross periodogram is `P_s[k] = c · conj(X_s[k]) · Y_s[k]` with
//!
//! ```text
//! c = 1 / (fs Σ w²)     scaling = density   (units²/Hz: x in V, y in m → V·m/Hz)
//! c = 1 / (Σ w)²        scaling = spectrum  (units²)
//! ```
//!
//! For a one-sided result, bins `0 ..= nfft/2` are kept and every bin except
//! DC and (for even `nfft`) Nyquist is doubled. The estimate is the mean of
//! `P_s` over segments, or their median divided by scipy's median bias
//! `1 + Σ_{i=1}^{⌊(K-1)/2⌋} (1/(2i+1) - 1/(2i))` (real and imaginary parts
//! taken separately for a cross spectrum, as scipy does).
//!
//! Note the conjugation: `csd(x, y) = E[conj(X) Y]`, the spectrum of `y`
//! relative to `x`, so that `H1 = Pxy / Pxx` is the transfer function from
//! `x` to `y`.
//!
//! # Differences from scipy
//!
//! * `nperseg > N` is an error ([`SpectralError::SegmentLongerThanSignal`]);
//!   scipy warns and shrinks `nperseg` to `N`.
//! * Channels of different lengths are an error; scipy zero-pads the shorter.
//! * NaN/infinite samples are an error with their index.

use std::sync::Arc;

use rustfft::num_complex::Complex64;
use rustfft::{Fft, FftPlanner};

use super::detrend::{detrend_in_place, Detrend};
use super::error::SpectralError;
use super::window::{Symmetry, Window, WindowKind};

/// One-sided or two-sided spectrum.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Sides {
    /// Bins `0 ..= nfft/2` (`nfft/2 + 1` values), interior bins doubled
    /// (scipy `return_onesided=True`). Frequencies as `numpy.fft.rfftfreq`.
    OneSided,
    /// All `nfft` bins in FFT order `0, 1, …, -1` (scipy
    /// `return_onesided=False`). Frequencies as `numpy.fft.fftfreq`.
    TwoSided,
}

/// Scaling of the periodograms.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Scaling {
    /// Spectral density, `1/(fs Σw²)`: units²/Hz.
    Density,
    /// Power spectrum, `1/(Σw)²`: units² (a sinusoid of amplitude `A` in a
    /// bin reads `A²/2` one-sided).
    Spectrum,
}

/// How the segment periodograms are combined.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Average {
    /// Arithmetic mean (Welch's method proper).
    Mean,
    /// Median, divided by scipy's median bias (robust to transients).
    /// Batch estimates only.
    Median,
}

/// Options of a Welch estimate. All lengths are in samples.
///
/// Construct with [`WelchOptions::scipy`] (scipy's defaults for a given
/// `nperseg`), [`WelchOptions::from_resolution`] (the recommended default for
/// long simulated signals) or [`WelchOptions::tfestimate`] (MATLAB's
/// defaults), then adjust with the `with_*` methods or the public fields.
/// [`WelchOptions::validate`] checks them against a signal length.
#[derive(Debug, Clone, PartialEq)]
pub struct WelchOptions {
    /// Sample rate (Hz).
    pub fs: f64,
    /// Data window applied to each segment.
    pub window: Window,
    /// Segment length (samples), ≥ 1.
    pub nperseg: usize,
    /// Overlap of consecutive segments (samples), `< nperseg`.
    pub noverlap: usize,
    /// FFT length (samples), `≥ nperseg`; the segment is zero-padded.
    pub nfft: usize,
    /// Trend removed from each segment.
    pub detrend: Detrend,
    /// One- or two-sided output.
    pub sides: Sides,
    /// Density (units²/Hz) or spectrum (units²).
    pub scaling: Scaling,
    /// Mean or median over segments.
    pub average: Average,
}

impl WelchOptions {
    /// scipy's defaults for a given segment length: periodic Hann window,
    /// `noverlap = nperseg / 2`, `nfft = nperseg`, constant detrend,
    /// one-sided, density, mean.
    ///
    /// `fs` is the sample rate (Hz).
    pub fn scipy(fs: f64, nperseg: usize) -> Self {
        Self {
            fs,
            window: Window::HANN_PERIODIC,
            nperseg,
            noverlap: nperseg / 2,
            nfft: nperseg,
            detrend: Detrend::Constant,
            sides: Sides::OneSided,
            scaling: Scaling::Density,
            average: Average::Mean,
        }
    }

    /// The recommended default for long simulated signals, from a desired
    /// frequency resolution `df` (Hz) at sample rate `fs` (Hz).
    ///
    /// `nperseg = ⌈fs/df⌉` (exactly `fs/df` when that is an integer to within
    /// 1e-9), so the bin spacing `fs/nperseg` is `df` or just finer; periodic
    /// Hann window with 50 % overlap (for Hann this gives a flat overlap-add
    /// and nearly the lowest variance per sample), `nfft = nperseg` (no
    /// padding; rustfft handles any length), constant detrend (removes static
    /// offsets such as the static deflection), one-sided density, mean.
    ///
    /// The signal needs at least `nperseg` samples, i.e. a duration of
    /// `1/df` seconds; about `2·T·df` segments are averaged for a duration `T`.
    pub fn from_resolution(fs: f64, df: f64) -> Result<Self, SpectralError> {
        check_fs(fs)?;
        if !(df.is_finite() && df > 0.0) {
            return Err(SpectralError::InvalidResolution { df });
        }
        let ratio = fs / df;
        let nearest = ratio.round();
        let n = if (ratio - nearest).abs() <= 1e-9 * nearest.max(1.0) {
            nearest
        } else {
            ratio.ceil()
        };
        if !(n.is_finite() && n < (usize::MAX / 4) as f64) {
            return Err(SpectralError::InvalidResolution { df });
        }
        let nperseg = (n as usize).max(1);
        Ok(Self::scipy(fs, nperseg))
    }

    /// MATLAB `tfestimate(x, y, [], [], [], fs)` defaults for a signal of
    /// `n_samples` samples at `fs` (Hz).
    ///
    /// Reproduced: symmetric Hamming window of length
    /// `L = ⌊N / 4.5⌋` (computed exactly as `⌊2N/9⌋`), `noverlap = ⌊L/2⌋`,
    /// `nfft = max(256, 2^⌈log2 L⌉)`, no detrending, one-sided, density
    /// scaling, mean averaging; the segment count
    /// `⌊(N - noverlap)/(L - noverlap)⌋` is MATLAB's formula too (8 for most
    /// `N`), and with [`super::frf::h1`] the estimate is MATLAB's
    /// `Txy = Pyx ./ Pxx`. Checked against the documented formulas, not
    /// against MATLAB itself.
    ///
    /// Errors with [`SpectralError::SignalTooShortForPreset`] when `L` would
    /// be 0 (`N < 5`).
    pub fn tfestimate(fs: f64, n_samples: usize) -> Result<Self, SpectralError> {
        check_fs(fs)?;
        let l = n_samples.saturating_mul(2) / 9;
        if l == 0 {
            return Err(SpectralError::SignalTooShortForPreset {
                preset: "tfestimate",
                min: 5,
                len: n_samples,
            });
        }
        Ok(Self {
            fs,
            window: Window::HAMMING_SYMMETRIC,
            nperseg: l,
            noverlap: l / 2,
            nfft: l.next_power_of_two().max(256),
            detrend: Detrend::None,
            sides: Sides::OneSided,
            scaling: Scaling::Density,
            average: Average::Mean,
        })
    }

    /// With another window.
    pub fn with_window(mut self, kind: WindowKind, symmetry: Symmetry) -> Self {
        self.window = Window::new(kind, symmetry);
        self
    }
    /// With another overlap (samples).
    pub fn with_noverlap(mut self, noverlap: usize) -> Self {
        self.noverlap = noverlap;
        self
    }
    /// With an overlap given as a fraction of `nperseg` in `[0, 1)`,
    /// `noverlap = ⌊fraction · nperseg⌋` of the decimal product: a product
    /// within 1e-9 (relative) of an integer is that integer, so that
    /// `0.57 · 100 = 56.99999999999999` in floating point gives 57, not 56.
    pub fn with_overlap_fraction(mut self, fraction: f64) -> Result<Self, SpectralError> {
        if !(0.0..1.0).contains(&fraction) {
            return Err(SpectralError::InvalidOverlapFraction { fraction });
        }
        self.noverlap = overlap_samples(fraction, self.nperseg);
        Ok(self)
    }
    /// With another FFT length (samples, zero padding).
    pub fn with_nfft(mut self, nfft: usize) -> Self {
        self.nfft = nfft;
        self
    }
    /// With another detrend.
    pub fn with_detrend(mut self, detrend: Detrend) -> Self {
        self.detrend = detrend;
        self
    }
    /// One- or two-sided.
    pub fn with_sides(mut self, sides: Sides) -> Self {
        self.sides = sides;
        self
    }
    /// Density or spectrum.
    pub fn with_scaling(mut self, scaling: Scaling) -> Self {
        self.scaling = scaling;
        self
    }
    /// Mean or median.
    pub fn with_average(mut self, average: Average) -> Self {
        self.average = average;
        self
    }

    /// Check the options that do not depend on the signal length.
    pub fn validate_params(&self) -> Result<(), SpectralError> {
        check_fs(self.fs)?;
        if self.nperseg == 0 {
            return Err(SpectralError::ZeroSegmentLength);
        }
        if self.noverlap >= self.nperseg {
            return Err(SpectralError::OverlapTooLarge {
                noverlap: self.noverlap,
                nperseg: self.nperseg,
            });
        }
        if self.nfft < self.nperseg {
            return Err(SpectralError::NfftTooShort {
                nfft: self.nfft,
                nperseg: self.nperseg,
            });
        }
        Ok(())
    }

    /// Check the options for a signal of `len` samples (at least one segment).
    pub fn validate(&self, len: usize) -> Result<(), SpectralError> {
        self.validate_params()?;
        if self.nperseg > len {
            return Err(SpectralError::SegmentLongerThanSignal {
                nperseg: self.nperseg,
                len,
            });
        }
        Ok(())
    }

    /// Hop between segment starts, `nperseg - noverlap` (samples).
    pub fn hop(&self) -> usize {
        self.nperseg.saturating_sub(self.noverlap)
    }

    /// Number of segments in a signal of `len` samples,
    /// `⌊(len - noverlap)/hop⌋` (0 if `len < nperseg`).
    pub fn n_segments(&self, len: usize) -> usize {
        if len < self.nperseg || self.hop() == 0 {
            0
        } else {
            (len - self.noverlap) / self.hop()
        }
    }

    /// Number of output frequency bins: `nfft/2 + 1` one-sided, `nfft`
    /// two-sided.
    pub fn n_freqs(&self) -> usize {
        match self.sides {
            Sides::OneSided => self.nfft / 2 + 1,
            Sides::TwoSided => self.nfft,
        }
    }

    /// Bin spacing `fs / nfft` (Hz).
    pub fn bin_spacing(&self) -> f64 {
        self.fs / self.nfft as f64
    }

    /// Frequencies of the output bins (Hz), as `numpy.fft.rfftfreq(nfft,
    /// 1/fs)` one-sided and `numpy.fft.fftfreq(nfft, 1/fs)` two-sided.
    pub fn frequencies(&self) -> Vec<f64> {
        let n = self.nfft;
        let val = 1.0 / (n as f64 * (1.0 / self.fs));
        match self.sides {
            Sides::OneSided => (0..n / 2 + 1).map(|k| k as f64 * val).collect(),
            Sides::TwoSided => {
                let pos = (n.saturating_sub(1)) / 2 + 1;
                (0..n)
                    .map(|k| {
                        if k < pos {
                            k as f64 * val
                        } else {
                            -((n - k) as f64) * val
                        }
                    })
                    .collect()
            }
        }
    }

    /// The periodogram scale `c` (1/Hz for density, dimensionless for
    /// spectrum) for this window; see the module docs.
    pub fn scale(&self) -> f64 {
        let w = self.window.values(self.nperseg);
        scale_of(&w, self.fs, self.scaling)
    }
}

/// `⌊fraction · nperseg⌋`, with a product within 1e-9 (relative) of an
/// integer taken as that integer; at most `nperseg - 1`.
fn overlap_samples(fraction: f64, nperseg: usize) -> usize {
    let p = fraction * nperseg as f64;
    let nearest = p.round();
    let n = if (p - nearest).abs() <= 1e-9 * nearest.max(1.0) {
        nearest
    } else {
        p.floor()
    };
    (n as usize).min(nperseg.saturating_sub(1))
}

pub(crate) fn check_fs(fs: f64) -> Result<(), SpectralError> {
    if fs.is_finite() && fs > 0.0 {
        Ok(())
    } else {
        Err(SpectralError::InvalidSampleRate { fs })
    }
}

fn scale_of(w: &[f64], fs: f64, scaling: Scaling) -> f64 {
    match scaling {
        Scaling::Density => 1.0 / (fs * w.iter().map(|v| v * v).sum::<f64>()),
        Scaling::Spectrum => {
            let s: f64 = w.iter().sum();
            1.0 / (s * s)
        }
    }
}

/// scipy's `_median_bias(n)`: the ratio of the median to the mean of `n`
/// χ²₂-distributed periodogram values.
pub fn median_bias(n: usize) -> f64 {
    let m = n.saturating_sub(1) / 2;
    1.0 + (1..=m)
        .map(|i| {
            let ii2 = 2.0 * i as f64;
            1.0 / (ii2 + 1.0) - 1.0 / ii2
        })
        .sum::<f64>()
}

/// Median as numpy: the mean of the two middle values for an even count.
fn median(v: &mut [f64]) -> f64 {
    let n = v.len();
    let mid = n / 2;
    let (lower, m, _) = v.select_nth_unstable_by(mid, f64::total_cmp);
    let upper = *m;
    if n % 2 == 1 {
        upper
    } else {
        let lo = lower.iter().copied().fold(f64::NEG_INFINITY, f64::max);
        (lo + upper) / 2.0
    }
}

/// Power spectral density of one signal.
#[derive(Debug, Clone, PartialEq)]
pub struct Psd {
    /// Bin frequencies (Hz).
    pub freqs: Vec<f64>,
    /// `Pxx`, units²/Hz (density) or units² (spectrum).
    pub pxx: Vec<f64>,
}

/// Cross spectral density of two signals, `Pxy = E[conj(X) Y]`.
#[derive(Debug, Clone, PartialEq)]
pub struct Csd {
    /// Bin frequencies (Hz).
    pub freqs: Vec<f64>,
    /// `Pxy`, (units of x)·(units of y)/Hz (density) or ·(spectrum).
    pub pxy: Vec<Complex64>,
}

/// Auto and cross spectra of one input `x` and `K` outputs `y_k`.
#[derive(Debug, Clone, PartialEq)]
pub struct CrossSpectra {
    /// Bin frequencies (Hz).
    pub freqs: Vec<f64>,
    /// `Pxx` (units_x²/Hz or units_x²).
    pub pxx: Vec<f64>,
    /// `Pyy_k`, one vector per output (units_y²/Hz or units_y²).
    pub pyy: Vec<Vec<f64>>,
    /// `Pxy_k = E[conj(X) Y_k]`, one vector per output.
    pub pxy: Vec<Vec<Complex64>>,
    /// Number of segments averaged.
    pub n_segments: usize,
    /// The options used.
    pub options: WelchOptions,
}

impl CrossSpectra {
    /// Number of output channels.
    pub fn n_outputs(&self) -> usize {
        self.pyy.len()
    }

    fn check_index(&self, k: usize) -> Result<(), SpectralError> {
        if k < self.n_outputs() {
            Ok(())
        } else {
            Err(SpectralError::ChannelIndex {
                index: k,
                count: self.n_outputs(),
            })
        }
    }

    /// `H1_k = Pxy_k / Pxx` (units_y/units_x). See [`super::frf::h1`].
    pub fn h1(&self, k: usize) -> Result<Vec<Complex64>, SpectralError> {
        self.check_index(k)?;
        Ok(super::frf::h1(&self.pxx, &self.pxy[k]))
    }

    /// `H2_k = Pyy_k / conj(Pxy_k)` (units_y/units_x). See [`super::frf::h2`].
    pub fn h2(&self, k: usize) -> Result<Vec<Complex64>, SpectralError> {
        self.check_index(k)?;
        Ok(super::frf::h2(&self.pyy[k], &self.pxy[k]))
    }

    /// Magnitude-squared coherence `|Pxy_k|² / (Pxx Pyy_k)`, in `[0, 1]`.
    pub fn coherence(&self, k: usize) -> Result<Vec<f64>, SpectralError> {
        self.check_index(k)?;
        Ok(super::frf::coherence_from_spectra(
            &self.pxx,
            &self.pyy[k],
            &self.pxy[k],
        ))
    }
}

/// Windowing, detrending and FFT of one segment, with its plan and buffers.
///
/// For even `nfft` a real FFT is computed through a complex FFT of length
/// `nfft/2` (even/odd samples packed as real/imaginary parts, then
/// separated with twiddles); for odd `nfft` through a full complex FFT.
pub(crate) struct SegmentFft {
    nperseg: usize,
    nfft: usize,
    n_out: usize,
    detrend: Detrend,
    window: Vec<f64>,
    fft: Arc<dyn Fft<f64>>,
    packed: bool,
    twiddles: Vec<Complex64>,
    seg: Vec<f64>,
    buf: Vec<Complex64>,
    scratch: Vec<Complex64>,
}

impl SegmentFft {
    pub(crate) fn new(opts: &WelchOptions) -> Self {
        let nfft = opts.nfft;
        let packed = nfft.is_multiple_of(2) && nfft >= 2;
        let mut planner = FftPlanner::<f64>::new();
        let fft_len = if packed { nfft / 2 } else { nfft };
        let fft = planner.plan_fft_forward(fft_len);
        let twiddles = if packed {
            (0..nfft / 2)
                .map(|k| {
                    let ang = -std::f64::consts::TAU * k as f64 / nfft as f64;
                    let (s, c) = ang.sin_cos();
                    Complex64::new(c, s)
                })
                .collect()
        } else {
            Vec::new()
        };
        let scratch = vec![Complex64::new(0.0, 0.0); fft.get_inplace_scratch_len()];
        Self {
            nperseg: opts.nperseg,
            nfft,
            n_out: opts.n_freqs(),
            detrend: opts.detrend,
            window: opts.window.values(opts.nperseg),
            fft,
            packed,
            twiddles,
            seg: vec![0.0; opts.nperseg],
            buf: vec![Complex64::new(0.0, 0.0); fft_len],
            scratch,
        }
    }

    pub(crate) fn window(&self) -> &[f64] {
        &self.window
    }

    /// Unscaled spectrum of one segment (`segment.len() == nperseg`) into
    /// `out` (`n_out` bins, one- or two-sided order).
    pub(crate) fn transform(&mut self, segment: &[f64], out: &mut [Complex64]) {
        debug_assert_eq!(segment.len(), self.nperseg);
        debug_assert_eq!(out.len(), self.n_out);
        self.seg.copy_from_slice(segment);
        detrend_in_place(&mut self.seg, self.detrend);
        for (s, w) in self.seg.iter_mut().zip(&self.window) {
            *s *= w;
        }
        let nfft = self.nfft;
        if self.packed {
            let m = nfft / 2;
            let np = self.nperseg;
            let get = |i: usize| if i < np { self.seg[i] } else { 0.0 };
            for (n, b) in self.buf.iter_mut().enumerate() {
                *b = Complex64::new(get(2 * n), get(2 * n + 1));
            }
            self.fft
                .process_with_scratch(&mut self.buf, &mut self.scratch);
            let z0 = self.buf[0];
            out[0] = Complex64::new(z0.re + z0.im, 0.0);
            out[m] = Complex64::new(z0.re - z0.im, 0.0);
            let half_neg_i = Complex64::new(0.0, -0.5);
            // X[k] = E[k] + W^k O[k], E = (Z[k] + conj Z[m-k]) / 2,
            // O = (Z[k] - conj Z[m-k]) / 2i, W = exp(-2πi/nfft).
            for (k, o_k) in out.iter_mut().enumerate().take(m).skip(1) {
                let zk = self.buf[k];
                let zc = self.buf[m - k].conj();
                let e = (zk + zc) * 0.5;
                let o = (zk - zc) * half_neg_i;
                *o_k = e + self.twiddles[k] * o;
            }
            if self.n_out == nfft {
                // Two-sided: X[nfft - k] = conj X[k].
                let (lo, hi) = out.split_at_mut(m + 1);
                for (v, src) in hi.iter_mut().zip(lo[1..m].iter().rev()) {
                    *v = src.conj();
                }
            }
        } else {
            for (i, b) in self.buf.iter_mut().enumerate() {
                *b = Complex64::new(if i < self.nperseg { self.seg[i] } else { 0.0 }, 0.0);
            }
            self.fft
                .process_with_scratch(&mut self.buf, &mut self.scratch);
            out.copy_from_slice(&self.buf[..self.n_out]);
        }
    }
}

/// Accumulates segment periodograms of `x` and `K` outputs.
pub(crate) struct Accumulator {
    opts: WelchOptions,
    fft: SegmentFft,
    n_out: usize,
    xspec: Vec<Complex64>,
    yspec: Vec<Complex64>,
    n_segments: usize,
    // Mean: running sums. Median: every segment, laid out [segment][bin].
    pxx: Vec<f64>,
    pyy: Vec<Vec<f64>>,
    pxy: Vec<Vec<Complex64>>,
}

impl Accumulator {
    /// `opts` must have passed `validate_params`.
    pub(crate) fn new(opts: &WelchOptions, n_outputs: usize) -> Self {
        let fft = SegmentFft::new(opts);
        let n_out = opts.n_freqs();
        let zero = Complex64::new(0.0, 0.0);
        let (pxx, pyy, pxy) = match opts.average {
            Average::Mean => (
                vec![0.0; n_out],
                vec![vec![0.0; n_out]; n_outputs],
                vec![vec![zero; n_out]; n_outputs],
            ),
            Average::Median => (
                Vec::new(),
                vec![Vec::new(); n_outputs],
                vec![Vec::new(); n_outputs],
            ),
        };
        Self {
            opts: opts.clone(),
            fft,
            n_out,
            xspec: vec![zero; n_out],
            yspec: vec![zero; n_out],
            n_segments: 0,
            pxx,
            pyy,
            pxy,
        }
    }

    pub(crate) fn n_segments(&self) -> usize {
        self.n_segments
    }

    /// Add one segment of `x` and of each output (each `nperseg` samples).
    pub(crate) fn add_segment<Y: AsRef<[f64]>>(&mut self, x: &[f64], ys: &[Y]) {
        let n = self.n_out;
        self.fft.transform(x, &mut self.xspec);
        let mean = self.opts.average == Average::Mean;
        if mean {
            for (acc, v) in self.pxx.iter_mut().zip(&self.xspec) {
                *acc += v.norm_sqr();
            }
        } else {
            self.pxx.extend(self.xspec.iter().map(|v| v.norm_sqr()));
        }
        for (k, y) in ys.iter().enumerate() {
            self.fft.transform(y.as_ref(), &mut self.yspec);
            if mean {
                let pyy = &mut self.pyy[k];
                let pxy = &mut self.pxy[k];
                for j in 0..n {
                    let xv = self.xspec[j];
                    let yv = self.yspec[j];
                    pyy[j] += yv.norm_sqr();
                    pxy[j] += xv.conj() * yv;
                }
            } else {
                self.pyy[k].extend(self.yspec.iter().map(|v| v.norm_sqr()));
                let xs = &self.xspec;
                self.pxy[k].extend(xs.iter().zip(&self.yspec).map(|(xv, yv)| xv.conj() * yv));
            }
        }
        self.n_segments += 1;
    }

    /// Per-bin factor: scale, one-sided doubling.
    fn factors(&self) -> Vec<f64> {
        let c = scale_of(self.fft.window(), self.opts.fs, self.opts.scaling);
        let mut f = vec![c; self.n_out];
        if self.opts.sides == Sides::OneSided {
            let end = if self.opts.nfft.is_multiple_of(2) {
                self.n_out - 1
            } else {
                self.n_out
            };
            for v in f.iter_mut().take(end).skip(1) {
                *v *= 2.0;
            }
        }
        f
    }

    /// The estimate from the segments so far (`n_segments() > 0`).
    pub(crate) fn result(&self) -> CrossSpectra {
        let fac = self.factors();
        let n = self.n_out;
        let kseg = self.n_segments;
        let (pxx, pyy, pxy) = match self.opts.average {
            Average::Mean => {
                let kf = kseg as f64;
                let fm: Vec<f64> = fac.iter().map(|f| f / kf).collect();
                let pxx = self.pxx.iter().zip(&fm).map(|(v, f)| v * f).collect();
                let pyy = self
                    .pyy
                    .iter()
                    .map(|p| p.iter().zip(&fm).map(|(v, f)| v * f).collect())
                    .collect();
                let pxy = self
                    .pxy
                    .iter()
                    .map(|p| p.iter().zip(&fm).map(|(v, f)| v * f).collect())
                    .collect();
                (pxx, pyy, pxy)
            }
            Average::Median => {
                let bias = median_bias(kseg);
                let mut col = vec![0.0; kseg];
                // Median over segments of each bin of data laid out [segment][bin].
                let mut med = |data: &[f64]| -> Vec<f64> {
                    (0..n)
                        .map(|j| {
                            for (s, c) in col.iter_mut().enumerate() {
                                *c = data[s * n + j];
                            }
                            median(&mut col) / bias * fac[j]
                        })
                        .collect()
                };
                let pxx = med(&self.pxx);
                let pyy: Vec<Vec<f64>> = self.pyy.iter().map(|p| med(p)).collect();
                let mut pxy = Vec::with_capacity(self.pxy.len());
                for p in &self.pxy {
                    let re: Vec<f64> = p.iter().map(|v| v.re).collect();
                    let im: Vec<f64> = p.iter().map(|v| v.im).collect();
                    let (mr, mi) = (med(&re), med(&im));
                    pxy.push(
                        mr.into_iter()
                            .zip(mi)
                            .map(|(r, i)| Complex64::new(r, i))
                            .collect(),
                    );
                }
                (pxx, pyy, pxy)
            }
        };
        CrossSpectra {
            freqs: self.opts.frequencies(),
            pxx,
            pyy,
            pxy,
            n_segments: kseg,
            options: self.opts.clone(),
        }
    }
}

pub(crate) fn check_finite(
    channel: impl Fn() -> String,
    data: &[f64],
    offset: usize,
) -> Result<(), SpectralError> {
    match data.iter().position(|v| !v.is_finite()) {
        None => Ok(()),
        Some(i) => Err(SpectralError::NonFinite {
            channel: channel(),
            index: offset + i,
            value: data[i],
        }),
    }
}

/// Auto and cross spectra of one input `x` and several outputs `ys` in one
/// pass: every segment of every channel is transformed once, giving `Pxx`,
/// `Pyy_k` and `Pxy_k = E[conj(X) Y_k]` (units: see [`CrossSpectra`]).
///
/// All channels must have the same length, at least `nperseg`, and be
/// finite. `ys` may be empty (then only `Pxx` is computed).
///
/// Memory: `O(K·nfft)` for the mean; the median keeps every segment's
/// periodograms, `O(K·n_segments·nfft)`.
pub fn cross_spectra<Y: AsRef<[f64]>>(
    x: &[f64],
    ys: &[Y],
    opts: &WelchOptions,
) -> Result<CrossSpectra, SpectralError> {
    cross_spectra_counted(x, ys, opts, || {})
}

/// [`cross_spectra`], calling `segment_done` after each segment of every channel is added (for
/// progress on long signals: [`WelchOptions::n_segments`] calls in all).
pub fn cross_spectra_counted<Y: AsRef<[f64]>>(
    x: &[f64],
    ys: &[Y],
    opts: &WelchOptions,
    mut segment_done: impl FnMut(),
) -> Result<CrossSpectra, SpectralError> {
    opts.validate(x.len())?;
    for (k, y) in ys.iter().enumerate() {
        let y = y.as_ref();
        if y.len() != x.len() {
            return Err(SpectralError::LengthMismatch {
                channel: format!("y[{k}]"),
                len: y.len(),
                expected: x.len(),
            });
        }
    }
    check_finite(|| "x".to_string(), x, 0)?;
    for (k, y) in ys.iter().enumerate() {
        check_finite(|| format!("y[{k}]"), y.as_ref(), 0)?;
    }
    let mut acc = Accumulator::new(opts, ys.len());
    let hop = opts.hop();
    let mut segs: Vec<&[f64]> = Vec::with_capacity(ys.len());
    for s in 0..opts.n_segments(x.len()) {
        let a = s * hop;
        let b = a + opts.nperseg;
        segs.clear();
        segs.extend(ys.iter().map(|y| &y.as_ref()[a..b]));
        acc.add_segment(&x[a..b], &segs);
        segment_done();
    }
    Ok(acc.result())
}

/// Power spectral density of `x`, as `scipy.signal.welch(x, fs, window,
/// nperseg, noverlap, nfft, detrend, return_onesided, scaling, average=…)`.
pub fn welch(x: &[f64], opts: &WelchOptions) -> Result<Psd, SpectralError> {
    let r = cross_spectra::<&[f64]>(x, &[], opts)?;
    Ok(Psd {
        freqs: r.freqs,
        pxx: r.pxx,
    })
}

/// Cross spectral density `Pxy = E[conj(X) Y]` of `x` and `y`, as
/// `scipy.signal.csd(x, y, …)`.
pub fn csd(x: &[f64], y: &[f64], opts: &WelchOptions) -> Result<Csd, SpectralError> {
    let mut r = cross_spectra(x, &[y], opts)?;
    Ok(Csd {
        freqs: r.freqs,
        pxy: r.pxy.pop().unwrap_or_default(),
    })
}
