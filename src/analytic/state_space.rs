//! State-space form of the linear quarter car and its exact FRF.
//!
//! # State, input, equations
//!
//! State `x = [z_M, z_M', z_m, z_m']ᵀ` (m, m/s, m, m/s), input the road
//! displacement `u = z_r` (m). The tire damper `ct (z_r' - z_m')` makes the
//! road *velocity* `u'` (m/s) act on the wheel as well, so the model is
//! written with a derivative input:
//!
//! ```text
//! x' = A x + B0 u + B1 u'
//! y  = C x + D0 u + D1 u'
//!
//!      ┌                                          ┐        ┌      ┐        ┌      ┐
//!      │  0      1        0            0          │        │  0   │        │  0   │
//! A =  │ -k/M   -c/M      k/M          c/M        │   B0 = │  0   │   B1 = │  0   │
//!      │  0      0        0            1          │        │  0   │        │  0   │
//!      │  k/m    c/m    -(k+kt)/m    -(c+ct)/m    │        │ kt/m │        │ ct/m │
//!      └                                          ┘        └      ┘        └      ┘
//! ```
//!
//! Output rows, in [`Response::ALL`] order (each row of `C` | `D0` | `D1`):
//!
//! ```text
//! sprung_displacement    z_M                 [  1     0     0     0   ] |  0  |  0
//! unsprung_displacement  z_m                 [  0     0     1     0   ] |  0  |  0
//! sprung_acceleration    z_M''               [ -k/M  -c/M   k/M   c/M ] |  0  |  0
//! unsprung_acceleration  z_m''               [  k/m   c/m -(k+kt)/m -(c+ct)/m ] | kt/m | ct/m
//! suspension_deflection  z_m - z_M           [ -1     0     1     0   ] |  0  |  0
//! tire_force             kt(z_r-z_m)+ct(z_r'-z_m') (dynamic part)
//!                                            [  0     0   -kt   -ct   ] |  kt |  ct
//! ```
//!
//! (The acceleration rows are rows 2 and 4 of `[A | B0 | B1]`.)
//!
//! # Frequency response
//!
//! Laplace transform with zero initial state, `s = jω`, `ω = 2π f` (rad/s):
//! `s X = A X + (B0 + s B1) U`, hence
//!
//! ```text
//! X(jω) / U(jω) = (jω I - A)⁻¹ (B0 + jω B1)
//! H(jω) = C (jω I - A)⁻¹ (B0 + jω B1) + D0 + jω D1
//! ```
//!
//! Convention: for a road `z_r(t) = Re{Z e^{jωt}}` the steady-state response
//! is `Re{H(jω) Z e^{jωt}}`; a negative phase is a lag. Per frequency the
//! 4×4 complex system `(jω I - A) x = B0 + jω B1` is solved once by LU with
//! partial pivoting (never an explicit inverse) and all six outputs are read
//! from the same `x`. `jω I - A` is regular for every real ω when the model
//! is valid: at ω = 0 because `det A = k kt / (M m) ≠ 0`, and for ω ≠ 0
//! because a damped model has no eigenvalue on the imaginary axis. (An
//! undamped model, c = ct = 0, is singular exactly at its natural
//! frequencies; there the FRF is infinite and NaN is returned.)
//!
//! # Time-domain use
//!
//! The derivative input can be removed for integrators by `x̃ = x - B1 u`:
//! `x̃' = A x̃ + (B0 + A B1) u`, `y = C x̃ + (D0 + C B1) u + D1 u'`. The FRF is
//! unchanged.

use std::fmt;
use std::str::FromStr;

use nalgebra::{Complex, Matrix4, SMatrix, SVector, Vector4};

use super::linear_model::{AnalyticError, LinearQuarterCar};

/// Number of states (z_M, z_M', z_m, z_m').
pub const N_STATES: usize = 4;
/// Number of responses in [`Response::ALL`].
pub const N_RESPONSES: usize = 6;

