//! The per-lane parameters of a block, structure of arrays, and the branch-free forms of the
//! model's characteristics that the kernel evaluates.
//!
//! **Piecewise-linear curves as hinges.** A table `y(x)` through `x_0 < … < x_{n-1}`, continued
//! with its end slopes, is written about the segment `a` that holds `x = 0` (the static point of
//! a spring about equilibrium, rest for a damper):
//!
//! ```text
//! y(x) = c + s_a x + Σ_{k>a} (s_k - s_{k-1}) max(x, x_k) + Σ_{1≤k≤a} (s_{k-1} - s_k) min(x, x_k)
//! c    = y_a - s_a x_a - Σ_{k>a} (s_k - s_{k-1}) x_k - Σ_{1≤k≤a} (s_{k-1} - s_k) x_k
//! ```
//!
//! with `s_j` the slope of segment `j` (N/m or N s/m). Each hinge is one `max`/`min` and one
//! fused multiply-add: no search, no branch, no gather. It equals the reference's
//! `y_i + (y_{i+1} - y_i)(x - x_i)/(x_{i+1} - x_i)` to rounding (an absolute error of a few
//! `ε Σ |Δs_k x_k|`, 1e-13 N for the default damper).
//!
//! Missing parts are neutral values, not branches: a missing bump stop has gap `+∞` (so its
//! `max(x - gap, 0)` is exactly 0), a bonded tire clamps at `-∞` instead of `-W`.

use super::lanes::{Real, MAX_FRICTION_SCALE};
use crate::model::{DamperCurve, SpringCurve, System};

/// Which kernel a variant needs. P0 is the simple model (linear spring without stops,
/// linear or bilinear damper, no hysteresis or friction); P1 the general one.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub struct Profile {
    /// General model (tables, stops, hysteresis, friction).
    pub general: bool,
    /// Hysteresis lag on (general only).
    pub hysteresis: bool,
    /// Dry friction on (general only).
    pub friction: bool,
    /// Tire damping term evaluated (always in the general model).
    pub tire_damping: bool,
}

impl Profile {
    /// The profile of a system, or `None` when the block engine does not model it (the
    /// adjustable damper and its control), so that the job falls back to the scalar engine.
    pub fn of(sys: &System<f64>) -> Option<Profile> {
        if sys.damper.control.is_some() {
            return None;
        }
        let hysteresis = sys.damper.hysteresis.is_some();
        let friction = sys.damper.friction.is_some();
        let simple_damper = matches!(
            sys.damper.curve,
            DamperCurve::Linear { .. } | DamperCurve::Bilinear { .. }
        );
        if matches!(sys.damper.curve, DamperCurve::Adjustable { .. }) {
            return None;
        }
        let s = &sys.spring;
        let simple_spring = matches!(s.curve, SpringCurve::Linear { .. })
            && s.bump_stop.is_none()
            && s.hard_limit.is_none()
            && s.rebound_stop.is_none()
            && s.offset == 0.0;
        if simple_spring && simple_damper && !hysteresis && !friction {
            Some(Profile {
                general: false,
                hysteresis: false,
                friction: false,
                tire_damping: sys.tire.damping != 0.0,
            })
        } else {
            Some(Profile {
                general: true,
                hysteresis,
                friction,
                tire_damping: true,
            })
        }
    }
}

/// A curve as hinges (see the module docs), in f64 before it is rounded to the lane type.
#[derive(Debug, Clone, PartialEq)]
pub struct Hinges {
    /// Slope of the anchor segment `s_a`.
    pub slope: f64,
    /// Constant `c`.
    pub constant: f64,
    /// `(x_k, Δs_k)` entering with `max(x, x_k)`.
    pub right: Vec<(f64, f64)>,
    /// `(x_k, Δs_k)` entering with `min(x, x_k)`.
    pub left: Vec<(f64, f64)>,
}

impl Hinges {
    /// A straight line `y = s x`.
    pub fn line(slope: f64) -> Self {
        Self {
            slope,
            constant: 0.0,
            right: vec![],
            left: vec![],
        }
    }

