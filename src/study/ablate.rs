//! `frfsweep ablate`: which of the damper's nonlinear elements keeps a linear or bilinear model
//! from matching it (paper Sec. 7.4, last stage, Fig. 14). Five dampers on the reference car,
//! simulated together:
//!
//! 1. the reference damper with friction and hysteresis,
//! 2. without friction,
//! 3. without hysteresis,
//! 4. without both (the asymmetric static table alone),
//! 5. the best bilinear damper (given, or found by `fit bilinear` first).
//!
//! Each is compared with the full damper (1) and with the table alone (4) by the residual of
//! [`super::frf`] around each resonance, and by its largest gain deviation and where it lies.
//! The paper's finding to look for: friction matters most around the sprung-mass resonance,
//! hysteresis around the unsprung-mass resonance.

use super::fit_bilinear::{self, Bilinear, FitBilinearOptions};
use super::frf::{self, Band, Bands, FrfSet};
use super::output::{StudyDir, Table};
use super::{fmt, since};
use crate::error::{Error, Result};
use crate::model::defaults;
use crate::plot::{self, BodePlot, Format, LineStyle, Series};
use crate::sweep::SweepFile;
use serde_json::json;
use std::path::PathBuf;
use std::time::Instant;

/// Options of the ablation.
#[derive(Debug, Clone)]
pub struct AblateOptions {
    /// Reference (its damper should have friction and hysteresis; missing ones take the
    /// default damper's 40 N / 5 mm/s and 4 ms).
    pub file: SweepFile,
    /// The bilinear damper to compare; `None` runs the bilinear fit first with these options.
    pub bilinear: Option<Bilinear>,
    /// Options of that fit (its `file`, `out` and `formats` are ignored).
    pub fit: Option<FitBilinearOptions>,
    /// Half-width ratio of the resonance bands.
    pub band_ratio: f64,
    /// Output directory.
    pub out: PathBuf,
    /// Figure formats.
    pub formats: Vec<Format>,
}

/// One damper's comparison.
#[derive(Debug, Clone, PartialEq)]
pub struct Row {
    /// Which damper.
    pub label: String,
    /// Residual against the full damper per band (dB), [`Band::ALL`] order.
    pub vs_full: [f64; 3],
    /// Residual against the table alone per band (dB).
    pub vs_table: [f64; 3],
    /// Largest deviation from the full damper: dB, frequency (Hz), response name, region.
    pub max_deviation: Option<(f64, f64, String, String)>,
}

/// What the ablation found.
#[derive(Debug, Clone)]
pub struct AblateReport {
    /// Bands used.
    pub bands: Bands,
    /// The bilinear damper compared.
    pub bilinear: Bilinear,
    /// Whether it came from a fit run here.
    pub fitted_here: bool,
    /// One row per damper, in the order of the module docs.
    pub rows: Vec<Row>,
    /// Wall time (s).
    pub seconds: f64,
}

