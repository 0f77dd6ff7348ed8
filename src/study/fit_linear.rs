//! `frfsweep fit linear`: the linear damping coefficient whose FRFs best match a reference
//! (the nonlinear model, or measured time histories), separately around each resonance and
//! over the whole band: the paper's Sec. 7.4, first stage, and its Fig. 11.
//!
//! The search is the paper's: a coarse grid (default 1000-3000 N s/m every 200 N s/m), then a
//! fine grid (10 N s/m) one coarse step either side of each band's coarse optimum. Every
//! candidate of a grid is one variant of one sweep: the reference file with its `[damper]`
//! replaced by `kind = "linear"` and a `damper.coefficient` axis, so that the candidates see
//! exactly the reference's vehicle, spring, tire, excitation and Welch estimator. Residuals
//! and bands are defined in [`super::frf`].

use super::fit_output;
use super::frf::{self, argmin, Band, Bands, FrfSet};
use super::output::{StudyDir, Table};
use super::{axis_values, fmt, since};
use crate::error::{Error, Result};
use crate::model::Response;
use crate::plot::{self, Format, LinePlot, LineStyle, XySeries};
use crate::sweep::spec::SpectralSpec;
use crate::sweep::SweepFile;
use serde_json::json;
use std::path::PathBuf;
use std::time::Instant;

/// Measured time histories as the reference (instead of simulating the reference file).
#[derive(Debug, Clone)]
pub struct Measured {
    /// CSV (with a header) or `.npy` file.
    pub input: PathBuf,
    /// Column of the road (excitation) displacement (m).
    pub input_column: String,
    /// Columns of the responses.
    pub output_columns: Vec<String>,
    /// The response each output column is (same length as `output_columns`).
    pub responses: Vec<Response>,
    /// Sample rate (Hz).
    pub fs: f64,
    /// Welch options (as a `[spectral]` table); unset keys take the model file's.
    pub spectral: SpectralSpec,
}

/// A grid `from, from + step, …, to` (N s/m).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Grid {
    /// First value.
    pub from: f64,
    /// Last value (included when the step divides the span).
    pub to: f64,
    /// Step (> 0).
    pub step: f64,
}

impl Grid {
    /// The values; an error naming `flag` when the grid is empty or absurdly long.
    pub fn values(&self, flag: &str) -> Result<Vec<f64>> {
        let Grid { from, to, step } = *self;
        if !(from.is_finite() && to.is_finite() && step > 0.0 && step.is_finite()) {
            return Err(Error::Other(format!(
                "{flag}: need finite from/to and a positive step (got {from}, {to}, {step})"
            )));
        }
        if from < 0.0 || to < from {
            return Err(Error::Other(format!(
                "{flag}: need 0 <= from <= to (got {from}, {to})"
            )));
        }
        let n = ((to - from) / step + 1e-9).floor() as usize;
        if n > 100_000 {
            return Err(Error::Other(format!(
                "{flag}: {n} values is too many (raise the step)"
            )));
        }
        Ok((0..=n).map(|k| round(from + k as f64 * step)).collect())
    }
}

/// Rounds to 1e-9 so that grids built by adding steps compare equal.
pub(crate) fn round(v: f64) -> f64 {
    (v * 1e9).round() / 1e9
}

/// Options of the linear fit.
#[derive(Debug, Clone)]
pub struct FitLinearOptions {
    /// Reference (nonlinear model) or, with `measured`, the model whose damper is replaced.
    pub file: SweepFile,
    /// Fit against measured histories instead of the simulated reference.
    pub measured: Option<Measured>,
    /// Coarse grid (N s/m).
    pub coarse: Grid,
    /// Fine step (N s/m).
    pub fine_step: f64,
    /// Half-width ratio of the resonance bands (> 1).
    pub band_ratio: f64,
    /// Output directory.
    pub out: PathBuf,
    /// Figure formats.
    pub formats: Vec<Format>,
}

