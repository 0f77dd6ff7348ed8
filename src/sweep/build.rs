//! From a parsed sweep file to the physics and the run plan of one variant, checking every value
//! on the way: each error names its field and, where the file has it, its line.

use super::cars::{CarCache, Solved};
use super::spec::*;
use super::{budget, Source};
use crate::engine::{Job, Precision};
use crate::error::{Error, Result};
use crate::excitation::{Excitation, Multisine};
use crate::model::damper::signed_table;
use crate::model::table::check_points;
use crate::model::{
    BumpStop, Control, Damper, DamperCurve, Friction, HardLimit, Hysteresis, PiecewiseLinear,
    QuarterCar, ReboundStop, Response, Spring, SpringCurve, Tire,
};
use crate::observe::ObserverConfig;
use crate::spectral::WelchOptions;
use std::sync::Arc;

/// Everything needed to run one variant, before it becomes a [`Job`].
#[derive(Debug, Clone)]
pub struct Plan {
    /// The car as specified.
    pub car: QuarterCar,
    /// The car about static equilibrium and its stiffest linearisation (shared by the
    /// variants with the same car).
    pub solved: Arc<Solved>,
    /// Road input.
    pub excitation: Excitation,
    /// Time step (s).
    pub dt: f64,
    /// RK4 steps.
    pub steps: u64,
    /// Steps per output sample.
    pub decimation: u32,
    /// Start of the measurement window (s).
    pub measure_start: f64,
    /// Sine frequency (Hz) and harmonics, for the describing-function observers.
    pub harmonic: Option<(f64, usize)>,
    /// Histogram of deflection.
    pub histogram: Option<(usize, f64, f64)>,
    /// Float type.
    pub precision: Precision,
    /// Responses to report.
    pub responses: Vec<Response>,
    /// Welch FRF estimation, if asked.
    pub spectral: Option<SpectralPlan>,
}

/// Welch options for a run and the band reported.
#[derive(Debug, Clone, PartialEq)]
pub struct SpectralPlan {
    /// Options at the output rate.
    pub options: WelchOptions,
    /// Reported band `[lo, hi]` (Hz).
    pub band: (f64, f64),
    /// The Welch bins reported instead of the whole band: a multisine's excited lines.
    pub lines: Option<Vec<usize>>,
}

impl SpectralPlan {
    /// Indices of the reported bins among `freqs` (Hz, the Welch bins).
    pub fn keep(&self, freqs: &[f64]) -> Vec<usize> {
        match &self.lines {
            Some(l) => l.iter().copied().filter(|&i| i < freqs.len()).collect(),
            None => (0..freqs.len())
                .filter(|&i| freqs[i] >= self.band.0 && freqs[i] <= self.band.1)
                .collect(),
        }
    }
}

/// A multisine's analysis: one rectangular-window Welch segment per period, no overlap, no
/// detrending, so the DFT of every measured period lands on the excited lines without
/// leakage; H1 averaged over the periods is the realization's FRF at its lines, and the
/// coherence gives the noise between periods. The period must be a whole number of output
/// samples and of time steps.
fn multisine_spectral(
    m: &Multisine,
    spec: &SweepSpec,
    dt: f64,
    fs: f64,
    c: &Checker,
) -> Result<SpectralPlan> {
    if spec.spectral.is_some() {
        return Err(c.err(
            "spectral",
            "a multisine sets its own analysis (one rectangular window per period at its lines): remove [spectral]",
        ));
    }
    let period = m.period();
    for (what, rate) in [("output sample", fs), ("time step", 1.0 / dt)] {
        let n = period * rate;
        if (n - n.round()).abs() > 1e-9 * n.max(1.0) {
            return Err(c.err(
                "excitation.resolution",
                format!(
                    "the period 1/{} Hz = {period} s is {n} {what}s, not a whole number: choose a resolution that divides {rate} Hz",
                    m.resolution
                ),
            ));
        }
    }
    let nperseg = (period * fs).round() as usize;
    let o = WelchOptions::scipy(fs, nperseg)
        .with_window(
            crate::spectral::WindowKind::Boxcar,
            crate::spectral::Symmetry::Periodic,
        )
        .with_noverlap(0)
        .with_detrend(crate::spectral::Detrend::None);
    o.validate_params()
        .map_err(|e| c.err("excitation.resolution", e.to_string()))?;
    let lines = m.lines.iter().map(|&k| k as usize).collect();
    let f = m.frequencies();
    Ok(SpectralPlan {
        options: o,
        band: (f[0], f[f.len() - 1]),
        lines: Some(lines),
    })
}

