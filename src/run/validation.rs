//! When the simulated model is linear, its estimated FRFs (stepped-sine first harmonics or
//! Welch H1) are compared with the analytic FRF of the same model, response by response.

use super::SweepResults;
use crate::analytic::{self, LinearQuarterCar};
use crate::model::Response;
use crate::sweep::Plan;
use serde::Serialize;

/// The worst disagreement of one response over the band.
#[derive(Debug, Clone, Serialize)]
pub struct ResponseAgreement {
    /// Response name.
    pub response: String,
    /// Largest relative gain error `|Ĥ| / |H| - 1` in magnitude (1).
    pub worst_gain_error: f64,
    /// Frequency of the largest gain error (Hz).
    pub at_frequency: f64,
    /// Largest phase error (rad).
    pub worst_phase_error: f64,
    /// Smallest coherence over the band (1; NaN for stepped sine).
    pub min_coherence: f64,
    /// Points compared.
    pub points: usize,
}

/// One row of the comparison table.
#[derive(Debug, Clone)]
pub struct ComparisonRow {
    /// Variant index.
    pub variant: usize,
    /// Frequency (Hz).
    pub frequency: f64,
    /// Per response: estimated gain, analytic gain, estimated phase, analytic phase, coherence.
    pub values: Vec<[f64; 5]>,
}

/// The comparison of a run with the analytic FRF.
#[derive(Debug, Clone)]
pub struct Validation {
    /// Band compared (Hz).
    pub band: (f64, f64),
    /// `"stepped-sine first harmonic"`, `"Welch H1"` or `"multisine lines"` (H1 at the excited
    /// lines, one rectangular window per period).
    pub method: &'static str,
    /// Worst errors per response.
    pub agreement: Vec<ResponseAgreement>,
    /// Every point compared.
    pub rows: Vec<ComparisonRow>,
}

/// Estimated gain, phase (rad) and coherence at one frequency.
type Estimate = (f64, f64, f64);

fn wrap(p: f64) -> f64 {
    let t = std::f64::consts::TAU;
    p - t * ((p + std::f64::consts::PI) / t).floor()
}

/// Compares every variant whose model is linear; `None` if none is or nothing was estimated.
pub fn against_analytic(
    plans: &[Plan],
    res: &SweepResults,
    band: Option<[f64; 2]>,
) -> Option<Validation> {
    let given = band.map(|b| (b[0], b[1]));
    let band = given.unwrap_or((0.0, f64::INFINITY));
    let resp: Vec<(usize, Response, analytic::Response)> = res
        .responses
        .iter()
        .enumerate()
        .filter_map(|(k, &r)| analytic::Response::from_model(r).map(|a| (k, r, a)))
        .collect();
    if resp.is_empty() {
        return None;
    }
    let mut rows = Vec::new();
    let mut method = "stepped-sine first harmonic";
    for (i, (p, v)) in plans.iter().zip(&res.variants).enumerate() {
        let Some(lin) = LinearQuarterCar::from_car(&p.car) else {
            continue;
        };
        // frequency, then per response (estimated gain, phase, coherence)
        let mut points: Vec<(f64, Vec<Estimate>)> = Vec::new();
        if let Some(s) = &v.spectra {
            method = match p.excitation {
                crate::excitation::Excitation::Multisine(_) => "multisine lines",
                _ => "Welch H1",
            };
            for j in 0..s.freqs.len() {
                let vals = resp
                    .iter()
                    .map(|&(k, _, _)| (s.h1[k][j].norm(), s.h1[k][j].arg(), s.coherence[k][j]))
                    .collect();
                points.push((s.freqs[j], vals));
            }
        } else if let (Some((f, _)), false) = (p.harmonic, v.frf.is_empty()) {
            let vals = resp
                .iter()
                .map(|&(k, _, _)| (v.frf[k].norm(), v.frf[k].arg(), f64::NAN))
                .collect();
            points.push((f, vals));
        }
        for (f, vals) in points {
            if f < band.0 || f > band.1 || f <= 0.0 {
                continue;
            }
            let values = resp
                .iter()
                .zip(vals)
                .map(|(&(_, _, a), (g, ph, coh))| {
                    let h = analytic::frf(&lin, a, f);
                    [g, h.norm(), ph, h.arg(), coh]
                })
                .collect();
            rows.push(ComparisonRow {
                variant: i,
                frequency: f,
                values,
            });
        }
    }
    if rows.is_empty() {
        return None;
    }
    // Without `outputs.compare_band` the band is the one the points span (not 0-inf).
    let band = given.unwrap_or_else(|| {
        rows.iter()
            .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), r| {
                (lo.min(r.frequency), hi.max(r.frequency))
            })
    });
    let agreement = resp
        .iter()
        .enumerate()
        .map(|(j, &(_, r, _))| {
            let mut a = ResponseAgreement {
                response: r.name().to_string(),
                worst_gain_error: 0.0,
                at_frequency: f64::NAN,
                worst_phase_error: 0.0,
                min_coherence: f64::NAN,
                points: rows.len(),
            };
            for row in &rows {
                let [g, h, ph, hph, coh] = row.values[j];
                let e = (g / h - 1.0).abs();
                // NaN counts as the worst error: a failed estimate must show.
                if e.is_nan() || e > a.worst_gain_error {
                    a.worst_gain_error = e;
                    a.at_frequency = row.frequency;
                }
                a.worst_phase_error = a.worst_phase_error.max(wrap(ph - hph).abs());
                a.min_coherence = if a.min_coherence.is_nan() {
                    coh
                } else {
                    a.min_coherence.min(coh)
                };
            }
            a
        })
        .collect();
    Some(Validation {
        band,
        method,
        agreement,
        rows,
    })
}
