//! The paper's studies as commands: linear and bilinear damper fits against the nonlinear
//! model's FRFs (Figs. 11 and 13), the ablation of friction and hysteresis (Fig. 14), the
//! EUSAMA test (Fig. 6 and the worked example of Sec. 5), a comfort / road-holding
//! optimisation with its Pareto front, and a Markdown/HTML report of any run or study
//! directory.
//!
//! Studies add no integration code: each builds sweep files (variant sets) from a reference
//! file, runs them through [`crate::run::simulate`], and reads the per-variant results.
//!
//! - [`frf`]: FRF sets, frequency bands from the natural frequencies, the log-gain residual.
//! - [`fit_linear`], [`fit_bilinear`]: grid searches, every grid one batch of variants.
//! - [`ablate`]: the damper model with and without friction and hysteresis.
//! - [`eusama`]: EUSAMA index from the time history and from the tire-force FRF.
//! - [`iso2631`]: the ISO 2631-1 `W_k` weighting (analog and bilinear-transformed IIR).
//! - [`optimize`]: comfort, road holding and rattle-space metrics; the Pareto front.
//! - [`report`]: `report.md` and `report.html` of a directory.
//! - [`cli`]: the `clap` subcommands and their dispatch.

pub mod ablate;
pub mod cli;
pub mod eusama;
pub mod fit_bilinear;
pub mod fit_linear;
mod fit_output;
pub mod frf;
pub mod grid;
pub mod iso2631;
pub mod optimize;
mod optimize_output;
pub mod output;
pub mod report;

use crate::error::{Error, Result};
use crate::run::{self, RunOptions, SweepResults};
use crate::sweep::SweepFile;
use rayon::prelude::*;
use std::path::Path;

/// The paper's nonlinear reference (Sec. 7.4): the default front corner under the paper's
/// three-part chirp with Welch H1 estimation; the default file of `fit`, `ablate`.
pub const PAPER_NONLINEAR: &str = include_str!("../../sweeps/paper-nonlinear.toml");
/// The EUSAMA study file: the default file of `eusama`.
pub const PAPER_EUSAMA: &str = include_str!("../../sweeps/paper-eusama.toml");
/// The optimisation study file: the default file of `optimize`.
pub const PAPER_OPTIMIZE: &str = include_str!("../../sweeps/paper-optimize.toml");

/// Loads `path`, or parses the embedded `default` (named `default_name`) when `path` is `None`.
pub fn load_or(path: Option<&Path>, default_name: &str, default: &str) -> Result<SweepFile> {
    match path {
        Some(p) => SweepFile::load(p),
        None => SweepFile::parse(default_name, default),
    }
}

/// Parses one `--set KEY=VALUE` override into its dotted key and TOML value: a number, `true`
/// / `false`, or else a string (e.g. `excitation.class=D`).
pub fn parse_set(s: &str) -> Result<(String, toml::Value)> {
    let (k, v) = s.split_once('=').ok_or_else(|| {
        Error::Other(format!(
            "--set \"{s}\": expected KEY=VALUE, e.g. excitation.time_scale=0.25"
        ))
    })?;
    let k = k.trim();
    let v = v.trim();
    if k.is_empty() {
        return Err(Error::Other(format!("--set \"{s}\": empty key")));
    }
    let value = if let Ok(i) = v.parse::<i64>() {
        toml::Value::Integer(i)
    } else if let Ok(f) = v.parse::<f64>() {
        toml::Value::Float(f)
    } else if v == "true" || v == "false" {
        toml::Value::Boolean(v == "true")
    } else {
        toml::Value::String(v.trim_matches('"').to_string())
    };
    Ok((k.to_string(), value))
}

/// Sets the dotted key `path` of `t` to `value`, creating tables on the way. An integer goes in
/// as a float where the file holds a float (and vice versa for whole floats), so that typed
/// keys keep their type.
pub fn set_value(t: &mut toml::Table, path: &str, value: toml::Value) -> Result<()> {
    let (cur, last) = crate::sweep::parent_table(t, path).map_err(Error::Other)?;
    let value = match (cur.get(last), value) {
        (Some(toml::Value::Float(_)), toml::Value::Integer(i)) => toml::Value::Float(i as f64),
        (Some(toml::Value::Integer(_)), toml::Value::Float(f)) if f.fract() == 0.0 => {
            toml::Value::Integer(f as i64)
        }
        (None, toml::Value::Integer(i)) if !is_integer_key(last) => toml::Value::Float(i as f64),
        (_, v) => v,
    };
    cur.insert(last.to_string(), value);
    Ok(())
}

fn is_integer_key(k: &str) -> bool {
    crate::sweep::INTEGER_KEYS.contains(&k)
}

