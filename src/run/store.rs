//! Finished batches on disk: what makes a run resumable and shardable.
//!
//! Variants run in batches of a fixed size; batch `b` holds variants `[b·B, (b+1)·B)`. Each
//! finished batch is written atomically to `batches/batch_<b>.npy`, a 2-D f64 array with one
//! row per variant laid out by [`Layout`], and recorded in `progress.json`. A resumed run skips
//! the batches on disk; a shard `I/N` runs the batches with `b mod N = I`; the final directory
//! is assembled from the batch files, so an interrupted-and-resumed run, a merged set of shards
//! and an uninterrupted run write the same bytes.

use super::results::{SpectralFrf, VariantMetrics};
use crate::error::{Error, Result};
use crate::observe::harmonic::Complex64;
use crate::output::{npy, write_string};
use serde::{Deserialize, Serialize};
use std::path::{Path, PathBuf};

/// Column layout of a variant's row.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub struct Layout {
    /// Reported responses.
    pub responses: usize,
    /// Whether first-harmonic FRFs (and THD) are present.
    pub harmonic: bool,
    /// Histogram bins (0 for none).
    pub bins: usize,
    /// Welch frequencies in the band (0 for none).
    pub freqs: usize,
}

impl Layout {
    /// Row width (values).
    pub fn width(&self) -> usize {
        let n = self.responses;
        let h = if self.harmonic { 3 * n } else { 0 };
        h + 2 * n + 4 + self.bins + 1 + 5 * n * self.freqs
    }

    /// The row of a variant.
    pub fn row(&self, v: &VariantMetrics) -> Vec<f64> {
        let mut r = Vec::with_capacity(self.width());
        if self.harmonic {
            for h in &v.frf {
                r.extend([h.re, h.im]);
            }
            r.extend(&v.thd);
        }
        r.extend(&v.peak);
        r.extend(&v.rms);
        r.extend([
            v.lift_off_fraction,
            v.bump_stop_fraction,
            v.diverged_at,
            v.steps as f64,
        ]);
        match &v.histogram {
            Some(c) => r.extend(c.iter().map(|&x| x as f64)),
            None => r.extend(std::iter::repeat_n(0.0, self.bins)),
        }
        r.push(
            v.spectra
                .as_ref()
                .map(|s| s.segments as f64)
                .unwrap_or(-1.0),
        );
        for k in 0..self.responses {
            for j in 0..self.freqs {
                match &v.spectra {
                    Some(s) => r.extend([
                        s.h1[k][j].re,
                        s.h1[k][j].im,
                        s.h2[k][j].re,
                        s.h2[k][j].im,
                        s.coherence[k][j],
                    ]),
                    None => r.extend([f64::NAN; 5]),
                }
            }
        }
        debug_assert_eq!(r.len(), self.width());
        r
    }

    /// A variant back from its row (histories are not kept in rows); `freqs` are the band's
    /// frequencies (Hz).
    pub fn metrics(&self, r: &[f64], freqs: &[f64]) -> VariantMetrics {
        let n = self.responses;
        let mut i = 0;
        let mut take = |k: usize| {
            let s = &r[i..i + k];
            i += k;
            s
        };
        let (frf, thd) = if self.harmonic {
            let f = take(2 * n)
                .chunks(2)
                .map(|c| Complex64::new(c[0], c[1]))
                .collect();
            (f, take(n).to_vec())
        } else {
            (vec![], vec![])
        };
        let peak = take(n).to_vec();
        let rms = take(n).to_vec();
        let m = take(4).to_vec();
        let hist = take(self.bins)
            .iter()
            .map(|&x| x as u64)
            .collect::<Vec<_>>();
        let segments = take(1)[0];
        let spectra = if self.freqs > 0 && segments >= 0.0 {
            let mut s = SpectralFrf {
                freqs: freqs.to_vec(),
                h1: vec![],
                h2: vec![],
                coherence: vec![],
                segments: segments as usize,
            };
            for _ in 0..n {
                let block = take(5 * self.freqs);
                s.h1.push(
                    block
                        .chunks(5)
                        .map(|c| Complex64::new(c[0], c[1]))
                        .collect(),
                );
                s.h2.push(
                    block
                        .chunks(5)
                        .map(|c| Complex64::new(c[2], c[3]))
                        .collect(),
                );
                s.coherence.push(block.chunks(5).map(|c| c[4]).collect());
            }
            Some(s)
        } else {
            None
        };
        VariantMetrics {
            frf,
            thd,
            peak,
            rms,
            lift_off_fraction: m[0],
            bump_stop_fraction: m[1],
            diverged_at: m[2],
            steps: m[3] as u64,
            histogram: (self.bins > 0).then_some(hist),
            history: None,
            spectra,
        }
    }
}

