//! Sweep files: parsing, checking, axes and the variants they expand to.
//!
//! A variant is the base file with each axis parameter set to one of its values; the sections
//! the axes touch are re-read through the same typed, validated path for every variant, so any
//! numeric key of the file (dotted, e.g. `damper.c_low`, `excitation.amplitude`) can be an axis.
//! Each distinct car is solved (static equilibrium, time-step check) once ([`cars`]).

pub mod axis;
pub mod budget;
pub mod build;
pub mod cars;
mod excitation_plan;
pub mod locate;
pub mod spec;
pub mod table_files;
pub mod tables;
pub mod timestep;
pub mod units;

pub use axis::Axis;
pub use build::Plan;
pub use spec::SweepSpec;

use crate::error::{Error, Result};
use std::path::Path;

/// The embedded default sweep: `frfsweep run` with no file runs it.
pub const DEFAULT_SWEEP: &str = include_str!("../../sweeps/default.toml");

/// A sweep file's name and text, for error messages with lines.
#[derive(Debug, Clone)]
pub struct Source {
    /// File name as given (or `<built-in default>`).
    pub name: String,
    /// Full text.
    pub text: String,
}

impl Source {
    /// An invalid-parameter error for the dotted `field`, with its line when present.
    pub fn invalid(&self, field: &str, reason: impl Into<String>) -> Error {
        Error::InvalidParameter {
            file: self.name.clone(),
            line: locate::line_of(&self.text, field),
            field: field.to_string(),
            reason: reason.into(),
        }
    }
}

/// A loaded, checked sweep file.
#[derive(Debug, Clone)]
pub struct SweepFile {
    /// Where it came from.
    pub source: Source,
    /// The file as a TOML table (axes are applied to copies of it).
    pub table: toml::Table,
    /// The base spec (no axis applied).
    pub spec: SweepSpec,
    /// Resolved axes.
    pub axes: Vec<Axis>,
    /// The variants' cars, solved once each.
    pub cars: cars::CarCache,
    /// Measured tables read from files ([`table_files`]): their lists are in `table` and
    /// `spec`, their hashes in [`SweepFile::spec_hash`].
    pub table_files: Vec<table_files::TableFile>,
}

impl SweepFile {
    /// Reads and checks a sweep file.
    pub fn load(path: &Path) -> Result<Self> {
        let text = std::fs::read_to_string(path).map_err(|e| Error::io(path, e))?;
        let base = path.parent().unwrap_or(Path::new(""));
        Self::parse_in(&path.display().to_string(), &text, base)
    }

    /// The embedded default.
    pub fn builtin_default() -> Result<Self> {
        Self::parse("<built-in default>", DEFAULT_SWEEP)
    }

    /// Parses and checks sweep-file text; `name` appears in messages. Table files
    /// ([`table_files`]) are read relative to the working directory.
    pub fn parse(name: &str, text: &str) -> Result<Self> {
        Self::parse_in(name, text, Path::new(""))
    }

    /// [`SweepFile::parse`], table files read relative to `base`.
    pub fn parse_in(name: &str, text: &str, base: &Path) -> Result<Self> {
        let source = Source {
            name: name.to_string(),
            text: text.to_string(),
        };
        let syntax = |e: toml::de::Error| Error::SpecSyntax {
            file: name.to_string(),
            message: e.to_string().trim_end().to_string(),
        };
        let mut table: toml::Table = toml::from_str(text).map_err(syntax)?;
        let (spec, table_files): (SweepSpec, _) = if table_files::has_references(&table) {
            let files = table_files::resolve(&mut table, &source, base)?;
            let spec = toml::Value::Table(table.clone())
                .try_into()
                .map_err(syntax)?;
            (spec, files)
        } else {
            (toml::from_str(text).map_err(syntax)?, vec![])
        };
        tables::check(&table, &spec, &source)?;
        let mut spec = spec;
        build::add_realization_axis(&mut spec, &source)?;
        let axes = axis::resolve(&spec.axis, &source)?;
        let variants = budget::checked_variants(&axes, &source)?;
        build::check_file(&spec, &source, variants)?;
        let file = Self {
            source,
            table,
            spec,
            axes,
            cars: Default::default(),
            table_files,
        };
        for a in &file.axes {
            file.check_axis_parameter(a)?;
        }
        // The first and last variants must build (catches most axis-induced problems early).
        file.plan(0)?;
        if file.len() > 1 {
            file.plan(file.len() - 1)?;
        }
        Ok(file)
    }

