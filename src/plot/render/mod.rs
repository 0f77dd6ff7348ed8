//! Drawing (feature `plot`): the [`Figure`] implementations on plotters, rendering in memory
//! and atomic writes. Every plot is a plain data struct of [`super`]; [`bode`], [`heatmap`],
//! [`lines`] and [`scatter`] write it, [`save`] takes an explicit [`Output`].

mod axis;
mod bands;
mod bode;
mod colormap;
pub mod font;
mod heatmap;
mod lines;
mod output;

use plotters::coord::Shift;
use plotters::element::DashedPathElement;
use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, Pos, VPos};

use super::{
    BodePlot, DrawError, Format, HeatMap, LinePlot, LineStyle, Output, PlotError, ScatterPlot,
};

pub use bode::bode;
pub use colormap::{series_color, viridis, viridis_rgb, PALETTE};
pub use heatmap::heatmap;
pub use lines::{lines, scatter};
pub use output::{render_rgb, render_svg, save};

/// Something that can be drawn onto a plotters drawing area.
///
/// Implemented by [`BodePlot`], [`HeatMap`], [`LinePlot`] and
/// [`ScatterPlot`]. Use [`save`] to write files, or call [`Figure::draw`]
/// on any backend (e.g. `BitMapBackend::with_buffer`) to render in memory.
pub trait Figure {
    /// Validates the data and draws the whole figure (background, title,
    /// panels) onto `area`.
    fn draw<DB: DrawingBackend>(&self, area: &DrawingArea<DB, Shift>) -> Result<(), DrawError>;
}

/// Pixel sizes of text and margins, scaled with the image height.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Theme {
    pub title: f64,
    pub label: f64,
    pub tick: f64,
    pub legend: f64,
    pub title_band: u32,
    pub margin: u32,
    pub x_area: u32,
    pub y_area: u32,
    pub line: u32,
    pub marker: u32,
    pub tick_len: u32,
}

impl Theme {
    pub(crate) fn for_area<DB: DrawingBackend>(area: &DrawingArea<DB, Shift>) -> Self {
        let (w, h) = area.dim_in_pixel();
        let s = (w as f64 / 1000.0).min(h as f64 / 700.0).clamp(0.4, 4.0);
        // Text shrinks less than the geometry so small images stay legible.
        let t = s.max(0.8);
        let px = |v: f64| (v * s).round().max(1.0) as u32;
        Theme {
            title: 30.0 * t,
            label: 22.0 * t,
            tick: 18.0 * t,
            legend: 18.0 * t,
            title_band: (52.0 * t).round() as u32,
            margin: px(18.0),
            x_area: (62.0 * t).round() as u32,
            y_area: (96.0 * t).round() as u32,
            line: px(2.0),
            marker: px(4.0),
            tick_len: px(6.0),
        }
    }

    pub(crate) fn font(&self, size: f64) -> TextStyle<'static> {
        (font::FAMILY, size).into_font().color(&BLACK)
    }
}

/// Registers the font, paints the background white and draws `title`
/// centred in a band at the top (the band is reserved even when the title is
/// empty, so the layout does not depend on it). Returns the area below.
pub(crate) fn frame<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    title: &str,
    theme: &Theme,
) -> Result<DrawingArea<DB, Shift>, DrawError> {
    font::ensure_registered()?;
    area.fill(&WHITE)?;
    let (band, body) = area.split_vertically(theme.title_band);
    if !title.is_empty() {
        let (w, h) = band.dim_in_pixel();
        // A long title (a note appended) shrinks to fit the width, down to 60 % of the size.
        let room = w.saturating_sub(2 * theme.margin) as f64;
        let mut size = theme.title;
        while size > 0.6 * theme.title
            && band
                .estimate_text_size(title, &theme.font(size))
                .is_ok_and(|(tw, _)| tw as f64 > room)
        {
            size *= 0.95;
        }
        let style = theme.font(size).pos(Pos::new(HPos::Center, VPos::Center));
        band.draw_text(
            title,
            &style,
            (w as i32 / 2, h as i32 / 2 + theme.margin as i32 / 3),
        )?;
    }
    Ok(body)
}

/// Splits `(x, y)` pairs into runs of usable points, dropping the rest.
pub(crate) fn segments(x: &[f64], y: &[f64], log_x: bool, log_y: bool) -> Vec<Vec<(f64, f64)>> {
    let mut out: Vec<Vec<(f64, f64)>> = Vec::new();
    let mut run = Vec::new();
    for (&a, &b) in x.iter().zip(y) {
        if axis::usable(a, log_x) && axis::usable(b, log_y) {
            run.push((a, b));
        } else if !run.is_empty() {
            out.push(std::mem::take(&mut run));
        }
    }
    if !run.is_empty() {
        out.push(run);
    }
    out
}

/// Chart type every plot draws on.
pub(crate) type Chart<'a, DB> =
    ChartContext<'a, DB, plotters::coord::cartesian::Cartesian2d<axis::Axis, axis::Axis>>;

