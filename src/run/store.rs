//! Finished batches on disk: what makes a run resumable and shardable.
//!
//! A run (or shard `I/N`) owns a contiguous range of variants ([`shard_range`]: shard `I` of
//! `N` takes variants `[I·V/N, (I+1)·V/N)`, so any `N` splits any sweep, an empty share
//! included). It runs that range in batches of at most `B` variants from its start. Each
//! finished batch is written atomically to `batches/batch_<first variant>.npy`, a 2-D f64
//! array (C order) with one row per variant laid out by [`Layout`], and recorded in
//! `progress.json` with its variant range, the engine and precision that computed it, its
//! size and CRC-32, and its integration time. A resumed run verifies every recorded batch
//! ([`read_batch`]) and recomputes the ranges not covered by a good one; the final directory is
//! assembled from the batch files in variant order, so an interrupted-and-resumed run, a
//! merged set of shards and an uninterrupted run write the same bytes.

use super::results::{SpectralFrf, VariantMetrics};
use crate::error::{Error, Result};
use crate::observe::harmonic::Complex64;
use crate::output::{npy, write_atomic, write_string};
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

/// Version of the `progress.json` format (1 had batch indices and no checksums).
pub const PROGRESS_FORMAT: u32 = 2;

/// One finished batch as `progress.json` records it.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct BatchRecord {
    /// First variant (index into the whole sweep).
    pub start: usize,
    /// One past the last variant.
    pub end: usize,
    /// Name of the engine that computed it (e.g. `block-f64-avx512`).
    pub engine: String,
    /// Arithmetic it was computed in: `f64` or `f32`.
    pub precision: String,
    /// Size of the batch file (bytes).
    pub bytes: u64,
    /// CRC-32 (IEEE) of the batch file's bytes, 8 hex digits.
    pub crc32: String,
    /// Integration wall time of the batch (s).
    pub seconds: f64,
    /// RK4 steps of its variants, summed.
    pub variant_steps: u64,
}

impl BatchRecord {
    /// Its variant range.
    pub fn range(&self) -> std::ops::Range<usize> {
        self.start..self.end
    }
}

/// What a run directory in progress records about itself.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Progress {
    /// [`PROGRESS_FORMAT`].
    pub format: u32,
    /// Hash of the sweep file's text.
    pub spec_hash: String,
    /// Variants of the whole sweep.
    pub variants: usize,
    /// Most variants per batch.
    pub batch_size: usize,
    /// Shard index `I` of `N` (`(0, 1)` unsharded).
    pub shard: (usize, usize),
    /// The variants this directory computes, `[start, end)` ([`shard_range`]).
    pub range: (usize, usize),
    /// Row layout of the batch files.
    pub layout: Layout,
    /// Batches finished, in the order they finished.
    pub finished: Vec<BatchRecord>,
}

/// Variants of shard `I` of `N` of a sweep of `variants`: `[I·V/N, (I+1)·V/N)` (contiguous,
/// the shares differ by at most one variant, an empty share when `V < N`).
pub fn shard_range(variants: usize, (i, n): (usize, usize)) -> std::ops::Range<usize> {
    let at = |k: usize| (k as u128 * variants as u128 / n.max(1) as u128) as usize;
    at(i)..at(i + 1)
}

impl Progress {
    /// A directory with nothing finished yet.
    pub fn new(
        spec_hash: String,
        variants: usize,
        batch_size: usize,
        shard: (usize, usize),
        layout: Layout,
    ) -> Self {
        let r = shard_range(variants, shard);
        Self {
            format: PROGRESS_FORMAT,
            spec_hash,
            variants,
            batch_size: batch_size.max(1),
            shard,
            range: (r.start, r.end),
            layout,
            finished: vec![],
        }
    }

    /// Variants of this directory.
    pub fn len(&self) -> usize {
        self.range.1 - self.range.0
    }

    /// Whether this directory has no variants (a shard of a sweep with fewer variants than
    /// shards).
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// The finished batches in variant order.
    pub fn sorted(&self) -> Vec<BatchRecord> {
        let mut v = self.finished.clone();
        v.sort_by_key(|b| b.start);
        v
    }

    /// The batches still to run: every gap of the range that no finished batch covers, cut
    /// into batches of `batch_size` from the gap's start (for an uninterrupted run, batches
    /// `[start + k·B, start + (k+1)·B)`).
    pub fn todo(&self) -> Vec<std::ops::Range<usize>> {
        let mut out = vec![];
        let mut at = self.range.0;
        let cut = |from: usize, to: usize, out: &mut Vec<std::ops::Range<usize>>| {
            let mut lo = from;
            while lo < to {
                let hi = (lo + self.batch_size).min(to);
                out.push(lo..hi);
                lo = hi;
            }
        };
        for b in self.sorted() {
            if b.start > at {
                cut(at, b.start, &mut out);
            }
            at = at.max(b.end);
        }
        cut(at, self.range.1, &mut out);
        out
    }

    /// Whether the finished batches tile the range exactly (no gap, no overlap).
    pub fn complete(&self) -> bool {
        let mut at = self.range.0;
        for b in self.sorted() {
            if b.start != at || b.end <= b.start {
                return false;
            }
            at = b.end;
        }
        at == self.range.1
    }

