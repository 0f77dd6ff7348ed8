//! `frfsweep eusama`: the EUSAMA suspension test (paper Sec. 5, Fig. 6) on every variant of a
//! sweep file: a plate under the wheel oscillates with 3 mm amplitude while its frequency
//! sweeps 0 → 25 Hz (or runs down from 25 Hz); the stand records the wheel load.
//!
//! # Index
//!
//! ```text
//! W      = (M + m) g                         static wheel load (N)
//! F_min  = min_t (W + ΔF_t(t))               smallest wheel load during the test (N, ≥ 0)
//! EU     = F_min / W · 100 %                 (EUSAMA road-adhesion index)
//! ```
//!
//! and the frequency at which `F_min` occurs (the plate's instantaneous frequency then).
//!
//! # From the tire-force FRF
//!
//! With `|H_Ft|` the dynamic tire force per metre of plate motion (N/m, Welch H1 of the
//! recorded history) and `A` the plate amplitude (m), a linear wheel sees a dynamic load of
//! amplitude `A · max_f |H_Ft(f)|`, so
//!
//! ```text
//! EU_FRF = max(0, W - A · max_f |H_Ft(f)|) / W · 100 %
//! ```
//!
//! (the paper's worked example: 333.3 kN/m × 3 mm = 999.9 N on 2500 N gives EU = 0.6). The two
//! agree for a linear wheel; lift-off, the damper's asymmetry and the sweep rate make them
//! differ.
//!
//! # Rating
//!
//! The bands used are those commonly quoted for EUSAMA test stands: EU ≥ 40 % good,
//! 20-40 % acceptable (weak), < 20 % poor. (We could not consult EUSAMA's own document; test
//! stand makers often split "good" further at 60 % "excellent".)
//!
//! # Run-down
//!
//! With `run_down` the plate starts at 25 Hz from rest; a stand is at 25 Hz in steady state
//! when its motor is switched off, so the first [`RUN_DOWN_SETTLE`] s (25 → 24 Hz) are not
//! measured unless the file sets `excitation.measure_start`.
//!
//! # Memory
//!
//! The minimum and its time need the history of each variant; variants run in chunks of
//! `chunk` (each chunk one batch), so memory is `chunk × duration × output rate` samples
//! whatever the number of variants.

use super::output::{StudyDir, Table};
use super::{fmt, since};
use crate::error::{Error, Result};
use crate::excitation::Excitation;
use crate::model::Response;
use crate::plot::{self, Format, LinePlot, LineStyle, XySeries};
use crate::spectral::WelchOptions;
use crate::sweep::spec::ExcitationKind;
use crate::sweep::SweepFile;
use serde_json::json;
use std::path::PathBuf;
use std::time::Instant;

/// Start-up skipped in a run-down test when the file sets no `excitation.measure_start` (s).
pub const RUN_DOWN_SETTLE: f64 = 1.0;

/// The lowest index rated good (%).
pub const GOOD_PERCENT: f64 = 40.0;
/// The lowest index rated acceptable (%); below it the test is failed (poor).
pub const ACCEPTABLE_PERCENT: f64 = 20.0;

/// EUSAMA rating band.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Rating {
    /// EU ≥ 40 %.
    Good,
    /// 20 % ≤ EU < 40 %.
    Acceptable,
    /// EU < 20 %.
    Poor,
}

impl Rating {
    /// The band of an index (%).
    pub fn of(eu_percent: f64) -> Self {
        if eu_percent >= GOOD_PERCENT {
            Rating::Good
        } else if eu_percent >= ACCEPTABLE_PERCENT {
            Rating::Acceptable
        } else {
            Rating::Poor
        }
    }

    /// Name.
    pub fn name(self) -> &'static str {
        match self {
            Rating::Good => "good",
            Rating::Acceptable => "acceptable (weak)",
            Rating::Poor => "poor",
        }
    }

    /// Whether the test is passed (good or acceptable).
    pub fn passes(self) -> bool {
        self != Rating::Poor
    }
}

