//! The suspension spring: a linear rate or a measured table, plus rubber bump stop, hard limit
//! at full compression and an optional rebound stop.
//!
//! Coordinates: `x` is the spring's **compression from its free length** (m, compression
//! positive); the force (N) is positive when it pushes sprung and unsprung mass apart.
//! The total force is the sum of the parts:
//!
//! ```text
//! F(x) = F_curve(x)
//!      + k_b d + k_b3 d³,      d = max(0, x - gap)            (bump stop)
//!      + k_h max(0, x - x_h)                                   (hard limit)
//!      - k_r max(0, x_r - x)                                   (rebound stop)
//! ```

use super::table::PiecewiseLinear;
use num_traits::Float;

/// The main spring characteristic.
#[derive(Debug, Clone, PartialEq)]
pub enum SpringCurve<T> {
    /// `F = k x`, with `k` the rate (N/m).
    Linear {
        /// Rate (N/m).
        rate: T,
    },
    /// Piecewise-linear measured characteristic: compression (m) to force (N).
    Table(PiecewiseLinear<T>),
}

/// Rubber bump stop: engages when compression exceeds `gap` and stiffens progressively.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct BumpStop<T> {
    /// Spring compression at first contact (m, from the spring's free length).
    pub gap: T,
    /// Initial stiffness at contact (N/m).
    pub stiffness: T,
    /// Cubic progression coefficient (N/m³): force `k d + k3 d³` at `d` m into the stop.
    pub progression: T,
}

/// Hard limit at full compression: a very steep linear stop.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct HardLimit<T> {
    /// Spring compression at which the hard limit engages (m, from free length).
    pub compression: T,
    /// Stiffness of the limit (N/m), typically 1e7 or more.
    pub stiffness: T,
}

/// Rebound (extension) stop: engages when compression falls below `compression`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ReboundStop<T> {
    /// Spring compression below which the stop engages (m, from free length; may be negative).
    pub compression: T,
    /// Stiffness of the stop (N/m).
    pub stiffness: T,
}

/// The complete spring: curve and stops, either about the free length (as specified) or, after
/// [`Spring::about`], about the static equilibrium.
#[derive(Debug, Clone, PartialEq)]
pub struct Spring<T> {
    /// Main characteristic.
    pub curve: SpringCurve<T>,
    /// Optional rubber bump stop.
    pub bump_stop: Option<BumpStop<T>>,
    /// Optional hard limit at full compression.
    pub hard_limit: Option<HardLimit<T>>,
    /// Optional rebound stop.
    pub rebound_stop: Option<ReboundStop<T>>,
    /// Force subtracted from the sum (N): zero as specified, the static stop forces after
    /// [`Spring::about`].
    pub offset: T,
}

impl<T: Float> Spring<T> {
    /// A linear spring of rate `rate` (N/m) with no stops.
    pub fn linear(rate: T) -> Self {
        Self {
            curve: SpringCurve::Linear { rate },
            bump_stop: None,
            hard_limit: None,
            rebound_stop: None,
            offset: T::zero(),
        }
    }

    /// Force (N) at compression `x` (m).
    #[inline]
    pub fn force(&self, x: T) -> T {
        let zero = T::zero();
        let mut f = match &self.curve {
            SpringCurve::Linear { rate } => *rate * x,
            SpringCurve::Table(t) => t.eval(x),
        };
        if let Some(b) = &self.bump_stop {
            let d = (x - b.gap).max(zero);
            f = f + d * (b.stiffness + b.progression * d * d);
        }
        if let Some(h) = &self.hard_limit {
            f = f + h.stiffness * (x - h.compression).max(zero);
        }
        if let Some(r) = &self.rebound_stop {
            f = f - r.stiffness * (r.compression - x).max(zero);
        }
        f - self.offset
    }

    /// True when the bump stop (or the hard limit) is in contact at compression `x` (m).
    #[inline]
    pub fn in_bump_stop(&self, x: T) -> bool {
        let b = self.bump_stop.map(|b| x > b.gap).unwrap_or(false);
        let h = self.hard_limit.map(|h| x > h.compression).unwrap_or(false);
        b || h
    }

    /// Tangent stiffness dF/dx (N/m) at compression `x` (m).
    pub fn stiffness(&self, x: T) -> T {
        let three = T::from(3.0).unwrap();
        let mut k = match &self.curve {
            SpringCurve::Linear { rate } => *rate,
            SpringCurve::Table(t) => t.slope(x),
        };
        if let Some(b) = &self.bump_stop {
            if x > b.gap {
                let d = x - b.gap;
                k = k + b.stiffness + three * b.progression * d * d;
            }
        }
        if let Some(h) = &self.hard_limit {
            if x > h.compression {
                k = k + h.stiffness;
            }
        }
        if let Some(r) = &self.rebound_stop {
            if x < r.compression {
                k = k + r.stiffness;
            }
        }
        k
    }