/// The best coefficient for one band.
#[derive(Debug, Clone, PartialEq)]
pub struct BandFit {
    /// Which band.
    pub band: Band,
    /// The band (Hz).
    pub range: (f64, f64),
    /// Best of the coarse grid (N s/m).
    pub coarse_best: f64,
    /// Best of all evaluated coefficients (N s/m).
    pub coefficient: f64,
    /// Its residual (dB, summed over responses).
    pub residual: f64,
    /// Its residual per response (dB).
    pub per_response: Vec<f64>,
}

/// One evaluated candidate.
#[derive(Debug, Clone, PartialEq)]
pub struct Candidate {
    /// Damping coefficient (N s/m).
    pub coefficient: f64,
    /// Residual per band (dB, summed over responses), in [`Band::ALL`] order.
    pub residual: [f64; 3],
    /// Residual per band and response (dB).
    pub per_response: [Vec<f64>; 3],
    /// Whether it came from the fine grid.
    pub fine: bool,
}

/// What the fit found.
#[derive(Debug, Clone)]
pub struct FitLinearReport {
    /// Bands used.
    pub bands: Bands,
    /// Best per band, in [`Band::ALL`] order.
    pub fits: Vec<BandFit>,
    /// Every candidate (coarse then fine).
    pub candidates: Vec<Candidate>,
    /// The responses compared.
    pub responses: Vec<Response>,
    /// Whether one coefficient serves both resonances: the two band optima lie within one
    /// coarse step of each other.
    pub single_coefficient_suffices: bool,
    /// Coarse values added beyond the requested grid because an optimum sat on its edge (N s/m).
    pub extended: Vec<f64>,
    /// Variants simulated (reference included).
    pub variants: usize,
    /// Wall time (s).
    pub seconds: f64,
    /// Where it was written.
    pub out_dir: PathBuf,
}

/// The reference FRFs: simulated from `file` (one variant), or estimated from measured
/// histories with the model file's Welch options where the flags leave them unset.
pub fn reference_frf(file: &SweepFile, measured: Option<&Measured>) -> Result<FrfSet> {
    match measured {
        None => {
            crate::run::progress::stage("reference (the nonlinear model)");
            let res = super::simulate(file)?;
            frf::spectral_band(&res, &file.source.name)?;
            FrfSet::from_variant(format!("nonlinear ({})", file.spec.name), &res, 0)
        }
        Some(m) => measured_frf(file, m),
    }
}

fn measured_frf(file: &SweepFile, m: &Measured) -> Result<FrfSet> {
    if !(m.fs > 0.0 && m.fs.is_finite()) {
        return Err(Error::Other(format!(
            "--fs must be a positive sample rate in Hz (got {})",
            m.fs
        )));
    }
    if m.output_columns.is_empty() {
        return Err(Error::Other("give at least one --output-column".into()));
    }
    if m.responses.len() != m.output_columns.len() {
        return Err(Error::Other(format!(
            "--response: {} given for {} --output-column(s); give one per column or none",
            m.responses.len(),
            m.output_columns.len()
        )));
    }
    let ts = crate::io::load(&m.input)?;
    let x = ts.column(&m.input_column)?;
    let ys: Vec<&[f64]> = m
        .output_columns
        .iter()
        .map(|c| ts.column(c))
        .collect::<std::result::Result<_, _>>()?;
    let mut spec = file.spec.spectral.clone().unwrap_or(SpectralSpec {
        preset: None,
        resolution: None,
        segment_length: None,
        overlap: None,
        nfft: None,
        window: None,
        symmetric: false,
        detrend: None,
        band: None,
    });
    let o = &m.spectral;
    if o.preset.is_some() {
        spec = o.clone();
    } else {
        spec.resolution = o.resolution.or(spec.resolution);
        spec.segment_length = o.segment_length.or(if o.resolution.is_some() {
            None
        } else {
            spec.segment_length
        });
        spec.overlap = o.overlap.or(spec.overlap);
        spec.nfft = o.nfft.or(spec.nfft);
        spec.window = o.window.clone().or(spec.window);
        spec.symmetric = o.symmetric || spec.symmetric;
        spec.detrend = o.detrend.clone().or(spec.detrend);
    }
    let opts =
        crate::sweep::build::welch_options(&spec, m.fs, x.len()).map_err(|(field, reason)| {
            Error::Other(format!("--{}: {reason}", field.replace('_', "-")))
        })?;
    let frfs = crate::spectral::estimate_frfs(x, &ys, &opts)?;
    let keep: Vec<usize> = (0..frfs[0].freqs.len())
        .filter(|&i| frfs[0].freqs[i] > 0.0)
        .collect();
    let pick = |v: &[f64]| keep.iter().map(|&i| v[i]).collect::<Vec<f64>>();
    Ok(FrfSet {
        label: format!("measured ({})", m.input.display()),
        responses: m.responses.clone(),
        freqs: pick(&frfs[0].freqs),
        gain: frfs.iter().map(|f| pick(&f.gain())).collect(),
        phase: frfs.iter().map(|f| pick(&f.phase())).collect(),
        coherence: frfs.iter().map(|f| pick(&f.coherence)).collect(),
    })
}