impl Plan {
    /// Simulated duration (s).
    pub fn duration(&self) -> f64 {
        self.steps as f64 * self.dt
    }

    /// The job for the engine.
    pub fn job(&self, record: bool) -> Result<Job> {
        Ok(Job {
            system: self.solved.system.clone(),
            excitation: self.excitation.clone(),
            dt: self.dt,
            steps: self.steps,
            decimation: self.decimation,
            measure_start: self.measure_start,
            observers: ObserverConfig {
                harmonic: self.harmonic,
                histogram: self.histogram,
                record,
                spectral: self
                    .spectral
                    .as_ref()
                    .map(|s| (s.options.clone(), self.responses.clone())),
                responses: Some(self.responses.clone()),
            },
        })
    }
}

/// Checks values against the file they came from.
pub(crate) struct Checker<'a> {
    pub src: &'a Source,
}

impl Checker<'_> {
    pub fn err(&self, field: &str, reason: impl Into<String>) -> Error {
        self.src.invalid(field, reason)
    }

    pub(super) fn finite(&self, field: &str, v: f64) -> Result<f64> {
        if v.is_finite() {
            Ok(v)
        } else {
            Err(self.err(field, format!("must be a finite number (got {v})")))
        }
    }

    pub(super) fn positive(&self, field: &str, v: f64) -> Result<f64> {
        self.finite(field, v)?;
        if v > 0.0 {
            Ok(v)
        } else {
            Err(self.err(field, format!("must be positive (got {v})")))
        }
    }

    pub(super) fn non_negative(&self, field: &str, v: f64) -> Result<f64> {
        self.finite(field, v)?;
        if v >= 0.0 {
            Ok(v)
        } else {
            Err(self.err(field, format!("must not be negative (got {v})")))
        }
    }

    pub(super) fn required<T: Copy>(&self, field: &str, v: Option<T>, kind: &str) -> Result<T> {
        v.ok_or_else(|| self.err(field, format!("is required for kind = \"{kind}\"")))
    }

    /// Checks a table's points; a problem of the abscissa names `x_field`, else `field` (the
    /// forces).
    fn points(&self, field: &str, x: &[f64], y: &[f64], x_field: &str) -> Result<()> {
        let x_name = x_field.rsplit('.').next().unwrap_or(x_field);
        check_points(x, y).map_err(|p| {
            let on_x = match p {
                crate::model::table::PointsProblem::XNotIncreasing(_) => true,
                crate::model::table::PointsProblem::NotFinite(i) => !x[i].is_finite(),
                _ => false,
            };
            self.err(
                if on_x { x_field } else { field },
                format!("{p} ({x_name} and force)"),
            )
        })
    }
}

/// Builds the plan of a spec (one variant: axes already applied).
pub fn plan(spec: &SweepSpec, src: &Source, cars: &CarCache) -> Result<Plan> {
    let c = Checker { src };
    let car = quarter_car(spec, &c)?;
    let solved = cars
        .solve(&car)
        .map_err(|e| c.err("spring", e.to_string()))?;
    let integ = &spec.integration;
    let (dt, output_rate, decimation) = output_decimation(integ, &c)?;
    let (excitation, duration, measure_start, harmonic) =
        super::excitation_plan::excitation(&spec.excitation, &c)?;
    check_nyquist(&excitation, harmonic, output_rate, &c)?;
    let steps = step_count(duration, dt, &c)?;
    let histogram = histogram(spec.outputs.histogram.as_ref(), &c)?;
    let responses = outputs(&spec.outputs, &c)?;
    let measured =
        ((steps / decimation as u64) as f64 - measure_start * output_rate).max(0.0) as usize + 1;
    let spectral = if let Excitation::Multisine(m) = &excitation {
        Some(multisine_spectral(m, spec, dt, output_rate, &c)?)
    } else {
        match &spec.spectral {
            Some(s) => Some(spectral(
                s,
                output_rate,
                measured,
                excitation.max_frequency(),
                &c,
            )?),
            None => None,
        }
    };
    Ok(Plan {
        car,
        solved,
        excitation,
        dt,
        steps,
        decimation: decimation as u32,
        measure_start,
        harmonic,
        histogram,
        precision: integ.precision,
        responses,
        spectral,
    })
}

