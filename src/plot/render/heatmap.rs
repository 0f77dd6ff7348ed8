//! Heat maps of a value over two axes (gain over amplitude × frequency),
//! with a viridis colour bar.

use plotters::coord::Shift;
use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, Pos, VPos};

use super::axis::{data_range, usable, Axis};
use super::{
    draw_mesh, frame, save, viridis, Chart, DrawError, Figure, HeatMap, MeshSpec, Output,
    PlotError, Theme,
};

/// Writes `map` as `<stem>.png` and `<stem>.svg` (or as `out` says) and
/// returns the files written.
pub fn heatmap(
    out: impl Into<Output>,
    map: &HeatMap,
) -> Result<Vec<std::path::PathBuf>, PlotError> {
    save(map, out)
}

/// Cell edges around strictly increasing `v`: midpoints, extrapolated ends.
fn edges(v: &[f64], log: bool, name: &str) -> Result<Vec<f64>, DrawError> {
    if v.is_empty() {
        return Err(DrawError::NoData(format!("heat map {name} axis is empty")));
    }
    if let Some(bad) = v.iter().find(|a| !usable(**a, log)) {
        return Err(DrawError::InvalidInput(format!(
            "heat map {name} axis value {bad} is not {}",
            if log {
                "finite and positive (log axis)"
            } else {
                "finite"
            }
        )));
    }
    if let Some(w) = v.windows(2).find(|w| w[1] <= w[0]) {
        return Err(DrawError::InvalidInput(format!(
            "heat map {name} axis is not strictly increasing ({} then {})",
            w[0], w[1]
        )));
    }
    let mid = |a: f64, b: f64| if log { (a * b).sqrt() } else { 0.5 * (a + b) };
    let n = v.len();
    let mut e = Vec::with_capacity(n + 1);
    if n == 1 {
        let c = v[0];
        if log {
            e.extend([c / 2f64.sqrt(), c * 2f64.sqrt()]);
        } else {
            let d = if c == 0.0 { 0.5 } else { 0.05 * c.abs() };
            e.extend([c - d, c + d]);
        }
        return Ok(e);
    }
    // First edge mirrors the first midpoint about v[0] (ratio on log axes).
    let m0 = mid(v[0], v[1]);
    e.push(if log {
        v[0] * v[0] / m0
    } else {
        2.0 * v[0] - m0
    });
    e.extend(v.windows(2).map(|w| mid(w[0], w[1])));
    let ml = mid(v[n - 2], v[n - 1]);
    e.push(if log {
        v[n - 1] * v[n - 1] / ml
    } else {
        2.0 * v[n - 1] - ml
    });
    Ok(e)
}

impl Figure for HeatMap {
    fn draw<DB: DrawingBackend>(&self, area: &DrawingArea<DB, Shift>) -> Result<(), DrawError> {
        let xe = edges(&self.x, self.log_x, "x")?;
        let ye = edges(&self.y, self.log_y, "y")?;
        let (nx, ny) = (self.x.len(), self.y.len());
        if self.z.len() != nx * ny {
            return Err(DrawError::InvalidInput(format!(
                "heat map z has {} values, expected {} rows x {} columns = {}",
                self.z.len(),
                ny,
                nx,
                nx * ny
            )));
        }
        let (zlo, zhi) = self.colour_range()?;
        let zt = |z: f64| -> f64 {
            if self.log_z {
                (z.log10() - zlo.log10()) / (zhi.log10() - zlo.log10())
            } else {
                (z - zlo) / (zhi - zlo)
            }
        };
        // Colour bar spans exactly the data range (ticks inside it).
        let bar = Axis::new(zlo, zhi, self.log_z);

        let theme = Theme::for_area(area);
        let body = frame(area, &self.title, &theme)?;
        let bar_w = theme.y_area + theme.margin * 4;
        let (w, _) = body.dim_in_pixel();
        let (main, side) = body.split_horizontally(w.saturating_sub(bar_w));

        let x = Axis::frequency(xe[0], xe[nx], self.log_x);
        let y = Axis::new(ye[0], ye[ny], self.log_y);
        let mut chart = ChartBuilder::on(&main)
            .margin_top(theme.margin / 2)
            .margin_right(theme.margin)
            .margin_left(theme.margin / 2)
            .x_label_area_size(theme.x_area)
            .y_label_area_size(theme.y_area)
            .build_cartesian_2d(x.clone(), y.clone())?;
        chart.plotting_area().fill(&WHITE)?;
        let cells = (0..ny).flat_map(|iy| (0..nx).map(move |ix| (ix, iy)));
        chart.draw_series(cells.filter_map(|(ix, iy)| {
            let z = self.z[iy * nx + ix];
            usable(z, self.log_z).then(|| {
                Rectangle::new(
                    [(xe[ix], ye[iy + 1]), (xe[ix + 1], ye[iy])],
                    viridis(zt(z)).filled(),
                )
            })
        }))?;
        self.draw_outlines(&mut chart, (&xe, &ye), &theme)?;
        // Grid lines on top of the cells would hide them: axes and labels only.
        let spec = MeshSpec {
            x_label: &self.x_label,
            y_label: &self.y_label,
            x_tick_labels: true,
            grid: false,
        };
        draw_mesh(&mut chart, &x, &y, spec, &theme)?;
        self.draw_colour_bar(&side, &bar, &theme)
    }
}

