//! `frfsweep design-excitation`: the cheapest excitation that reaches a worst relative FRF
//! error over a band on a sweep file's car, written as a copy of the file.
//!
//! The car is linearised about static equilibrium (tangent spring stiffness at rest, damper
//! slope `(F(+δv) - F(-δv)) / 2δv` at `δv` = 1 mm/s, tire as given) and its two modes
//! `(f_n, ζ)` found. The design is a flat random-phase multisine over the band:
//!
//! - line spacing `Δf ≤ min B_r / 5` over the modes, `B_r = 2 ζ f_n` the half-power bandwidth,
//!   so at least five lines fall within every resonance's half-power band; `Δf = f_s / N` for
//!   the smallest whole `N` (a period of `N` output samples, so the rectangular window is exact);
//! - `n_t` transient periods of `T = 1/Δf` such that the slowest free decay `e^{-σ n_t T}`,
//!   `σ = min ζ ω_n`, is below a hundredth of the target (the residue of the start-up transient in
//!   the measured period is then below the target at every line);
//! - one measured period for a linear car (the simulation has no noise, so one period is
//!   exact); two periods for a nonlinear one, whose BLA carries a standard error `σ_s / √R`
//!   from its distortion level `σ_s`: `R ≥ (σ_s / REL)²`, with `σ_s` measured by a pilot run of
//!   the design on the file's own car ([`super::design_pilot`]) and `R` written into the file.
//!
//! The predicted error is `e^{-σ n_t T}` plus RK4's relative error at the top line,
//! `(ω h)⁴ / 120` (`h` the time step). The chirp alternative ([`chirp_alternative`]) is sized
//! for the same target on the same linearised car and reported beside it; it is never cheaper
//! here, so the designer writes multisines.

use crate::analytic::{natural_modes, LinearQuarterCar};
use crate::error::{Error, Result};
use crate::sweep::SweepFile;
use std::path::{Path, PathBuf};

/// Options of the command.
#[derive(Debug, Clone)]
pub struct DesignOptions {
    /// The sweep file to start from.
    pub input: PathBuf,
    /// Worst relative FRF error wanted over the band (1).
    pub target: f64,
    /// Band `[lo, hi]` (Hz).
    pub band: (f64, f64),
    /// Where the new file goes.
    pub out: PathBuf,
}

/// The designed excitation.
#[derive(Debug, Clone, PartialEq)]
pub struct Design {
    /// The car linearised about static equilibrium.
    pub linear: LinearQuarterCar,
    /// Whether the file's car is linear (no linearisation was needed).
    pub car_is_linear: bool,
    /// Line spacing (Hz).
    pub resolution: f64,
    /// Discarded periods.
    pub transient_periods: usize,
    /// Measured periods.
    pub periods: usize,
    /// Realizations.
    pub realizations: usize,
    /// Simulated time per realization (s).
    pub duration: f64,
    /// Predicted worst relative FRF error at the lines (1).
    pub predicted_error: f64,
    /// The chirp that would reach the same target on the same linearised car.
    pub chirp: ChirpAlternative,
    /// The pilot run that sized the realizations (nonlinear cars only).
    pub pilot: Option<super::design_pilot::Pilot>,
    /// The new file's text.
    pub text: String,
    /// What the user should know.
    pub notes: Vec<String>,
}

/// The car as a linear model: exact when it is linear (`true`), else linearised about static
/// equilibrium (tangent spring stiffness at rest, damper slope at rest over ±1 mm/s).
pub fn linearise(
    car: &crate::model::QuarterCar,
) -> std::result::Result<(LinearQuarterCar, bool), crate::model::ModelError> {
    if let Some(l) = LinearQuarterCar::from_car(car) {
        return Ok((l, true));
    }
    let eq = crate::model::equilibrium::solve_static(car)?;
    let dv = 1e-3;
    let slope = (car.damper.static_force(dv, 0.0) - car.damper.static_force(-dv, 0.0)) / (2.0 * dv);
    Ok((
        LinearQuarterCar {
            sprung_mass: car.sprung_mass,
            unsprung_mass: car.unsprung_mass,
            spring_rate: eq.spring_stiffness,
            damping: slope,
            tire_stiffness: car.tire.stiffness,
            tire_damping: car.tire.damping,
        },
        false,
    ))
}

