//! `frfsweep report DIR`: `report.md` and `report.html` of a run or study directory, from its
//! `manifest.json`: the result numbers as tables (a run's resonances, analytic errors, lift-off
//! and bump-stop shares; a study's fitted values, rankings and Pareto members), every figure,
//! the sweep file and the list of files, so a result can be read without a notebook.
//!
//! `report.html` is one self-contained file, to be mailed or moved: every figure is embedded as
//! a `data:` URI (the SVG when the directory has one, else the PNG), there are no scripts, no
//! links and no external styles, and its Content-Security-Policy
//! (`default-src 'none'; img-src data:; style-src 'unsafe-inline'`) makes a browser refuse
//! any request outside the page. `report.md` links the files beside it.

use crate::error::{Error, Result};
use crate::output::write_string;
use serde_json::Value;
use std::fmt::Write as _;
use std::path::{Path, PathBuf};

/// A table of the report.
#[derive(Debug, Clone, PartialEq)]
pub struct ReportTable {
    /// Caption.
    pub title: String,
    /// Column names.
    pub header: Vec<String>,
    /// Cells.
    pub rows: Vec<Vec<String>>,
}

/// What the report holds.
#[derive(Debug, Clone, PartialEq)]
pub struct Report {
    /// Title.
    pub title: String,
    /// `"run"` or `"study"` (and which).
    pub kind: String,
    /// Tables, in order.
    pub tables: Vec<ReportTable>,
    /// PNG figures (file names in the directory).
    pub figures: Vec<String>,
    /// Why the figures asked for are missing (the manifest's `figures_skipped`: a build
    /// without the `plot` feature), if they are.
    pub figures_skipped: Option<String>,
    /// The sweep file the run read (a run's `spec_text`, else a `.toml` in the directory).
    pub sweep_text: Option<String>,
    /// Every file with its size (bytes).
    pub files: Vec<(String, u64)>,
}

/// What was written.
#[derive(Debug, Clone)]
pub struct ReportFiles {
    /// `report.md`.
    pub markdown: PathBuf,
    /// `report.html`.
    pub html: PathBuf,
    /// The report's content.
    pub report: Report,
}

fn cell(v: &Value) -> String {
    match v {
        Value::Null => "-".into(),
        Value::Bool(b) => b.to_string(),
        Value::Number(n) => n.as_f64().map(super::fmt).unwrap_or_else(|| n.to_string()),
        Value::String(s) => s.clone(),
        Value::Array(a) if a.iter().all(|x| !x.is_object() && !x.is_array()) && a.len() <= 12 => {
            a.iter().map(cell).collect::<Vec<_>>().join(", ")
        }
        Value::Array(a) => format!("[{} items]", a.len()),
        Value::Object(o) => o
            .iter()
            .filter(|(_, v)| !v.is_object() && !v.is_array())
            .map(|(k, v)| format!("{k}: {}", cell(v)))
            .collect::<Vec<_>>()
            .join("; "),
    }
}

/// Flattens the scalar entries of a JSON object into `key | value` rows (one level of nested
/// objects as `outer.inner`).
fn key_values(title: &str, v: &Value) -> Option<ReportTable> {
    let o = v.as_object()?;
    let mut rows = Vec::new();
    for (k, x) in o {
        match x {
            Value::Object(inner) => {
                for (k2, y) in inner {
                    if !y.is_array() || y.as_array().is_some_and(|a| a.len() <= 12) {
                        rows.push(vec![format!("{k}.{k2}"), cell(y)]);
                    }
                }
            }
            Value::Array(a) if a.iter().any(|y| y.is_object()) => {}
            _ => rows.push(vec![k.clone(), cell(x)]),
        }
    }
    (!rows.is_empty()).then(|| ReportTable {
        title: title.into(),
        header: vec!["quantity".into(), "value".into()],
        rows,
    })
}

