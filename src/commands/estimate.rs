//! `frfsweep estimate`: FRFs of measured (or exported) time histories: H1, H2 and coherence of
//! each output column against the input column, Welch options as scipy's `csd` (or MATLAB's
//! `tfestimate` with `--preset tfestimate`; see [`crate::spectral::request`] for how the
//! options combine), written as CSV, `.npy` and Bode plots.
//!
//! The directory is written as a run directory is: every file atomically, `manifest.json`
//! last (`"status": "complete"`, the resolved options, the files and their units), so a
//! directory without a manifest is not a finished estimate. An `--out` that holds files
//! already is refused; `--overwrite` replaces a previous estimate there (its files are
//! deleted first), and still refuses a directory holding files an estimate does not write.
//! Everything that can be checked is checked before the first file is written: the columns,
//! the options, file names that two columns would share, and estimates that would be NaN in
//! every bin (an input without energy, a window of zeros, a detrend that leaves nothing).
//!
//! Progress ([`crate::run::progress`], when the caller started a [`Bar::task`]) goes by
//! named stages: reading the input (MB parsed, for CSV), the spectra of every column (segments
//! transformed) and writing (files written).
//!
//! [`Bar::task`]: crate::run::progress::Bar::task

use crate::engine::progress::stepped;
use crate::error::{Error, Result};
use crate::io;
use crate::output::{npy, write_csv, write_string};
use crate::plot::{self, Band, BodePlot, LinePlot, Output, Series, XySeries};
use crate::run::progress::{stage_counting, Unit};
use crate::spectral::random_error;
use crate::spectral::{
    cross_spectra_counted, CrossSpectra, Frf, OptionError, WelchOptions, WelchRequest,
};
use serde_json::json;
use std::path::{Path, PathBuf};

/// Options of the command.
#[derive(Debug, Clone)]
pub struct EstimateOptions {
    /// CSV (with a header) or `.npy` file.
    pub input: PathBuf,
    /// Name of the input (excitation) column.
    pub input_column: String,
    /// Names of the output (response) columns.
    pub output_columns: Vec<String>,
    /// Sample rate (Hz).
    pub fs: f64,
    /// Welch options as given.
    pub welch: WelchRequest,
    /// Output directory.
    pub out: PathBuf,
    /// Plot formats (`png`, `svg`; `none` or empty for no figures).
    pub formats: Vec<String>,
    /// Replace a previous estimate in `out`.
    pub overwrite: bool,
}

/// What was estimated and written.
#[derive(Debug, Clone)]
pub struct Estimate {
    /// One FRF per output column.
    pub frfs: Vec<Frf>,
    /// The resolved Welch options.
    pub options: WelchOptions,
    /// Per output column, the normalized random error of `|H1|` per bin (1): Bendat and
    /// Piersol's `sqrt(1 - γ²) / (|γ| sqrt(2 n_d))` with Welch's equivalent number of averages
    /// ([`crate::spectral::random_error`]).
    pub h1_random_error: Vec<Vec<f64>>,
    /// Things the user should know (a figure skipped and why).
    pub notes: Vec<String>,
    /// The files written, manifest last.
    pub files: Vec<String>,
}

/// The flag of a [`WelchRequest`] option.
fn flag(option: &str) -> String {
    format!("--{}", option.replace('_', "-"))
}

fn invalid(option: &str, reason: impl Into<String>) -> Error {
    Error::InvalidOption {
        option: option.to_string(),
        reason: reason.into(),
    }
}

/// The part of a file name that stands for a column: ASCII letters and digits kept, anything
/// else `_`.
pub fn file_stem(column: &str) -> String {
    column
        .chars()
        .map(|c| if c.is_ascii_alphanumeric() { c } else { '_' })
        .collect()
}

