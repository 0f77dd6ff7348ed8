//! Sweep axes and the variant set: the cartesian product of the grid axes (and of one joint
//! set of sampled axes), indexed deterministically: the last dimension varies fastest, as in a
//! C-ordered array of shape `[n_0, n_1, …]`.
//!
//! Grid axes (`range`, `log_range`, `values`) each own a dimension. Sampled axes (`samples`:
//! random or Latin hypercube) are drawn **jointly**: they share one dimension of `count`
//! samples, placed after the grid dimensions, so sample `j` sets every sampled parameter to its
//! `j`-th value.

use super::budget::MAX_AXIS_VALUES;
use super::spec::AxisSpec;
use super::Source;
use crate::error::Result;
use serde::Serialize;

/// One resolved axis.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Axis {
    /// Dotted parameter it sets.
    pub parameter: String,
    /// Its values (for a sampled axis: one per sample).
    pub values: Vec<f64>,
    /// The grid dimension it indexes.
    pub dim: usize,
    /// `"grid"`, `"random"` or `"latin-hypercube"`.
    pub kind: String,
    /// Its position among the file's `[[axis]]` tables (for messages: `axis[i]`).
    #[serde(skip)]
    pub source: usize,
}

/// Resolves the `[[axis]]` entries, checking each.
pub fn resolve(axes: &[AxisSpec], src: &Source) -> Result<Vec<Axis>> {
    let mut out: Vec<Axis> = Vec::new();
    let mut sampled: Vec<(usize, String, super::spec::SamplesSpec)> = Vec::new();
    // The grid's size so far, checked before each axis's values are materialised.
    let mut variants: u64 = 1;
    let mut grow = |i: usize, n: usize, what: &str| -> Result<()> {
        variants = variants
            .checked_mul(n as u64)
            .filter(|&v| v <= usize::MAX as u64)
            .ok_or_else(|| {
                src.invalid(
                    &format!("axis[{i}].{what}"),
                    format!(
                        "the grid's size overflows: {variants} variants of the axes before it times {n} is beyond 2^64"
                    ),
                )
            })?;
        Ok(())
    };
    for (i, a) in axes.iter().enumerate() {
        let field = |f: &str| format!("axis[{i}].{f}");
        if out.iter().any(|o| o.parameter == a.parameter) {
            return Err(src.invalid(
                &field("parameter"),
                format!("\"{}\" is swept twice", a.parameter),
            ));
        }
        let given = [
            a.range.is_some(),
            a.log_range.is_some(),
            a.values.is_some(),
            a.samples.is_some(),
        ]
        .iter()
        .filter(|&&b| b)
        .count();
        if given != 1 {
            return Err(src.invalid(
                &field("parameter"),
                format!(
                    "axis \"{}\" needs exactly one of range, log_range, values, samples (has {given})",
                    a.parameter
                ),
            ));
        }
        if let Some(sm) = &a.samples {
            check_samples(sm, &field("samples"), src)?;
            if sm.count as u64 > MAX_AXIS_VALUES {
                return Err(src.invalid(
                    &field("samples.count"),
                    format!(
                        "{} samples are more than one axis may hold ({MAX_AXIS_VALUES})",
                        sm.count
                    ),
                ));
            }
            if sampled.is_empty() {
                grow(i, sm.count, "samples.count")?;
            }
            sampled.push((i, a.parameter.clone(), *sm));
            continue;
        }
        match (&a.range, &a.log_range) {
            (Some(r), _) => {
                check_range(r, &field("range"), src, false)?;
                grow(i, r.steps, "range.steps")?;
            }
            (_, Some(r)) => {
                check_range(r, &field("log_range"), src, true)?;
                grow(i, r.steps, "log_range.steps")?;
            }
            _ => grow(i, a.values.as_ref().map_or(0, Vec::len).max(1), "values")?,
        }
        let values = grid_values(a, i, src)?;
        let dim = out.len();
        out.push(Axis {
            parameter: a.parameter.clone(),
            values,
            dim,
            kind: "grid".into(),
            source: i,
        });
    }
    let dim = out.len();
    out.extend(sampled_axes(sampled, dim, src)?);
    Ok(out)
}

