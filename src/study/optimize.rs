//! `frfsweep optimize`: comfort, road holding and rattle space of every damper of a parameter
//! grid over a set of road conditions, and the Pareto front of comfort against road holding.
//!
//! # Metrics per variant and condition
//!
//! ```text
//! comfort        a_rms = RMS z̈_M                          (m/s²)
//!                a_w   = sqrt(∫ |W_k(f)|² G_aa(f) df)      (m/s², ISO 2631-1 W_k, see [`super::iso2631`])
//! road holding   ΔF_rms / W = RMS ΔF_t / ((M + m) g)       (1)
//!                EU    = EUSAMA index of the same car       (%, one 0-25 Hz test per damper)
//! rattle space   peak |z_m - z_M|, RMS (z_m - z_M)         (m, about static)
//!                bump-stop contact time = fraction × measured duration (s)
//! ```
//!
//! `G_aa` is the Welch PSD of the sprung acceleration, accumulated while the run integrates
//! (memory independent of duration). The run keeps H1, H2 of the response against the road;
//! since `H1 = P_xy / P_xx` and `H2 = P_yy / P_xy*`, `|H1| |H2| P_xx = P_yy` exactly, and the
//! road's `P_xx` is the same Welch estimate of the (known, deterministic) road input.
//!
//! # Pareto front
//!
//! Both objectives are minimised: comfort (`a_w`, or `a_rms` without weighting) and road
//! holding (`ΔF_rms / W`, or `-EU`). A feasible variant (rattle-space limits met, not
//! diverged) is on the front when no other feasible variant is at least as good in both and
//! better in one ([`pareto_front`]). With several conditions, each has its front, and a
//! combined front ranks the mean over conditions of each metric divided by its median over
//! the variants of that condition.

use super::eusama;
use super::iso2631;
use super::{fmt, since};
use crate::error::{Error, Result};
use crate::excitation::Excitation;
use crate::model::Response;
use crate::plot::Format;
use crate::sweep::spec::ExcitationKind;
use crate::sweep::SweepFile;
use std::path::PathBuf;
use std::time::Instant;

/// Indices of the non-dominated points among the `feasible` ones, minimising both
/// coordinates, in order of increasing first coordinate. Exact duplicates of a front point
/// are on the front too (neither dominates the other). `O(n log n)`.
pub fn pareto_front(points: &[(f64, f64)], feasible: &[bool]) -> Vec<usize> {
    let mut idx: Vec<usize> = (0..points.len())
        .filter(|&i| {
            feasible.get(i).copied().unwrap_or(false)
                && points[i].0.is_finite()
                && points[i].1.is_finite()
        })
        .collect();
    idx.sort_by(|&a, &b| {
        points[a]
            .0
            .total_cmp(&points[b].0)
            .then(points[a].1.total_cmp(&points[b].1))
    });
    let mut front = Vec::new();
    let mut best: Option<(f64, f64)> = None;
    for i in idx {
        let (x, y) = points[i];
        match best {
            None => {
                front.push(i);
                best = Some((x, y));
            }
            Some((bx, by)) => {
                if y < by {
                    front.push(i);
                    best = Some((x, y));
                } else if y == by && x == bx {
                    front.push(i);
                }
            }
        }
    }
    front
}

/// Indices of the non-dominated rows of `points` (any number of objectives, all minimised;
/// rows with a non-finite value excluded). `O(n²)`: the reference for [`pareto_front`].
pub fn non_dominated(points: &[Vec<f64>]) -> Vec<usize> {
    let ok = |p: &Vec<f64>| p.iter().all(|v| v.is_finite());
    let dominates = |a: &Vec<f64>, b: &Vec<f64>| {
        a.iter().zip(b).all(|(x, y)| x <= y) && a.iter().zip(b).any(|(x, y)| x < y)
    };
    (0..points.len())
        .filter(|&i| ok(&points[i]) && !points.iter().any(|q| ok(q) && dominates(q, &points[i])))
        .collect()
}

/// The road-holding objective.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum RoadHolding {
    /// RMS dynamic tire load over static load (minimised).
    Rms,
    /// EUSAMA index (maximised).
    Eusama,
}

/// One road condition: a label and the excitation keys it sets.
#[derive(Debug, Clone, PartialEq)]
pub struct Condition {
    /// E.g. `class C, 20 m/s`.
    pub label: String,
    /// Dotted keys and values.
    pub sets: Vec<(String, toml::Value)>,
}

