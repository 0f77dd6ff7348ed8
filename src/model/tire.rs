//! The tire: linear stiffness and damping at the contact point, unilateral.
//!
//! Total contact force `F_t = W + k_t (z_r - z_m) + c_t (ż_r - ż_m)`, clamped at zero when
//! `lift_off` is on (the tire cannot pull the wheel down: it leaves the road). `W` is the static
//! wheel load (N). The model integrates the **dynamic** part `ΔF_t = F_t - W`, which with lift-off
//! never falls below `-W`.

use num_traits::Float;

/// Tire parameters.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Tire<T> {
    /// Vertical stiffness `k_t` (N/m).
    pub stiffness: T,
    /// Vertical damping `c_t` (N s/m).
    pub damping: T,
    /// Whether the tire may leave the road (contact force never negative).
    pub lift_off: bool,
}

impl<T: Float> Tire<T> {
    /// Dynamic contact force `ΔF_t` (N) for the tire compression change `dz = z_r - z_m` (m) and
    /// its rate `dv = ż_r - ż_m` (m/s), with static wheel load `w` (N).
    #[inline]
    pub fn dynamic_force(&self, dz: T, dv: T, w: T) -> T {
        let f = self.stiffness * dz + self.damping * dv;
        if self.lift_off {
            f.max(-w)
        } else {
            f
        }
    }

    /// Converts every parameter to another float type.
    pub fn cast<U: Float>(&self) -> Tire<U> {
        Tire {
            stiffness: U::from(self.stiffness).unwrap(),
            damping: U::from(self.damping).unwrap(),
            lift_off: self.lift_off,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn never_pulls() {
        let t = Tire {
            stiffness: 200_000.0,
            damping: 50.0,
            lift_off: true,
        };
        let w = 3000.0;
        assert_eq!(t.dynamic_force(0.001, 0.0, w), 200.0);
        assert_eq!(t.dynamic_force(-0.02, 0.0, w), -w);
        let bonded = Tire {
            lift_off: false,
            ..t
        };
        assert_eq!(bonded.dynamic_force(-0.02, 0.0, w), -4000.0);
    }
}
