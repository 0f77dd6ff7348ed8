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
}

impl VariantMetrics {
    /// Reduces an engine result to the reported responses.
    pub fn from_result(r: VariantResult, responses: &[Response]) -> Self {
        let obs = r.observers;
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
        }
    }
}