/// Designs the excitation for `file`.
pub fn design(file: &SweepFile, target: f64, band: (f64, f64)) -> Result<Design> {
    let bad = |flag: &str, why: String| Error::Other(format!("--{flag}: {why}"));
    if !(target > 0.0 && target < 1.0) {
        return Err(bad("target", format!("must lie in (0, 1) (got {target})")));
    }
    if !(band.0 > 0.0 && band.1 > band.0 && band.1.is_finite()) {
        return Err(bad(
            "band",
            format!("needs 0 < lo < hi in Hz (got {},{})", band.0, band.1),
        ));
    }
    let plan = file.plan(0)?;
    let (linear, exact) =
        linearise(&plan.car).map_err(|e| Error::Other(format!("{}: {e}", file.source.name)))?;
    let exact = exact.then_some(linear);
    let fs = 1.0 / (plan.dt * plan.decimation as f64);
    if band.1 >= 0.5 * fs {
        return Err(bad(
            "band",
            format!(
                "reaches the Nyquist frequency {} Hz of the file's output rate",
                0.5 * fs
            ),
        ));
    }
    let z = Sizing::of(&linear, fs, plan.dt, target, band, exact.is_some());
    let chirp = chirp_alternative(z.bandwidth, z.sigma, target, band);
    let (bandwidth, duration) = (z.bandwidth, z.duration);
    let mut notes = vec![format!(
        "chirp alternative for the same target: a linear chirp at {:.3e} Hz/s ({:.1} s over the band, \
         Hann segments of {:.1} s for a resolution bias of {target} at the narrowest half-power \
         bandwidth {bandwidth:.3} Hz, 50 % overlap) and a {:.2} s tail: {:.1} s simulated against the \
         multisine's {duration:.1} s; the multisine is written",
        chirp.rate_hz_per_s, chirp.sweep_seconds, chirp.segment_seconds, chirp.tail_seconds,
        chirp.duration
    )];
    if exact.is_none() {
        notes.push(format!(
            "the car is nonlinear: linearised about static equilibrium (spring {:.0} N/m, damper {:.0} N s/m); \
             the BLA's standard error is σ_s/√R for a distortion level σ_s, so reaching {target} \
             needs R ≥ (σ_s/{target})²",
            linear.spring_rate, linear.damping,
        ));
    }
    let (t, name) = designed_table(file, band, &z, &mut notes);
    let with_realizations = |r: usize| -> Result<String> {
        let mut t = t.clone();
        if let Some(toml::Value::Table(e)) = t.get_mut("excitation") {
            e.insert("realizations".into(), (r as i64).into());
        }
        toml::to_string(&t).map_err(|e| Error::Other(format!("writing the designed file: {e}")))
    };
    // a nonlinear car: a pilot of a few realizations on the file's own car sizes R
    let pilot = if exact.is_none() {
        let text = with_realizations(super::design_pilot::PILOT_REALIZATIONS)?;
        let pilot_file = SweepFile::parse(&name, &text)?;
        let p = super::design_pilot::run(&pilot_file, target)?;
        notes.push(pilot_note(&p, target));
        Some(p)
    } else {
        None
    };
    let realizations = pilot.as_ref().map_or(1, |p| p.written);
    let body = with_realizations(realizations)?;
    let Sizing {
        resolution,
        period,
        transient_periods,
        periods,
        predicted_error,
        ..
    } = z;
    let text = format!(
        "# Written by `frfsweep design-excitation {} --target {target} --band {},{}`: a flat multisine\n\
         # at {resolution} Hz ({period} s period), {transient_periods} transient + {periods} measured period(s), \
         {realizations} realization(s):\n# {duration} s simulated per realization, predicted worst relative FRF error {predicted_error:.2e}.\n{body}",
        file.source.name, band.0, band.1
    );
    // the design must parse as a sweep file
    SweepFile::parse(&name, &text)?;
    Ok(Design {
        linear,
        car_is_linear: exact.is_some(),
        resolution,
        transient_periods,
        periods,
        realizations,
        duration,
        predicted_error,
        chirp,
        pilot,
        text,
        notes,
    })
}

