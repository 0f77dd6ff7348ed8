//! EUSAMA index (the paper's worked example and a linear wheel against its analytic FRF), the
//! ISO 2631-1 W_k weighting against the standard's table, the Pareto front on a hand-checked
//! set, and the optimisation's frequency-domain weighted RMS against the time-domain filter.

use crate::common;

use frfsweep::analytic::{self, LinearQuarterCar};
use frfsweep::model::Response;
use frfsweep::study::eusama::{self, Rating};
use frfsweep::study::iso2631::{self, WeightedRms, WkFilter};
use frfsweep::study::optimize::{self, non_dominated, pareto_front};
use frfsweep::sweep::SweepFile;

#[test]
fn eusama_worked_example_of_the_paper() {
    // Sec. 5: |H_Ft| = 333.3 kN/m at wheel hop, 3 mm plate: 999.9 N of dynamic load on 2500 N
    // static, so the smallest load is 1500 N and EU = 1500 / 2500 = 0.6.
    let eu = eusama::eu_from_frf(333.3e3, 0.003, 2500.0);
    assert!((eu - 0.6).abs() < 1e-4, "{eu}");
    assert!((eu - 1500.1 / 2500.0).abs() < 1e-12);
    assert_eq!(eusama::eu_from_loads(1500.0, 2500.0), 0.6);
    assert_eq!(Rating::of(100.0 * eu), Rating::Good);
    // A dynamic load above the static load: the wheel lifts, EU = 0.
    assert_eq!(eusama::eu_from_frf(1.0e6, 0.003, 2500.0), 0.0);
}

#[test]
fn eusama_rating_bands() {
    assert_eq!(Rating::of(40.0), Rating::Good);
    assert_eq!(Rating::of(39.99), Rating::Acceptable);
    assert_eq!(Rating::of(20.0), Rating::Acceptable);
    assert_eq!(Rating::of(19.99), Rating::Poor);
    assert!(Rating::Acceptable.passes() && !Rating::Poor.passes());
}

fn linear_eusama(c: &[f64]) -> SweepFile {
    let values: Vec<String> = c.iter().map(|v| format!("{v:.1}")).collect();
    let car = common::car(
        "kind = \"linear\"\ncoefficient = 1500.0",
        "stiffness = 200000.0\ndamping = 0.0\nlift_off = true",
    );
    let text = format!(
        r#"
name = "linear-eusama"
{car}
[excitation]
kind = "eusama"
amplitude = 0.003
duration = 60.0
[integration]
dt = 0.0005
output_rate = 1000.0
[[axis]]
parameter = "damper.coefficient"
values = [{}]
"#,
        values.join(", ")
    );
    SweepFile::parse("linear-eusama.toml", &text).unwrap()
}

#[test]
fn eusama_of_a_linear_wheel_matches_its_analytic_tire_force_frf() {
    let c = [800.0, 1500.0, 3000.0];
    let file = eusama::prepare(&linear_eusama(&c), None, None).unwrap();
    let (res, traces) = eusama::evaluate(&file, 2, 0.25, &[1]).unwrap();
    assert_eq!(res.len(), 3);
    assert_eq!(traces.len(), 1);
    for (r, &ci) in res.iter().zip(&c) {
        let lin = LinearQuarterCar {
            sprung_mass: 300.0,
            unsprung_mass: 40.0,
            spring_rate: 25000.0,
            damping: ci,
            tire_stiffness: 200000.0,
            tire_damping: 0.0,
        };
        let (peak, f_peak) = (50..=2500)
            .map(|i| i as f64 * 0.01)
            .map(|f| {
                (
                    analytic::frf(&lin, analytic::Response::TireForce, f).norm(),
                    f,
                )
            })
            .fold((0.0, 0.0), |a, b| if b.0 > a.0 { b } else { a });
        let w = 340.0 * 9.80665;
        assert!((r.static_load - w).abs() < 1e-6);
        let eu_analytic = 100.0 * eusama::eu_from_frf(peak, 0.003, w);
        eprintln!(
            "c {ci}: EU {:.2} % (history), {:.2} % (H1), {eu_analytic:.2} % (analytic, peak {peak:.0} N/m at {f_peak} Hz)",
            r.eu_percent, r.eu_frf_percent
        );
        // A 0.4 Hz/s sweep and a Welch estimate: within 2 percentage points of the exact FRF.
        assert!(
            (r.eu_percent - eu_analytic).abs() < 2.0,
            "c {ci}: EU {} % from the history, {} % analytic",
            r.eu_percent,
            eu_analytic
        );
        // H1 of a 0.4 Hz/s sweep overshoots the lightly damped peak by a few percent.
        assert!(
            (r.eu_frf_percent - eu_analytic).abs() < 3.0,
            "c {ci}: EU {} % from H1, {} % analytic",
            r.eu_frf_percent,
            eu_analytic
        );
        assert!(
            (r.frf_peak_hz - f_peak).abs() < 1.0,
            "{} vs {f_peak}",
            r.frf_peak_hz
        );
        // The minimum comes near the peak (the soft damper: close to wheel hop).
        assert!((r.f_min - f_peak).abs() < 2.5, "{} vs {f_peak}", r.f_min);
    }
    // More damping, more adhesion at wheel hop.
    assert!(res[0].eu_percent < res[1].eu_percent && res[1].eu_percent < res[2].eu_percent);
}

