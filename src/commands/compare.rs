//! `frfsweep compare RUN_A RUN_B [--rtol X] [--atol Y]`: array-by-array comparison of two run
//! directories (gains, phases, metrics), the worst differences with where they occur, and a
//! verdict: how a team checks in CI that a new damper table or release did not move their
//! maps, and how a GPU run is checked against a CPU run.

use crate::error::{Error, Result};
use crate::output::npy;
use std::path::Path;

/// The comparison of one array.
#[derive(Debug, Clone)]
pub struct ArrayDiff {
    /// File name.
    pub name: String,
    /// Values compared (finite in both).
    pub compared: usize,
    /// Largest `|a - b|`.
    pub max_abs: f64,
    /// Largest `|a - b| / |b|`.
    pub max_rel: f64,
    /// Median relative difference.
    pub median_rel: f64,
    /// Flat index of the worst violation (or the largest difference).
    pub worst_index: usize,
    /// Grid coordinates of the worst index.
    pub worst_coords: Vec<usize>,
    /// Values beyond `atol + rtol |b|`.
    pub violations: usize,
    /// Entries finite in one run and not in the other.
    pub nan_mismatch: usize,
}

/// Everything compared.
#[derive(Debug, Clone)]
pub struct Comparison {
    /// Per array present in both.
    pub arrays: Vec<ArrayDiff>,
    /// Arrays in only one run.
    pub only_in_one: Vec<String>,
    /// Arrays whose shapes differ.
    pub shape_mismatch: Vec<String>,
}

impl Comparison {
    /// True when nothing is beyond tolerance and the runs hold the same arrays.
    pub fn passed(&self) -> bool {
        self.only_in_one.is_empty()
            && self.shape_mismatch.is_empty()
            && self
                .arrays
                .iter()
                .all(|a| a.violations == 0 && a.nan_mismatch == 0)
    }
}

fn coords(shape: &[usize], mut i: usize) -> Vec<usize> {
    let mut c = vec![0; shape.len()];
    for k in (0..shape.len()).rev() {
        c[k] = i % shape[k].max(1);
        i /= shape[k].max(1);
    }
    c
}

fn arrays(dir: &Path) -> Result<Vec<String>> {
    if !dir.join("manifest.json").exists() {
        return Err(Error::Other(format!(
            "{}: not a finished run directory (no manifest.json)",
            dir.display()
        )));
    }
    let mut v: Vec<String> = std::fs::read_dir(dir)
        .map_err(|e| Error::io(dir, e))?
        .filter_map(|e| e.ok())
        .map(|e| e.file_name().to_string_lossy().into_owned())
        .filter(|n| n.ends_with(".npy"))
        .collect();
    v.sort();
    Ok(v)
}

/// Compares every `.npy` array of two run directories.
pub fn compare(a: &Path, b: &Path, rtol: f64, atol: f64) -> Result<Comparison> {
    let (na, nb) = (arrays(a)?, arrays(b)?);
    let mut out = Comparison {
        arrays: vec![],
        only_in_one: vec![],
        shape_mismatch: vec![],
    };
    for n in na
        .iter()
        .filter(|n| !nb.contains(n))
        .chain(nb.iter().filter(|n| !na.contains(n)))
    {
        out.only_in_one.push(n.clone());
    }
    for n in na.iter().filter(|n| nb.contains(n)) {
        let (sa, va) = npy::read_f64(&a.join(n))?;
        let (sb, vb) = npy::read_f64(&b.join(n))?;
        if sa != sb {
            out.shape_mismatch.push(format!("{n}: {sa:?} vs {sb:?}"));
            continue;
        }
        let mut d = ArrayDiff {
            name: n.clone(),
            compared: 0,
            max_abs: 0.0,
            max_rel: 0.0,
            median_rel: 0.0,
            worst_index: 0,
            worst_coords: vec![],
            violations: 0,
            nan_mismatch: 0,
        };
        let mut rels = Vec::with_capacity(va.len());
        let mut worst_excess = f64::NEG_INFINITY;
        for (i, (&x, &y)) in va.iter().zip(&vb).enumerate() {
            match (x.is_finite(), y.is_finite()) {
                (true, true) => {}
                (false, false) => continue,
                _ => {
                    d.nan_mismatch += 1;
                    continue;
                }
            }
            d.compared += 1;
            let abs = (x - y).abs();
            let rel = if y != 0.0 {
                abs / y.abs()
            } else if abs == 0.0 {
                0.0
            } else {
                f64::INFINITY
            };
            rels.push(rel);
            d.max_abs = d.max_abs.max(abs);
            d.max_rel = d.max_rel.max(rel);
            let excess = abs - (atol + rtol * y.abs());
            if excess > 0.0 {
                d.violations += 1;
            }
            if excess > worst_excess {
                worst_excess = excess;
                d.worst_index = i;
            }
        }
        if !rels.is_empty() {
            rels.sort_by(f64::total_cmp);
            d.median_rel = rels[rels.len() / 2];
        }
        d.worst_coords = coords(&sa, d.worst_index);
        out.arrays.push(d);
    }
    Ok(out)
}
