//! Axis ranges and tick placement shared by all plots.
//!
//! [`Axis`] is one plotters coordinate type for both linear and logarithmic
//! axes, carrying its own major (labelled) and minor (light grid) ticks, so
//! every chart has a single concrete type whatever the log/linear choice.

use std::ops::Range;

use plotters::coord::ranged1d::{DefaultFormatting, KeyPointHint, Ranged};

/// Linear or base-10 logarithmic axis over `[lo, hi]` with explicit ticks.
#[derive(Debug, Clone)]
pub(crate) struct Axis {
    lo: f64,
    hi: f64,
    log: bool,
    major: Vec<f64>,
    minor: Vec<f64>,
    /// Decimals of linear tick labels (log labels choose their own).
    decimals: usize,
    /// Appended to every tick label (e.g. " Hz").
    suffix: &'static str,
}

impl Axis {
    /// Axis over `[lo, hi]` (log needs `0 < lo`); degenerate spans are widened.
    /// Log axes label decades when at least 3 fall inside, else 1-2-5 values.
    pub(crate) fn new(lo: f64, hi: f64, log: bool) -> Self {
        Self::with_min_decades(lo, hi, log, 3)
    }

    /// Like [`Axis::new`], but log axes label decades as soon as 2 fall
    /// inside (frequency axes: decades are what engineers read off).
    pub(crate) fn frequency(lo: f64, hi: f64, log: bool) -> Self {
        Self::with_min_decades(lo, hi, log, 2)
    }

    fn with_min_decades(lo: f64, hi: f64, log: bool, min_decades: usize) -> Self {
        let (lo, hi) = widen(lo, hi, log);
        if log {
            let (major, minor) = log_ticks(lo, hi, min_decades);
            Axis {
                lo,
                hi,
                log,
                major,
                minor,
                decimals: 0,
                suffix: "",
            }
        } else {
            let step = nice_step((hi - lo) / 6.0, &[1.0, 2.0, 2.5, 5.0]);
            Self::linear_with_step(lo, hi, step)
        }
    }

    /// Linear axis whose major step is the smallest of `steps` giving at most
    /// `max_ticks` ticks (falls back to the automatic choice).
    pub(crate) fn linear_with_steps(lo: f64, hi: f64, steps: &[f64], max_ticks: usize) -> Self {
        let (lo, hi) = widen(lo, hi, false);
        match steps
            .iter()
            .copied()
            .find(|s| (((hi - lo) / s).floor() as usize) < max_ticks)
        {
            Some(step) => Self::linear_with_step(lo, hi, step),
            None => Self::new(lo, hi, false),
        }
    }

    fn linear_with_step(lo: f64, hi: f64, step: f64) -> Self {
        let major = multiples(lo, hi, step);
        let mantissa = step / 10f64.powf(step.log10().floor());
        let sub = if (mantissa - 2.0).abs() < 1e-9 {
            4.0
        } else {
            5.0
        };
        let minor = multiples(lo, hi, step / sub);
        Axis {
            lo,
            hi,
            log: false,
            major,
            minor,
            decimals: decimals_for(step),
            suffix: "",
        }
    }

    /// Same axis with `suffix` appended to every tick label.
    pub(crate) fn with_suffix(mut self, suffix: &'static str) -> Self {
        self.suffix = suffix;
        self
    }

    /// Same axis with no ticks or grid lines at all.
    pub(crate) fn without_ticks(mut self) -> Self {
        self.major.clear();
        self.minor.clear();
        self
    }

    /// Lower and upper end.
    pub(crate) fn bounds(&self) -> (f64, f64) {
        (self.lo, self.hi)
    }

    /// Whether the axis is logarithmic.
    pub(crate) fn is_log(&self) -> bool {
        self.log
    }

    /// Labelled tick positions.
    #[cfg(test)]
    pub(crate) fn major(&self) -> &[f64] {
        &self.major
    }

    /// Position of `v` as a fraction of the axis (0 at `lo`, 1 at `hi`).
    pub(crate) fn fraction(&self, v: f64) -> f64 {
        if self.log {
            (v.log10() - self.lo.log10()) / (self.hi.log10() - self.lo.log10())
        } else {
            (v - self.lo) / (self.hi - self.lo)
        }
    }

