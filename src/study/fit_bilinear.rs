//! `frfsweep fit bilinear`: the symmetric bilinear damper (paper Fig. 12) whose FRFs best
//! match the reference, by batched grid refinement (paper Sec. 7.4, Fig. 13), next to the
//! bilinear damper fitted to the reference's static force-velocity table.
//!
//! # The bilinear damper
//!
//! ```text
//! F(v) = c_low v                                  |v| <= v_k
//! F(v) = sign(v) (c_low v_k + c_high (|v| - v_k))  |v| >  v_k
//!      = c_low a(v) + c_high b(v),   a = clamp(v, -v_k, v_k),  b = v - a
//! ```
//!
//! # FRF fit (grid refinement)
//!
//! Level 0 is a `n × n` grid over the `c_low` and `c_high` ranges (`× n` knees when the knee
//! is searched too). Each later level is a 5-point grid per dimension centred on the best point
//! so far, with the step halved (never below the fine step: 10 N s/m, 0.005 m/s); the search
//! stops when every step is at its fine value and a level no longer moves the best point.
//! Every level is one sweep (axes `damper.c_low`, `damper.c_high`, `damper.knee_velocity`). The
//! objective is the residual of [`super::frf`] over one band (whole band by default).
//!
//! # Static fit
//!
//! Least squares on the table's points `(v_i, F_i)` (both branches, signed: a symmetric model
//! fitted to an asymmetric table), for a fixed knee a linear problem in `(c_low, c_high)`:
//!
//! ```text
//! minimise Σ_i (F_i - c_low a(v_i) - c_high b(v_i))²
//!   [Σa²  Σab] [c_low ]   [Σ a F]
//!   [Σab  Σb²] [c_high] = [Σ b F]
//! ```
//!
//! and for a free knee the best of a 0.005 m/s grid of knees.

use super::fit_linear::{reference_frf, round, run_candidates, Measured};
use super::fit_output;
use super::frf::{self, Band, Bands, FrfSet};
use super::output::{StudyDir, Table};
use super::{fmt, since};
use crate::error::{Error, Result};
use crate::model::{DamperCurve, Response};
use crate::plot::{self, Format, HeatMap, LinePlot, LineStyle, XySeries};
use crate::sweep::SweepFile;
use serde_json::json;
use std::path::PathBuf;
use std::time::Instant;

/// Options of the bilinear fit.
#[derive(Debug, Clone)]
pub struct FitBilinearOptions {
    /// Reference (or model, with `measured`).
    pub file: SweepFile,
    /// Measured histories as the reference.
    pub measured: Option<Measured>,
    /// `c_low` range of level 0 (N s/m).
    pub c_low: (f64, f64),
    /// `c_high` range of level 0 (N s/m).
    pub c_high: (f64, f64),
    /// Knee velocity (m/s): fixed, or `Some(range)` searched.
    pub knee: f64,
    /// Knee range to search (m/s); `None` keeps `knee` fixed.
    pub knee_range: Option<(f64, f64)>,
    /// Level-0 points per dimension (≥ 2).
    pub coarse_points: usize,
    /// Final step of the coefficients (N s/m).
    pub fine_step: f64,
    /// Final step of the knee (m/s).
    pub knee_step: f64,
    /// Band of the objective.
    pub objective: Band,
    /// Half-width ratio of the resonance bands.
    pub band_ratio: f64,
    /// Output directory.
    pub out: PathBuf,
    /// Figure formats.
    pub formats: Vec<Format>,
}

/// A symmetric bilinear damper.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Bilinear {
    /// Low-speed coefficient (N s/m).
    pub c_low: f64,
    /// High-speed coefficient (N s/m).
    pub c_high: f64,
    /// Knee velocity (m/s).
    pub knee: f64,
}

impl Bilinear {
    /// Force (N) at compression velocity `v` (m/s).
    pub fn force(&self, v: f64) -> f64 {
        let a = v.clamp(-self.knee, self.knee);
        self.c_low * a + self.c_high * (v - a)
    }

    /// Its `[damper]` table.
    pub fn table(&self) -> toml::Table {
        let mut d = toml::Table::new();
        d.insert("kind".into(), toml::Value::String("bilinear".into()));
        d.insert("c_low".into(), toml::Value::Float(self.c_low));
        d.insert("c_high".into(), toml::Value::Float(self.c_high));
        d.insert("knee_velocity".into(), toml::Value::Float(self.knee));
        d
    }
}