    /// FNV-1a hash (hex) identifying what a run of this file computes: of its text alone, or,
    /// when it reads table files, of its text and each file's field and hash (a resumed run
    /// refuses a changed table).
    pub fn spec_hash(&self) -> String {
        let mut text = self.source.text.clone();
        for t in &self.table_files {
            text.push_str(&format!("\n\0table {} {} {}", t.field, t.file, t.hash));
        }
        crate::run::writer::spec_hash(&text)
    }

    /// Number of variants.
    pub fn len(&self) -> usize {
        axis::count(&self.axes)
    }

    /// True if there are no variants (never: a file without axes has one).
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// A short label of variant `index`: its axis values (`amplitude = 0.01, frequency = 2`),
    /// or `single` when the file has no axes.
    pub fn label(&self, index: usize, single: &str) -> String {
        if self.axes.is_empty() {
            return single.to_string();
        }
        self.axes
            .iter()
            .zip(self.parameters(index))
            .map(|(a, v)| {
                format!(
                    "{} = {}",
                    a.parameter.rsplit('.').next().unwrap_or(""),
                    crate::output::table::short_number(v)
                )
            })
            .collect::<Vec<_>>()
            .join(", ")
    }

    /// True when every axis has its own dimension (no sampled axes): the results form a grid.
    pub fn is_grid(&self) -> bool {
        self.axes.iter().all(|a| a.kind == "grid")
    }

    /// Grid shape (empty for a single variant).
    pub fn shape(&self) -> Vec<usize> {
        axis::shape(&self.axes)
    }

    /// Axis values of variant `index`.
    pub fn parameters(&self, index: usize) -> Vec<f64> {
        let c = axis::coordinates(&self.axes, index);
        self.axes.iter().map(|a| a.values[c[a.dim]]).collect()
    }

    fn check_axis_parameter(&self, a: &Axis) -> Result<()> {
        let i = a.source;
        let field = format!("axis[{i}].parameter");
        let p = &a.parameter;
        if p.starts_with("axis") || p.starts_with("outputs") || p == "name" || p == "output" {
            return Err(self
                .source
                .invalid(&field, format!("\"{p}\" cannot be swept")));
        }
        // A value the file gives for a swept key is replaced by the axis, but it must still be
        // a number (a NaN there is a mistake even if no variant reads it).
        if let Ok((t, last)) = parent_table(&mut self.table.clone(), p) {
            if let Some(v) = t.get(last).and_then(toml::Value::as_float) {
                if !v.is_finite() {
                    return Err(self.source.invalid(
                        p,
                        format!("must be a finite number (got {v}; axis[{i}] sweeps it, but the file's value must still be valid)"),
                    ));
                }
            }
        }
        let mut t = self.table.clone();
        // 1 fits every numeric key, whole-number ones included: this tests the key exists
        set_dotted(&mut t, p, 1.0).map_err(|why| self.source.invalid(&field, why))?;
        toml::Value::Table(t).try_into::<SweepSpec>().map_err(|e| {
            self.source.invalid(
                &field,
                format!(
                    "unknown parameter \"{p}\": setting it gives `{}`",
                    e.message()
                ),
            )
        })?;
        // The values a whole-number key cannot take (a fraction, a negative number) fail only
        // where they are set: try the first of each here, so the error names the axis and line.
        let odd = [
            Some(0),
            a.values.iter().position(|v| v.fract() != 0.0),
            a.values.iter().position(|&v| v < 0.0),
            Some(a.values.len() - 1),
        ];
        for j in odd.into_iter().flatten() {
            if let Err(e) = self.with_value(p, a.values[j]) {
                return Err(self.source.invalid(
                    &self.values_field(a),
                    format!("\"{p}\" = {} (value {j}) does not fit: `{e}`", a.values[j]),
                ));
            }
        }
        Ok(())
    }

    /// The spec with the dotted `p` set to `v` (only that).
    fn with_value(&self, p: &str, v: f64) -> std::result::Result<SweepSpec, String> {
        let mut t = self.table.clone();
        set_dotted(&mut t, p, v)?;
        toml::Value::Table(t)
            .try_into::<SweepSpec>()
            .map_err(|e| e.message().to_string())
    }

    /// `axis[i].values`, `.range`, `.log_range` or `.samples`: where axis `a` has its values.
    fn values_field(&self, a: &Axis) -> String {
        let s = &self.spec.axis[a.source];
        let key = if s.range.is_some() {
            "range"
        } else if s.log_range.is_some() {
            "log_range"
        } else if s.samples.is_some() {
            "samples"
        } else {
            "values"
        };
        format!("axis[{}].{key}", a.source)
    }