/// Refuses output columns whose files would have one name (on a case-insensitive file system
/// too), or one column given twice.
fn check_file_names(columns: &[String]) -> Result<Vec<String>> {
    let stems: Vec<String> = columns.iter().map(|c| file_stem(c)).collect();
    for (j, s) in stems.iter().enumerate() {
        if let Some(i) = stems[..j].iter().position(|t| t.eq_ignore_ascii_case(s)) {
            let reason = if columns[i] == columns[j] {
                format!("column \"{}\" is given twice", columns[i])
            } else {
                format!(
                    "columns \"{}\" and \"{}\" would both be written as h1_gain_{}.npy (file names \
                     keep ASCII letters and digits, anything else becomes _, and letter case is \
                     not distinguished); rename one of them in the input file",
                    columns[i],
                    columns[j],
                    stems[i]
                )
            };
            return Err(invalid("--output-column", reason));
        }
    }
    Ok(stems)
}

/// Refuses spectra whose estimate would be NaN or infinite in every bin, naming the cause.
fn check_spectra(s: &CrossSpectra, o: &EstimateOptions) -> Result<()> {
    let fin = |v: f64| v.is_finite();
    let why = |what: String| invalid("--input", format!("{what}; nothing was written"));
    if !s.pxx.iter().copied().all(fin) || s.pyy.iter().flatten().any(|v| !v.is_finite()) {
        return Err(why(format!(
            "the spectra overflow (a periodogram is infinite) at fs = {:e} Hz: give the sample \
             rate in Hz",
            o.fs
        )));
    }
    if s.pxx.iter().all(|&p| p == 0.0) {
        return Err(why(format!(
            "input column \"{}\" carries no signal: Pxx = 0 in every bin (the column is zero, or \
             is removed entirely by detrend {}), so H1 and H2 would be NaN in every bin",
            o.input_column, s.options.detrend
        )));
    }
    for (k, name) in o.output_columns.iter().enumerate() {
        if s.pyy[k].iter().all(|&p| p == 0.0) {
            return Err(why(format!(
                "output column \"{name}\" carries no signal: Pyy = 0 in every bin (the column is \
                 zero, or is removed entirely by detrend {}), so H2 and the coherence would be \
                 NaN in every bin",
                s.options.detrend
            )));
        }
        let h1 = s.h1(k)?;
        if !h1.iter().any(|h| h.re.is_finite() && h.im.is_finite()) {
            return Err(why(format!("H1 of \"{name}\" would be NaN in every bin")));
        }
    }
    Ok(())
}

/// Names an estimate writes (or may have written) in its directory.
fn is_estimate_file(name: &str) -> bool {
    let name = name.strip_suffix(".tmp").unwrap_or(name);
    matches!(
        name,
        "manifest.json"
            | "frequency.npy"
            | "estimate.csv"
            | "bode.png"
            | "bode.svg"
            | "coherence.png"
            | "coherence.svg"
    ) || (name.ends_with(".npy")
        && [
            "h1_gain_",
            "h1_phase_",
            "h2_gain_",
            "coherence_",
            "h1_random_error_",
        ]
        .iter()
        .any(|p| name.starts_with(p)))
}