/// The static least-squares fit.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct StaticFit {
    /// The fitted damper.
    pub damper: Bilinear,
    /// RMS force error over the points (N).
    pub rms_error: f64,
}

/// Least squares of a symmetric bilinear characteristic with knee `knee` (m/s) through the
/// points `(v, F)` (m/s, N); `None` when the points do not determine both slopes.
pub fn static_fit(points: &[(f64, f64)], knee: f64) -> Option<StaticFit> {
    if knee.is_nan() || knee <= 0.0 {
        return None;
    }
    let (mut saa, mut sab, mut sbb, mut saf, mut sbf) = (0.0, 0.0, 0.0, 0.0, 0.0);
    for &(v, f) in points {
        let a = v.clamp(-knee, knee);
        let b = v - a;
        saa += a * a;
        sab += a * b;
        sbb += b * b;
        saf += a * f;
        sbf += b * f;
    }
    let det = saa * sbb - sab * sab;
    if det.is_nan() || det.abs() <= 1e-12 * (saa * sbb).max(1e-300) {
        return None;
    }
    let c_low = (saf * sbb - sbf * sab) / det;
    let c_high = (saa * sbf - sab * saf) / det;
    let d = Bilinear {
        c_low,
        c_high,
        knee,
    };
    let sse: f64 = points.iter().map(|&(v, f)| (f - d.force(v)).powi(2)).sum();
    Some(StaticFit {
        damper: d,
        rms_error: (sse / points.len() as f64).sqrt(),
    })
}

/// The static fit with the knee searched on a 0.005 m/s grid over the table's velocity span.
pub fn static_fit_free_knee(points: &[(f64, f64)]) -> Option<StaticFit> {
    let vmax = points.iter().map(|p| p.0.abs()).fold(0.0, f64::max);
    let mut best: Option<StaticFit> = None;
    let mut k = 0.005;
    while k < vmax {
        if let Some(f) = static_fit(points, k) {
            if best.is_none_or(|b| f.rms_error < b.rms_error) {
                best = Some(f);
            }
        }
        k = round(k + 0.005);
    }
    best
}

/// The points of a damper's static characteristic (table points, or sampled for the other
/// curves), signed: compression velocity (m/s), force (N). Scale is already applied.
pub fn characteristic_points(curve: &DamperCurve<f64>) -> Vec<(f64, f64)> {
    match curve {
        DamperCurve::Table(t) => t.x().iter().copied().zip(t.y().iter().copied()).collect(),
        DamperCurve::Adjustable { soft, .. } => soft
            .x()
            .iter()
            .copied()
            .zip(soft.y().iter().copied())
            .collect(),
        _ => {
            let d = crate::model::Damper {
                curve: curve.clone(),
                hysteresis: None,
                friction: None,
                control: None,
            };
            (-20..=20)
                .map(|i| {
                    let v = i as f64 * 0.05;
                    (v, d.static_force(v, 0.0))
                })
                .collect()
        }
    }
}

/// One evaluated candidate.
#[derive(Debug, Clone, PartialEq)]
pub struct Candidate {
    /// The damper.
    pub damper: Bilinear,
    /// Refinement level (0 = coarse grid).
    pub level: usize,
    /// Residual per band (dB), in [`Band::ALL`] order.
    pub residual: [f64; 3],
}

/// What the search found.
#[derive(Debug, Clone)]
pub struct BilinearSearch {
    /// Bands used.
    pub bands: Bands,
    /// Band of the objective.
    pub objective: Band,
    /// The best candidate.
    pub best: Candidate,
    /// Every candidate, level by level.
    pub candidates: Vec<Candidate>,
    /// Level-0 grid: `c_low` values, `c_high` values (for the heat map).
    pub level0: (Vec<f64>, Vec<f64>),
    /// The reference FRFs.
    pub reference: FrfSet,
    /// FRFs of the best candidate.
    pub best_frf: FrfSet,
    /// Static fit at the search's knee, and with a free knee (`None` when the reference has no
    /// table or the points do not determine it).
    pub static_fit: Option<StaticFit>,
    /// Static fit with the knee searched.
    pub static_fit_free_knee: Option<StaticFit>,
    /// Residual per band of the static pair (dB), and its FRFs.
    pub static_residual: Option<([f64; 3], FrfSet)>,
    /// The reference's static characteristic points.
    pub points: Vec<(f64, f64)>,
    /// Sweeps run and variants simulated.
    pub sweeps: usize,
    /// Variants simulated.
    pub variants: usize,
    /// Wall time (s).
    pub seconds: f64,
}

