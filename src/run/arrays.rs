//! The arrays of a run directory: each one's manifest entry, its `.npy` file and, with `mat`,
//! its variable in the run's one `.mat` file; and the tables of per-variant quantities that
//! the arrays and `variants.csv` / `frf.csv` share.

use super::results::SpectralFrf;
use super::{SweepResults, VariantMetrics};
use crate::error::Result;
use crate::model::Response;
use crate::observe::harmonic::Complex64;
use crate::output::{mat, npy};
use crate::spectral::random_error;
use crate::sweep::units::parameter_unit;
use crate::sweep::SweepFile;
use serde_json::json;
use std::path::Path;

/// A per-response quantity of a variant: its name prefix, its unit for a response, and its
/// value for response `k` of a variant.
pub(super) struct ResponseQuantity {
    /// The prefix of `<prefix>_<response>`.
    pub prefix: &'static str,
    /// The unit for a response.
    pub unit: fn(Response) -> &'static str,
    /// The value for response `k`.
    pub value: fn(&VariantMetrics, usize) -> f64,
}

/// The first-harmonic quantities of a sine run, per response: gain, phase (rad), THD (1).
pub(super) const FRF_QUANTITIES: [ResponseQuantity; 3] = [
    ResponseQuantity {
        prefix: "gain",
        unit: Response::frf_unit,
        value: |v, k| v.frf[k].norm(),
    },
    ResponseQuantity {
        prefix: "phase",
        unit: |_| "rad",
        value: |v, k| v.frf[k].arg(),
    },
    ResponseQuantity {
        prefix: "thd",
        unit: |_| "1",
        value: |v, k| v.thd[k],
    },
];

/// The level quantities of every run, per response: peak and RMS (response unit).
pub(super) const LEVEL_QUANTITIES: [ResponseQuantity; 2] = [
    ResponseQuantity {
        prefix: "peak",
        unit: Response::unit,
        value: |v, k| v.peak[k],
    },
    ResponseQuantity {
        prefix: "rms",
        unit: Response::unit,
        value: |v, k| v.rms[k],
    },
];

/// The per-response quantities of a run, in column order: the first-harmonic ones when the
/// run has them, then the levels.
pub(super) fn response_quantities(has_frf: bool) -> Vec<&'static ResponseQuantity> {
    let frf: &'static [ResponseQuantity] = if has_frf { &FRF_QUANTITIES } else { &[] };
    frf.iter().chain(LEVEL_QUANTITIES.iter()).collect()
}

/// The scalar quantities of a variant: name, unit and value.
pub(super) type VariantQuantity = (&'static str, &'static str, fn(&VariantMetrics) -> f64);

/// Lift-off and bump-stop fractions (1) and the divergence time (s, NaN if none).
pub(super) const VARIANT_QUANTITIES: [VariantQuantity; 3] = [
    ("lift_off_fraction", "1", |v| v.lift_off_fraction),
    ("bump_stop_fraction", "1", |v| v.bump_stop_fraction),
    ("diverged_at", "s", |v| v.diverged_at),
];

/// A Welch estimate per response and frequency line: name prefix, unit for a response, and
/// its value at response `k`, line `j`.
pub(super) type SpectralQuantity = (
    &'static str,
    fn(Response) -> &'static str,
    fn(&SpectralFrf, usize, usize) -> f64,
);

/// |H1|, arg H1 (rad), |H2| and coherence (1): the arrays and the columns of `frf.csv`.
pub(super) const SPECTRAL_QUANTITIES: [SpectralQuantity; 4] = [
    ("h1_gain", Response::frf_unit, |s, k, j| s.h1[k][j].norm()),
    ("h1_phase", |_| "rad", |s, k, j| s.h1[k][j].arg()),
    ("h2_gain", Response::frf_unit, |s, k, j| s.h2[k][j].norm()),
    ("coherence", |_| "1", |s, k, j| s.coherence[k][j]),
];

/// The grid of a run: its array shape (`[1]` without axes) and dimension names.
pub(super) struct Layout {
    /// Shape of a per-variant array.
    pub shape: Vec<usize>,
    /// Dimension names of a per-variant array.
    pub grid: Vec<String>,
}

impl Layout {
    /// The layout of `file`.
    pub fn of(file: &SweepFile) -> Self {
        let shape = if file.axes.is_empty() {
            vec![1]
        } else {
            file.shape()
        };
        Self {
            shape,
            grid: super::writer::grid_dims(file),
        }
    }

