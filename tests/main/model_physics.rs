//! The physics of the core model: energy conservation of RK4, static equilibrium, unilateral
//! tire and the lift-off threshold, steady-state sine gain against the paper's eq. (6).

use crate::common;
use common::ReplaceOnce;

use common::{linear_sweep, rel};
use frfsweep::analytic::{closed_form, frf, LinearQuarterCar, Response as AResponse};
use frfsweep::engine::rk4::{step, StepRoad};
use frfsweep::engine::{CpuEngine, Precision};
use frfsweep::model::{defaults, idx, Response, Road, STATE_LEN};
use frfsweep::run;
use frfsweep::sweep::SweepFile;

#[test]
fn rk4_energy_drift_of_the_undamped_linear_model_is_below_1e_6_over_100_s() {
    let car = defaults::linear_vehicle(25_000.0, 0.0);
    let sys = car.system().unwrap();
    let (mm, mu, k, kt) = (
        car.sprung_mass,
        car.unsprung_mass,
        25_000.0,
        car.tire.stiffness,
    );
    let energy = |s: &[f64; STATE_LEN]| {
        let d = s[idx::ZU] - s[idx::ZS];
        0.5 * mm * s[idx::VS].powi(2)
            + 0.5 * mu * s[idx::VU].powi(2)
            + 0.5 * k * d * d
            + 0.5 * kt * s[idx::ZU].powi(2)
    };
    let mut s = sys.initial_state();
    s[idx::ZS] = 0.02;
    s[idx::ZU] = -0.005;
    let e0 = energy(&s);
    let dt = 0.00025;
    let zero = StepRoad {
        start: Road::default(),
        mid: Road::default(),
        end: Road::default(),
    };
    let mut worst: f64 = 0.0;
    for n in 0..400_000 {
        step(&sys, n as f64 * dt, dt, &mut s, &zero);
        if n % 1000 == 0 {
            worst = worst.max(rel(energy(&s), e0));
        }
    }
    let drift = rel(energy(&s), e0);
    assert!(
        drift < 1e-6 && worst < 1e-6,
        "energy drift {drift:e}, worst {worst:e}"
    );
    // and it really moved: not a trivially conserved state
    assert!(s[idx::ZS].abs() > 1e-4 || s[idx::VS].abs() > 1e-3);
}

#[test]
fn static_equilibrium_of_the_nonlinear_spring_holds_the_car_at_rest() {
    let car = defaults::vehicle();
    let sys = car.system().unwrap();
    let eq = sys.equilibrium;
    let weight = car.sprung_mass * car.gravity;
    assert!(rel(car.spring.force(eq.spring_compression), weight) < 1e-12);
    // the table alone gives 2480 N at 0.10 m and 3760 N at 0.15 m: the root is in between
    let table_root = 0.10 + (weight - 2480.0) / (3760.0 - 2480.0) * 0.05;
    assert!(
        (eq.spring_compression - table_root).abs() < 1e-12,
        "{} vs {table_root}",
        eq.spring_compression
    );
    assert!(!eq.on_bump_stop);
    assert!(
        rel(
            eq.wheel_load,
            (car.sprung_mass + car.unsprung_mass) * car.gravity
        ) < 1e-15
    );
    // every force balances at rest: 10 s without road input leaves the state at zero
    let mut s = sys.initial_state();
    let zero = StepRoad {
        start: Road::default(),
        mid: Road::default(),
        end: Road::default(),
    };
    for n in 0..40_000 {
        step(&sys, n as f64 * 0.00025, 0.00025, &mut s, &zero);
    }
    for v in s {
        assert!(v.abs() < 1e-12, "state drifted from rest: {s:?}");
    }
}

/// The bonded-tire linear model's dynamic tire force amplitude per metre of road.
fn tire_gain(f: f64) -> f64 {
    let lin = LinearQuarterCar {
        sprung_mass: 300.0,
        unsprung_mass: 40.0,
        spring_rate: 25_000.0,
        damping: 1500.0,
        tire_stiffness: 200_000.0,
        tire_damping: 0.0,
    };
    frf(&lin, AResponse::TireForce, f).norm()
}

fn lift_off_run(amplitude: f64, f: f64) -> (f64, f64) {
    let exc = format!(
        "kind = \"stepped-sine\"\namplitude = {amplitude}\nfrequency = {f}\nsettle_time = 10.0\nmeasure_cycles = 40"
    );
    let text = linear_sweep(
        &exc,
        "[outputs]\nresponses = [\"total_tire_force\", \"tire_force\"]",
    )
    .replace_once("lift_off = false", "lift_off = true");
    let file = SweepFile::parse("lift-off", &text).unwrap();
    let job = file.plan(0).unwrap().job(false).unwrap();
    let r = CpuEngine::new(Precision::F64).run_one(&job);
    let st = &r.observers.stats;
    (
        st.lift_off_fraction(),
        st.channels[Response::TotalTireForce as usize].min,
    )
}