/// The rating bands as shaded bands of a line plot whose y axis is an EUSAMA index or a
/// relative wheel load (%): poor below [`ACCEPTABLE_PERCENT`], acceptable up to
/// [`GOOD_PERCENT`], good above (as [`Rating::of`]).
pub fn rating_bands() -> Vec<plot::YBand> {
    vec![
        plot::YBand::new(
            format!("good (EU >= {} %)", fmt(GOOD_PERCENT)),
            GOOD_PERCENT,
            f64::INFINITY,
            (44, 160, 44),
        ),
        plot::YBand::new(
            format!(
                "acceptable ({}-{} %)",
                fmt(ACCEPTABLE_PERCENT),
                fmt(GOOD_PERCENT)
            ),
            ACCEPTABLE_PERCENT,
            GOOD_PERCENT,
            (255, 160, 0),
        ),
        plot::YBand::new(
            format!("poor (EU < {} %)", fmt(ACCEPTABLE_PERCENT)),
            f64::NEG_INFINITY,
            ACCEPTABLE_PERCENT,
            (230, 25, 25),
        ),
    ]
}

/// EUSAMA index (fraction, 0..1) from the peak tire-force FRF `peak_gain` (N/m), the plate
/// amplitude (m) and the static wheel load (N): `max(0, W - A |H|) / W`.
pub fn eu_from_frf(peak_gain: f64, amplitude: f64, static_load: f64) -> f64 {
    ((static_load - amplitude * peak_gain) / static_load).max(0.0)
}

/// EUSAMA index (fraction) from the minimum and static wheel loads (N).
pub fn eu_from_loads(min_load: f64, static_load: f64) -> f64 {
    (min_load / static_load).max(0.0)
}

/// The test result of one variant.
#[derive(Debug, Clone, PartialEq)]
pub struct EusamaResult {
    /// Variant index.
    pub variant: usize,
    /// Its axis values.
    pub parameters: Vec<f64>,
    /// Static wheel load `W` (N).
    pub static_load: f64,
    /// Smallest wheel load (N).
    pub min_load: f64,
    /// EU (%).
    pub eu_percent: f64,
    /// Time of the minimum (s).
    pub t_min: f64,
    /// Plate frequency at the minimum (Hz).
    pub f_min: f64,
    /// Largest wheel load (N).
    pub max_load: f64,
    /// Peak of the tire-force FRF (N/m).
    pub frf_peak: f64,
    /// Its frequency (Hz).
    pub frf_peak_hz: f64,
    /// EU from the FRF (%).
    pub eu_frf_percent: f64,
    /// Share of the test with the tire off the plate (1).
    pub lift_off_fraction: f64,
    /// Plate amplitude (m).
    pub amplitude: f64,
    /// Whether the run diverged (then the numbers are NaN).
    pub diverged: bool,
}

impl EusamaResult {
    /// Rating of the time-history index.
    pub fn rating(&self) -> Rating {
        Rating::of(self.eu_percent)
    }
}

/// A history kept for the figures: plate frequency (Hz) and wheel load (N) per sample, and the
/// tire-force FRF.
#[derive(Debug, Clone)]
pub struct Trace {
    /// Variant index.
    pub variant: usize,
    /// Plate frequency per sample (Hz).
    pub frequency: Vec<f64>,
    /// Wheel load per sample (N).
    pub load: Vec<f64>,
    /// FRF frequencies (Hz).
    pub frf_freqs: Vec<f64>,
    /// `|H_Ft|` (N/m).
    pub frf_gain: Vec<f64>,
}

