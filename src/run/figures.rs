//! The figures of a run directory: Bode overlays of the Welch FRFs (with the analytic FRF when
//! the model is linear), gain heat maps over two axes, gain curves of a frequency axis, and
//! deflection PDFs. PNG and SVG as the file's `formats` ask.

use super::validation::Validation;
use super::SweepResults;
use crate::analytic::{self, LinearQuarterCar};
use crate::error::Result;
use crate::plot::{
    self, Band, BodePlot, Format, HeatMap, LinePlot, LineStyle, Output, Series, XySeries,
};
use crate::sweep::SweepFile;
use std::path::Path;

/// At most this many variants are overlaid in one Bode plot or PDF plot.
const MAX_OVERLAY: usize = 8;

/// A variant's legend entry: every axis as `name = value unit`, rounded
/// ([`super::names::assignment`]).
fn label(file: &SweepFile, i: usize) -> String {
    if file.axes.is_empty() {
        return "simulated".into();
    }
    file.axes
        .iter()
        .zip(file.parameters(i))
        .map(|(a, v)| super::names::assignment(&a.parameter, v))
        .collect::<Vec<_>>()
        .join(", ")
}

/// An axis's values in its display unit ([`super::names::quantity`]).
fn shown(p: &str, values: &[f64]) -> Vec<f64> {
    let s = super::names::quantity(p).scale;
    values.iter().map(|v| v * s).collect()
}

/// Evenly spread indices, at most `n` of `0..len`.
fn spread(len: usize, n: usize) -> Vec<usize> {
    if len <= n {
        return (0..len).collect();
    }
    (0..n).map(|k| k * (len - 1) / (n - 1)).collect()
}

/// The figure formats (`png`, `svg`) among the file's `outputs.formats`.
fn formats(file: &SweepFile) -> Vec<Format> {
    let fm = &file.spec.outputs.formats;
    [("png", Format::Png), ("svg", Format::Svg)]
        .iter()
        .filter(|(n, _)| fm.iter().any(|f| f == n))
        .map(|&(_, f)| f)
        .collect()
}

/// The manifest's `figures_skipped`: why the figures the file asks for are not in the
/// directory (a build without the `plot` feature), `None` when nothing was skipped.
pub fn skipped(file: &SweepFile) -> Option<String> {
    plot::skipped(&formats(file))
}

/// Writes every figure that fits the run; returns the file names. In a build without the
/// `plot` feature it writes none and prints the line [`skipped`] returns.
pub fn write(
    dir: &Path,
    file: &SweepFile,
    res: &SweepResults,
    validation: Option<&Validation>,
) -> Result<Vec<String>> {
    let formats = formats(file);
    if formats.is_empty() {
        return Ok(vec![]);
    }
    if let Some(line) = plot::skipped(&formats) {
        eprintln!("{line}");
        return Ok(vec![]);
    }
    let mut fig = Figures {
        dir,
        formats,
        file,
        res,
        written: Vec::new(),
    };
    // Welch FRFs, overlaid per response: the BLA with its distortion band for a multisine,
    // H1 with its random-error band otherwise.
    let with_spectra: Vec<usize> = (0..res.variants.len())
        .filter(|&i| res.variants[i].spectra.is_some())
        .collect();
    if let Some(b) = super::bla::of_run(file, res) {
        for (k, r) in res.responses.iter().enumerate() {
            fig.bode(&format!("bode_{}", r.name()), &bla_bode(file, res, &b, k))?;
        }
    } else if !with_spectra.is_empty() {
        welch_bodes(&mut fig, &with_spectra)?;
    }
    if !with_spectra.is_empty() {
        coherence(&mut fig, &with_spectra)?;
    }
    // Chirp per level of one axis (the paper's method as a map): H1 gain over axis x frequency.
    if !with_spectra.is_empty() && file.axes.len() == 1 && with_spectra.len() == res.variants.len()
    {
        chirp_maps(&mut fig, &with_spectra)?;
    }
    // First-harmonic maps.
    let has_frf = res
        .variants
        .first()
        .map(|v| !v.frf.is_empty())
        .unwrap_or(false);
    if has_frf && file.axes.len() == 2 && file.is_grid() {
        harmonic_maps(&mut fig)?;
    } else if has_frf && file.axes.len() == 1 && file.axes[0].parameter == "excitation.frequency" {
        stepped_sine_bodes(&mut fig)?;
    }
    // Deflection PDFs.
    if let Some(edges) = &res.histogram_edges {
        deflection_pdf(&mut fig, edges)?;
    }
    let _ = validation;
    Ok(fig.written)
}

