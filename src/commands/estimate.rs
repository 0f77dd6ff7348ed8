//! `frfsweep estimate`: FRFs of measured (or exported) time histories, with the same Welch
//! options as a sweep file's `[spectral]` table: H1, H2 and coherence of each output column
//! against the input column, written as CSV, `.npy` and Bode plots.

use crate::error::{Error, Result};
use crate::io;
use crate::output::{npy, write_csv};
use crate::plot::{self, BodePlot, LinePlot, Output, Series, XySeries};
use crate::spectral::{estimate_frfs, Frf};
use crate::sweep::build::welch_options;
use crate::sweep::spec::SpectralSpec;
use std::path::PathBuf;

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
    /// Welch options, as in a sweep file's `[spectral]`.
    pub spectral: SpectralSpec,
    /// Output directory.
    pub out: PathBuf,
    /// Plot formats (`png`, `svg`).
    pub formats: Vec<String>,
}

/// Estimates and writes; returns the FRFs (one per output column).
pub fn run(o: &EstimateOptions) -> Result<Vec<Frf>> {
    if !(o.fs > 0.0 && o.fs.is_finite()) {
        return Err(Error::Other(format!(
            "--fs must be a positive sample rate in Hz (got {})",
            o.fs
        )));
    }
    if o.output_columns.is_empty() {
        return Err(Error::Other("give at least one --output-column".into()));
    }
    let ts = io::load(&o.input)?;
    let x = ts.column(&o.input_column)?;
    let ys: Vec<&[f64]> = o
        .output_columns
        .iter()
        .map(|c| ts.column(c))
        .collect::<std::result::Result<_, _>>()?;
    let opts = welch_options(&o.spectral, o.fs, x.len()).map_err(|(field, reason)| {
        Error::Other(format!("--{}: {reason}", field.replace('_', "-")))
    })?;
    let frfs = estimate_frfs(x, &ys, &opts)?;
    std::fs::create_dir_all(&o.out).map_err(|e| Error::io(&o.out, e))?;
    let f = frfs[0].freqs.clone();
    npy::write_f64(&o.out.join("frequency.npy"), &[f.len()], &f)?;
    let mut header = vec!["frequency".to_string()];
    let mut cols = vec![f.clone()];
    let formats = super::plot_formats(&o.formats);
    let mut bode = Vec::new();
    let mut coh = Vec::new();
    for (name, frf) in o.output_columns.iter().zip(&frfs) {
        let g1: Vec<f64> = frf.h1.iter().map(|h| h.norm()).collect();
        let p1: Vec<f64> = frf.h1.iter().map(|h| h.arg()).collect();
        let g2: Vec<f64> = frf.h2.iter().map(|h| h.norm()).collect();
        let safe: String = name
            .chars()
            .map(|c| if c.is_ascii_alphanumeric() { c } else { '_' })
            .collect();
        for (q, v) in [
            ("h1_gain", &g1),
            ("h1_phase", &p1),
            ("h2_gain", &g2),
            ("coherence", &frf.coherence),
        ] {
            npy::write_f64(&o.out.join(format!("{q}_{safe}.npy")), &[f.len()], v)?;
            header.push(format!("{q}_{name}"));
            cols.push(v.clone());
        }
        let keep: Vec<usize> = (0..f.len()).filter(|&i| f[i] > 0.0).collect();
        let pick = |v: &[f64]| keep.iter().map(|&i| v[i]).collect::<Vec<_>>();
        bode.push(Series::new(format!("H1 {name}"), pick(&f), pick(&g1)).phase(pick(&p1)));
        coh.push(XySeries::new(name.clone(), pick(&f), pick(&frf.coherence)));
    }
    let rows = (0..f.len()).map(|i| cols.iter().map(|c| c[i]).collect::<Vec<f64>>());
    write_csv(&o.out.join("estimate.csv"), &header, rows)?;
    if !formats.is_empty() {
        plot::bode(
            Output::new(o.out.join("bode")).formats(&formats),
            &BodePlot {
                title: format!(
                    "H1 of {} against {}",
                    o.output_columns.join(", "),
                    o.input_column
                ),
                x_label: "Frequency [Hz]".into(),
                gain_label: "Gain [output unit / input unit]".into(),
                series: bode,
                log_gain: true,
            },
        )?;
        plot::lines(
            Output::new(o.out.join("coherence")).formats(&formats),
            &LinePlot {
                title: format!("Coherence against {}", o.input_column),
                x_label: "Frequency [Hz]".into(),
                y_label: "Magnitude-squared coherence [1]".into(),
                series: coh,
                log_x: true,
                log_y: false,
            },
        )?;
    }
    Ok(frfs)
}