#[test]
fn lift_off_starts_where_the_dynamic_load_first_exceeds_the_static_load() {
    let w = 340.0 * frfsweep::model::STANDARD_GRAVITY;
    for &f in &[8.0, 11.5, 16.0] {
        let threshold = w / tire_gain(f); // m of road amplitude
        let (below, min_below) = lift_off_run(0.97 * threshold, f);
        let (above, min_above) = lift_off_run(1.03 * threshold, f);
        assert_eq!(
            below, 0.0,
            "{f} Hz: lifted off below the threshold {threshold} m"
        );
        // 3 % above the linear threshold the force would dip to -0.03 W: contact is lost
        assert!(
            above > 0.0,
            "{f} Hz: no lift-off above the threshold {threshold} m"
        );
        assert!(
            min_below > 0.0 && min_below < 0.06 * w,
            "{f} Hz: min contact force {min_below} N"
        );
        assert!(
            min_above >= 0.0,
            "{f} Hz: negative contact force {min_above} N"
        );
    }
}

#[test]
fn tire_force_is_never_negative_even_when_the_wheel_hops() {
    let mut text = SweepFile::builtin_default().unwrap().source.text;
    text = text.replace_once(
        "responses = [\"sprung_displacement\", \"unsprung_displacement\", \"sprung_acceleration\",\n             \"suspension_deflection\", \"tire_force\"]",
        "responses = [\"total_tire_force\"]",
    );
    let file = SweepFile::parse("hop", &text).unwrap();
    // the largest amplitude near wheel hop: violent lift-off
    let last = file.len() - 1;
    // amplitude 40 mm at 12.3 Hz (index 32 of the 40 log-spaced frequencies): near wheel hop
    let coords = (file.len() / 40 - 1) * 40 + 32;
    for i in [coords, last] {
        let job = file.plan(i).unwrap().job(false).unwrap();
        let r = CpuEngine::new(Precision::F64).run_one(&job);
        let st = &r.observers.stats;
        assert!(
            st.lift_off_fraction() > 0.1,
            "variant {i}: wheel did not hop"
        );
        assert!(st.channels[Response::TotalTireForce as usize].min >= 0.0);
        assert!(r.outcome.diverged_at.is_none());
    }
}

#[test]
fn linear_sine_gain_equals_the_papers_eq_6_within_1e_4_at_10_frequencies() {
    let exc = "kind = \"stepped-sine\"\namplitude = 0.01\nfrequency = 1.0\nsettle_cycles = 20\nsettle_time = 12.0\nmeasure_cycles = 10";
    let axes = "[[axis]]\nparameter = \"excitation.frequency\"\nvalues = [0.5, 0.9, 1.3, 2.0, 3.5, 6.0, 9.0, 11.9, 16.0, 25.0]\n";
    let file = SweepFile::parse("eq6", &linear_sweep(exc, axes)).unwrap();
    let res = run::simulate(&file, &common::quiet()).unwrap();
    let lin = LinearQuarterCar {
        sprung_mass: 300.0,
        unsprung_mass: 40.0,
        spring_rate: 25_000.0,
        damping: 1500.0,
        tire_stiffness: 200_000.0,
        tire_damping: 0.0,
    };
    let k = res
        .responses
        .iter()
        .position(|&r| r == Response::SprungDisplacement)
        .unwrap();
    for (i, v) in res.variants.iter().enumerate() {
        let f = file.parameters(i)[0];
        let want = closed_form::sprung_displacement(&lin, f).unwrap();
        let got = v.frf[k];
        assert!(
            rel(got.norm(), want.norm()) < 1e-4,
            "{f} Hz: gain {} vs eq. (6) {}",
            got.norm(),
            want.norm()
        );
        assert!(
            (got.arg() - want.arg()).abs() < 1e-4,
            "{f} Hz: phase {} vs {}",
            got.arg(),
            want.arg()
        );
    }
}

#[test]
fn a_diverging_variant_is_flagged_with_its_time_and_the_others_carry_on() {
    use frfsweep::engine::Engine;
    let text = linear_sweep(
        "kind = \"stepped-sine\"\namplitude = 0.01\nfrequency = 2.0\nsettle_time = 1.0\nmeasure_cycles = 4",
        "",
    );
    let file = SweepFile::parse("div", &text).unwrap();
    let good = file.plan(0).unwrap().job(false).unwrap();
    // the same car with a time step past RK4's limit for the wheel-hop mode (the sweep-file
    // check refuses it; built by hand here to exercise the engine's own guard)
    let mut bad = good.clone();
    bad.dt = 0.05;
    bad.steps = 2000;
    for engine in [
        CpuEngine::new(Precision::F64),
        CpuEngine::new(Precision::F32),
    ] {
        let out = engine.run(&[bad.clone(), good.clone()]).unwrap();
        let t = out[0].outcome.diverged_at.expect("flagged");
        assert!(t > 0.0 && t < 100.0, "diverged at {t} s");
        assert!(out[0].outcome.steps < bad.steps);
        assert_eq!(out[1].outcome.diverged_at, None);
        assert_eq!(out[1].outcome.steps, good.steps);
    }
}
