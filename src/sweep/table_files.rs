//! Measured tables read from files next to the sweep file: a damper branch from a dyno's CSV, a
//! spring curve from a rig's export, instead of numbers retyped into TOML.
//!
//! ```toml
//! [damper]
//! kind = "table"
//! compression = { file = "dyno.csv", velocity = "v_comp_mps", force = "F_comp_N" }
//! rebound = { file = "dyno.csv", velocity = "v_reb_mps", force = "F_reb_N" }
//!
//! [spring]
//! kind = "table"
//! table = { file = "spring.csv", compression = "x_m", force = "F_N" }
//! ```
//!
//! `file` is relative to the sweep file's directory (to the working directory for TOML text
//! given without a file) and is a CSV with a header (columns by name), a `.npy` `[rows,
//! columns]` (columns named `0`, `1`, ...) or a MATLAB `.mat` (vector variables by name), read
//! as `frfsweep estimate` reads its input. The other keys name the column of each list. The
//! values are SI, as inline: velocities in m/s, forces in N, spring compression in m from free
//! length. Any damper branch (`damper.compression`, `damper.rebound`, and those of
//! `damper.soft` and `damper.firm`) and `spring.table` can come from a file.
//!
//! The lists are put into the sweep's table in place of the reference before the spec is read,
//! so a table from a file is the same numbers as inline (bit for bit) and goes through the same
//! checks; they are checked here first so that a problem names the file, the column and the row
//! (a CSV's file line too). Each file's FNV-1a hash goes into the run's spec hash, so a run
//! started with one table does not resume with another, and into the manifest.

use super::Source;
use crate::error::Result;
use crate::model::table::{check_points, PointsProblem};
use std::path::{Path, PathBuf};

/// A table file a sweep reads.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct TableFile {
    /// The sweep-file key it stands for (`damper.compression`, `spring.table`).
    pub field: String,
    /// The file as written in the sweep file.
    pub file: String,
    /// The path read.
    pub path: PathBuf,
    /// The columns read, in the order of the lists (abscissa first).
    pub columns: Vec<String>,
    /// FNV-1a 64-bit hash of the file's bytes (hex).
    pub hash: String,
}

/// The damper branches that may be given as files.
const DAMPER_BRANCHES: [&str; 6] = [
    "compression",
    "rebound",
    "soft.compression",
    "soft.rebound",
    "firm.compression",
    "firm.rebound",
];

/// True when `t` holds a file reference anywhere this module resolves.
pub fn has_references(t: &toml::Table) -> bool {
    let is_ref = |v: Option<&toml::Value>| {
        v.and_then(toml::Value::as_table)
            .is_some_and(|t| t.contains_key("file"))
    };
    let damper = t.get("damper").and_then(toml::Value::as_table);
    let spring = t.get("spring").and_then(toml::Value::as_table);
    DAMPER_BRANCHES
        .iter()
        .any(|b| is_ref(damper.and_then(|d| get(d, b))))
        || spring.is_some_and(|s| s.contains_key("table"))
}

fn get<'t>(t: &'t toml::Table, dotted: &str) -> Option<&'t toml::Value> {
    let mut parts = dotted.split('.');
    let mut v = t.get(parts.next()?)?;
    for p in parts {
        v = v.as_table()?.get(p)?;
    }
    Some(v)
}

fn get_mut<'t>(t: &'t mut toml::Table, dotted: &str) -> Option<&'t mut toml::Value> {
    let mut parts = dotted.split('.');
    let mut v = t.get_mut(parts.next()?)?;
    for p in parts {
        v = v.as_table_mut()?.get_mut(p)?;
    }
    Some(v)
}

/// Replaces every file reference of `t` (see the module docs) by its lists; returns the files
/// read. `base` is the directory relative file names start from.
pub fn resolve(t: &mut toml::Table, src: &Source, base: &Path) -> Result<Vec<TableFile>> {
    let mut files = Vec::new();
    for b in DAMPER_BRANCHES {
        let field = format!("damper.{b}");
        let Some(v) = get_mut(t, &field) else {
            continue;
        };
        let Some(r) = v.as_table().filter(|r| r.contains_key("file")).cloned() else {
            continue;
        };
        let (lists, file) = read(&r, &field, &["velocity", "force"], src, base)?;
        check_branch(&field, &lists, &file, src)?;
        let mut inline = toml::Table::new();
        inline.insert("velocity".into(), array(&lists[0]));
        inline.insert("force".into(), array(&lists[1]));
        *v = toml::Value::Table(inline);
        files.push(file);
    }
    if let Some(spring) = t.get_mut("spring").and_then(toml::Value::as_table_mut) {
        if let Some(r) = spring.get("table").cloned() {
            let field = "spring.table";
            let r = r.as_table().cloned().ok_or_else(|| {
                src.invalid(
                    field,
                    "must be a table: `table = { file = \"spring.csv\", compression = \"x_m\", force = \"F_N\" }`",
                )
            })?;
            for k in ["compression", "force"] {
                if spring.contains_key(k) {
                    return Err(src.invalid(
                        &format!("spring.{k}"),
                        "is given inline and by spring.table: give the curve once",
                    ));
                }
            }
            let (lists, file) = read(&r, field, &["compression", "force"], src, base)?;
            check_spring(field, &lists, &file, src)?;
            spring.remove("table");
            spring.insert("compression".into(), array(&lists[0]));
            spring.insert("force".into(), array(&lists[1]));
            files.push(file);
        }
    }
    Ok(files)
}

fn array(v: &[f64]) -> toml::Value {
    toml::Value::Array(v.iter().map(|&x| toml::Value::Float(x)).collect())
}