    /// The spec of variant `index` (axes applied).
    pub fn variant_spec(&self, index: usize) -> Result<SweepSpec> {
        if self.axes.is_empty() {
            return Ok(self.spec.clone());
        }
        // Only the sections the axes touch are read again, into a copy of the base spec.
        let mut sections = toml::Table::new();
        for a in &self.axes {
            let key = a.parameter.split(['.', '[']).next().unwrap_or_default();
            if let (false, Some(v)) = (sections.contains_key(key), self.table.get(key)) {
                sections.insert(key.to_string(), v.clone());
            }
        }
        self.set_axes(&mut sections, index)?;
        let mut spec = self.spec.clone();
        for (key, v) in sections {
            let replaced = spec
                .replace_section(&key, v)
                .map_err(|e| self.variant_error(index, e))?;
            if !replaced {
                return self.variant_spec_whole(index);
            }
        }
        Ok(spec)
    }

    /// [`SweepFile::variant_spec`] through the whole file: an axis outside every section.
    fn variant_spec_whole(&self, index: usize) -> Result<SweepSpec> {
        let mut t = self.table.clone();
        self.set_axes(&mut t, index)?;
        toml::Value::Table(t)
            .try_into::<SweepSpec>()
            .map_err(|e| self.variant_error(index, e))
    }

    /// A variant's values that do not deserialize: the axis whose value alone fails is named,
    /// with its line.
    fn variant_error(&self, index: usize, e: toml::de::Error) -> Error {
        let values = self.parameters(index);
        for (a, &v) in self.axes.iter().zip(&values) {
            if let Err(why) = self.with_value(&a.parameter, v) {
                return self.source.invalid(
                    &self.values_field(a),
                    format!(
                        "\"{}\" = {v} does not fit: `{why}`{}",
                        a.parameter,
                        self.variant_note(index)
                    ),
                );
            }
        }
        let field = self
            .axes
            .first()
            .map(|a| format!("axis[{}]", a.source))
            .unwrap_or_else(|| "axis".into());
        self.source.invalid(
            &field,
            format!(
                "the axes' values together do not fit: `{}`{}",
                e.message(),
                self.variant_note(index)
            ),
        )
    }

    /// Sets every axis parameter of `t` to its value in variant `index`.
    fn set_axes(&self, t: &mut toml::Table, index: usize) -> Result<()> {
        for (a, v) in self.axes.iter().zip(self.parameters(index)) {
            set_dotted(t, &a.parameter, v).map_err(|why| {
                self.source
                    .invalid(&format!("axis[{}].parameter", a.source), why)
            })?;
        }
        Ok(())
    }

    /// The checked run plan of variant `index`, time step included.
    pub fn plan(&self, index: usize) -> Result<Plan> {
        let spec = self.variant_spec(index)?;
        let plan =
            build::plan(&spec, &self.source, &self.cars).map_err(|e| self.in_variant(index, e))?;
        let st = plan.solved.stiffest;
        if plan.dt > st.dt_limit {
            return Err(Error::UnstableTimeStep {
                file: self.source.name.clone(),
                line: locate::line_of(&self.source.text, "integration.dt"),
                dt: plan.dt,
                lambda: st.lambda,
                limit: st.dt_limit,
                margin: timestep::RK4_MARGIN,
                what: format!(
                    "spring {:.3e} N/m with every stop engaged, damper slope {:.0} N s/m{}",
                    st.spring_stiffness,
                    st.damper_slope,
                    self.variant_note(index)
                ),
            });
        }
        Ok(plan)
    }

    fn variant_note(&self, index: usize) -> String {
        if self.axes.is_empty() {
            return String::new();
        }
        let p: Vec<String> = self
            .axes
            .iter()
            .zip(self.parameters(index))
            .map(|(a, v)| format!("{} = {v}", a.parameter))
            .collect();
        format!(", variant {index}: {}", p.join(", "))
    }

    fn in_variant(&self, index: usize, e: Error) -> Error {
        match e {
            Error::InvalidParameter {
                file,
                line,
                field,
                reason,
            } if !self.axes.is_empty() => Error::InvalidParameter {
                file,
                line,
                field,
                reason: format!("{reason}{}", self.variant_note(index)),
            },
            e => e,
        }
    }
}

/// Keys whose values are whole numbers in the format.
pub const INTEGER_KEYS: [&str; 10] = [
    "harmonics",
    "periods",
    "transient_periods",
    "realizations",
    "realization",
    "seed",
    "road_harmonics",
    "bins",
    "segment_length",
    "nfft",
];