/// What a run directory in progress records about itself.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Progress {
    /// Hash of the sweep file's text.
    pub spec_hash: String,
    /// Variants.
    pub variants: usize,
    /// Variants per batch.
    pub batch_size: usize,
    /// Shard index `I` of `N`.
    pub shard: (usize, usize),
    /// Row layout of the batch files.
    pub layout: Layout,
    /// Engine name.
    pub engine: String,
    /// Batches finished, in the order they finished.
    pub finished: Vec<usize>,
}

impl Progress {
    /// Number of batches of the whole run.
    pub fn batches(&self) -> usize {
        self.variants.div_ceil(self.batch_size)
    }

    /// Batches this shard runs.
    pub fn my_batches(&self) -> Vec<usize> {
        (0..self.batches())
            .filter(|b| b % self.shard.1 == self.shard.0)
            .collect()
    }

    /// Variant range of batch `b`.
    pub fn range(&self, b: usize) -> std::ops::Range<usize> {
        b * self.batch_size..((b + 1) * self.batch_size).min(self.variants)
    }
}

/// `progress.json` of a directory.
pub fn progress_path(dir: &Path) -> PathBuf {
    dir.join("progress.json")
}

/// The batch file of batch `b`.
pub fn batch_path(dir: &Path, b: usize) -> PathBuf {
    dir.join("batches").join(format!("batch_{b:06}.npy"))
}

/// Reads `progress.json`, if present.
pub fn read_progress(dir: &Path) -> Result<Option<Progress>> {
    let p = progress_path(dir);
    if !p.exists() {
        return Ok(None);
    }
    let text = std::fs::read_to_string(&p).map_err(|e| Error::io(&p, e))?;
    serde_json::from_str(&text).map(Some).map_err(|e| {
        Error::Other(format!(
            "{}: not a frfsweep progress file: {e}",
            p.display()
        ))
    })
}

/// Writes `progress.json` atomically.
pub fn write_progress(dir: &Path, p: &Progress) -> Result<()> {
    let text = serde_json::to_string_pretty(p).map_err(|e| Error::Other(e.to_string()))?;
    write_string(&progress_path(dir), &text)
}

/// Writes one finished batch atomically.
pub fn write_batch(
    dir: &Path,
    b: usize,
    layout: &Layout,
    variants: &[VariantMetrics],
) -> Result<()> {
    std::fs::create_dir_all(dir.join("batches")).map_err(|e| Error::io(dir.join("batches"), e))?;
    let mut data = Vec::with_capacity(variants.len() * layout.width());
    for v in variants {
        data.extend(layout.row(v));
    }
    npy::write_f64(
        &batch_path(dir, b),
        &[variants.len(), layout.width()],
        &data,
    )
}

/// Reads batch `b` back: its variants' metrics.
pub fn read_batch(
    dir: &Path,
    b: usize,
    layout: &Layout,
    freqs: &[f64],
) -> Result<Vec<VariantMetrics>> {
    let p = batch_path(dir, b);
    let (shape, data) = npy::read_f64(&p)?;
    if shape.len() != 2 || shape[1] != layout.width() {
        return Err(Error::Other(format!(
            "{}: has shape {shape:?}, expected [n, {}]: written by a different spec or version",
            p.display(),
            layout.width()
        )));
    }
    Ok(data
        .chunks(layout.width())
        .map(|r| layout.metrics(r, freqs))
        .collect())
}