/// Makes `dir` an empty directory to write into: creates it, accepts it empty, clears a
/// previous estimate's files with `overwrite`, refuses anything else.
fn prepare_dir(dir: &Path, overwrite: bool) -> Result<()> {
    if !dir.exists() {
        return std::fs::create_dir_all(dir).map_err(|e| Error::io(dir, e));
    }
    if !dir.is_dir() {
        return Err(invalid(
            "--out",
            format!("{} exists and is not a directory", dir.display()),
        ));
    }
    let mut names: Vec<String> = std::fs::read_dir(dir)
        .map_err(|e| Error::io(dir, e))?
        .map(|e| {
            e.map(|e| e.file_name().to_string_lossy().into_owned())
                .map_err(|e| Error::io(dir, e))
        })
        .collect::<Result<_>>()?;
    if names.is_empty() {
        return Ok(());
    }
    names.sort();
    let foreign: Vec<&String> = names
        .iter()
        .filter(|n| !is_estimate_file(n) || dir.join(n).is_dir())
        .collect();
    if !overwrite {
        let what = if names.iter().any(|n| n == "manifest.json") {
            "a previous estimate".to_string()
        } else {
            format!("{} entries ({}, ...)", names.len(), names[0])
        };
        return Err(invalid(
            "--out",
            format!(
                "{} already holds {what}; choose another --out, or pass --overwrite to replace \
                 a previous estimate's files",
                dir.display()
            ),
        ));
    }
    if let Some(f) = foreign.first() {
        return Err(invalid(
            "--out",
            format!(
                "{} holds {} entries an estimate does not write ({f}, ...): --overwrite only \
                 replaces a previous estimate's files; choose another --out",
                dir.display(),
                foreign.len()
            ),
        ));
    }
    // The manifest first: from here on the directory is not a finished estimate.
    names.sort_by_key(|n| n != "manifest.json");
    for n in &names {
        let p = dir.join(n);
        std::fs::remove_file(&p).map_err(|e| Error::io(&p, e))?;
    }
    Ok(())
}

/// Positive-frequency points of `y` that a logarithmic-frequency figure can draw.
fn drawable(f: &[f64], y: &[f64], log_y: bool) -> usize {
    f.iter()
        .zip(y)
        .filter(|(f, y)| **f > 0.0 && f.is_finite() && y.is_finite() && (!log_y || **y > 0.0))
        .count()
}

/// Estimates and writes; see the module docs.
pub fn run(o: &EstimateOptions) -> Result<Estimate> {
    if !(o.fs > 0.0 && o.fs.is_finite()) {
        return Err(invalid(
            "--fs",
            format!("must be a positive sample rate in Hz (got {})", o.fs),
        ));
    }
    if o.output_columns.is_empty() {
        return Err(Error::Other("give at least one --output-column".into()));
    }
    let formats = super::parse_formats(&o.formats)?;
    let stems = check_file_names(&o.output_columns)?;
    let (samples, opts, spectra) = read_spectra(o)?;
    check_spectra(&spectra, o)?;
    let frfs = spectra.frfs();
    let f = frfs[0].freqs.clone();
    let c = Columns::of(o, &stems, &frfs, &opts, spectra.n_segments);

    // the arrays, the CSV, two figures per format, the manifest
    let to_write = c.data.len() + 2 + 2 * formats.len();
    stage_counting(
        &format!("writing {}", o.out.display()),
        Unit::Count("files"),
        to_write as u64,
    );
    prepare_dir(&o.out, o.overwrite)?;
    let mut files = write_data(o, &c)?;
    let mut notes = Vec::new();
    let skipped = |what: &str, n: usize| {
        format!(
            "{what} figure skipped: {n} drawable point(s) at positive frequencies (there are {} \
             bins, segment length {}, nfft {}); the data files are complete",
            f.len(),
            opts.nperseg,
            opts.nfft
        )
    };
    if let Some(line) = plot::skipped(&formats) {
        notes.push(line);
    } else if !formats.is_empty() {
        let out = |stem: &str| Output::new(o.out.join(stem)).formats(&formats);
        if c.bode_points >= 2 {
            let written = plot::bode(out("bode"), &bode_plot(o, c.bode))?;
            files.extend(written.iter().map(|p| file_name(p)));
            stepped(written.len() as u64);
        } else {
            notes.push(skipped("Bode", c.bode_points));
        }
        if c.coh_points >= 2 {
            let written = plot::lines(out("coherence"), &coherence_plot(o, c.coh))?;
            files.extend(written.iter().map(|p| file_name(p)));
            stepped(written.len() as u64);
        } else {
            notes.push(skipped("coherence", c.coh_points));
        }
    }
    let manifest = manifest_json(
        o,
        samples,
        &opts,
        spectra.n_segments,
        &c.arrays,
        &notes,
        &files,
    );
    let text = serde_json::to_string_pretty(&manifest).map_err(|e| Error::Other(e.to_string()))?;
    write_string(&o.out.join("manifest.json"), &text)?;
    files.push("manifest.json".into());
    stepped(1);
    Ok(Estimate {
        frfs,
        options: opts,
        h1_random_error: c.h1_random_error,
        notes,
        files,
    })
}