/// Runs the candidates: `base` with its damper replaced by `damper` and the given axes, one
/// sweep; their FRF sets in variant order (`None` for a variant that diverged).
pub(crate) fn run_candidates(
    base: &SweepFile,
    name: &str,
    damper: toml::Table,
    axes: &[(&str, Vec<f64>)],
) -> Result<(SweepFile, Vec<Option<FrfSet>>)> {
    let file = super::derive(base, &format!("{} [{name}]", base.source.name), |t| {
        t.insert("damper".into(), toml::Value::Table(damper));
        t.insert(
            "axis".into(),
            toml::Value::Array(axes.iter().map(|(p, v)| axis_values(p, v)).collect()),
        );
        if let Some(toml::Value::Table(o)) = t.get_mut("outputs") {
            o.remove("record");
            o.remove("histogram");
        }
        Ok(())
    })?;
    crate::run::progress::stage(name);
    let res = super::simulate(&file)?;
    let sets = (0..res.variants.len())
        .map(|i| FrfSet::from_variant(format!("{name} {i}"), &res, i).ok())
        .collect();
    Ok((file, sets))
}

/// A TOML table `{ kind = "linear", coefficient = c }`.
pub fn linear_damper(coefficient: f64) -> toml::Table {
    let mut d = toml::Table::new();
    d.insert("kind".into(), toml::Value::String("linear".into()));
    d.insert("coefficient".into(), toml::Value::Float(coefficient));
    d
}

fn evaluate(
    reference: &FrfSet,
    bands: &Bands,
    values: &[f64],
    sets: &[Option<FrfSet>],
    fine: bool,
) -> Vec<Candidate> {
    values
        .iter()
        .zip(sets)
        .map(|(&c, s)| {
            let mut residual = [f64::NAN; 3];
            let mut per: [Vec<f64>; 3] = Default::default();
            if let Some(s) = s {
                for (b, band) in Band::ALL.iter().enumerate() {
                    let r = frf::residual(reference, s, bands.get(*band));
                    residual[b] = r.total;
                    per[b] = r.per_response;
                }
            } else {
                for p in per.iter_mut() {
                    *p = vec![f64::NAN; reference.responses.len()];
                }
            }
            Candidate {
                coefficient: c,
                residual,
                per_response: per,
                fine,
            }
        })
        .collect()
}

fn best(cands: &[Candidate], b: usize) -> Option<&Candidate> {
    let r: Vec<f64> = cands.iter().map(|c| c.residual[b]).collect();
    argmin(&r).map(|i| &cands[i])
}

