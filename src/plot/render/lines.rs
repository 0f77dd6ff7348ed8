//! x-y line plots (e.g. deflection PDFs) and scatter plots with a
//! highlighted subset (e.g. Pareto fronts).

use std::path::PathBuf;

use plotters::coord::Shift;
use plotters::prelude::*;

use super::axis::{data_range, usable, Axis};
use super::bands;
use super::{
    best_legend_corner, draw_legend, draw_mesh, draw_series, frame, save, segments, series_color,
    DrawError, Figure, LinePlot, MeshSpec, Output, PlotError, ScatterPlot, Theme,
};

/// Writes `plot` as `<stem>.png` and `<stem>.svg` (or as `out` says) and
/// returns the files written.
pub fn lines(out: impl Into<Output>, plot: &LinePlot) -> Result<Vec<PathBuf>, PlotError> {
    save(plot, out)
}

/// Writes `plot` as `<stem>.png` and `<stem>.svg` (or as `out` says) and
/// returns the files written.
pub fn scatter(out: impl Into<Output>, plot: &ScatterPlot) -> Result<Vec<PathBuf>, PlotError> {
    save(plot, out)
}

/// y axis: linear from 0 when the data is non-negative and reaches near
/// zero (densities, gains), else padded by 5 %; log axes padded by 5 %.
pub(crate) fn value_axis<I: Iterator<Item = f64>>(values: I, log: bool) -> Axis {
    let (lo, hi) = data_range(values, log).unwrap_or((0.0, 1.0));
    if !log && lo >= 0.0 && lo <= 0.25 * hi {
        return Axis::new(0.0, hi * 1.05, false);
    }
    let (lo, hi) = super::axis::pad_range(lo, hi, log, 0.05);
    Axis::new(lo, hi, log)
}

impl Figure for LinePlot {
    fn draw<DB: DrawingBackend>(&self, area: &DrawingArea<DB, Shift>) -> Result<(), DrawError> {
        if self.series.is_empty() {
            return Err(DrawError::NoData("line plot has no series".into()));
        }
        let mut segs = Vec::with_capacity(self.series.len());
        for (i, s) in self.series.iter().enumerate() {
            if s.x.len() != s.y.len() {
                return Err(DrawError::InvalidInput(format!(
                    "series {i} ({:?}): {} x values but {} y values",
                    s.label,
                    s.x.len(),
                    s.y.len()
                )));
            }
            segs.push(segments(&s.x, &s.y, self.log_x, self.log_y));
        }
        let pts = || segs.iter().flatten().flatten();
        let (xlo, xhi) = data_range(pts().map(|p| p.0), self.log_x).ok_or_else(|| {
            DrawError::NoData("line plot: no series has a finite (x, y) point".into())
        })?;
        let x = Axis::new(xlo, xhi, self.log_x);
        let y = value_axis(
            pts().map(|p| p.1).chain(bands::edges(&self.bands)),
            self.log_y,
        );

        let theme = Theme::for_area(area);
        let body = frame(area, &self.title, &theme)?;
        let mut chart = chart_on(&body, &x, &y, &theme)?;
        let spec = MeshSpec {
            x_label: &self.x_label,
            y_label: &self.y_label,
            x_tick_labels: true,
            grid: true,
        };
        draw_mesh(&mut chart, &x, &y, spec, &theme)?;
        bands::draw(&mut chart, &self.bands, &x, &y, &theme)?;
        for (i, (s, sg)) in self.series.iter().zip(&segs).enumerate() {
            draw_series(&mut chart, sg, s.style, series_color(i), &s.label, &theme)?;
        }
        let corner = best_legend_corner(&x, &y, pts().copied());
        let any_label = self.series.iter().any(|s| !s.label.is_empty()) || !self.bands.is_empty();
        draw_legend(&mut chart, any_label, corner, &theme)?;
        Ok(())
    }
}