/// Options of the command.
#[derive(Debug, Clone)]
pub struct OptimizeOptions {
    /// The damper grid (axes) on a base excitation (`iso8608`, or any kind with an amplitude).
    pub file: SweepFile,
    /// ISO 8608 classes (`A`..`H`); empty: the file's.
    pub classes: Vec<String>,
    /// Speeds (m/s); empty: the file's.
    pub speeds: Vec<f64>,
    /// Excitation amplitudes (m) for non-road excitations; empty: the file's.
    pub amplitudes: Vec<f64>,
    /// ISO 2631-1 `W_k` weighting of the comfort metric.
    pub weighting: bool,
    /// Run the EUSAMA test on every damper.
    pub eusama: bool,
    /// Road-holding objective.
    pub road_holding: RoadHolding,
    /// Limit on the peak suspension deflection (m).
    pub max_deflection: Option<f64>,
    /// Limit on the bump-stop contact fraction (1).
    pub max_bump_stop: Option<f64>,
    /// Welch resolution of the comfort PSD (Hz).
    pub resolution: f64,
    /// Variants per EUSAMA chunk.
    pub chunk: usize,
    /// Variants integrated at once per road condition (0: [`road_batch`]'s default, a block of
    /// 64 variants per core). Memory grows with it, not with the number of variants.
    pub batch: usize,
    /// Output directory.
    pub out: PathBuf,
    /// Figure formats.
    pub formats: Vec<Format>,
}

/// Metrics of one variant under one condition.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Metrics {
    /// RMS sprung acceleration (m/s²).
    pub a_rms: f64,
    /// `W_k`-weighted RMS sprung acceleration (m/s²), NaN without weighting.
    pub a_w: f64,
    /// RMS dynamic tire load over static load (1).
    pub tire_load_ratio: f64,
    /// EUSAMA index (%), NaN when not run.
    pub eu_percent: f64,
    /// Peak suspension deflection about static (m).
    pub deflection_peak: f64,
    /// RMS suspension deflection (m).
    pub deflection_rms: f64,
    /// Bump-stop contact fraction (1).
    pub bump_stop_fraction: f64,
    /// Bump-stop contact time (s).
    pub bump_stop_time: f64,
    /// Lift-off fraction (1).
    pub lift_off_fraction: f64,
    /// Whether the run diverged.
    pub diverged: bool,
}

/// What the optimisation found.
#[derive(Debug, Clone)]
pub struct OptimizeReport {
    /// The conditions.
    pub conditions: Vec<Condition>,
    /// `metrics[c][i]`: condition `c`, variant `i`.
    pub metrics: Vec<Vec<Metrics>>,
    /// Feasibility per condition and variant.
    pub feasible: Vec<Vec<bool>>,
    /// Front per condition (variant indices).
    pub fronts: Vec<Vec<usize>>,
    /// Combined front (several conditions), else the first condition's.
    pub combined_front: Vec<usize>,
    /// Variants per condition.
    pub variants: usize,
    /// RK4 steps over everything.
    pub variant_steps: u64,
    /// Wall time (s).
    pub seconds: f64,
}

/// Variants integrated at once per road condition: `batch`, or for 0 one block of 64 variants
/// per core (every core busy with full SIMD blocks). Each variant's finished Welch accumulator
/// is a few segments per channel (about 270 kB at the default 0.25 Hz and 500 Hz output rate),
/// so a batch of 128 holds about 35 MB.
pub fn road_batch(batch: usize) -> usize {
    if batch > 0 {
        batch
    } else {
        64 * rayon::current_num_threads().max(1)
    }
}