fn run_tables(m: &Value) -> Vec<ReportTable> {
    let mut t = Vec::new();
    let g = |k: &str| m.get(k).map(cell).unwrap_or_else(|| "-".into());
    let steps = m
        .get("variant_steps")
        .and_then(Value::as_f64)
        .unwrap_or(f64::NAN);
    let secs = m
        .get("integrate_seconds")
        .and_then(Value::as_f64)
        .unwrap_or(f64::NAN);
    t.push(ReportTable {
        title: "Run".into(),
        header: vec!["quantity".into(), "value".into()],
        rows: vec![
            vec!["name".into(), g("name")],
            vec!["sweep file".into(), g("spec_file")],
            vec!["spec hash".into(), g("spec_hash")],
            vec!["engine".into(), g("engine")],
            vec!["variants".into(), g("variants")],
            vec!["grid shape".into(), g("shape")],
            vec!["variant-steps".into(), super::fmt(steps)],
            vec!["integration [s]".into(), g("integrate_seconds")],
            vec![
                "variant-steps per second".into(),
                super::fmt(steps / secs.max(1e-9)),
            ],
            vec!["total [s]".into(), g("total_seconds")],
            vec![
                "diverged variants".into(),
                m.get("diverged_variants")
                    .and_then(Value::as_array)
                    .map(|a| a.len().to_string())
                    .unwrap_or_else(|| "-".into()),
            ],
            vec!["started".into(), g("started")],
        ],
    });
    if let Some(axes) = m.get("axes").and_then(Value::as_array) {
        if !axes.is_empty() {
            let rows = axes
                .iter()
                .map(|a| {
                    let v = a.get("values").and_then(Value::as_array);
                    vec![
                        a.get("parameter").map(cell).unwrap_or_default(),
                        v.map(|v| v.len().to_string()).unwrap_or_default(),
                        v.and_then(|v| v.first()).map(cell).unwrap_or_default(),
                        v.and_then(|v| v.last()).map(cell).unwrap_or_default(),
                    ]
                })
                .collect();
            t.push(ReportTable {
                title: "Axes (the variant set is their cartesian product)".into(),
                header: ["parameter", "values", "first", "last"]
                    .map(String::from)
                    .to_vec(),
                rows,
            });
        }
    }
    if let Some(e) = m
        .get("equilibrium_variant_0")
        .and_then(|e| key_values("Static equilibrium of variant 0 (SI units)", e))
    {
        t.push(e);
    }
    if let Some(a) = m.get("analytic_comparison").filter(|a| !a.is_null()) {
        let band = a
            .get("band_hz")
            .and_then(Value::as_array)
            .map(|b| b.iter().map(cell).collect::<Vec<_>>().join("-"))
            .unwrap_or_default();
        let method = a.get("method").map(cell).unwrap_or_default();
        let rows = a
            .get("responses")
            .and_then(Value::as_array)
            .map(|rs| {
                rs.iter()
                    .map(|r| {
                        [
                            "response",
                            "worst_gain_error",
                            "at_frequency",
                            "worst_phase_error",
                            "min_coherence",
                            "points",
                        ]
                        .iter()
                        .map(|k| r.get(*k).map(cell).unwrap_or_default())
                        .collect()
                    })
                    .collect()
            })
            .unwrap_or_default();
        t.push(ReportTable {
            title: format!("Against the analytic FRF ({method}, {band} Hz)"),
            header: [
                "response",
                "worst gain error [1]",
                "at [Hz]",
                "worst phase error [rad]",
                "min coherence",
                "points",
            ]
            .map(String::from)
            .to_vec(),
            rows,
        });
    }
    if let Some(r) = m.get("results").filter(|r| !r.is_null()) {
        t.extend(result_tables(r));
    }
    if let Some(r) = m.get("responses").and_then(Value::as_array) {
        t.push(ReportTable {
            title: "Responses".into(),
            header: ["name", "unit", "FRF unit"].map(String::from).to_vec(),
            rows: r
                .iter()
                .map(|x| {
                    ["name", "unit", "frf_unit"]
                        .iter()
                        .map(|k| x.get(*k).map(cell).unwrap_or_default())
                        .collect()
                })
                .collect(),
        });
    }
    t
}

