//! The run directory: `.npy` arrays shaped like the variant grid, `variants.csv` in long format,
//! recorded histories, and `manifest.json` last.

use super::arrays::{response_quantities, Arrays, Layout, SPECTRAL_QUANTITIES, VARIANT_QUANTITIES};
use super::SweepResults;
use crate::error::{Error, Result};
use crate::output::{mat, write_csv, write_csv_typed, write_string};
use crate::sweep::units::parameter_unit;
use crate::sweep::SweepFile;
use serde_json::json;
use std::path::Path;
use std::time::{Instant, SystemTime};

/// Creates `dir` and removes a manifest left by an earlier run, so that a run that dies before
/// it finishes never leaves a directory that looks complete.
pub fn prepare(dir: &Path) -> Result<()> {
    std::fs::create_dir_all(dir).map_err(|e| Error::io(dir, e))?;
    for name in ["manifest.json", "progress.json"] {
        let m = dir.join(name);
        if m.exists() {
            std::fs::remove_file(&m).map_err(|e| Error::io(&m, e))?;
        }
    }
    let b = dir.join("batches");
    if b.exists() {
        std::fs::remove_dir_all(&b).map_err(|e| Error::io(&b, e))?;
    }
    Ok(())
}

/// Writes the recorded time history of variant `i` as `history_<i>.csv`.
pub fn write_history(dir: &Path, i: usize, h: &[crate::model::ResponseSample]) -> Result<()> {
    let header = history_header();
    let rows = h.iter().map(|s| {
        let mut row = vec![s.t, s.road];
        row.extend(s.values);
        row
    });
    write_csv(&dir.join(format!("history_{i}.csv")), &header, rows)
}

/// The header of `history_<i>.csv`: time, road displacement and every response.
fn history_header() -> Vec<String> {
    let mut header = vec!["t".to_string(), "road_displacement".to_string()];
    header.extend(
        crate::model::Response::ALL
            .iter()
            .map(|r| r.name().to_string()),
    );
    header
}

/// The dimension names of the variant grid: one per grid axis (its parameter, `.` as `_`, as in
/// `axis_<parameter>.npy`), `sample` for the one dimension of sampled axes, `variant` for the
/// one variant of a file without axes.
pub fn grid_dims(file: &SweepFile) -> Vec<String> {
    if file.axes.is_empty() {
        return vec!["variant".into()];
    }
    let mut dims: Vec<String> = vec![String::new(); file.shape().len()];
    for a in &file.axes {
        dims[a.dim] = if a.kind == "grid" {
            super::arrays::safe(&a.parameter)
        } else {
            "sample".into()
        };
    }
    dims
}

/// The unit of a CSV column of a run directory, from its name: `variant` and `steps` are counts
/// (1); an axis parameter has its key's unit; `<quantity>_<response>` the quantity's unit for
/// that response (`gain_` its FRF unit, `peak_` its own unit, `phase_` rad, ...).
pub fn column_unit(
    column: &str,
    file: &SweepFile,
    responses: &[crate::model::Response],
) -> &'static str {
    use crate::model::Response;
    if file.axes.iter().any(|a| a.parameter == column) {
        return parameter_unit(column).unwrap_or("unknown");
    }
    match column {
        "variant" | "steps" | "lift_off_fraction" | "bump_stop_fraction" => return "1",
        "frequency" => return "Hz",
        "diverged_at" | "t" => return "s",
        "road_displacement" => return "m",
        _ => {}
    }
    if let Some(r) = Response::from_name(column) {
        return r.unit();
    }
    let all: Vec<Response> = responses
        .iter()
        .copied()
        .chain(Response::ALL.iter().copied())
        .collect();
    for r in all {
        let Some(q) = column
            .strip_suffix(r.name())
            .and_then(|q| q.strip_suffix('_'))
        else {
            continue;
        };
        return match q {
            "gain" | "analytic_gain" | "h1_gain" | "h2_gain" => r.frf_unit(),
            "phase" | "analytic_phase" | "h1_phase" => "rad",
            "thd" | "coherence" => "1",
            "peak" | "rms" => r.unit(),
            _ => "unknown",
        };
    }
    "unknown"
}

/// `[{name, unit}]` of a CSV header, for the manifest's `columns`.
fn columns_json(
    header: &[String],
    file: &SweepFile,
    responses: &[crate::model::Response],
) -> serde_json::Value {
    json!(header
        .iter()
        .map(|h| json!({"name": h, "unit": column_unit(h, file, responses)}))
        .collect::<Vec<_>>())
}