fn conditions(o: &OptimizeOptions) -> Result<Vec<Condition>> {
    let e = &o.file.spec.excitation;
    if e.kind == ExcitationKind::Iso8608 {
        if !o.amplitudes.is_empty() {
            return Err(Error::Other(
                "--amplitude is for non-road excitations; an iso8608 road takes --class and --speed"
                    .into(),
            ));
        }
        let classes = if o.classes.is_empty() {
            vec![e.class.clone().unwrap_or_default()]
        } else {
            o.classes.clone()
        };
        let speeds = if o.speeds.is_empty() {
            vec![e.speed.unwrap_or(f64::NAN)]
        } else {
            o.speeds.clone()
        };
        let mut out = Vec::new();
        for c in &classes {
            for &v in &speeds {
                if !(v > 0.0 && v.is_finite()) {
                    return Err(Error::Other(format!(
                        "--speed must be positive in m/s (got {v})"
                    )));
                }
                out.push(Condition {
                    label: format!("class {c}, {} m/s", fmt(v)),
                    sets: vec![
                        ("excitation.class".into(), toml::Value::String(c.clone())),
                        ("excitation.speed".into(), toml::Value::Float(v)),
                    ],
                });
            }
        }
        Ok(out)
    } else {
        if !o.classes.is_empty() || !o.speeds.is_empty() {
            return Err(Error::Other(
                "--class and --speed need excitation.kind = \"iso8608\" in the file".into(),
            ));
        }
        if o.amplitudes.is_empty() {
            return Ok(vec![Condition {
                label: "as in the file".into(),
                sets: vec![],
            }]);
        }
        o.amplitudes
            .iter()
            .map(|&a| {
                if a > 0.0 && a.is_finite() {
                    Ok(Condition {
                        label: format!("amplitude {} mm", fmt(1000.0 * a)),
                        sets: vec![("excitation.amplitude".into(), toml::Value::Float(a))],
                    })
                } else {
                    Err(Error::Other(format!(
                        "--amplitude must be positive in m (got {a})"
                    )))
                }
            })
            .collect()
    }
}

/// The road's Welch PSD on the run's output samples (the same samples the spectral observer
/// sees: every decimated step from `measure_start`).
fn road_psd(plan: &crate::sweep::Plan) -> Result<crate::spectral::Psd> {
    let s = plan
        .spectral
        .as_ref()
        .ok_or_else(|| Error::Other("internal: no spectral plan".into()))?;
    let dt_out = plan.dt * plan.decimation as f64;
    let last = plan.steps / plan.decimation as u64;
    let x: Vec<f64> = (0..=last)
        .map(|m| (m * plan.decimation as u64) as f64 * plan.dt)
        .filter(|&t| t >= plan.measure_start - 1e-12)
        .map(|t| plan.excitation.eval(t).z)
        .collect();
    let _ = dt_out;
    Ok(crate::spectral::welch(&x, &s.options)?)
}

/// The one-sided PSD of response index `k` of a variant: `|H1| |H2| P_xx` on the variant's
/// band, with the road PSD `pxx` on the full grid.
pub fn response_psd(
    s: &crate::run::results::SpectralFrf,
    k: usize,
    road: &crate::spectral::Psd,
) -> (Vec<f64>, Vec<f64>) {
    let offset = road
        .freqs
        .iter()
        .position(|&f| s.freqs.first().is_some_and(|&g| (f - g).abs() < 1e-9))
        .unwrap_or(0);
    let psd = (0..s.freqs.len())
        .map(|j| {
            let p = s.h1[k][j].norm() * s.h2[k][j].norm() * road.pxx[offset + j];
            if p.is_finite() {
                p
            } else {
                0.0
            }
        })
        .collect();
    (s.freqs.clone(), psd)
}

fn condition_file(o: &OptimizeOptions, c: &Condition) -> Result<SweepFile> {
    let name = format!("{} [{}]", o.file.source.name, c.label);
    super::derive(&o.file, &name, |t| {
        for (k, v) in &c.sets {
            super::set_value(t, k, v.clone())?;
        }
        let mut out = match t.remove("outputs") {
            Some(toml::Value::Table(x)) => x,
            _ => toml::Table::new(),
        };
        out.remove("record");
        out.remove("histogram");
        out.insert(
            "responses".into(),
            toml::Value::Array(
                ["sprung_acceleration", "tire_force", "suspension_deflection"]
                    .map(|s| toml::Value::String(s.into()))
                    .to_vec(),
            ),
        );
        t.insert("outputs".into(), toml::Value::Table(out));
        t.remove("spectral");
        if o.weighting {
            let mut s = toml::Table::new();
            s.insert("resolution".into(), toml::Value::Float(o.resolution));
            s.insert("overlap".into(), toml::Value::Float(0.5));
            s.insert("window".into(), toml::Value::String("hann".into()));
            s.insert("detrend".into(), toml::Value::String("constant".into()));
            // W_k band-limits at 0.4 and 100 Hz; above 100 Hz it is under 0.09 and falling.
            s.insert("band".into(), super::floats(&[0.0, 100.0]));
            t.insert("spectral".into(), toml::Value::Table(s));
        }
        Ok(())
    })
}