    /// The largest tangent stiffness (N/m) over compressions `[lo, hi]` (m): the end points,
    /// every table break point and stop engagement point inside are checked (stiffness is
    /// piecewise monotonic between them).
    pub fn max_stiffness(&self, lo: T, hi: T) -> T {
        let eps = T::from(1e-9).unwrap();
        let mut xs = vec![lo, hi];
        if let SpringCurve::Table(t) = &self.curve {
            for &x in t.x() {
                xs.push(x - eps);
                xs.push(x + eps);
            }
        }
        if let Some(b) = &self.bump_stop {
            xs.push(b.gap + eps);
        }
        if let Some(h) = &self.hard_limit {
            xs.push(h.compression + eps);
        }
        xs.into_iter()
            .filter(|&x| x >= lo && x <= hi)
            .map(|x| self.stiffness(x))
            .fold(T::zero(), T::max)
    }

    /// The spring expressed about compression `x0` (m): `F'(δ) = F(x0 + δ) - F(x0)`, written so
    /// that small `δ` loses no precision in f32 (the curve and stops are shifted, not offset by a
    /// large static force).
    pub fn about(&self, x0: T) -> Self {
        let curve = match &self.curve {
            SpringCurve::Linear { rate } => SpringCurve::Linear { rate: *rate },
            SpringCurve::Table(t) => SpringCurve::Table(t.shifted(x0, t.eval(x0))),
        };
        let shifted = Self {
            curve,
            bump_stop: self.bump_stop.map(|b| BumpStop {
                gap: b.gap - x0,
                ..b
            }),
            hard_limit: self.hard_limit.map(|h| HardLimit {
                compression: h.compression - x0,
                ..h
            }),
            rebound_stop: self.rebound_stop.map(|r| ReboundStop {
                compression: r.compression - x0,
                ..r
            }),
            offset: T::zero(),
        };
        let offset = shifted.force(T::zero());
        Self { offset, ..shifted }
    }

    /// Converts every parameter to another float type.
    pub fn cast<U: Float>(&self) -> Spring<U> {
        let c = |v: T| U::from(v).expect("finite float converts");
        Spring {
            curve: match &self.curve {
                SpringCurve::Linear { rate } => SpringCurve::Linear { rate: c(*rate) },
                SpringCurve::Table(t) => SpringCurve::Table(t.cast()),
            },
            bump_stop: self.bump_stop.map(|b| BumpStop {
                gap: c(b.gap),
                stiffness: c(b.stiffness),
                progression: c(b.progression),
            }),
            hard_limit: self.hard_limit.map(|h| HardLimit {
                compression: c(h.compression),
                stiffness: c(h.stiffness),
            }),
            rebound_stop: self.rebound_stop.map(|r| ReboundStop {
                compression: c(r.compression),
                stiffness: c(r.stiffness),
            }),
            offset: c(self.offset),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn full() -> Spring<f64> {
        Spring {
            curve: SpringCurve::Table(PiecewiseLinear::new(
                vec![0.0, 0.1, 0.2],
                vec![0.0, 2500.0, 5200.0],
            )),
            bump_stop: Some(BumpStop {
                gap: 0.15,
                stiffness: 30_000.0,
                progression: 2.0e7,
            }),
            hard_limit: Some(HardLimit {
                compression: 0.2,
                stiffness: 1.0e7,
            }),
            rebound_stop: Some(ReboundStop {
                compression: 0.02,
                stiffness: 50_000.0,
            }),
            offset: 0.0,
        }
    }

    #[test]
    fn parts_add_up() {
        let s = full();
        assert!((s.force(0.05) - 1250.0).abs() < 1e-9);
        // 2 cm into the bump stop: table 2500 + 0.07*2700 = 4390 (slope 27000 above 0.1)
        let d: f64 = 0.02;
        let expect = 2500.0 + 0.07 * 27_000.0 + 30_000.0 * d + 2.0e7 * d.powi(3);
        assert!((s.force(0.17) - expect).abs() < 1e-9);
        // below the rebound stop
        assert!((s.force(0.01) - (250.0 - 50_000.0 * 0.01)).abs() < 1e-9);
        assert!(s.in_bump_stop(0.16) && !s.in_bump_stop(0.14));
    }

    #[test]
    fn about_static_is_the_same_curve_shifted() {
        let s = full();
        for &x0 in &[0.05, 0.12, 0.16] {
            let r = s.about(x0);
            for &d in &[-0.05, -0.01, 0.0, 0.013, 0.04, 0.07] {
                let want = s.force(x0 + d) - s.force(x0);
                assert!((r.force(d) - want).abs() < 1e-9, "x0 {x0} d {d}");
            }
        }
    }

    #[test]
    fn stiffness_is_the_derivative() {
        let s = full();
        for &x in &[0.01, 0.05, 0.12, 0.17, 0.21] {
            let h = 1e-7;
            let fd = (s.force(x + h) - s.force(x - h)) / (2.0 * h);
            assert!((s.stiffness(x) - fd).abs() / fd.abs() < 1e-5, "x {x}");
        }
        assert!(s.max_stiffness(0.0, 0.25) > 1.0e7);
    }
}