    /// The hinge form of the table through `(x, y)` (strictly increasing `x`, end slopes
    /// continued), anchored at the segment the reference evaluates at `x = 0`. Points where
    /// the slope does not change (to 16 ulp) give no hinge.
    pub fn table(x: &[f64], y: &[f64]) -> Self {
        let n = x.len();
        let s: Vec<f64> = (0..n - 1)
            .map(|j| (y[j + 1] - y[j]) / (x[j + 1] - x[j]))
            .collect();
        let a = x.partition_point(|&xi| xi <= 0.0).clamp(1, n - 1) - 1;
        // A point between two segments whose slopes agree to rounding (the table's points lie
        // on one line there, as in a digressive damper table given at round velocities) is no
        // hinge: its `Δs`, a few ulp of the slope, would add two operations to every
        // evaluation and change the curve by less than the rounding of the sum itself.
        let collinear =
            |d: f64, k: usize| d.abs() <= 16.0 * f64::EPSILON * s[k].abs().max(s[k - 1].abs());
        let mut c = y[a] - s[a] * x[a];
        let mut right = vec![];
        let mut left = vec![];
        for k in a + 1..n - 1 {
            let d = s[k] - s[k - 1];
            if !collinear(d, k) {
                right.push((x[k], d));
                c -= d * x[k];
            }
        }
        for k in 1..=a {
            let d = s[k - 1] - s[k];
            if !collinear(d, k) {
                left.push((x[k], d));
                c -= d * x[k];
            }
        }
        Self {
            slope: s[a],
            constant: c,
            right,
            left,
        }
    }

    /// The symmetric bilinear damper `c_h v + (c_l - c_h) clamp(v, ±v_k)`: slope `c_l` inside the
    /// knee, hinges of `c_h - c_l` at `±v_k`; the constants cancel exactly.
    pub fn bilinear(c_low: f64, c_high: f64, knee: f64) -> Self {
        let d = c_high - c_low;
        Self {
            slope: c_low,
            constant: 0.0,
            right: vec![(knee, d)],
            left: vec![(-knee, d)],
        }
    }

    /// Reference evaluation (f64, in the hinge form): for tests.
    pub fn eval(&self, x: f64) -> f64 {
        let mut y = self.constant + self.slope * x;
        for &(xk, d) in &self.right {
            y += d * x.max(xk);
        }
        for &(xk, d) in &self.left {
            y += d * x.min(xk);
        }
        y
    }
}

/// Hinges of `N` lanes: lane `i` of entry `h` is the `h`-th hinge of that lane's curve; lanes
/// with fewer hinges are padded with `Δs = 0` (which adds exactly zero).
#[derive(Debug, Clone)]
pub struct LaneHinges<E, const N: usize> {
    /// Anchor slopes.
    pub slope: [E; N],
    /// Constants.
    pub constant: [E; N],
    /// Right hinges: break points `x_k` and slope changes.
    pub right: Vec<([E; N], [E; N])>,
    /// Left hinges.
    pub left: Vec<([E; N], [E; N])>,
    /// The same curve as segments, where every lane has it and it has enough hinges
    /// ([`Segments::of`]).
    pub segments: Option<Box<Segments<E>>>,
}

/// A piecewise-linear curve of `K` break points (`LOOKUP_MIN_HINGES <= K <= 15`) as its
/// `K + 1` segments `y = a_i x + b_i`, for a branch-free binary search of 4 table look-ups
/// (`vpermt2pd`) instead of a hinge sum of `2 K` operations: `i` is the number of break
/// points below `x`, found by testing the sorted points `B` (padded with `+∞` to 16) at `7`,
/// `i + 3`, `i + 1`, `i`. The look-up tables are `B` shifted for each step.
#[derive(Debug, Clone, PartialEq)]
pub struct Segments<E> {
    /// `B_7`.
    pub b7: E,
    /// `B_{j+3}` (second step, `j` in 0, 8).
    pub b3: [E; 16],
    /// `B_{j+1}` (third step, `j` in 0, 4, 8, 12).
    pub b1: [E; 16],
    /// `B_j` (last step).
    pub b0: [E; 16],
    /// Slopes `a_i`.
    pub slope: [E; 16],
    /// Intercepts `b_i`.
    pub intercept: [E; 16],
}

/// Hinge sums of fewer break points stay sums: the search costs about 14 operations, a sum of
/// `K` hinges `2 K + 2`.
pub const LOOKUP_MIN_HINGES: usize = 7;

