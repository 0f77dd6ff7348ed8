//! Bode plots: gain over frequency, with an optional phase panel below.

use plotters::coord::Shift;
use plotters::prelude::*;

use super::axis::{data_range, usable, Axis};
use super::lines::value_axis;
use super::{
    best_legend_corner, draw_legend, draw_mesh, draw_series, frame, save, segments, series_color,
    BodePlot, DrawError, Figure, MeshSpec, Output, PlotError, Theme,
};
use crate::plot::Band;

/// Writes `plot` as `<stem>.png` and `<stem>.svg` (or as `out` says) and
/// returns the files written.
pub fn bode(out: impl Into<Output>, plot: &BodePlot) -> Result<Vec<std::path::PathBuf>, PlotError> {
    save(plot, out)
}

/// Gain curves of a Bode plot, each a list of drawable runs of (Hz, gain) points.
type Segments = Vec<Vec<(f64, f64)>>;

impl Figure for BodePlot {
    fn draw<DB: DrawingBackend>(&self, area: &DrawingArea<DB, Shift>) -> Result<(), DrawError> {
        if self.series.is_empty() {
            return Err(DrawError::NoData("Bode plot has no series".into()));
        }
        let (gains, phases) = self.curves()?;
        let gain_pts = || gains.iter().flatten().flatten();
        let phase_pts = || phases.iter().flatten().flatten().flatten();
        if gain_pts().next().is_none() {
            return Err(DrawError::NoData(format!(
                "Bode plot: no finite{} gain at a positive frequency in any series",
                if self.log_gain { ", positive" } else { "" }
            )));
        }
        let has_phase = phase_pts().next().is_some();

        let (flo, fhi) = data_range(gain_pts().chain(phase_pts()).map(|p| p.0), true)
            .expect("non-empty: checked above");
        let x = Axis::frequency(flo, fhi, true).with_suffix(" Hz");
        let y = value_axis(
            gain_pts().map(|p| p.1).chain(self.band_ends()),
            self.log_gain,
        );

        let theme = Theme::for_area(area);
        let body = frame(area, &self.title, &theme)?;
        let (top, bottom) = if has_phase {
            let h = body.dim_in_pixel().1;
            let (t, b) = body.split_vertically((h as f64 * 0.58) as u32);
            (t, Some(b))
        } else {
            (body, None)
        };
        self.draw_gain(&top, (&x, &y), &gains, has_phase, &theme)?;
        if let Some(bottom) = bottom {
            self.draw_phase(&bottom, &x, &phases, &theme)?;
        }
        Ok(())
    }
}

impl BodePlot {
    /// Every series' gain and phase (deg) curves, checked against its frequencies; the phases
    /// unwrapped and on one branch.
    fn curves(&self) -> Result<(Vec<Segments>, Vec<Option<Segments>>), DrawError> {
        let mut gains = Vec::with_capacity(self.series.len());
        let mut phases = Vec::with_capacity(self.series.len());
        for (i, s) in self.series.iter().enumerate() {
            let name = || format!("series {i} ({:?})", s.label);
            if s.gain.len() != s.freq_hz.len() {
                return Err(DrawError::InvalidInput(format!(
                    "{}: {} frequencies but {} gains",
                    name(),
                    s.freq_hz.len(),
                    s.gain.len()
                )));
            }
            for (m, b) in s.bands.iter().enumerate() {
                if b.lower.len() != s.freq_hz.len() || b.upper.len() != s.freq_hz.len() {
                    return Err(DrawError::InvalidInput(format!(
                        "{}, band {m} ({:?}): {} frequencies but {} lower and {} upper bounds",
                        name(),
                        b.label,
                        s.freq_hz.len(),
                        b.lower.len(),
                        b.upper.len()
                    )));
                }
            }
            gains.push(segments(&s.freq_hz, &s.gain, true, self.log_gain));
            let ph = match &s.phase_rad {
                Some(p) if p.len() != s.freq_hz.len() => {
                    return Err(DrawError::InvalidInput(format!(
                        "{}: {} frequencies but {} phases",
                        name(),
                        s.freq_hz.len(),
                        p.len()
                    )))
                }
                Some(p) => {
                    let deg: Vec<f64> = p.iter().map(|r| r.to_degrees()).collect();
                    let mut segs = segments(&s.freq_hz, &deg, true, false);
                    segs.iter_mut().for_each(|s| unwrap_degrees(s));
                    Some(segs)
                }
                None => None,
            };
            phases.push(ph);
        }
        // One branch for every curve: each is shifted by whole turns so that its first point
        // lies within 180° of the first curve's first point (per-curve unwrapping alone can
        // leave curves that agree drawn 360° apart).
        let first = |p: &Vec<Vec<(f64, f64)>>| p.iter().flat_map(|s| s.first()).next().map(|q| q.1);
        if let Some(reference) = phases.iter().flatten().find_map(first) {
            for p in phases.iter_mut().flatten() {
                if let Some(f) = first(p) {
                    let turns = ((reference - f) / 360.0).round();
                    p.iter_mut().flatten().for_each(|q| q.1 += 360.0 * turns);
                }
            }
        }
        Ok((gains, phases))
    }