/// The quarter car of a spec: masses (kg), gravity (m/s²), spring, damper and tire, checked.
fn quarter_car(spec: &SweepSpec, c: &Checker) -> Result<QuarterCar> {
    let v = &spec.vehicle;
    let sprung_mass = c.positive("vehicle.sprung_mass", v.sprung_mass)?;
    let unsprung_mass = c.positive("vehicle.unsprung_mass", v.unsprung_mass)?;
    let gravity = c.non_negative("vehicle.gravity", v.gravity)?;
    Ok(QuarterCar {
        sprung_mass,
        unsprung_mass,
        gravity,
        spring: spring(&spec.spring, c)?,
        damper: damper(&spec.damper, c)?,
        tire: Tire {
            stiffness: c.positive("tire.stiffness", spec.tire.stiffness)?,
            damping: c.non_negative("tire.damping", spec.tire.damping)?,
            lift_off: spec.tire.lift_off,
        },
    })
}

/// The time step (s), output rate (Hz) and decimation (steps per output sample, a whole
/// number) of the integration table.
fn output_decimation(integ: &IntegrationSpec, c: &Checker) -> Result<(f64, f64, f64)> {
    let dt = c.positive("integration.dt", integ.dt)?;
    let output_rate = match integ.output_rate {
        Some(r) => c.positive("integration.output_rate", r)?,
        None => 1.0 / dt,
    };
    let ratio = 1.0 / (dt * output_rate);
    let decimation = ratio.round();
    if decimation < 1.0 || (ratio - decimation).abs() > 1e-6 * ratio {
        return Err(c.err(
            "integration.output_rate",
            format!(
                "{output_rate} Hz is not the integration rate {} Hz divided by a whole number (ratio {ratio:.6})",
                1.0 / dt
            ),
        ));
    }
    if decimation > u32::MAX as f64 {
        return Err(c.err(
            "integration.output_rate",
            format!(
                "{output_rate} Hz keeps one sample in {decimation:.3e} steps, beyond the limit of {}",
                u32::MAX
            ),
        ));
    }
    Ok((dt, output_rate, decimation))
}

/// Refuses an input, or a harmonic fit, at or above the Nyquist frequency of the output
/// rate (Hz).
fn check_nyquist(
    excitation: &Excitation,
    harmonic: Option<(f64, usize)>,
    output_rate: f64,
    c: &Checker,
) -> Result<()> {
    let nyquist = 0.5 * output_rate;
    if excitation.max_frequency() >= nyquist {
        return Err(c.err(
            "integration.output_rate",
            format!(
                "{output_rate} Hz samples the input's top frequency {} Hz at or above Nyquist ({nyquist} Hz): use more than {} Hz",
                excitation.max_frequency(),
                2.0 * excitation.max_frequency()
            ),
        ));
    }
    if let Some((f, k)) = harmonic {
        // The fit's top harmonic must lie below Nyquist too, or it aliases onto the lower ones
        // and the THD is meaningless.
        let top = k as f64 * f;
        if top >= nyquist {
            let fits = ((nyquist / f).ceil() as usize).saturating_sub(1);
            return Err(c.err(
                "excitation.harmonics",
                format!(
                    "harmonic {k} of {f} Hz ({top} Hz) is at or above the Nyquist frequency {nyquist} Hz of `integration.output_rate` = {output_rate} Hz: fit at most {fits} harmonics (excitation.harmonics), or raise integration.output_rate above {} Hz",
                    2.0 * top
                ),
            ));
        }
    }
    Ok(())
}