fn values(center: f64, step: f64, half: i32, min: f64) -> Vec<f64> {
    let mut v: Vec<f64> = (-half..=half)
        .map(|k| round(center + k as f64 * step))
        .filter(|&x| x >= min)
        .collect();
    if v.is_empty() {
        v.push(round(center.max(min)));
    }
    v.dedup();
    v
}

/// Runs the grid refinement (no files written).
pub fn search(o: &FitBilinearOptions) -> Result<BilinearSearch> {
    let t0 = Instant::now();
    check_options(o)?;
    let reference = reference_frf(&o.file, o.measured.as_ref())?;
    let (plan, bands) = fit_output::reference_bands(&o.file, o.band_ratio)?;
    let ob = Band::ALL
        .iter()
        .position(|&b| b == o.objective)
        .expect("a band");

    let mut r = Refinement::new(o);
    let level0 = (r.grid[0].clone(), r.grid[1].clone());
    let mut candidates: Vec<Candidate> = Vec::new();
    let mut best: Option<(Candidate, FrfSet)> = None;
    let mut sweeps = 0;
    for level in 0..40 {
        let sets = r.run(o, level)?;
        sweeps += 1;
        let before = best.as_ref().map(|b| b.0.damper);
        for (damper, s) in sets {
            let residual = s
                .as_ref()
                .map(|s| residuals(&reference, s, &bands))
                .unwrap_or([f64::NAN; 3]);
            let c = Candidate {
                damper,
                level,
                residual,
            };
            if let Some(s) = s {
                if residual[ob].is_finite()
                    && best
                        .as_ref()
                        .is_none_or(|b| residual[ob] < b.0.residual[ob])
                {
                    best = Some((c.clone(), s));
                }
            }
            candidates.push(c);
        }
        let Some((b, _)) = &best else {
            return Err(Error::Other(
                "no bilinear candidate could be compared with the reference (all diverged?)".into(),
            ));
        };
        if r.at_fine() && level > 0 && before == Some(b.damper) {
            break;
        }
        r.refine(o, &b.damper);
    }
    let (best, best_frf) = best.expect("set above");
    let points = characteristic_points(&plan.car.damper.curve);
    let sf = static_fit(&points, best.damper.knee);
    let sf_free = static_fit_free_knee(&points);
    let static_residual = match &sf {
        Some(f) if f.damper.c_low >= 0.0 && f.damper.c_high >= 0.0 => {
            let (_, sets) = run_candidates(&o.file, "bilinear, static fit", f.damper.table(), &[])?;
            sweeps += 1;
            sets.into_iter()
                .next()
                .flatten()
                .map(|s| (residuals(&reference, &s, &bands), s))
        }
        _ => None,
    };
    let variants = 1 + candidates.len() + usize::from(static_residual.is_some());
    Ok(BilinearSearch {
        bands,
        objective: o.objective,
        best,
        candidates,
        level0,
        reference,
        best_frf,
        static_fit: sf,
        static_fit_free_knee: sf_free,
        static_residual,
        points,
        sweeps,
        variants,
        seconds: since(t0),
    })
}

/// Refuses a reference of several variants, empty or negative ranges, a knee that is not a
/// positive velocity, and steps or point counts out of range.
fn check_options(o: &FitBilinearOptions) -> Result<()> {
    fit_output::check_one_variant(&o.file)?;
    let check = |flag: &str, (lo, hi): (f64, f64)| -> Result<()> {
        if lo.is_finite() && hi.is_finite() && lo >= 0.0 && hi > lo {
            Ok(())
        } else {
            Err(Error::Other(format!(
                "{flag}: need 0 <= from < to (got {lo}, {hi})"
            )))
        }
    };
    check("--c-low", o.c_low)?;
    check("--c-high", o.c_high)?;
    if let Some(k) = o.knee_range {
        check("--knee-range", k)?;
        if k.0 <= 0.0 {
            return Err(Error::Other(
                "--knee-range: the knee must be positive".into(),
            ));
        }
    } else if !(o.knee > 0.0 && o.knee.is_finite()) {
        return Err(Error::Other(format!(
            "--knee must be a positive velocity in m/s (got {})",
            o.knee
        )));
    }
    if o.coarse_points < 2 || o.coarse_points > 100 {
        return Err(Error::Other(format!(
            "--coarse-points must be 2..100 (got {})",
            o.coarse_points
        )));
    }
    if !(o.fine_step > 0.0 && o.knee_step > 0.0) {
        return Err(Error::Other(
            "--fine-step and --knee-step must be positive".into(),
        ));
    }
    Ok(())
}