impl<E: Real> Segments<E> {
    /// The segments of lane 0's curve of `h`, if every lane has the same curve and it has
    /// `LOOKUP_MIN_HINGES` to 15 break points. The slopes and intercepts are those of the
    /// hinge form in f64 (each segment's `s_a + Σ Δs` and `c + Σ Δs x_k`), rounded once.
    pub fn of<const N: usize>(h: &LaneHinges<E, N>) -> Option<Self> {
        let same = |a: &[E; N]| {
            a.iter()
                .all(|x| x.to_f64().to_bits() == a[0].to_f64().to_bits())
        };
        let uniform = same(&h.slope)
            && same(&h.constant)
            && h.right
                .iter()
                .chain(&h.left)
                .all(|(x, d)| same(x) && same(d));
        let k = h.right.len() + h.left.len();
        if !uniform || !(LOOKUP_MIN_HINGES..=15).contains(&k) {
            return None;
        }
        let right: Vec<(f64, f64)> = h
            .right
            .iter()
            .map(|(x, d)| (x[0].to_f64(), d[0].to_f64()))
            .collect();
        let left: Vec<(f64, f64)> = h
            .left
            .iter()
            .map(|(x, d)| (x[0].to_f64(), d[0].to_f64()))
            .collect();
        let mut b: Vec<f64> = right.iter().chain(&left).map(|p| p.0).collect();
        b.sort_by(f64::total_cmp);
        if b.windows(2).any(|w| w[0] >= w[1]) || b.iter().any(|x| !x.is_finite()) {
            return None;
        }
        let (s0, c0) = (h.slope[0].to_f64(), h.constant[0].to_f64());
        let mut slope = [E::ZERO; 16];
        let mut intercept = [E::ZERO; 16];
        for i in 0..=k {
            // a point inside segment i: above b[i-1], below b[i]
            let x = match (i.checked_sub(1).map(|j| b[j]), b.get(i)) {
                (None, Some(&hi)) => hi - 1.0,
                (Some(lo), Some(&hi)) => 0.5 * (lo + hi),
                (Some(lo), None) => lo + 1.0,
                (None, None) => 0.0,
            };
            let (mut a, mut c) = (s0, c0);
            for &(xk, d) in &right {
                if x > xk {
                    a += d;
                } else {
                    c += d * xk;
                }
            }
            for &(xk, d) in &left {
                if x < xk {
                    a += d;
                } else {
                    c += d * xk;
                }
            }
            slope[i] = E::from_f64(a);
            intercept[i] = E::from_f64(c);
        }
        let at = |j: usize| b.get(j).map_or(E::INFINITY, |&x| E::from_f64(x));
        Some(Self {
            b7: at(7),
            b3: std::array::from_fn(|j| at(j + 3)),
            b1: std::array::from_fn(|j| at(j + 1)),
            b0: std::array::from_fn(at),
            slope,
            intercept,
        })
    }
}

impl<E: Real, const N: usize> LaneHinges<E, N> {
    pub(crate) fn new(h: &[Hinges]) -> Self {
        let nr = h.iter().map(|c| c.right.len()).max().unwrap_or(0);
        let nl = h.iter().map(|c| c.left.len()).max().unwrap_or(0);
        let mut out = Self {
            slope: [E::ZERO; N],
            constant: [E::ZERO; N],
            right: vec![([E::ZERO; N], [E::ZERO; N]); nr],
            left: vec![([E::ZERO; N], [E::ZERO; N]); nl],
            segments: None,
        };
        for (i, c) in h.iter().enumerate() {
            out.slope[i] = E::from_f64(c.slope);
            out.constant[i] = E::from_f64(c.constant);
            for (k, &(x, d)) in c.right.iter().enumerate() {
                out.right[k].0[i] = E::from_f64(x);
                out.right[k].1[i] = E::from_f64(d);
            }
            for (k, &(x, d)) in c.left.iter().enumerate() {
                out.left[k].0[i] = E::from_f64(x);
                out.left[k].1[i] = E::from_f64(d);
            }
        }
        out
    }
}