    /// The grid's dimension names followed by `extra`.
    pub fn dims(&self, extra: &[&str]) -> Vec<String> {
        self.grid
            .iter()
            .cloned()
            .chain(extra.iter().map(|s| s.to_string()))
            .collect()
    }

    /// The grid's shape followed by `extra`.
    fn shape_with(&self, extra: usize) -> Vec<usize> {
        let mut s = self.shape.clone();
        s.push(extra);
        s
    }
}

/// The arrays written so far: manifest entries, `.mat` variables and files.
pub(super) struct Arrays<'a> {
    dir: &'a Path,
    npy_on: bool,
    mat_on: bool,
    /// The manifest's `arrays`.
    pub entries: Vec<serde_json::Value>,
    /// The variables of `run.mat`.
    pub mat_vars: Vec<mat::Variable>,
    /// The files written, in order.
    pub files: Vec<String>,
}

impl<'a> Arrays<'a> {
    /// No arrays yet, for `dir`; `.npy` files and `.mat` variables as the formats say.
    pub fn new(dir: &'a Path, npy_on: bool, mat_on: bool) -> Self {
        Self {
            dir,
            npy_on,
            mat_on,
            entries: vec![],
            mat_vars: vec![],
            files: vec![],
        }
    }

    /// One array: its entry, its `.npy` file and its `.mat` variable.
    pub fn put(
        &mut self,
        name: String,
        unit: &str,
        dim_names: Vec<String>,
        shape: &[usize],
        data: Vec<f64>,
    ) -> Result<()> {
        self.entries.push(json!({
            "name": name.trim_end_matches(".npy"),
            "file": self.npy_on.then_some(&name),
            "unit": unit,
            "dims": dim_names,
            "shape": shape,
        }));
        if self.npy_on {
            npy::write_f64(&self.dir.join(&name), shape, &data)?;
            self.files.push(name.clone());
        }
        if self.mat_on {
            self.mat_vars.push(mat::Variable {
                name: name.trim_end_matches(".npy").to_string(),
                shape: shape.to_vec(),
                data,
            });
        }
        Ok(())
    }

    /// `axis_<parameter>.npy`: the values of each axis.
    pub fn put_axes(&mut self, file: &SweepFile) -> Result<()> {
        for a in &file.axes {
            let dim = if file.is_grid() {
                safe(&a.parameter)
            } else {
                "sample".to_string()
            };
            self.put(
                format!("axis_{}.npy", safe(&a.parameter)),
                parameter_unit(&a.parameter).unwrap_or("unknown"),
                vec![dim],
                &[a.values.len()],
                a.values.clone(),
            )?;
        }
        Ok(())
    }

    /// The per-variant quantities over the grid: per response, then per variant.
    pub fn put_variant_metrics(
        &mut self,
        res: &SweepResults,
        layout: &Layout,
        has_frf: bool,
    ) -> Result<()> {
        let quantities = response_quantities(has_frf);
        for (k, r) in res.responses.iter().enumerate() {
            for q in &quantities {
                self.put(
                    format!("{}_{}.npy", q.prefix, r.name()),
                    (q.unit)(*r),
                    layout.dims(&[]),
                    &layout.shape,
                    res.variants.iter().map(|v| (q.value)(v, k)).collect(),
                )?;
            }
        }
        for (name, unit, value) in VARIANT_QUANTITIES {
            self.put(
                format!("{name}.npy"),
                unit,
                layout.dims(&[]),
                &layout.shape,
                res.variants.iter().map(value).collect(),
            )?;
        }
        Ok(())
    }

    /// The deflection PDF (1/m) over the grid and bins, and the bin edges (m), when the run
    /// kept a histogram.
    pub fn put_histogram(&mut self, res: &SweepResults, layout: &Layout) -> Result<()> {
        let Some(edges) = &res.histogram_edges else {
            return Ok(());
        };
        let bins = edges.len() - 1;
        let w = edges[1] - edges[0];
        let mut data = Vec::with_capacity(res.variants.len() * bins);
        for v in &res.variants {
            let c = v.histogram.as_ref().expect("histogram on for all variants");
            let sum: u64 = c.iter().sum::<u64>().max(1);
            data.extend(c.iter().map(|&x| x as f64 / (sum as f64 * w)));
        }
        self.put(
            "deflection_pdf.npy".into(),
            "1/m",
            layout.dims(&["bin"]),
            &layout.shape_with(bins),
            data,
        )?;
        self.put(
            "deflection_bin_edges.npy".into(),
            "m",
            vec!["bin_edge".into()],
            &[edges.len()],
            edges.clone(),
        )
    }