/// The RK4 steps of `duration` (s) at `dt` (s): at least one, at most
/// [`budget::MAX_STEPS_PER_VARIANT`].
fn step_count(duration: f64, dt: f64, c: &Checker) -> Result<u64> {
    let steps_f = (duration / dt).round();
    if steps_f.is_nan() || steps_f > budget::MAX_STEPS_PER_VARIANT as f64 {
        return Err(c.err(
            "integration.dt",
            format!(
                "{duration:.6e} s of excitation at dt = {dt} s is {steps_f:.3e} RK4 steps, beyond the limit of 2^53 ({:.3e}) per variant: raise dt or shorten the excitation",
                budget::MAX_STEPS_PER_VARIANT as f64
            ),
        ));
    }
    let steps = steps_f as u64;
    if steps == 0 {
        return Err(c.err("integration.dt", "the run is shorter than one step"));
    }
    Ok(steps)
}

/// The deflection histogram's bins and range (m), checked.
fn histogram(h: Option<&HistogramSpec>, c: &Checker) -> Result<Option<(usize, f64, f64)>> {
    Ok(match h {
        Some(h) => {
            if h.bins == 0 {
                return Err(c.err("outputs.histogram.bins", "must be at least 1"));
            }
            if h.bins > budget::MAX_HISTOGRAM_BINS {
                return Err(c.err(
                    "outputs.histogram.bins",
                    format!(
                        "{} bins are beyond the limit of {}",
                        h.bins,
                        budget::MAX_HISTOGRAM_BINS
                    ),
                ));
            }
            c.finite("outputs.histogram.min", h.min)?;
            c.finite("outputs.histogram.max", h.max)?;
            if h.max <= h.min {
                return Err(c.err(
                    "outputs.histogram.max",
                    format!("must exceed min ({} m)", h.min),
                ));
            }
            Some((h.bins, h.min, h.max))
        }
        None => None,
    })
}

/// The reported responses, the formats checked.
fn outputs(o: &OutputsSpec, c: &Checker) -> Result<Vec<Response>> {
    let mut responses = Vec::new();
    for (i, name) in o.responses.iter().enumerate() {
        let r = Response::from_name(name).ok_or_else(|| {
            let all: Vec<_> = Response::ALL.iter().map(|r| r.name()).collect();
            c.err(
                &format!("outputs.responses[{i}]"),
                format!("unknown response \"{name}\"; known: {}", all.join(", ")),
            )
        })?;
        responses.push(r);
    }
    for (i, f) in o.formats.iter().enumerate() {
        if !["npy", "csv", "mat", "png", "svg"].contains(&f.as_str()) {
            return Err(c.err(
                &format!("outputs.formats[{i}]"),
                format!("unknown format \"{f}\"; known: npy, csv, mat, png, svg"),
            ));
        }
    }
    Ok(responses)
}

fn spectral(
    s: &SpectralSpec,
    fs: f64,
    samples: usize,
    f_max: f64,
    c: &Checker,
) -> Result<SpectralPlan> {
    let o = welch_options(s, fs, samples)
        .map_err(|(field, reason)| c.err(&format!("spectral.{field}"), reason))?;
    let band = match s.band {
        Some([lo, hi]) => {
            c.non_negative("spectral.band", lo)?;
            if hi <= lo || !hi.is_finite() {
                return Err(c.err("spectral.band", format!("needs lo < hi (got [{lo}, {hi}])")));
            }
            (lo, hi)
        }
        None => (0.0, f_max),
    };
    Ok(SpectralPlan {
        options: o,
        band,
        lines: None,
    })
}