/// The multisine's size for a linearised car: line spacing, periods and the predicted error.
#[derive(Debug, Clone, Copy)]
struct Sizing {
    /// The narrowest half-power bandwidth `2 ζ f_n` of the modes (Hz).
    bandwidth: f64,
    /// The slowest decay rate `ζ ω_n` of the modes (1/s).
    sigma: f64,
    /// Line spacing (Hz).
    resolution: f64,
    /// Period `1 / resolution` (s).
    period: f64,
    /// Discarded periods.
    transient_periods: usize,
    /// Measured periods.
    periods: usize,
    /// Simulated time per realization (s).
    duration: f64,
    /// Predicted worst relative FRF error (1).
    predicted_error: f64,
}

impl Sizing {
    /// The sizing for `linear` at output rate `fs` (Hz) and time step `dt` (s), for `target`
    /// over `band` (Hz); one measured period for a linear car, two otherwise.
    fn of(
        linear: &LinearQuarterCar,
        fs: f64,
        dt: f64,
        target: f64,
        band: (f64, f64),
        car_is_linear: bool,
    ) -> Self {
        let modes = natural_modes(linear);
        let bandwidth = modes
            .iter()
            .map(|m| 2.0 * m.damping_ratio.min(1.0) * m.undamped_freq_hz)
            .fold(f64::INFINITY, f64::min);
        let df_max = (bandwidth / 5.0).min(band.0);
        let samples = (fs / df_max).ceil() as usize;
        let resolution = fs / samples as f64;
        let period = 1.0 / resolution;
        let sigma = modes
            .iter()
            .map(|m| m.damping_ratio.min(1.0) * std::f64::consts::TAU * m.undamped_freq_hz)
            .fold(f64::INFINITY, f64::min);
        let transient_periods = ((100.0 / target).ln() / (sigma * period)).ceil().max(1.0) as usize;
        let periods = if car_is_linear { 1 } else { 2 };
        let duration = (transient_periods + periods) as f64 * period;
        let rk4 = (std::f64::consts::TAU * band.1 * dt).powi(4) / 120.0;
        let predicted_error = (-sigma * transient_periods as f64 * period).exp() + rk4;
        Self {
            bandwidth,
            sigma,
            resolution,
            period,
            transient_periods,
            periods,
            duration,
            predicted_error,
        }
    }
}

/// The copy of the file: the excitation replaced by the multisine (one realization),
/// [spectral] dropped (the multisine sets its own), axes of the old excitation's keys (other
/// than the amplitude) dropped, each removal noted. Returns it and its name.
fn designed_table(
    file: &SweepFile,
    band: (f64, f64),
    z: &Sizing,
    notes: &mut Vec<String>,
) -> (toml::Table, String) {
    let mut t = file.table.clone();
    let amplitude = file.spec.excitation.amplitude.unwrap_or(0.005);
    let mut e = toml::Table::new();
    e.insert("kind".into(), "multisine".into());
    e.insert("amplitude".into(), amplitude.into());
    e.insert(
        "band".into(),
        toml::Value::Array(vec![band.0.into(), band.1.into()]),
    );
    e.insert("resolution".into(), z.resolution.into());
    e.insert("periods".into(), (z.periods as i64).into());
    e.insert(
        "transient_periods".into(),
        (z.transient_periods as i64).into(),
    );
    e.insert("realizations".into(), 1i64.into());
    e.insert("seed".into(), 1i64.into());
    e.insert("profile".into(), "flat".into());
    e.insert("lines".into(), "all".into());
    t.insert("excitation".into(), toml::Value::Table(e));
    if t.remove("spectral").is_some() {
        notes.push("[spectral] removed: the multisine sets its own analysis".into());
    }
    if let Some(toml::Value::Array(axes)) = t.get_mut("axis") {
        axes.retain(|a| {
            let p = a.get("parameter").and_then(|p| p.as_str()).unwrap_or("");
            let keep = !p.starts_with("excitation.") || p == "excitation.amplitude";
            if !keep {
                notes.push(format!(
                    "axis on \"{p}\" removed: the multisine does not read it"
                ));
            }
            keep
        });
    }
    let name = format!("{}-designed", file.spec.name);
    t.insert("name".into(), name.clone().into());
    t.insert("output".into(), format!("out/{name}").into());
    (t, name)
}

