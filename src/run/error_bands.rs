//! The resolution bias of a Welch run at each resonance, against its random error
//! ([`crate::spectral::random_error`]): the bias `-(B_e / B_r)² / 3` of the peak of a mode of
//! half-power bandwidth `B_r = 2 ζ f_n` through the window's noise bandwidth `B_e`, and the
//! smallest normalized random error of `|H1|` over the responses at the bin nearest `f_n`
//! (variant 0, its car linearised about static equilibrium when nonlinear). The manifest
//! reports each mode with `bias_exceeds_random_error` set where `|bias|` is the larger.

use super::SweepResults;
use crate::spectral::random_error;
use serde::Serialize;

/// One mode's resolution bias and random error.
#[derive(Debug, Clone, Serialize)]
pub struct ModeBias {
    /// `"body"` or `"wheel_hop"`.
    pub mode: &'static str,
    /// Undamped natural frequency (Hz).
    pub frequency_hz: f64,
    /// Damping ratio (1).
    pub damping_ratio: f64,
    /// Relative resolution bias of `|H1|` at the peak (1, negative: low).
    pub resolution_bias: f64,
    /// Smallest random error of `|H1|` over the responses at the nearest bin (1).
    pub random_error: f64,
    /// `|resolution_bias| > random_error`.
    pub bias_exceeds_random_error: bool,
}

/// The report of a Welch run (not a multisine: its lines have no window bias); `None` when
/// there is nothing to report.
pub fn resolution_bias(res: &SweepResults) -> Option<Vec<ModeBias>> {
    let plan = res.plans.first()?;
    let sp = plan.spectral.as_ref()?;
    if sp.lines.is_some() {
        return None;
    }
    let s = res.variants.first()?.spectra.as_ref()?;
    let (lin, _) = crate::commands::design_excitation::linearise(&plan.car).ok()?;
    let n_d = random_error::effective_averages(&sp.options, s.segments);
    let modes = crate::analytic::natural_modes(&lin);
    Some(
        modes
            .iter()
            .zip(["body", "wheel_hop"])
            .map(|(m, name)| {
                let bias = random_error::resolution_bias(
                    &sp.options,
                    m.undamped_freq_hz,
                    m.damping_ratio.min(1.0),
                );
                let j = (0..s.freqs.len())
                    .min_by(|&a, &b| {
                        (s.freqs[a] - m.undamped_freq_hz)
                            .abs()
                            .total_cmp(&(s.freqs[b] - m.undamped_freq_hz).abs())
                    })
                    .unwrap_or(0);
                let eps = s
                    .coherence
                    .iter()
                    .filter_map(|c| c.get(j))
                    .map(|&c| random_error::h1_random_error(c, n_d))
                    .fold(f64::INFINITY, f64::min);
                ModeBias {
                    mode: name,
                    frequency_hz: m.undamped_freq_hz,
                    damping_ratio: m.damping_ratio,
                    resolution_bias: bias,
                    random_error: eps,
                    bias_exceeds_random_error: bias.abs() > eps,
                }
            })
            .collect(),
    )
}
