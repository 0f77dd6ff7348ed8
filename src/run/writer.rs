//! The run directory: `.npy` arrays shaped like the variant grid, `variants.csv` in long format,
//! recorded histories, and `manifest.json` last.

use super::SweepResults;
use crate::error::{Error, Result};
use crate::observe::harmonic::Complex64;
use crate::output::{mat, npy, write_csv, write_csv_typed, write_string};
use crate::spectral::random_error;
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
            safe(&a.parameter)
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

fn safe(name: &str) -> String {
    name.chars()
        .map(|c| {
            if c.is_ascii_alphanumeric() || c == '_' || c == '-' {
                c
            } else {
                '_'
            }
        })
        .collect()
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
    let shape = if file.axes.is_empty() {
        vec![1]
    } else {
        file.shape()
    };
    let n = res.variants.len();
    let mut files: Vec<String> = Vec::new();
    let formats = &file.spec.outputs.formats;
    let npy_on = formats.iter().any(|f| f == "npy");
    let csv_on = formats.iter().any(|f| f == "csv");
    let mat_on = formats.iter().any(|f| f == "mat");
    let grid = grid_dims(file);
    let dims = |extra: &[&str]| -> Vec<String> {
        grid.iter()
            .cloned()
            .chain(extra.iter().map(|s| s.to_string()))
            .collect()
    };
    // Every array: its file, unit and dimension names go to the manifest; its data to `.npy`
    // and, with `mat`, to the one `.mat` file of the run.
    let mut arrays: Vec<serde_json::Value> = Vec::new();
    let mut mat_vars: Vec<mat::Variable> = Vec::new();
    let mut put = |name: String,
                   unit: &str,
                   dim_names: Vec<String>,
                   shape: &[usize],
                   data: Vec<f64>|
     -> Result<()> {
        arrays.push(json!({
            "name": name.trim_end_matches(".npy"),
            "file": npy_on.then_some(&name),
            "unit": unit,
            "dims": dim_names,
            "shape": shape,
        }));
        if npy_on {
            npy::write_f64(&dir.join(&name), shape, &data)?;
            files.push(name.clone());
        }
        if mat_on {
            mat_vars.push(mat::Variable {
                name: name.trim_end_matches(".npy").to_string(),
                shape: shape.to_vec(),
                data,
            });
        }
        Ok(())
    };
    for a in &file.axes {
        let dim = if file.is_grid() {
            safe(&a.parameter)
        } else {
            "sample".to_string()
        };
        put(
            format!("axis_{}.npy", safe(&a.parameter)),
            parameter_unit(&a.parameter).unwrap_or("unknown"),
            vec![dim],
            &[a.values.len()],
            a.values.clone(),
        )?;
    }
    let has_frf = res
        .variants
        .first()
        .map(|v| !v.frf.is_empty())
        .unwrap_or(false);
    for (k, r) in res.responses.iter().enumerate() {
        let col = |f: &dyn Fn(&super::VariantMetrics) -> f64| -> Vec<f64> {
            res.variants.iter().map(f).collect()
        };
        if has_frf {
            put(
                format!("gain_{}.npy", r.name()),
                r.frf_unit(),
                dims(&[]),
                &shape,
                col(&|v| v.frf[k].norm()),
            )?;
            put(
                format!("phase_{}.npy", r.name()),
                "rad",
                dims(&[]),
                &shape,
                col(&|v| v.frf[k].arg()),
            )?;
            put(
                format!("thd_{}.npy", r.name()),
                "1",
                dims(&[]),
                &shape,
                col(&|v| v.thd[k]),
            )?;
        }
        put(
            format!("peak_{}.npy", r.name()),
            r.unit(),
            dims(&[]),
            &shape,
            col(&|v| v.peak[k]),
        )?;
        put(
            format!("rms_{}.npy", r.name()),
            r.unit(),
            dims(&[]),
            &shape,
            col(&|v| v.rms[k]),
        )?;
    }
    let col = |f: &dyn Fn(&super::VariantMetrics) -> f64| -> Vec<f64> {
        res.variants.iter().map(f).collect()
    };
    put(
        "lift_off_fraction.npy".into(),
        "1",
        dims(&[]),
        &shape,
        col(&|v| v.lift_off_fraction),
    )?;
    put(
        "bump_stop_fraction.npy".into(),
        "1",
        dims(&[]),
        &shape,
        col(&|v| v.bump_stop_fraction),
    )?;
    put(
        "diverged_at.npy".into(),
        "s",
        dims(&[]),
        &shape,
        col(&|v| v.diverged_at),
    )?;
    if let Some(edges) = &res.histogram_edges {
        let bins = edges.len() - 1;
        let w = edges[1] - edges[0];
        let mut data = Vec::with_capacity(n * bins);
        for v in &res.variants {
            let c = v.histogram.as_ref().expect("histogram on for all variants");
            let sum: u64 = c.iter().sum::<u64>().max(1);
            data.extend(c.iter().map(|&x| x as f64 / (sum as f64 * w)));
        }
        let mut hshape = shape.clone();
        hshape.push(bins);
        put(
            "deflection_pdf.npy".into(),
            "1/m",
            dims(&["bin"]),
            &hshape,
            data,
        )?;
        put(
            "deflection_bin_edges.npy".into(),
            "m",
            vec!["bin_edge".into()],
            &[edges.len()],
            edges.clone(),
        )?;
    }
    // The best linear approximation of a multisine run: [grid without realizations..., line].
    if let Some(b) = super::bla::of_run(file, res) {
        let mut bshape = b.shape.clone();
        let realization = safe(crate::sweep::build::REALIZATION_AXIS);
        let mut bdims: Vec<String> = grid
            .iter()
            .filter(|d| **d != realization)
            .cloned()
            .collect();
        if bshape.is_empty() {
            bshape.push(1);
        }
        if bdims.len() != bshape.len() {
            bdims = vec!["point".into()];
        }
        bshape.push(b.frequency.len());
        bdims.push("line".into());
        put(
            "bla_frequency.npy".into(),
            "Hz",
            vec!["line".into()],
            &[b.frequency.len()],
            b.frequency.clone(),
        )?;
        for (r, x) in res.responses.iter().zip(&b.responses) {
            let flat = |f: &dyn Fn(&Complex64) -> f64| x.bla.iter().flatten().map(f).collect();
            put(
                format!("bla_gain_{}.npy", r.name()),
                r.frf_unit(),
                bdims.clone(),
                &bshape,
                flat(&|h| h.norm()),
            )?;
            put(
                format!("bla_phase_{}.npy", r.name()),
                "rad",
                bdims.clone(),
                &bshape,
                flat(&|h| h.arg()),
            )?;
            for (name, v) in [
                ("distortion", &x.distortion),
                ("noise", &x.noise),
                ("bla_std", &x.std),
            ] {
                put(
                    format!("{name}_{}.npy", r.name()),
                    "1",
                    bdims.clone(),
                    &bshape,
                    v.iter().flatten().copied().collect(),
                )?;
            }
        }
    }
    // The CSV tables written, with their headers (for the units in the manifest).
    let mut tables: Vec<(String, Vec<String>)> = Vec::new();
    // Welch FRFs: [grid..., frequency] arrays and a long table.
    if let Some(first) = res.variants.iter().find_map(|v| v.spectra.as_ref()) {
        let nf = first.freqs.len();
        let mut sshape = shape.clone();
        sshape.push(nf);
        put(
            "frf_frequency.npy".into(),
            "Hz",
            vec!["frequency".into()],
            &[nf],
            first.freqs.clone(),
        )?;
        let nan = vec![f64::NAN; nf];
        for (k, r) in res.responses.iter().enumerate() {
            let gather = |f: &dyn Fn(&super::results::SpectralFrf) -> Vec<f64>| -> Vec<f64> {
                res.variants
                    .iter()
                    .flat_map(|v| v.spectra.as_ref().map(f).unwrap_or_else(|| nan.clone()))
                    .collect()
            };
            put(
                format!("h1_gain_{}.npy", r.name()),
                r.frf_unit(),
                dims(&["frequency"]),
                &sshape,
                gather(&|s| s.h1[k].iter().map(|h| h.norm()).collect()),
            )?;
            put(
                format!("h1_phase_{}.npy", r.name()),
                "rad",
                dims(&["frequency"]),
                &sshape,
                gather(&|s| s.h1[k].iter().map(|h| h.arg()).collect()),
            )?;
            put(
                format!("h2_gain_{}.npy", r.name()),
                r.frf_unit(),
                dims(&["frequency"]),
                &sshape,
                gather(&|s| s.h2[k].iter().map(|h| h.norm()).collect()),
            )?;
            put(
                format!("coherence_{}.npy", r.name()),
                "1",
                dims(&["frequency"]),
                &sshape,
                gather(&|s| s.coherence[k].clone()),
            )?;
            // Bendat and Piersol's normalized random error of |H1|, overlap-corrected
            if let Some(sp) = res.plans.first().and_then(|p| p.spectral.as_ref()) {
                put(
                    format!("h1_random_error_{}.npy", r.name()),
                    "1",
                    dims(&["frequency"]),
                    &sshape,
                    gather(&|s| {
                        let n_d = random_error::effective_averages(&sp.options, s.segments);
                        s.coherence[k]
                            .iter()
                            .map(|&c| random_error::h1_random_error(c, n_d))
                            .collect()
                    }),
                )?;
            }
        }
        if csv_on {
            let mut header: Vec<String> = vec!["variant".into()];
            header.extend(file.axes.iter().map(|a| a.parameter.clone()));
            header.push("frequency".into());
            for r in &res.responses {
                for q in ["h1_gain", "h1_phase", "h2_gain", "coherence"] {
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
                        row.extend([
                            s.h1[k][j].norm(),
                            s.h1[k][j].arg(),
                            s.h2[k][j].norm(),
                            s.coherence[k][j],
                        ]);
                    }
                    rows.push(row);
                }
            }
            write_csv_typed(&dir.join("frf.csv"), &header, &[0], rows)?;
            files.push("frf.csv".into());
            tables.push(("frf.csv".into(), header));
        }
    }
    // Long-format table: one row per variant.
    if csv_on {
        let mut header: Vec<String> = vec!["variant".into()];
        header.extend(file.axes.iter().map(|a| a.parameter.clone()));
        for r in &res.responses {
            if has_frf {
                header.push(format!("gain_{}", r.name()));
                header.push(format!("phase_{}", r.name()));
                header.push(format!("thd_{}", r.name()));
            }
            header.push(format!("peak_{}", r.name()));
            header.push(format!("rms_{}", r.name()));
        }
        header.extend(
            [
                "lift_off_fraction",
                "bump_stop_fraction",
                "diverged_at",
                "steps",
            ]
            .map(String::from),
        );
        let rows = res.variants.iter().enumerate().map(|(i, v)| {
            let mut row = vec![i as f64];
            row.extend(file.parameters(i));
            for k in 0..res.responses.len() {
                if has_frf {
                    row.push(v.frf[k].norm());
                    row.push(v.frf[k].arg());
                    row.push(v.thd[k]);
                }
                row.push(v.peak[k]);
                row.push(v.rms[k]);
            }
            row.extend([
                v.lift_off_fraction,
                v.bump_stop_fraction,
                v.diverged_at,
                v.steps as f64,
            ]);
            row
        });
        let steps = header.len() - 1;
        write_csv_typed(&dir.join("variants.csv"), &header, &[0, steps], rows)?;
        files.push("variants.csv".into());
        tables.push(("variants.csv".into(), header));
    }
    // Histories are written as their batches finish; list those of this run.
    for &i in &file.spec.outputs.record {
        let name = format!("history_{i}.csv");
        if i < n && dir.join(&name).exists() {
            files.push(name.clone());
            tables.push((name, history_header()));
        }
    }
    if let (Some(v), true) = (validation, csv_on) {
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
        files.push("analytic_comparison.csv".into());
        tables.push(("analytic_comparison.csv".into(), header));
    }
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
    let manifest = json!({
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
        "variants": n,
        "shape": shape,
        "axes": file.axes.iter().map(|a| json!({
            "parameter": a.parameter,
            "values": a.values,
            "dim": a.dim,
            "kind": a.kind,
            "unit": parameter_unit(&a.parameter),
        })).collect::<Vec<_>>(),
        "dims": grid,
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
    });
    let text = serde_json::to_string_pretty(&manifest).map_err(|e| Error::Other(e.to_string()))?;
    write_string(&dir.join("manifest.json"), &text)
}