    /// Tick label text for `v`.
    pub(crate) fn label(&self, v: f64) -> String {
        let s = if self.log {
            log_label(v)
        } else {
            lin_label(v, self.decimals)
        };
        format!("{s}{}", self.suffix)
    }
}

impl Ranged for Axis {
    type FormatOption = DefaultFormatting;
    type ValueType = f64;

    fn map(&self, value: &f64, limit: (i32, i32)) -> i32 {
        let f = self.fraction(*value);
        let f = if f.is_finite() {
            f.clamp(-10.0, 11.0)
        } else {
            -10.0
        };
        let px = limit.0 as f64 + f * (limit.1 - limit.0) as f64;
        px.round() as i32
    }

    fn key_points<Hint: KeyPointHint>(&self, hint: Hint) -> Vec<f64> {
        if hint.weight().allow_light_points() {
            self.minor.clone()
        } else {
            self.major.clone()
        }
    }

    fn range(&self) -> Range<f64> {
        self.lo..self.hi
    }
}

/// Min and max of the usable values (finite, and positive when `log`).
pub(crate) fn data_range<I: IntoIterator<Item = f64>>(values: I, log: bool) -> Option<(f64, f64)> {
    values
        .into_iter()
        .filter(|v| usable(*v, log))
        .fold(None, |acc, v| match acc {
            None => Some((v, v)),
            Some((lo, hi)) => Some((lo.min(v), hi.max(v))),
        })
}

/// Whether `v` can be placed on a (log) axis.
pub(crate) fn usable(v: f64, log: bool) -> bool {
    v.is_finite() && (!log || v > 0.0)
}

/// Pads `[lo, hi]` by `pad` of its span (in log10 units on log axes).
pub(crate) fn pad_range(lo: f64, hi: f64, log: bool, pad: f64) -> (f64, f64) {
    let (lo, hi) = widen(lo, hi, log);
    if log {
        let span = hi.log10() - lo.log10();
        let f = 10f64.powf(span * pad);
        (lo / f, hi * f)
    } else {
        let span = hi - lo;
        (lo - span * pad, hi + span * pad)
    }
}

/// Gives a zero-width range some extent.
fn widen(lo: f64, hi: f64, log: bool) -> (f64, f64) {
    if hi > lo {
        (lo, hi)
    } else if log {
        (lo / 2.0, lo * 2.0)
    } else {
        let d = if lo == 0.0 { 1.0 } else { lo.abs() * 0.1 };
        (lo - d, lo + d)
    }
}

/// Smallest `m * 10^k` (m from `mantissas`) that is `>= raw`.
fn nice_step(raw: f64, mantissas: &[f64]) -> f64 {
    let raw = if raw > 0.0 && raw.is_finite() {
        raw
    } else {
        1.0
    };
    let mag = 10f64.powf(raw.log10().floor());
    mantissas
        .iter()
        .map(|m| m * mag)
        .find(|s| *s >= raw * (1.0 - 1e-9))
        .unwrap_or(10.0 * mag)
}

/// Multiples of `step` inside `[lo, hi]` (snapped to avoid 0.30000000000000004).
fn multiples(lo: f64, hi: f64, step: f64) -> Vec<f64> {
    let first = (lo / step - 1e-9).ceil() as i64;
    let last = (hi / step + 1e-9).floor() as i64;
    if last < first || last - first > 10_000 {
        return Vec::new();
    }
    (first..=last).map(|i| i as f64 * step).collect()
}

/// Decimals needed to print multiples of `step` exactly.
fn decimals_for(step: f64) -> usize {
    (0..=12)
        .find(|d| {
            let s = step * 10f64.powi(*d as i32);
            (s - s.round()).abs() < 1e-6 * s.abs().max(1.0)
        })
        .unwrap_or(12)
}

