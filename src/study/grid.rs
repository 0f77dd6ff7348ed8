//! The variant grid as the study writers show it: array shapes, the two axes of a heat map and
//! axis values in the units figures use.

use crate::plot::{HeatMap, Outline};
use crate::sweep::{Axis, SweepFile};

/// The shape of a per-variant array of `file`: its grid's, `[1]` without axes.
pub fn shape(file: &SweepFile) -> Vec<usize> {
    if file.axes.is_empty() {
        vec![1]
    } else {
        file.shape()
    }
}

/// The two axes of a two-axis grid whose values both increase: the heat map's y (first) and
/// x (second) axis; `None` for any other file.
pub fn map_axes(file: &SweepFile) -> Option<(&Axis, &Axis)> {
    let increasing = |v: &[f64]| v.windows(2).all(|w| w[1] > w[0]);
    (file.is_grid() && file.axes.len() == 2 && file.axes.iter().all(|a| increasing(&a.values)))
        .then(|| (&file.axes[0], &file.axes[1]))
}

/// The values of an axis on `parameter` in the unit its figures show (mm for m, ...).
pub fn shown(parameter: &str, values: &[f64]) -> Vec<f64> {
    let s = crate::run::names::quantity(parameter).scale;
    values.iter().map(|x| x * s).collect()
}

/// A heat map of `z` (one value per variant, row-major: variant `i0 * n1 + i1` is
/// `z[iy * nx + ix]`) over the axes `(a0, a1)` of [`map_axes`], linear scales.
pub fn heatmap(
    title: String,
    (a0, a1): (&Axis, &Axis),
    z: Vec<f64>,
    z_label: String,
    outlines: Vec<Outline>,
) -> HeatMap {
    HeatMap {
        title,
        x: shown(&a1.parameter, &a1.values),
        y: shown(&a0.parameter, &a0.values),
        z,
        x_label: crate::run::names::axis_label(&a1.parameter),
        y_label: crate::run::names::axis_label(&a0.parameter),
        z_label,
        log_x: false,
        log_y: false,
        log_z: false,
        outlines,
    }
}