    /// The best linear approximation of a multisine run: [grid without realizations..., line].
    pub fn put_bla(&mut self, file: &SweepFile, res: &SweepResults, layout: &Layout) -> Result<()> {
        let Some(b) = super::bla::of_run(file, res) else {
            return Ok(());
        };
        let mut bshape = b.shape.clone();
        let realization = safe(crate::sweep::build::REALIZATION_AXIS);
        let mut bdims: Vec<String> = layout
            .grid
            .iter()
            .filter(|d| **d != realization)
            .cloned()
            .collect();
        if bshape.is_empty() {
            bshape.push(1);
        }
        if bdims.len() != bshape.len() {
            bdims = vec!["point".into()];
        }
        bshape.push(b.frequency.len());
        bdims.push("line".into());
        self.put(
            "bla_frequency.npy".into(),
            "Hz",
            vec!["line".into()],
            &[b.frequency.len()],
            b.frequency.clone(),
        )?;
        for (r, x) in res.responses.iter().zip(&b.responses) {
            let flat = |f: &dyn Fn(&Complex64) -> f64| x.bla.iter().flatten().map(f).collect();
            self.put(
                format!("bla_gain_{}.npy", r.name()),
                r.frf_unit(),
                bdims.clone(),
                &bshape,
                flat(&|h| h.norm()),
            )?;
            self.put(
                format!("bla_phase_{}.npy", r.name()),
                "rad",
                bdims.clone(),
                &bshape,
                flat(&|h| h.arg()),
            )?;
            for (name, v) in [
                ("distortion", &x.distortion),
                ("noise", &x.noise),
                ("bla_std", &x.std),
            ] {
                self.put(
                    format!("{name}_{}.npy", r.name()),
                    "1",
                    bdims.clone(),
                    &bshape,
                    v.iter().flatten().copied().collect(),
                )?;
            }
        }
        Ok(())
    }

    /// Welch FRFs: [grid..., frequency] arrays, NaN for a variant without spectra. Returns
    /// whether any variant had them.
    pub fn put_spectra(&mut self, res: &SweepResults, layout: &Layout) -> Result<bool> {
        let Some(first) = res.variants.iter().find_map(|v| v.spectra.as_ref()) else {
            return Ok(false);
        };
        let nf = first.freqs.len();
        let sshape = layout.shape_with(nf);
        self.put(
            "frf_frequency.npy".into(),
            "Hz",
            vec!["frequency".into()],
            &[nf],
            first.freqs.clone(),
        )?;
        let nan = vec![f64::NAN; nf];
        let gather = |f: &dyn Fn(&SpectralFrf) -> Vec<f64>| -> Vec<f64> {
            res.variants
                .iter()
                .flat_map(|v| v.spectra.as_ref().map(f).unwrap_or_else(|| nan.clone()))
                .collect()
        };
        for (k, r) in res.responses.iter().enumerate() {
            for (prefix, unit, value) in SPECTRAL_QUANTITIES {
                self.put(
                    format!("{prefix}_{}.npy", r.name()),
                    unit(*r),
                    layout.dims(&["frequency"]),
                    &sshape,
                    gather(&|s| (0..s.freqs.len()).map(|j| value(s, k, j)).collect()),
                )?;
            }
            // Bendat and Piersol's normalized random error of |H1|, overlap-corrected
            if let Some(sp) = res.plans.first().and_then(|p| p.spectral.as_ref()) {
                self.put(
                    format!("h1_random_error_{}.npy", r.name()),
                    "1",
                    layout.dims(&["frequency"]),
                    &sshape,
                    gather(&|s| {
                        let n_d = random_error::effective_averages(&sp.options, s.segments);
                        s.coherence[k]
                            .iter()
                            .map(|&c| random_error::h1_random_error(c, n_d))
                            .collect()
                    }),
                )?;
            }
        }
        Ok(true)
    }
}

/// A name as it goes into a file name: ASCII letters, digits, `_` and `-`; anything else `_`.
pub(super) fn safe(name: &str) -> String {
    name.chars()
        .map(|c| {
            if c.is_ascii_alphanumeric() || c == '_' || c == '-' {
                c
            } else {
                '_'
            }
        })
        .collect()
}