/// What the manifest says about where the run's compute came from.
#[derive(Debug, Clone, Copy)]
pub struct Accounting<'a> {
    /// Every batch of the run, in variant order.
    pub batches: &'a [super::store::BatchRecord],
    /// What the writing invocation computed itself.
    pub this: super::Invocation,
}

/// The per-batch record and engine summary of a manifest.
fn batch_json(batches: &[super::store::BatchRecord]) -> (serde_json::Value, serde_json::Value) {
    let mut engines: Vec<(String, String, usize, usize)> = vec![];
    for b in batches {
        match engines
            .iter_mut()
            .find(|e| e.0 == b.engine && e.1 == b.precision)
        {
            Some(e) => {
                e.2 += 1;
                e.3 += b.end - b.start;
            }
            None => engines.push((b.engine.clone(), b.precision.clone(), 1, b.end - b.start)),
        }
    }
    (
        json!(engines
            .iter()
            .map(|e| json!({"engine": e.0, "precision": e.1, "batches": e.2, "variants": e.3}))
            .collect::<Vec<_>>()),
        json!(batches
            .iter()
            .map(|b| json!({
                "variants": [b.start, b.end],
                "engine": b.engine,
                "precision": b.precision,
                "crc32": b.crc32,
                "integrate_seconds": b.seconds,
                "variant_steps": b.variant_steps,
            }))
            .collect::<Vec<_>>()),
    )
}

/// The manifest of a finished shard: what `frfsweep merge` checks before joining shards.
pub fn write_shard_manifest(
    dir: &Path,
    file: &SweepFile,
    p: &super::store::Progress,
    this: super::Invocation,
    started: SystemTime,
) -> Result<()> {
    let batches = p.sorted();
    let (engines, batch_list) = batch_json(&batches);
    let (seconds, steps) = p.compute();
    let m = json!({
        "status": "shard-complete",
        "name": file.spec.name,
        "spec_file": file.source.name,
        "spec_hash": p.spec_hash,
        "spec_text": file.source.text,
        "crate_version": env!("CARGO_PKG_VERSION"),
        "engine": engines_text(&batches),
        "engines": engines,
        "shard": [p.shard.0, p.shard.1],
        "shard_variants": [p.range.0, p.range.1],
        "batch_size": p.batch_size,
        "variants": p.variants,
        "batches": batch_list,
        "integrate_seconds": seconds,
        "variant_steps": steps,
        "this_invocation": invocation_json(this),
        "started": humantime::format_rfc3339_seconds(started).to_string(),
        "ended": humantime::format_rfc3339_seconds(SystemTime::now()).to_string(),
    });
    let text = serde_json::to_string_pretty(&m).map_err(|e| Error::Other(e.to_string()))?;
    write_string(&dir.join("manifest.json"), &text)
}

/// The distinct engines of `batches`, comma-separated (one name for a one-engine run).
fn engines_text(batches: &[super::store::BatchRecord]) -> String {
    let mut names: Vec<&str> = vec![];
    for b in batches {
        if !names.contains(&b.engine.as_str()) {
            names.push(&b.engine);
        }
    }
    names.join(", ")
}

fn invocation_json(this: super::Invocation) -> serde_json::Value {
    json!({
        "batches": this.batches,
        "variant_steps": this.variant_steps,
        "integrate_seconds": this.integrate_seconds,
        "variant_steps_per_second": (this.batches > 0)
            .then(|| this.variant_steps as f64 / this.integrate_seconds.max(1e-9)),
        "batch_size": this.batch_size,
        "gpu_kernel_seconds": this.kernel_seconds,
    })
}

/// FNV-1a 64-bit hash (hex) of a text: identifies the spec a run came from.
pub fn spec_hash(text: &str) -> String {
    let mut h: u64 = 0xcbf2_9ce4_8422_2325;
    for b in text.bytes() {
        h ^= b as u64;
        h = h.wrapping_mul(0x0000_0100_0000_01b3);
    }
    format!("{h:016x}")
}

