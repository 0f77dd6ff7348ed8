//! Welch options as a user gives them (`frfsweep estimate`'s flags): a preset
//! or not, a resolution or a segment length, an overlap as a fraction or in
//! samples, and the rest, each optional; [`WelchRequest::resolve`] turns them
//! into [`WelchOptions`] for a signal, or says which option is wrong.
//!
//! Rules:
//!
//! * without a preset: `nperseg` from `segment_length`, else from
//!   `resolution` (default 0.05 Hz, [`WelchOptions::from_resolution`]);
//!   Hann window, overlap 0.5, `nfft = nperseg`, constant detrend;
//! * with `preset = tfestimate`: MATLAB's defaults, `L = ⌊2N/9⌋`, symmetric
//!   Hamming, `noverlap = ⌊L/2⌋`, `nfft = max(256, 2^⌈log2 L⌉)`, no detrend;
//!   every option given explicitly overrides its default, as MATLAB's
//!   `tfestimate(x, y, window, noverlap, nfft, fs)` does with a non-empty
//!   argument: a `segment_length` L recomputes the overlap and `nfft`
//!   defaults from L; the window stays symmetric (MATLAB's `hann(L)`);
//!   `resolution` is refused (give `segment_length`);
//! * `symmetric` makes the window symmetric whether or not a window is named
//!   (the default Hann included);
//! * `overlap` (fraction, [`WelchOptions::with_overlap_fraction`]) and
//!   `noverlap` (samples, as scipy) are exclusive.
//!
//! Besides [`WelchOptions::validate`], a request is refused when the estimate
//! could only be NaN in every bin: a window of zeros (a symmetric Hann of 2
//! samples), a detrend that leaves nothing (constant on 1 sample, linear on
//! up to 2), a periodogram scale that is not finite (a sample rate such as
//! 1e-300 Hz).

use std::str::FromStr;

use super::detrend::Detrend;
use super::error::SpectralError;
use super::welch::{check_fs, WelchOptions};
use super::window::{Symmetry, Window, WindowKind};

/// A named set of defaults.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Preset {
    /// MATLAB `tfestimate` ([`WelchOptions::tfestimate`]).
    Tfestimate,
}

impl FromStr for Preset {
    type Err = SpectralError;
    fn from_str(s: &str) -> Result<Self, Self::Err> {
        match s {
            "tfestimate" => Ok(Preset::Tfestimate),
            _ => Err(SpectralError::UnknownName {
                what: "preset",
                name: s.to_string(),
                known: "tfestimate",
            }),
        }
    }
}

/// Welch options as given, each optional (see the module docs).
#[derive(Debug, Clone, Default, PartialEq)]
pub struct WelchRequest {
    /// Defaults to start from.
    pub preset: Option<Preset>,
    /// Frequency resolution (Hz): `nperseg = fs / resolution`.
    pub resolution: Option<f64>,
    /// Segment length (samples); overrides `resolution`.
    pub segment_length: Option<usize>,
    /// Overlap as a fraction of the segment, in `[0, 1)`.
    pub overlap: Option<f64>,
    /// Overlap in samples (scipy's `noverlap`).
    pub noverlap: Option<usize>,
    /// FFT length (samples, zero padding).
    pub nfft: Option<usize>,
    /// Window shape.
    pub window: Option<WindowKind>,
    /// Symmetric window instead of periodic.
    pub symmetric: bool,
    /// Trend removed from each segment.
    pub detrend: Option<Detrend>,
}

/// A request that cannot be resolved: the option to blame (by its
/// sweep-file name: `segment_length`, `noverlap`, ...) and why.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("{option}: {error}")]
pub struct OptionError {
    /// The option (`fs`, `preset`, `resolution`, `segment_length`, `overlap`,
    /// `noverlap`, `nfft`, `window`, `detrend`).
    pub option: &'static str,
    /// What is wrong.
    pub error: SpectralError,
}

/// MATLAB `tfestimate` defaults for a segment length `l` (samples).
fn tfestimate_for_length(fs: f64, l: usize) -> WelchOptions {
    WelchOptions {
        nperseg: l,
        noverlap: l / 2,
        nfft: l.next_power_of_two().max(256),
        ..WelchOptions::tfestimate(fs, 5).expect("5 samples make a segment")
    }
}

impl WelchRequest {
    /// The options for a signal of `samples` samples at `fs` (Hz).
    pub fn resolve(&self, fs: f64, samples: usize) -> Result<WelchOptions, OptionError> {
        let blame = |option: &'static str| move |error| OptionError { option, error };
        check_fs(fs).map_err(blame("fs"))?;
        if self.overlap.is_some() && self.noverlap.is_some() {
            return Err(OptionError {
                option: "noverlap",
                error: SpectralError::Conflict {
                    other: "overlap",
                    reason: "give the overlap once, in samples or as a fraction",
                },
            });
        }
        let mut o = match self.preset {
            Some(Preset::Tfestimate) => {
                if self.resolution.is_some() {
                    return Err(OptionError {
                        option: "resolution",
                        error: SpectralError::Conflict {
                            other: "preset tfestimate",
                            reason: "the preset sets the segment length; give segment_length \
                                     to change it",
                        },
                    });
                }
                match self.segment_length {
                    Some(l) => tfestimate_for_length(fs, l),
                    None => WelchOptions::tfestimate(fs, samples).map_err(blame("preset"))?,
                }
            }
            None => match self.segment_length {
                Some(n) => WelchOptions::scipy(fs, n),
                None => WelchOptions::from_resolution(fs, self.resolution.unwrap_or(0.05))
                    .map_err(blame("resolution"))?,
            },
        };
        let symmetry = if self.symmetric || self.preset == Some(Preset::Tfestimate) {
            Symmetry::Symmetric
        } else {
            Symmetry::Periodic
        };
        o.window = Window::new(self.window.unwrap_or(o.window.kind), symmetry);
        if let Some(n) = self.noverlap {
            o.noverlap = n;
        } else if let Some(f) = self.overlap {
            o = o.with_overlap_fraction(f).map_err(blame("overlap"))?;
        }
        if let Some(n) = self.nfft {
            o.nfft = n;
        }
        if let Some(d) = self.detrend {
            o.detrend = d;
        }
        let length = match (self.segment_length, self.preset) {
            (Some(_), _) => "segment_length",
            (None, Some(_)) => "preset",
            (None, None) => "resolution",
        };
        o.validate(samples).map_err(|error| OptionError {
            option: match error {
                SpectralError::OverlapTooLarge { .. } if self.overlap.is_none() => "noverlap",
                SpectralError::OverlapTooLarge { .. } => "overlap",
                SpectralError::NfftTooShort { .. } if self.nfft.is_some() => "nfft",
                _ => length,
            },
            error,
        })?;
        let w = o.window.values(o.nperseg);
        if w.iter().all(|&v| v == 0.0) {
            return Err(OptionError {
                option: "window",
                error: SpectralError::ZeroWindow {
                    kind: o.window.kind,
                    symmetry: o.window.symmetry,
                    nperseg: o.nperseg,
                },
            });
        }
        if o.nperseg < o.detrend.min_segment() {
            return Err(OptionError {
                option: "detrend",
                error: SpectralError::DetrendRemovesAll {
                    detrend: o.detrend,
                    nperseg: o.nperseg,
                },
            });
        }
        let scale = o.scale();
        if !(scale.is_finite() && scale > 0.0) {
            return Err(OptionError {
                option: "fs",
                error: SpectralError::ScaleNotFinite { fs, scale },
            });
        }
        Ok(o)
    }
}
