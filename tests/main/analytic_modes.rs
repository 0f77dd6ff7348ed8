//! Natural frequencies, damping ratios and spectral radius of the linear
//! quarter car.

use std::f64::consts::TAU;

use frfsweep::analytic::modes::{eigenvalues, undamped_natural_frequencies_hz};
use frfsweep::analytic::{
    frf, frf_all, max_eigen_magnitude, natural_modes, LinearQuarterCar, Response,
};
use nalgebra::Complex;

fn base() -> LinearQuarterCar {
    LinearQuarterCar {
        sprung_mass: 300.0,
        unsprung_mass: 40.0,
        spring_rate: 25_000.0,
        damping: 1500.0,
        tire_stiffness: 200_000.0,
        tire_damping: 0.0,
    }
}

/// Roots of M m ω⁴ - (M (k + kt) + m k) ω² + k kt = 0, by the plain
/// quadratic formula (independent of the library's stabilised version).
fn hand_undamped(p: &LinearQuarterCar) -> (f64, f64) {
    let a = p.sprung_mass * p.unsprung_mass;
    let b = -(p.sprung_mass * (p.spring_rate + p.tire_stiffness) + p.unsprung_mass * p.spring_rate);
    let c = p.spring_rate * p.tire_stiffness;
    let d = (b * b - 4.0 * a * c).sqrt();
    let w2_lo = (-b - d) / (2.0 * a);
    let w2_hi = (-b + d) / (2.0 * a);
    (w2_lo.sqrt() / TAU, w2_hi.sqrt() / TAU)
}

#[test]
fn undamped_frequencies_match_quadratic_roots() {
    let p = base().with_damping(0.0);
    let (lo, hi) = hand_undamped(&p);
    // Worked by hand: ω² = (68.5e6 ∓ √(68.5e6² - 4·12000·5e9)) / 24000
    //               = 73.96 and 5634 rad²/s² -> 1.3687 Hz and 11.946 Hz.
    assert!((lo - 1.3687).abs() < 1e-3, "{lo}");
    assert!((hi - 11.946).abs() < 1e-2, "{hi}");

    let modes = natural_modes(&p);
    assert!((modes[0].undamped_freq_hz / lo - 1.0).abs() < 1e-10);
    assert!((modes[1].undamped_freq_hz / hi - 1.0).abs() < 1e-10);
    for m in &modes {
        assert!(m.damping_ratio.abs() < 1e-10, "{m:?}");
        assert!((m.damped_freq_hz / m.undamped_freq_hz - 1.0).abs() < 1e-10);
    }
    let lib = undamped_natural_frequencies_hz(&p);
    assert!((lib[0] / lo - 1.0).abs() < 1e-10 && (lib[1] / hi - 1.0).abs() < 1e-10);
    // Spectral radius = wheel-hop |λ|.
    assert!((max_eigen_magnitude(&p) / (TAU * hi) - 1.0).abs() < 1e-10);
}

#[test]
fn eigenvalues_are_roots_of_characteristic_polynomial() {
    for (c, ct) in [
        (1500.0, 0.0),
        (1450.0, 0.0),
        (2660.0, 0.0),
        (1500.0, 300.0),
        (300.0, 0.0),
    ] {
        let p = base().with_damping(c).with_tire_damping(ct);
        let (mm, m, k, kt) = (
            p.sprung_mass,
            p.unsprung_mass,
            p.spring_rate,
            p.tire_stiffness,
        );
        // Δ(s) = (M s² + c s + k)(m s² + (c+ct) s + k + kt) - (c s + k)²
        let delta = |s: Complex<f64>| {
            (s * s * mm + s * c + k) * (s * s * m + s * (c + ct) + k + kt)
                - (s * c + k) * (s * c + k)
        };
        // Coefficients of Δ / (M m) from the two modes' quadratics:
        // Π (s² + 2 ζ ωn s + ωn²) must reproduce them.
        let modes = natural_modes(&p);
        let q: Vec<(f64, f64)> = modes
            .iter()
            .map(|md| {
                let wn = TAU * md.undamped_freq_hz;
                (2.0 * md.damping_ratio * wn, wn * wn)
            })
            .collect();
        let (b1, c1) = q[0];
        let (b2, c2) = q[1];
        let got = [b1 + b2, c1 + c2 + b1 * b2, b1 * c2 + b2 * c1, c1 * c2];
        let want = [
            (m * c + mm * (c + ct)) / (mm * m),
            (mm * (k + kt) + m * k + c * ct) / (mm * m),
            (c * kt + ct * k) / (mm * m),
            k * kt / (mm * m),
        ];
        for (g, w) in got.iter().zip(&want) {
            assert!(
                (g / w - 1.0).abs() < 1e-9,
                "c={c} ct={ct}: {got:?} vs {want:?}"
            );
        }
        for l in eigenvalues(&p) {
            assert!(l.re < 0.0, "stable");
            let scale = mm * m * l.norm().powi(4);
            assert!(delta(l).norm() / scale < 1e-10);
        }
        // Sorted body then wheel hop, damped ≤ undamped.
        assert!(modes[0].undamped_freq_hz < modes[1].undamped_freq_hz);
        for md in &modes {
            assert!(md.damped_freq_hz <= md.undamped_freq_hz * (1.0 + 1e-12));
            assert!(md.damping_ratio > 0.0 && md.damping_ratio < 1.0);
            let zd = md.undamped_freq_hz * (1.0 - md.damping_ratio.powi(2)).sqrt();
            assert!((md.damped_freq_hz / zd - 1.0).abs() < 1e-9);
        }
    }
}