/// A response quantity of the quarter car, always per metre of road
/// displacement.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum Response {
    /// Sprung-mass (body) displacement z_M, m/m.
    SprungDisplacement,
    /// Unsprung-mass (wheel) displacement z_m, m/m.
    UnsprungDisplacement,
    /// Sprung-mass acceleration z_M'', (m/s²)/m.
    SprungAcceleration,
    /// Unsprung-mass acceleration z_m'', (m/s²)/m.
    UnsprungAcceleration,
    /// Suspension deflection z_m - z_M, compression positive, m/m.
    /// (The paper uses z_M - z_m: same magnitude, phase differs by π.)
    SuspensionDeflection,
    /// Dynamic tire force kt (z_r - z_m) + ct (z_r' - z_m'), compression
    /// (upward on the wheel) positive, N/m.
    TireForce,
}

impl Response {
    /// The analytic counterpart of a simulated response (`None` for the total tire force and
    /// the damper force, which have no FRF of their own).
    pub fn from_model(r: crate::model::Response) -> Option<Self> {
        use crate::model::Response as M;
        Some(match r {
            M::SprungDisplacement => Response::SprungDisplacement,
            M::UnsprungDisplacement => Response::UnsprungDisplacement,
            M::SprungAcceleration => Response::SprungAcceleration,
            M::UnsprungAcceleration => Response::UnsprungAcceleration,
            M::SuspensionDeflection => Response::SuspensionDeflection,
            M::TireForce => Response::TireForce,
            M::TotalTireForce | M::DamperForce => return None,
        })
    }

    /// All responses, in the order of the rows of `C`, `D0`, `D1`.
    pub const ALL: [Response; N_RESPONSES] = [
        Response::SprungDisplacement,
        Response::UnsprungDisplacement,
        Response::SprungAcceleration,
        Response::UnsprungAcceleration,
        Response::SuspensionDeflection,
        Response::TireForce,
    ];

    /// Row index of this response in `C`, `D0`, `D1` and in [`Response::ALL`].
    pub fn index(self) -> usize {
        match self {
            Response::SprungDisplacement => 0,
            Response::UnsprungDisplacement => 1,
            Response::SprungAcceleration => 2,
            Response::UnsprungAcceleration => 3,
            Response::SuspensionDeflection => 4,
            Response::TireForce => 5,
        }
    }

    /// snake_case name, e.g. `"sprung_displacement"`.
    pub fn name(self) -> &'static str {
        match self {
            Response::SprungDisplacement => "sprung_displacement",
            Response::UnsprungDisplacement => "unsprung_displacement",
            Response::SprungAcceleration => "sprung_acceleration",
            Response::UnsprungAcceleration => "unsprung_acceleration",
            Response::SuspensionDeflection => "suspension_deflection",
            Response::TireForce => "tire_force",
        }
    }

    /// Unit of the FRF (response unit per metre of road), ASCII:
    /// `"m/m"`, `"(m/s^2)/m"` or `"N/m"`.
    pub fn unit(self) -> &'static str {
        match self {
            Response::SprungDisplacement
            | Response::UnsprungDisplacement
            | Response::SuspensionDeflection => "m/m",
            Response::SprungAcceleration | Response::UnsprungAcceleration => "(m/s^2)/m",
            Response::TireForce => "N/m",
        }
    }

    /// Inverse of [`Response::name`].
    pub fn from_name(name: &str) -> Option<Response> {
        Response::ALL.into_iter().find(|r| r.name() == name)
    }
}

