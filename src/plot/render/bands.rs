//! Horizontal bands of a line plot's y axis: rating classes (EUSAMA's good, acceptable and
//! poor) shaded across the plot, their boundaries drawn as thin lines, each band labelled in the
//! legend.

use plotters::prelude::*;

use super::axis::Axis;
use super::{Chart, DrawError, Theme};
use crate::plot::YBand;

/// The finite band edges, which the y axis should cover so that every boundary shows.
pub(crate) fn edges(bands: &[YBand]) -> impl Iterator<Item = f64> + '_ {
    bands
        .iter()
        .flat_map(|b| [b.from, b.to])
        .filter(|v| v.is_finite())
}

/// Shades each band over the x axis's span (clipped to the y axis) and draws its finite edges
/// as thin grey lines; each band gets a legend entry (a shaded square). Drawn before the curves.
pub(crate) fn draw<'a, DB: DrawingBackend + 'a>(
    chart: &mut Chart<'a, DB>,
    bands: &[YBand],
    x: &Axis,
    y: &Axis,
    theme: &Theme,
) -> Result<(), DrawError> {
    let (x0, x1) = x.bounds();
    let (y0, y1) = y.bounds();
    for b in bands {
        let lo = b.from.max(y0);
        let hi = b.to.min(y1);
        if lo.is_nan() || hi.is_nan() || lo >= hi {
            continue;
        }
        let fill = RGBColor(b.rgb.0, b.rgb.1, b.rgb.2).mix(0.18).filled();
        let size = (theme.line as i32 * 4).max(6);
        chart
            .draw_series(std::iter::once(Rectangle::new([(x0, lo), (x1, hi)], fill)))?
            .label(b.label.clone())
            .legend(move |(px, py)| {
                Rectangle::new([(px, py - size / 2), (px + 2 * size, py + size / 2)], fill)
            });
    }
    let edge = ShapeStyle::from(&BLACK.mix(0.45)).stroke_width(theme.line.max(1));
    let mut drawn: Vec<f64> = Vec::new();
    for v in edges(bands) {
        if v > y0 && v < y1 && !drawn.contains(&v) {
            drawn.push(v);
            chart.draw_series(std::iter::once(PathElement::new(
                vec![(x0, v), (x1, v)],
                edge,
            )))?;
        }
    }
    Ok(())
}