/// Parameters of the `N` lanes of a block, in the lane type `E` (rounded from the f64 system
/// exactly as the scalar engine's `System::cast` rounds them).
#[derive(Debug, Clone)]
pub struct Params<E, const N: usize> {
    /// `1/M` (1/kg).
    pub inv_sprung_mass: [E; N],
    /// `1/m` (1/kg).
    pub inv_unsprung_mass: [E; N],
    /// Static wheel load `W` (N).
    pub wheel_load: [E; N],
    /// Lower clamp of the dynamic tire force: `-W` with lift-off, `-∞` bonded (N).
    pub tire_floor: [E; N],
    /// Tire stiffness `k_t` (N/m).
    pub tire_stiffness: [E; N],
    /// Tire damping `c_t` (N s/m).
    pub tire_damping: [E; N],
    /// Linear spring rate `k` (N/m) (simple profile).
    pub spring_rate: [E; N],
    /// Bilinear damper high-speed coefficient `c_h` (N s/m) (simple profile; linear: `c`).
    pub damper_high: [E; N],
    /// `c_l - c_h` (N s/m) (simple profile; linear: 0).
    pub damper_delta: [E; N],
    /// Knee velocity `v_k` (m/s) (simple profile).
    pub damper_knee: [E; N],
    /// `-v_k` (m/s).
    pub damper_knee_neg: [E; N],
    /// Spring curve as hinges (general profile), in deflection about static (m → N).
    pub spring: LaneHinges<E, N>,
    /// Bump-stop gap about static (m; `+∞` without).
    pub bump_gap: [E; N],
    /// Bump-stop stiffness (N/m).
    pub bump_stiffness: [E; N],
    /// Bump-stop progression (N/m³).
    pub bump_progression: [E; N],
    /// Hard-limit engagement about static (m; `+∞` without).
    pub hard_compression: [E; N],
    /// Hard-limit stiffness (N/m).
    pub hard_stiffness: [E; N],
    /// Rebound-stop engagement about static (m; `-∞` without).
    pub rebound_compression: [E; N],
    /// Minus the rebound-stop stiffness (N/m).
    pub rebound_stiffness_neg: [E; N],
    /// Force subtracted so that the spring force is exactly 0 at static (N).
    pub spring_offset: [E; N],
    /// Damper static characteristic as hinges (general profile): velocity (m/s) → force (N).
    pub damper: LaneHinges<E, N>,
    /// Friction force `F_c` (N).
    pub friction_force: [E; N],
    /// `1/v_ε` of the friction smoothing (s/m), `v_ε` at least `1 / MAX_FRICTION_SCALE`
    /// ([`smoothing_velocity`]).
    pub inv_smoothing_velocity: [E; N],
    /// `|v|` beyond which the friction's `tanh(v / v_ε)` is ±1 in the lane type:
    /// `Real::TANH_CLAMP v_ε` (m/s; 0 without friction).
    pub friction_saturation: [E; N],
    /// Simple profile, per unit sprung mass: `k/M` (1/s²).
    pub s_rate: [E; N],
    /// `c_h/M` (1/s).
    pub s_high: [E; N],
    /// `(c_l - c_h)/M` (1/s).
    pub s_delta: [E; N],
    /// `-k_t/m` (1/s²).
    pub u_tire_neg: [E; N],
    /// `k_t/m` (1/s²).
    pub u_tire: [E; N],
    /// `-c_t/m` (1/s).
    pub u_damping_neg: [E; N],
    /// `c_t/m` (1/s).
    pub u_damping: [E; N],
    /// `-W/m` with lift-off, `-∞` bonded (m/s²).
    pub u_floor: [E; N],
    /// `-M/m` (1).
    pub mass_ratio_neg: [E; N],
    /// `(-M/m - 1) h/2` (s).
    pub half_mass_ratio_neg_m1: [E; N],
    /// `(-M/m - 1) h` (s).
    pub full_mass_ratio_neg_m1: [E; N],
    /// General profile, the stage inputs' relative velocity `w_k = w + c (z̈_m - z̈_M)` as
    /// `w + c ΔF_t / m - c (1/m + 1/M) (F_s + F_d)`: `h/(2m)` (s/kg).
    pub w_tire_half: [E; N],
    /// `h/m` (s/kg).
    pub w_tire_full: [E; N],
    /// `-h/2 (1/m + 1/M)` (s/kg).
    pub w_susp_half: [E; N],
    /// `-h (1/m + 1/M)` (s/kg).
    pub w_susp_full: [E; N],
    /// `-h/2 (1/m + 1/M) F_c`: the friction's `tanh` straight into the next stage's relative
    /// velocity (m/s).
    pub w_fric_half: [E; N],
    /// `-h (1/m + 1/M) F_c` (m/s).
    pub w_fric_full: [E; N],
    /// General profile, the hysteresis lag's stage inputs `F_h + c (hinges(w) - F_h) / τ`:
    /// `h / (2τ)` (1).
    pub lag_half: [E; N],
    /// `h / τ` (1).
    pub lag_full: [E; N],
    /// General profile, the RK4 sums in forces: `z_M' = z_M + h ż_M + (h²/6M) Σ F`:
    /// `h² / (6M)` (s²/kg).
    pub rk4_zs: [E; N],
    /// `ż_M' = ż_M + (h/6M)(F_1 + 2 F_2 + 2 F_3 + F_4)`: `h / (6M)` (s/kg).
    pub rk4_vs: [E; N],
    /// `h² / (6m)` (s²/kg).
    pub rk4_zu: [E; N],
    /// `h / (6m)` (s/kg).
    pub rk4_vu: [E; N],
    /// `F_h' = F_h + (h/6τ)(lag drives)`: `h / (6τ)` (1).
    pub rk4_fh: [E; N],
    /// `-k_t` (N/m).
    pub tire_stiffness_neg: [E; N],
    /// `-c_t` (N s/m).
    pub tire_damping_neg: [E; N],
    /// Bump-contact threshold for the contact statistics: the reference's `in_bump_stop` is
    /// `x > gap || x > hard`, i.e. `x > min(gap, hard)` (m; `+∞` without stops). The kernel's
    /// spring also reads it: at or below it (and above the rebound engagement) every stop's
    /// term is an exact 0, which a chunk with no lane beyond skips.
    pub contact_threshold: [E; N],
}