/// The figures of a run being written: where, in which formats, and the files so far.
struct Figures<'a> {
    dir: &'a Path,
    formats: Vec<Format>,
    file: &'a SweepFile,
    res: &'a SweepResults,
    written: Vec<String>,
}

impl Figures<'_> {
    /// Where the figure with file stem `stem` goes.
    fn out(&self, stem: &str) -> Output {
        Output::new(self.dir.join(stem)).formats(&self.formats)
    }

    /// Records the files a plot wrote.
    fn record(&mut self, paths: Vec<std::path::PathBuf>) {
        self.written.extend(
            paths
                .iter()
                .filter_map(|p| p.file_name())
                .map(|n| n.to_string_lossy().into_owned()),
        )
    }

    /// Draws a Bode plot.
    fn bode(&mut self, stem: &str, p: &BodePlot) -> Result<()> {
        let paths = plot::bode(self.out(stem), p)?;
        self.record(paths);
        Ok(())
    }

    /// Draws a line plot.
    fn lines(&mut self, stem: &str, p: &LinePlot) -> Result<()> {
        let paths = plot::lines(self.out(stem), p)?;
        self.record(paths);
        Ok(())
    }

    /// Draws a heat map.
    fn heatmap(&mut self, stem: &str, m: &HeatMap) -> Result<()> {
        let paths = plot::heatmap(self.out(stem), m)?;
        self.record(paths);
        Ok(())
    }
}

/// `bode_<response>`: H1 of at most [`MAX_OVERLAY`] variants with spectra, each with its
/// random-error band, and the analytic FRF of the first.
fn welch_bodes(fig: &mut Figures, with_spectra: &[usize]) -> Result<()> {
    let (file, res) = (fig.file, fig.res);
    let pick: Vec<usize> = spread(with_spectra.len(), MAX_OVERLAY)
        .into_iter()
        .map(|k| with_spectra[k])
        .collect();
    for (k, r) in res.responses.iter().enumerate() {
        let mut series = Vec::new();
        for (n, &i) in pick.iter().enumerate() {
            let s = res.variants[i]
                .spectra
                .as_ref()
                .expect("picked with spectra");
            let gain: Vec<f64> = s.h1[k].iter().map(|h| h.norm()).collect();
            let mut curve = Series::new(
                format!("H1, {}", label(file, i)),
                s.freqs.clone(),
                gain.clone(),
            )
            .phase(s.h1[k].iter().map(|h| h.arg()).collect());
            if let Some(eps) = h1_random_error(res, i, k) {
                let text = if n == 0 { H1_BAND } else { "" };
                curve = curve.band(Band::relative(text, &gain, &eps));
            }
            series.push(curve);
        }
        let first = res.variants[pick[0]].spectra.as_ref().expect("picked");
        let f: Vec<f64> = first.freqs.iter().copied().filter(|&f| f > 0.0).collect();
        series.extend(analytic_series(&res.plans[pick[0]].car, *r, f));
        let title = format!(
            "{}: {} / road displacement{}",
            file.spec.name,
            r.name(),
            chirp_note(res)
        );
        fig.bode(
            &format!("bode_{}", r.name()),
            &BodePlot::frf(title, format!("Gain [{}]", r.frf_unit()), series),
        )?;
    }
    Ok(())
}

/// `coherence`: every response's coherence of the first variant with spectra.
fn coherence(fig: &mut Figures, with_spectra: &[usize]) -> Result<()> {
    let (file, res) = (fig.file, fig.res);
    let s = first_spectra(res, with_spectra);
    let series = res
        .responses
        .iter()
        .enumerate()
        .map(|(k, r)| XySeries::new(r.name(), s.freqs.clone(), s.coherence[k].clone()))
        .collect();
    fig.lines(
        "coherence",
        &LinePlot {
            title: format!(
                "{}: coherence, {}",
                file.spec.name,
                label(file, with_spectra[0])
            ),
            x_label: "Frequency [Hz]".into(),
            y_label: "Magnitude-squared coherence [1]".into(),
            series,
            log_x: true,
            log_y: false,
            bands: vec![],
        },
    )
}