/// The test file of `file`: EUSAMA excitation checked, the needed responses reported,
/// recording on, no spectral estimation or histogram.
pub fn prepare(
    file: &SweepFile,
    run_down: Option<bool>,
    amplitude: Option<f64>,
) -> Result<SweepFile> {
    if file.spec.excitation.kind != ExcitationKind::Eusama {
        return Err(file.source.invalid(
            "excitation.kind",
            "the EUSAMA study needs kind = \"eusama\" (3 mm plate swept 0-25 Hz)",
        ));
    }
    let down = run_down.or(file.spec.excitation.run_down).unwrap_or(false);
    super::derive(file, &file.source.name.clone(), |t| {
        if let Some(toml::Value::Table(e)) = t.get_mut("excitation") {
            if let Some(r) = run_down {
                e.insert("run_down".into(), toml::Value::Boolean(r));
            }
            if let Some(a) = amplitude {
                e.insert("amplitude".into(), toml::Value::Float(a));
            }
            // A stand runs at 25 Hz before its motor is switched off; ours starts there from
            // rest, so the first second (25 -> 24 Hz) is start-up and is not measured.
            if down && !e.contains_key("measure_start") {
                e.insert("measure_start".into(), toml::Value::Float(RUN_DOWN_SETTLE));
            }
        }
        t.remove("spectral");
        let mut o = match t.remove("outputs") {
            Some(toml::Value::Table(o)) => o,
            _ => toml::Table::new(),
        };
        o.remove("histogram");
        o.remove("record");
        o.insert(
            "responses".into(),
            toml::Value::Array(
                ["tire_force", "total_tire_force", "suspension_deflection"]
                    .map(|s| toml::Value::String(s.into()))
                    .to_vec(),
            ),
        );
        t.insert("outputs".into(), toml::Value::Table(o));
        Ok(())
    })
}

/// Runs the test on every variant of `file` (already [`prepare`]d), `chunk` variants at a
/// time; keeps the traces of the variants in `trace`. `resolution` (Hz) is the Welch
/// resolution of the tire-force FRF.
pub fn evaluate(
    file: &SweepFile,
    chunk: usize,
    resolution: f64,
    trace: &[usize],
) -> Result<(Vec<EusamaResult>, Vec<Trace>)> {
    if chunk == 0 {
        return Err(Error::Other("--chunk must be at least 1".into()));
    }
    if !(resolution > 0.0 && resolution.is_finite()) {
        return Err(Error::Other(format!(
            "--resolution must be positive (got {resolution} Hz)"
        )));
    }
    let n = file.len();
    let mut out = Vec::with_capacity(n);
    let mut traces = Vec::new();
    let mut start = 0;
    while start < n {
        let end = (start + chunk).min(n);
        let files: Vec<SweepFile> = (start..end)
            .map(|i| {
                let single = super::single_variant(file, i)?;
                super::derive(&single, &single.source.name.clone(), |t| {
                    if let Some(toml::Value::Table(o)) = t.get_mut("outputs") {
                        o.insert("record".into(), toml::Value::Array(vec![0.into()]));
                    }
                    Ok(())
                })
            })
            .collect::<Result<_>>()?;
        if start == 0 {
            crate::run::progress::stage_of("EUSAMA test", n as u64);
        }
        let results = super::simulate_many(&files)?;
        for (k, res) in results.into_iter().enumerate() {
            let i = start + k;
            let (r, t) = reduce(file, i, &res, resolution, trace.contains(&i))?;
            out.push(r);
            traces.extend(t);
        }
        start = end;
    }
    Ok((out, traces))
}

