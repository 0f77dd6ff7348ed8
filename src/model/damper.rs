//! The shock absorber: linear, bilinear, asymmetric table or adjustable (two tables blended by a
//! control signal), each with switchable hysteresis and dry friction.
//!
//! Coordinates: `v` is the damper's **compression velocity** (m/s, positive when the suspension
//! compresses, negative in rebound); the force (N) is positive when it resists compression
//! (pushes the masses apart). Rebound forces are therefore negative.
//!
//! The force is `F = F_v + F_f` with
//! - the viscous (static-characteristic) part `F_s(v)` either used directly, `F_v = F_s(v)`, or
//!   through a first-order **hysteresis** lag with time constant `τ`:
//!   `dF_v/dt = (F_s(v) - F_v) / τ` (one extra state),
//! - the **dry friction** `F_f = F_c tanh(v / v_ε)` (smoothed Coulomb).

use super::table::PiecewiseLinear;
use num_traits::Float;

/// Static force-velocity characteristic `F_s(v)`.
#[derive(Debug, Clone, PartialEq)]
pub enum DamperCurve<T> {
    /// `F = c v`, `c` in N s/m.
    Linear {
        /// Damping coefficient (N s/m).
        coefficient: T,
    },
    /// Symmetric bilinear (the paper's model): slope `c_low` for `|v| <= v_knee`, `c_high` above,
    /// continuous at the knee.
    Bilinear {
        /// Low-speed coefficient (N s/m).
        c_low: T,
        /// High-speed coefficient (N s/m).
        c_high: T,
        /// Knee velocity (m/s).
        v_knee: T,
    },
    /// Asymmetric piecewise-linear table over compression velocity (m/s) to force (N), through
    /// the origin, rebound points at negative velocities, end slopes extrapolated.
    Table(PiecewiseLinear<T>),
    /// Two tables blended by the control state `u` in [0, 1]: `F = (1 - u) F_soft + u F_firm`.
    Adjustable {
        /// Characteristic at `u = 0`.
        soft: PiecewiseLinear<T>,
        /// Characteristic at `u = 1`.
        firm: PiecewiseLinear<T>,
    },
}

/// First-order force lag.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Hysteresis<T> {
    /// Time constant `τ` (s).
    pub time_constant: T,
}

/// Smoothed Coulomb friction `F_c tanh(v / v_ε)`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Friction<T> {
    /// Friction force `F_c` (N).
    pub force: T,
    /// Smoothing velocity `v_ε` (m/s).
    pub smoothing_velocity: T,
}

/// Control of an adjustable damper: the command steps from `initial` to `command` at
/// `step_time`; the damper follows with a first-order response `du/dt = (u_cmd - u) / τ_r`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Control<T> {
    /// Command before the step and initial state (1, in [0, 1]).
    pub initial: T,
    /// Command after the step (1, in [0, 1]).
    pub command: T,
    /// Time of the command step (s).
    pub step_time: T,
    /// Response time constant `τ_r` of the valve (s).
    pub response_time: T,
}

impl<T: Float> Control<T> {
    /// Commanded blend at time `t` (s).
    #[inline]
    pub fn command_at(&self, t: T) -> T {
        if t >= self.step_time {
            self.command
        } else {
            self.initial
        }
    }
}

/// The complete damper.
#[derive(Debug, Clone, PartialEq)]
pub struct Damper<T> {
    /// Static characteristic.
    pub curve: DamperCurve<T>,
    /// Optional hysteresis lag.
    pub hysteresis: Option<Hysteresis<T>>,
    /// Optional dry friction.
    pub friction: Option<Friction<T>>,
    /// Control of an adjustable damper (ignored by the other curves).
    pub control: Option<Control<T>>,
}

impl<T: Float> Damper<T> {
    /// A plain linear damper (N s/m) without hysteresis or friction.
    pub fn linear(coefficient: T) -> Self {
        Self {
            curve: DamperCurve::Linear { coefficient },
            hysteresis: None,
            friction: None,
            control: None,
        }
    }

    /// Static characteristic `F_s(v)` (N) at compression velocity `v` (m/s) and blend `u`.
    #[inline]
    pub fn static_force(&self, v: T, u: T) -> T {
        match &self.curve {
            DamperCurve::Linear { coefficient } => *coefficient * v,
            DamperCurve::Bilinear {
                c_low,
                c_high,
                v_knee,
            } => {
                // Branch-free: c_high v + (c_low - c_high) clamp(v, -v_knee, v_knee).
                let vc = v.max(-*v_knee).min(*v_knee);
                *c_high * v + (*c_low - *c_high) * vc
            }
            DamperCurve::Table(t) => t.eval(v),
            DamperCurve::Adjustable { soft, firm } => {
                let fs = soft.eval(v);
                fs + u * (firm.eval(v) - fs)
            }
        }
    }

    /// Friction force (N) at compression velocity `v` (m/s).
    #[inline]
    pub fn friction_force(&self, v: T) -> T {
        match &self.friction {
            Some(f) => f.force * (v / f.smoothing_velocity).tanh(),
            None => T::zero(),
        }
    }