/// Writes every array and table, then the manifest.
pub fn write(
    dir: &Path,
    file: &SweepFile,
    res: &SweepResults,
    validation: Option<&super::validation::Validation>,
    acct: &Accounting,
    started: SystemTime,
    t0: Instant,
) -> Result<()> {
    let formats = &file.spec.outputs.formats;
    let on = |f: &str| formats.iter().any(|x| x == f);
    let (csv_on, mat_on) = (on("csv"), on("mat"));
    let layout = Layout::of(file);
    let has_frf = res
        .variants
        .first()
        .map(|v| !v.frf.is_empty())
        .unwrap_or(false);
    let mut arrays = Arrays::new(dir, on("npy"), mat_on);
    arrays.put_axes(file)?;
    arrays.put_variant_metrics(res, &layout, has_frf)?;
    arrays.put_histogram(res, &layout)?;
    arrays.put_bla(file, res, &layout)?;
    let has_spectra = arrays.put_spectra(res, &layout)?;
    let Arrays {
        entries,
        mat_vars,
        mut files,
        ..
    } = arrays;
    // The CSV tables written, with their headers (for the units in the manifest).
    let mut tables: Vec<(String, Vec<String>)> = Vec::new();
    if csv_on {
        if has_spectra {
            tables.push(write_frf_table(dir, file, res)?);
        }
        tables.push(write_variants_table(dir, file, res, has_frf)?);
    }
    // Histories are written as their batches finish; list those of this run.
    for &i in &file.spec.outputs.record {
        let name = format!("history_{i}.csv");
        if i < res.variants.len() && dir.join(&name).exists() {
            tables.push((name, history_header()));
        }
    }
    if let (Some(v), true) = (validation, csv_on) {
        tables.push(write_validation_table(dir, v)?);
    }
    files.extend(tables.iter().map(|(f, _)| f.clone()));
    if mat_on {
        let name = "run.mat";
        mat::write(&dir.join(name), &mat_vars)?;
        files.push(name.into());
    }
    let columns: serde_json::Map<String, serde_json::Value> = tables
        .iter()
        .map(|(f, h)| (f.clone(), columns_json(h, file, &res.responses)))
        .collect();
    files.extend(super::figures::write(dir, file, res, validation)?);
    let manifest = Manifest {
        file,
        res,
        validation,
        acct,
        started,
        t0,
        layout: &layout,
        arrays: entries,
        columns,
        files,
    };
    let text =
        serde_json::to_string_pretty(&manifest.json()?).map_err(|e| Error::Other(e.to_string()))?;
    write_string(&dir.join("manifest.json"), &text)
}

/// `frf.csv`: one row per variant with spectra and frequency line, H1, H2 and coherence per
/// response. Returns its name and header.
fn write_frf_table(
    dir: &Path,
    file: &SweepFile,
    res: &SweepResults,
) -> Result<(String, Vec<String>)> {
    let mut header: Vec<String> = vec!["variant".into()];
    header.extend(file.axes.iter().map(|a| a.parameter.clone()));
    header.push("frequency".into());
    for r in &res.responses {
        for (q, _, _) in SPECTRAL_QUANTITIES {
            header.push(format!("{q}_{}", r.name()));
        }
    }
    let mut rows = Vec::new();
    for (i, v) in res.variants.iter().enumerate() {
        let Some(s) = &v.spectra else { continue };
        for j in 0..s.freqs.len() {
            let mut row = vec![i as f64];
            row.extend(file.parameters(i));
            row.push(s.freqs[j]);
            for k in 0..res.responses.len() {
                row.extend(SPECTRAL_QUANTITIES.iter().map(|q| (q.2)(s, k, j)));
            }
            rows.push(row);
        }
    }
    write_csv_typed(&dir.join("frf.csv"), &header, &[0], rows)?;
    Ok(("frf.csv".into(), header))
}

/// `variants.csv`, the long-format table: one row per variant. Returns its name and header.
fn write_variants_table(
    dir: &Path,
    file: &SweepFile,
    res: &SweepResults,
    has_frf: bool,
) -> Result<(String, Vec<String>)> {
    let quantities = response_quantities(has_frf);
    let mut header: Vec<String> = vec!["variant".into()];
    header.extend(file.axes.iter().map(|a| a.parameter.clone()));
    for r in &res.responses {
        for q in &quantities {
            header.push(format!("{}_{}", q.prefix, r.name()));
        }
    }
    header.extend(VARIANT_QUANTITIES.iter().map(|q| q.0.to_string()));
    header.push("steps".into());
    let rows = res.variants.iter().enumerate().map(|(i, v)| {
        let mut row = vec![i as f64];
        row.extend(file.parameters(i));
        for k in 0..res.responses.len() {
            row.extend(quantities.iter().map(|q| (q.value)(v, k)));
        }
        row.extend(VARIANT_QUANTITIES.iter().map(|q| (q.2)(v)));
        row.push(v.steps as f64);
        row
    });
    let steps = header.len() - 1;
    write_csv_typed(&dir.join("variants.csv"), &header, &[0, steps], rows)?;
    Ok(("variants.csv".into(), header))
}