/// Reads the input and estimates the cross spectra of every output column against the input
/// column; returns the samples per column, the resolved options and the spectra.
fn read_spectra(o: &EstimateOptions) -> Result<(usize, WelchOptions, CrossSpectra)> {
    let size = std::fs::metadata(&o.input).map_or(0, |m| m.len());
    stage_counting(
        &format!("reading {}", file_name(&o.input)),
        Unit::Bytes,
        size,
    );
    let ts = io::load_counted(&o.input, &mut stepped)?;
    let x = ts.column(&o.input_column)?;
    let ys: Vec<&[f64]> = o
        .output_columns
        .iter()
        .map(|c| ts.column(c))
        .collect::<std::result::Result<_, _>>()?;
    let opts = o
        .welch
        .resolve(o.fs, x.len())
        .map_err(|OptionError { option, error }| {
            invalid(
                &flag(option),
                format!(
                    "{error} (the signal holds {} samples at {:?} Hz)",
                    x.len(),
                    o.fs
                ),
            )
        })?;
    stage_counting(
        &format!(
            "spectra of {} column(s) against {}",
            ys.len(),
            o.input_column
        ),
        Unit::Count("segments"),
        opts.n_segments(x.len()) as u64,
    );
    let spectra = cross_spectra_counted(x, &ys, &opts, || stepped(1))?;
    Ok((x.len(), opts, spectra))
}

/// What an estimate writes per output column: the arrays (manifest entries and data), the
/// CSV's columns, and the curves of the two figures.
struct Columns {
    arrays: Vec<serde_json::Value>,
    data: Vec<(String, Vec<f64>)>,
    header: Vec<String>,
    cols: Vec<Vec<f64>>,
    bode: Vec<Series>,
    coh: Vec<XySeries>,
    bode_points: usize,
    coh_points: usize,
    h1_random_error: Vec<Vec<f64>>,
}

impl Columns {
    /// The columns of `frfs` (one per output column, file stems `stems`), over `f` (Hz).
    fn of(
        o: &EstimateOptions,
        stems: &[String],
        frfs: &[Frf],
        opts: &WelchOptions,
        n_segments: usize,
    ) -> Self {
        let f = frfs[0].freqs.clone();
        let mut c = Columns {
            arrays: vec![json!({"file": "frequency.npy", "unit": "Hz"})],
            data: vec![("frequency.npy".into(), f.clone())],
            header: vec!["frequency".to_string()],
            cols: vec![f.clone()],
            bode: Vec::new(),
            coh: Vec::new(),
            bode_points: 0,
            coh_points: 0,
            h1_random_error: Vec::new(),
        };
        for ((name, stem), frf) in o.output_columns.iter().zip(stems).zip(frfs) {
            let g1 = frf.gain();
            let p1 = frf.phase();
            let g2: Vec<f64> = frf.h2.iter().map(|h| h.norm()).collect();
            let n_d = random_error::effective_averages(opts, n_segments);
            let eps: Vec<f64> = frf
                .coherence
                .iter()
                .map(|&c| random_error::h1_random_error(c, n_d))
                .collect();
            for (q, v, unit) in [
                ("h1_gain", &g1, "output unit / input unit"),
                ("h1_phase", &p1, "rad"),
                ("h2_gain", &g2, "output unit / input unit"),
                ("coherence", &frf.coherence, "1"),
                ("h1_random_error", &eps, "1"),
            ] {
                let file = format!("{q}_{stem}.npy");
                c.arrays
                    .push(json!({"file": file, "unit": unit, "column": name}));
                c.data.push((file, v.clone()));
                c.header.push(format!("{q}_{name}"));
                c.cols.push(v.clone());
            }
            c.bode_points = c.bode_points.max(drawable(&f, &g1, true));
            c.coh_points = c.coh_points.max(drawable(&f, &frf.coherence, false));
            let keep: Vec<usize> = (0..f.len()).filter(|&i| f[i] > 0.0).collect();
            let pick = |v: &[f64]| keep.iter().map(|&i| v[i]).collect::<Vec<_>>();
            let text = if c.bode.is_empty() {
                crate::run::figures::H1_BAND
            } else {
                ""
            };
            c.bode.push(
                Series::new(format!("H1 {name}"), pick(&f), pick(&g1))
                    .phase(pick(&p1))
                    .band(Band::relative(text, &pick(&g1), &pick(&eps))),
            );
            c.h1_random_error.push(eps);
            c.coh
                .push(XySeries::new(name.clone(), pick(&f), pick(&frf.coherence)));
        }
        c
    }
}

