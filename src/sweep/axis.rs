//! Sweep axes and the variant set: the cartesian product of the axes, indexed deterministically
//! (the last axis varies fastest, as in a C-ordered array of shape `[n_0, n_1, …]`).

use super::spec::AxisSpec;
use super::Source;
use crate::error::Result;
use serde::Serialize;

/// One resolved axis.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Axis {
    /// Dotted parameter it sets.
    pub parameter: String,
    /// Its values.
    pub values: Vec<f64>,
}

/// Resolves the `[[axis]]` entries, checking each.
pub fn resolve(axes: &[AxisSpec], src: &Source) -> Result<Vec<Axis>> {
    let mut out: Vec<Axis> = Vec::new();
    for (i, a) in axes.iter().enumerate() {
        let field = |f: &str| format!("axis[{i}].{f}");
        if out.iter().any(|o| o.parameter == a.parameter) {
            return Err(src.invalid(
                &field("parameter"),
                format!("\"{}\" is swept twice", a.parameter),
            ));
        }
        let given = [a.range.is_some(), a.log_range.is_some(), a.values.is_some()]
            .iter()
            .filter(|&&b| b)
            .count();
        if given != 1 {
            return Err(src.invalid(
                &field("parameter"),
                format!(
                    "axis \"{}\" needs exactly one of range, log_range, values (has {given})",
                    a.parameter
                ),
            ));
        }
        let values = if let Some(r) = &a.range {
            check_range(r, &field("range"), src, false)?;
            linspace(r.from, r.to, r.steps)
        } else if let Some(r) = &a.log_range {
            check_range(r, &field("log_range"), src, true)?;
            let mut v: Vec<f64> = linspace(r.from.ln(), r.to.ln(), r.steps)
                .into_iter()
                .map(f64::exp)
                .collect();
            // exp(ln(x)) is not always x: keep the ends exactly as written.
            v[0] = r.from;
            if r.steps > 1 {
                v[r.steps - 1] = r.to;
            }
            v
        } else {
            let v = a.values.clone().unwrap_or_default();
            if v.is_empty() {
                return Err(src.invalid(
                    &field("values"),
                    "is empty: an axis needs at least one value",
                ));
            }
            if let Some(j) = v.iter().position(|x| !x.is_finite()) {
                return Err(src.invalid(&field("values"), format!("value {j} is not finite")));
            }
            v
        };
        out.push(Axis {
            parameter: a.parameter.clone(),
            values,
        });
    }
    Ok(out)
}

fn check_range(r: &super::spec::RangeSpec, field: &str, src: &Source, log: bool) -> Result<()> {
    if r.steps == 0 {
        return Err(src.invalid(&format!("{field}.steps"), "is 0: the range is empty"));
    }
    if !r.from.is_finite() || !r.to.is_finite() {
        return Err(src.invalid(field, "from and to must be finite"));
    }
    if log && (r.from <= 0.0 || r.to <= 0.0) {
        return Err(src.invalid(
            field,
            format!(
                "a log range needs positive ends (from {}, to {})",
                r.from, r.to
            ),
        ));
    }
    Ok(())
}

/// `n` values from `a` to `b` inclusive (one value: `a`).
pub fn linspace(a: f64, b: f64, n: usize) -> Vec<f64> {
    if n == 1 {
        return vec![a];
    }
    (0..n)
        .map(|i| {
            if i == n - 1 {
                b
            } else {
                a + (b - a) * i as f64 / (n - 1) as f64
            }
        })
        .collect()
}

/// Shape of the variant grid.
pub fn shape(axes: &[Axis]) -> Vec<usize> {
    axes.iter().map(|a| a.values.len()).collect()
}

/// Number of variants (1 with no axes).
pub fn count(axes: &[Axis]) -> usize {
    axes.iter().map(|a| a.values.len()).product()
}

/// Grid coordinates of variant `index` (last axis fastest).
pub fn coordinates(axes: &[Axis], mut index: usize) -> Vec<usize> {
    let mut c = vec![0; axes.len()];
    for (k, a) in axes.iter().enumerate().rev() {
        c[k] = index % a.values.len();
        index /= a.values.len();
    }
    c
}

/// Variant index of grid coordinates (inverse of [`coordinates`]).
pub fn index_of(axes: &[Axis], coords: &[usize]) -> usize {
    axes.iter()
        .zip(coords)
        .fold(0, |acc, (a, &c)| acc * a.values.len() + c)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn index_and_coordinates_are_inverse() {
        let axes = vec![
            Axis {
                parameter: "a".into(),
                values: vec![1.0, 2.0, 3.0],
            },
            Axis {
                parameter: "b".into(),
                values: vec![1.0, 2.0],
            },
        ];
        assert_eq!(count(&axes), 6);
        for i in 0..6 {
            assert_eq!(index_of(&axes, &coordinates(&axes, i)), i);
        }
        assert_eq!(coordinates(&axes, 3), vec![1, 1]);
        let l = linspace(1f64.ln(), 100f64.ln(), 3);
        assert!((l[1].exp() - 10.0).abs() < 1e-12);
    }
}