fn spring(s: &SpringSpec, c: &Checker) -> Result<Spring<f64>> {
    let kind = match s.kind {
        SpringKind::Linear => "linear",
        SpringKind::Table => "table",
    };
    unused_keys(
        "spring",
        kind,
        &[
            ("rate", s.rate.is_some(), &["linear"]),
            ("compression", s.compression.is_some(), &["table"]),
            ("force", s.force.is_some(), &["table"]),
        ],
        c,
    )?;
    let scale = c.positive("spring.scale", s.scale)?;
    let curve = match s.kind {
        SpringKind::Linear => SpringCurve::Linear {
            rate: scale
                * c.positive("spring.rate", c.required("spring.rate", s.rate, "linear")?)?,
        },
        SpringKind::Table => {
            let x = s
                .compression
                .as_ref()
                .ok_or_else(|| c.err("spring.compression", "is required for kind = \"table\""))?;
            let f = s
                .force
                .as_ref()
                .ok_or_else(|| c.err("spring.force", "is required for kind = \"table\""))?;
            c.points("spring.force", x, f, "spring.compression")?;
            if f.windows(2).any(|w| w[1] <= w[0]) {
                return Err(c.err(
                    "spring.force",
                    "must strictly increase with compression (a flat segment has no equilibrium)",
                ));
            }
            SpringCurve::Table(PiecewiseLinear::new(
                x.clone(),
                f.iter().map(|v| v * scale).collect(),
            ))
        }
    };
    let bump_stop = match &s.bump_stop {
        Some(b) => Some(BumpStop {
            gap: c.non_negative("spring.bump_stop.gap", b.gap)?,
            stiffness: c.positive("spring.bump_stop.stiffness", b.stiffness)?,
            progression: c.non_negative("spring.bump_stop.progression", b.progression)?,
        }),
        None => None,
    };
    let hard_limit = match &s.hard_limit {
        Some(h) => {
            let compression = c.finite("spring.hard_limit.compression", h.compression)?;
            if let Some(b) = &bump_stop {
                if compression <= b.gap {
                    return Err(c.err(
                        "spring.hard_limit.compression",
                        format!("must lie beyond the bump-stop gap ({} m)", b.gap),
                    ));
                }
            }
            Some(HardLimit {
                compression,
                stiffness: c.positive("spring.hard_limit.stiffness", h.stiffness)?,
            })
        }
        None => None,
    };
    let rebound_stop = match &s.rebound_stop {
        Some(r) => {
            let compression = c.finite("spring.rebound_stop.compression", r.compression)?;
            // It engages below its compression: at or beyond a stop that engages above, both
            // would push at once.
            for (what, at) in [
                ("bump-stop gap", bump_stop.as_ref().map(|b| b.gap)),
                ("hard limit", hard_limit.as_ref().map(|h| h.compression)),
            ] {
                if let Some(at) = at {
                    if compression >= at {
                        return Err(c.err(
                            "spring.rebound_stop.compression",
                            format!(
                                "{compression} m is at or beyond the {what} ({at} m): the rebound stop engages below its compression, so it must lie below every stop in compression"
                            ),
                        ));
                    }
                }
            }
            Some(ReboundStop {
                compression,
                stiffness: c.positive("spring.rebound_stop.stiffness", r.stiffness)?,
            })
        }
        None => None,
    };
    Ok(Spring {
        curve,
        bump_stop,
        hard_limit,
        rebound_stop,
        offset: 0.0,
    })
}

fn branch(field: &str, b: &DamperBranch, c: &Checker) -> Result<()> {
    c.points(
        &format!("{field}.force"),
        &b.velocity,
        &b.force,
        &format!("{field}.velocity"),
    )?;
    if b.velocity[0] <= 0.0 {
        return Err(c.err(
            &format!("{field}.velocity"),
            "velocities are magnitudes: must be positive (the origin is implied)",
        ));
    }
    if b.force[0] < 0.0 {
        return Err(c.err(
            &format!("{field}.force"),
            "forces are magnitudes: must not be negative",
        ));
    }
    Ok(())
}

fn table(
    field: &str,
    comp: &DamperBranch,
    reb: &DamperBranch,
    scale: f64,
    c: &Checker,
) -> Result<PiecewiseLinear<f64>> {
    branch(&format!("{field}compression"), comp, c)?;
    branch(&format!("{field}rebound"), reb, c)?;
    Ok(signed_table(&comp.velocity, &comp.force, &reb.velocity, &reb.force).scaled(scale))
}