fn eusama_file(o: &OptimizeOptions) -> Result<SweepFile> {
    let f = super::derive(&o.file, &format!("{} [EUSAMA]", o.file.source.name), |t| {
        let mut e = toml::Table::new();
        e.insert("kind".into(), toml::Value::String("eusama".into()));
        e.insert("amplitude".into(), toml::Value::Float(0.003));
        e.insert("duration".into(), toml::Value::Float(25.0));
        t.insert("excitation".into(), toml::Value::Table(e));
        t.remove("spectral");
        Ok(())
    })?;
    eusama::prepare(&f, None, None)
}

/// Runs every condition (and the EUSAMA test) and writes the directory.
pub fn run(o: &OptimizeOptions) -> Result<OptimizeReport> {
    let t0 = Instant::now();
    check_options(o)?;
    let conds = conditions(o)?;
    let n = o.file.len();
    let mut steps = 0u64;
    let eu: Vec<f64> = if o.eusama {
        let f = eusama_file(o)?;
        let (r, _) = eusama::evaluate(&f, o.chunk, 0.25, &[])?;
        steps += (f.plan(0)?.steps) * n as u64;
        r.iter().map(|x| x.eu_percent).collect()
    } else {
        vec![f64::NAN; n]
    };
    let mut metrics = Vec::new();
    for c in &conds {
        metrics.push(condition_metrics(o, c, &eu, &mut steps)?);
    }
    let feasible: Vec<Vec<bool>> = metrics
        .iter()
        .map(|ms| ms.iter().map(|m| is_feasible(o, m)).collect())
        .collect();
    let obj = |m: &Metrics| objectives(o, m);
    let fronts: Vec<Vec<usize>> = metrics
        .iter()
        .zip(&feasible)
        .map(|(ms, fe)| pareto_front(&ms.iter().map(obj).collect::<Vec<_>>(), fe))
        .collect();
    let combined_points = combined(&metrics, &obj);
    let combined_feasible: Vec<bool> = (0..n).map(|i| feasible.iter().all(|f| f[i])).collect();
    let combined_front = if conds.len() > 1 {
        pareto_front(&combined_points, &combined_feasible)
    } else {
        fronts[0].clone()
    };
    let report = OptimizeReport {
        conditions: conds,
        metrics,
        feasible,
        fronts,
        combined_front,
        variants: n,
        variant_steps: steps,
        seconds: since(t0),
    };
    super::optimize_output::write(o, &report, &combined_points, &obj)?;
    Ok(OptimizeReport {
        seconds: since(t0),
        ..report
    })
}

/// Rejects limits and options that make no sense before anything runs.
fn check_options(o: &OptimizeOptions) -> Result<()> {
    if let Some(d) = o.max_deflection {
        if d.is_nan() || d <= 0.0 {
            return Err(Error::Other(format!(
                "--max-deflection must be positive in m (got {d})"
            )));
        }
    }
    if let Some(b) = o.max_bump_stop {
        if !(0.0..=1.0).contains(&b) {
            return Err(Error::Other(format!(
                "--max-bump-stop is a fraction in [0, 1] (got {b})"
            )));
        }
    }
    if o.road_holding == RoadHolding::Eusama && !o.eusama {
        return Err(Error::Other(
            "--road-holding eusama needs the EUSAMA test (drop --no-eusama)".into(),
        ));
    }
    if !(o.resolution > 0.0 && o.resolution.is_finite()) {
        return Err(Error::Other(format!(
            "--resolution must be positive in Hz (got {})",
            o.resolution
        )));
    }
    Ok(())
}

/// Whether a variant converged and keeps within the deflection and bump-stop limits.
fn is_feasible(o: &OptimizeOptions, m: &Metrics) -> bool {
    !m.diverged
        && o.max_deflection.is_none_or(|d| m.deflection_peak <= d)
        && o.max_bump_stop.is_none_or(|b| m.bump_stop_fraction <= b)
}

/// The two objectives of a variant, smaller better: comfort (a_w or a_rms, m/s²) and road
/// holding (RMS tire load ratio, 1, or -EU, %).
fn objectives(o: &OptimizeOptions, m: &Metrics) -> (f64, f64) {
    (
        if o.weighting { m.a_w } else { m.a_rms },
        match o.road_holding {
            RoadHolding::Rms => m.tire_load_ratio,
            RoadHolding::Eusama => -m.eu_percent,
        },
    )
}

