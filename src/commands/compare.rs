//! `frfsweep compare RUN_A RUN_B [--rtol X] [--atol Y] [--phase-atol R]`: array-by-array
//! comparison of two run (or estimate) directories, the worst differences with where they
//! occur, and a verdict: how a team checks in CI that a new damper table or release did not
//! move their maps, and how a GPU run is checked against a CPU run.
//!
//! Rules, per cell (`a` from run A, `b` from the reference run B):
//!
//! * two finite values: a difference when `|a - b| > atol + rtol |b|`;
//! * **phase arrays** (unit `rad` in either manifest's `arrays`, or a file name `phase_*.npy`
//!   or `*_phase_*.npy`): the wrapped difference `|a - b|` taken into `[0, π]` against
//!   `phase_atol` (rad; by default the value of `rtol`, since a relative error ε of a complex
//!   FRF moves its phase by up to ε rad); `rtol` and `atol` do not apply to them;
//! * non-finite values: NaN against NaN, and +inf against +inf (-inf against -inf), are
//!   **equal by rule** (a variant that diverged in both runs), counted and reported; any other
//!   pair with a non-finite side (NaN against a number or an infinity, an infinity against a
//!   number or the other infinity) is a difference, located by its grid coordinates.
//!
//! Tolerances must be finite and non-negative.

use crate::error::{Error, Result};
use crate::output::npy;
use std::fmt::Write as _;
use std::path::Path;

/// How many differing non-finite cells are located per array.
pub const LOCATED: usize = 5;

/// The tolerances of a comparison.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Tolerances {
    /// Relative tolerance (of `|b|`).
    pub rtol: f64,
    /// Absolute tolerance, in each array's unit.
    pub atol: f64,
    /// Tolerance of phase arrays (rad, wrapped difference).
    pub phase_atol: f64,
}

impl Tolerances {
    /// `rtol`, `atol`, and `phase_atol` defaulting to `rtol`.
    pub fn new(rtol: f64, atol: f64, phase_atol: Option<f64>) -> Self {
        Self {
            rtol,
            atol,
            phase_atol: phase_atol.unwrap_or(rtol),
        }
    }

    /// Refuses a negative, NaN or infinite tolerance.
    pub fn validate(&self) -> Result<()> {
        for (option, v) in [
            ("--rtol", self.rtol),
            ("--atol", self.atol),
            ("--phase-atol", self.phase_atol),
        ] {
            if !(v.is_finite() && v >= 0.0) {
                return Err(Error::InvalidOption {
                    option: option.into(),
                    reason: format!("must be a finite number >= 0 (got {v})"),
                });
            }
        }
        Ok(())
    }
}

/// How an array is compared.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ArrayKind {
    /// `|a - b| <= atol + rtol |b|`.
    Value,
    /// Wrapped `|a - b| <= phase_atol` (rad).
    Phase,
}

/// A differing cell with a non-finite side.
#[derive(Debug, Clone, PartialEq)]
pub struct NonFiniteCell {
    /// Flat (C-order) index.
    pub index: usize,
    /// Grid coordinates.
    pub coords: Vec<usize>,
    /// Value in run A.
    pub a: f64,
    /// Value in run B.
    pub b: f64,
}

/// The comparison of one array.
#[derive(Debug, Clone)]
pub struct ArrayDiff {
    /// File name.
    pub name: String,
    /// Value or phase.
    pub kind: ArrayKind,
    /// Values compared (finite in both).
    pub compared: usize,
    /// Largest `|a - b|` (wrapped, rad, for a phase array).
    pub max_abs: f64,
    /// Largest `|a - b| / |b|` (NaN for a phase array).
    pub max_rel: f64,
    /// Median relative difference (NaN for a phase array).
    pub median_rel: f64,
    /// Flat index of the worst finite violation (or the largest finite difference).
    pub worst_index: usize,
    /// Grid coordinates of the worst index.
    pub worst_coords: Vec<usize>,
    /// Finite values beyond tolerance.
    pub violations: usize,
    /// Cells NaN in both runs (equal by rule).
    pub nan_equal: usize,
    /// Cells the same infinity in both runs (equal by rule).
    pub inf_equal: usize,
    /// Cells with a non-finite side that differ (NaN vs number, inf vs number, +inf vs -inf).
    pub nonfinite_mismatch: usize,
    /// The first [`LOCATED`] of them.
    pub nonfinite_cells: Vec<NonFiniteCell>,
}

