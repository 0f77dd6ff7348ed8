//! serde reads a struct from a sequence by position, so `vehicle = [40.0, 300.0]` would quietly
//! give a car of 40 kg sprung and 300 kg unsprung. A table of the format written as an array is
//! refused here: the spec as read is written back to TOML, where every struct is a table, and
//! every array of the file that stands where the spec has a table is an error naming its field.
//! Nothing lists the tables, so a new section or sub-table is covered without a change here.

use super::spec::SweepSpec;
use super::Source;
use crate::error::{Error, Result};
use toml::Value;

/// Refuses an array of `file` standing where `spec` (read from it) has a table.
pub fn check(file: &toml::Table, spec: &SweepSpec, src: &Source) -> Result<()> {
    let resolved = Value::try_from(spec)
        .map_err(|e| Error::Other(format!("{}: writing the spec back: {e}", src.name)))?;
    let Value::Table(resolved) = resolved else {
        return Ok(());
    };
    walk_table(file, &resolved, "", src)
}

fn walk_table(file: &toml::Table, resolved: &toml::Table, path: &str, src: &Source) -> Result<()> {
    for (key, v) in file {
        let field = if path.is_empty() {
            key.clone()
        } else {
            format!("{path}.{key}")
        };
        if let Some(r) = resolved.get(key) {
            walk(v, r, &field, src)?;
        }
    }
    Ok(())
}

fn walk(file: &Value, resolved: &Value, field: &str, src: &Source) -> Result<()> {
    match (file, resolved) {
        (Value::Array(_), Value::Table(t)) => {
            let keys: Vec<&str> = t.keys().map(String::as_str).collect();
            Err(src.invalid(
                field,
                format!(
                    "is an array, but it is a table: write it as `{field} = {{ {} }}` or as a [{field}] section (an array would be read by position)",
                    keys.iter()
                        .map(|k| format!("{k} = ..."))
                        .collect::<Vec<_>>()
                        .join(", ")
                ),
            ))
        }
        (Value::Table(f), Value::Table(r)) => walk_table(f, r, field, src),
        (Value::Array(f), Value::Array(r)) => {
            for (i, (a, b)) in f.iter().zip(r).enumerate() {
                walk(a, b, &format!("{field}[{i}]"), src)?;
            }
            Ok(())
        }
        _ => Ok(()),
    }
}