impl fmt::Display for Response {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

/// Error of [`Response::from_str`]: the name is none of [`Response::name`].
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[error("unknown response {0:?}")]
pub struct UnknownResponse(pub String);

impl FromStr for Response {
    type Err = UnknownResponse;
    fn from_str(s: &str) -> Result<Self, Self::Err> {
        Response::from_name(s).ok_or_else(|| UnknownResponse(s.to_owned()))
    }
}

/// `x' = A x + B0 u + B1 u'`, `y = C x + D0 u + D1 u'` (see the module docs).
///
/// Units: `A` in 1/s and 1/s² entries (state derivative per state), `B0`
/// in (m/s²)/m, `B1` in (m/s²)/(m/s); rows of `C`, `D0`, `D1` in the units of
/// the response they produce.
#[derive(Debug, Clone, PartialEq)]
pub struct StateSpace {
    /// System matrix, 4×4.
    pub a: Matrix4<f64>,
    /// Road displacement input, 4×1.
    pub b0: Vector4<f64>,
    /// Road velocity input, 4×1.
    pub b1: Vector4<f64>,
    /// Output matrix, 6×4, rows in [`Response::ALL`] order.
    pub c: SMatrix<f64, N_RESPONSES, N_STATES>,
    /// Road displacement feedthrough, 6×1.
    pub d0: SVector<f64, N_RESPONSES>,
    /// Road velocity feedthrough, 6×1.
    pub d1: SVector<f64, N_RESPONSES>,
}

impl StateSpace {
    /// Builds the matrices of `model` (not validated; see
    /// [`LinearQuarterCar::validate`]).
    pub fn new(model: &LinearQuarterCar) -> Self {
        let big_m = model.sprung_mass;
        let m = model.unsprung_mass;
        let k = model.spring_rate;
        let c = model.damping;
        let kt = model.tire_stiffness;
        let ct = model.tire_damping;

        #[rustfmt::skip]
        let a = Matrix4::new(
            0.0,       1.0,       0.0,             0.0,
            -k / big_m, -c / big_m, k / big_m,      c / big_m,
            0.0,       0.0,       0.0,             1.0,
            k / m,     c / m,     -(k + kt) / m,   -(c + ct) / m,
        );
        let b0 = Vector4::new(0.0, 0.0, 0.0, kt / m);
        let b1 = Vector4::new(0.0, 0.0, 0.0, ct / m);

        let mut c_out = SMatrix::<f64, N_RESPONSES, N_STATES>::zeros();
        let mut d0 = SVector::<f64, N_RESPONSES>::zeros();
        let mut d1 = SVector::<f64, N_RESPONSES>::zeros();

        c_out[(Response::SprungDisplacement.index(), 0)] = 1.0;
        c_out[(Response::UnsprungDisplacement.index(), 2)] = 1.0;

        let r = Response::SprungAcceleration.index();
        c_out.set_row(r, &a.row(1));
        d0[r] = b0[1];
        d1[r] = b1[1];

        let r = Response::UnsprungAcceleration.index();
        c_out.set_row(r, &a.row(3));
        d0[r] = b0[3];
        d1[r] = b1[3];

        let r = Response::SuspensionDeflection.index();
        c_out[(r, 0)] = -1.0;
        c_out[(r, 2)] = 1.0;

        let r = Response::TireForce.index();
        c_out[(r, 2)] = -kt;
        c_out[(r, 3)] = -ct;
        d0[r] = kt;
        d1[r] = ct;

        StateSpace {
            a,
            b0,
            b1,
            c: c_out,
            d0,
            d1,
        }
    }

    /// State response `X/U = (jω I - A)⁻¹ (B0 + jω B1)` at `freq_hz` (Hz):
    /// `[z_M, z_M', z_m, z_m']` per metre of road (m/m, (m/s)/m, m/m,
    /// (m/s)/m). All entries NaN where `jω I - A` is singular.
    pub fn state_frf(&self, freq_hz: f64) -> SVector<Complex<f64>, N_STATES> {
        let omega = 2.0 * std::f64::consts::PI * freq_hz;
        match self.solve_refined(omega) {
            Some(x) => SVector::from_fn(|i, _| x[i].to_complex()),
            None => SVector::from_element(Complex::new(f64::NAN, f64::NAN)),
        }
    }

    /// All six responses `H(jω) = C X/U + D0 + jω D1` at `freq_hz` (Hz), in
    /// [`Response::ALL`] order.
    pub fn frf_vector(&self, freq_hz: f64) -> SVector<Complex<f64>, N_RESPONSES> {
        let omega = 2.0 * std::f64::consts::PI * freq_hz;
        let Some(x) = self.solve_refined(omega) else {
            return SVector::from_element(Complex::new(f64::NAN, f64::NAN));
        };
        SVector::<Complex<f64>, N_RESPONSES>::from_fn(|r, _| {
            let mut re = Dd::from(self.d0[r]);
            let mut im = Dd::prod(omega, self.d1[r]);
            for (j, xj) in x.iter().enumerate() {
                let c = self.c[(r, j)];
                if c != 0.0 {
                    re = re.add_prod(c, xj.re);
                    im = im.add_prod(c, xj.im);
                }
            }
            Complex::new(re.to_f64(), im.to_f64())
        })
    }