impl<E: Real, const N: usize> Params<E, N> {
    /// Parameters of `systems` (at most `N`; missing lanes repeat the last system).
    pub fn new(systems: &[&System<f64>], dt: f64) -> Self {
        assert!(!systems.is_empty() && systems.len() <= N);
        let lane = |i: usize| systems[i.min(systems.len() - 1)];
        let c = |v: f64| E::from_f64(v);
        let arr = |f: &dyn Fn(&System<f64>) -> f64| -> [E; N] {
            let mut a = [E::ZERO; N];
            for (i, x) in a.iter_mut().enumerate() {
                *x = c(f(lane(i)));
            }
            a
        };
        let inf = f64::INFINITY;
        let friction_force = |s: &System<f64>| s.damper.friction.map(|f| f.force).unwrap_or(0.0);
        let inv_masses = |s: &System<f64>| s.inv_unsprung_mass + s.inv_sprung_mass;
        let inv_time_constant = |s: &System<f64>| {
            s.damper
                .hysteresis
                .map(|h| 1.0 / h.time_constant)
                .unwrap_or(0.0)
        };
        let (spring_curves, damper_curves) = curves::<N>(&lane);
        let mut p = Self {
            inv_sprung_mass: arr(&|s| s.inv_sprung_mass),
            inv_unsprung_mass: arr(&|s| s.inv_unsprung_mass),
            wheel_load: arr(&|s| s.static_wheel_load),
            tire_floor: arr(&|s| {
                if s.tire.lift_off {
                    -s.static_wheel_load
                } else {
                    -inf
                }
            }),
            tire_stiffness: arr(&|s| s.tire.stiffness),
            tire_damping: arr(&|s| s.tire.damping),
            spring_rate: arr(&|s| match s.spring.curve {
                SpringCurve::Linear { rate } => rate,
                SpringCurve::Table(_) => 0.0,
            }),
            damper_high: arr(&|s| match s.damper.curve {
                DamperCurve::Linear { coefficient } => coefficient,
                DamperCurve::Bilinear { c_high, .. } => c_high,
                _ => 0.0,
            }),
            damper_delta: [E::ZERO; N],
            damper_knee: arr(&|s| match s.damper.curve {
                DamperCurve::Bilinear { v_knee, .. } => v_knee,
                _ => 1.0,
            }),
            damper_knee_neg: [E::ZERO; N],
            spring: LaneHinges::new(&spring_curves),
            bump_gap: arr(&|s| s.spring.bump_stop.map(|b| b.gap).unwrap_or(inf)),
            bump_stiffness: arr(&|s| s.spring.bump_stop.map(|b| b.stiffness).unwrap_or(0.0)),
            bump_progression: arr(&|s| s.spring.bump_stop.map(|b| b.progression).unwrap_or(0.0)),
            hard_compression: arr(&|s| s.spring.hard_limit.map(|h| h.compression).unwrap_or(inf)),
            hard_stiffness: arr(&|s| s.spring.hard_limit.map(|h| h.stiffness).unwrap_or(0.0)),
            rebound_compression: arr(&|s| {
                s.spring.rebound_stop.map(|r| r.compression).unwrap_or(-inf)
            }),
            rebound_stiffness_neg: arr(&|s| {
                s.spring.rebound_stop.map(|r| -r.stiffness).unwrap_or(0.0)
            }),
            spring_offset: [E::ZERO; N],
            damper: LaneHinges::new(&damper_curves),
            friction_force: arr(&friction_force),
            inv_smoothing_velocity: arr(&|s| {
                s.damper
                    .friction
                    .map(|f| 1.0 / smoothing_velocity(f.smoothing_velocity))
                    .unwrap_or(0.0)
            }),
            friction_saturation: arr(&|s| {
                s.damper
                    .friction
                    .map(|f| E::TANH_CLAMP.to_f64() * smoothing_velocity(f.smoothing_velocity))
                    .unwrap_or(0.0)
            }),
            s_rate: arr(&|s| match s.spring.curve {
                SpringCurve::Linear { rate } => rate * s.inv_sprung_mass,
                SpringCurve::Table(_) => 0.0,
            }),
            s_high: arr(&|s| match s.damper.curve {
                DamperCurve::Linear { coefficient } => coefficient * s.inv_sprung_mass,
                DamperCurve::Bilinear { c_high, .. } => c_high * s.inv_sprung_mass,
                _ => 0.0,
            }),
            s_delta: arr(&|s| match s.damper.curve {
                DamperCurve::Bilinear { c_low, c_high, .. } => (c_low - c_high) * s.inv_sprung_mass,
                _ => 0.0,
            }),
            u_tire_neg: arr(&|s| -s.tire.stiffness * s.inv_unsprung_mass),
            u_tire: arr(&|s| s.tire.stiffness * s.inv_unsprung_mass),
            u_damping_neg: arr(&|s| -s.tire.damping * s.inv_unsprung_mass),
            u_damping: arr(&|s| s.tire.damping * s.inv_unsprung_mass),
            u_floor: arr(&|s| {
                if s.tire.lift_off {
                    -s.static_wheel_load * s.inv_unsprung_mass
                } else {
                    -inf
                }
            }),
            mass_ratio_neg: arr(&|s| -s.inv_unsprung_mass / s.inv_sprung_mass),
            half_mass_ratio_neg_m1: [E::ZERO; N],
            full_mass_ratio_neg_m1: [E::ZERO; N],
            w_tire_half: arr(&|s| 0.5 * dt * s.inv_unsprung_mass),
            w_tire_full: arr(&|s| dt * s.inv_unsprung_mass),
            w_susp_half: arr(&|s| -0.5 * dt * inv_masses(s)),
            w_susp_full: arr(&|s| -dt * inv_masses(s)),
            w_fric_half: arr(&|s| -0.5 * dt * inv_masses(s) * friction_force(s)),
            w_fric_full: arr(&|s| -dt * inv_masses(s) * friction_force(s)),
            lag_half: arr(&|s| 0.5 * dt * inv_time_constant(s)),
            lag_full: arr(&|s| dt * inv_time_constant(s)),
            rk4_zs: arr(&|s| dt * dt / 6.0 * s.inv_sprung_mass),
            rk4_vs: arr(&|s| dt / 6.0 * s.inv_sprung_mass),
            rk4_zu: arr(&|s| dt * dt / 6.0 * s.inv_unsprung_mass),
            rk4_vu: arr(&|s| dt / 6.0 * s.inv_unsprung_mass),
            rk4_fh: arr(&|s| dt / 6.0 * inv_time_constant(s)),
            tire_stiffness_neg: arr(&|s| -s.tire.stiffness),
            tire_damping_neg: arr(&|s| -s.tire.damping),
            contact_threshold: arr(&|s| {
                let b = s.spring.bump_stop.map(|b| b.gap).unwrap_or(inf);
                let h = s.spring.hard_limit.map(|h| h.compression).unwrap_or(inf);
                b.min(h)
            }),
        };
        p.derive_in_lane_type(&lane, dt);
        p
    }

