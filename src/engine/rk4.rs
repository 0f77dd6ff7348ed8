//! The classical fourth-order Runge-Kutta step.
//!
//! ```text
//! k1 = f(t, s)
//! k2 = f(t + h/2, s + h/2 k1)
//! k3 = f(t + h/2, s + h/2 k2)
//! k4 = f(t + h, s + h k3)
//! s' = s + h/6 (k1 + 2 k2 + 2 k3 + k4)
//! ```
//!
//! The road is evaluated once at each of `t`, `t + h/2`, `t + h` (in f64) and handed in.

use crate::model::{Road, State, System, STATE_LEN};
use num_traits::Float;

/// Road input at the three RK4 stages of one step.
#[derive(Debug, Clone, Copy)]
pub struct StepRoad<T> {
    /// At `t`.
    pub start: Road<T>,
    /// At `t + h/2`.
    pub mid: Road<T>,
    /// At `t + h`.
    pub end: Road<T>,
}

#[inline]
fn axpy<T: Float>(s: &State<T>, h: T, k: &State<T>) -> State<T> {
    let mut o = *s;
    for i in 0..STATE_LEN {
        o[i] = s[i] + h * k[i];
    }
    o
}

/// Advances `s` by one step of `h` (s) from time `t` (s).
#[inline]
pub fn step<T: Float>(sys: &System<T>, t: T, h: T, s: &mut State<T>, road: &StepRoad<T>) {
    let half = h * T::from(0.5).unwrap();
    let sixth = h / T::from(6.0).unwrap();
    let two = T::from(2.0).unwrap();
    let k1 = sys.derivative(t, s, road.start);
    let k2 = sys.derivative(t + half, &axpy(s, half, &k1), road.mid);
    let k3 = sys.derivative(t + half, &axpy(s, half, &k2), road.mid);
    let k4 = sys.derivative(t + h, &axpy(s, h, &k3), road.end);
    for i in 0..STATE_LEN {
        s[i] = s[i] + sixth * (k1[i] + two * (k2[i] + k3[i]) + k4[i]);
    }
}