    /// Solves `(jω I - A) x = B0 + jω B1` by complex LU with partial
    /// pivoting, followed by iterative refinement with residuals in
    /// double-double arithmetic; the solution is kept as double-double.
    ///
    /// Why: the components of `x` differ by orders of magnitude (at 100 Hz
    /// `z_M` is ~1e-5 of `z_m'`), and a normwise backward-stable LU alone
    /// gives `z_M` only to ~1e-10 relative there; the acceleration and
    /// tire-force rows of `C` cancel heavily at low frequency (terms ~k/M,
    /// result ~ω²). Refinement makes `x` accurate componentwise, and the
    /// double-double output sum keeps that accuracy in `y`.
    fn solve_refined(&self, omega: f64) -> Option<[CDd; N_STATES]> {
        // (jω I - A)_{ij} = (re, im)
        let entry = |i: usize, j: usize| -> (f64, f64) {
            (-self.a[(i, j)], if i == j { omega } else { 0.0 })
        };
        let lhs = Matrix4::<Complex<f64>>::from_fn(|i, j| {
            let (re, im) = entry(i, j);
            Complex::new(re, im)
        });
        let lu = lhs.lu();
        let rhs_dd: [CDd; N_STATES] = std::array::from_fn(|i| CDd {
            re: Dd::from(self.b0[i]),
            im: Dd::prod(omega, self.b1[i]),
        });
        let rhs = SVector::<Complex<f64>, N_STATES>::from_fn(|i, _| rhs_dd[i].to_complex());
        let x0 = lu.solve(&rhs)?;
        if x0.iter().any(|v| !v.re.is_finite() || !v.im.is_finite()) {
            return None;
        }
        let mut x: [CDd; N_STATES] = std::array::from_fn(|i| CDd {
            re: Dd::from(x0[i].re),
            im: Dd::from(x0[i].im),
        });
        for _ in 0..REFINEMENT_STEPS {
            let r = SVector::<Complex<f64>, N_STATES>::from_fn(|i, _| {
                let mut re = rhs_dd[i].re;
                let mut im = rhs_dd[i].im;
                for (j, xj) in x.iter().enumerate() {
                    let (lr, li) = entry(i, j);
                    // (lr + j li)(xr + j xi) = (lr xr - li xi) + j (lr xi + li xr)
                    if lr != 0.0 {
                        re = re.add_prod(-lr, xj.re);
                        im = im.add_prod(-lr, xj.im);
                    }
                    if li != 0.0 {
                        re = re.add_prod(li, xj.im);
                        im = im.add_prod(-li, xj.re);
                    }
                }
                Complex::new(re.to_f64(), im.to_f64())
            });
            let dx = lu.solve(&r)?;
            for (xi, d) in x.iter_mut().zip(dx.iter()) {
                xi.re = xi.re.add(Dd::from(d.re));
                xi.im = xi.im.add(Dd::from(d.im));
            }
        }
        Some(x)
    }

    /// One response `H(jω)` at `freq_hz` (Hz), in [`Response::unit`].
    pub fn frf(&self, response: Response, freq_hz: f64) -> Complex<f64> {
        self.frf_vector(freq_hz)[response.index()]
    }
}

/// Complex FRF `H(j 2π freq_hz)` of `response` (unit [`Response::unit`]) at
/// `freq_hz` (Hz), exact for the linear model.
///
/// The model is not validated here (call [`LinearQuarterCar::validate`]);
/// a singular `jω I - A` gives NaN.
pub fn frf(model: &LinearQuarterCar, response: Response, freq_hz: f64) -> Complex<f64> {
    StateSpace::new(model).frf(response, freq_hz)
}

/// All six FRFs at each of `freqs_hz` (Hz). One LU per frequency.
pub fn frf_all(model: &LinearQuarterCar, freqs_hz: &[f64]) -> AnalyticFrf {
    let ss = StateSpace::new(model);
    let mut values: [Vec<Complex<f64>>; N_RESPONSES] =
        std::array::from_fn(|_| Vec::with_capacity(freqs_hz.len()));
    for &f in freqs_hz {
        let h = ss.frf_vector(f);
        for (r, v) in values.iter_mut().enumerate() {
            v.push(h[r]);
        }
    }
    AnalyticFrf {
        freq_hz: freqs_hz.to_vec(),
        values,
    }
}

/// FRFs of all responses on a frequency grid.
#[derive(Debug, Clone, PartialEq)]
pub struct AnalyticFrf {
    /// Frequencies, Hz.
    pub freq_hz: Vec<f64>,
    /// `values[r.index()][i]` = H of response `r` at `freq_hz[i]`, unit
    /// [`Response::unit`].
    pub values: [Vec<Complex<f64>>; N_RESPONSES],
}

impl AnalyticFrf {
    /// Complex values of one response, one per frequency.
    pub fn response(&self, response: Response) -> &[Complex<f64>] {
        &self.values[response.index()]
    }