    /// The ends of every band where its curve is drawn: they widen the gain axis by at most a
    /// factor of 2 about the curve.
    fn band_ends(&self) -> Vec<f64> {
        self.series
            .iter()
            .flat_map(|s| {
                s.bands.iter().flat_map(move |b| {
                    (0..s.freq_hz.len()).flat_map(move |i| {
                        let g = s.gain[i];
                        let ok = usable(s.freq_hz[i], true) && usable(g, self.log_gain);
                        let lo = if b.lower[i] > 0.0 || !self.log_gain {
                            b.lower[i].max(0.5 * g)
                        } else {
                            0.5 * g
                        };
                        let ends = [lo, b.upper[i].min(2.0 * g)];
                        ends.into_iter().filter(move |_| ok)
                    })
                })
            })
            .collect()
    }

    /// The gain panel: bands under the curves, the curves, and the legend (curves and
    /// labelled bands).
    fn draw_gain<DB: DrawingBackend>(
        &self,
        top: &DrawingArea<DB, Shift>,
        (x, y): (&Axis, &Axis),
        gains: &[Segments],
        has_phase: bool,
        theme: &Theme,
    ) -> Result<(), DrawError> {
        let mut gain_chart = ChartBuilder::on(top)
            .margin_top(theme.margin / 2)
            .margin_right(theme.margin * 2)
            .margin_left(theme.margin / 2)
            .x_label_area_size(if has_phase {
                theme.margin / 2
            } else {
                theme.x_area
            })
            .y_label_area_size(theme.y_area)
            .build_cartesian_2d(x.clone(), y.clone())?;
        let x_desc = if has_phase { "" } else { self.x_label.as_str() };
        let spec = MeshSpec {
            x_label: x_desc,
            y_label: &self.gain_label,
            x_tick_labels: !has_phase,
            grid: true,
        };
        draw_mesh(&mut gain_chart, x, y, spec, theme)?;
        // bands under every curve, each labelled after its curve in the legend
        for (i, s) in self.series.iter().enumerate() {
            for (m, b) in s.bands.iter().enumerate() {
                let fill = band_fill(i, m);
                gain_chart.draw_series(
                    band_polygons(&s.freq_hz, b, y)
                        .into_iter()
                        .map(|p| Polygon::new(p, fill)),
                )?;
            }
        }
        for (i, (s, segs)) in self.series.iter().zip(gains).enumerate() {
            draw_series(
                &mut gain_chart,
                segs,
                s.style,
                series_color(i),
                &s.label,
                theme,
            )?;
            for (m, b) in s
                .bands
                .iter()
                .enumerate()
                .filter(|(_, b)| !b.label.is_empty())
            {
                let fill = band_fill(i, m);
                let l = theme.line as i32;
                gain_chart
                    .draw_series(std::iter::empty::<Polygon<(f64, f64)>>())?
                    .label(b.label.as_str())
                    .legend(move |(x, y)| {
                        Rectangle::new([(x, y - 4 * l), (x + 14 * l, y + 4 * l)], fill)
                    });
            }
        }
        let any_label = self.series.iter().any(|s| !s.label.is_empty());
        let corner = best_legend_corner(x, y, gains.iter().flatten().flatten().copied());
        draw_legend(&mut gain_chart, any_label, corner, theme)
    }