/// The residual (dB) of `set` against the reference in each band, in [`Band::ALL`] order.
fn residuals(reference: &FrfSet, set: &FrfSet, bands: &Bands) -> [f64; 3] {
    let mut r = [f64::NAN; 3];
    for (b, band) in Band::ALL.iter().enumerate() {
        r[b] = frf::residual(reference, set, bands.get(*band)).total;
    }
    r
}

/// The grid of the refinement's current level: c_low, c_high (N s/m) and knee (m/s) values,
/// their steps and final steps; the knee searched only with a knee range (`dims` 3).
struct Refinement {
    grid: [Vec<f64>; 3],
    step: [f64; 3],
    fine: [f64; 3],
    dims: usize,
}

impl Refinement {
    /// Level 0: `coarse_points` values over each range.
    fn new(o: &FitBilinearOptions) -> Self {
        let n = o.coarse_points;
        let lin = |(lo, hi): (f64, f64)| -> Vec<f64> {
            (0..n)
                .map(|i| round(lo + (hi - lo) * i as f64 / (n - 1) as f64))
                .collect()
        };
        Self {
            step: [
                (o.c_low.1 - o.c_low.0) / (n - 1) as f64,
                (o.c_high.1 - o.c_high.0) / (n - 1) as f64,
                o.knee_range
                    .map(|k| (k.1 - k.0) / (n - 1) as f64)
                    .unwrap_or(0.0),
            ],
            fine: [o.fine_step, o.fine_step, o.knee_step],
            grid: [
                lin(o.c_low),
                lin(o.c_high),
                o.knee_range.map(lin).unwrap_or_else(|| vec![o.knee]),
            ],
            dims: if o.knee_range.is_some() { 3 } else { 2 },
        }
    }

    /// Runs the level's grid in one sweep: each damper with its FRF set (`None` if diverged).
    fn run(&self, o: &FitBilinearOptions, level: usize) -> Result<Vec<(Bilinear, Option<FrfSet>)>> {
        let mut axes: Vec<(&str, Vec<f64>)> = vec![
            ("damper.c_low", self.grid[0].clone()),
            ("damper.c_high", self.grid[1].clone()),
        ];
        if self.dims == 3 {
            axes.push(("damper.knee_velocity", self.grid[2].clone()));
        }
        let first = Bilinear {
            c_low: self.grid[0][0],
            c_high: self.grid[1][0],
            knee: self.grid[2][0],
        };
        let (file, sets) = run_candidates(
            &o.file,
            &format!("bilinear, level {level}"),
            first.table(),
            &axes,
        )?;
        Ok(sets
            .into_iter()
            .enumerate()
            .map(|(i, s)| {
                let p = file.parameters(i);
                let damper = Bilinear {
                    c_low: p[0],
                    c_high: p[1],
                    knee: if self.dims == 3 { p[2] } else { o.knee },
                };
                (damper, s)
            })
            .collect())
    }

    /// Whether every searched dimension is at its final step.
    fn at_fine(&self) -> bool {
        (0..self.dims).all(|d| self.step[d] <= self.fine[d] + 1e-12)
    }

    /// The next level: half the step (at least the final one) about the best damper so far.
    fn refine(&mut self, o: &FitBilinearOptions, best: &Bilinear) {
        let centre = [best.c_low, best.c_high, best.knee];
        let (step, fine) = (&mut self.step, &self.fine);
        for d in 0..self.dims {
            let half = if step[d] <= fine[d] + 1e-12 { 1 } else { 2 };
            step[d] = (step[d] / 2.0).max(fine[d]);
            // At the fine step the grid snaps to multiples of it (round reported values).
            let c = if step[d] <= fine[d] + 1e-12 {
                (centre[d] / fine[d]).round() * fine[d]
            } else {
                centre[d]
            };
            self.grid[d] = values(c, step[d], half, if d == 2 { fine[2] } else { 0.0 });
        }
        if self.dims == 2 {
            self.grid[2] = vec![o.knee];
        }
    }
}

/// Runs the search and writes its directory.
pub fn run(o: &FitBilinearOptions) -> Result<BilinearSearch> {
    let s = search(o)?;
    write(o, &s)?;
    Ok(s)
}