fn reduce(
    file: &SweepFile,
    i: usize,
    res: &crate::run::SweepResults,
    resolution: f64,
    keep: bool,
) -> Result<(EusamaResult, Option<Trace>)> {
    let plan = &res.plans[0];
    let v = &res.variants[0];
    let w = plan.car.system()?.equilibrium.wheel_load;
    let (chirp, amplitude) = match &plan.excitation {
        Excitation::Chirp(c) if !c.segments.is_empty() => (c.segments[0], c.segments[0].amplitude),
        _ => return Err(Error::Other("EUSAMA excitation is not a chirp".into())),
    };
    let nan = f64::NAN;
    let mut r = EusamaResult {
        variant: i,
        parameters: file.parameters(i),
        static_load: w,
        min_load: nan,
        eu_percent: nan,
        t_min: nan,
        f_min: nan,
        max_load: nan,
        frf_peak: nan,
        frf_peak_hz: nan,
        eu_frf_percent: nan,
        lift_off_fraction: v.lift_off_fraction,
        amplitude,
        diverged: !v.diverged_at.is_nan(),
    };
    let Some(h) = v.history.as_ref().filter(|_| !r.diverged) else {
        return Ok((r, None));
    };
    let mut best = (f64::INFINITY, nan);
    let mut max = f64::NEG_INFINITY;
    for s in h {
        let load = s.get(Response::TotalTireForce);
        if load < best.0 {
            best = (load, s.t);
        }
        max = max.max(load);
    }
    r.min_load = best.0.max(0.0);
    r.t_min = best.1;
    r.f_min = chirp.frequency_at(best.1);
    r.max_load = max;
    r.eu_percent = 100.0 * eu_from_loads(r.min_load, w);
    // Tire-force FRF from the history.
    let fs = 1.0 / (plan.dt * plan.decimation as f64);
    let x: Vec<f64> = h.iter().map(|s| s.road).collect();
    let y: Vec<f64> = h.iter().map(|s| s.get(Response::TireForce)).collect();
    let opts = WelchOptions::from_resolution(fs, resolution)?;
    if opts.validate(x.len()).is_ok() {
        let f = crate::spectral::estimate_frf(&x, &y, &opts)?;
        let top = chirp.start_frequency.max(chirp.end_frequency);
        let mut peak = (0.0, nan);
        for (j, &fq) in f.freqs.iter().enumerate() {
            let g = f.h1[j].norm();
            if fq >= 0.5 && fq <= top && g.is_finite() && g > peak.0 {
                peak = (g, fq);
            }
        }
        r.frf_peak = peak.0;
        r.frf_peak_hz = peak.1;
        r.eu_frf_percent = 100.0 * eu_from_frf(peak.0, amplitude, w);
        if keep {
            let band: Vec<usize> = (0..f.freqs.len())
                .filter(|&j| f.freqs[j] >= 0.5 && f.freqs[j] <= top)
                .collect();
            return Ok((
                r,
                Some(Trace {
                    variant: i,
                    frequency: h.iter().map(|s| chirp.frequency_at(s.t)).collect(),
                    load: h.iter().map(|s| s.get(Response::TotalTireForce)).collect(),
                    frf_freqs: band.iter().map(|&j| f.freqs[j]).collect(),
                    frf_gain: band.iter().map(|&j| f.h1[j].norm()).collect(),
                }),
            ));
        }
    }
    Ok((r, None))
}

/// Options of the command.
#[derive(Debug, Clone)]
pub struct EusamaOptions {
    /// Sweep file with `excitation.kind = "eusama"` (any axes: vehicles, dampers).
    pub file: SweepFile,
    /// Run down from 25 Hz instead of sweeping up (overrides the file).
    pub run_down: Option<bool>,
    /// Plate amplitude (m) (overrides the file).
    pub amplitude: Option<f64>,
    /// Welch resolution of the tire-force FRF (Hz).
    pub resolution: f64,
    /// Variants per chunk.
    pub chunk: usize,
    /// Variants drawn in the figures (at most).
    pub plot_variants: usize,
    /// Output directory.
    pub out: PathBuf,
    /// Figure formats.
    pub formats: Vec<Format>,
}

/// What the command found.
#[derive(Debug, Clone)]
pub struct EusamaReport {
    /// One per variant.
    pub results: Vec<EusamaResult>,
    /// Wall time (s).
    pub seconds: f64,
    /// Where it was written.
    pub out_dir: PathBuf,
}

/// Runs the test over the file's variants and writes the directory.
pub fn run(o: &EusamaOptions) -> Result<EusamaReport> {
    let t0 = Instant::now();
    let file = prepare(&o.file, o.run_down, o.amplitude)?;
    let pick = plotted_variants(file.len(), o.plot_variants);
    let (results, traces) = evaluate(&file, o.chunk, o.resolution, &pick)?;
    let mut d = StudyDir::create(&o.out, &o.formats)?;
    write_results_csv(&mut d, &file, &results)?;
    write_arrays(&mut d, &file, &results)?;
    d.table(results_table(&file, &results));
    // Figures: wheel load over plate frequency (the paper's Fig. 6), the tire-force FRFs, EU
    // over the axes.
    if !traces.is_empty() {
        plot_traces(&mut d, &file, &results, &traces)?;
    }
    let eu: Vec<f64> = results.iter().map(|r| r.eu_percent).collect();
    plot_eu_map(&mut d, &file, &eu)?;
    plot_eu_lines(&mut d, &file, &eu)?;
    let summary = summary_json(&file, &results, &eu, t0);
    d.json("eusama.json", &summary)?;
    let dir = d.finish("eusama", "EUSAMA test (paper Sec. 5, Fig. 6)", summary)?;
    Ok(EusamaReport {
        results,
        seconds: since(t0),
        out_dir: dir,
    })
}