/// `map_h1_gain_<response>`: the H1 gain over the one (increasing) axis and frequency.
fn chirp_maps(fig: &mut Figures, with_spectra: &[usize]) -> Result<()> {
    let (file, res) = (fig.file, fig.res);
    let a = &file.axes[0];
    let freqs = first_spectra(res, with_spectra).freqs.clone();
    let keep: Vec<usize> = (0..freqs.len()).filter(|&j| freqs[j] > 0.0).collect();
    let sorted = a.values.windows(2).all(|w| w[1] > w[0]);
    if !(sorted && a.values.len() > 1) {
        return Ok(());
    }
    for (k, r) in res.responses.iter().enumerate() {
        let z: Vec<f64> = res
            .variants
            .iter()
            .flat_map(|v| {
                let s = v.spectra.as_ref().expect("all have spectra");
                keep.iter().map(move |&j| s.h1[k][j].norm())
            })
            .collect();
        fig.heatmap(
            &format!("map_h1_gain_{}", r.name()),
            &HeatMap {
                title: format!(
                    "{}: H1 gain of {} (chirp per level){}",
                    file.spec.name,
                    r.name(),
                    chirp_note(res)
                ),
                x: keep.iter().map(|&j| freqs[j]).collect(),
                y: shown(&a.parameter, &a.values),
                z,
                x_label: "Frequency [Hz]".into(),
                y_label: axis_label(&a.parameter),
                z_label: format!("Gain [{}]", r.frf_unit()),
                log_x: true,
                log_y: a.values.iter().all(|&v| v > 0.0)
                    && a.values[a.values.len() - 1] / a.values[0] > 20.0,
                log_z: true,
                outlines: vec![],
            },
        )?;
    }
    Ok(())
}

/// `map_gain_<response>` over a two-axis grid with the contact regions outlined, and, when
/// the second axis is the frequency, `bode_<response>` at up to 6 values of the first.
fn harmonic_maps(fig: &mut Figures) -> Result<()> {
    let (file, res) = (fig.file, fig.res);
    let name = &file.spec.name;
    let (ya, xa) = (&file.axes[0], &file.axes[1]);
    let log = |v: &[f64]| v.iter().all(|&x| x > 0.0) && v[v.len() - 1] / v[0] > 20.0;
    for (k, r) in res.responses.iter().enumerate() {
        let z: Vec<f64> = res.variants.iter().map(|v| v.frf[k].norm()).collect();
        fig.heatmap(
            &format!("map_gain_{}", r.name()),
            &HeatMap {
                title: format!("{name}: first-harmonic gain of {}", r.name()),
                x: shown(&xa.parameter, &xa.values),
                y: shown(&ya.parameter, &ya.values),
                z: z.clone(),
                x_label: axis_label(&xa.parameter),
                y_label: axis_label(&ya.parameter),
                z_label: format!("Gain [{}]", r.frf_unit()),
                log_x: log(&xa.values),
                log_y: log(&ya.values),
                log_z: true,
                outlines: contact_outlines(res),
            },
        )?;
        let nx = xa.values.len();
        let series = spread(ya.values.len(), 6)
            .into_iter()
            .map(|j| {
                Series::new(
                    super::names::assignment(&ya.parameter, ya.values[j]),
                    shown(&xa.parameter, &xa.values),
                    z[j * nx..(j + 1) * nx].to_vec(),
                )
                .phase(
                    res.variants[j * nx..(j + 1) * nx]
                        .iter()
                        .map(|v| v.frf[k].arg())
                        .collect(),
                )
            })
            .collect();
        if xa.parameter == "excitation.frequency" {
            let title = format!(
                "{name}: {} at selected {}",
                r.name(),
                super::names::quantity(&ya.parameter).name.to_lowercase()
            );
            fig.bode(
                &format!("bode_{}", r.name()),
                &BodePlot::frf(title, format!("Gain [{}]", r.frf_unit()), series),
            )?;
        }
    }
    Ok(())
}

/// `bode_<response>` of a stepped sine over the frequency axis, with the analytic FRF.
fn stepped_sine_bodes(fig: &mut Figures) -> Result<()> {
    let (file, res) = (fig.file, fig.res);
    let f = file.axes[0].values.clone();
    for (k, r) in res.responses.iter().enumerate() {
        let mut series = vec![Series::new(
            "stepped sine",
            f.clone(),
            res.variants.iter().map(|v| v.frf[k].norm()).collect(),
        )
        .phase(res.variants.iter().map(|v| v.frf[k].arg()).collect())
        .style(LineStyle::Markers)];
        series.extend(analytic_series(&res.plans[0].car, *r, f.clone()));
        let title = format!("{}: {} / road displacement", file.spec.name, r.name());
        fig.bode(
            &format!("bode_{}", r.name()),
            &BodePlot::frf(title, format!("Gain [{}]", r.frf_unit()), series),
        )?;
    }
    Ok(())
}

