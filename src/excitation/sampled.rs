//! A road input tabulated on the integrator's half-step grid, shared between variants.
//!
//! RK4 evaluates the road only at `t = n h/2` (the step start, middle and end), so a signal that
//! is expensive to evaluate (a random road of hundreds of harmonics) is tabulated once at those
//! instants and looked up exactly; between grid points it is interpolated linearly.

use crate::model::Road;

/// Road displacement and velocity on a uniform grid.
#[derive(Debug, Clone, PartialEq)]
pub struct SampledRoad {
    /// Grid spacing (s), half the RK4 step.
    pub spacing: f64,
    /// Displacement (m) at `n · spacing`.
    pub z: Vec<f64>,
    /// Velocity (m/s) at `n · spacing`.
    pub v: Vec<f64>,
    /// Highest frequency of the tabulated signal (Hz).
    pub max_frequency: f64,
    /// Bound on the displacement (m).
    pub max_amplitude: f64,
}

impl SampledRoad {
    /// Displacement (m) and velocity (m/s) at `t` (s): exact on the grid, linear between,
    /// held at the last sample beyond the end.
    #[inline]
    pub fn eval(&self, t: f64) -> Road<f64> {
        let x = t / self.spacing;
        let n = x.round();
        let last = self.z.len() - 1;
        if (x - n).abs() < 1e-6 {
            let i = (n.max(0.0) as usize).min(last);
            return Road {
                z: self.z[i],
                v: self.v[i],
            };
        }
        let i = (x.floor().max(0.0) as usize).min(last - 1);
        let w = (x - i as f64).clamp(0.0, 1.0);
        Road {
            z: self.z[i] + w * (self.z[i + 1] - self.z[i]),
            v: self.v[i] + w * (self.v[i + 1] - self.v[i]),
        }
    }
}
