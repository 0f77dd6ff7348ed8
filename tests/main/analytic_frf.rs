//! State-space FRF of the linear quarter car against paper eq. (6), an
//! independent impedance (Cramer's rule) derivation with tire damping, and
//! the kinematic identities between responses.

use std::f64::consts::{PI, TAU};

use frfsweep::analytic::{
    closed_form, frf, frf_all, unwrap_phase, AnalyticError, LinearQuarterCar, Response, StateSpace,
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

/// Parameter sets without tire damping (eq. (6) applies).
fn undamped_tire_sets() -> Vec<LinearQuarterCar> {
    vec![
        base(),
        base().with_damping(1450.0),
        base().with_damping(2660.0),
        base().with_damping(0.0), // undamped: eq. (6) still valid off resonance
        LinearQuarterCar {
            sprung_mass: 480.0,
            unsprung_mass: 55.0,
            spring_rate: 42_000.0,
            damping: 3800.0,
            tire_stiffness: 310_000.0,
            tire_damping: 0.0,
        },
        LinearQuarterCar {
            sprung_mass: 220.0,
            unsprung_mass: 28.0,
            spring_rate: 15_500.0,
            damping: 900.0,
            tire_stiffness: 160_000.0,
            tire_damping: 0.0,
        },
    ]
}

fn log_space(lo: f64, hi: f64, n: usize) -> Vec<f64> {
    (0..n)
        .map(|i| lo * (hi / lo).powf(i as f64 / (n - 1) as f64))
        .collect()
}

fn rel_err(a: Complex<f64>, b: Complex<f64>) -> f64 {
    (a - b).norm() / b.norm()
}

/// H_zM and H_zm from the 2×2 dynamic-stiffness matrix, with tire damping:
/// [[M s²+cs+k, -(cs+k)], [-(cs+k), m s²+(c+ct)s+k+kt]] [z_M; z_m] = [0; (ct s+kt) z_r].
fn impedance_frf(p: &LinearQuarterCar, f: f64) -> (Complex<f64>, Complex<f64>) {
    let s = Complex::new(0.0, TAU * f);
    let kc = s * p.damping + p.spring_rate;
    let tire = s * p.tire_damping + p.tire_stiffness;
    let a11 = s * s * p.sprung_mass + kc;
    let a22 = s * s * p.unsprung_mass + kc + tire;
    let det = a11 * a22 - kc * kc;
    (kc * tire / det, a11 * tire / det)
}

#[test]
fn state_space_matches_eq6_to_1e_12() {
    let freqs = log_space(0.1, 100.0, 400);
    let mut worst = 0.0_f64;
    for p in undamped_tire_sets() {
        let frf = frf_all(&p, &freqs);
        for (i, &f) in freqs.iter().enumerate() {
            let eq6 = closed_form::sprung_displacement(&p, f).unwrap();
            let ss = frf.response(Response::SprungDisplacement)[i];
            let e = rel_err(ss, eq6);
            worst = worst.max(e);
            assert!(
                e < 1e-12,
                "f = {f} Hz, {p:?}: ss {ss}, eq6 {eq6}, rel {e:e}"
            );
        }
    }
    eprintln!("max relative disagreement eq.6 vs state space: {worst:e}");
}

#[test]
fn eq6_pinned_values() {
    // H_zM of the base model, evaluated independently (Python, complex
    // double) from eq. (6).
    let h = closed_form::sprung_displacement(&base(), 1.0).unwrap();
    let want = Complex::new(1.762_009_513_634_468_2, -0.524_297_349_692_446_9);
    assert!(rel_err(h, want) < 1e-12, "{h}");
    let h = closed_form::sprung_displacement(&base(), 10.0).unwrap();
    let want = Complex::new(-0.136_512_638_033_690_24, -0.052_972_624_671_777_62);
    assert!(rel_err(h, want) < 1e-12, "{h}");
    // And the state space at the same points.
    assert!(rel_err(frf(&base(), Response::SprungDisplacement, 10.0), want) < 1e-12);
}

#[test]
fn eq6_rejects_tire_damping_and_invalid_models() {
    let err = closed_form::sprung_displacement(&base().with_tire_damping(50.0), 1.0).unwrap_err();
    assert_eq!(
        err,
        AnalyticError::TireDampingNotSupported { tire_damping: 50.0 }
    );
    assert_eq!(err.field(), "tire_damping");
    let mut bad = base();
    bad.unsprung_mass = 0.0;
    let err = closed_form::sprung_displacement(&bad, 1.0).unwrap_err();
    assert_eq!(err.field(), "unsprung_mass");
}

#[test]
fn state_space_matches_impedance_form_with_tire_damping() {
    let freqs = log_space(0.05, 200.0, 300);
    for ct in [0.0, 150.0, 800.0] {
        for p in undamped_tire_sets() {
            let p = p.with_tire_damping(ct);
            let frf = frf_all(&p, &freqs);
            for (i, &f) in freqs.iter().enumerate() {
                let (zm_big, zm) = impedance_frf(&p, f);
                let e1 = rel_err(frf.response(Response::SprungDisplacement)[i], zm_big);
                let e2 = rel_err(frf.response(Response::UnsprungDisplacement)[i], zm);
                assert!(e1 < 1e-10 && e2 < 1e-10, "f={f} ct={ct}: {e1:e} {e2:e}");
            }
        }
    }
}

#[test]
fn identities_between_responses() {
    let freqs = log_space(0.01, 500.0, 500);
    for ct in [0.0, 300.0] {
        for p in undamped_tire_sets() {
            let p = p.with_tire_damping(ct);
            let frf = frf_all(&p, &freqs);
            let g = |r: Response, i: usize| frf.response(r)[i];
            for (i, &f) in freqs.iter().enumerate() {
                let w = TAU * f;
                let jw = Complex::new(0.0, w);
                let zs = g(Response::SprungDisplacement, i);
                let zu = g(Response::UnsprungDisplacement, i);
                // Accelerations are (jω)² times displacements.
                let acc = g(Response::SprungAcceleration, i);
                let want = zs * (-w * w);
                assert!(
                    (acc - want).norm() <= 1e-13 * want.norm(),
                    "f={f}: {acc} vs {want}"
                );
                let acc = g(Response::UnsprungAcceleration, i);
                let want = zu * (-w * w);
                assert!(
                    (acc - want).norm() <= 1e-13 * want.norm(),
                    "f={f}: {acc} vs {want}"
                );
                // Deflection, compression positive: z_m - z_M.
                let d = g(Response::SuspensionDeflection, i);
                assert!((d - (zu - zs)).norm() <= 1e-13 * (zu.norm() + zs.norm()));
                // Tire force kt (1 - H_zm) + jω ct (1 - H_zm).
                let ft = g(Response::TireForce, i);
                let one_minus = Complex::new(1.0, 0.0) - zu;
                let want = one_minus * p.tire_stiffness + jw * one_minus * p.tire_damping;
                // `1 - H_zm` here is rounded to ~eps absolute (|H_zm| ≈ 1 at
                // low f); the library result is accurate to ~1e-15 relative.
                let rounding = 4.0 * f64::EPSILON * (p.tire_stiffness + w * p.tire_damping);
                assert!(
                    (ft - want).norm() <= 1e-13 * want.norm() + rounding,
                    "f={f}: {ft} vs {want}"
                );
            }
        }
    }
}

#[test]
fn sprung_mass_force_balance() {
    // M z_M'' = k (z_m - z_M) + c (z_m' - z_M'): the acceleration row must be
    // consistent with the deflection row (independent of the identities
    // above, which share the state solve).
    let p = base().with_tire_damping(200.0);
    for f in log_space(0.1, 100.0, 50) {
        let jw = Complex::new(0.0, TAU * f);
        let acc = frf(&p, Response::SprungAcceleration, f);
        let defl = frf(&p, Response::SuspensionDeflection, f);
        let rhs = (jw * p.damping + p.spring_rate) * defl / p.sprung_mass;
        assert!(rel_err(acc, rhs) < 1e-10, "f={f}");
        // Wheel: m z_m'' = -(k + cs)(z_m - z_M) + F_tire.
        let acc_u = frf(&p, Response::UnsprungAcceleration, f);
        let ft = frf(&p, Response::TireForce, f);
        let rhs = (ft - (jw * p.damping + p.spring_rate) * defl) / p.unsprung_mass;
        assert!(rel_err(acc_u, rhs) < 1e-9, "f={f}");
    }
}

#[test]
fn low_frequency_limits() {
    for ct in [0.0, 400.0] {
        for p in undamped_tire_sets() {
            let p = p.with_tire_damping(ct);
            // Exactly 0 Hz: the road lifts the car rigidly.
            let h0 = StateSpace::new(&p).frf_vector(0.0);
            assert!((h0[Response::SprungDisplacement.index()] - 1.0).norm() < 1e-12);
            assert!((h0[Response::UnsprungDisplacement.index()] - 1.0).norm() < 1e-12);
            assert!(h0[Response::SprungAcceleration.index()].norm() < 1e-12);
            assert!(h0[Response::UnsprungAcceleration.index()].norm() < 1e-12);
            assert!(h0[Response::SuspensionDeflection.index()].norm() < 1e-12);
            assert!(h0[Response::TireForce.index()].norm() < 1e-9);
            // Approaching 0 Hz: errors shrink with f.
            let mut prev = f64::INFINITY;
            for f in [1e-1, 1e-2, 1e-3, 1e-4] {
                let zs = frf(&p, Response::SprungDisplacement, f);
                let zu = frf(&p, Response::UnsprungDisplacement, f);
                let d = frf(&p, Response::SuspensionDeflection, f);
                let ft = frf(&p, Response::TireForce, f);
                let e = (zs - 1.0)
                    .norm()
                    .max((zu - 1.0).norm())
                    .max(d.norm())
                    .max(ft.norm() / p.tire_stiffness);
                assert!(e < prev, "f={f}: {e} not below {prev}");
                prev = e;
            }
            assert!(prev < 1e-3, "{prev}");
        }
    }
}

#[test]
fn high_frequency_limits() {
    // Body isolated (|H_zM| ~ c kt / (M m ω³)), the wheel too; with ct = 0
    // the tire force tends to kt.
    let p = base();
    let f = 2000.0;
    let w = TAU * f;
    let zs = frf(&p, Response::SprungDisplacement, f);
    let asym = p.damping * p.tire_stiffness / (p.sprung_mass * p.unsprung_mass * w.powi(3));
    assert!(
        (zs.norm() / asym - 1.0).abs() < 1e-2,
        "{} vs {asym}",
        zs.norm()
    );
    let ft = frf(&p, Response::TireForce, f);
    assert!((ft / p.tire_stiffness - 1.0).norm() < 1e-3, "{ft}");
}

#[test]
fn phase_unwraps_to_minus_three_half_pi() {
    // H_zM (ct = 0) has relative degree 3: phase 0 at 0 Hz, -3π/2 at high f.
    let freqs = log_space(0.01, 1000.0, 3000);
    let frf = frf_all(&base(), &freqs);
    let wrapped = frf.phase_rad(Response::SprungDisplacement);
    let unwrapped = frf.phase_unwrapped_rad(Response::SprungDisplacement);
    assert!(wrapped.iter().all(|p| p.abs() <= PI));
    assert!(unwrapped[0].abs() < 1e-3);
    let last = *unwrapped.last().unwrap();
    assert!((last + 1.5 * PI).abs() < 0.05, "{last}");
    assert!((wrapped.last().unwrap() - 0.5 * PI).abs() < 0.05);
    // No jump left larger than 0.1 rad on this dense grid.
    for w in unwrapped.windows(2) {
        assert!((w[1] - w[0]).abs() < 0.1);
    }
    // Gain and phase at 1 Hz against the independent evaluation of eq. (6)
    // (see `eq6_pinned_values`): |H| = 1.83835938734321, arg H = -0.28921352867761.
    let one = frf_all(&base(), &[1.0]);
    let g = one.gain(Response::SprungDisplacement)[0];
    let ph = one.phase_rad(Response::SprungDisplacement)[0];
    assert!((g - 1.838_359_387_343_209_1).abs() < 1e-12, "{g}");
    assert!((ph + 0.289_213_528_677_612_3).abs() < 1e-12, "{ph}");
}

#[test]
fn deflection_sign_is_compression_positive() {
    // Quasi-static: M z_M'' = k (z_m - z_M) with z_M ≈ z_r, so the deflection
    // z_m - z_M ≈ -M ω² / k (the spring extends at the road crest to pull
    // the decelerating body down). The paper's z_M - z_m has the other sign.
    let p = base();
    for f in [0.01, 0.05] {
        let w = TAU * f;
        let d = frf(&p, Response::SuspensionDeflection, f);
        let quasi_static = -p.sprung_mass * w * w / p.spring_rate;
        let ratio = d / quasi_static;
        assert!((ratio - 1.0).norm() < 0.02, "f={f}: {d} vs {quasi_static}");
    }
    // At wheel hop the body barely moves: deflection ≈ wheel motion.
    let f = natural_modes_wheel_hz(&p);
    let d = frf(&p, Response::SuspensionDeflection, f);
    let zu = frf(&p, Response::UnsprungDisplacement, f);
    assert!(d.norm() > 0.8 * zu.norm(), "{d} {zu}");
}

fn natural_modes_wheel_hz(p: &LinearQuarterCar) -> f64 {
    frfsweep::analytic::natural_modes(p)[1].damped_freq_hz
}

#[test]
fn unwrap_phase_helper() {
    let true_phase: Vec<f64> = (0..200).map(|i| -0.1 * i as f64).collect();
    let wrapped: Vec<f64> = true_phase
        .iter()
        .map(|p| Complex::from_polar(1.0, *p).arg())
        .collect();
    let un = unwrap_phase(&wrapped);
    for (a, b) in un.iter().zip(&true_phase) {
        assert!((a - b).abs() < 1e-12, "{a} {b}");
    }
    // Rising phase, starting off the principal branch is kept as is.
    let up: Vec<f64> = (0..100).map(|i| 3.0 + 0.3 * i as f64).collect();
    let wrapped: Vec<f64> = up
        .iter()
        .map(|p| Complex::from_polar(1.0, *p).arg())
        .collect();
    let un = unwrap_phase(&wrapped);
    let shift = up[0] - un[0];
    assert!((shift / TAU - (shift / TAU).round()).abs() < 1e-12);
    for (a, b) in un.iter().zip(&up) {
        assert!((a + shift - b).abs() < 1e-12);
    }
    assert!(unwrap_phase(&[]).is_empty());
}

#[test]
fn frf_and_frf_all_agree() {
    let p = base().with_tire_damping(100.0);
    let freqs = log_space(0.1, 50.0, 37);
    let all = frf_all(&p, &freqs);
    assert_eq!(all.freq_hz, freqs);
    for r in Response::ALL {
        assert_eq!(all.response(r).len(), freqs.len());
        for (i, &f) in freqs.iter().enumerate() {
            assert_eq!(all.response(r)[i], frf(&p, r, f), "{r} at {f}");
        }
    }
}

#[test]
fn response_names_and_units() {
    let names: Vec<&str> = Response::ALL.iter().map(|r| r.name()).collect();
    assert_eq!(
        names,
        [
            "sprung_displacement",
            "unsprung_displacement",
            "sprung_acceleration",
            "unsprung_acceleration",
            "suspension_deflection",
            "tire_force"
        ]
    );
    for (i, r) in Response::ALL.iter().enumerate() {
        assert_eq!(r.index(), i);
        assert_eq!(r.name().parse::<Response>().unwrap(), *r);
        assert_eq!(r.to_string(), r.name());
    }
    assert!("body".parse::<Response>().is_err());
    assert_eq!(Response::SprungDisplacement.unit(), "m/m");
    assert_eq!(Response::SuspensionDeflection.unit(), "m/m");
    assert_eq!(Response::SprungAcceleration.unit(), "(m/s^2)/m");
    assert_eq!(Response::UnsprungAcceleration.unit(), "(m/s^2)/m");
    assert_eq!(Response::TireForce.unit(), "N/m");
}

#[test]
fn state_space_matrices() {
    let p = base().with_tire_damping(120.0);
    let ss = StateSpace::new(&p);
    let (mm, m) = (p.sprung_mass, p.unsprung_mass);
    assert_eq!(ss.a[(0, 1)], 1.0);
    assert_eq!(ss.a[(2, 3)], 1.0);
    assert_eq!(ss.a[(1, 0)], -p.spring_rate / mm);
    assert_eq!(ss.a[(1, 3)], p.damping / mm);
    assert_eq!(ss.a[(3, 2)], -(p.spring_rate + p.tire_stiffness) / m);
    assert_eq!(ss.a[(3, 3)], -(p.damping + p.tire_damping) / m);
    assert_eq!(ss.b0[3], p.tire_stiffness / m);
    assert_eq!(ss.b1[3], p.tire_damping / m);
    assert_eq!(ss.b0.rows(0, 3).norm(), 0.0);
    let r = Response::TireForce.index();
    assert_eq!(ss.d0[r], p.tire_stiffness);
    assert_eq!(ss.d1[r], p.tire_damping);
    assert_eq!(ss.c[(r, 2)], -p.tire_stiffness);
    // det A = k kt / (M m): A invertible, FRF finite at 0 Hz.
    let det = ss.a.determinant();
    let want = p.spring_rate * p.tire_stiffness / (mm * m);
    assert!((det / want - 1.0).abs() < 1e-12);
}