/// FNV-1a 64-bit hash (hex) of bytes.
pub fn fnv1a(bytes: &[u8]) -> String {
    let mut h: u64 = 0xcbf2_9ce4_8422_2325;
    for &b in bytes {
        h ^= b as u64;
        h = h.wrapping_mul(0x0000_0100_0000_01b3);
    }
    format!("{h:016x}")
}

/// Reads the columns named by `keys` of the reference `r` at `field`.
fn read(
    r: &toml::Table,
    field: &str,
    keys: &[&str],
    src: &Source,
    base: &Path,
) -> Result<(Vec<Vec<f64>>, TableFile)> {
    let form = format!(
        "`{} = {{ file = \"F.csv\", {} }}`",
        field.rsplit('.').next().unwrap_or(field),
        keys.iter()
            .map(|k| format!("{k} = \"COLUMN\""))
            .collect::<Vec<_>>()
            .join(", ")
    );
    for k in r.keys() {
        if k != "file" && !keys.contains(&k.as_str()) {
            return Err(src.invalid(
                &format!("{field}.{k}"),
                format!("unknown key of a table file reference; the form is {form}"),
            ));
        }
    }
    let name = r.get("file").and_then(toml::Value::as_str).ok_or_else(|| {
        src.invalid(
            &format!("{field}.file"),
            format!("must be a file name (a string); the form is {form}"),
        )
    })?;
    let mut columns = Vec::new();
    for k in keys {
        let c = r.get(*k).and_then(toml::Value::as_str).ok_or_else(|| {
            src.invalid(
                &format!("{field}.{k}"),
                format!(
                    "must name the column of the file that holds it (a string); the form is {form}"
                ),
            )
        })?;
        columns.push(c.to_string());
    }
    let path = base.join(name);
    let bytes = std::fs::read(&path)
        .map_err(|e| src.invalid(&format!("{field}.file"), format!("{}: {e}", path.display())))?;
    let ts =
        crate::io::load(&path).map_err(|e| src.invalid(&format!("{field}.file"), e.to_string()))?;
    let mut lists = Vec::new();
    for (k, c) in keys.iter().zip(&columns) {
        let col = ts
            .column(c)
            .map_err(|e| src.invalid(&format!("{field}.{k}"), e.to_string()))?;
        lists.push(col.to_vec());
    }
    Ok((
        lists,
        TableFile {
            field: field.to_string(),
            file: name.to_string(),
            path,
            columns,
            hash: fnv1a(&bytes),
        },
    ))
}

/// Where row `i` (0-based) of a table file is: `row N` (1-based), with the file line of a CSV.
fn row(f: &TableFile, i: usize) -> String {
    let csv = f
        .path
        .extension()
        .and_then(|e| e.to_str())
        .is_some_and(|e| e.eq_ignore_ascii_case("csv"));
    if csv {
        format!("row {} (line {})", i + 1, i + 2)
    } else {
        format!("row {}", i + 1)
    }
}

/// The error of a table file's problem at row `i` of `column`.
fn at(
    field: &str,
    f: &TableFile,
    column: usize,
    i: usize,
    why: &str,
    src: &Source,
) -> crate::Error {
    src.invalid(
        field,
        format!(
            "{}, column {:?}, {}: {why}",
            f.path.display(),
            f.columns[column],
            row(f, i)
        ),
    )
}

/// The inline rules of [`check_points`] on the lists of `f`, located in the file.
fn check_lists(field: &str, lists: &[Vec<f64>], f: &TableFile, src: &Source) -> Result<()> {
    let (x, y) = (&lists[0], &lists[1]);
    check_points(x, y).map_err(|p| match p {
        PointsProblem::NotFinite(i) => at(
            field,
            f,
            usize::from(x[i].is_finite()),
            i,
            &p.to_string(),
            src,
        ),
        PointsProblem::XNotIncreasing(i) => at(
            field,
            f,
            0,
            i,
            &format!(
                "{} must strictly increase ({} after {})",
                f.columns[0],
                x[i],
                x[i - 1]
            ),
            src,
        ),
        PointsProblem::YDecreasing(i) => at(
            field,
            f,
            1,
            i,
            &format!(
                "force must not decrease ({} after {}): the table is not monotonic",
                y[i],
                y[i - 1]
            ),
            src,
        ),
        PointsProblem::TooFew | PointsProblem::LengthMismatch => src.invalid(
            field,
            format!(
                "{}, columns {:?} and {:?}: {p}",
                f.path.display(),
                f.columns[0],
                f.columns[1]
            ),
        ),
    })
}

/// A damper branch: the inline rules (`branch` in [`super::build`]) on the file's lists.
fn check_branch(field: &str, lists: &[Vec<f64>], f: &TableFile, src: &Source) -> Result<()> {
    check_lists(field, lists, f, src)?;
    if lists[0][0] <= 0.0 {
        return Err(at(
            field,
            f,
            0,
            0,
            "velocities are magnitudes: must be positive (the origin is implied)",
            src,
        ));
    }
    if lists[1][0] < 0.0 {
        return Err(at(
            field,
            f,
            1,
            0,
            "forces are magnitudes: must not be negative",
            src,
        ));
    }
    Ok(())
}

/// A spring curve: the inline rules on the file's lists (force strictly increasing).
fn check_spring(field: &str, lists: &[Vec<f64>], f: &TableFile, src: &Source) -> Result<()> {
    check_lists(field, lists, f, src)?;
    if let Some(i) = lists[1].windows(2).position(|w| w[1] <= w[0]) {
        return Err(at(
            field,
            f,
            1,
            i + 1,
            "force must strictly increase with compression (a flat segment has no equilibrium)",
            src,
        ));
    }
    Ok(())
}
