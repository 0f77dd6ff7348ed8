//! Natural frequencies and damping ratios from the eigenvalues of `A`.
//!
//! The four eigenvalues of the state matrix `A` (rad/s) are the roots of
//! the characteristic polynomial
//!
//! ```text
//! det(s I - A) = [ (M s² + c s + k)(m s² + (c+ct) s + k + kt) - (c s + k)² ] / (M m)
//! ```
//!
//! For an underdamped mode they form a pair `λ, λ̄ = -ζ ωn ± j ωn √(1-ζ²)`,
//! so that
//!
//! ```text
//! ωn = |λ|            (rad/s)   "undamped" natural frequency of the mode
//! ζ  = -Re λ / |λ|              damping ratio
//! ωd = |Im λ| = ωn √(1-ζ²)      damped natural frequency
//! ```
//!
//! and `(s - λ)(s - λ̄) = s² + 2 ζ ωn s + ωn²`. With c = ct = 0 `ωn` is exactly
//! the natural frequency of the undamped system (see
//! [`undamped_natural_frequencies_hz`]); with damping it differs slightly
//! because the damping of a quarter car is not proportional.
//!
//! An overdamped mode has two real eigenvalues `r1, r2 < 0`; the same
//! quadratic `(s - r1)(s - r2)` gives `ωn = √(r1 r2)`,
//! `ζ = -(r1 + r2) / (2 ωn) ≥ 1` and `ωd = 0`. Real eigenvalues are paired in
//! order of magnitude.
//!
//! The spectral radius `max |λ|` bounds explicit time steps: classic RK4 is
//! stable for `|λ| dt` up to 2.83 (2√2) on the imaginary axis and 2.79 on the
//! negative real axis, but the boundary of its stability region comes in to
//! 2.62 at about 123° (an eigenvalue with ζ ≈ 0.54). So `dt < 2.61 / max|λ|`
//! is safe for every eigenvalue in the left half plane; `2.78 / max|λ|` only
//! for modes with ζ ≤ 0.33 or ζ ≥ 0.79.

use nalgebra::{Complex, Matrix4};

use super::linear_model::LinearQuarterCar;
use super::state_space::StateSpace;

/// One vibration mode (a pair of eigenvalues of `A`).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Mode {
    /// The eigenvalue pair, rad/s: `[λ, λ̄]` with `Im λ > 0` for an
    /// underdamped mode, or two real eigenvalues (smaller magnitude first)
    /// for an overdamped one.
    pub eigenvalues: [Complex<f64>; 2],
    /// Undamped natural frequency `ωn / 2π = |λ| / 2π`, Hz.
    pub undamped_freq_hz: f64,
    /// Damped natural frequency `ωd / 2π = Im λ / 2π`, Hz (0 if overdamped).
    pub damped_freq_hz: f64,
    /// Damping ratio ζ (dimensionless; ≥ 1 if overdamped).
    pub damping_ratio: f64,
}

impl Mode {
    fn from_pair(l1: Complex<f64>, l2: Complex<f64>) -> Mode {
        // (s - l1)(s - l2) = s² - (l1 + l2) s + l1 l2 = s² + 2ζωn s + ωn²
        let omega_n2 = (l1 * l2).re;
        let two_zeta_omega = -(l1 + l2).re;
        let omega_n = omega_n2.max(0.0).sqrt();
        let zeta = two_zeta_omega / (2.0 * omega_n);
        let omega_d = l1.im.abs().max(l2.im.abs());
        let tau = std::f64::consts::TAU;
        Mode {
            eigenvalues: [l1, l2],
            undamped_freq_hz: omega_n / tau,
            damped_freq_hz: omega_d / tau,
            damping_ratio: zeta,
        }
    }
}

/// The four eigenvalues of `A`, rad/s, unsorted. NaN if the QR iteration
/// does not converge (not seen for valid models).
pub fn eigenvalues(model: &LinearQuarterCar) -> [Complex<f64>; 4] {
    let a = balance(StateSpace::new(model).a);
    match nalgebra::Schur::try_new(a, f64::EPSILON, 10_000) {
        Some(schur) => {
            let e = schur.complex_eigenvalues();
            [e[0], e[1], e[2], e[3]]
        }
        None => [Complex::new(f64::NAN, f64::NAN); 4],
    }
}