/// The table that holds the last key of the dotted `path`, created where missing, and that key.
pub fn parent_table<'t, 'p>(
    t: &'t mut toml::Table,
    path: &'p str,
) -> std::result::Result<(&'t mut toml::Table, &'p str), String> {
    let mut parts: Vec<&str> = path.split('.').collect();
    let last = parts
        .pop()
        .filter(|s| !s.is_empty())
        .ok_or_else(|| format!("\"{path}\": empty key"))?;
    let mut cur = t;
    for p in parts {
        let entry = cur
            .entry(p.to_string())
            .or_insert_with(|| toml::Value::Table(toml::Table::new()));
        cur = match entry {
            toml::Value::Table(t) => t,
            _ => return Err(format!("\"{path}\": `{p}` is not a table")),
        };
    }
    Ok((cur, last))
}

/// Sets the dotted key `path` of `t` to `v` (an integer where the file has an integer there and
/// `v` is whole), creating missing tables.
pub fn set_dotted(t: &mut toml::Table, path: &str, v: f64) -> std::result::Result<(), String> {
    let (cur, last) = parent_table(t, path)?;
    let new = match cur.get(last) {
        Some(toml::Value::Integer(_)) if v.fract() == 0.0 => toml::Value::Integer(v as i64),
        None if v.fract() == 0.0 && INTEGER_KEYS.contains(&last) => toml::Value::Integer(v as i64),
        Some(toml::Value::Integer(_)) | Some(toml::Value::Float(_)) | None => toml::Value::Float(v),
        Some(other) => {
            return Err(format!(
                "\"{path}\" is a {} in the file, not a number",
                other.type_str()
            ))
        }
    };
    cur.insert(last.to_string(), new);
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::sync::Arc;

    /// The nonlinear bench map on a small grid with extra axes (`extra`: TOML of `[[axis]]`
    /// tables), the amplitude and frequency axes first.
    fn small_map(extra: &str) -> SweepFile {
        let text = std::fs::read_to_string("sweeps/bench-nonlinear-map.toml")
            .unwrap()
            .replace("steps = 32 }", "steps = 2 }")
            .replace("steps = 128 }", "steps = 3 }")
            .replace("[outputs]", &format!("{extra}\n[outputs]"));
        SweepFile::parse("small", &text).unwrap()
    }

    #[test]
    fn sections_read_again_give_the_whole_file_spec() {
        let f = small_map(
            "[[axis]]\nparameter = \"vehicle.sprung_mass\"\nvalues = [280.0, 320.0]\n\n\
             [[axis]]\nparameter = \"spring.bump_stop.gap\"\nvalues = [0.15, 0.17]\n\n\
             [[axis]]\nparameter = \"damper.friction.force\"\nvalues = [20.0, 60.0]\n\n\
             [[axis]]\nparameter = \"tire.stiffness\"\nvalues = [180000.0, 220000.0]\n\n\
             [[axis]]\nparameter = \"integration.output_rate\"\nvalues = [1000.0, 2000.0]\n",
        );
        assert_eq!(f.len(), 2 * 3 * 32);
        for i in 0..f.len() {
            let spec = f.variant_spec(i).unwrap();
            assert_eq!(spec, f.variant_spec_whole(i).unwrap(), "variant {i}");
        }
        // and they carry the axis values
        let p = f.parameters(f.len() - 1);
        let spec = f.variant_spec(f.len() - 1).unwrap();
        assert_eq!(spec.excitation.frequency, Some(p[1]));
        assert_eq!(spec.vehicle.sprung_mass, p[2]);
        assert_eq!(spec.tire.stiffness, p[5]);
        assert_eq!(spec.integration.output_rate, Some(p[6]));
    }

    #[test]
    fn each_distinct_car_is_solved_once() {
        // a map over the excitation: one car for all six variants
        let f = small_map("");
        let plans: Vec<Plan> = (0..f.len()).map(|i| f.plan(i).unwrap()).collect();
        assert_eq!(f.cars.len(), 1);
        assert!(plans
            .iter()
            .all(|p| Arc::ptr_eq(&p.solved, &plans[0].solved)));
        // a sweep over the sprung mass: one solution per mass, each the car's own
        let f = small_map(
            "[[axis]]\nparameter = \"vehicle.sprung_mass\"\nvalues = [250.0, 300.0, 350.0]\n",
        );
        let plans: Vec<Plan> = (0..f.len()).map(|i| f.plan(i).unwrap()).collect();
        assert_eq!(f.cars.len(), 3);
        for p in &plans {
            assert_eq!(p.solved.system, p.car.system().unwrap());
            let lin = timestep::stiffest(&p.car, &p.car.system().unwrap());
            assert_eq!(p.solved.stiffest, lin);
        }
        let masses: Vec<f64> = plans
            .iter()
            .map(|p| p.solved.system.inv_sprung_mass)
            .collect();
        assert!(masses[0] != masses[masses.len() - 1]);
    }
}