#[test]
fn eusama_run_down_skips_the_start_up_and_agrees_with_the_sweep_up() {
    let up = eusama::prepare(&linear_eusama(&[1500.0]), None, None).unwrap();
    let down = eusama::prepare(&linear_eusama(&[1500.0]), Some(true), None).unwrap();
    assert_eq!(down.spec.excitation.run_down, Some(true));
    assert_eq!(
        down.spec.excitation.measure_start,
        Some(eusama::RUN_DOWN_SETTLE)
    );
    assert_eq!(up.spec.excitation.measure_start, None);
    let (u, _) = eusama::evaluate(&up, 1, 0.25, &[]).unwrap();
    let (d, _) = eusama::evaluate(&down, 1, 0.25, &[]).unwrap();
    assert!(
        (u[0].eu_percent - d[0].eu_percent).abs() < 1.0,
        "up {} %, down {} %",
        u[0].eu_percent,
        d[0].eu_percent
    );
    // Down from 25 Hz: the minimum's time maps back to a frequency below 24 Hz.
    assert!(d[0].t_min >= eusama::RUN_DOWN_SETTLE && d[0].f_min < 24.0);
}

#[test]
fn eusama_needs_the_eusama_excitation() {
    let text = std::fs::read_to_string("sweeps/iso8608-road.toml").unwrap();
    let f = SweepFile::parse("iso8608-road.toml", &text).unwrap();
    let e = eusama::prepare(&f, None, None).unwrap_err().to_string();
    assert!(e.contains("excitation.kind"), "{e}");
}

#[test]
fn wk_matches_the_standards_table() {
    // ISO 2631-1:1997 Table 3, W_k weighting factors (x 1000) at the nominal band frequencies.
    let table = [
        (0.1, 31.2),
        (0.125, 48.6),
        (0.16, 79.0),
        (0.2, 121.0),
        (0.25, 182.0),
        (0.315, 263.0),
        (0.4, 352.0),
        (0.5, 418.0),
        (0.63, 459.0),
        (0.8, 477.0),
        (1.0, 482.0),
        (1.25, 484.0),
        (1.6, 494.0),
        (2.0, 531.0),
        (2.5, 631.0),
        (3.15, 804.0),
        (4.0, 967.0),
        (5.0, 1039.0),
        (6.3, 1054.0),
        (8.0, 1036.0),
        (10.0, 988.0),
        (12.5, 902.0),
        (16.0, 768.0),
        (20.0, 636.0),
        (25.0, 513.0),
        (31.5, 405.0),
        (40.0, 314.0),
        (50.0, 246.0),
        (63.0, 186.0),
        (80.0, 132.0),
        (100.0, 88.7),
        (125.0, 54.0),
        (160.0, 28.5),
        (200.0, 15.2),
        (250.0, 7.90),
        (315.0, 3.98),
        (400.0, 1.95),
    ];
    for (f, w) in table {
        let g = 1000.0 * iso2631::wk_gain(f);
        assert!(
            (g / w - 1.0).abs() < 0.004,
            "{f} Hz: {g:.2} against the table's {w}"
        );
    }
}

#[test]
fn wk_iir_filter_follows_the_analog_weighting() {
    let fs = 500.0;
    let filt = WkFilter::new(fs).unwrap();
    for f in [0.2, 0.4, 1.0, 2.37, 5.0, 8.0, 12.5, 20.0, 30.0] {
        let (d, a) = (filt.gain(f), iso2631::wk_gain(f));
        assert!(
            (d / a - 1.0).abs() < 0.01,
            "{f} Hz: digital {d}, analog {a}"
        );
    }
    // At the prewarped corners the bilinear transform is exact: the 100 Hz low-pass corner.
    let f1000 = WkFilter::new(1000.0).unwrap();
    assert!((f1000.gain(12.5) / iso2631::wk_gain(12.5) - 1.0).abs() < 2e-3);
    // A sine streamed through it comes out scaled by |W_k| once the start-up has decayed.
    let mut s = WkFilter::new(1000.0).unwrap();
    let f = 6.3;
    let n = 20_000;
    let mut peak: f64 = 0.0;
    for i in 0..n {
        let y = s.process((std::f64::consts::TAU * f * i as f64 / 1000.0).sin());
        if i > n / 2 {
            peak = peak.max(y.abs());
        }
    }
    assert!((peak / iso2631::wk_gain(f) - 1.0).abs() < 2e-3, "{peak}");
    assert!(WkFilter::new(150.0).is_none());
}