/// The variants whose histories the figures show: all of `n` when at most `k`, else `k`
/// spread evenly from the first to the last.
fn plotted_variants(n: usize, k: usize) -> Vec<usize> {
    if n <= k {
        (0..n).collect()
    } else if k <= 1 {
        vec![0]
    } else {
        (0..k).map(|j| j * (n - 1) / (k - 1)).collect()
    }
}

/// The rating cell of a result: its rating's name, or `diverged`.
fn rating_cell(r: &EusamaResult) -> String {
    if r.diverged {
        "diverged".into()
    } else {
        r.rating().name().into()
    }
}

/// `eusama.csv`: every number of every variant, full precision.
fn write_results_csv(d: &mut StudyDir, file: &SweepFile, results: &[EusamaResult]) -> Result<()> {
    let mut header = vec!["variant".to_string()];
    header.extend(file.axes.iter().map(|a| a.parameter.clone()));
    header.extend(
        [
            "static_load_n",
            "min_load_n",
            "eu_percent",
            "rating",
            "f_min_hz",
            "t_min_s",
            "max_load_n",
            "frf_peak_n_per_m",
            "frf_peak_hz",
            "eu_frf_percent",
            "lift_off_fraction",
        ]
        .map(String::from),
    );
    let rows: Vec<Vec<String>> = results
        .iter()
        .map(|r| {
            let mut c = vec![r.variant.to_string()];
            c.extend(r.parameters.iter().map(|v| format!("{v:?}")));
            c.extend([
                format!("{:?}", r.static_load),
                format!("{:?}", r.min_load),
                format!("{:?}", r.eu_percent),
                rating_cell(r),
                format!("{:?}", r.f_min),
                format!("{:?}", r.t_min),
                format!("{:?}", r.max_load),
                format!("{:?}", r.frf_peak),
                format!("{:?}", r.frf_peak_hz),
                format!("{:?}", r.eu_frf_percent),
                format!("{:?}", r.lift_off_fraction),
            ]);
            c
        })
        .collect();
    d.text_csv("eusama.csv", &header, &rows)
}