fn damper(d: &DamperSpec, c: &Checker) -> Result<Damper<f64>> {
    let kind = match d.kind {
        DamperKind::Linear => "linear",
        DamperKind::Bilinear => "bilinear",
        DamperKind::Table => "table",
        DamperKind::Adjustable => "adjustable",
    };
    unused_keys(
        "damper",
        kind,
        &[
            ("coefficient", d.coefficient.is_some(), &["linear"]),
            ("c_low", d.c_low.is_some(), &["bilinear"]),
            ("c_high", d.c_high.is_some(), &["bilinear"]),
            ("knee_velocity", d.knee_velocity.is_some(), &["bilinear"]),
            ("compression", d.compression.is_some(), &["table"]),
            ("rebound", d.rebound.is_some(), &["table"]),
            ("soft", d.soft.is_some(), &["adjustable"]),
            ("firm", d.firm.is_some(), &["adjustable"]),
            ("control", d.control.is_some(), &["adjustable"]),
        ],
        c,
    )?;
    let scale = c.non_negative("damper.scale", d.scale)?;
    let mut control = None;
    let curve = match d.kind {
        DamperKind::Linear => DamperCurve::Linear {
            coefficient: scale
                * c.non_negative(
                    "damper.coefficient",
                    c.required("damper.coefficient", d.coefficient, "linear")?,
                )?,
        },
        DamperKind::Bilinear => {
            let v_knee = c.positive("damper.knee_velocity", d.knee_velocity.unwrap_or(0.2))?;
            DamperCurve::Bilinear {
                c_low: scale
                    * c.non_negative(
                        "damper.c_low",
                        c.required("damper.c_low", d.c_low, "bilinear")?,
                    )?,
                c_high: scale
                    * c.non_negative(
                        "damper.c_high",
                        c.required("damper.c_high", d.c_high, "bilinear")?,
                    )?,
                v_knee,
            }
        }
        DamperKind::Table => {
            let comp = d
                .compression
                .as_ref()
                .ok_or_else(|| c.err("damper.compression", "is required for kind = \"table\""))?;
            let reb = d
                .rebound
                .as_ref()
                .ok_or_else(|| c.err("damper.rebound", "is required for kind = \"table\""))?;
            DamperCurve::Table(table("damper.", comp, reb, scale, c)?)
        }
        DamperKind::Adjustable => {
            let soft = d
                .soft
                .as_ref()
                .ok_or_else(|| c.err("damper.soft", "is required for kind = \"adjustable\""))?;
            let firm = d
                .firm
                .as_ref()
                .ok_or_else(|| c.err("damper.firm", "is required for kind = \"adjustable\""))?;
            let k = d
                .control
                .ok_or_else(|| c.err("damper.control", "is required for kind = \"adjustable\""))?;
            for (name, v) in [("initial", k.initial), ("command", k.command)] {
                let f = format!("damper.control.{name}");
                c.finite(&f, v)?;
                if !(0.0..=1.0).contains(&v) {
                    return Err(c.err(&f, format!("must lie in [0, 1] (got {v})")));
                }
            }
            control = Some(Control {
                initial: k.initial,
                command: k.command,
                step_time: c.non_negative("damper.control.step_time", k.step_time)?,
                response_time: c.positive("damper.control.response_time", k.response_time)?,
            });
            DamperCurve::Adjustable {
                soft: table("damper.soft.", &soft.compression, &soft.rebound, scale, c)?,
                firm: table("damper.firm.", &firm.compression, &firm.rebound, scale, c)?,
            }
        }
    };
    let hysteresis = match &d.hysteresis {
        Some(h) => Some(Hysteresis {
            time_constant: c.positive("damper.hysteresis.time_constant", h.time_constant)?,
        }),
        None => None,
    };
    let friction = match &d.friction {
        Some(f) => Some(Friction {
            force: c.non_negative("damper.friction.force", f.force)?,
            smoothing_velocity: c
                .positive("damper.friction.smoothing_velocity", f.smoothing_velocity)?,
        }),
        None => None,
    };
    Ok(Damper {
        curve,
        hysteresis,
        friction,
        control,
    })
}