/// `deflection_pdf`: the suspension deflection PDF (1/mm over mm) of a few variants, over the
/// bins the drawn curves reach.
fn deflection_pdf(fig: &mut Figures, edges: &[f64]) -> Result<()> {
    let (file, res) = (fig.file, fig.res);
    let centres: Vec<f64> = edges.windows(2).map(|w| 0.5 * (w[0] + w[1])).collect();
    let w = edges[1] - edges[0];
    let pick = if file.axes.len() == 2 && file.is_grid() {
        // one curve per value of the first axis (amplitude), at the last-axis value with
        // the widest spread of deflection
        let nx = file.axes[1].values.len();
        spread(file.axes[0].values.len(), 6)
            .into_iter()
            .map(|j| j * nx + nx / 2)
            .collect()
    } else {
        spread(res.variants.len(), MAX_OVERLAY)
    };
    // the deflection axis spans the bins the drawn curves reach (one empty bin either side),
    // not the histogram's whole configured range
    let used = |c: &Vec<u64>| {
        let first = c.iter().position(|&n| n > 0)?;
        let last = c.iter().rposition(|&n| n > 0)?;
        Some((first, last))
    };
    let (lo, hi) = pick
        .iter()
        .filter_map(|&i| res.variants[i].histogram.as_ref().and_then(used))
        .fold((usize::MAX, 0), |(a, b), (f, l)| (a.min(f), b.max(l)));
    let (lo, hi) = if lo > hi {
        (0, centres.len().saturating_sub(1))
    } else {
        (lo.saturating_sub(1), (hi + 1).min(centres.len() - 1))
    };
    let series = pick
        .iter()
        .filter_map(|&i| {
            let c = res.variants[i].histogram.as_ref()?;
            let total: u64 = c.iter().sum::<u64>().max(1);
            Some(XySeries::new(
                label(file, i),
                centres[lo..=hi].iter().map(|x| x * 1000.0).collect(),
                c[lo..=hi]
                    .iter()
                    .map(|&n| n as f64 / (total as f64 * w * 1000.0))
                    .collect(),
            ))
        })
        .collect();
    fig.lines(
        "deflection_pdf",
        &LinePlot {
            title: format!(
                "{}: suspension deflection (compression positive)",
                file.spec.name
            ),
            x_label: "Deflection [mm]".into(),
            y_label: "Probability density [1/mm]".into(),
            series,
            log_x: false,
            log_y: false,
            bands: vec![],
        },
    )
}

/// The legend entry of the H1 random-error band (drawn about every H1 curve in its colour).
pub const H1_BAND: &str = "±ε: random error of |H1| (each curve)";

/// The legend entry of the BLA's distortion band (drawn about every BLA curve in its colour).
pub const DISTORTION_BAND: &str = "±σ_s/|G|: nonlinear distortion level (each curve)";

/// The legend entry of the BLA's noise band, drawn where the noise is at least
/// [`NOISE_BAND_MIN`] somewhere.
pub const NOISE_BAND: &str = "±noise level of the BLA (each curve)";

/// The smallest relative noise level (1) worth a band: below it the band is thinner than the
/// curve on a logarithmic gain axis.
pub const NOISE_BAND_MIN: f64 = 0.01;

/// Bendat and Piersol's normalized random error of `|H1|` of variant `i`, response `k`, at
/// each bin ([`crate::spectral::random_error`]); `None` without spectra or Welch options.
fn h1_random_error(res: &SweepResults, i: usize, k: usize) -> Option<Vec<f64>> {
    use crate::spectral::random_error;
    let s = res.variants[i].spectra.as_ref()?;
    let sp = res.plans.get(i)?.spectral.as_ref()?;
    let n_d = random_error::effective_averages(&sp.options, s.segments);
    Some(
        s.coherence[k]
            .iter()
            .map(|&c| random_error::h1_random_error(c, n_d))
            .collect(),
    )
}

