//! FRF sets, the frequency bands around the two resonances, and the residual that compares
//! two sets.
//!
//! # Bands
//!
//! The natural frequencies come from the reference car linearised about static equilibrium
//! (tangent spring stiffness at rest, tire stiffness, masses; see
//! [`crate::commands::analytic::linear_model`]) **with the suspension and tire damping set to
//! zero**, so that the bands do not move with the damper being fitted:
//!
//! ```text
//! f_body, f_wheel = undamped natural frequencies (Hz) of the 2-DOF model
//! sprung band   = [f_body  / r, f_body  · r] ∩ whole band
//! unsprung band = [f_wheel / r, f_wheel · r] ∩ whole band,     r = √2 (half an octave) by default
//! whole band    = the reference's Welch band (e.g. 0.5-25 Hz)
//! ```
//!
//! # Residual
//!
//! For one response `k` over a band `B`, with the candidate's gain interpolated (linearly in
//! frequency, on `ln |H|`) at the reference's frequencies `f_j ∈ B`:
//!
//! ```text
//! e_k = sqrt( mean_j ( 20 log10 |H_cand,k(f_j)| - 20 log10 |H_ref,k(f_j)| )² )     (dB)
//! R   = Σ_k e_k                                                                     (dB)
//! ```
//!
//! summed over the responses both sets have (the paper's five: sprung and unsprung
//! displacement, sprung acceleration, suspension deflection, dynamic tire force). Gains are
//! the Welch H1 magnitudes; the log makes every response count alike whatever its unit, and a
//! 1 dB residual is a 12 % gain error.

use crate::error::{Error, Result};
use crate::model::{QuarterCar, Response};
use crate::run::results::SpectralFrf;
use crate::run::SweepResults;

/// Default half-width ratio of the resonance bands: half an octave either side.
pub const BAND_RATIO: f64 = std::f64::consts::SQRT_2;

/// Gain (and phase, coherence) of several responses over one frequency grid.
#[derive(Debug, Clone, PartialEq)]
pub struct FrfSet {
    /// Legend text.
    pub label: String,
    /// Responses, in the order of the vectors below.
    pub responses: Vec<Response>,
    /// Frequencies (Hz), increasing.
    pub freqs: Vec<f64>,
    /// `|H|` per response (response unit per m of road).
    pub gain: Vec<Vec<f64>>,
    /// Phase per response (rad).
    pub phase: Vec<Vec<f64>>,
    /// Magnitude-squared coherence per response (1); NaN where unknown.
    pub coherence: Vec<Vec<f64>>,
}

impl FrfSet {
    /// The H1 estimates of a run's variant.
    pub fn from_spectra(label: impl Into<String>, responses: &[Response], s: &SpectralFrf) -> Self {
        Self {
            label: label.into(),
            responses: responses.to_vec(),
            freqs: s.freqs.clone(),
            gain: s
                .h1
                .iter()
                .map(|h| h.iter().map(|c| c.norm()).collect())
                .collect(),
            phase: s
                .h1
                .iter()
                .map(|h| h.iter().map(|c| c.arg()).collect())
                .collect(),
            coherence: s.coherence.clone(),
        }
    }

    /// The H1 estimates of variant `i` of `res`; an error when it diverged or has none.
    pub fn from_variant(label: impl Into<String>, res: &SweepResults, i: usize) -> Result<Self> {
        let v = &res.variants[i];
        let label = label.into();
        if !v.diverged_at.is_nan() {
            return Err(Error::Other(format!(
                "{label}: the simulation diverged at {} s (no FRF)",
                v.diverged_at
            )));
        }
        let s = v.spectra.as_ref().ok_or_else(|| {
            Error::Other(format!(
                "{label}: no Welch FRF (the sweep file needs a [spectral] table)"
            ))
        })?;
        Ok(Self::from_spectra(label, &res.responses, s))
    }

    /// Index of response `r`.
    pub fn index(&self, r: Response) -> Option<usize> {
        self.responses.iter().position(|&x| x == r)
    }

    /// `|H|` of response index `k` at `f` (Hz): interpolated linearly in `f` on `ln |H|`, NaN
    /// outside the grid or next to an unusable point.
    pub fn gain_at(&self, k: usize, f: f64) -> f64 {
        let x = &self.freqs;
        let g = &self.gain[k];
        if x.is_empty() || !(f >= x[0] && f <= x[x.len() - 1]) {
            return f64::NAN;
        }
        let p = x.partition_point(|&xi| xi < f);
        if p < x.len() && x[p] == f {
            return g[p];
        }
        let (i, j) = (p - 1, p);
        let (g0, g1) = (g[i], g[j]);
        if !(g0 > 0.0 && g1 > 0.0) {
            return f64::NAN;
        }
        let w = (f - x[i]) / (x[j] - x[i]);
        (g0.ln() + w * (g1.ln() - g0.ln())).exp()
    }
}

/// Which band a residual is taken over.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Band {
    /// Around the sprung-mass (body) resonance.
    Sprung,
    /// Around the unsprung-mass (wheel-hop) resonance.
    Unsprung,
    /// The whole reference band.
    Whole,
}

impl Band {
    /// All three, in report order.
    pub const ALL: [Band; 3] = [Band::Sprung, Band::Unsprung, Band::Whole];

    /// Short name (file names, CSV columns).
    pub fn name(self) -> &'static str {
        match self {
            Band::Sprung => "sprung",
            Band::Unsprung => "unsprung",
            Band::Whole => "whole",
        }
    }

    /// Human description.
    pub fn describe(self) -> &'static str {
        match self {
            Band::Sprung => "sprung-mass resonance band",
            Band::Unsprung => "unsprung-mass resonance band",
            Band::Whole => "whole band",
        }
    }
}

