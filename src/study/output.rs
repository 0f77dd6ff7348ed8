//! A study directory: CSV and `.npy` files, figures, a JSON result and `manifest.json` last,
//! with the key tables in it so that `frfsweep report DIR` can show them.

use crate::error::{Error, Result};
use crate::output::{npy, write_csv, write_string};
use crate::plot::{Format, Output};
use serde::Serialize;
use serde_json::{json, Value};
use std::path::{Path, PathBuf};
use std::time::{Instant, SystemTime};

/// A table of text cells for the manifest and the report.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Table {
    /// Caption.
    pub title: String,
    /// Column names (with units).
    pub header: Vec<String>,
    /// Rows of cells.
    pub rows: Vec<Vec<String>>,
}

impl Table {
    /// An empty table.
    pub fn new(title: impl Into<String>, header: &[&str]) -> Self {
        Self {
            title: title.into(),
            header: header.iter().map(|s| s.to_string()).collect(),
            rows: vec![],
        }
    }

    /// Appends a row.
    pub fn row(&mut self, cells: Vec<String>) {
        self.rows.push(cells);
    }
}

/// Files of a study being written.
#[derive(Debug)]
pub struct StudyDir {
    /// The directory.
    pub dir: PathBuf,
    files: Vec<String>,
    figures: Vec<String>,
    tables: Vec<Table>,
    formats: Vec<Format>,
    figures_skipped: Option<String>,
    started: SystemTime,
    t0: Instant,
}

impl StudyDir {
    /// Creates `dir` (and removes an old manifest, so an interrupted study never looks
    /// complete); figures in `formats`. A build without the `plot` feature draws none: it says
    /// so once on stderr and in the manifest's `figures_skipped`.
    pub fn create(dir: &Path, formats: &[Format]) -> Result<Self> {
        crate::run::writer::prepare(dir)?;
        let figures_skipped = crate::plot::skipped(formats);
        if let Some(line) = &figures_skipped {
            eprintln!("{line}");
        }
        let formats = if figures_skipped.is_some() {
            vec![]
        } else {
            formats.to_vec()
        };
        Ok(Self {
            dir: dir.to_path_buf(),
            files: vec![],
            figures: vec![],
            tables: vec![],
            formats,
            figures_skipped,
            started: SystemTime::now(),
            t0: Instant::now(),
        })
    }

    /// Writes a CSV table.
    pub fn csv(
        &mut self,
        name: &str,
        header: &[String],
        rows: impl IntoIterator<Item = Vec<f64>>,
    ) -> Result<()> {
        write_csv(&self.dir.join(name), header, rows)?;
        self.files.push(name.into());
        Ok(())
    }

    /// Writes a CSV whose cells are already text.
    pub fn text_csv(&mut self, name: &str, header: &[String], rows: &[Vec<String>]) -> Result<()> {
        crate::output::write_atomic(&self.dir.join(name), |w| {
            let mut out = csv::Writer::from_writer(w);
            let io = |e: csv::Error| std::io::Error::other(e.to_string());
            out.write_record(header).map_err(io)?;
            for r in rows {
                out.write_record(r).map_err(io)?;
            }
            out.flush()
        })?;
        self.files.push(name.into());
        Ok(())
    }

    /// Writes a `.npy` array.
    pub fn npy(&mut self, name: &str, shape: &[usize], data: &[f64]) -> Result<()> {
        npy::write_f64(&self.dir.join(name), shape, data)?;
        self.files.push(name.into());
        Ok(())
    }

    /// Writes pretty JSON.
    pub fn json(&mut self, name: &str, value: &Value) -> Result<()> {
        let text = serde_json::to_string_pretty(value).map_err(|e| Error::Other(e.to_string()))?;
        write_string(&self.dir.join(name), &text)?;
        self.files.push(name.into());
        Ok(())
    }

    /// Where a figure with file stem `stem` goes; `None` when no figure format is on.
    pub fn figure(&self, stem: &str) -> Option<Output> {
        (!self.formats.is_empty()).then(|| Output::new(self.dir.join(stem)).formats(&self.formats))
    }

    /// Records the files a plot wrote.
    pub fn record(&mut self, paths: Vec<PathBuf>) {
        for p in paths {
            if let Some(n) = p.file_name() {
                let n = n.to_string_lossy().into_owned();
                self.figures.push(n.clone());
                self.files.push(n);
            }
        }
    }

    /// Draws a figure when figures are on: `draw(output)` returns the files written.
    pub fn plot(
        &mut self,
        stem: &str,
        draw: impl FnOnce(Output) -> std::result::Result<Vec<PathBuf>, crate::plot::PlotError>,
    ) -> Result<()> {
        if let Some(o) = self.figure(stem) {
            let paths = draw(o)?;
            self.record(paths);
        }
        Ok(())
    }

    /// Adds a table to the manifest (and the report).
    pub fn table(&mut self, t: Table) {
        self.tables.push(t);
    }

    /// Writes `manifest.json` (last): the study's name, a title, its summary numbers, tables,
    /// figures and files. Returns the directory.
    pub fn finish(self, study: &str, title: &str, summary: Value) -> Result<PathBuf> {
        let ended = SystemTime::now();
        let manifest = json!({
            "status": "complete",
            "kind": "study",
            "study": study,
            "name": title,
            "crate_version": env!("CARGO_PKG_VERSION"),
            "started": humantime::format_rfc3339_seconds(self.started).to_string(),
            "ended": humantime::format_rfc3339_seconds(ended).to_string(),
            "total_seconds": self.t0.elapsed().as_secs_f64(),
            "summary": summary,
            "tables": self.tables,
            "figures": self.figures,
            "figures_skipped": self.figures_skipped,
            "files": self.files,
        });
        let text =
            serde_json::to_string_pretty(&manifest).map_err(|e| Error::Other(e.to_string()))?;
        write_string(&self.dir.join("manifest.json"), &text)?;
        Ok(self.dir)
    }
}

/// Output directory of a study: `--out`, else `<file's output>-<suffix>`, else
/// `out/<file name>-<suffix>`.
pub fn out_dir(out: Option<&Path>, file: &crate::sweep::SweepFile, suffix: &str) -> PathBuf {
    if let Some(o) = out {
        return o.to_path_buf();
    }
    let base = file
        .spec
        .output
        .clone()
        .unwrap_or_else(|| format!("out/{}", file.spec.name));
    PathBuf::from(format!("{base}-{suffix}"))
}