#[test]
fn body_mode_near_resonance_peak() {
    // Lightly damped: the |H_zM| peak sits at the body mode.
    let p = base().with_damping(300.0);
    let body = natural_modes(&p)[0];
    assert!(body.damping_ratio < 0.1, "{body:?}");
    let freqs: Vec<f64> = (0..=40_000).map(|i| 0.5 + i as f64 * 1e-4).collect();
    let gain = frf_all(&p, &freqs).gain(Response::SprungDisplacement);
    let (imax, gmax) =
        gain.iter().enumerate().fold(
            (0, 0.0),
            |(bi, bg), (i, &g)| if g > bg { (i, g) } else { (bi, bg) },
        );
    let f_peak = freqs[imax];
    assert!(
        (f_peak / body.undamped_freq_hz - 1.0).abs() < 0.02,
        "peak {f_peak} Hz, mode {body:?}"
    );
    // Roughly the SDOF resonance amplification 1/(2ζ).
    assert!(gmax > 0.7 / (2.0 * body.damping_ratio), "{gmax}");
    // And the base model (ζ ≈ 0.3): peak within 10 % below the body mode.
    let p = base();
    let body = natural_modes(&p)[0];
    let gain = frf_all(&p, &freqs).gain(Response::SprungDisplacement);
    let imax = (0..gain.len())
        .max_by(|&a, &b| gain[a].total_cmp(&gain[b]))
        .unwrap();
    let ratio = freqs[imax] / body.undamped_freq_hz;
    assert!(ratio > 0.85 && ratio < 1.0, "{ratio}");
}

#[test]
fn single_dof_limit_with_rigid_tire() {
    // kt → ∞: the wheel follows the road, the body is a base-excited SDOF.
    for c in [300.0, 1500.0, 2660.0] {
        let p = LinearQuarterCar {
            tire_stiffness: 1e10,
            ..base().with_damping(c)
        };
        let body = natural_modes(&p)[0];
        let zeta = c / (2.0 * (p.spring_rate * p.sprung_mass).sqrt());
        let fn_ = (p.spring_rate / p.sprung_mass).sqrt() / TAU;
        assert!(
            (body.damping_ratio / zeta - 1.0).abs() < 1e-4,
            "{body:?} vs {zeta}"
        );
        assert!((body.undamped_freq_hz / fn_ - 1.0).abs() < 1e-4);
        // SDOF transmissibility peak: r = √(√(1 + 8ζ²) - 1) / (2ζ).
        let r = ((1.0 + 8.0 * zeta * zeta).sqrt() - 1.0).sqrt() / (2.0 * zeta);
        let f_peak = r * fn_;
        let g = |f: f64| frf(&p, Response::SprungDisplacement, f).norm();
        let h = 1e-3;
        assert!(g(f_peak) > g(f_peak * (1.0 + h)) && g(f_peak) > g(f_peak * (1.0 - h)));
    }
}

#[test]
fn spectral_radius_for_rk4() {
    let p = base();
    let rho = max_eigen_magnitude(&p);
    let wheel = natural_modes(&p)[1];
    assert!((rho / (TAU * wheel.undamped_freq_hz) - 1.0).abs() < 1e-12);
    // Wheel hop ≈ √((k + kt) / m) for a heavy body.
    let approx = ((p.spring_rate + p.tire_stiffness) / p.unsprung_mass).sqrt();
    assert!((rho / approx - 1.0).abs() < 0.05, "{rho} vs {approx}");
    for l in eigenvalues(&p) {
        assert!(l.norm() <= rho);
    }
}

#[test]
fn overdamped_suspension() {
    // Huge c locks body and wheel: one underdamped mode on the tire, one
    // real (overdamped) pair.
    let p = base().with_damping(2e5);
    let modes = natural_modes(&p);
    assert!(modes.iter().all(|m| m.undamped_freq_hz.is_finite()));
    let locked = (p.tire_stiffness / (p.sprung_mass + p.unsprung_mass)).sqrt() / TAU;
    assert!(
        (modes[0].undamped_freq_hz / locked - 1.0).abs() < 0.02,
        "{modes:?}"
    );
    assert!(modes[0].damping_ratio < 1.0);
    assert!(modes[1].damping_ratio >= 1.0, "{modes:?}");
    assert_eq!(modes[1].damped_freq_hz, 0.0);
    // Spectral radius ≈ c (1/M + 1/m).
    let fast = p.damping * (1.0 / p.sprung_mass + 1.0 / p.unsprung_mass);
    assert!((max_eigen_magnitude(&p) / fast - 1.0).abs() < 0.01);
}
