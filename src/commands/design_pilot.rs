//! The designer's pilot run for a nonlinear car: a few realizations of the designed multisine
//! on the file's own car, through the normal library run path ([`crate::run::simulate`]), to
//! turn `R ≥ (σ_s / REL)²` into a number.
//!
//! The BLA's relative standard error from `R` realizations is `σ_s / (√R |G_BLA|)`
//! ([`crate::run::bla`]), so reaching `REL` at every line needs
//! `R = ⌈(max_k d_k / REL)²⌉` with `d_k = σ_s(k) / |G_BLA(k)|` the pilot's distortion level at
//! line `k`, worst over the lines, responses and grid points. With [`PILOT_REALIZATIONS`]
//! draws each `d_k` is itself uncertain (3 degrees of freedom), and the worst line of many is
//! an upper estimate: the `R` is conservative. It is capped at [`MAX_REALIZATIONS`].

use crate::error::Result;
use crate::sweep::SweepFile;

/// Realizations of the pilot run.
pub const PILOT_REALIZATIONS: usize = 4;

/// The most realizations the designer writes.
pub const MAX_REALIZATIONS: usize = 100;

/// What the pilot found.
#[derive(Debug, Clone, PartialEq)]
pub struct Pilot {
    /// Realizations the pilot ran (per grid point).
    pub realizations: usize,
    /// Variants the pilot ran (grid points × realizations).
    pub variants: usize,
    /// Simulated time of the whole pilot, all variants (s).
    pub simulated_seconds: f64,
    /// Wall-clock time of the pilot (s).
    pub wall_seconds: f64,
    /// Worst distortion level `σ_s / |G_BLA|` over the lines, responses and grid points (1).
    pub worst_distortion: f64,
    /// Median distortion level over the lines, responses and grid points (1): what a typical
    /// line needs, beside the worst.
    pub median_distortion: f64,
    /// The response of the worst line.
    pub worst_response: String,
    /// The worst line (Hz).
    pub worst_frequency_hz: f64,
    /// `⌈(worst_distortion / REL)²⌉`, uncapped (at least 2).
    pub needed: usize,
    /// The realizations written: `needed` capped at [`MAX_REALIZATIONS`].
    pub written: usize,
    /// The BLA's worst relative standard error with `written` realizations (1):
    /// `worst_distortion / √written`.
    pub predicted_bla_error: f64,
}

impl Pilot {
    /// Whether `needed` exceeded [`MAX_REALIZATIONS`].
    pub fn capped(&self) -> bool {
        self.needed > self.written
    }
}

/// Runs `file` (a designed multisine with [`PILOT_REALIZATIONS`] realizations) quietly and
/// sizes the realizations for a BLA standard error of `target` (1).
pub fn run(file: &SweepFile, target: f64) -> Result<Pilot> {
    let t0 = std::time::Instant::now();
    let opts = crate::run::RunOptions {
        quiet: true,
        ..Default::default()
    };
    let res = crate::run::simulate(file, &opts)?;
    let wall_seconds = t0.elapsed().as_secs_f64();
    let simulated_seconds = res.plans.iter().map(|p| p.duration()).sum();
    let b = crate::run::bla::of_run(file, &res).ok_or_else(|| {
        crate::Error::Other("the pilot run of the designed multisine has no BLA".into())
    })?;
    let mut worst = (0.0f64, String::new(), f64::NAN);
    let mut all = Vec::new();
    for (r, x) in res.responses.iter().zip(&b.responses) {
        for point in &x.distortion {
            for (j, &d) in point.iter().enumerate() {
                if d.is_finite() {
                    all.push(d);
                }
                if d.is_finite() && d > worst.0 {
                    worst = (d, r.name().to_string(), b.frequency[j]);
                }
            }
        }
    }
    all.sort_by(f64::total_cmp);
    let median_distortion = all.get(all.len() / 2).copied().unwrap_or(f64::NAN);
    let needed = ((worst.0 / target).powi(2).ceil() as usize).max(2);
    let written = needed.min(MAX_REALIZATIONS);
    Ok(Pilot {
        realizations: b.realizations,
        variants: res.variants.len(),
        simulated_seconds,
        wall_seconds,
        worst_distortion: worst.0,
        median_distortion,
        worst_response: worst.1,
        worst_frequency_hz: worst.2,
        needed,
        written,
        predicted_bla_error: worst.0 / (written as f64).sqrt(),
    })
}