impl HeatMap {
    /// The range of `z` the colours span: its finite (positive, on a log scale) values, or the
    /// axis's bounds about a single value.
    fn colour_range(&self) -> Result<(f64, f64), DrawError> {
        let (zlo, zhi) = data_range(self.z.iter().copied(), self.log_z).ok_or_else(|| {
            DrawError::NoData(format!(
                "heat map z has no finite{} value",
                if self.log_z { " positive" } else { "" }
            ))
        })?;
        let zaxis = Axis::new(zlo, zhi, self.log_z);
        Ok(if zlo < zhi {
            (zlo, zhi)
        } else {
            zaxis.bounds()
        })
    }

    /// The outlines of the regions over the cells (cell edges `xe`, `ye`), with a legend.
    fn draw_outlines<'a, DB: DrawingBackend + 'a>(
        &self,
        chart: &mut Chart<'a, DB>,
        (xe, ye): (&[f64], &[f64]),
        theme: &Theme,
    ) -> Result<(), DrawError> {
        let (nx, ny) = (self.x.len(), self.y.len());
        let mut labelled = false;
        for o in &self.outlines {
            if o.cells.len() != nx * ny || !o.cells.iter().any(|&c| c) {
                continue;
            }
            let edges = outline_edges(&o.cells, xe, ye);
            let colour = RGBColor(o.rgb.0, o.rgb.1, o.rgb.2);
            let style = colour.stroke_width(3);
            chart
                .draw_series(edges.into_iter().map(move |e| PathElement::new(e, style)))?
                .label(o.label.clone())
                .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], style));
            labelled = true;
        }
        if labelled {
            chart
                .configure_series_labels()
                .background_style(WHITE.mix(0.85))
                .border_style(BLACK)
                .position(SeriesLabelPosition::UpperLeft)
                .margin(theme.margin / 2 + 2)
                .legend_area_size(theme.line * 20)
                .label_font(theme.font(theme.legend))
                .draw()?;
        }
        Ok(())
    }

    /// The colour bar beside the map, with the z label reading bottom to top.
    fn draw_colour_bar<DB: DrawingBackend>(
        &self,
        side: &DrawingArea<DB, Shift>,
        bar: &Axis,
        theme: &Theme,
    ) -> Result<(), DrawError> {
        let no_x = Axis::new(0.0, 1.0, false).without_ticks();
        let mut cb = ChartBuilder::on(side)
            .margin_top(theme.margin / 2)
            .margin_right(theme.margin / 2)
            .margin_left(theme.margin * 2)
            .x_label_area_size(theme.x_area)
            .right_y_label_area_size(theme.y_area)
            .build_cartesian_2d(no_x.clone(), bar.clone())?;
        let steps = 256;
        cb.draw_series((0..steps).map(|i| {
            let (a, b) = (i as f64 / steps as f64, (i + 1) as f64 / steps as f64);
            let (za, zb) = (at_fraction(bar, a), at_fraction(bar, b));
            Rectangle::new([(0.0, zb), (1.0, za)], viridis((a + b) / 2.0).filled())
        }))?;
        let spec = MeshSpec {
            x_label: "",
            y_label: "",
            x_tick_labels: false,
            grid: false,
        };
        draw_mesh(&mut cb, &no_x, bar, spec, theme)?;
        if !self.z_label.is_empty() {
            // Reads bottom to top, like the y label on the left.
            let (w, h) = side.dim_in_pixel();
            let style = theme
                .font(theme.label)
                .transform(FontTransform::Rotate270)
                .pos(Pos::new(HPos::Center, VPos::Bottom));
            let y_mid = (theme.margin / 2 + (h - theme.x_area)) as i32 / 2;
            side.draw_text(
                &self.z_label,
                &style,
                (w as i32 - theme.margin as i32 / 2, y_mid),
            )?;
        }
        cb.plotting_area().draw(&Rectangle::new(
            [(0.0, bar.bounds().1), (1.0, bar.bounds().0)],
            BLACK.mix(0.8),
        ))?;
        Ok(())
    }
}