    /// The coefficients derived in the lane type, as the reference derives them at run time:
    /// the bilinear slope change `c_l - c_h` (N s/m), the negated knee (m/s), the contact
    /// threshold (m, the smaller of bump-stop gap and hard limit, rounded first) and the
    /// stage increments' mass ratios `h/2 (-m_s/m_u - 1)`, `h (-m_s/m_u - 1)` (s).
    fn derive_in_lane_type<'a>(&mut self, lane: &dyn Fn(usize) -> &'a System<f64>, dt: f64) {
        let c = |v: f64| E::from_f64(v);
        for i in 0..N {
            let sys = lane(i);
            if let DamperCurve::Bilinear { c_low, c_high, .. } = sys.damper.curve {
                self.damper_delta[i] = c(c_low) - c(c_high);
            }
            self.damper_knee_neg[i] = -self.damper_knee[i];
            // The reference's contact test runs in the lane type: compare against the rounded
            // thresholds.
            let b = sys.spring.bump_stop.map(|b| c(b.gap));
            let h = sys.spring.hard_limit.map(|h| c(h.compression));
            self.contact_threshold[i] = match (b, h) {
                (Some(b), Some(h)) => {
                    if b < h {
                        b
                    } else {
                        h
                    }
                }
                (Some(b), None) => b,
                (None, Some(h)) => h,
                (None, None) => E::INFINITY,
            };
        }
        for i in 0..N {
            let r = -lane(i).inv_unsprung_mass / lane(i).inv_sprung_mass - 1.0;
            self.half_mass_ratio_neg_m1[i] = c(0.5 * dt * r);
            self.full_mass_ratio_neg_m1[i] = c(dt * r);
        }
    }
}