/// Runs the fit and writes its directory.
pub fn run(o: &FitLinearOptions) -> Result<FitLinearReport> {
    let t0 = Instant::now();
    check_options(o)?;
    let coarse_values = o.coarse.values("--coarse")?;
    let reference = reference_frf(&o.file, o.measured.as_ref())?;
    let (_, bands) = fit_output::reference_bands(&o.file, o.band_ratio)?;

    let (_, coarse_sets) = run_candidates(
        &o.file,
        "linear, coarse grid",
        linear_damper(coarse_values[0]),
        &[("damper.coefficient", coarse_values.clone())],
    )?;
    let mut coarse = Coarse {
        candidates: evaluate(&reference, &bands, &coarse_values, &coarse_sets, false),
        values: coarse_values,
        sets: coarse_sets,
    };
    let mut extended = extend_coarse(o, &reference, &bands, &mut coarse)?;
    let Coarse {
        values: coarse_values,
        sets: coarse_sets,
        mut candidates,
    } = coarse;

    // Fine grid: one coarse step either side of each band's coarse optimum, all in one sweep.
    let fine_values = fine_values(o, &candidates, &coarse_values)?;
    let fine_sets = if fine_values.is_empty() {
        vec![]
    } else {
        run_candidates(
            &o.file,
            "linear, fine grid",
            linear_damper(fine_values[0]),
            &[("damper.coefficient", fine_values.clone())],
        )?
        .1
    };
    candidates.extend(evaluate(&reference, &bands, &fine_values, &fine_sets, true));

    let fits = band_fits(&candidates, coarse_values.len(), &bands)?;
    let single = (fits[0].coefficient - fits[1].coefficient).abs() <= o.coarse.step;

    // FRF sets of the three optima, for the figures.
    let set_of = |c: f64| -> Option<FrfSet> {
        coarse_values
            .iter()
            .position(|&v| v == c)
            .and_then(|i| coarse_sets[i].clone())
            .or_else(|| {
                fine_values
                    .iter()
                    .position(|&v| v == c)
                    .and_then(|i| fine_sets[i].clone())
            })
    };
    let best_sets: Vec<Option<FrfSet>> = fits.iter().map(|f| set_of(f.coefficient)).collect();
    extended.sort_by(f64::total_cmp);
    let report = FitLinearReport {
        bands,
        extended,
        fits,
        candidates,
        responses: reference.responses.clone(),
        single_coefficient_suffices: single,
        variants: 1 + coarse_values.len() + fine_values.len(),
        seconds: since(t0),
        out_dir: o.out.clone(),
    };
    write(o, &reference, &best_sets, &report)?;
    Ok(FitLinearReport {
        seconds: since(t0),
        ..report
    })
}

/// Refuses a reference of several variants and a fine step not below the coarse one.
fn check_options(o: &FitLinearOptions) -> Result<()> {
    fit_output::check_one_variant(&o.file)?;
    if !(o.fine_step > 0.0 && o.fine_step < o.coarse.step) {
        return Err(Error::Other(format!(
            "--fine-step must be positive and below the coarse step {} N s/m (got {})",
            o.coarse.step, o.fine_step
        )));
    }
    Ok(())
}

/// The coarse grid's coefficients (N s/m), sorted, with their FRF sets and candidates.
struct Coarse {
    values: Vec<f64>,
    sets: Vec<Option<FrfSet>>,
    candidates: Vec<Candidate>,
}

