//! What a sweep produced, variant by variant, before it is written.

use crate::engine::VariantResult;
use crate::model::{Response, ResponseSample};
use crate::observe::harmonic::Complex64;

/// The reduced result of one variant.
#[derive(Debug, Clone, PartialEq)]
pub struct VariantMetrics {
    /// First-harmonic FRF `Y_1(response) / Y_1(road)` per reported response (response unit per
    /// m of road), when the input is a sine.
    pub frf: Vec<Complex64>,
    /// Total harmonic distortion per reported response (1).
    pub thd: Vec<f64>,
    /// Peak magnitude per reported response over the measurement window (response unit).
    pub peak: Vec<f64>,
    /// RMS per reported response over the window (response unit).
    pub rms: Vec<f64>,
    /// Share of the window with the tire off the road (1).
    pub lift_off_fraction: f64,
    /// Share of the window on the bump stop (1).
    pub bump_stop_fraction: f64,
    /// Time the run diverged (s), NaN if it did not.
    pub diverged_at: f64,
    /// RK4 steps executed.
    pub steps: u64,
    /// Deflection histogram counts (when asked).
    pub histogram: Option<Vec<u64>>,
    /// Full history (when recorded).
    pub history: Option<Vec<ResponseSample>>,
    /// Welch FRF estimates over the reported band (when `[spectral]` is set and the run did
    /// not diverge).
    pub spectra: Option<SpectralFrf>,
}

/// H1, H2 and coherence of each reported response against the road, over the band.
#[derive(Debug, Clone, PartialEq)]
pub struct SpectralFrf {
    /// Frequencies (Hz).
    pub freqs: Vec<f64>,
    /// H1 = Pxy / Pxx per response (response unit per m).
    pub h1: Vec<Vec<Complex64>>,
    /// H2 = Pyy / Pyx per response.
    pub h2: Vec<Vec<Complex64>>,
    /// Magnitude-squared coherence per response (1).
    pub coherence: Vec<Vec<f64>>,
    /// Segments averaged.
    pub segments: usize,
}

impl SpectralFrf {
    /// Reduces cross-spectra to the bins `keep` ([`crate::sweep::build::SpectralPlan::keep`]).
    pub fn from_spectra(cs: &crate::spectral::CrossSpectra, keep: &[usize]) -> Option<Self> {
        let pick = |v: Vec<Complex64>| keep.iter().map(|&i| v[i]).collect::<Vec<_>>();
        let mut h1 = Vec::new();
        let mut h2 = Vec::new();
        let mut coherence = Vec::new();
        for k in 0..cs.n_outputs() {
            h1.push(pick(cs.h1(k).ok()?));
            h2.push(pick(cs.h2(k).ok()?));
            let c = cs.coherence(k).ok()?;
            coherence.push(keep.iter().map(|&i| c[i]).collect());
        }
        Some(Self {
            freqs: keep.iter().map(|&i| cs.freqs[i]).collect(),
            h1,
            h2,
            coherence,
            segments: cs.n_segments,
        })
    }
}

impl VariantMetrics {
    /// Reduces an engine result to the reported responses.
    pub fn from_result(r: VariantResult, responses: &[Response], keep: &[usize]) -> Self {
        let obs = r.observers;
        let spectra = match (obs.spectral, r.outcome.diverged_at) {
            (Some(w), None) => w
                .finish()
                .ok()
                .and_then(|cs| SpectralFrf::from_spectra(&cs, keep)),
            _ => None,
        };
        let fits = obs.harmonic.as_ref().and_then(|h| h.solve());
        let (frf, thd) = match (&fits, r.outcome.diverged_at) {
            (Some(f), None) => {
                let road = f[0].harmonics[0];
                (
                    responses
                        .iter()
                        .map(|&resp| f[resp as usize + 1].harmonics[0] / road)
                        .collect(),
                    responses
                        .iter()
                        .map(|&resp| f[resp as usize + 1].thd())
                        .collect(),
                )
            }
            _ if obs.harmonic.is_some() => (
                vec![Complex64::new(f64::NAN, f64::NAN); responses.len()],
                vec![f64::NAN; responses.len()],
            ),
            _ => (vec![], vec![]),
        };
        Self {
            frf,
            thd,
            peak: responses.iter().map(|&x| obs.stats.peak(x)).collect(),
            rms: responses.iter().map(|&x| obs.stats.rms(x)).collect(),
            lift_off_fraction: obs.stats.lift_off_fraction(),
            bump_stop_fraction: obs.stats.bump_stop_fraction(),
            diverged_at: r.outcome.diverged_at.unwrap_or(f64::NAN),
            steps: r.outcome.steps,
            histogram: obs.histogram.map(|h| h.counts),
            history: obs.recorder.map(|r| r.samples),
            spectra,
        }
    }
}