/// The tables of a run's `results` ([`crate::run::summary`]).
fn result_tables(r: &Value) -> Vec<ReportTable> {
    let mut t = Vec::new();
    let num = |v: Option<&Value>| {
        v.and_then(Value::as_f64)
            .map(super::fmt)
            .unwrap_or_else(|| "-".into())
    };
    if let Some(rs) = r.get("resonances").and_then(Value::as_array) {
        let rows: Vec<Vec<String>> = rs
            .iter()
            .map(|x| {
                let peaks = x
                    .get("peaks")
                    .and_then(Value::as_array)
                    .cloned()
                    .unwrap_or_default();
                let unit = x.get("frf_unit").map(cell).unwrap_or_default();
                let p = |k: usize, q: &str| num(peaks.get(k).and_then(|p| p.get(q)));
                let gain = |k: usize| match peaks.get(k) {
                    Some(_) => format!("{} {unit}", p(k, "gain")),
                    None => "-".into(),
                };
                vec![
                    x.get("response").map(cell).unwrap_or_default(),
                    x.get("curve").map(cell).unwrap_or_default(),
                    p(0, "frequency_hz"),
                    gain(0),
                    p(1, "frequency_hz"),
                    gain(1),
                ]
            })
            .collect();
        if !rows.is_empty() {
            let listed = num(r.get("curves_listed"));
            let all = num(r.get("curves"));
            t.push(ReportTable {
                title: format!("Resonances: the two largest gain maxima of each FRF curve ({listed} of {all} curves)"),
                header: ["response", "curve", "1st peak [Hz]", "1st gain", "2nd peak [Hz]", "2nd gain"]
                    .map(String::from)
                    .to_vec(),
                rows,
            });
        }
    }
    let mut rows = vec![];
    for (key, what) in [
        ("lift_off", "wheel lift-off"),
        ("bump_stop", "bump-stop contact"),
    ] {
        if let Some(x) = r.get(key) {
            let pct = |k: &str| {
                x.get(k)
                    .and_then(Value::as_f64)
                    .map(|v| format!("{} %", super::fmt(100.0 * v)))
                    .unwrap_or_else(|| "-".into())
            };
            rows.push(vec![
                what.to_string(),
                pct("mean_fraction_of_time"),
                pct("max_fraction_of_time"),
                format!(
                    "{} of {}",
                    num(x.get("variants_with_any")),
                    num(x.get("variants"))
                ),
            ]);
        }
    }
    if !rows.is_empty() {
        t.push(ReportTable {
            title: "Lift-off and bump-stop shares (of the simulated time)".into(),
            header: [
                "event",
                "mean over variants",
                "worst variant",
                "variants with any",
            ]
            .map(String::from)
            .to_vec(),
            rows,
        });
    }
    t
}

/// Reads `dir/manifest.json` and the directory listing into a [`Report`].
pub fn build(dir: &Path) -> Result<Report> {
    let mpath = dir.join("manifest.json");
    let text = std::fs::read_to_string(&mpath).map_err(|e| {
        if e.kind() == std::io::ErrorKind::NotFound {
            Error::Other(format!(
                "{}: not found; DIR must be a finished run or study directory",
                mpath.display()
            ))
        } else {
            Error::io(&mpath, e)
        }
    })?;
    let m: Value = serde_json::from_str(&text)
        .map_err(|e| Error::Other(format!("{}: not valid JSON: {e}", mpath.display())))?;
    if m.get("status").and_then(Value::as_str) != Some("complete") {
        return Err(Error::Other(format!(
            "{}: the run or study did not complete (status is not \"complete\")",
            mpath.display()
        )));
    }
    let is_study = m.get("kind").and_then(Value::as_str) == Some("study");
    let title = m
        .get("name")
        .and_then(Value::as_str)
        .unwrap_or("frfsweep results")
        .to_string();
    let kind = if is_study {
        format!(
            "study `{}`",
            m.get("study").and_then(Value::as_str).unwrap_or("?")
        )
    } else {
        "run".to_string()
    };
    let mut tables = Vec::new();
    if is_study {
        if let Some(s) = m.get("summary").and_then(|s| key_values("Summary", s)) {
            tables.push(s);
        }
        if let Some(ts) = m.get("tables").and_then(Value::as_array) {
            for t in ts {
                let strings = |v: Option<&Value>| -> Vec<String> {
                    v.and_then(Value::as_array)
                        .map(|a| a.iter().map(cell).collect())
                        .unwrap_or_default()
                };
                tables.push(ReportTable {
                    title: t.get("title").map(cell).unwrap_or_default(),
                    header: strings(t.get("header")),
                    rows: t
                        .get("rows")
                        .and_then(Value::as_array)
                        .map(|rs| rs.iter().map(|r| strings(Some(r))).collect())
                        .unwrap_or_default(),
                });
            }
        }
    } else {
        tables = run_tables(&m);
    }
    let mut files = Vec::new();
    let rd = std::fs::read_dir(dir).map_err(|e| Error::io(dir, e))?;
    for e in rd {
        let e = e.map_err(|e| Error::io(dir, e))?;
        let name = e.file_name().to_string_lossy().into_owned();
        if name == "report.md" || name == "report.html" || name.ends_with(".tmp") {
            continue;
        }
        let meta = e.metadata().map_err(|er| Error::io(e.path(), er))?;
        if meta.is_file() {
            files.push((name, meta.len()));
        }
    }
    files.sort();
    let figures = files
        .iter()
        .filter(|(n, _)| n.ends_with(".png"))
        .map(|(n, _)| n.clone())
        .collect();
    let sweep_text = m
        .get("spec_text")
        .and_then(Value::as_str)
        .map(String::from)
        .or_else(|| {
            files
                .iter()
                .find(|(n, _)| n.ends_with(".toml"))
                .and_then(|(n, _)| std::fs::read_to_string(dir.join(n)).ok())
        });
    let figures_skipped = m
        .get("figures_skipped")
        .and_then(Value::as_str)
        .map(String::from);
    Ok(Report {
        title,
        kind,
        tables,
        figures,
        figures_skipped,
        sweep_text,
        files,
    })
}