impl ArrayDiff {
    /// Nothing beyond tolerance.
    pub fn passed(&self) -> bool {
        self.violations == 0 && self.nonfinite_mismatch == 0
    }
}

/// Everything compared.
#[derive(Debug, Clone)]
pub struct Comparison {
    /// The tolerances used.
    pub tolerances: Tolerances,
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
            && self.arrays.iter().all(ArrayDiff::passed)
    }

    /// The table, the located non-finite cells and the verdict, as `frfsweep compare` prints
    /// them.
    pub fn report(&self) -> String {
        let mut s = String::new();
        let _ = writeln!(
            s,
            "{:<40} {:>5} {:>9} {:>11} {:>11} {:>11} {:>6} {:>8}  worst at",
            "array", "kind", "values", "max |a-b|", "max rel", "median rel", "over", "nonfin"
        );
        let rel = |v: f64| {
            if v.is_nan() {
                "-".to_string()
            } else {
                format!("{v:.3e}")
            }
        };
        for d in &self.arrays {
            let _ = writeln!(
                s,
                "{:<40} {:>5} {:>9} {:>11.3e} {:>11} {:>11} {:>6} {:>8}  {:?}",
                d.name,
                match d.kind {
                    ArrayKind::Value => "value",
                    ArrayKind::Phase => "phase",
                },
                d.compared,
                d.max_abs,
                rel(d.max_rel),
                rel(d.median_rel),
                d.violations,
                d.nonfinite_mismatch,
                d.worst_coords,
            );
            if d.nan_equal + d.inf_equal > 0 {
                let _ = writeln!(
                    s,
                    "  {}: {} cells NaN in both runs, {} the same infinity in both: equal by rule",
                    d.name, d.nan_equal, d.inf_equal
                );
            }
            if d.nonfinite_mismatch > 0 {
                let cells: Vec<String> = d
                    .nonfinite_cells
                    .iter()
                    .map(|c| format!("{:?} (a {}, b {})", c.coords, c.a, c.b))
                    .collect();
                let _ = writeln!(
                    s,
                    "  {}: {} non-finite cells differ{}: {}",
                    d.name,
                    d.nonfinite_mismatch,
                    if d.nonfinite_mismatch > cells.len() {
                        format!(", the first {}", cells.len())
                    } else {
                        String::new()
                    },
                    cells.join(", ")
                );
            }
        }
        for n in &self.only_in_one {
            let _ = writeln!(s, "{n}: in one run only");
        }
        for n in &self.shape_mismatch {
            let _ = writeln!(s, "shape differs: {n}");
        }
        let t = &self.tolerances;
        let _ = writeln!(
            s,
            "{}: rtol {:e}, atol {:e}, phase atol {:e} rad; {} arrays, {} beyond tolerance",
            if self.passed() {
                "PASS"
            } else {
                "FAIL: differences beyond tolerance"
            },
            t.rtol,
            t.atol,
            t.phase_atol,
            self.arrays.len(),
            self.arrays.iter().filter(|d| !d.passed()).count()
        );
        s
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

/// The `.npy` arrays of a finished directory and the ones its manifest gives the unit `rad`.
fn arrays(dir: &Path) -> Result<(Vec<String>, Vec<String>)> {
    let manifest = dir.join("manifest.json");
    if !manifest.exists() {
        return Err(Error::Other(format!(
            "{}: not a finished run directory (no manifest.json)",
            dir.display()
        )));
    }
    let text = std::fs::read_to_string(&manifest).map_err(|e| Error::io(&manifest, e))?;
    let m: serde_json::Value = serde_json::from_str(&text)
        .map_err(|e| Error::Other(format!("{}: {e}", manifest.display())))?;
    let rad = m["arrays"]
        .as_array()
        .into_iter()
        .flatten()
        .filter(|a| a["unit"] == "rad")
        .filter_map(|a| a["file"].as_str().map(str::to_string))
        .collect();
    let mut v: Vec<String> = std::fs::read_dir(dir)
        .map_err(|e| Error::io(dir, e))?
        .filter_map(|e| e.ok())
        .map(|e| e.file_name().to_string_lossy().into_owned())
        .filter(|n| n.ends_with(".npy"))
        .collect();
    v.sort();
    Ok((v, rad))
}

/// Whether a file name says phase: `phase_*.npy` or `*_phase_*.npy`.
pub fn is_phase_name(name: &str) -> bool {
    name.ends_with(".npy") && (name.starts_with("phase_") || name.contains("_phase_"))
}

/// `|a - b|` wrapped into `[0, π]` (rad).
pub fn wrapped_difference(a: f64, b: f64) -> f64 {
    let tau = std::f64::consts::TAU;
    let d = (a - b).rem_euclid(tau);
    d.min(tau - d)
}

/// Compares one array's values; see the module docs for the rules.
pub fn compare_values(
    name: &str,
    shape: &[usize],
    va: &[f64],
    vb: &[f64],
    kind: ArrayKind,
    t: &Tolerances,
) -> ArrayDiff {
    let phase = kind == ArrayKind::Phase;
    let mut d = ArrayDiff {
        name: name.to_string(),
        kind,
        compared: 0,
        max_abs: 0.0,
        max_rel: if phase { f64::NAN } else { 0.0 },
        median_rel: f64::NAN,
        worst_index: 0,
        worst_coords: vec![],
        violations: 0,
        nan_equal: 0,
        inf_equal: 0,
        nonfinite_mismatch: 0,
        nonfinite_cells: vec![],
    };
    let mut rels = Vec::new();
    let mut worst_excess = f64::NEG_INFINITY;
    for (i, (&x, &y)) in va.iter().zip(vb).enumerate() {
        if !(x.is_finite() && y.is_finite()) {
            if x.is_nan() && y.is_nan() {
                d.nan_equal += 1;
            } else if x.is_infinite() && x == y {
                d.inf_equal += 1;
            } else {
                d.nonfinite_mismatch += 1;
                if d.nonfinite_cells.len() < LOCATED {
                    d.nonfinite_cells.push(NonFiniteCell {
                        index: i,
                        coords: coords(shape, i),
                        a: x,
                        b: y,
                    });
                }
            }
            continue;
        }
        d.compared += 1;
        let (abs, excess) = if phase {
            let w = wrapped_difference(x, y);
            (w, w - t.phase_atol)
        } else {
            let abs = (x - y).abs();
            let rel = if y != 0.0 {
                abs / y.abs()
            } else if abs == 0.0 {
                0.0
            } else {
                f64::INFINITY
            };
            rels.push(rel);
            d.max_rel = d.max_rel.max(rel);
            (abs, abs - (t.atol + t.rtol * y.abs()))
        };
        d.max_abs = d.max_abs.max(abs);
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
    d.worst_coords = coords(shape, d.worst_index);
    d
}

/// Compares every `.npy` array of two run directories.
pub fn compare(a: &Path, b: &Path, t: &Tolerances) -> Result<Comparison> {
    t.validate()?;
    let ((na, rad_a), (nb, rad_b)) = (arrays(a)?, arrays(b)?);
    let mut out = Comparison {
        tolerances: *t,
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
        let kind = if is_phase_name(n) || rad_a.contains(n) || rad_b.contains(n) {
            ArrayKind::Phase
        } else {
            ArrayKind::Value
        };
        out.arrays.push(compare_values(n, &sa, &va, &vb, kind, t));
    }
    Ok(out)
}