#[test]
fn pareto_front_of_a_hand_checked_set() {
    //           0       1       2       3       4       5       6       7
    let p = [
        (1.0, 5.0),
        (2.0, 3.0),
        (3.0, 4.0),
        (4.0, 1.0),
        (2.0, 3.0),
        (5.0, 5.0),
        (1.0, 6.0),
        (3.0, 3.0),
    ];
    // (1,6) is beaten by (1,5); (3,4), (3,3) and (5,5) by (2,3); the two (2,3) tie.
    assert_eq!(pareto_front(&p, &[true; 8]), vec![0, 1, 4, 3]);
    let mut f = [true; 8];
    f[1] = false;
    f[4] = false;
    // Without the (2,3) pair, (3,3) is no longer dominated.
    assert_eq!(pareto_front(&p, &f), vec![0, 7, 3]);
    f = [true; 8];
    f[0] = false;
    assert_eq!(pareto_front(&p, &f), vec![6, 1, 4, 3]);
    let with_nan = [(f64::NAN, 0.0), (1.0, 1.0), (2.0, 0.5)];
    assert_eq!(pareto_front(&with_nan, &[true; 3]), vec![1, 2]);
    assert!(pareto_front(&p, &[false; 8]).is_empty());
}

#[test]
fn fast_front_equals_the_quadratic_reference_on_random_sets_with_ties() {
    let mut seed: u64 = 0x9e37_79b9_7f4a_7c15;
    let mut next = || {
        seed ^= seed << 13;
        seed ^= seed >> 7;
        seed ^= seed << 17;
        (seed % 12) as f64
    };
    for _ in 0..50 {
        let p: Vec<(f64, f64)> = (0..120).map(|_| (next(), next())).collect();
        let mut fast = pareto_front(&p, &vec![true; p.len()]);
        fast.sort();
        let slow = non_dominated(&p.iter().map(|&(a, b)| vec![a, b]).collect::<Vec<_>>());
        assert_eq!(fast, slow);
        assert!(!fast.is_empty());
    }
}

#[test]
fn weighted_rms_from_the_welch_psd_equals_the_time_domain_filter() {
    // One car on a class D road: the optimisation's frequency-domain a_w (|H1||H2| Pxx weighted
    // by |W_k|²) against the IIR W_k filter run over the recorded sprung acceleration.
    let text = r#"
name = "road"
[vehicle]
sprung_mass = 300.0
unsprung_mass = 40.0
[spring]
kind = "table"
compression = [0.0, 0.05, 0.10, 0.15, 0.20]
force = [0.0, 1230.0, 2480.0, 3760.0, 5060.0]
bump_stop = { gap = 0.178, stiffness = 30000.0, progression = 2.0e7 }
[damper]
kind = "bilinear"
c_low = 2800.0
c_high = 1440.0
friction = { force = 40.0 }
[tire]
stiffness = 200000.0
damping = 50.0
[excitation]
kind = "iso8608"
class = "D"
speed = 20.0
duration = 125.0
seed = 3
measure_start = 5.0
[integration]
dt = 0.0005
output_rate = 500.0
[spectral]
resolution = 0.25
overlap = 0.5
band = [0.0, 100.0]
[outputs]
responses = ["sprung_acceleration", "tire_force"]
record = [0]
"#;
    let f = SweepFile::parse("road.toml", text).unwrap();
    let res = frfsweep::study::simulate(&f).unwrap();
    let v = &res.variants[0];
    let h = v.history.as_ref().unwrap();
    let a: Vec<f64> = h
        .iter()
        .map(|s| s.get(Response::SprungAcceleration))
        .collect();
    let mut w = WeightedRms::new(500.0, 2500).unwrap();
    a.iter().for_each(|&x| w.push(x));
    let time_domain = w.rms();
    let road = frfsweep::spectral::welch(
        &h.iter().map(|s| s.road).collect::<Vec<_>>(),
        &res.plans[0].spectral.as_ref().unwrap().options,
    )
    .unwrap();
    let s = v.spectra.as_ref().unwrap();
    let (fr, g) = optimize::response_psd(s, 0, &road);
    let freq_domain = iso2631::weighted_rms_from_psd(&fr, &g, iso2631::wk_gain);
    eprintln!(
        "a_w {freq_domain:.4} m/s^2 (PSD) vs {time_domain:.4} m/s^2 (IIR); RMS {:.4} (PSD) vs {:.4} (stats)",
        iso2631::weighted_rms_from_psd(&fr, &g, |_| 1.0),
        v.rms[0]
    );
    assert!(
        (freq_domain / time_domain - 1.0).abs() < 0.01,
        "a_w: {freq_domain} from the PSD, {time_domain} from the filter"
    );
    // Unweighted, the PSD integral is the variance the statistics observer saw.
    let plain = iso2631::weighted_rms_from_psd(&fr, &g, |_| 1.0);
    assert!(
        (plain / v.rms[0] - 1.0).abs() < 0.01,
        "{plain} vs {}",
        v.rms[0]
    );
    assert!(freq_domain < plain && freq_domain > 0.3 * plain);
}