/// A key of `section` that the `kind` in use ignores is an error (it would be silently
/// dropped): each entry is the key, whether the file sets it, and the kinds that read it.
pub(super) fn unused_keys(
    section: &str,
    kind: &str,
    keys: &[(&str, bool, &[&str])],
    c: &Checker,
) -> Result<()> {
    for (key, given, kinds) in keys {
        if *given && !kinds.contains(&kind) {
            return Err(c.err(
                &format!("{section}.{key}"),
                format!(
                    "is not read by kind = \"{kind}\" (only by {}): remove it or change the kind",
                    kinds
                        .iter()
                        .map(|k| format!("\"{k}\""))
                        .collect::<Vec<_>>()
                        .join(", ")
                ),
            ));
        }
    }
    Ok(())
}

/// The checks of a whole file that no single variant's plan makes: the name (it becomes
/// `out/<name>`), the recorded variant indices (`variants` of them), the comparison band.
pub fn check_file(spec: &SweepSpec, src: &Source, variants: usize) -> Result<()> {
    let c = Checker { src };
    let name = spec.name.as_str();
    if name.trim().is_empty() {
        return Err(c.err("name", "is empty"));
    }
    if name == "."
        || name == ".."
        || name.contains(['/', '\\', '\0'])
        || std::path::Path::new(name).is_absolute()
    {
        return Err(c.err(
            "name",
            format!(
                "\"{name}\" is not a plain name: it becomes the directory out/<name>, so it may not hold '/', '\\' or be \".\" or \"..\" (set `output` for another directory)"
            ),
        ));
    }
    for (j, &i) in spec.outputs.record.iter().enumerate() {
        if i >= variants {
            return Err(c.err(
                &format!("outputs.record[{j}]"),
                format!(
                    "variant {i} does not exist: the sweep has {variants} variant{} (0 to {})",
                    if variants == 1 { "" } else { "s" },
                    variants - 1
                ),
            ));
        }
    }
    if let Some([lo, hi]) = spec.outputs.compare_band {
        c.non_negative("outputs.compare_band", lo)?;
        if !(hi > lo && hi.is_finite()) {
            return Err(c.err(
                "outputs.compare_band",
                format!("needs 0 <= lo < hi in Hz (got [{lo}, {hi}])"),
            ));
        }
    }
    Ok(())
}

/// The implicit realization axis of a multisine of `realizations > 1`: appended to the file's
/// axes as `excitation.realization = 0..R-1` (unless the file sweeps it itself), so each
/// random-phase draw is a variant and the best linear approximation averages over that axis.
pub fn add_realization_axis(spec: &mut SweepSpec, src: &Source) -> Result<()> {
    let e = &spec.excitation;
    if e.kind != ExcitationKind::Multisine {
        return Ok(());
    }
    let r = e.realizations.unwrap_or(1);
    if r == 0 {
        return Err(src.invalid("excitation.realizations", "must be at least 1"));
    }
    if r > budget::MAX_AXIS_VALUES as usize {
        return Err(src.invalid(
            "excitation.realizations",
            format!("{r} are beyond the limit of {}", budget::MAX_AXIS_VALUES),
        ));
    }
    if e.realization.is_some() {
        return Err(src.invalid(
            "excitation.realization",
            "is set by the implicit realization axis: give realizations instead",
        ));
    }
    if r > 1
        && !spec
            .axis
            .iter()
            .any(|a| a.parameter == "excitation.realization")
    {
        spec.axis.push(super::spec::AxisSpec {
            parameter: REALIZATION_AXIS.into(),
            range: None,
            log_range: None,
            values: Some((0..r).map(|i| i as f64).collect()),
            samples: None,
        });
    }
    Ok(())
}

/// The parameter of the implicit realization axis of a multisine.
pub const REALIZATION_AXIS: &str = "excitation.realization";