/// The note on the pilot run: the distortion it measured and the realizations it asks for.
fn pilot_note(p: &super::design_pilot::Pilot, target: f64) -> String {
    format!(
        "pilot: {} realization(s) of the design on the file's nonlinear car ({} variant(s), \
         {:.1} s simulated in {:.2} s wall): worst distortion level σ_s/|G| = {:.3} \
         ({} at {:.3} Hz), so R = ⌈({:.3}/{target})²⌉ = {}{}; the file runs {} realizations \
         (BLA standard error ≤ {:.2e} if the pilot's σ_s holds; at the median line and \
         response σ_s/|G| = {:.3}, which alone would need R = {})",
        p.realizations,
        p.variants,
        p.simulated_seconds,
        p.wall_seconds,
        p.worst_distortion,
        p.worst_response,
        p.worst_frequency_hz,
        p.worst_distortion,
        p.needed,
        if p.capped() {
            format!(
                ", capped at {} (the most the designer writes)",
                super::design_pilot::MAX_REALIZATIONS
            )
        } else {
            String::new()
        },
        p.written,
        p.predicted_bla_error,
        p.median_distortion,
        ((p.median_distortion / target).powi(2).ceil() as usize).max(2)
    )
}

/// A linear chirp sized for the same target on the same linearised car (what the designer
/// compares the multisine with).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ChirpAlternative {
    /// Hann segment length (s): its noise bandwidth `B_e = 1.5 / T_s` keeps the resolution bias
    /// `(B_e / B_r)² / 3` at the narrowest half-power bandwidth `B_r` at the target.
    pub segment_seconds: f64,
    /// Sweep rate (Hz/s): one narrowest half-power bandwidth per segment, `B_r / T_s`.
    pub rate_hz_per_s: f64,
    /// Time to sweep the band (s).
    pub sweep_seconds: f64,
    /// Tail at rest after the sweep (s): the slowest free decay `e^{-σ t}` down to the target.
    pub tail_seconds: f64,
    /// Simulated time, sweep and tail (s).
    pub duration: f64,
}

/// The chirp for a worst relative error `target` (1) over `band` (Hz) on a car whose narrowest
/// half-power bandwidth is `bandwidth` (Hz) and slowest decay rate `sigma` (1/s). The record's
/// random error (Bendat and Piersol) is zero on the noise-free linearised car, so 50 % overlap
/// (Welch's usual) only adds averages; the sweep rate and the segment set the cost.
pub fn chirp_alternative(
    bandwidth: f64,
    sigma: f64,
    target: f64,
    band: (f64, f64),
) -> ChirpAlternative {
    let segment_seconds = 1.5 / (bandwidth * (3.0 * target).sqrt());
    let rate_hz_per_s = bandwidth / segment_seconds;
    let sweep_seconds = (band.1 - band.0) / rate_hz_per_s;
    let tail_seconds = (1.0 / target).ln() / sigma;
    ChirpAlternative {
        segment_seconds,
        rate_hz_per_s,
        sweep_seconds,
        tail_seconds,
        duration: sweep_seconds + segment_seconds + tail_seconds,
    }
}

/// Loads `o.input`, designs, and writes the new file to `o.out` (atomically).
pub fn run(o: &DesignOptions) -> Result<Design> {
    let file = SweepFile::load(&o.input)?;
    let d = design(&file, o.target, o.band)?;
    write(&o.out, &d.text)?;
    Ok(d)
}

fn write(path: &Path, text: &str) -> Result<()> {
    crate::output::write_string(path, text)
}