/// The spring's and the damper's force curves of each lane as hinge sums (an adjustable
/// damper's is zero here: it runs on the scalar engine).
fn curves<'a, const N: usize>(
    lane: &dyn Fn(usize) -> &'a System<f64>,
) -> (Vec<Hinges>, Vec<Hinges>) {
    let spring: Vec<Hinges> = (0..N)
        .map(|i| {
            let s = &lane(i).spring;
            match &s.curve {
                SpringCurve::Linear { rate } => Hinges::line(*rate),
                SpringCurve::Table(t) => Hinges::table(t.x(), t.y()),
            }
        })
        .collect();
    let damper: Vec<Hinges> = (0..N)
        .map(|i| match &lane(i).damper.curve {
            DamperCurve::Linear { coefficient } => Hinges::line(*coefficient),
            DamperCurve::Bilinear {
                c_low,
                c_high,
                v_knee,
            } => Hinges::bilinear(*c_low, *c_high, *v_knee),
            DamperCurve::Table(t) => Hinges::table(t.x(), t.y()),
            DamperCurve::Adjustable { .. } => Hinges::line(0.0),
        })
        .collect();
    (spring, damper)
}

/// The friction's smoothing velocity `v_ε` (m/s) as the kernel takes it: at least
/// `1 / MAX_FRICTION_SCALE` (1e-30 m/s), so that `|v| / v_ε` stays in the reach of the
/// kernel's `tanh` for every velocity below the runaway limit.
pub fn smoothing_velocity(v_eps: f64) -> f64 {
    v_eps.max(1.0 / MAX_FRICTION_SCALE)
}

#[cfg(test)]
pub(crate) mod tests {
    use super::{Hinges, LaneHinges, Segments};
    use crate::model::PiecewiseLinear;

    /// The damper table of 12 distinct slopes (m/s, N): 11 hinges.
    pub(crate) const DISTINCT_V: [f64; 13] = [
        -1.0, -0.5, -0.3, -0.2, -0.1, -0.05, 0.0, 0.05, 0.1, 0.2, 0.3, 0.5, 1.0,
    ];
    pub(crate) const DISTINCT_F: [f64; 13] = [
        -2000.0, -1150.0, -805.0, -620.0, -325.0, -170.0, 0.0, 120.0, 225.0, 430.0, 560.0, 800.0,
        1390.0,
    ];

    /// [`Segments`] evaluated as the kernel's search does it, in scalar f64.
    pub(crate) fn segment_eval(t: &Segments<f64>, x: f64) -> f64 {
        let mut i = if x > t.b7 { 8 } else { 0 };
        for (b, s) in [(&t.b3, 4), (&t.b1, 2), (&t.b0, 1)] {
            if x > b[i] {
                i += s;
            }
        }
        t.slope[i].mul_add(x, t.intercept[i])
    }

    /// Segments of `h` in every one of 8 lanes.
    pub(crate) fn segments(h: &Hinges) -> Option<Segments<f64>> {
        Segments::of(&LaneHinges::<f64, 8>::new(&vec![h.clone(); 8]))
    }