    /// Gain |H| in [`Response::unit`], one per frequency.
    pub fn gain(&self, response: Response) -> Vec<f64> {
        self.response(response).iter().map(|h| h.norm()).collect()
    }

    /// Phase arg H in rad, wrapped to (-π, π], one per frequency.
    pub fn phase_rad(&self, response: Response) -> Vec<f64> {
        self.response(response).iter().map(|h| h.arg()).collect()
    }

    /// Phase in rad, unwrapped along frequency ([`unwrap_phase`] of
    /// [`AnalyticFrf::phase_rad`]). Meaningful when `freq_hz` is sorted and
    /// fine enough that the true phase moves by less than π between points.
    pub fn phase_unwrapped_rad(&self, response: Response) -> Vec<f64> {
        unwrap_phase(&self.phase_rad(response))
    }
}

/// Unwraps a phase sequence (rad): adds multiples of 2π so that successive
/// values differ by at most π. The first value is kept as is; NaN values are
/// passed through and do not disturb the offsets of later values.
pub fn unwrap_phase(phase_rad: &[f64]) -> Vec<f64> {
    use std::f64::consts::{PI, TAU};
    let mut out = Vec::with_capacity(phase_rad.len());
    let mut offset = 0.0;
    let mut prev: Option<f64> = None;
    for &p in phase_rad {
        if p.is_nan() {
            out.push(p);
            continue;
        }
        if let Some(q) = prev {
            let d = p - q;
            if d.abs() > PI {
                offset -= TAU * (d / TAU).round();
            }
        }
        prev = Some(p);
        out.push(p + offset);
    }
    out
}

/// Checks the model and returns its state space ([`StateSpace::new`] after
/// [`LinearQuarterCar::validate`]).
pub fn validated_state_space(model: &LinearQuarterCar) -> Result<StateSpace, AnalyticError> {
    model.validate()?;
    Ok(StateSpace::new(model))
}

/// Iterative-refinement steps after the first LU solve. Two bring the
/// state to full double precision for any valid model in 0.01-1000 Hz.
const REFINEMENT_STEPS: usize = 2;

/// Unevaluated sum `hi + lo` of two doubles (double-double), ~32 digits.
#[derive(Debug, Clone, Copy)]
struct Dd {
    hi: f64,
    lo: f64,
}

impl Dd {
    fn from(x: f64) -> Dd {
        Dd { hi: x, lo: 0.0 }
    }

    /// Exact product `a b` (FMA error term).
    fn prod(a: f64, b: f64) -> Dd {
        let p = a * b;
        Dd {
            hi: p,
            lo: a.mul_add(b, -p),
        }
    }

    fn add(self, o: Dd) -> Dd {
        // Knuth two-sum of the high parts, then fold in the low parts.
        let s = self.hi + o.hi;
        let bb = s - self.hi;
        let e = (self.hi - (s - bb)) + (o.hi - bb) + self.lo + o.lo;
        let hi = s + e;
        Dd {
            hi,
            lo: e - (hi - s),
        }
    }

    /// `self + a x`.
    fn add_prod(self, a: f64, x: Dd) -> Dd {
        let mut p = Dd::prod(a, x.hi);
        p.lo += a * x.lo;
        self.add(p)
    }

    fn to_f64(self) -> f64 {
        self.hi + self.lo
    }
}

/// Complex double-double.
#[derive(Debug, Clone, Copy)]
struct CDd {
    re: Dd,
    im: Dd,
}

impl CDd {
    fn to_complex(self) -> Complex<f64> {
        Complex::new(self.re.to_f64(), self.im.to_f64())
    }
}