/// Runs the ablation and writes its directory.
pub fn run(o: &AblateOptions) -> Result<AblateReport> {
    let t0 = Instant::now();
    let f = &o.file;
    if f.len() != 1 {
        return Err(Error::Other(format!(
            "{}: the reference must be one variant ({} here); pick one with --variant",
            f.source.name,
            f.len()
        )));
    }
    let damper = match f.table.get("damper") {
        Some(toml::Value::Table(t)) => t.clone(),
        _ => {
            return Err(Error::Other(format!(
                "{}: no [damper] table",
                f.source.name
            )))
        }
    };
    let kind = damper.get("kind").and_then(|k| k.as_str()).unwrap_or("");
    if kind == "linear" || kind == "bilinear" {
        return Err(Error::Other(format!(
            "{}: `damper.kind` is \"{kind}\"; the ablation needs the nonlinear (table) damper",
            f.source.name
        )));
    }
    let (bilinear, fitted_here) = match (o.bilinear, &o.fit) {
        (Some(b), _) => (b, false),
        (None, Some(fit)) => {
            let s = fit_bilinear::search(&FitBilinearOptions {
                file: f.clone(),
                ..fit.clone()
            })?;
            (s.best.damper, true)
        }
        (None, None) => {
            return Err(Error::Other(
                "give --bilinear C_LOW,C_HIGH[,KNEE] or let the bilinear fit run".into(),
            ))
        }
    };
    let dd = defaults::damper();
    let friction = damper.get("friction").cloned().unwrap_or_else(|| {
        let fr = dd.friction.expect("the default damper has friction");
        let mut t = toml::Table::new();
        t.insert("force".into(), toml::Value::Float(fr.force));
        t.insert(
            "smoothing_velocity".into(),
            toml::Value::Float(fr.smoothing_velocity),
        );
        toml::Value::Table(t)
    });
    let hysteresis = damper.get("hysteresis").cloned().unwrap_or_else(|| {
        let h = dd.hysteresis.expect("the default damper has hysteresis");
        let mut t = toml::Table::new();
        t.insert("time_constant".into(), toml::Value::Float(h.time_constant));
        toml::Value::Table(t)
    });
    let variant = |fr: bool, hy: bool| -> toml::Table {
        let mut d = damper.clone();
        d.remove("friction");
        d.remove("hysteresis");
        if fr {
            d.insert("friction".into(), friction.clone());
        }
        if hy {
            d.insert("hysteresis".into(), hysteresis.clone());
        }
        d
    };
    let labels = [
        "friction + hysteresis".to_string(),
        "without friction".to_string(),
        "without hysteresis".to_string(),
        "without friction and hysteresis".to_string(),
        format!(
            "bilinear {} / {} N s/m, knee {} m/s",
            fmt(bilinear.c_low),
            fmt(bilinear.c_high),
            fmt(bilinear.knee)
        ),
    ];
    let dampers = [
        variant(true, true),
        variant(false, true),
        variant(true, false),
        variant(false, false),
        bilinear.table(),
    ];
    let files: Vec<SweepFile> = dampers
        .iter()
        .zip(&labels)
        .map(|(d, l)| {
            super::derive(f, &format!("{} [{l}]", f.source.name), |t| {
                t.insert("damper".into(), toml::Value::Table(d.clone()));
                if let Some(toml::Value::Table(o)) = t.get_mut("outputs") {
                    o.remove("record");
                    o.remove("histogram");
                }
                Ok(())
            })
        })
        .collect::<Result<_>>()?;
    crate::run::progress::stage("the damper with and without friction and hysteresis");
    let results = super::simulate_many(&files)?;
    let sets: Vec<FrfSet> = results
        .iter()
        .zip(&labels)
        .map(|(r, l)| FrfSet::from_variant(l.clone(), r, 0))
        .collect::<Result<_>>()?;
    let plan = f.plan(0)?;
    let whole = frf::spectral_band(&results[0], &f.source.name)?;
    let bands = Bands::of_car(&plan.car, whole, o.band_ratio)?;
    let res3 = |a: &FrfSet, b: &FrfSet| -> [f64; 3] {
        let mut r = [f64::NAN; 3];
        for (i, band) in Band::ALL.iter().enumerate() {
            r[i] = frf::residual(a, b, bands.get(*band)).total;
        }
        r
    };
    let rows: Vec<Row> = sets
        .iter()
        .map(|s| Row {
            label: s.label.clone(),
            vs_full: res3(&sets[0], s),
            vs_table: res3(&sets[3], s),
            max_deviation: frf::max_deviation(&sets[0], s, whole)
                .filter(|m| m.0 > 0.0)
                .map(|(db, fq, r)| (db, fq, r.name().to_string(), bands.region(fq).to_string())),
        })
        .collect();
    let report = AblateReport {
        bands,
        bilinear,
        fitted_here,
        rows,
        seconds: since(t0),
    };
    write(o, &sets, &report)?;
    Ok(report)
}