    /// The phase panel (deg) below the gain panel, on the same frequency axis.
    fn draw_phase<DB: DrawingBackend>(
        &self,
        bottom: &DrawingArea<DB, Shift>,
        x: &Axis,
        phases: &[Option<Segments>],
        theme: &Theme,
    ) -> Result<(), DrawError> {
        let phase_pts = || phases.iter().flatten().flatten().flatten();
        let (plo, phi) = data_range(phase_pts().map(|p| p.1), false).expect("has_phase");
        let pad = ((phi - plo) * 0.05).max(1.0);
        // As many ticks as fit with 1.5 label heights between them.
        let plot_h = bottom.dim_in_pixel().1 as f64 - (theme.x_area + theme.margin) as f64;
        let max_ticks = ((plot_h / (1.5 * theme.tick)) as usize).clamp(3, 9);
        let py = Axis::linear_with_steps(
            plo - pad,
            phi + pad,
            &[5.0, 10.0, 15.0, 30.0, 45.0, 90.0, 180.0, 360.0],
            max_ticks,
        );
        let mut phase_chart = ChartBuilder::on(bottom)
            .margin_top(theme.margin / 2)
            .margin_right(theme.margin * 2)
            .margin_left(theme.margin / 2)
            .x_label_area_size(theme.x_area)
            .y_label_area_size(theme.y_area)
            .build_cartesian_2d(x.clone(), py.clone())?;
        let spec = MeshSpec {
            x_label: &self.x_label,
            y_label: "Phase [deg]",
            x_tick_labels: true,
            grid: true,
        };
        draw_mesh(&mut phase_chart, x, &py, spec, theme)?;
        for (i, (s, segs)) in self.series.iter().zip(phases).enumerate() {
            if let Some(segs) = segs {
                draw_series(&mut phase_chart, segs, s.style, series_color(i), "", theme)?;
            }
        }
        Ok(())
    }
}

/// The fill of band `m` of series `i`: its colour, the first band lightest.
fn band_fill(i: usize, m: usize) -> ShapeStyle {
    series_color(i).mix(if m == 0 { 0.2 } else { 0.4 }).filled()
}

/// The closed outlines of `b` over `f` (Hz): one per run of points with finite bounds, the
/// upper bound forward and the lower back, clamped to the gain axis `y`.
fn band_polygons(f: &[f64], b: &Band, y: &Axis) -> Vec<Vec<(f64, f64)>> {
    let (ylo, yhi) = y.bounds();
    let mut out = Vec::new();
    let mut run: Vec<(f64, f64, f64)> = Vec::new();
    let mut flush = |run: &mut Vec<(f64, f64, f64)>| {
        if run.len() > 1 {
            let mut p: Vec<(f64, f64)> = run.iter().map(|&(f, _, hi)| (f, hi)).collect();
            p.extend(run.iter().rev().map(|&(f, lo, _)| (f, lo)));
            out.push(p);
        }
        run.clear();
    };
    for ((&f, &lo), &hi) in f.iter().zip(&b.lower).zip(&b.upper) {
        if usable(f, true) && !lo.is_nan() && !hi.is_nan() && hi >= lo {
            let lo = if y.is_log() && lo <= 0.0 {
                ylo
            } else {
                lo.clamp(ylo, yhi)
            };
            run.push((f, lo, hi.clamp(ylo, yhi)));
        } else {
            flush(&mut run);
        }
    }
    flush(&mut run);
    out
}

/// Removes ±360° jumps between neighbouring points (like numpy's `unwrap`),
/// so a phase crossing ±180° is drawn as a continuous curve.
fn unwrap_degrees(seg: &mut [(f64, f64)]) {
    let mut offset = 0.0;
    for i in 1..seg.len() {
        let prev = seg[i - 1].1;
        let mut cur = seg[i].1 + offset;
        while cur - prev > 180.0 {
            cur -= 360.0;
            offset -= 360.0;
        }
        while cur - prev < -180.0 {
            cur += 360.0;
            offset += 360.0;
        }
        seg[i].1 = cur;
    }
}

#[cfg(test)]
mod tests {
    #[test]
    fn unwrap_removes_jumps() {
        let mut s = vec![(1.0, 170.0), (2.0, -175.0), (3.0, -160.0), (4.0, 170.0)];
        super::unwrap_degrees(&mut s);
        let ph: Vec<f64> = s.iter().map(|p| p.1).collect();
        assert_eq!(ph, [170.0, 185.0, 200.0, 170.0]);
    }
}