impl Figure for ScatterPlot {
    fn draw<DB: DrawingBackend>(&self, area: &DrawingArea<DB, Shift>) -> Result<(), DrawError> {
        if self.x.len() != self.y.len() {
            return Err(DrawError::InvalidInput(format!(
                "scatter plot: {} x values but {} y values",
                self.x.len(),
                self.y.len()
            )));
        }
        if let Some(&bad) = self.highlight.iter().find(|&&i| i >= self.x.len()) {
            return Err(DrawError::InvalidInput(format!(
                "scatter plot: highlight index {bad} out of range for {} points",
                self.x.len()
            )));
        }
        let ok = |i: usize| usable(self.x[i], self.log_x) && usable(self.y[i], self.log_y);
        let all: Vec<(f64, f64)> = (0..self.x.len())
            .filter(|&i| ok(i))
            .map(|i| (self.x[i], self.y[i]))
            .collect();
        if all.is_empty() {
            return Err(DrawError::NoData(
                "scatter plot has no finite (x, y) point".into(),
            ));
        }
        let mut front: Vec<(f64, f64)> = self
            .highlight
            .iter()
            .filter(|&&i| ok(i))
            .map(|&i| (self.x[i], self.y[i]))
            .collect();
        front.sort_by(|a, b| a.0.total_cmp(&b.0).then(a.1.total_cmp(&b.1)));

        let xr = data_range(all.iter().map(|p| p.0), self.log_x).unwrap_or((0.0, 1.0));
        let yr = data_range(all.iter().map(|p| p.1), self.log_y).unwrap_or((0.0, 1.0));
        let (xlo, xhi) = super::axis::pad_range(xr.0, xr.1, self.log_x, 0.04);
        let (ylo, yhi) = super::axis::pad_range(yr.0, yr.1, self.log_y, 0.04);
        let x = Axis::new(xlo, xhi, self.log_x);
        let y = Axis::new(ylo, yhi, self.log_y);

        let theme = Theme::for_area(area);
        let body = frame(area, &self.title, &theme)?;
        let mut chart = chart_on(&body, &x, &y, &theme)?;
        let spec = MeshSpec {
            x_label: &self.x_label,
            y_label: &self.y_label,
            x_tick_labels: true,
            grid: true,
        };
        draw_mesh(&mut chart, &x, &y, spec, &theme)?;

        let base = series_color(0).mix(0.45).filled();
        let r = (theme.marker * 3 / 4).max(2);
        let anno = chart.draw_series(all.iter().map(|&p| Circle::new(p, r, base)))?;
        if !self.label.is_empty() {
            anno.label(self.label.as_str())
                .legend(move |(px, py)| Circle::new((px + 10, py), r, base));
        }
        let hl = series_color(3);
        if self.connect_highlight && front.len() > 1 {
            chart.draw_series(LineSeries::new(
                front.iter().copied(),
                ShapeStyle::from(&hl).stroke_width(theme.line),
            ))?;
        }
        let big = theme.marker + 1;
        let anno = chart.draw_series(front.iter().map(|&p| {
            EmptyElement::at(p)
                + Circle::new((0, 0), big, hl.filled())
                + Circle::new((0, 0), big, BLACK.stroke_width(1))
        }))?;
        if !self.highlight_label.is_empty() {
            anno.label(self.highlight_label.as_str())
                .legend(move |(px, py)| {
                    EmptyElement::at((px + 10, py))
                        + Circle::new((0, 0), big, hl.filled())
                        + Circle::new((0, 0), big, BLACK.stroke_width(1))
                });
        }
        let corner = best_legend_corner(&x, &y, all.iter().copied());
        let any_label = !self.label.is_empty() || !self.highlight_label.is_empty();
        draw_legend(&mut chart, any_label, corner, &theme)?;
        Ok(())
    }
}

/// Single-panel chart on `body` with the standard margins.
fn chart_on<'a, DB: DrawingBackend>(
    body: &'a DrawingArea<DB, Shift>,
    x: &Axis,
    y: &Axis,
    theme: &Theme,
) -> Result<super::Chart<'a, DB>, DrawError> {
    Ok(ChartBuilder::on(body)
        .margin_top(theme.margin / 2)
        .margin_right(theme.margin * 2)
        .margin_left(theme.margin / 2)
        .x_label_area_size(theme.x_area)
        .y_label_area_size(theme.y_area)
        .build_cartesian_2d(x.clone(), y.clone())?)
}