    #[test]
    fn segments_equal_the_table() {
        let h = Hinges::table(&DISTINCT_V, &DISTINCT_F);
        assert_eq!(h.right.len() + h.left.len(), 11);
        let t = segments(&h).expect("11 hinges in every lane");
        let w = off_table(&DISTINCT_V, &DISTINCT_F, |v| segment_eval(&t, v));
        assert!(w < 1e-14, "segments off the table by {w:e} of its scale");
        // the last step's table is the sorted break points, padded with +inf
        assert_eq!(&t.b0[..11], &DISTINCT_V[1..12]);
        assert!(t.b0[11..].iter().all(|b| *b == f64::INFINITY));
    }

    #[test]
    fn segments_only_for_long_uniform_tables() {
        let h = Hinges::table(&DISTINCT_V, &DISTINCT_F);
        // lanes with different curves keep the hinge sum
        let mut lanes = vec![h.clone(); 8];
        lanes[5].constant += 1.0;
        assert!(Segments::of(&LaneHinges::<f64, 8>::new(&lanes)).is_none());
        // so does a short table (the bench damper: 3 hinges)
        assert!(segments(&Hinges::bilinear(2300.0, 1180.0, 0.2)).is_none());
        assert!(segments(&h).is_some());
    }

    /// `eval` against the reference's interpolation of the table `(x, y)`, on and between the
    /// points and 0.5 beyond both ends: the largest difference (in units of the table's
    /// largest |y|).
    fn off_table(x: &[f64], y: &[f64], eval: impl Fn(f64) -> f64) -> f64 {
        let t = PiecewiseLinear::new(x.to_vec(), y.to_vec());
        let (lo, hi) = (x[0] - 0.5, x[x.len() - 1] + 0.5);
        let scale = y.iter().fold(0.0f64, |m, v| m.max(v.abs()));
        let grid = (0..=40_000).map(|j| lo + (hi - lo) * j as f64 / 40_000.0);
        grid.chain(x.iter().copied())
            .map(|v| (eval(v) - t.eval(v)).abs() / scale)
            .fold(0.0, f64::max)
    }

    /// The hinge form of a table and how far it is off the table ([`off_table`]).
    fn worst(x: &[f64], y: &[f64]) -> (Hinges, f64) {
        let h = Hinges::table(x, y);
        let w = off_table(x, y, |v| h.eval(v));
        (h, w)
    }

    #[test]
    fn collinear_points_give_no_hinge() {
        // the bench maps' damper (m/s, N): 2300 and 1180 N s/m in compression, 3300 and
        // 1700 in rebound, the knees at ±0.2 m/s, given at twelve round velocities
        let v = [
            -1.0, -0.5, -0.3, -0.2, -0.1, -0.05, 0.0, 0.05, 0.1, 0.2, 0.3, 0.5, 1.0,
        ];
        let f = [
            -2020.0, -1170.0, -830.0, -660.0, -330.0, -165.0, 0.0, 115.0, 230.0, 460.0, 578.0,
            814.0, 1404.0,
        ];
        let (h, w) = worst(&v, &f);
        // the knees at ±0.2 and the change of slope at rest
        let mut knots: Vec<f64> = h.right.iter().chain(&h.left).map(|k| k.0).collect();
        knots.sort_by(f64::total_cmp);
        assert_eq!(knots, vec![-0.2, 0.0, 0.2], "{h:?}");
        assert!(w < 1e-14, "hinge form off the table by {w:e}");
        // moved by one part in 1e12, the point at 0.1 m/s is a hinge again, and a second
        // one appears at 0.05 m/s (the segment between them changed slope)
        let mut f2 = f;
        f2[8] *= 1.0 + 1e-12;
        let (h2, w2) = worst(&v, &f2);
        assert_eq!(h2.right.len() + h2.left.len(), 5, "{h2:?}");
        assert!(w2 < 1e-14, "hinge form off the table by {w2:e}");
    }

    #[test]
    fn distinct_slopes_keep_every_hinge() {
        // a spring table (m, N) whose slopes all differ
        let x = [-0.1, -0.05, 0.0, 0.05, 0.10, 0.15, 0.20];
        let y = [-2600.0, -1250.0, 0.0, 1230.0, 2480.0, 3760.0, 5060.0];
        let (h, w) = worst(&x, &y);
        assert_eq!(h.right.len() + h.left.len(), x.len() - 2, "{h:?}");
        assert!(w < 1e-14, "hinge form off the table by {w:e}");
    }
}