/// A band whose optimum sits on an end of the grid: extends the grid that way, 5 coarse steps
/// per batch, until every optimum is interior (at most 10 batches). Returns the values added.
fn extend_coarse(
    o: &FitLinearOptions,
    reference: &FrfSet,
    bands: &Bands,
    coarse: &mut Coarse,
) -> Result<Vec<f64>> {
    let mut extended = Vec::new();
    for _ in 0..10 {
        let lo = coarse.values[0];
        let hi = coarse.values[coarse.values.len() - 1];
        let mut up = false;
        let mut down = false;
        for b in 0..3 {
            if let Some(c) = best(&coarse.candidates, b) {
                up |= c.coefficient == hi;
                down |= c.coefficient == lo && lo - o.coarse.step >= 0.0;
            }
        }
        if !up && !down {
            break;
        }
        let mut more = Vec::new();
        for k in 1..=5 {
            if up {
                more.push(round(hi + k as f64 * o.coarse.step));
            }
            if down && lo - k as f64 * o.coarse.step >= 0.0 {
                more.push(round(lo - k as f64 * o.coarse.step));
            }
        }
        more.sort_by(f64::total_cmp);
        let (_, sets) = run_candidates(
            &o.file,
            "linear, coarse grid extension",
            linear_damper(more[0]),
            &[("damper.coefficient", more.clone())],
        )?;
        coarse
            .candidates
            .extend(evaluate(reference, bands, &more, &sets, false));
        extended.extend(more.iter().copied());
        coarse.values.extend(more);
        coarse.sets.extend(sets);
        // Keep the coarse list sorted, its sets and candidates alongside.
        let mut order: Vec<usize> = (0..coarse.values.len()).collect();
        order.sort_by(|&a, &b| coarse.values[a].total_cmp(&coarse.values[b]));
        coarse.values = order.iter().map(|&i| coarse.values[i]).collect();
        coarse.sets = order.iter().map(|&i| coarse.sets[i].clone()).collect();
        coarse.candidates = order
            .iter()
            .map(|&i| coarse.candidates[i].clone())
            .collect();
    }
    Ok(extended)
}

/// The fine grid: one coarse step either side of each band's coarse optimum in fine steps,
/// sorted, without the coarse values already run.
fn fine_values(
    o: &FitLinearOptions,
    candidates: &[Candidate],
    coarse_values: &[f64],
) -> Result<Vec<f64>> {
    let mut fine_values: Vec<f64> = Vec::new();
    for b in 0..3 {
        if let Some(c) = best(candidates, b) {
            let lo = (c.coefficient - o.coarse.step).max(0.0);
            let hi = c.coefficient + o.coarse.step;
            let mut v = lo;
            while v <= hi + 1e-9 {
                fine_values.push(round(v));
                v += o.fine_step;
            }
        }
    }
    if fine_values.is_empty() {
        return Err(Error::Other(
            "no coarse candidate could be compared with the reference (all diverged, or the bands hold no frequency)".into(),
        ));
    }
    fine_values.sort_by(f64::total_cmp);
    fine_values.dedup();
    fine_values.retain(|v| !coarse_values.contains(v));
    Ok(fine_values)
}

/// The best coefficient of each band over every candidate, and over the first `n_coarse`
/// (the coarse grid).
fn band_fits(candidates: &[Candidate], n_coarse: usize, bands: &Bands) -> Result<Vec<BandFit>> {
    let mut fits = Vec::new();
    for (b, band) in Band::ALL.iter().enumerate() {
        let coarse_best = best(&candidates[..n_coarse], b)
            .map(|c| c.coefficient)
            .unwrap_or(f64::NAN);
        let c = best(candidates, b).ok_or_else(|| {
            Error::Other(format!(
                "no candidate could be compared in the {}",
                band.describe()
            ))
        })?;
        fits.push(BandFit {
            band: *band,
            range: bands.get(*band),
            coarse_best,
            coefficient: c.coefficient,
            residual: c.residual[b],
            per_response: c.per_response[b].clone(),
        });
    }
    Ok(fits)
}