/// A new sweep file from `base`'s table changed by `edit`, checked like any file; `name` is
/// used in messages.
pub fn derive(
    base: &SweepFile,
    name: &str,
    edit: impl FnOnce(&mut toml::Table) -> Result<()>,
) -> Result<SweepFile> {
    let mut t = base.table.clone();
    edit(&mut t)?;
    let text = toml::to_string(&t).map_err(|e| Error::Other(format!("{name}: {e}")))?;
    // The table files' numbers are inline in `base.table` by now; keep their names and hashes
    // so that the derived file's manifest still says where its measured tables came from.
    let mut file = SweepFile::parse(name, &text)?;
    file.table_files = base.table_files.clone();
    Ok(file)
}

/// `base` with the `--set` overrides applied (unchanged when there are none).
pub fn with_overrides(base: SweepFile, sets: &[String]) -> Result<SweepFile> {
    if sets.is_empty() {
        return Ok(base);
    }
    let parsed: Vec<(String, toml::Value)> =
        sets.iter().map(|s| parse_set(s)).collect::<Result<_>>()?;
    let name = format!("{} (with --set {})", base.source.name, sets.join(" --set "));
    derive(&base, &name, |t| {
        for (k, v) in parsed {
            set_value(t, &k, v)?;
        }
        Ok(())
    })
}

/// `base` with `outputs.formats` replaced by `names` (`npy`, `csv`, `png`, `svg`; `none` for
/// none): `run --formats`. The names are checked as the file's own are.
pub fn with_formats(base: SweepFile, names: &[String]) -> Result<SweepFile> {
    let list: Vec<toml::Value> = names
        .iter()
        .map(|n| n.trim())
        .filter(|n| !n.is_empty() && *n != "none")
        .map(|n| toml::Value::String(n.to_string()))
        .collect();
    let name = format!("{} (with --formats {})", base.source.name, names.join(","));
    derive(&base, &name, |t| {
        set_value(t, "outputs.formats", toml::Value::Array(list))
    })
}

/// Variant `index` of `file` as a file of its own (axes applied and removed).
pub fn single_variant(file: &SweepFile, index: usize) -> Result<SweepFile> {
    if index >= file.len() {
        return Err(Error::Other(format!(
            "--variant {index}: {} has {} variant(s)",
            file.source.name,
            file.len()
        )));
    }
    if file.axes.is_empty() {
        return Ok(file.clone());
    }
    let params = file.parameters(index);
    let name = format!("{} variant {index}", file.source.name);
    derive(file, &name, |t| {
        for (a, v) in file.axes.iter().zip(params) {
            crate::sweep::set_dotted(t, &a.parameter, v).map_err(Error::Other)?;
        }
        t.remove("axis");
        Ok(())
    })
}

/// An `[[axis]]` entry with explicit values.
pub fn axis_values(parameter: &str, values: &[f64]) -> toml::Value {
    let mut a = toml::Table::new();
    a.insert("parameter".into(), toml::Value::String(parameter.into()));
    a.insert(
        "values".into(),
        toml::Value::Array(values.iter().map(|&v| toml::Value::Float(v)).collect()),
    );
    toml::Value::Table(a)
}

/// A TOML array of floats.
pub fn floats(values: &[f64]) -> toml::Value {
    toml::Value::Array(values.iter().map(|&v| toml::Value::Float(v)).collect())
}

/// Runs a sweep quietly on the CPU engine.
pub fn simulate(file: &SweepFile) -> Result<SweepResults> {
    run::simulate(
        file,
        &RunOptions {
            quiet: true,
            ..Default::default()
        },
    )
}

/// Runs several sweeps at once (their variants share the cores), results in the same order.
/// Every file's work is announced to the progress hook before any starts, so that a stage's
/// share done does not fall back as files begin.
pub fn simulate_many(files: &[SweepFile]) -> Result<Vec<SweepResults>> {
    let plans: Vec<Vec<crate::sweep::Plan>> =
        files.iter().map(run::plans).collect::<Result<_>>()?;
    for p in &plans {
        run::announce(p);
    }
    let opts = RunOptions {
        quiet: true,
        ..Default::default()
    };
    files
        .par_iter()
        .zip(plans)
        .map(|(f, p)| {
            let engine = crate::select::cpu(f.spec.integration.precision)?;
            run::simulate_planned(engine.as_ref(), f, &opts, p)
        })
        .collect()
}

/// Seconds since `t0`.
pub(crate) fn since(t0: std::time::Instant) -> f64 {
    t0.elapsed().as_secs_f64()
}

pub use crate::output::table::short_number as fmt;
