//! Observers: consume output samples as the engine produces them and keep only what they need
//! (sums, counts, bins), so memory depends on the number of variants, not simulated seconds.

pub mod harmonic;
pub mod histogram;
pub mod recorder;
pub mod spectral;
pub mod stats;

pub use harmonic::{FirstHarmonic, HarmonicFit};
pub use histogram::Histogram;
pub use recorder::Recorder;
pub use spectral::SpectralObserver;
pub use stats::{ChannelStats, Stats};

use crate::model::ResponseSample;

/// Something that consumes samples as they come.
pub trait Observer: Send {
    /// Takes one output sample.
    fn observe(&mut self, s: &ResponseSample);
}

/// Which observers a run has and how they are set.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct ObserverConfig {
    /// First-harmonic (and THD) fit at this frequency (Hz) with this many harmonics.
    pub harmonic: Option<(f64, usize)>,
    /// Histogram of suspension deflection: bins and range (m).
    pub histogram: Option<(usize, f64, f64)>,
    /// Keep the whole (decimated) time history.
    pub record: bool,
    /// Welch cross-spectra of the road against these responses.
    pub spectral: Option<(crate::spectral::WelchOptions, Vec<crate::model::Response>)>,
    /// The responses whose statistics and harmonic fits are read afterwards; `None`: all.
    /// An engine may skip the others (their sums are then NaN); the road's fit, the sample
    /// count and the lift-off and bump-contact counts are always kept.
    pub responses: Option<Vec<crate::model::Response>>,
}

impl ObserverConfig {
    /// Whether response `r` must be observed.
    pub fn wants(&self, r: crate::model::Response) -> bool {
        self.responses.as_ref().is_none_or(|v| v.contains(&r))
    }
}

/// The observers of one variant.
#[derive(Debug)]
pub struct Observers {
    /// Peak, RMS, contact fractions: always on.
    pub stats: Stats,
    /// First-harmonic fit, if configured.
    pub harmonic: Option<FirstHarmonic>,
    /// Deflection histogram, if configured.
    pub histogram: Option<Histogram>,
    /// Time history, if asked for.
    pub recorder: Option<Recorder>,
    /// Streaming Welch cross-spectra, if configured.
    pub spectral: Option<SpectralObserver>,
}

impl Observers {
    /// Fresh observers for `cfg`.
    pub fn new(cfg: &ObserverConfig) -> Self {
        Self {
            stats: Stats::default(),
            harmonic: cfg.harmonic.map(|(f, k)| FirstHarmonic::new(f, k)),
            histogram: cfg.histogram.map(|(n, lo, hi)| Histogram::new(n, lo, hi)),
            recorder: cfg.record.then(Recorder::default),
            spectral: cfg.spectral.as_ref().map(|(o, r)| {
                SpectralObserver::new(o.clone(), r.clone())
                    .expect("Welch options are validated when the plan is built")
            }),
        }
    }

    /// Feeds one sample to each.
    #[inline]
    pub fn observe(&mut self, s: &ResponseSample) {
        self.stats.observe(s);
        if let Some(h) = &mut self.harmonic {
            h.observe(s);
        }
        if let Some(h) = &mut self.histogram {
            h.observe(s);
        }
        if let Some(r) = &mut self.recorder {
            r.observe(s);
        }
        if let Some(w) = &mut self.spectral {
            w.observe(s);
        }
    }
}