fn write(o: &AblateOptions, sets: &[FrfSet], r: &AblateReport) -> Result<()> {
    let mut d = StudyDir::create(&o.out, &o.formats)?;
    let mut t = Table::new(
        "Residual [dB] against the full damper (friction + hysteresis) and against the table alone",
        &[
            "damper",
            "vs full: sprung band",
            "vs full: unsprung band",
            "vs full: whole",
            "vs table alone: sprung band",
            "vs table alone: unsprung band",
            "largest deviation from full",
        ],
    );
    for row in &r.rows {
        t.row(vec![
            row.label.clone(),
            fmt(row.vs_full[0]),
            fmt(row.vs_full[1]),
            fmt(row.vs_full[2]),
            fmt(row.vs_table[0]),
            fmt(row.vs_table[1]),
            row.max_deviation
                .as_ref()
                .map(|(db, f, resp, region)| {
                    format!("{} dB at {} Hz ({resp}, {region})", fmt(*db), fmt(*f))
                })
                .unwrap_or_else(|| "-".into()),
        ]);
    }
    d.table(t);
    let mut header = vec!["damper".to_string()];
    for w in ["vs_full", "vs_table"] {
        for b in Band::ALL {
            header.push(format!("{w}_{}_db", b.name()));
        }
    }
    header.extend(
        [
            "max_deviation_db",
            "max_deviation_hz",
            "max_deviation_response",
            "max_deviation_region",
        ]
        .map(String::from),
    );
    let rows: Vec<Vec<String>> = r
        .rows
        .iter()
        .map(|row| {
            let mut c = vec![row.label.clone()];
            c.extend(
                row.vs_full
                    .iter()
                    .chain(&row.vs_table)
                    .map(|v| format!("{v:?}")),
            );
            match &row.max_deviation {
                Some((db, f, resp, region)) => c.extend([
                    format!("{db:?}"),
                    format!("{f:?}"),
                    resp.clone(),
                    region.clone(),
                ]),
                None => c.extend(["nan", "nan", "", ""].map(String::from)),
            }
            c
        })
        .collect();
    d.text_csv("ablation.csv", &header, &rows)?;
    let names: Vec<&str> = sets[0].responses.iter().map(|x| x.name()).collect();
    let mut fh = vec!["frequency".to_string()];
    for (i, _) in sets.iter().enumerate() {
        for n in &names {
            fh.push(format!("gain_{n}_{i}"));
        }
    }
    d.csv(
        "frf.csv",
        &fh,
        (0..sets[0].freqs.len()).map(|j| {
            let mut row = vec![sets[0].freqs[j]];
            for s in sets {
                row.extend(s.gain.iter().map(|g| g.get(j).copied().unwrap_or(f64::NAN)));
            }
            row
        }),
    )?;
    for resp in sets[0].responses.iter() {
        let series: Vec<Series> = sets
            .iter()
            .enumerate()
            .filter_map(|(i, s)| {
                s.index(*resp).map(|kc| {
                    Series::new(s.label.clone(), s.freqs.clone(), s.gain[kc].clone()).style(
                        if i == 4 {
                            LineStyle::Dashed
                        } else {
                            LineStyle::Solid
                        },
                    )
                })
            })
            .collect();
        d.plot(&format!("fig14_{}", resp.name()), |out| {
            plot::bode(
                out,
                &BodePlot::frf(
                    format!("Damper nonlinearities switched off: {}", resp.name()),
                    format!("|H| [{}]", resp.frf_unit()),
                    series,
                ),
            )
        })?;
    }
    let summary = json!({
        "bands_hz": {"sprung": [r.bands.sprung.0, r.bands.sprung.1], "unsprung": [r.bands.unsprung.0, r.bands.unsprung.1], "whole": [r.bands.whole.0, r.bands.whole.1]},
        "bilinear": {"c_low_n_s_per_m": r.bilinear.c_low, "c_high_n_s_per_m": r.bilinear.c_high, "knee_velocity_m_per_s": r.bilinear.knee, "fitted_here": r.fitted_here},
        "rows": r.rows.iter().map(|row| json!({
            "damper": row.label,
            "residual_vs_full_db": {"sprung": row.vs_full[0], "unsprung": row.vs_full[1], "whole": row.vs_full[2]},
            "residual_vs_table_db": {"sprung": row.vs_table[0], "unsprung": row.vs_table[1], "whole": row.vs_table[2]},
            "max_deviation": row.max_deviation.as_ref().map(|(db, f, resp, region)| json!({"db": db, "hz": f, "response": resp, "region": region})),
        })).collect::<Vec<_>>(),
        "seconds": r.seconds,
    });
    d.json("ablation.json", &summary)?;
    d.finish(
        "ablate",
        "Damper ablation: friction and hysteresis (paper Fig. 14)",
        summary,
    )?;
    Ok(())
}