/// The Bode plot of the BLA of response `k`: at most [`MAX_OVERLAY`] grid points, each with its
/// distortion band (when there are realizations to tell it) and its noise band (when it is
/// visible), and the analytic FRF of a linear car at the lines.
fn bla_bode(file: &SweepFile, res: &SweepResults, b: &super::bla::Bla, k: usize) -> BodePlot {
    let r = res.responses[k];
    let x = &b.responses[k];
    let mut series = Vec::new();
    let mut labelled = (false, false);
    for g in spread(b.variants.len(), MAX_OVERLAY) {
        let gain: Vec<f64> = x.bla[g].iter().map(|h| h.norm()).collect();
        let text = bla_label(file, b.variants[g][0]);
        let mut curve = Series::new(
            if text.is_empty() {
                "BLA".to_string()
            } else {
                format!("BLA, {text}")
            },
            b.frequency.clone(),
            gain.clone(),
        )
        .phase(x.bla[g].iter().map(|h| h.arg()).collect());
        if x.distortion[g].iter().any(|d| d.is_finite()) {
            let text = if labelled.0 { "" } else { DISTORTION_BAND };
            labelled.0 = true;
            curve = curve.band(Band::relative(text, &gain, &x.distortion[g]));
        }
        if x.noise[g].iter().any(|&n| n >= NOISE_BAND_MIN) {
            let text = if labelled.1 { "" } else { NOISE_BAND };
            labelled.1 = true;
            curve = curve.band(Band::relative(text, &gain, &x.noise[g]));
        }
        series.push(curve);
    }
    let first = b
        .variants
        .first()
        .and_then(|m| m.first())
        .copied()
        .unwrap_or(0);
    series.extend(analytic_series(
        &res.plans[first].car,
        r,
        b.frequency.clone(),
    ));
    let title = format!(
        "{}: BLA of {}, {} realization{}",
        file.spec.name,
        r.name(),
        b.realizations,
        if b.realizations == 1 { "" } else { "s" }
    );
    BodePlot::frf(title, format!("Gain [{}]", r.frf_unit()), series)
}

/// Variant `i`'s legend entry without the realization axis (empty when no other axis).
fn bla_label(file: &SweepFile, i: usize) -> String {
    file.axes
        .iter()
        .zip(file.parameters(i))
        .filter(|(a, _)| a.parameter != crate::sweep::build::REALIZATION_AXIS)
        .map(|(a, v)| super::names::assignment(&a.parameter, v))
        .collect::<Vec<_>>()
        .join(", ")
}

/// A design note for figures of a chirp whose parts overlap in time (the paper's three-part
/// chirp: two parts drive the road at once, so a nonlinear model's FRF steps where one part
/// ends, at 3 Hz; `docs/studies.md`). Empty otherwise.
fn chirp_note(res: &SweepResults) -> &'static str {
    let overlapping = res.plans.first().is_some_and(|p| match &p.excitation {
        crate::excitation::Excitation::Chirp(c) => c.segments.iter().enumerate().any(|(i, a)| {
            c.segments[i + 1..]
                .iter()
                .any(|b| a.start_time < b.end_time && b.start_time < a.end_time)
        }),
        _ => false,
    });
    if overlapping {
        " [note: two chirp parts overlap in time]"
    } else {
        ""
    }
}

/// The regions of a map's cells where the wheel lifted off or the bump stop was hit at any
/// time of the variant's run (red and white outlines).
fn contact_outlines(res: &SweepResults) -> Vec<plot::Outline> {
    let mask = |f: &dyn Fn(&super::VariantMetrics) -> f64| -> Vec<bool> {
        res.variants.iter().map(|v| f(v) > 0.0).collect()
    };
    vec![
        plot::Outline {
            label: "wheel lift-off".into(),
            cells: mask(&|v| v.lift_off_fraction),
            rgb: (230, 25, 25),
        },
        plot::Outline {
            label: "bump-stop contact".into(),
            cells: mask(&|v| v.bump_stop_fraction),
            rgb: (255, 255, 255),
        },
    ]
}

/// The analytic FRF of `car`'s linear model for `r` at `f` (Hz), dashed; none when the car or
/// the response has no linear model.
fn analytic_series(
    car: &crate::model::QuarterCar,
    r: crate::model::Response,
    f: Vec<f64>,
) -> Option<Series> {
    let lin = LinearQuarterCar::from_car(car)?;
    let a = analytic::Response::from_model(r)?;
    let h: Vec<_> = f.iter().map(|&f| analytic::frf(&lin, a, f)).collect();
    Some(
        Series::new("analytic", f, h.iter().map(|h| h.norm()).collect())
            .phase(h.iter().map(|h| h.arg()).collect())
            .style(LineStyle::Dashed),
    )
}

fn first_spectra<'a>(res: &'a SweepResults, with: &[usize]) -> &'a super::results::SpectralFrf {
    res.variants[with[0]].spectra.as_ref().expect("has spectra")
}

fn axis_label(p: &str) -> String {
    super::names::axis_label(p)
}