    /// Integration seconds and RK4 steps of all finished batches (every invocation, every
    /// shard of a merged run).
    pub fn compute(&self) -> (f64, u64) {
        self.finished
            .iter()
            .fold((0.0, 0), |(s, n), b| (s + b.seconds, n + b.variant_steps))
    }
}

/// `progress.json` of a directory.
pub fn progress_path(dir: &Path) -> PathBuf {
    dir.join("progress.json")
}

/// The batch file of the batch that starts at variant `start`.
pub fn batch_path(dir: &Path, start: usize) -> PathBuf {
    dir.join("batches").join(batch_name(start))
}

/// File name of the batch that starts at variant `start`.
pub fn batch_name(start: usize) -> String {
    format!("batch_{start:09}.npy")
}

/// Reads `progress.json`, if present.
pub fn read_progress(dir: &Path) -> Result<Option<Progress>> {
    let p = progress_path(dir);
    if !p.exists() {
        return Ok(None);
    }
    let text = std::fs::read_to_string(&p).map_err(|e| Error::io(&p, e))?;
    let v: serde_json::Value = serde_json::from_str(&text).map_err(|e| {
        Error::Other(format!(
            "{}: not a frfsweep progress file: {e}",
            p.display()
        ))
    })?;
    if v.get("format").and_then(|f| f.as_u64()) != Some(PROGRESS_FORMAT as u64) {
        return Err(Error::Other(format!(
            "{}: written by another version of frfsweep (progress format {}, this one reads {PROGRESS_FORMAT}): rerun with --overwrite",
            p.display(),
            v.get("format").map(|f| f.to_string()).unwrap_or_else(|| "1".into())
        )));
    }
    serde_json::from_value(v).map(Some).map_err(|e| {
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

/// CRC-32 (IEEE) of bytes, as [`BatchRecord::crc32`] writes it.
pub fn crc32(bytes: &[u8]) -> String {
    format!("{:08x}", crc32fast::hash(bytes))
}

/// Writes one finished batch (variants `start..start + variants.len()`) atomically; returns
/// its size (bytes) and CRC-32.
pub fn write_batch(
    dir: &Path,
    start: usize,
    layout: &Layout,
    variants: &[VariantMetrics],
) -> Result<(u64, String)> {
    std::fs::create_dir_all(dir.join("batches")).map_err(|e| Error::io(dir.join("batches"), e))?;
    let mut data = Vec::with_capacity(variants.len() * layout.width());
    for v in variants {
        data.extend(layout.row(v));
    }
    let bytes = npy::encode_f64(&[variants.len(), layout.width()], &data)?;
    let path = batch_path(dir, start);
    write_atomic(&path, |w| std::io::Write::write_all(w, &bytes))?;
    Ok((bytes.len() as u64, crc32(&bytes)))
}

/// Reads the batch of `rec` from `dir` back, verified: the file's size and CRC-32 against the
/// record, then a C-order f64 array of shape `[rec.end - rec.start, layout.width()]`. Any
/// failure is [`Error::BadBatch`] naming the file. `freqs` are the band's frequencies (Hz).
pub fn read_batch(
    dir: &Path,
    rec: &BatchRecord,
    layout: &Layout,
    freqs: &[f64],
) -> Result<Vec<VariantMetrics>> {
    let path = batch_path(dir, rec.start);
    let bad = |reason: String| Error::BadBatch {
        path: path.clone(),
        reason,
    };
    let bytes = std::fs::read(&path).map_err(|e| bad(format!("cannot be read ({e})")))?;
    if bytes.len() as u64 != rec.bytes {
        return Err(bad(format!(
            "{} bytes, progress.json recorded {} (truncated or replaced)",
            bytes.len(),
            rec.bytes
        )));
    }
    let crc = crc32(&bytes);
    if crc != rec.crc32 {
        return Err(bad(format!(
            "CRC-32 {crc}, progress.json recorded {} (changed since it was written, or another batch's file)",
            rec.crc32
        )));
    }
    let npy = npyz::NpyFile::new(&bytes[..]).map_err(|e| bad(format!("not a .npy file ({e})")))?;
    if npy.order() != npyz::Order::C {
        return Err(bad("is in Fortran order, batch files are C order".into()));
    }
    let shape: Vec<u64> = npy.shape().to_vec();
    let want = [(rec.end - rec.start) as u64, layout.width() as u64];
    if shape != want {
        return Err(bad(format!(
            "has shape {shape:?}, expected {want:?} (variants {}..{})",
            rec.start, rec.end
        )));
    }
    let data = npy
        .into_vec::<f64>()
        .map_err(|e| bad(format!("unreadable data ({e})")))?;
    if data.len() != (rec.end - rec.start) * layout.width() {
        return Err(bad(format!(
            "holds {} values, expected {}",
            data.len(),
            (rec.end - rec.start) * layout.width()
        )));
    }
    Ok(data
        .chunks(layout.width())
        .map(|r| layout.metrics(r, freqs))
        .collect())
}