/// Welch options from a `[spectral]` table (or the `estimate` command's flags) for a signal of
/// `samples` samples at `fs` (Hz). An error names the key (`resolution`, `window`, ...) and why.
pub fn welch_options(
    s: &SpectralSpec,
    fs: f64,
    samples: usize,
) -> std::result::Result<WelchOptions, (&'static str, String)> {
    if let Some(n) = s.nfft {
        if n > budget::MAX_NFFT {
            return Err((
                "nfft",
                format!("{n} samples are beyond the limit of {}", budget::MAX_NFFT),
            ));
        }
    }
    // through the same resolution as `frfsweep estimate`'s flags: explicit options override a
    // preset's defaults, `symmetric` applies to the default window too
    let preset: Option<crate::spectral::Preset> = parse_name("preset", &s.preset)?;
    if let Some(df) = s.resolution {
        if !(df > 0.0 && df.is_finite()) {
            return Err(("resolution", format!("must be positive (got {df})")));
        }
    }
    let request = crate::spectral::WelchRequest {
        preset,
        resolution: s.resolution,
        segment_length: s.segment_length,
        // without a preset the sweep's default overlap is 0.5 of the segment
        overlap: s.overlap.or(preset.is_none().then_some(0.5)),
        noverlap: None,
        nfft: s.nfft,
        window: parse_name("window", &s.window)?,
        symmetric: s.symmetric,
        detrend: parse_name("detrend", &s.detrend)?,
    };
    request.resolve(fs, samples).map_err(|e| {
        (
            e.option,
            format!(
                "{} (the signal holds {samples} samples at {fs} Hz)",
                e.error
            ),
        )
    })
}

/// A named option of a `[spectral]` table (`preset`, `window`, `detrend`), parsed; the error
/// names `field`.
fn parse_name<T: std::str::FromStr<Err = crate::spectral::SpectralError>>(
    field: &'static str,
    name: &Option<String>,
) -> std::result::Result<Option<T>, (&'static str, String)> {
    name.as_deref()
        .map(str::parse::<T>)
        .transpose()
        .map_err(|e: crate::spectral::SpectralError| (field, e.to_string()))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::spectral::{Symmetry, WindowKind};

    fn spectral(toml_text: &str) -> SpectralSpec {
        toml::from_str(toml_text).unwrap()
    }

    #[test]
    fn spectral_tables_resolve_as_the_estimate_command_does() {
        // `symmetric` alone makes the default Hann symmetric (it used to be ignored)
        let o = welch_options(
            &spectral("resolution = 0.5\nsymmetric = true"),
            1000.0,
            20_000,
        )
        .unwrap();
        assert_eq!(o.window.kind, WindowKind::Hann);
        assert_eq!(o.window.symmetry, Symmetry::Symmetric);
        assert_eq!((o.nperseg, o.noverlap), (2000, 1000));
        // the defaults are the sweep's: periodic Hann, half overlap
        let o = welch_options(&spectral("segment_length = 101"), 1000.0, 20_000).unwrap();
        assert_eq!(o.window.symmetry, Symmetry::Periodic);
        assert_eq!(o.noverlap, 50);
        // explicit options override the preset's defaults (they used to be ignored)
        let p = welch_options(&spectral("preset = \"tfestimate\""), 1000.0, 9_000).unwrap();
        let o = welch_options(
            &spectral("preset = \"tfestimate\"\noverlap = 0.75\nwindow = \"hann\""),
            1000.0,
            9_000,
        )
        .unwrap();
        assert_eq!(p.window.kind, WindowKind::Hamming);
        assert_eq!(o.window.kind, WindowKind::Hann);
        assert_eq!(o.nperseg, p.nperseg);
        assert_eq!(o.noverlap, (0.75 * p.nperseg as f64).round() as usize);
        // a bad name is refused naming its key
        let e = welch_options(&spectral("window = \"blackman\""), 1000.0, 20_000).unwrap_err();
        assert_eq!(e.0, "window");
        let e = welch_options(&spectral("resolution = -1.0"), 1000.0, 20_000).unwrap_err();
        assert_eq!(e.0, "resolution");
    }
}
