//! Long-format CSV tables: a header and rows of numbers (and optional text columns).

use super::atomic::write_atomic;
use crate::error::{Error, Result};
use std::path::Path;

/// Writes a CSV with `header` and numeric `rows` atomically. Numbers are written with Rust's
/// shortest round-trip formatting (no precision lost); NaN is written as `nan`.
pub fn write_csv(
    path: &Path,
    header: &[String],
    rows: impl IntoIterator<Item = Vec<f64>>,
) -> Result<()> {
    write_csv_typed(path, header, &[], rows)
}

/// [`write_csv`] with the columns listed in `integer` (indices, counts) written as integers
/// (`3`, not `3.0`); their values are whole numbers below 2^53 by construction.
pub fn write_csv_typed(
    path: &Path,
    header: &[String],
    integer: &[usize],
    rows: impl IntoIterator<Item = Vec<f64>>,
) -> Result<()> {
    write_atomic(path, |w| {
        let mut out = csv::Writer::from_writer(w);
        let io = |e: csv::Error| std::io::Error::other(e.to_string());
        out.write_record(header).map_err(io)?;
        for row in rows {
            out.write_record(row.iter().enumerate().map(|(j, v)| {
                if integer.contains(&j) && v.is_finite() && v.fract() == 0.0 {
                    format!("{}", *v as i64)
                } else {
                    format_number(*v)
                }
            }))
            .map_err(io)?;
        }
        out.flush()
    })
    .map_err(|e| match e {
        Error::Io { path, source } => Error::Io { path, source },
        e => e,
    })
}

/// Number formatting for CSV cells.
pub fn format_number(v: f64) -> String {
    if v.is_nan() {
        "nan".into()
    } else {
        // Debug formatting is the shortest round-trip form, with an exponent for very small
        // and very large magnitudes (`9.42e-9`, not 26 digits of zeros).
        format!("{v:?}")
    }
}

/// Formats a number for tables: 4 significant digits, no trailing zeros.
pub fn short_number(v: f64) -> String {
    if !v.is_finite() {
        return format!("{v}");
    }
    if v != 0.0 && (v.abs() < 1e-3 || v.abs() >= 1e6) {
        return format!("{v:.3e}");
    }
    let digits = (4 - (v.abs().max(1e-300).log10().floor() as i32) - 1).clamp(0, 6) as usize;
    let s = format!("{v:.digits$}");
    if s.contains('.') {
        s.trim_end_matches('0').trim_end_matches('.').to_string()
    } else {
        s
    }
}