/// EU (%), EU from the FRF (%) and the frequency of the minimum (Hz) over the grid.
fn write_arrays(d: &mut StudyDir, file: &SweepFile, results: &[EusamaResult]) -> Result<()> {
    let shape = super::grid::shape(file);
    type Array = (&'static str, fn(&EusamaResult) -> f64);
    let arrays: [Array; 3] = [
        ("eu_percent.npy", |r| r.eu_percent),
        ("eu_frf_percent.npy", |r| r.eu_frf_percent),
        ("f_min_hz.npy", |r| r.f_min),
    ];
    for (name, value) in arrays {
        d.npy(name, &shape, &results.iter().map(value).collect::<Vec<_>>())?;
    }
    Ok(())
}

/// The manifest's table: the first 200 variants, rounded.
fn results_table(file: &SweepFile, results: &[EusamaResult]) -> Table {
    let mut hdr: Vec<&str> = vec!["variant"];
    hdr.extend(file.axes.iter().map(|a| a.parameter.as_str()));
    hdr.extend([
        "W [N]",
        "F_min [N]",
        "EU [%]",
        "rating",
        "f at F_min [Hz]",
        "peak |H_Ft| [kN/m]",
        "at [Hz]",
        "EU from FRF [%]",
    ]);
    let mut t = Table::new(
        "EUSAMA test per variant (EU = F_min / W; bands: >= 40 % good, 20-40 % acceptable, < 20 % poor)",
        &hdr,
    );
    for r in results.iter().take(200) {
        let mut c = vec![r.variant.to_string()];
        c.extend(r.parameters.iter().map(|&v| fmt(v)));
        c.extend([
            fmt(r.static_load),
            fmt(r.min_load),
            fmt(r.eu_percent),
            rating_cell(r),
            fmt(r.f_min),
            fmt(r.frf_peak / 1000.0),
            fmt(r.frf_peak_hz),
            fmt(r.eu_frf_percent),
        ]);
        t.row(c);
    }
    t
}

/// A legend entry with names and units (`sprung mass = 250 kg`), as the run's figures: the
/// values of `axes` at variant `i`.
fn assignment(file: &SweepFile, axes: &[crate::sweep::Axis], i: usize) -> String {
    axes.iter()
        .zip(file.parameters(i))
        .map(|(a, v)| crate::run::names::assignment(&a.parameter, v))
        .collect::<Vec<_>>()
        .join(", ")
}

/// The legend entry of variant `i`: its axis values, `vehicle` without axes.
fn variant_label(file: &SweepFile, i: usize) -> String {
    if file.axes.is_empty() {
        "vehicle".to_string()
    } else {
        assignment(file, &file.axes, i)
    }
}

/// A line plot with linear axes.
fn line_plot(
    title: String,
    x_label: String,
    y_label: &str,
    series: Vec<XySeries>,
    bands: Vec<plot::YBand>,
) -> LinePlot {
    LinePlot {
        title,
        x_label,
        y_label: y_label.into(),
        series,
        log_x: false,
        log_y: false,
        bands,
    }
}

/// The figures of the recorded histories: one variant's wheel load (Fig. 6 in kind), the
/// smallest relative load per 1 % of the test, and the tire-force FRFs.
fn plot_traces(
    d: &mut StudyDir,
    file: &SweepFile,
    results: &[EusamaResult],
    traces: &[Trace],
) -> Result<()> {
    // Fig. 6 in kind: one variant's wheel load over the plate frequency.
    let t = &traces[traces.len() / 2];
    let w = results[t.variant].static_load;
    let fmax = t.frequency.iter().copied().fold(0.0, f64::max);
    let series = vec![
        XySeries::new(
            variant_label(file, t.variant),
            t.frequency.clone(),
            t.load.clone(),
        ),
        XySeries::new("static load", vec![0.0, fmax], vec![w, w]).style(LineStyle::Dashed),
    ];
    let title = format!(
        "EUSAMA test: wheel load, EU = {} %",
        fmt(results[t.variant].eu_percent)
    );
    let p = line_plot(
        title,
        "Plate frequency [Hz]".into(),
        "Wheel load [N]",
        series,
        vec![],
    );
    d.plot("wheel_load", |out| plot::lines(out, &p))?;
    // The smallest relative wheel load over 0.25 s windows: its minimum is EU.
    let series: Vec<XySeries> = traces
        .iter()
        .map(|t| relative_load_min(file, results[t.variant].static_load, t))
        .collect();
    let p = line_plot(
        "Smallest wheel load per 1 % of the test, relative to static".into(),
        "Plate frequency [Hz]".into(),
        "Wheel load / static load [%]",
        series,
        // its minimum is EU: the rating bands read off it
        rating_bands(),
    );
    d.plot("relative_load_min", |out| plot::lines(out, &p))?;
    let series: Vec<XySeries> = traces
        .iter()
        .map(|t| {
            XySeries::new(
                variant_label(file, t.variant),
                t.frf_freqs.clone(),
                t.frf_gain.clone(),
            )
        })
        .collect();
    let p = line_plot(
        "Dynamic tire force per metre of plate motion (Welch H1)".into(),
        "Frequency [Hz]".into(),
        "|H_Ft| [N/m]",
        series,
        vec![],
    );
    d.plot("tire_force_frf", |out| plot::lines(out, &p))
}

/// The smallest wheel load of a trace per 1 % of its samples, relative to the static load `w`
/// (N), over the mean plate frequency of each part.
fn relative_load_min(file: &SweepFile, w: f64, t: &Trace) -> XySeries {
    let n = (t.load.len() / 100).max(1);
    let (f, l): (Vec<f64>, Vec<f64>) = t
        .frequency
        .chunks(n)
        .zip(t.load.chunks(n))
        .filter(|(fc, _)| fc.len() == n)
        .map(|(fc, lc)| {
            (
                fc.iter().sum::<f64>() / fc.len() as f64,
                100.0 * lc.iter().copied().fold(f64::INFINITY, f64::min).max(0.0) / w,
            )
        })
        .unzip();
    XySeries::new(variant_label(file, t.variant), f, l)
}

/// EU over a two-axis grid with increasing axes, with the rating bands outlined.
fn plot_eu_map(d: &mut StudyDir, file: &SweepFile, eu: &[f64]) -> Result<()> {
    let Some(axes) = super::grid::map_axes(file) else {
        return Ok(());
    };
    // the rating bands: below 20 % poor, 20-40 % acceptable (Rating::of)
    let band = |label: String, below: f64, rgb| plot::Outline {
        label,
        cells: eu.iter().map(|&e| e < below).collect(),
        rgb,
    };
    let outlines = vec![
        band(
            format!("EU < {} % (acceptable or poor)", fmt(GOOD_PERCENT)),
            GOOD_PERCENT,
            (255, 255, 255),
        ),
        band(
            format!("EU < {} % (poor)", fmt(ACCEPTABLE_PERCENT)),
            ACCEPTABLE_PERCENT,
            (230, 25, 25),
        ),
    ];
    let map = super::grid::heatmap(
        "EUSAMA index [%]".into(),
        axes,
        eu.to_vec(),
        "EU [%]".into(),
        outlines,
    );
    d.plot("eu_map", |out| plot::heatmap(out, &map))
}

/// EU over the grid's last axis, one line per value of the others (at most 8), with the
/// rating bands.
fn plot_eu_lines(d: &mut StudyDir, file: &SweepFile, eu: &[f64]) -> Result<()> {
    if file.axes.is_empty() || !file.is_grid() {
        return Ok(());
    }
    let a0 = &file.axes[file.axes.len() - 1];
    let groups = file.len() / a0.values.len();
    let series: Vec<XySeries> = (0..groups.min(8))
        .map(|g| {
            let idx: Vec<usize> = (0..a0.values.len())
                .map(|k| g * a0.values.len() + k)
                .collect();
            let lab = if groups > 1 {
                // every axis but the last, which is the x axis
                assignment(file, &file.axes[..file.axes.len() - 1], idx[0])
            } else {
                "EU".into()
            };
            let scale = crate::run::names::quantity(&a0.parameter).scale;
            let x = a0.values.iter().map(|v| v * scale).collect();
            XySeries::new(lab, x, idx.iter().map(|&i| eu[i]).collect())
        })
        .collect();
    let p = line_plot(
        "EUSAMA index with the rating bands".into(),
        crate::run::names::axis_label(&a0.parameter),
        "EU [%]",
        series,
        rating_bands(),
    );
    d.plot("eu", |out| plot::lines(out, &p))
}

/// `eusama.json` and the manifest's summary: the rating counts, the EU range and the first
/// 50 results.
fn summary_json(
    file: &SweepFile,
    results: &[EusamaResult],
    eu: &[f64],
    t0: Instant,
) -> serde_json::Value {
    let good = results
        .iter()
        .filter(|r| r.rating() == Rating::Good)
        .count();
    let acc = results
        .iter()
        .filter(|r| r.rating() == Rating::Acceptable)
        .count();
    json!({
        "variants": results.len(),
        "definition": "EU = min wheel load / static wheel load (W = (M + m) g); EU from FRF = (W - A max|H_Ft|) / W",
        "bands": {"good": ">= 40 %", "acceptable": "20-40 %", "poor": "< 20 %"},
        "counts": {"good": good, "acceptable": acc, "poor": results.len() - good - acc},
        "eu_percent_min": eu.iter().copied().filter(|v| v.is_finite()).fold(f64::INFINITY, f64::min),
        "eu_percent_max": eu.iter().copied().filter(|v| v.is_finite()).fold(f64::NEG_INFINITY, f64::max),
        "run_down": file.spec.excitation.run_down.unwrap_or(false),
        "results": results.iter().take(50).map(|r| json!({
            "variant": r.variant, "parameters": r.parameters, "static_load_n": r.static_load,
            "min_load_n": r.min_load, "eu_percent": r.eu_percent, "f_min_hz": r.f_min,
            "rating": r.rating().name(), "frf_peak_n_per_m": r.frf_peak, "frf_peak_hz": r.frf_peak_hz,
            "eu_frf_percent": r.eu_frf_percent,
        })).collect::<Vec<_>>(),
        "seconds": since(t0),
    })
}