/// The two modes, sorted by undamped natural frequency: `[body, wheel_hop]`.
///
/// The model is not validated; call [`LinearQuarterCar::validate`] first.
pub fn natural_modes(model: &LinearQuarterCar) -> [Mode; 2] {
    let eig = eigenvalues(model);
    let mut modes: Vec<Mode> = eig
        .iter()
        .filter(|l| l.im > 0.0)
        .map(|&l| Mode::from_pair(l, l.conj()))
        .collect();
    let mut real: Vec<Complex<f64>> = eig.iter().copied().filter(|l| l.im == 0.0).collect();
    real.sort_by(|x, y| x.norm().total_cmp(&y.norm()));
    for pair in real.chunks(2) {
        if let [r1, r2] = pair {
            modes.push(Mode::from_pair(*r1, *r2));
        }
    }
    let nan = Complex::new(f64::NAN, f64::NAN);
    while modes.len() < 2 {
        modes.push(Mode::from_pair(nan, nan));
    }
    modes.sort_by(|x, y| x.undamped_freq_hz.total_cmp(&y.undamped_freq_hz));
    [modes[0], modes[1]]
}

/// Spectral radius of `A`, `max |λ|`, rad/s. For an RK4 step `dt` (s),
/// `max_eigen_magnitude * dt < 2.61` is stable whatever the damping (see the
/// module docs for the direction-dependent limit, 2.62 to 2.83).
pub fn max_eigen_magnitude(model: &LinearQuarterCar) -> f64 {
    eigenvalues(model)
        .iter()
        .map(|l| l.norm())
        .fold(0.0, f64::max)
}

/// Natural frequencies of the *undamped* system (c and ct ignored), Hz,
/// ascending, from the characteristic equation, a quadratic in ω²:
///
/// ```text
/// M m ω⁴ - (M (k + kt) + m k) ω² + k kt = 0
/// ω² = [ (M(k+kt) + m k) ∓ √((M(k+kt) + m k)² - 4 M m k kt) ] / (2 M m)
/// ```
///
/// The smaller root is evaluated as `k kt / (M m ω²_large)` to avoid
/// cancellation.
pub fn undamped_natural_frequencies_hz(model: &LinearQuarterCar) -> [f64; 2] {
    let big_m = model.sprung_mass;
    let m = model.unsprung_mass;
    let k = model.spring_rate;
    let kt = model.tire_stiffness;
    let b = big_m * (k + kt) + m * k;
    let disc = (b * b - 4.0 * big_m * m * k * kt).max(0.0);
    let w2_hi = (b + disc.sqrt()) / (2.0 * big_m * m);
    let w2_lo = k * kt / (big_m * m * w2_hi);
    let tau = std::f64::consts::TAU;
    [w2_lo.sqrt() / tau, w2_hi.sqrt() / tau]
}

/// Diagonal similarity `D⁻¹ A D` with powers of two (Parlett–Reinsch
/// balancing): exact in floating point, same eigenvalues, smaller norm, so
/// the QR iteration is accurate also for very stiff tires.
fn balance(mut a: Matrix4<f64>) -> Matrix4<f64> {
    const RADIX: f64 = 2.0;
    let n = 4;
    for _sweep in 0..100 {
        let mut done = true;
        for i in 0..n {
            let mut c = 0.0;
            let mut r = 0.0;
            for j in 0..n {
                if j != i {
                    c += a[(j, i)].abs();
                    r += a[(i, j)].abs();
                }
            }
            if c == 0.0 || r == 0.0 {
                continue;
            }
            let s = c + r;
            let mut f = 1.0;
            let mut g = r / RADIX;
            while c < g {
                f *= RADIX;
                c *= RADIX * RADIX;
            }
            g = r * RADIX;
            while c > g {
                f /= RADIX;
                c /= RADIX * RADIX;
            }
            if (c + r) / f < 0.95 * s {
                done = false;
                for j in 0..n {
                    a[(i, j)] /= f;
                    a[(j, i)] *= f;
                }
            }
        }
        if done {
            break;
        }
    }
    a
}
