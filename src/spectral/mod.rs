//! Spectral estimation: windows, detrending, Welch PSD/CSD (batch and
//! streaming) and frequency response function estimators.
//!
//! The batch estimators reproduce `scipy.signal.welch`, `scipy.signal.csd`
//! and `scipy.signal.coherence` (scipy ≥ 1.12 semantics; verified against
//! scipy 1.17 to 1e-10 relative by `tests/main/spectral_scipy.rs`), including the
//! conjugation convention `Pxy = E[conj(X) Y]`: `csd(x, y)` is the spectrum of
//! `y` relative to `x`, and `H1 = Pxy / Pxx` is the FRF from `x` to `y`.
//!
//! * [`mod@window`]: Hann, Hamming, boxcar, flat top; periodic and symmetric.
//! * [`detrend`]: none, constant, linear (a two-pass mean: exact at large offsets).
//! * [`request`]: [`WelchRequest`], options as a user gives them (a preset,
//!   explicit overrides), resolved and checked for a signal.
//! * [`mod@welch`]: [`WelchOptions`], [`welch()`], [`csd()`] and the multi-channel
//!   [`cross_spectra()`] (one input, many outputs, one FFT per segment and
//!   channel).
//! * [`streaming`]: [`StreamingWelch`], the same estimate from chunks in
//!   `O(nperseg)` memory.
//! * [`frf`]: `H1`, `H2`, coherence, gain and phase; the MATLAB
//!   [`tfestimate()`] preset.
//!
//! Units: sample rates and frequencies in Hz; densities in units²/Hz,
//! spectra in units², FRFs in output units per input unit, phases in rad.
//!
//! ```
//! use frfsweep::spectral::{cross_spectra, WelchOptions};
//! let fs = 1000.0; // Hz
//! let x: Vec<f64> = (0..10_000).map(|n| ((n * 7919) % 101) as f64 - 50.0).collect();
//! let y: Vec<f64> = x.iter().map(|v| 2.0 * v).collect();
//! let opts = WelchOptions::from_resolution(fs, 1.0).unwrap(); // 1 Hz bins
//! let s = cross_spectra(&x, &[&y], &opts).unwrap();
//! let h1 = s.h1(0).unwrap();
//! assert!((h1[100].re - 2.0).abs() < 1e-12 && h1[100].im.abs() < 1e-12);
//! ```

pub mod detrend;
pub mod error;
pub mod frf;
pub mod random_error;
pub mod request;
pub mod streaming;
pub mod welch;
pub mod window;

pub use rustfft::num_complex::Complex64;

pub use detrend::{detrend_in_place, Detrend};
pub use error::SpectralError;
pub use frf::{
    coherence, coherence_from_spectra, estimate_frf, estimate_frfs, gain, gain_db, h1, h2, phase,
    tfestimate, unwrap_phase, Frf,
};
pub use request::{OptionError, Preset, WelchRequest};
pub use streaming::StreamingWelch;
pub use welch::{
    cross_spectra, cross_spectra_counted, csd, median_bias, welch, Average, CrossSpectra, Csd, Psd,
    Scaling, Sides, WelchOptions,
};
pub use window::{general_cosine, window, Symmetry, Window, WindowKind};
