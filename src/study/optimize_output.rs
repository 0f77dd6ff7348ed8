//! The directory of `frfsweep optimize`: the metrics of every condition and variant, the
//! Pareto fronts, their tables and figures.

use super::fmt;
use super::optimize::{Metrics, OptimizeOptions, OptimizeReport, RoadHolding};
use super::output::{StudyDir, Table};
use crate::error::Result;
use crate::plot::{self, ScatterPlot};
use crate::sweep::SweepFile;
use serde_json::json;

/// An objective of a variant: comfort (first) and road holding (second), smaller is better.
type Objective<'a> = &'a dyn Fn(&Metrics) -> (f64, f64);

/// A numeric column of `metrics.csv`: its name and its value for a variant.
type MetricColumn = (&'static str, fn(&Metrics) -> f64);

/// The numeric columns of `metrics.csv`, one array each: name (with unit) and value.
const METRIC_COLUMNS: [MetricColumn; 10] = [
    ("a_rms_m_s2", |m| m.a_rms),
    ("a_w_m_s2", |m| m.a_w),
    ("tire_load_ratio", |m| m.tire_load_ratio),
    ("eu_percent", |m| m.eu_percent),
    ("deflection_peak_m", |m| m.deflection_peak),
    ("deflection_rms_m", |m| m.deflection_rms),
    ("bump_stop_fraction", |m| m.bump_stop_fraction),
    ("bump_stop_time_s", |m| m.bump_stop_time),
    ("lift_off_fraction", |m| m.lift_off_fraction),
    ("diverged", |m| if m.diverged { 1.0 } else { 0.0 }),
];

/// The names of the two objectives in tables and figures.
struct ObjectiveNames {
    /// Comfort, with its unit.
    comfort: &'static str,
    /// Road holding, with its unit.
    holding: &'static str,
}

impl ObjectiveNames {
    fn of(o: &OptimizeOptions) -> Self {
        Self {
            comfort: if o.weighting {
                "a_w [m/s^2] (ISO 2631-1 Wk)"
            } else {
                "a_rms [m/s^2]"
            },
            holding: match o.road_holding {
                RoadHolding::Rms => "RMS dynamic tire load / static load [1]",
                RoadHolding::Eusama => "-EU [%]",
            },
        }
    }
}

/// Writes the directory of an optimisation.
pub(super) fn write(
    o: &OptimizeOptions,
    r: &OptimizeReport,
    combined_points: &[(f64, f64)],
    obj: Objective,
) -> Result<()> {
    let mut d = StudyDir::create(&o.out, &o.formats)?;
    let f = &o.file;
    write_metrics(&mut d, f, r)?;
    let names = ObjectiveNames::of(o);
    // Pareto table (CSV) and figures.
    write_pareto_csv(&mut d, f, r, combined_points, obj)?;
    d.table(conditions_table(f, r, obj, &names));
    d.table(front_table(f, r));
    plot_fronts(&mut d, r, obj, &names)?;
    plot_combined_front(&mut d, r, combined_points)?;
    plot_maps(&mut d, f, r, obj, &names)?;
    let summary = summary_json(o, r);
    d.json("optimize.json", &summary)?;
    d.finish(
        "optimize",
        "Damper optimisation: comfort, road holding, rattle space",
        summary,
    )?;
    Ok(())
}

/// `metrics.csv` (every condition and variant), one `.npy` per metric over
/// [condition, grid...], and the axes.
fn write_metrics(d: &mut StudyDir, f: &SweepFile, r: &OptimizeReport) -> Result<()> {
    let mut header = vec!["condition".to_string(), "variant".to_string()];
    header.extend(f.axes.iter().map(|a| a.parameter.clone()));
    header.extend(METRIC_COLUMNS.iter().map(|c| c.0.to_string()));
    header.extend(["feasible", "pareto"].map(String::from));
    let mut rows = Vec::new();
    for (c, ms) in r.metrics.iter().enumerate() {
        for (i, m) in ms.iter().enumerate() {
            let mut row = vec![c as f64, i as f64];
            row.extend(f.parameters(i));
            row.extend(METRIC_COLUMNS.iter().map(|q| (q.1)(m)));
            row.push(if r.feasible[c][i] { 1.0 } else { 0.0 });
            row.push(if r.fronts[c].contains(&i) { 1.0 } else { 0.0 });
            rows.push(row);
        }
    }
    d.csv("metrics.csv", &header, rows)?;
    let mut shape = vec![r.conditions.len()];
    shape.extend(super::grid::shape(f));
    for (name, value) in METRIC_COLUMNS {
        let data: Vec<f64> = r
            .metrics
            .iter()
            .flat_map(|ms| ms.iter().map(value))
            .collect();
        d.npy(&format!("{name}.npy"), &shape, &data)?;
    }
    for a in &f.axes {
        d.npy(
            &format!("axis_{}.npy", a.parameter.replace('.', "_")),
            &[a.values.len()],
            &a.values,
        )?;
    }
    Ok(())
}

/// `pareto.csv`: the variants of each condition's front (and of the combined front, as front
/// -1, with several conditions) with their objectives.
fn write_pareto_csv(
    d: &mut StudyDir,
    f: &SweepFile,
    r: &OptimizeReport,
    combined_points: &[(f64, f64)],
    obj: Objective,
) -> Result<()> {
    let mut ph = vec!["front".to_string(), "variant".to_string()];
    ph.extend(f.axes.iter().map(|a| a.parameter.clone()));
    ph.extend(["comfort", "road_holding"].map(String::from));
    let row = |front: f64, i: usize, (x, y): (f64, f64)| {
        let mut row = vec![front, i as f64];
        row.extend(f.parameters(i));
        row.extend([x, y]);
        row
    };
    let mut prows = Vec::new();
    for (c, front) in r.fronts.iter().enumerate() {
        for &i in front {
            prows.push(row(c as f64, i, obj(&r.metrics[c][i])));
        }
    }
    if r.conditions.len() > 1 {
        for &i in &r.combined_front {
            prows.push(row(-1.0, i, combined_points[i]));
        }
    }
    d.csv("pareto.csv", &ph, prows)
}

/// Per condition: its feasible variants, front size and the best variant of each objective.
fn conditions_table(
    f: &SweepFile,
    r: &OptimizeReport,
    obj: Objective,
    names: &ObjectiveNames,
) -> Table {
    let mut ct = Table::new(
        "Conditions, Pareto fronts and extreme variants",
        &[
            "condition",
            "variants",
            "feasible",
            "front size",
            "best comfort: variant",
            names.comfort,
            "best road holding: variant",
            names.holding,
        ],
    );
    for (c, cond) in r.conditions.iter().enumerate() {
        let pts: Vec<(f64, f64)> = r.metrics[c].iter().map(obj).collect();
        let front = &r.fronts[c];
        let (bc, bh) = match (front.first(), front.last()) {
            (Some(&a), Some(&b)) => (a, b),
            _ => (usize::MAX, usize::MAX),
        };
        let get = |i: usize, q: usize| {
            if i == usize::MAX {
                "-".to_string()
            } else if q == 0 {
                fmt(pts[i].0)
            } else {
                fmt(pts[i].1)
            }
        };
        ct.row(vec![
            cond.label.clone(),
            r.variants.to_string(),
            r.feasible[c].iter().filter(|&&x| x).count().to_string(),
            front.len().to_string(),
            describe(f, bc),
            get(bc, 0),
            describe(f, bh),
            get(bh, 1),
        ]);
    }
    ct
}

/// The front shown (combined over conditions, else the one condition's), at most about 40
/// of its variants, with the first condition's metrics.
fn front_table(f: &SweepFile, r: &OptimizeReport) -> Table {
    let front_show = if r.conditions.len() > 1 {
        &r.combined_front
    } else {
        &r.fronts[0]
    };
    let mut hdr: Vec<&str> = vec!["variant"];
    hdr.extend(f.axes.iter().map(|a| a.parameter.as_str()));
    hdr.extend([
        "a_rms [m/s^2]",
        "a_w [m/s^2]",
        "dF_rms / W",
        "EU [%]",
        "peak deflection [mm]",
        "bump stop [s]",
    ]);
    let mut ft = Table::new(
        format!(
            "Pareto front ({}; metrics of {})",
            if r.conditions.len() > 1 {
                "combined over conditions"
            } else {
                "the condition"
            },
            r.conditions[0].label
        ),
        &hdr,
    );
    let step = (front_show.len() / 40).max(1);
    for &i in front_show.iter().step_by(step) {
        let m = &r.metrics[0][i];
        let mut row = vec![i.to_string()];
        row.extend(f.parameters(i).iter().map(|&v| fmt(v)));
        row.extend([
            fmt(m.a_rms),
            fmt(m.a_w),
            fmt(m.tire_load_ratio),
            fmt(m.eu_percent),
            fmt(1000.0 * m.deflection_peak),
            fmt(m.bump_stop_time),
        ]);
        ft.row(row);
    }
    ft
}

/// The feasible variants `keep` at `points`, the front (`highlight`, positions in `keep`) of
/// `front_len` variants connected.
fn front_scatter(
    title: String,
    (x_label, y_label): (String, String),
    points: &[(f64, f64)],
    keep: &[usize],
    highlight: Vec<usize>,
    front_len: usize,
) -> ScatterPlot {
    ScatterPlot {
        title,
        x_label,
        y_label,
        x: keep.iter().map(|&i| points[i].0).collect(),
        y: keep.iter().map(|&i| points[i].1).collect(),
        label: format!("{} feasible variants", keep.len()),
        highlight,
        highlight_label: format!("Pareto front ({front_len})"),
        connect_highlight: true,
        log_x: false,
        log_y: false,
    }
}

/// `pareto_<c>`: comfort against road holding of each condition's feasible variants.
fn plot_fronts(
    d: &mut StudyDir,
    r: &OptimizeReport,
    obj: Objective,
    names: &ObjectiveNames,
) -> Result<()> {
    for (c, cond) in r.conditions.iter().enumerate() {
        let pts: Vec<(f64, f64)> = r.metrics[c].iter().map(obj).collect();
        let keep: Vec<usize> = (0..pts.len()).filter(|&i| r.feasible[c][i]).collect();
        let pos = |i: usize| keep.iter().position(|&k| k == i);
        let highlight: Vec<usize> = r.fronts[c].iter().filter_map(|&i| pos(i)).collect();
        if keep.is_empty() {
            continue;
        }
        let p = front_scatter(
            format!("Comfort against road holding: {}", cond.label),
            (
                format!("Comfort: {}", names.comfort),
                format!("Road holding: {}", names.holding),
            ),
            &pts,
            &keep,
            highlight,
            r.fronts[c].len(),
        );
        d.plot(&format!("pareto_{c}"), |out| plot::scatter(out, &p))?;
    }
    Ok(())
}

/// `pareto_combined`: the combined objectives of the variants feasible under every condition,
/// with several conditions.
fn plot_combined_front(
    d: &mut StudyDir,
    r: &OptimizeReport,
    combined_points: &[(f64, f64)],
) -> Result<()> {
    if r.conditions.len() <= 1 {
        return Ok(());
    }
    let keep: Vec<usize> = (0..r.variants)
        .filter(|&i| r.feasible.iter().all(|fe| fe[i]))
        .collect();
    let highlight: Vec<usize> = r
        .combined_front
        .iter()
        .filter_map(|&i| keep.iter().position(|&k| k == i))
        .collect();
    if keep.is_empty() {
        return Ok(());
    }
    let p = front_scatter(
        "Comfort against road holding, all conditions".into(),
        (
            "Comfort / median (mean over conditions)".into(),
            "Road holding / median (mean over conditions)".into(),
        ),
        combined_points,
        &keep,
        highlight,
        r.combined_front.len(),
    );
    d.plot("pareto_combined", |out| plot::scatter(out, &p))
}

/// Maps over a two-axis damper grid (first condition): comfort, tire load, deflection.
fn plot_maps(
    d: &mut StudyDir,
    f: &SweepFile,
    r: &OptimizeReport,
    obj: Objective,
    names: &ObjectiveNames,
) -> Result<()> {
    let Some(axes) = super::grid::map_axes(f) else {
        return Ok(());
    };
    type Map<'a> = (&'a str, &'a str, Box<dyn Fn(&Metrics) -> f64 + 'a>);
    let maps: [Map; 3] = [
        (
            "map_comfort",
            names.comfort,
            Box::new(|m: &Metrics| obj(m).0),
        ),
        (
            "map_tire_load",
            "RMS dynamic tire load / static load [1]",
            Box::new(|m: &Metrics| m.tire_load_ratio),
        ),
        (
            "map_deflection",
            "Peak suspension deflection [m]",
            Box::new(|m: &Metrics| m.deflection_peak),
        ),
    ];
    for (stem, label, g) in maps {
        let z: Vec<f64> = r.metrics[0].iter().map(&g).collect();
        let map = super::grid::heatmap(
            format!("{label}: {}", r.conditions[0].label),
            axes,
            z,
            label.to_string(),
            vec![],
        );
        d.plot(stem, |out| plot::heatmap(out, &map))?;
    }
    Ok(())
}