/// Decade majors when at least `min_decades` fall inside (else 1-2-5, else
/// 1..9 ones) and 1..9 minors.
fn log_ticks(lo: f64, hi: f64, min_decades: usize) -> (Vec<f64>, Vec<f64>) {
    let k0 = lo.log10().floor() as i32 - 1;
    let k1 = hi.log10().ceil() as i32 + 1;
    let within = |v: &f64| *v >= lo * (1.0 - 1e-9) && *v <= hi * (1.0 + 1e-9);
    let with_mantissas = |ms: &[f64]| -> Vec<f64> {
        (k0..=k1)
            .flat_map(|k| ms.iter().map(move |m| m * 10f64.powi(k)))
            .filter(within)
            .collect()
    };
    let all: Vec<f64> = with_mantissas(&[1.0, 2.0, 3.0, 4.0, 5.0, 6.0, 7.0, 8.0, 9.0]);
    let mut major = with_mantissas(&[1.0]);
    if major.len() < min_decades.max(2) {
        major = with_mantissas(&[1.0, 2.0, 5.0]);
    }
    if major.len() < 2 {
        major = all.clone();
    }
    if major.len() < 2 {
        // Less than a factor of 2 wide: fall back to linear-looking ticks.
        let step = nice_step((hi - lo) / 4.0, &[1.0, 2.0, 2.5, 5.0]);
        major = multiples(lo, hi, step);
    }
    (major, all)
}

/// Label of a log-axis tick: plain decimal for 1e-4..1e5, else `1e7` style.
fn log_label(v: f64) -> String {
    if v <= 0.0 || !v.is_finite() {
        return String::new();
    }
    let k = v.log10().floor() as i32;
    let mantissa = v / 10f64.powi(k);
    if (-4..=5).contains(&k) {
        // Enough decimals for the mantissa's digits at this magnitude.
        let mdec = decimals_for(mantissa);
        let d = (mdec as i32 - k).max(0) as usize;
        format!("{v:.d$}")
    } else {
        let mdec = decimals_for(mantissa);
        format!("{mantissa:.mdec$}e{k}")
    }
}

/// Label of a linear tick with `decimals` decimals (`-0` printed as `0`),
/// scientific notation for very large or small magnitudes.
fn lin_label(v: f64, decimals: usize) -> String {
    if v == 0.0 {
        return format!("{:.decimals$}", 0.0);
    }
    if v.abs() >= 1e6 || decimals > 6 {
        let k = v.abs().log10().floor() as i32;
        let m = v / 10f64.powi(k);
        let mdec = decimals_for((m * 1e3).round() / 1e3).min(3);
        return format!("{m:.mdec$}e{k}");
    }
    format!("{v:.decimals$}")
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn log_axis_has_decade_majors() {
        let a = Axis::frequency(0.5, 50.0, true);
        assert_eq!(a.major(), &[1.0, 10.0]);
        let a = Axis::new(0.5, 50.0, true);
        assert_eq!(a.major(), &[0.5, 1.0, 2.0, 5.0, 10.0, 20.0, 50.0]);
        assert_eq!(a.label(1.0), "1");
        assert_eq!(a.label(10.0), "10");
        let b = Axis::new(0.05, 200.0, true);
        let labels: Vec<String> = b.major().iter().map(|v| b.label(*v)).collect();
        assert_eq!(labels, ["0.1", "1", "10", "100"]);
    }

    #[test]
    fn short_log_axis_uses_125() {
        let a = Axis::new(3.0, 30.0, true);
        let labels: Vec<String> = a.major().iter().map(|v| a.label(*v)).collect();
        assert_eq!(labels, ["5", "10", "20"]);
    }

    #[test]
    fn linear_ticks_are_nice() {
        let a = Axis::new(0.0, 1.0, false);
        let labels: Vec<String> = a.major().iter().map(|v| a.label(*v)).collect();
        assert_eq!(labels, ["0.0", "0.2", "0.4", "0.6", "0.8", "1.0"]);
        let steps = [15.0, 30.0, 45.0, 90.0];
        let p = Axis::linear_with_steps(-180.0, 10.0, &steps, 7);
        assert_eq!(
            p.major(),
            &[-180.0, -150.0, -120.0, -90.0, -60.0, -30.0, 0.0]
        );
        let p = Axis::linear_with_steps(-180.0, 10.0, &steps, 5);
        assert_eq!(p.major(), &[-180.0, -135.0, -90.0, -45.0, 0.0]);
    }

    #[test]
    fn map_is_monotone_and_clamped() {
        let a = Axis::new(1.0, 100.0, true);
        assert_eq!(a.map(&1.0, (0, 100)), 0);
        assert_eq!(a.map(&10.0, (0, 100)), 50);
        assert_eq!(a.map(&100.0, (0, 100)), 100);
        assert_eq!(a.map(&0.0, (0, 100)), -1000);
    }
}
