//! `frfsweep analytic FILE`: the analytic Bode data of a sweep file's quarter car.
//!
//! A linear model (linear spring without stops, linear damper without hysteresis or friction,
//! bonded tire) is exact. Any other model is **linearised about static equilibrium**: the
//! spring's tangent stiffness at rest, the damper's slope through zero velocity (the mean of
//! the first compression and rebound slopes for a table; `c_low` for a bilinear damper), no
//! friction, no hysteresis, a bonded tire: the small-amplitude limit the nonlinear maps tend to.

use crate::analytic::{self, LinearQuarterCar};
use crate::error::{Error, Result};
use crate::model::{DamperCurve, QuarterCar};
use crate::output::{npy, write_csv};
use crate::plot::{self, BodePlot, Output, Series};
use crate::sweep::axis::linspace;
use crate::sweep::SweepFile;
use std::path::{Path, PathBuf};

/// Options of the command.
#[derive(Debug, Clone)]
pub struct AnalyticOptions {
    /// Output directory; default `<file's output>-analytic`.
    pub out: Option<PathBuf>,
    /// Lowest frequency (Hz).
    pub f_min: f64,
    /// Highest frequency (Hz).
    pub f_max: f64,
    /// Log-spaced points.
    pub points: usize,
}

/// What was written.
#[derive(Debug, Clone)]
pub struct AnalyticReport {
    /// The directory.
    pub out_dir: PathBuf,
    /// The linear model used.
    pub model: LinearQuarterCar,
    /// Whether the file's model is itself linear (else linearised).
    pub exact: bool,
    /// Undamped natural frequencies (Hz): body, wheel hop.
    pub natural_frequencies_hz: [f64; 2],
    /// Damping ratios (1).
    pub damping_ratios: [f64; 2],
}

/// The linear model of a car: exact if linear, else linearised about static equilibrium.
pub fn linear_model(car: &QuarterCar) -> Result<(LinearQuarterCar, bool)> {
    if let Some(l) = LinearQuarterCar::from_car(car) {
        return Ok((l, true));
    }
    let eq = car.system()?.equilibrium;
    let damping = match &car.damper.curve {
        DamperCurve::Linear { coefficient } => *coefficient,
        DamperCurve::Bilinear { c_low, .. } => *c_low,
        DamperCurve::Table(t) => 0.5 * (t.slope(1e-9) + t.slope(-1e-9)),
        DamperCurve::Adjustable { soft, firm } => {
            let u = car.damper.control.map(|c| c.initial).unwrap_or(0.0);
            let s = 0.5 * (soft.slope(1e-9) + soft.slope(-1e-9));
            let f = 0.5 * (firm.slope(1e-9) + firm.slope(-1e-9));
            s + u * (f - s)
        }
    };
    Ok((
        LinearQuarterCar {
            sprung_mass: car.sprung_mass,
            unsprung_mass: car.unsprung_mass,
            spring_rate: eq.spring_stiffness,
            damping,
            tire_stiffness: car.tire.stiffness,
            tire_damping: car.tire.damping,
        },
        false,
    ))
}

/// Writes `analytic.csv`, one `.npy` per quantity and Bode plots of every response.
pub fn run(file: &SweepFile, opts: &AnalyticOptions) -> Result<AnalyticReport> {
    if !(opts.f_min > 0.0 && opts.f_max > opts.f_min && opts.points >= 2) {
        return Err(Error::Other(format!(
            "--fmin {} --fmax {} --points {}: need 0 < fmin < fmax and at least 2 points",
            opts.f_min, opts.f_max, opts.points
        )));
    }
    let plan = file.plan(0)?;
    let (lin, exact) = linear_model(&plan.car)?;
    lin.validate()?;
    let dir = opts.out.clone().unwrap_or_else(|| {
        let base = file
            .spec
            .output
            .clone()
            .unwrap_or_else(|| format!("out/{}", file.spec.name));
        PathBuf::from(format!("{base}-analytic"))
    });
    std::fs::create_dir_all(&dir).map_err(|e| Error::io(&dir, e))?;
    let f: Vec<f64> = linspace(opts.f_min.ln(), opts.f_max.ln(), opts.points)
        .into_iter()
        .map(f64::exp)
        .collect();
    let frf = analytic::frf_all(&lin, &f);
    let mut header = vec!["frequency".to_string()];
    let mut cols: Vec<Vec<f64>> = vec![f.clone()];
    npy::write_f64(&dir.join("frequency.npy"), &[f.len()], &f)?;
    let formats = super::plot_formats(&file.spec.outputs.formats);
    let figures_skipped = plot::skipped(&formats);
    if let Some(line) = &figures_skipped {
        eprintln!("{line}");
    }
    for r in analytic::Response::ALL {
        let g = frf.gain(r);
        let p = frf.phase_unwrapped_rad(r);
        npy::write_f64(&dir.join(format!("gain_{}.npy", r.name())), &[f.len()], &g)?;
        npy::write_f64(&dir.join(format!("phase_{}.npy", r.name())), &[f.len()], &p)?;
        header.push(format!("gain_{}", r.name()));
        header.push(format!("phase_{}", r.name()));
        if !formats.is_empty() && figures_skipped.is_none() {
            plot::bode(
                Output::new(dir.join(format!("bode_{}", r.name()))).formats(&formats),
                &BodePlot {
                    title: format!(
                        "{}: analytic {} ({})",
                        file.spec.name,
                        r.name(),
                        if exact {
                            "linear model"
                        } else {
                            "linearised about static"
                        }
                    ),
                    x_label: "Frequency [Hz]".into(),
                    gain_label: format!("Gain [{}]", r.unit()),
                    series: vec![Series::new("analytic", f.clone(), g.clone()).phase(p.clone())],
                    log_gain: true,
                },
            )?;
        }
        cols.push(g);
        cols.push(p);
    }
    let rows = (0..f.len()).map(|i| cols.iter().map(|c| c[i]).collect::<Vec<f64>>());
    write_csv(&dir.join("analytic.csv"), &header, rows)?;
    let modes = analytic::modes::natural_modes(&lin);
    let report = AnalyticReport {
        out_dir: dir.clone(),
        model: lin,
        exact,
        natural_frequencies_hz: [modes[0].undamped_freq_hz, modes[1].undamped_freq_hz],
        damping_ratios: [modes[0].damping_ratio, modes[1].damping_ratio],
    };
    write_model(&dir, &report, figures_skipped.as_deref())?;
    Ok(report)
}

fn write_model(dir: &Path, r: &AnalyticReport, figures_skipped: Option<&str>) -> Result<()> {
    let text = serde_json::to_string_pretty(&serde_json::json!({
        "model": r.model,
        "exact": r.exact,
        "linearisation": if r.exact { "none: the model is linear" } else { "about static equilibrium: tangent spring stiffness, damper slope at zero velocity, no friction or hysteresis, bonded tire" },
        "natural_frequencies_hz": r.natural_frequencies_hz,
        "damping_ratios": r.damping_ratios,
        "phase": "rad, unwrapped along frequency",
        "figures_skipped": figures_skipped,
    }))
    .map_err(|e| Error::Other(e.to_string()))?;
    crate::output::write_string(&dir.join("model.json"), &text)
}
