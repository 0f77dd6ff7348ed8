//! A pure sine `z_r = A sin(2π f t + φ)`.

use crate::model::Road;
use std::f64::consts::TAU;

/// Sine road input.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Sine {
    /// Amplitude `A` (m).
    pub amplitude: f64,
    /// Frequency `f` (Hz).
    pub frequency: f64,
    /// Phase at `t = 0` (rad).
    pub phase: f64,
}

impl Sine {
    /// Displacement (m) and velocity (m/s) at `t` (s). The angle is reduced modulo one period
    /// in cycles (`frac(f t)`) before the multiplication by 2π, which keeps full precision at
    /// large `t`.
    #[inline]
    pub fn eval(&self, t: f64) -> Road<f64> {
        let cycles = self.frequency * t;
        let ang = TAU * (cycles - cycles.floor()) + self.phase;
        let (s, c) = ang.sin_cos();
        Road {
            z: self.amplitude * s,
            v: self.amplitude * TAU * self.frequency * c,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn velocity_is_the_derivative() {
        let s = Sine {
            amplitude: 0.01,
            frequency: 3.3,
            phase: 0.2,
        };
        for &t in &[0.0, 1.234, 599.9] {
            let h = 1e-6;
            let fd = (s.eval(t + h).z - s.eval(t - h).z) / (2.0 * h);
            assert!((s.eval(t).v - fd).abs() < 1e-7);
        }
    }
}