/// Draws one series (already split into segments) with a legend entry.
pub(crate) fn draw_series<'a, DB: DrawingBackend + 'a>(
    chart: &mut Chart<'a, DB>,
    segs: &[Vec<(f64, f64)>],
    style: LineStyle,
    color: RGBColor,
    label: &str,
    theme: &Theme,
) -> Result<(), DrawError> {
    let line = ShapeStyle::from(&color).stroke_width(theme.line);
    let dash = (6 * theme.line, 4 * theme.line);
    let marker = theme.marker;
    let empty = [Vec::new()];
    let segs = if segs.is_empty() { &empty[..] } else { segs };
    for (i, seg) in segs.iter().enumerate() {
        let pts = seg.iter().copied();
        let anno = match style {
            LineStyle::Solid => chart.draw_series(LineSeries::new(pts, line))?,
            LineStyle::Dashed => {
                chart.draw_series(DashedLineSeries::new(pts, dash.0, dash.1, line))?
            }
            LineStyle::Markers => chart.draw_series(
                pts.map(|p| Circle::new(p, marker, ShapeStyle::from(&color).filled())),
            )?,
        };
        if i == 0 && !label.is_empty() {
            let l = theme.line as i32;
            let anno = anno.label(label);
            match style {
                LineStyle::Solid => {
                    anno.legend(move |(x, y)| {
                        PathElement::new(vec![(x, y), (x + 14 * l, y)], line)
                    });
                }
                LineStyle::Dashed => {
                    anno.legend(move |(x, y)| {
                        DashedPathElement::new(vec![(x, y), (x + 14 * l, y)], dash.0, dash.1, line)
                    });
                }
                LineStyle::Markers => {
                    anno.legend(move |(x, y)| {
                        Circle::new((x + 7 * l, y), marker, ShapeStyle::from(&color).filled())
                    });
                }
            }
        }
    }
    Ok(())
}

/// Legend corner covering the fewest of `points` (ties: upper right, upper
/// left, lower right, lower left).
pub(crate) fn best_legend_corner<I: IntoIterator<Item = (f64, f64)>>(
    x: &axis::Axis,
    y: &axis::Axis,
    points: I,
) -> SeriesLabelPosition {
    let mut count = [0usize; 4];
    for (a, b) in points {
        let (fx, fy) = (x.fraction(a), y.fraction(b));
        let right = fx > 0.55;
        let left = fx < 0.45;
        let top = fy > 0.7;
        let low = fy < 0.3;
        count[0] += usize::from(right && top);
        count[1] += usize::from(left && top);
        count[2] += usize::from(right && low);
        count[3] += usize::from(left && low);
    }
    let best = (0..4).min_by_key(|&i| (count[i], i)).unwrap_or(0);
    match best {
        1 => SeriesLabelPosition::UpperLeft,
        2 => SeriesLabelPosition::LowerRight,
        3 => SeriesLabelPosition::LowerLeft,
        _ => SeriesLabelPosition::UpperRight,
    }
}

/// Draws the legend box if any series carries a label.
pub(crate) fn draw_legend<'a, DB: DrawingBackend + 'a>(
    chart: &mut Chart<'a, DB>,
    any_label: bool,
    position: SeriesLabelPosition,
    theme: &Theme,
) -> Result<(), DrawError> {
    if any_label {
        chart
            .configure_series_labels()
            .position(position)
            .margin(theme.margin / 2 + 2)
            .legend_area_size(theme.line * 20)
            .label_font(theme.font(theme.legend))
            .background_style(WHITE.mix(0.85))
            .border_style(BLACK.mix(0.5))
            .draw()?;
    }
    Ok(())
}

/// What [`draw_mesh`] draws besides the axes and tick labels.
#[derive(Debug, Clone, Copy)]
pub(crate) struct MeshSpec<'a> {
    pub x_label: &'a str,
    pub y_label: &'a str,
    /// Print x tick labels (off for an upper panel sharing the x axis).
    pub x_tick_labels: bool,
    /// Draw grid lines (off where they would cover data, e.g. heat maps).
    pub grid: bool,
}

/// Configures and draws the axes, ticks, grid and axis labels of `chart`.
pub(crate) fn draw_mesh<DB: DrawingBackend>(
    chart: &mut Chart<'_, DB>,
    x: &axis::Axis,
    y: &axis::Axis,
    spec: MeshSpec<'_>,
    theme: &Theme,
) -> Result<(), DrawError> {
    let fx = |v: &f64| {
        if spec.x_tick_labels {
            x.label(*v)
        } else {
            String::new()
        }
    };
    let fy = |v: &f64| y.label(*v);
    let mut mesh = chart.configure_mesh();
    mesh.x_label_formatter(&fx)
        .y_label_formatter(&fy)
        .label_style(theme.font(theme.tick))
        .axis_desc_style(theme.font(theme.label))
        .bold_line_style(BLACK.mix(0.22))
        .light_line_style(BLACK.mix(0.07))
        .axis_style(BLACK.mix(0.8))
        .set_all_tick_mark_size(theme.tick_len as i32);
    if !spec.grid {
        mesh.disable_mesh();
    }
    if !spec.x_label.is_empty() {
        mesh.x_desc(spec.x_label);
    }
    if !spec.y_label.is_empty() {
        mesh.y_desc(spec.y_label);
    }
    mesh.draw()?;
    Ok(())
}