/// The boundary of the region `cells` (row-major, `ye.len() - 1` rows of `xe.len() - 1`):
/// every cell edge between a cell inside and one outside (or the map's border).
fn outline_edges(cells: &[bool], xe: &[f64], ye: &[f64]) -> Vec<Vec<(f64, f64)>> {
    let (nx, ny) = (xe.len() - 1, ye.len() - 1);
    let inside = |ix: isize, iy: isize| {
        ix >= 0
            && iy >= 0
            && (ix as usize) < nx
            && (iy as usize) < ny
            && cells[iy as usize * nx + ix as usize]
    };
    let mut edges = vec![];
    for iy in 0..ny {
        for ix in 0..nx {
            if !cells[iy * nx + ix] {
                continue;
            }
            let (i, j) = (ix as isize, iy as isize);
            let (x0, x1, y0, y1) = (xe[ix], xe[ix + 1], ye[iy], ye[iy + 1]);
            if !inside(i - 1, j) {
                edges.push(vec![(x0, y0), (x0, y1)]);
            }
            if !inside(i + 1, j) {
                edges.push(vec![(x1, y0), (x1, y1)]);
            }
            if !inside(i, j - 1) {
                edges.push(vec![(x0, y0), (x1, y0)]);
            }
            if !inside(i, j + 1) {
                edges.push(vec![(x0, y1), (x1, y1)]);
            }
        }
    }
    edges
}

/// Value at fraction `f` of `axis` (inverse of [`Axis::fraction`]).
fn at_fraction(axis: &Axis, f: f64) -> f64 {
    let (lo, hi) = axis.bounds();
    if axis.is_log() {
        10f64.powf(lo.log10() + f * (hi.log10() - lo.log10()))
    } else {
        lo + f * (hi - lo)
    }
}

#[cfg(test)]
mod tests {
    use super::edges;

    fn close(a: &[f64], b: &[f64]) -> bool {
        a.len() == b.len()
            && a.iter()
                .zip(b)
                .all(|(x, y)| (x - y).abs() <= 1e-12 * y.abs().max(1.0))
    }

    #[test]
    fn arithmetic_edges() {
        let e = edges(&[0.0, 1.0, 3.0], false, "x").unwrap();
        assert!(close(&e, &[-0.5, 0.5, 2.0, 4.0]), "{e:?}");
    }

    #[test]
    fn geometric_edges() {
        let e = edges(&[1.0, 10.0, 1000.0], true, "x").unwrap();
        let s10 = 10f64.sqrt();
        assert!(close(&e, &[1.0 / s10, s10, 100.0, 10_000.0]), "{e:?}");
    }

    #[test]
    fn bad_axes_are_errors() {
        assert!(edges(&[], false, "x").is_err());
        assert!(edges(&[1.0, 1.0], false, "x").is_err());
        assert!(edges(&[2.0, 1.0], false, "x").is_err());
        assert!(edges(&[0.0, 1.0], true, "x").is_err());
        assert!(edges(&[f64::NAN, 1.0], false, "x").is_err());
        assert_eq!(edges(&[5.0], false, "x").unwrap().len(), 2);
    }
}