/// Where the sprung acceleration, tire force and suspension deflection are among a plan's
/// reported responses.
fn metric_responses(plan: &crate::sweep::Plan) -> (usize, usize, usize) {
    let k = |r: Response| {
        plan.responses
            .iter()
            .position(|&x| x == r)
            .expect("reported")
    };
    (
        k(Response::SprungAcceleration),
        k(Response::TireForce),
        k(Response::SuspensionDeflection),
    )
}

/// The metrics of every variant under condition `c`; adds the steps integrated to `steps`.
fn condition_metrics(
    o: &OptimizeOptions,
    c: &Condition,
    eu: &[f64],
    steps: &mut u64,
) -> Result<Vec<Metrics>> {
    let f = condition_file(o, c)?;
    if o.weighting {
        let fs = 1.0 / (f.plan(0)?.dt * f.plan(0)?.decimation as f64);
        if iso2631::WkFilter::new(fs).is_none() {
            return Err(f.source.invalid(
                "integration.output_rate",
                format!("{fs} Hz: the W_k weighting needs an output rate above 200 Hz (or pass --no-weighting)"),
            ));
        }
    }
    crate::run::progress::stage(&format!("roads: {}", c.label));
    let plan0 = f.plan(0)?;
    let psd = if o.weighting {
        Some(road_psd(&plan0)?)
    } else {
        None
    };
    let (ka, kf, kd) = metric_responses(&plan0);
    // One batch of variants at a time, each reduced to its metrics before the next batch:
    // neither the finished Welch accumulators nor the spectra of every variant are kept.
    let mut m = Vec::with_capacity(o.file.len());
    crate::run::simulate_batches(&f, road_batch(o.batch), |lo, results| {
        for (j, v) in results.iter().enumerate() {
            let i = lo + j;
            let p = f.plan(i)?;
            *steps += v.steps;
            let w = p.car.system()?.equilibrium.wheel_load;
            // A variant whose road differs from variant 0's (an axis on the road) gets its
            // own PSD.
            let own;
            let road = match (&psd, &plan0.excitation, &p.excitation) {
                (Some(ps), Excitation::Sampled(a), Excitation::Sampled(b))
                    if std::sync::Arc::ptr_eq(a, b) =>
                {
                    Some(ps)
                }
                (Some(ps), a, b) if a == b => Some(ps),
                (Some(_), _, _) => {
                    own = road_psd(&p)?;
                    Some(&own)
                }
                (None, _, _) => None,
            };
            let a_w = match (road, &v.spectra) {
                (Some(ps), Some(s)) => {
                    let (fr, g) = response_psd(s, ka, ps);
                    iso2631::weighted_rms_from_psd(&fr, &g, iso2631::wk_gain)
                }
                _ => f64::NAN,
            };
            let measured = p.duration() - p.measure_start;
            let diverged = !v.diverged_at.is_nan();
            m.push(Metrics {
                a_rms: v.rms[ka],
                a_w,
                tire_load_ratio: v.rms[kf] / w,
                eu_percent: eu[i],
                deflection_peak: v.peak[kd],
                deflection_rms: v.rms[kd],
                bump_stop_fraction: v.bump_stop_fraction,
                bump_stop_time: v.bump_stop_fraction * measured,
                lift_off_fraction: v.lift_off_fraction,
                diverged,
            });
        }
        Ok(())
    })?;
    Ok(m)
}

/// Mean over conditions of each objective divided by its median over the variants.
fn combined(metrics: &[Vec<Metrics>], obj: &dyn Fn(&Metrics) -> (f64, f64)) -> Vec<(f64, f64)> {
    let n = metrics[0].len();
    let median = |mut v: Vec<f64>| -> f64 {
        v.retain(|x| x.is_finite());
        if v.is_empty() {
            return f64::NAN;
        }
        v.sort_by(f64::total_cmp);
        v[v.len() / 2]
    };
    let mut out = vec![(0.0, 0.0); n];
    for ms in metrics {
        let pts: Vec<(f64, f64)> = ms.iter().map(obj).collect();
        let m0 = median(pts.iter().map(|p| p.0).collect()).abs();
        let m1 = median(pts.iter().map(|p| p.1).collect()).abs();
        for (o, p) in out.iter_mut().zip(&pts) {
            o.0 += p.0 / m0 / metrics.len() as f64;
            o.1 += p.1 / m1 / metrics.len() as f64;
        }
    }
    out
}