/// The values of grid axis `a` (entry `i` of the file): from `range`, `log_range` (the ends
/// exactly as written) or `values`, checked finite and strictly increasing.
fn grid_values(a: &AxisSpec, i: usize, src: &Source) -> Result<Vec<f64>> {
    let field = |f: &str| format!("axis[{i}].{f}");
    let values = if let Some(r) = &a.range {
        linspace(r.from, r.to, r.steps)
    } else if let Some(r) = &a.log_range {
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
    // The arrays' axes, the maps and the Bode overlays need an ordered axis.
    let which = match (&a.range, &a.log_range) {
        (Some(_), _) => "range",
        (_, Some(_)) => "log_range",
        _ => "values",
    };
    if let Some(j) = values.windows(2).position(|w| w[1] <= w[0]) {
        return Err(src.invalid(
            &field(which),
            if which == "values" {
                format!(
                    "values must increase strictly: value {} ({}) {} value {j} ({}); write them in increasing order without repeats",
                    j + 1,
                    values[j + 1],
                    if values[j + 1] == values[j] { "repeats" } else { "is below" },
                    values[j]
                )
            } else {
                format!(
                    "from ({}) must be below to ({}) when steps > 1 (got {} steps{})",
                    values[0],
                    values[values.len() - 1],
                    values.len(),
                    if values[j + 1] == values[j] { ", repeated values" } else { "" }
                )
            },
        ));
    }
    Ok(values)
}

/// The sampled axes (entry index, parameter, samples), drawn jointly along one dimension
/// `dim`: their count, seed and method must agree.
fn sampled_axes(
    sampled: Vec<(usize, String, super::spec::SamplesSpec)>,
    dim: usize,
    src: &Source,
) -> Result<Vec<Axis>> {
    let mut out = Vec::new();
    if let Some(&(i0, _, first)) = sampled.first() {
        for &(i, _, sm) in &sampled[1..] {
            if sm.count != first.count || sm.seed != first.seed || sm.method != first.method {
                return Err(src.invalid(
                    &format!("axis[{i}].samples"),
                    format!(
                        "sampled axes are drawn jointly: count, seed and method must match axis[{i0}] (count {}, seed {}, {})",
                        first.count, first.seed, first.method.name()
                    ),
                ));
            }
        }
        let draws = draw(first.method, first.count, sampled.len(), first.seed);
        for (k, (source, parameter, sm)) in sampled.into_iter().enumerate() {
            let values = draws
                .iter()
                .map(|u| {
                    let u = u[k];
                    if sm.log {
                        (sm.from.ln() + u * (sm.to.ln() - sm.from.ln())).exp()
                    } else {
                        sm.from + u * (sm.to - sm.from)
                    }
                })
                .collect();
            out.push(Axis {
                parameter,
                values,
                dim,
                kind: sm.method.name().into(),
                source,
            });
        }
    }
    Ok(out)
}

fn check_samples(sm: &super::spec::SamplesSpec, field: &str, src: &Source) -> Result<()> {
    if sm.count == 0 {
        return Err(src.invalid(&format!("{field}.count"), "is 0: no samples"));
    }
    if !sm.from.is_finite() || !sm.to.is_finite() || sm.to <= sm.from {
        return Err(src.invalid(
            field,
            format!("needs finite from < to (got {} .. {})", sm.from, sm.to),
        ));
    }
    if sm.log && sm.from <= 0.0 {
        return Err(src.invalid(field, "log sampling needs positive ends"));
    }
    Ok(())
}

/// `count` points in the unit cube of `dims` dimensions: independent uniform draws, or a Latin
/// hypercube (each dimension split in `count` equal strata, one point per stratum, strata
/// permuted independently per dimension, jittered uniformly inside). ChaCha8 seeded by `seed`,
/// so a seed gives the same set on every machine.
pub fn draw(
    method: super::spec::SampleMethod,
    count: usize,
    dims: usize,
    seed: u64,
) -> Vec<Vec<f64>> {
    use rand_chacha::rand_core::{Rng, SeedableRng};
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(seed);
    let mut unit = move || (rng.next_u64() >> 11) as f64 * (1.0 / (1u64 << 53) as f64);
    let mut pts = vec![vec![0.0; dims]; count];
    match method {
        super::spec::SampleMethod::Random => {
            for p in pts.iter_mut() {
                for x in p.iter_mut() {
                    *x = unit();
                }
            }
        }
        super::spec::SampleMethod::LatinHypercube => {
            for d in 0..dims {
                let mut perm: Vec<usize> = (0..count).collect();
                for i in (1..count).rev() {
                    let j = ((unit() * (i + 1) as f64) as usize).min(i);
                    perm.swap(i, j);
                }
                for (i, p) in pts.iter_mut().enumerate() {
                    p[d] = (perm[i] as f64 + unit()) / count as f64;
                }
            }
        }
    }
    pts
}

fn check_range(r: &super::spec::RangeSpec, field: &str, src: &Source, log: bool) -> Result<()> {
    if r.steps == 0 {
        return Err(src.invalid(&format!("{field}.steps"), "is 0: the range is empty"));
    }
    if r.steps as u64 > MAX_AXIS_VALUES {
        return Err(src.invalid(
            &format!("{field}.steps"),
            format!(
                "{} steps are more than one axis may hold ({MAX_AXIS_VALUES})",
                r.steps
            ),
        ));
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

/// Shape of the variant grid: one size per dimension.
pub fn shape(axes: &[Axis]) -> Vec<usize> {
    let dims = axes.iter().map(|a| a.dim + 1).max().unwrap_or(0);
    (0..dims)
        .map(|d| {
            axes.iter()
                .find(|a| a.dim == d)
                .map(|a| a.values.len())
                .unwrap_or(1)
        })
        .collect()
}

/// Number of variants (1 with no axes).
pub fn count(axes: &[Axis]) -> usize {
    shape(axes).iter().product()
}

/// Grid coordinates (one per dimension) of variant `index` (last dimension fastest).
pub fn coordinates(axes: &[Axis], mut index: usize) -> Vec<usize> {
    let shape = shape(axes);
    let mut c = vec![0; shape.len()];
    for (k, &n) in shape.iter().enumerate().rev() {
        c[k] = index % n;
        index /= n;
    }
    c
}

/// Variant index of grid coordinates (inverse of [`coordinates`]).
pub fn index_of(axes: &[Axis], coords: &[usize]) -> usize {
    shape(axes)
        .iter()
        .zip(coords)
        .fold(0, |acc, (&n, &c)| acc * n + c)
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
                dim: 0,
                kind: "grid".into(),
                source: 0,
            },
            Axis {
                parameter: "b".into(),
                values: vec![1.0, 2.0],
                dim: 1,
                kind: "grid".into(),
                source: 1,
            },
        ];
        assert_eq!(count(&axes), 6);
        for i in 0..6 {
            assert_eq!(index_of(&axes, &coordinates(&axes, i)), i);
        }
        assert_eq!(coordinates(&axes, 3), vec![1, 1]);
        let l = linspace(1f64.ln(), 100f64.ln(), 3);
        let lhs = draw(super::super::spec::SampleMethod::LatinHypercube, 10, 2, 3);
        for d in 0..2 {
            // one point in each tenth of every dimension
            let mut strata: Vec<usize> = lhs.iter().map(|p| (p[d] * 10.0) as usize).collect();
            strata.sort();
            assert_eq!(strata, (0..10).collect::<Vec<_>>());
        }
        assert_eq!(
            lhs,
            draw(super::super::spec::SampleMethod::LatinHypercube, 10, 2, 3)
        );
        assert!((l[1].exp() - 10.0).abs() < 1e-12);
    }
}