/// Writes the search's directory: candidates, the dampers table, the level-0 residual map,
/// figures and `fit.json`.
fn write(o: &FitBilinearOptions, s: &BilinearSearch) -> Result<()> {
    let mut d = StudyDir::create(&o.out, &o.formats)?;
    write_candidates(&mut d, s)?;
    d.table(dampers_table(s));
    if o.knee_range.is_none() {
        write_level0_map(&mut d, s)?;
    }
    plot_fig13(&mut d, s)?;
    if !s.points.is_empty() {
        plot_characteristics(&mut d, s)?;
    }
    let summary = summary_json(s);
    d.json("fit.json", &summary)?;
    d.finish(
        "fit-bilinear",
        "Bilinear damper fit (paper Sec. 7.4, Figs. 12-13)",
        summary,
    )?;
    Ok(())
}

/// `candidates.csv`: every damper run, its level and residual per band.
fn write_candidates(d: &mut StudyDir, s: &BilinearSearch) -> Result<()> {
    let mut header: Vec<String> = ["c_low", "c_high", "knee_velocity", "level"]
        .map(String::from)
        .to_vec();
    for b in Band::ALL {
        header.push(format!("residual_{}_db", b.name()));
    }
    d.csv(
        "candidates.csv",
        &header,
        s.candidates.iter().map(|c| {
            let mut row = vec![
                c.damper.c_low,
                c.damper.c_high,
                c.damper.knee,
                c.level as f64,
            ];
            row.extend(c.residual);
            row
        }),
    )
}

/// The FRF fit and the static fits with their residuals per band.
fn dampers_table(s: &BilinearSearch) -> Table {
    let b = &s.best;
    let mut t = Table::new(
        format!(
            "Bilinear dampers (objective: residual over the {})",
            s.objective.describe()
        ),
        &[
            "model",
            "c_low [N s/m]",
            "c_high [N s/m]",
            "knee [m/s]",
            "sprung band [dB]",
            "unsprung band [dB]",
            "whole band [dB]",
        ],
    );
    t.row(vec![
        "FRF fit (grid refinement)".into(),
        fmt(b.damper.c_low),
        fmt(b.damper.c_high),
        fmt(b.damper.knee),
        fmt(b.residual[0]),
        fmt(b.residual[1]),
        fmt(b.residual[2]),
    ]);
    if let Some(f) = &s.static_fit {
        let r = s
            .static_residual
            .as_ref()
            .map(|x| x.0)
            .unwrap_or([f64::NAN; 3]);
        t.row(vec![
            "static least squares, same knee".into(),
            fmt(f.damper.c_low),
            fmt(f.damper.c_high),
            fmt(f.damper.knee),
            fmt(r[0]),
            fmt(r[1]),
            fmt(r[2]),
        ]);
    }
    if let Some(f) = &s.static_fit_free_knee {
        t.row(vec![
            "static least squares, knee fitted".into(),
            fmt(f.damper.c_low),
            fmt(f.damper.c_high),
            fmt(f.damper.knee),
            "-".into(),
            "-".into(),
            "-".into(),
        ]);
    }
    t
}

/// `level0_residual.npy` and `residual_map`: the objective's residual over the level-0 grid
/// (c_low across, c_high up), NaN where not run.
fn write_level0_map(d: &mut StudyDir, s: &BilinearSearch) -> Result<()> {
    let (xs, ys) = &s.level0;
    let mut z = vec![f64::NAN; xs.len() * ys.len()];
    let ob = Band::ALL
        .iter()
        .position(|&x| x == s.objective)
        .unwrap_or(2);
    for c in s.candidates.iter().filter(|c| c.level == 0) {
        if let (Some(i), Some(j)) = (
            xs.iter().position(|&x| x == c.damper.c_low),
            ys.iter().position(|&y| y == c.damper.c_high),
        ) {
            z[j * xs.len() + i] = c.residual[ob];
        }
    }
    d.npy("level0_residual.npy", &[ys.len(), xs.len()], &z)?;
    d.plot("residual_map", |out| {
        plot::heatmap(
            out,
            &HeatMap {
                title: format!(
                    "Bilinear damper: residual over the {}",
                    s.objective.describe()
                ),
                x: xs.clone(),
                y: ys.clone(),
                z: z.clone(),
                x_label: crate::run::names::axis_label("damper.c_low"),
                y_label: crate::run::names::axis_label("damper.c_high"),
                z_label: "Residual [dB]".into(),
                log_x: false,
                log_y: false,
                log_z: true,
                outlines: vec![],
            },
        )
    })
}