/// `optimize.json` and the manifest's summary.
fn summary_json(o: &OptimizeOptions, r: &OptimizeReport) -> serde_json::Value {
    json!({
        "variants_per_condition": r.variants,
        "conditions": r.conditions.iter().map(|c| c.label.clone()).collect::<Vec<_>>(),
        "comfort": if o.weighting { "a_w: ISO 2631-1 Wk-weighted RMS sprung acceleration from the Welch PSD (m/s^2)" } else { "RMS sprung acceleration (m/s^2)" },
        "road_holding": match o.road_holding { RoadHolding::Rms => "RMS dynamic tire load / static wheel load", RoadHolding::Eusama => "EUSAMA index (maximised)" },
        "constraints": {"max_deflection_m": o.max_deflection, "max_bump_stop_fraction": o.max_bump_stop},
        "front_sizes": r.fronts.iter().map(|f| f.len()).collect::<Vec<_>>(),
        "combined_front_size": r.combined_front.len(),
        "feasible": r.feasible.iter().map(|f| f.iter().filter(|&&x| x).count()).collect::<Vec<_>>(),
        "eusama": o.eusama,
        "variant_steps": r.variant_steps,
        "seconds": r.seconds,
    })
}

/// A variant and its axis values (`3 (c_low = 1500, c_high = 800)`); `-` for none
/// (`usize::MAX`).
fn describe(f: &SweepFile, i: usize) -> String {
    if i == usize::MAX {
        return "-".into();
    }
    let p: Vec<String> = f
        .axes
        .iter()
        .zip(f.parameters(i))
        .map(|(a, v)| {
            format!(
                "{} = {}",
                a.parameter.rsplit('.').next().unwrap_or(""),
                fmt(v)
            )
        })
        .collect();
    format!("{i} ({})", p.join(", "))
}