fn md_escape(s: &str) -> String {
    s.replace('|', "\\|").replace('\n', " ")
}

fn html_escape(s: &str) -> String {
    s.replace('&', "&amp;")
        .replace('<', "&lt;")
        .replace('>', "&gt;")
        .replace('"', "&quot;")
}

/// A figure as a `data:` URI: its SVG twin when there is one (`name.svg` beside `name.png`),
/// else the PNG, base64-encoded.
fn data_uri(dir: &Path, png: &str) -> Result<String> {
    use base64::Engine as _;
    let b64 = base64::engine::general_purpose::STANDARD;
    let svg = dir.join(png.trim_end_matches(".png").to_string() + ".svg");
    if let Ok(bytes) = std::fs::read(&svg) {
        return Ok(format!("data:image/svg+xml;base64,{}", b64.encode(bytes)));
    }
    let p = dir.join(png);
    let bytes = std::fs::read(&p).map_err(|e| Error::io(&p, e))?;
    Ok(format!("data:image/png;base64,{}", b64.encode(bytes)))
}

/// URL-encodes a file name for a relative link (spaces and the like).
fn href(name: &str) -> String {
    name.bytes()
        .map(|b| {
            if b.is_ascii_alphanumeric() || b"-_.~".contains(&b) {
                (b as char).to_string()
            } else {
                format!("%{b:02X}")
            }
        })
        .collect()
}

fn size(n: u64) -> String {
    if n >= 1 << 20 {
        format!("{:.1} MiB", n as f64 / (1u64 << 20) as f64)
    } else if n >= 1 << 10 {
        format!("{:.1} KiB", n as f64 / 1024.0)
    } else {
        format!("{n} B")
    }
}

/// The Markdown text.
pub fn markdown(r: &Report, dir: &Path) -> String {
    let mut s = String::new();
    let _ = writeln!(s, "# {}\n", md_escape(&r.title));
    let _ = writeln!(
        s,
        "frfsweep {} of `{}`, report written by `frfsweep report`.\n",
        r.kind,
        dir.display()
    );
    for t in &r.tables {
        let _ = writeln!(s, "## {}\n", md_escape(&t.title));
        if t.header.is_empty() {
            continue;
        }
        let _ = writeln!(
            s,
            "| {} |",
            t.header
                .iter()
                .map(|h| md_escape(h))
                .collect::<Vec<_>>()
                .join(" | ")
        );
        let _ = writeln!(s, "|{}|", vec!["---"; t.header.len()].join("|"));
        for row in &t.rows {
            let _ = writeln!(
                s,
                "| {} |",
                row.iter()
                    .map(|c| md_escape(c))
                    .collect::<Vec<_>>()
                    .join(" | ")
            );
        }
        s.push('\n');
    }
    if let Some(why) = &r.figures_skipped {
        let _ = writeln!(s, "## Figures\n\nNone: {}\n", md_escape(why));
    }
    if !r.figures.is_empty() {
        let _ = writeln!(s, "## Figures\n");
        for f in &r.figures {
            let _ = writeln!(
                s,
                "### {}\n\n![{}]({})\n",
                md_escape(f),
                md_escape(f),
                href(f)
            );
        }
    }
    if let Some(t) = &r.sweep_text {
        let _ = writeln!(s, "## Sweep file\n\n```toml\n{}\n```\n", t.trim_end());
    }
    let _ = writeln!(s, "## Files\n\n| file | size |\n|---|---|");
    for (n, b) in &r.files {
        let _ = writeln!(s, "| [{}]({}) | {} |", md_escape(n), href(n), size(*b));
    }
    s
}