/// The three bands of a reference car.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Bands {
    /// Undamped body natural frequency (Hz).
    pub body_hz: f64,
    /// Undamped wheel-hop natural frequency (Hz).
    pub wheel_hop_hz: f64,
    /// Sprung band (Hz).
    pub sprung: (f64, f64),
    /// Unsprung band (Hz).
    pub unsprung: (f64, f64),
    /// Whole band (Hz).
    pub whole: (f64, f64),
}

impl Bands {
    /// Bands of `car` (see the module docs) within `whole` (Hz), half-width ratio `ratio` (> 1).
    pub fn of_car(car: &QuarterCar, whole: (f64, f64), ratio: f64) -> Result<Self> {
        if !(ratio > 1.0 && ratio.is_finite()) {
            return Err(Error::Other(format!(
                "--band-ratio must exceed 1 (got {ratio})"
            )));
        }
        let (lin, _) = crate::commands::analytic::linear_model(car)?;
        let lin = lin.with_damping(0.0).with_tire_damping(0.0);
        lin.validate()?;
        let m = crate::analytic::natural_modes(&lin);
        let (fb, fw) = (m[0].undamped_freq_hz, m[1].undamped_freq_hz);
        let clip = |lo: f64, hi: f64| (lo.max(whole.0), hi.min(whole.1));
        Ok(Self {
            body_hz: fb,
            wheel_hop_hz: fw,
            sprung: clip(fb / ratio, fb * ratio),
            unsprung: clip(fw / ratio, fw * ratio),
            whole,
        })
    }

    /// The band `b` (Hz).
    pub fn get(&self, b: Band) -> (f64, f64) {
        match b {
            Band::Sprung => self.sprung,
            Band::Unsprung => self.unsprung,
            Band::Whole => self.whole,
        }
    }

    /// Where a frequency lies: `"sprung resonance"`, `"unsprung resonance"`, `"below"`,
    /// `"between"` or `"above"` the resonance bands.
    pub fn region(&self, f: f64) -> &'static str {
        if f >= self.sprung.0 && f <= self.sprung.1 {
            "sprung resonance"
        } else if f >= self.unsprung.0 && f <= self.unsprung.1 {
            "unsprung resonance"
        } else if f < self.sprung.0 {
            "below"
        } else if f < self.unsprung.0 {
            "between"
        } else {
            "above"
        }
    }
}

/// A residual (see the module docs).
#[derive(Debug, Clone, PartialEq)]
pub struct Residual {
    /// RMS dB difference per response of the reference (NaN where nothing compared).
    pub per_response: Vec<f64>,
    /// Sum over responses (dB).
    pub total: f64,
    /// Points compared per response (the most of any response).
    pub points: usize,
}

/// The residual of `candidate` against `reference` over `band` (Hz).
pub fn residual(reference: &FrfSet, candidate: &FrfSet, band: (f64, f64)) -> Residual {
    let mut per = Vec::with_capacity(reference.responses.len());
    let mut points = 0;
    let mut total = 0.0;
    let mut any = false;
    for (k, &r) in reference.responses.iter().enumerate() {
        let Some(kc) = candidate.index(r) else {
            per.push(f64::NAN);
            continue;
        };
        let (mut sum, mut n) = (0.0, 0usize);
        for (j, &f) in reference.freqs.iter().enumerate() {
            if f < band.0 || f > band.1 {
                continue;
            }
            let gr = reference.gain[k][j];
            let gc = candidate.gain_at(kc, f);
            if gr > 0.0 && gc > 0.0 && gr.is_finite() && gc.is_finite() {
                let d = 20.0 * (gc / gr).log10();
                sum += d * d;
                n += 1;
            }
        }
        if n == 0 {
            per.push(f64::NAN);
        } else {
            let e = (sum / n as f64).sqrt();
            per.push(e);
            total += e;
            any = true;
        }
        points = points.max(n);
    }
    Residual {
        per_response: per,
        total: if any { total } else { f64::NAN },
        points,
    }
}

/// The largest `|20 log10(|H_cand| / |H_ref|)|` (dB) over `band` and all common responses:
/// `(dB, frequency in Hz, response)`; `None` if nothing could be compared.
pub fn max_deviation(
    reference: &FrfSet,
    candidate: &FrfSet,
    band: (f64, f64),
) -> Option<(f64, f64, Response)> {
    let mut best: Option<(f64, f64, Response)> = None;
    for (k, &r) in reference.responses.iter().enumerate() {
        let Some(kc) = candidate.index(r) else {
            continue;
        };
        for (j, &f) in reference.freqs.iter().enumerate() {
            if f < band.0 || f > band.1 {
                continue;
            }
            let (gr, gc) = (reference.gain[k][j], candidate.gain_at(kc, f));
            if gr > 0.0 && gc > 0.0 && gr.is_finite() && gc.is_finite() {
                let d = (20.0 * (gc / gr).log10()).abs();
                if best.is_none_or(|b| d > b.0) {
                    best = Some((d, f, r));
                }
            }
        }
    }
    best
}

/// Index of the smallest finite value (first of ties).
pub fn argmin(values: &[f64]) -> Option<usize> {
    let mut best: Option<usize> = None;
    for (i, &v) in values.iter().enumerate() {
        if v.is_finite() && best.is_none_or(|b| v < values[b]) {
            best = Some(i);
        }
    }
    best
}

/// The reference band of a run: its `[spectral]` band, or an error naming the table.
pub fn spectral_band(res: &SweepResults, what: &str) -> Result<(f64, f64)> {
    res.plans[0]
        .spectral
        .as_ref()
        .map(|s| s.band)
        .ok_or_else(|| {
            Error::Other(format!(
                "{what}: the sweep file needs a [spectral] table (Welch FRFs of the responses)"
            ))
        })
}