    /// Largest slope dF/dv (N s/m) of the static characteristic plus friction: used for the
    /// time-step check.
    pub fn max_slope(&self) -> T {
        let curve = match &self.curve {
            DamperCurve::Linear { coefficient } => *coefficient,
            DamperCurve::Bilinear { c_low, c_high, .. } => c_low.max(*c_high),
            DamperCurve::Table(t) => t.max_slope(),
            DamperCurve::Adjustable { soft, firm } => soft.max_slope().max(firm.max_slope()),
        };
        let fric = self
            .friction
            .map(|f| f.force / f.smoothing_velocity)
            .unwrap_or(T::zero());
        curve + fric
    }

    /// Converts every parameter to another float type.
    pub fn cast<U: Float>(&self) -> Damper<U> {
        let c = |v: T| U::from(v).expect("finite float converts");
        Damper {
            curve: match &self.curve {
                DamperCurve::Linear { coefficient } => DamperCurve::Linear {
                    coefficient: c(*coefficient),
                },
                DamperCurve::Bilinear {
                    c_low,
                    c_high,
                    v_knee,
                } => DamperCurve::Bilinear {
                    c_low: c(*c_low),
                    c_high: c(*c_high),
                    v_knee: c(*v_knee),
                },
                DamperCurve::Table(t) => DamperCurve::Table(t.cast()),
                DamperCurve::Adjustable { soft, firm } => DamperCurve::Adjustable {
                    soft: soft.cast(),
                    firm: firm.cast(),
                },
            },
            hysteresis: self.hysteresis.map(|h| Hysteresis {
                time_constant: c(h.time_constant),
            }),
            friction: self.friction.map(|f| Friction {
                force: c(f.force),
                smoothing_velocity: c(f.smoothing_velocity),
            }),
            control: self.control.map(|k| Control {
                initial: c(k.initial),
                command: c(k.command),
                step_time: c(k.step_time),
                response_time: c(k.response_time),
            }),
        }
    }
}

/// Builds the signed table of an asymmetric damper from datasheet-style positive magnitudes:
/// compression points `(v, F)` and rebound points `(v, F)`, each with `v > 0`, `F >= 0`,
/// increasing. The result runs from the fastest rebound (negative `v`, negative `F`) through the
/// origin to the fastest compression.
pub fn signed_table(
    comp_v: &[f64],
    comp_f: &[f64],
    reb_v: &[f64],
    reb_f: &[f64],
) -> PiecewiseLinear<f64> {
    let mut v = Vec::with_capacity(comp_v.len() + reb_v.len() + 1);
    let mut f = Vec::with_capacity(v.capacity());
    for i in (0..reb_v.len()).rev() {
        v.push(-reb_v[i]);
        f.push(-reb_f[i]);
    }
    v.push(0.0);
    f.push(0.0);
    v.extend_from_slice(comp_v);
    f.extend_from_slice(comp_f);
    PiecewiseLinear::new(v, f)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn bilinear_is_continuous_and_symmetric() {
        let d = Damper {
            curve: DamperCurve::Bilinear {
                c_low: 2800.0,
                c_high: 1440.0,
                v_knee: 0.2,
            },
            hysteresis: None,
            friction: None,
            control: None,
        };
        assert!((d.static_force(0.1, 0.0) - 280.0).abs() < 1e-12);
        assert!((d.static_force(0.2, 0.0) - 560.0).abs() < 1e-12);
        assert!((d.static_force(0.5, 0.0) - (560.0 + 0.3 * 1440.0)).abs() < 1e-9);
        assert!((d.static_force(-0.5, 0.0) + (560.0 + 0.3 * 1440.0)).abs() < 1e-9);
    }

    #[test]
    fn asymmetric_table_signs() {
        let t = signed_table(&[0.2, 1.0], &[460.0, 1400.0], &[0.2, 1.0], &[660.0, 2000.0]);
        let d = Damper {
            curve: DamperCurve::Table(t),
            hysteresis: None,
            friction: Some(Friction {
                force: 40.0,
                smoothing_velocity: 0.005,
            }),
            control: None,
        };
        assert!((d.static_force(0.1, 0.0) - 230.0).abs() < 1e-9);
        assert!((d.static_force(-0.1, 0.0) + 330.0).abs() < 1e-9);
        // extrapolated beyond the last rebound point with the end slope 1340/0.8
        assert!((d.static_force(-1.4, 0.0) + (2000.0 + 0.4 * 1340.0 / 0.8)).abs() < 1e-9);
        assert!((d.friction_force(1.0) - 40.0).abs() < 1e-9);
        assert!((d.friction_force(-0.005) + 40.0 * 1f64.tanh()).abs() < 1e-12);
    }

    #[test]
    fn adjustable_blends() {
        let soft = signed_table(&[1.0], &[1000.0], &[1.0], &[1000.0]);
        let firm = signed_table(&[1.0], &[3000.0], &[1.0], &[3000.0]);
        let d = Damper {
            curve: DamperCurve::Adjustable { soft, firm },
            hysteresis: None,
            friction: None,
            control: None,
        };
        assert!((d.static_force(0.5, 0.25) - (0.75 * 500.0 + 0.25 * 1500.0)).abs() < 1e-9);
    }
}