/// The `.npy` arrays and `estimate.csv`; returns the files written.
fn write_data(o: &EstimateOptions, c: &Columns) -> Result<Vec<String>> {
    let mut files = Vec::new();
    for (file, v) in &c.data {
        npy::write_f64(&o.out.join(file), &[v.len()], v)?;
        files.push(file.clone());
        stepped(1);
    }
    let n = c.cols[0].len();
    let rows = (0..n).map(|i| c.cols.iter().map(|col| col[i]).collect::<Vec<f64>>());
    write_csv(&o.out.join("estimate.csv"), &c.header, rows)?;
    files.push("estimate.csv".into());
    stepped(1);
    Ok(files)
}

/// The Bode figure of every H1 with its random-error band.
fn bode_plot(o: &EstimateOptions, series: Vec<Series>) -> BodePlot {
    BodePlot {
        title: format!(
            "H1 of {} against {}",
            o.output_columns.join(", "),
            o.input_column
        ),
        x_label: "Frequency [Hz]".into(),
        gain_label: "Gain [output unit / input unit]".into(),
        series,
        log_gain: true,
    }
}

/// The coherence of every output column.
fn coherence_plot(o: &EstimateOptions, series: Vec<XySeries>) -> LinePlot {
    LinePlot {
        title: format!("Coherence against {}", o.input_column),
        x_label: "Frequency [Hz]".into(),
        y_label: "Magnitude-squared coherence [1]".into(),
        series,
        log_x: true,
        log_y: false,
        bands: vec![],
    }
}

/// The manifest: the command, its input, the resolved Welch options, conventions, arrays,
/// notes and files.
fn manifest_json(
    o: &EstimateOptions,
    samples: usize,
    opts: &WelchOptions,
    n_segments: usize,
    arrays: &[serde_json::Value],
    notes: &[String],
    files: &[String],
) -> serde_json::Value {
    json!({
        "status": "complete",
        "command": "estimate",
        "crate_version": env!("CARGO_PKG_VERSION"),
        "input": o.input.display().to_string(),
        "input_column": o.input_column,
        "output_columns": o.output_columns,
        "samples": samples,
        "fs_hz": o.fs,
        "welch": {
            "preset": o.welch.preset.map(|_| "tfestimate"),
            "window": opts.window.kind.name(),
            "symmetry": opts.window.symmetry.name(),
            "nperseg": opts.nperseg,
            "noverlap": opts.noverlap,
            "nfft": opts.nfft,
            "detrend": opts.detrend.name(),
            "n_segments": n_segments,
            "bin_spacing_hz": opts.bin_spacing(),
        },
        "conventions": {
            "h1": "Pxy / Pxx with Pxy = E[conj(X) Y] (scipy csd, MATLAB tfestimate)",
            "h2": "Pyy / conj(Pxy)",
            "phase": "rad, of H1, output relative to input, in (-pi, pi]",
        },
        "arrays": arrays,
        "notes": notes,
        "files": files,
    })
}

fn file_name(p: &Path) -> String {
    p.file_name()
        .map(|n| n.to_string_lossy().into_owned())
        .unwrap_or_default()
}