/// Writes the fit's directory: candidates, reference FRF, tables, figures and `fit.json`.
fn write(
    o: &FitLinearOptions,
    reference: &FrfSet,
    best_sets: &[Option<FrfSet>],
    r: &FitLinearReport,
) -> Result<()> {
    let mut d = StudyDir::create(&o.out, &o.formats)?;
    let names: Vec<&str> = r.responses.iter().map(|x| x.name()).collect();
    let mut sorted = r.candidates.clone();
    sorted.sort_by(|a, b| a.coefficient.total_cmp(&b.coefficient));
    write_candidates(&mut d, &sorted, &names)?;
    write_reference(&mut d, reference, &names)?;
    d.table(fits_table(r));
    d.table(cross_table(r));
    d.table(per_response_table(r, &names));
    plot_residuals(&mut d, &sorted)?;
    // Fig. 11 in kind: the reference and the two resonance optima, per response.
    for (k, resp) in r.responses.iter().enumerate() {
        let mut series = vec![fit_output::reference_series(reference, k)];
        for (f, s) in r.fits.iter().zip(best_sets).take(2) {
            let label = format!(
                "linear c = {} N s/m (best, {})",
                fmt(f.coefficient),
                f.band.describe()
            );
            series.extend(
                s.as_ref()
                    .and_then(|s| fit_output::fitted_series(s, *resp, label, LineStyle::Dashed)),
            );
        }
        fit_output::plot_fit(
            &mut d,
            &format!("fig11_{}", resp.name()),
            "Nonlinear vs best linear dampers",
            *resp,
            series,
        )?;
    }
    let summary = summary_json(o, reference, r, &names);
    d.json("fit.json", &summary)?;
    d.finish(
        "fit-linear",
        "Linear damper fit (paper Sec. 7.4, Fig. 11)",
        summary,
    )?;
    Ok(())
}

/// `candidates.csv`: every coefficient run, its residual per band and per band and response.
fn write_candidates(d: &mut StudyDir, sorted: &[Candidate], names: &[&str]) -> Result<()> {
    let mut header = vec!["coefficient".to_string(), "fine".to_string()];
    for b in Band::ALL {
        header.push(format!("residual_{}_db", b.name()));
    }
    for b in Band::ALL {
        for n in names {
            header.push(format!("residual_{}_{n}_db", b.name()));
        }
    }
    d.csv(
        "candidates.csv",
        &header,
        sorted.iter().map(|c| {
            let mut row = vec![c.coefficient, if c.fine { 1.0 } else { 0.0 }];
            row.extend(c.residual);
            for p in &c.per_response {
                row.extend(p.iter().copied());
            }
            row
        }),
    )
}

/// `reference_frf.csv`: the reference gains, for re-plotting.
fn write_reference(d: &mut StudyDir, reference: &FrfSet, names: &[&str]) -> Result<()> {
    let mut rh = vec!["frequency".to_string()];
    rh.extend(names.iter().map(|n| format!("gain_{n}")));
    d.csv(
        "reference_frf.csv",
        &rh,
        (0..reference.freqs.len()).map(|j| {
            let mut row = vec![reference.freqs[j]];
            row.extend(reference.gain.iter().map(|g| g[j]));
            row
        }),
    )
}

/// The best coefficient per band.
fn fits_table(r: &FitLinearReport) -> Table {
    let mut t = Table::new(
        "Best linear damping coefficient per band (residual: RMS dB gain difference, summed over the responses)",
        &["band", "range [Hz]", "coarse best [N s/m]", "best [N s/m]", "residual [dB]"],
    );
    for f in &r.fits {
        t.row(vec![
            f.band.describe().into(),
            format!("{} - {}", fmt(f.range.0), fmt(f.range.1)),
            fmt(f.coarse_best),
            fmt(f.coefficient),
            fmt(f.residual),
        ]);
    }
    t
}

/// Each band's best coefficient's residual in every band.
fn cross_table(r: &FitLinearReport) -> Table {
    let mut cross = Table::new(
        "Residual [dB] of each band's best coefficient in every band",
        &[
            "coefficient [N s/m]",
            "fitted on",
            "sprung band",
            "unsprung band",
            "whole band",
        ],
    );
    for f in &r.fits {
        let c = r
            .candidates
            .iter()
            .find(|c| c.coefficient == f.coefficient)
            .expect("the best is a candidate");
        cross.row(vec![
            fmt(f.coefficient),
            f.band.describe().into(),
            fmt(c.residual[0]),
            fmt(c.residual[1]),
            fmt(c.residual[2]),
        ]);
    }
    cross
}