/// `analytic_comparison.csv`: simulated against analytic FRF per variant and frequency.
/// Returns its name and header.
fn write_validation_table(
    dir: &Path,
    v: &super::validation::Validation,
) -> Result<(String, Vec<String>)> {
    let mut header = vec!["variant".to_string(), "frequency".to_string()];
    for a in &v.agreement {
        for q in [
            "gain",
            "analytic_gain",
            "phase",
            "analytic_phase",
            "coherence",
        ] {
            header.push(format!("{q}_{}", a.response));
        }
    }
    let rows = v.rows.iter().map(|r| {
        let mut row = vec![r.variant as f64, r.frequency];
        row.extend(r.values.iter().flatten());
        row
    });
    write_csv_typed(&dir.join("analytic_comparison.csv"), &header, &[0], rows)?;
    Ok(("analytic_comparison.csv".into(), header))
}

/// What goes into the manifest of a finished run.
struct Manifest<'a> {
    file: &'a SweepFile,
    res: &'a SweepResults,
    validation: Option<&'a super::validation::Validation>,
    acct: &'a Accounting<'a>,
    started: SystemTime,
    t0: Instant,
    layout: &'a Layout,
    arrays: Vec<serde_json::Value>,
    columns: serde_json::Map<String, serde_json::Value>,
    files: Vec<String>,
}

impl Manifest<'_> {
    /// The manifest's JSON.
    fn json(self) -> Result<serde_json::Value> {
        let Manifest {
            file,
            res,
            validation,
            acct,
            started,
            t0,
            layout,
            arrays,
            columns,
            files,
        } = self;
        let ended = SystemTime::now();
        let steps: u64 = res.variants.iter().map(|v| v.steps).sum();
        let diverged: Vec<usize> = res
            .variants
            .iter()
            .enumerate()
            .filter(|(_, v)| !v.diverged_at.is_nan())
            .map(|(i, _)| i)
            .collect();
        let eq = file.plan(0)?.car.system()?.equilibrium;
        let (engines, batch_list) = batch_json(acct.batches);
        Ok(json!({
            "status": "complete",
            "name": file.spec.name,
            "spec_file": file.source.name,
            "spec_hash": file.spec_hash(),
            "table_files": file.table_files,
            "spec": file.spec,
            "spec_text": file.source.text,
            "crate_version": env!("CARGO_PKG_VERSION"),
            "engine": res.engine,
            "engines": engines,
            "batches": batch_list,
            "started": humantime::format_rfc3339_seconds(started).to_string(),
            "ended": humantime::format_rfc3339_seconds(ended).to_string(),
            "integrate_seconds": res.integrate_seconds,
            "total_seconds": t0.elapsed().as_secs_f64(),
            "variants": res.variants.len(),
            "shape": layout.shape,
            "axes": file.axes.iter().map(|a| json!({
                "parameter": a.parameter,
                "values": a.values,
                "dim": a.dim,
                "kind": a.kind,
                "unit": parameter_unit(&a.parameter),
            })).collect::<Vec<_>>(),
            "dims": layout.grid,
            "arrays": arrays,
            "columns": columns,
            "index_order": "C order over the axes as listed: the last axis varies fastest",
            "responses": res.responses.iter().map(|r| json!({"name": r.name(), "unit": r.unit(), "frf_unit": r.frf_unit()})).collect::<Vec<_>>(),
            "variant_steps": steps,
            "variant_steps_per_second": steps as f64 / res.integrate_seconds.max(1e-9),
            "throughput_covers": "every batch of the run: integrate_seconds and variant_steps sum all batches, over every invocation of a resumed run and every shard of a merged one",
            "this_invocation": invocation_json(acct.this),
            "batch_size": acct.this.batch_size,
            "gpu_kernel_seconds": acct.this.kernel_seconds,
            "diverged_variants": diverged,
            "equilibrium_variant_0": eq,
            "conventions": {
                "suspension_deflection": "z_m - z_M, compression positive (the paper's z_M - z_m has the opposite sign)",
                "phase": "rad, response relative to road displacement, in (-pi, pi]",
                "tire_force": "dynamic part of the contact force, N; total = static load + dynamic, never negative with lift-off",
            },
            "resolution_bias": super::error_bands::resolution_bias(res),
            "analytic_comparison": validation.map(|v| json!({
                "method": v.method,
                "band_hz": [v.band.0, v.band.1],
                "responses": v.agreement,
            })),
            "results": super::summary::results(file, res),
            "figures_skipped": super::figures::skipped(file),
            "files": files,
        }))
    }
}