/// Fig. 13 in kind, per response: the reference, the FRF fit and the static fit.
fn plot_fig13(d: &mut StudyDir, s: &BilinearSearch) -> Result<()> {
    let b = &s.best;
    for (k, resp) in s.reference.responses.iter().enumerate() {
        let mut series = vec![fit_output::reference_series(&s.reference, k)];
        series.extend(fit_output::fitted_series(
            &s.best_frf,
            *resp,
            format!(
                "bilinear {} / {} N s/m (FRF fit)",
                fmt(b.damper.c_low),
                fmt(b.damper.c_high)
            ),
            LineStyle::Dashed,
        ));
        if let (Some((_, set)), Some(f)) = (&s.static_residual, &s.static_fit) {
            series.extend(fit_output::fitted_series(
                set,
                *resp,
                format!(
                    "bilinear {} / {} N s/m (static fit)",
                    fmt(f.damper.c_low),
                    fmt(f.damper.c_high)
                ),
                LineStyle::Solid,
            ));
        }
        fit_output::plot_fit(
            d,
            &format!("fig13_{}", resp.name()),
            "Nonlinear vs bilinear damper",
            *resp,
            series,
        )?;
    }
    Ok(())
}

/// `characteristics`: force against velocity of the reference's table and the fits.
fn plot_characteristics(d: &mut StudyDir, s: &BilinearSearch) -> Result<()> {
    let b = &s.best;
    let vmax = s.points.iter().map(|p| p.0.abs()).fold(0.0, f64::max);
    let v: Vec<f64> = (0..=200)
        .map(|i| -vmax + 2.0 * vmax * i as f64 / 200.0)
        .collect();
    let mut series = vec![XySeries::new(
        "reference static characteristic",
        s.points.iter().map(|p| p.0).collect(),
        s.points.iter().map(|p| p.1).collect(),
    )];
    series.push(
        XySeries::new(
            "bilinear, FRF fit",
            v.clone(),
            v.iter().map(|&x| b.damper.force(x)).collect(),
        )
        .style(LineStyle::Dashed),
    );
    if let Some(f) = &s.static_fit {
        series.push(XySeries::new(
            "bilinear, static fit",
            v.clone(),
            v.iter().map(|&x| f.damper.force(x)).collect(),
        ));
    }
    d.plot("characteristics", |out| {
        plot::lines(
            out,
            &LinePlot {
                title: "Damper force against compression velocity".into(),
                x_label: "Compression velocity [m/s]".into(),
                y_label: "Force [N] (resisting compression positive)".into(),
                series,
                log_x: false,
                log_y: false,
                bands: vec![],
            },
        )
    })
}

/// `fit.json` and the manifest's summary.
fn summary_json(s: &BilinearSearch) -> serde_json::Value {
    let b = &s.best;
    let damper_json = |x: &Bilinear| json!({"c_low_n_s_per_m": x.c_low, "c_high_n_s_per_m": x.c_high, "knee_velocity_m_per_s": x.knee});
    json!({
        "reference": s.reference.label,
        "responses": s.reference.responses.iter().map(|r: &Response| r.name()).collect::<Vec<_>>(),
        "objective_band": s.objective.name(),
        "bands_hz": {"sprung": [s.bands.sprung.0, s.bands.sprung.1], "unsprung": [s.bands.unsprung.0, s.bands.unsprung.1], "whole": [s.bands.whole.0, s.bands.whole.1]},
        "frf_fit": damper_json(&b.damper),
        "frf_fit_residual_db": {"sprung": b.residual[0], "unsprung": b.residual[1], "whole": b.residual[2]},
        "static_fit": s.static_fit.map(|f| json!({"damper": damper_json(&f.damper), "rms_force_error_n": f.rms_error})),
        "static_fit_residual_db": s.static_residual.as_ref().map(|r| json!({"sprung": r.0[0], "unsprung": r.0[1], "whole": r.0[2]})),
        "static_fit_free_knee": s.static_fit_free_knee.map(|f| json!({"damper": damper_json(&f.damper), "rms_force_error_n": f.rms_error})),
        "static_fit_method": "least squares on the table points, both branches signed, symmetric model",
        "levels": s.candidates.iter().map(|c| c.level).max().unwrap_or(0) + 1,
        "sweeps": s.sweeps,
        "variants_simulated": s.variants,
        "seconds": s.seconds,
    })
}