/// Each band's best coefficient's residual per response, in its band.
fn per_response_table(r: &FitLinearReport, names: &[&str]) -> Table {
    let mut per = Table::new(
        "Residual [dB] per response at each band's best coefficient, in its band",
        &[&["band"][..], names].concat(),
    );
    for f in &r.fits {
        let mut row = vec![f.band.name().to_string()];
        row.extend(f.per_response.iter().map(|&v| fmt(v)));
        per.row(row);
    }
    per
}

/// `residuals`: residual against coefficient, one curve per band.
fn plot_residuals(d: &mut StudyDir, sorted: &[Candidate]) -> Result<()> {
    let series: Vec<XySeries> = Band::ALL
        .iter()
        .enumerate()
        .map(|(b, band)| {
            XySeries::new(
                band.describe(),
                sorted.iter().map(|c| c.coefficient).collect(),
                sorted.iter().map(|c| c.residual[b]).collect(),
            )
        })
        .collect();
    d.plot("residuals", |out| {
        plot::lines(
            out,
            &LinePlot {
                title: "Linear damper: FRF residual against the reference".into(),
                x_label: "Damping coefficient [N s/m]".into(),
                y_label: "Residual [dB, summed over responses]".into(),
                series,
                log_x: false,
                log_y: true,
                bands: vec![],
            },
        )
    })
}

/// `fit.json` and the manifest's summary.
fn summary_json(
    o: &FitLinearOptions,
    reference: &FrfSet,
    r: &FitLinearReport,
    names: &[&str],
) -> serde_json::Value {
    let fits: Vec<_> = r
        .fits
        .iter()
        .map(|f| {
            json!({
                "band": f.band.name(),
                "range_hz": [f.range.0, f.range.1],
                "coarse_best_n_s_per_m": f.coarse_best,
                "coefficient_n_s_per_m": f.coefficient,
                "residual_db": f.residual,
                "residual_per_response_db": names.iter().zip(&f.per_response).map(|(n, v)| json!({"response": n, "db": v})).collect::<Vec<_>>(),
            })
        })
        .collect();
    json!({
        "reference": reference.label,
        "responses": names,
        "body_natural_frequency_hz": r.bands.body_hz,
        "wheel_hop_natural_frequency_hz": r.bands.wheel_hop_hz,
        "bands": "resonance bands: undamped natural frequency (linearised about static, no damping) times/divided by the band ratio, within the Welch band",
        "band_ratio": o.band_ratio,
        "residual": "per response the RMS over the band of 20 log10(|H_cand| / |H_ref|), summed over the responses (dB)",
        "coarse_grid_n_s_per_m": [o.coarse.from, o.coarse.to, o.coarse.step],
        "fine_step_n_s_per_m": o.fine_step,
        "coarse_grid_extended_n_s_per_m": r.extended,
        "fits": fits,
        "single_coefficient_suffices": r.single_coefficient_suffices,
        "verdict": verdict(r),
        "variants_simulated": r.variants,
        "seconds": r.seconds,
    })
}

/// One sentence on whether one coefficient can match both resonances.
pub fn verdict(r: &FitLinearReport) -> String {
    let (s, u) = (&r.fits[0], &r.fits[1]);
    if r.single_coefficient_suffices {
        format!(
            "one coefficient serves both resonances: {} N s/m (sprung band) and {} N s/m (unsprung band) lie within one coarse step",
            fmt(s.coefficient),
            fmt(u.coefficient)
        )
    } else {
        format!(
            "no single coefficient matches both resonances: {} N s/m fits the sprung-mass resonance, {} N s/m the unsprung-mass resonance",
            fmt(s.coefficient),
            fmt(u.coefficient)
        )
    }
}