/// The page's Content-Security-Policy: nothing outside the page may load.
pub const CSP: &str = "default-src 'none'; img-src data:; style-src 'unsafe-inline'";

/// The HTML page, every figure embedded ([`data_uri`]).
pub fn html(r: &Report, dir: &Path) -> Result<String> {
    let mut s = String::new();
    let _ = write!(
        s,
        "<!DOCTYPE html>\n<html lang=\"en\">\n<head>\n<meta charset=\"utf-8\">\n<meta http-equiv=\"Content-Security-Policy\" content=\"{CSP}\">\n<title>{}</title>\n<style>\n\
body {{ font-family: sans-serif; max-width: 1100px; margin: 2em auto; padding: 0 1em; color: #222; }}\n\
table {{ border-collapse: collapse; margin: 0.5em 0 1.5em; font-size: 0.92em; }}\n\
th, td {{ border: 1px solid #bbb; padding: 0.25em 0.6em; text-align: left; }}\n\
th {{ background: #eee; }}\n\
tr:nth-child(even) td {{ background: #f8f8f8; }}\n\
figure {{ margin: 1em 0 2em; }} img {{ max-width: 100%; border: 1px solid #ddd; }}\n\
figcaption {{ color: #555; font-size: 0.9em; }}\n\
pre {{ background: #f6f6f6; border: 1px solid #ddd; padding: 0.6em; overflow-x: auto; font-size: 0.85em; }}\n\
</style>\n</head>\n<body>\n<h1>{}</h1>\n<p>frfsweep {} of <code>{}</code>, report written by <code>frfsweep report</code>.</p>\n",
        html_escape(&r.title),
        html_escape(&r.title),
        html_escape(&r.kind.replace('`', "")),
        html_escape(&dir.display().to_string())
    );
    for t in &r.tables {
        let _ = writeln!(s, "<h2>{}</h2>\n<table>\n<tr>", html_escape(&t.title));
        for h in &t.header {
            let _ = write!(s, "<th>{}</th>", html_escape(h));
        }
        s.push_str("</tr>\n");
        for row in &t.rows {
            s.push_str("<tr>");
            for c in row {
                let _ = write!(s, "<td>{}</td>", html_escape(c));
            }
            s.push_str("</tr>\n");
        }
        s.push_str("</table>\n");
    }
    if let Some(why) = &r.figures_skipped {
        let _ = writeln!(s, "<h2>Figures</h2>\n<p>None: {}</p>", html_escape(why));
    }
    if !r.figures.is_empty() {
        s.push_str("<h2>Figures</h2>\n");
        for f in &r.figures {
            let _ = writeln!(
                s,
                "<figure><img src=\"{}\" alt=\"{}\"><figcaption>{}</figcaption></figure>",
                data_uri(dir, f)?,
                html_escape(f),
                html_escape(f)
            );
        }
    }
    if let Some(t) = &r.sweep_text {
        let _ = writeln!(s, "<h2>Sweep file</h2>\n<pre>{}</pre>", html_escape(t));
    }
    // names only: the page links nothing outside itself
    s.push_str("<h2>Files in the directory</h2>\n<table>\n<tr><th>file</th><th>size</th></tr>\n");
    for (n, b) in &r.files {
        let _ = writeln!(
            s,
            "<tr><td><code>{}</code></td><td>{}</td></tr>",
            html_escape(n),
            size(*b)
        );
    }
    s.push_str("</table>\n</body>\n</html>\n");
    Ok(s)
}

/// Writes `report.md` and `report.html` into `dir`.
pub fn run(dir: &Path) -> Result<ReportFiles> {
    let r = build(dir)?;
    let md = dir.join("report.md");
    let ht = dir.join("report.html");
    write_string(&md, &markdown(&r, dir))?;
    write_string(&ht, &html(&r, dir)?)?;
    Ok(ReportFiles {
        markdown: md,
        html: ht,
        report: r,
    })
}
