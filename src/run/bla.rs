//! The best linear approximation (BLA) of a multisine run (Pintelon and Schoukens, *System
//! Identification: A Frequency Domain Approach*, 2nd ed., sec. 3.4 and 4.3).
//!
//! Every realization `r = 1..R` (a variant of the implicit axis `excitation.realization`) is
//! measured over `P` periods; one rectangular window per period puts the DFT of period `p` on
//! the excited lines without leakage, and Welch H1 over the periods is the realization's FRF
//! `G_r(k) = mean_p Y_p(k) / X(k)` (the input is the same every period). With the coherence
//! `γ_r²(k)` the variance of one period's FRF about it is `|G_r|² (1 - γ_r²) / γ_r²`, so the
//! noise variance of `G_r` (the period average) is
//!
//! ```text
//! σ_n,r² = |G_r|² (1 - γ_r²) / (γ_r² (P - 1)).
//! ```
//!
//! Over the realizations
//!
//! ```text
//! G_BLA = mean_r G_r,   σ_G² = Σ_r |G_r - G_BLA|² / (R - 1)   (one realization's variance),
//! σ_s² = max(σ_G² - mean_r σ_n,r², 0)                          (stochastic nonlinear distortion),
//! ```
//!
//! and the arrays hold, per grid point without the realization axis and per excited line:
//! `bla_gain`, `bla_phase` (rad), `distortion = σ_s / |G_BLA|` (the relative level of the
//! nonlinear distortion in one realization's FRF), `noise = sqrt(mean_r σ_n,r² / R) / |G_BLA|`
//! (the noise of the BLA) and `bla_std = σ_G / (sqrt(R) |G_BLA|)` (the standard error of the
//! BLA itself: distortion and noise averaged over `R` realizations). With one realization the
//! distortion cannot be told from the BLA and is NaN; with one period the noise is NaN.

use super::SweepResults;
use crate::observe::harmonic::Complex64;
use crate::sweep::build::REALIZATION_AXIS;
use crate::sweep::SweepFile;

/// The BLA of one response over the grid.
#[derive(Debug, Clone, PartialEq)]
pub struct BlaResponse {
    /// `G_BLA` per grid point (row-major over [`Bla::shape`]) and line (response unit per m).
    pub bla: Vec<Vec<Complex64>>,
    /// `σ_s / |G_BLA|` per grid point and line (1).
    pub distortion: Vec<Vec<f64>>,
    /// Relative noise std of the BLA per grid point and line (1).
    pub noise: Vec<Vec<f64>>,
    /// Relative standard error of the BLA per grid point and line (1).
    pub std: Vec<Vec<f64>>,
}

/// The BLA of a multisine run.
#[derive(Debug, Clone, PartialEq)]
pub struct Bla {
    /// Excited lines (Hz).
    pub frequency: Vec<f64>,
    /// Grid shape without the realization axis.
    pub shape: Vec<usize>,
    /// Realizations averaged.
    pub realizations: usize,
    /// The variants of each grid point (row-major over `shape`), realization by realization.
    pub variants: Vec<Vec<usize>>,
    /// One per reported response.
    pub responses: Vec<BlaResponse>,
}

/// The BLA of `res` when its file runs a multisine; `None` otherwise or when no variant has
/// spectra.
pub fn of_run(file: &SweepFile, res: &SweepResults) -> Option<Bla> {
    let spec = &file.spec.excitation;
    if spec.kind != crate::sweep::spec::ExcitationKind::Multisine {
        return None;
    }
    let frequency = res
        .variants
        .iter()
        .find_map(|v| v.spectra.as_ref())?
        .freqs
        .clone();
    let nl = frequency.len();
    let periods = spec.periods.unwrap_or(2);
    let full = file.shape();
    let rdim = file
        .axes
        .iter()
        .find(|a| a.parameter == REALIZATION_AXIS)
        .map(|a| a.dim);
    let r = rdim.map(|d| full[d]).unwrap_or(1);
    let shape: Vec<usize> = full
        .iter()
        .enumerate()
        .filter(|&(d, _)| Some(d) != rdim)
        .map(|(_, &n)| n)
        .collect();
    let points: usize = shape.iter().product::<usize>().max(1);
    // the variants of grid point `g`, realization by realization
    let members = |g: usize| -> Vec<usize> {
        let mut rest = g;
        let mut coords = vec![0; full.len()];
        for d in (0..full.len()).rev() {
            if Some(d) == rdim {
                continue;
            }
            coords[d] = rest % full[d];
            rest /= full[d];
        }
        (0..r)
            .map(|j| {
                if let Some(d) = rdim {
                    coords[d] = j;
                }
                crate::sweep::axis::index_of(&file.axes, &coords)
            })
            .collect()
    };
    let variants: Vec<Vec<usize>> = (0..points)
        .map(|g| {
            if file.axes.is_empty() {
                vec![0]
            } else {
                members(g)
            }
        })
        .collect();
    let nan = Complex64::new(f64::NAN, f64::NAN);
    let responses = (0..res.responses.len())
        .map(|k| {
            let mut out = BlaResponse {
                bla: vec![],
                distortion: vec![],
                noise: vec![],
                std: vec![],
            };
            for m in &variants {
                let mut bla = vec![nan; nl];
                let mut dist = vec![f64::NAN; nl];
                let mut noise = vec![f64::NAN; nl];
                let mut std = vec![f64::NAN; nl];
                let spectra: Option<Vec<_>> = if file.axes.is_empty() {
                    res.variants[0].spectra.as_ref().map(|s| vec![s])
                } else {
                    m.iter()
                        .map(|&i| res.variants[i].spectra.as_ref())
                        .collect()
                };
                if let Some(s) = spectra {
                    for j in 0..nl {
                        let g_r: Vec<Complex64> = s.iter().map(|s| s.h1[k][j]).collect();
                        let mean = g_r.iter().sum::<Complex64>() / r as f64;
                        let n2: f64 = s
                            .iter()
                            .zip(&g_r)
                            .map(|(s, g)| {
                                let c = s.coherence[k][j];
                                g.norm_sqr() * (1.0 - c).max(0.0) / (c * (periods as f64 - 1.0))
                            })
                            .sum::<f64>()
                            / r as f64;
                        let var = g_r.iter().map(|g| (g - mean).norm_sqr()).sum::<f64>()
                            / (r as f64 - 1.0);
                        let a = mean.norm();
                        bla[j] = mean;
                        if periods > 1 {
                            noise[j] = (n2 / r as f64).sqrt() / a;
                        }
                        if r > 1 {
                            let n2 = if periods > 1 { n2 } else { 0.0 };
                            dist[j] = (var - n2).max(0.0).sqrt() / a;
                            std[j] = (var / r as f64).sqrt() / a;
                        }
                    }
                }
                out.bla.push(bla);
                out.distortion.push(dist);
                out.noise.push(noise);
                out.std.push(std);
            }
            out
        })
        .collect();
    Some(Bla {
        frequency,
        shape,
        realizations: r,
        variants,
        responses,
    })
}
